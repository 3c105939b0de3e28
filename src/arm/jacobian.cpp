// Placeholder: the analytic Jacobian is being written.
#include "cellsat/arm.hpp"
namespace cellsat {
Eigen::Matrix<double, 6, 5> jacobian(const ArmModel&, const Joints&) { return Eigen::Matrix<double, 6, 5>::Zero(); }
}  // namespace cellsat
