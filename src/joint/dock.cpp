// Choosing among IK solutions: the one nearest a reference posture (continuity along a
// straight line), and the docking solutions at a site ordered by distance.
#include <algorithm>
#include <cmath>

#include "detail.hpp"

namespace cellsat {
namespace joint_detail {

namespace {
constexpr double kLimitTol = 1e-9;  // ArmModel::within_limits' default
constexpr double kAxisTol = 1e-9;   // inverse()'s default tolerance: θ1 free below it

double wrap(double a) {
  a = std::remainder(a, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}
}  // namespace

void lift_rolls(const ArmModel& arm, Joints& q, const Joints& ref) {
  for (int j : {0, 4}) {
    if (arm.upper[j] - arm.lower[j] < 2.0 * kPi - kLimitTol) continue;
    double best = q[j], best_d = std::abs(q[j] - ref[j]);
    for (int k : {-1, 1}) {
      const double w = q[j] + 2.0 * kPi * k;
      if (w < arm.lower[j] - kLimitTol || w > arm.upper[j] + kLimitTol) continue;
      const double d = std::abs(w - ref[j]);
      if (d < best_d) {
        best = w;
        best_d = d;
      }
    }
    q[j] = best;
  }
}

std::optional<Joints> ik_near(const ArmModel& arm, const Eigen::Isometry3d& T, const Joints& ref) {
  std::optional<Joints> best;
  double best_d = 0.0;
  auto consider = [&](Joints q) {
    lift_rolls(arm, q, ref);
    const double d = (q - ref).norm();
    if (!best || d < best_d) {
      best = q;
      best_d = d;
    }
  };
  for (const Joints& q : inverse(arm, T)) consider(q);
  const Eigen::Vector3d p = T.translation(), z = T.linear().col(2);
  if (std::hypot(p.x(), p.y()) <= kAxisTol && std::hypot(z.x(), z.y()) <= kAxisTol) {
    // θ1 is free: T = Rz(a) · (Rz(−a) T), so a solution q' of Rz(−a) T gives one of T with
    // θ1 = q'1 + a. With a = ref's θ1, the θ1' = 0 family keeps θ1 where it is.
    const Eigen::Isometry3d turned = Eigen::Isometry3d(Eigen::AngleAxisd(-ref[0], Eigen::Vector3d::UnitZ())) * T;
    for (Joints q : inverse(arm, turned)) {
      q[0] = q[0] == 0.0 ? ref[0] : wrap(q[0] + ref[0]);
      if (arm.within_limits(q)) consider(q);
    }
  }
  return best;
}

}  // namespace joint_detail

std::optional<int> dock_key(const RelativeSite& site, const Eigen::Matrix3d& R_BE, double tol) {
  for (int k = 0; k < 4; ++k)
    if ((dock_pose(site, k).linear() - R_BE).cwiseAbs().maxCoeff() <= tol) return k;
  return std::nullopt;
}

std::vector<DockChoice> dock_choices(const ArmModel& arm, const RelativeSite& site, std::uint8_t keys,
                                     const Joints& near) {
  std::vector<DockChoice> out;
  for (int k = 0; k < 4; ++k) {
    if (!(keys & (1u << k))) continue;
    for (Joints q : inverse(arm, dock_pose(site, k))) {
      joint_detail::lift_rolls(arm, q, near);
      out.push_back(DockChoice{q, k, (q - near).norm()});
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const DockChoice& a, const DockChoice& b) {
    if (a.distance != b.distance) return a.distance < b.distance;
    if (a.key != b.key) return a.key < b.key;
    for (int j = 0; j < 5; ++j)
      if (a.q[j] != b.q[j]) return a.q[j] < b.q[j];
    return false;
  });
  return out;
}

}  // namespace cellsat
