// The geometric Jacobian of the assembling cell (DESIGN §4), in the base frame B.
//
// Every joint is revolute: for joint j with unit axis a_j through the point o_j, the
// column is [a_j × (p_E − o_j); a_j]. The axes:
//   θ1  z_B through the origin (the base site centre);
//   θ2  x1 = Rz(θ1) x_B through J2, θ3 x1 through J3, θ4 x1 through J4 (the three pitch
//       axes are parallel);
//   θ5  z_E through E (so its linear part is zero).
// The links lie in the plane through z_B spanned by y1 = Rz(θ1) y_B and z_B; a link at
// cumulative pitch φ points along −sin φ · y1 + cos φ · z_B (Rx(φ) turns z towards −y).
#include <cmath>

#include "cellsat/arm.hpp"

namespace cellsat {

Eigen::Matrix<double, 6, 5> jacobian(const ArmModel& arm, const Joints& q) {
  const auto& L = arm.link_lengths;
  const double c1 = std::cos(q[0]), s1 = std::sin(q[0]);
  const double p2 = q[1], p3 = p2 + q[2], p4 = p3 + q[3];
  const double s2 = std::sin(p2), c2 = std::cos(p2);
  const double s3 = std::sin(p3), c3 = std::cos(p3);
  const double s4 = std::sin(p4), c4 = std::cos(p4);

  // In-plane coordinates (u along y1, v along z_B) of J2, J3, J4 and E.
  const double u2 = 0.0, v2 = L[0];
  const double u3 = u2 - L[1] * s2, v3 = v2 + L[1] * c2;
  const double u4 = u3 - L[2] * s3, v4 = v3 + L[2] * c3;
  const double ue = u4 - L[3] * s4, ve = v4 + L[3] * c4;

  const Eigen::Vector3d x1(c1, s1, 0.0), y1(-s1, c1, 0.0);
  Eigen::Matrix<double, 6, 5> J;

  // θ1: z_B × p_E, with p_E = ue y1 + ve z_B: z_B × y1 = −x1.
  J.block<3, 1>(0, 0) = -ue * x1;
  J.block<3, 1>(3, 0) = Eigen::Vector3d::UnitZ();

  // θ2..θ4: x1 × (du y1 + dv z_B) = du z_B − dv y1.
  const double ou[3] = {u2, u3, u4}, ov[3] = {v2, v3, v4};
  for (int j = 0; j < 3; ++j) {
    const double du = ue - ou[j], dv = ve - ov[j];
    J.block<3, 1>(0, j + 1) = du * Eigen::Vector3d::UnitZ() - dv * y1;
    J.block<3, 1>(3, j + 1) = x1;
  }

  // θ5: about z_E through E.
  J.block<3, 1>(0, 4).setZero();
  J.block<3, 1>(3, 4) = -s4 * y1 + c4 * Eigen::Vector3d::UnitZ();
  return J;
}

}  // namespace cellsat
