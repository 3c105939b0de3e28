// Placeholder: the operating-condition enumeration is being written.
#include "cellsat/arm.hpp"
namespace cellsat {
std::vector<OperatingCondition> operating_conditions(const ArmModel&, bool) { return {}; }
}  // namespace cellsat
