// Row density: the largest displacement of any point of the link boxes and the carried
// cubes between two joint vectors. A point's displacement |T p − p| under a rigid map T is
// a convex function of p, so over a convex body it is largest at a vertex: the corners of
// the boxes and cubes give the exact maximum.
#include <algorithm>
#include <cmath>

#include "detail.hpp"

namespace cellsat {
namespace joint_detail {

std::vector<Eigen::Vector3d> payload_corners(const Payload& payload) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(8 * payload.size());
  for (const Eigen::Isometry3d& p : payload)
    for (double x : {-0.5, 0.5})
      for (double y : {-0.5, 0.5})
        for (double z : {-0.5, 0.5}) out.push_back(p * Eigen::Vector3d(x, y, z));
  return out;
}

void corners(const ArmModel& arm, const Joints& q, const std::vector<Eigen::Vector3d>& payload_corners_e,
             std::vector<Eigen::Vector3d>& out) {
  const ArmPose pose = forward(arm, q);
  out.resize(32 + payload_corners_e.size());
  for (int k = 0; k < 4; ++k) {
    const auto c = link_corners(arm, pose, k);
    std::copy(c.begin(), c.end(), out.begin() + 8 * k);
  }
  for (std::size_t i = 0; i < payload_corners_e.size(); ++i) out[32 + i] = pose.end * payload_corners_e[i];
}

double travel(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  // The largest squared distance, rooted once: sqrt is monotonic, so this is exactly the
  // largest distance (it runs for every row of every motion evaluated).
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) worst = std::max(worst, (a[i] - b[i]).squaredNorm());
  return std::sqrt(worst);
}

}  // namespace joint_detail

double max_travel(const ArmModel& arm, const Joints& a, const Joints& b, const Payload& payload) {
  const auto pc = joint_detail::payload_corners(payload);
  std::vector<Eigen::Vector3d> ca, cb;
  joint_detail::corners(arm, a, pc, ca);
  joint_detail::corners(arm, b, pc, cb);
  return joint_detail::travel(ca, cb);
}

RowTravel max_row_travel(const ArmModel& arm, const JointTrajectory& rows, const Payload& payload) {
  RowTravel out;
  if (rows.q.size() < 2) return out;
  const auto pc = joint_detail::payload_corners(payload);
  std::vector<Eigen::Vector3d> prev, cur;
  joint_detail::corners(arm, rows.q[0], pc, prev);
  for (std::size_t r = 0; r + 1 < rows.q.size(); ++r) {
    joint_detail::corners(arm, rows.q[r + 1], pc, cur);
    const double d = joint_detail::travel(prev, cur);
    if (d > out.worst) out = RowTravel{d, r};
    prev.swap(cur);
  }
  return out;
}

bool rows_dense(const ArmModel& arm, const JointTrajectory& rows, const Payload& payload, double limit) {
  return max_row_travel(arm, rows, payload).worst <= limit;
}

}  // namespace cellsat
