#include <algorithm>
#include <cmath>

#include "cellsat/arm.hpp"

namespace cellsat {

namespace {
double wrap(double a) {
  // Into (-π, π]: the roll joints' range is [-π, π] and the pitch limits lie inside it.
  a = std::remainder(a, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

// In the arm's plane, with u along y1 = (-sin θ1, cos θ1, 0) and v along z_B, a link
// at cumulative pitch φ points along (-sin φ, cos φ).
void solve_plane(const ArmModel& arm, const Eigen::Isometry3d& target, double theta1, double tol,
                 IkSolutions& out) {
  const auto& L = arm.link_lengths;
  const double c1 = std::cos(theta1), s1 = std::sin(theta1);
  const Eigen::Vector3d n(c1, s1, 0.0), y1(-s1, c1, 0.0);
  const Eigen::Vector3d p = target.translation();
  const Eigen::Vector3d z = target.linear().col(2);
  if (std::abs(n.dot(p)) > tol || std::abs(n.dot(z)) > tol) return;
  const double zu = z.dot(y1), zv = z.z();
  const double phi4 = std::atan2(-zu, zv);
  const double wu = p.dot(y1) - L[3] * zu, wv = p.z() - L[3] * zv;  // J4
  const double du = wu, dv = wv - L[0];                              // J4 - J2
  const double d2 = du * du + dv * dv;
  const double c3 = (d2 - L[1] * L[1] - L[2] * L[2]) / (2.0 * L[1] * L[2]);
  if (c3 > 1.0 + 1e-12 || c3 < -1.0 - 1e-12 || d2 < 1e-18) return;
  const double a3 = std::acos(std::clamp(c3, -1.0, 1.0));
  for (double theta3 : {a3, -a3}) {
    // ψ = φ + π/2 turns the link direction into the usual (cos ψ, sin ψ).
    const double psi2 = std::atan2(dv, du) - std::atan2(L[2] * std::sin(theta3), L[1] + L[2] * std::cos(theta3));
    const double theta2 = wrap(psi2 - kPi / 2.0);
    const double theta4 = wrap(phi4 - theta2 - theta3);
    // θ5: what is left of the target's orientation after Rz(θ1) Rx(φ4).
    const Eigen::Matrix3d pre =
        (Eigen::AngleAxisd(theta1, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(phi4, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    const Eigen::Matrix3d m = pre.transpose() * target.linear();
    const double theta5 = std::atan2(m(1, 0), m(0, 0));
    Joints q;
    q << wrap(theta1), theta2, theta3, theta4, theta5;
    if (!arm.within_limits(q)) continue;
    const Eigen::Isometry3d got = forward_end(arm, q);
    if ((got.translation() - p).norm() > 1e3 * tol || (got.linear() - target.linear()).norm() > 1e3 * tol) continue;
    if (out.count < static_cast<int>(out.q.size())) out.q[static_cast<std::size_t>(out.count++)] = q;
    if (a3 == 0.0) break;  // straight elbow: both signs are one solution
  }
}
}  // namespace

IkSolutions inverse(const ArmModel& arm, const Eigen::Isometry3d& target, double tol) {
  IkSolutions out;
  const Eigen::Vector3d p = target.translation();
  const Eigen::Vector3d z = target.linear().col(2);
  // The plane's normal n is horizontal and perpendicular to both p and z_E.
  // For a reachable target the horizontal parts of p and z_E are parallel; take the
  // longer one for the better-conditioned direction.
  Eigen::Vector2d h(p.x(), p.y());
  const Eigen::Vector2d hz(z.x(), z.y());
  if (hz.norm() > h.norm()) h = hz;
  if (h.norm() <= tol) {
    for (double t1 : {0.0, kPi / 2.0, kPi, -kPi / 2.0}) solve_plane(arm, target, t1, tol, out);
    return out;
  }
  // n ⟂ h: θ1 = atan2(h_x, -h_y) or that plus π.
  const double t1 = std::atan2(h.x(), -h.y());
  solve_plane(arm, target, t1, tol, out);
  solve_plane(arm, target, wrap(t1 + kPi), tol, out);
  return out;
}

}  // namespace cellsat
