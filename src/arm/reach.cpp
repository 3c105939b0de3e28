#include <algorithm>
#include <cmath>

#include "cellsat/arm.hpp"

namespace cellsat {

RelativeSite relative_site(Vec3i base_cell, Dir base_face, Vec3i target_cell, Dir target_face) {
  const Rotation to_b = Rotation::from_z(base_face).inverse();  // world -> B axes
  return {to_b.apply(target_cell - base_cell), to_b.apply(target_face)};
}

std::pair<Vec3i, Dir> absolute_site(Vec3i base_cell, Dir base_face, const RelativeSite& target) {
  const Rotation to_w = Rotation::from_z(base_face);
  return {base_cell + to_w.apply(target.cell), to_w.apply(target.face)};
}

Eigen::Isometry3d dock_pose(const RelativeSite& target, int key) {
  // In B the base cell's centre is half a cell below the origin.
  const Eigen::Vector3d centre = target.cell.cast() + Eigen::Vector3d(0.0, 0.0, -0.5) + 0.5 * unit(target.face).cast();
  Dir x = canonical_in_face_axis(target.face);
  for (int k = 0; k < (key & 3); ++k) x = cross(target.face, x);  // a quarter turn about the normal
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Rotation::from_axes(opposite(target.face), x)->matrix();
  pose.translation() = centre;
  return pose;
}

DockSolutions inverse_dock(const ArmModel& arm, const RelativeSite& target) {
  DockSolutions out;
  for (int key = 0; key < 4; ++key) {
    const IkSolutions s = inverse(arm, dock_pose(target, key));
    for (const Joints& q : s) {
      out.q[static_cast<std::size_t>(out.count)] = q;
      out.key[static_cast<std::size_t>(out.count)] = static_cast<std::uint8_t>(key);
      ++out.count;
    }
  }
  return out;
}

ReachTable::ReachTable(const ArmModel& arm) {
  double reach = 0.0;
  for (double l : arm.link_lengths) reach += l;
  // A target cell centre lies within `reach` + 1 of the base cell's centre.
  radius_ = static_cast<int>(std::ceil(reach + 1.0));
  side_ = 2 * radius_ + 1;
  table_.assign(static_cast<std::size_t>(6 * side_ * side_ * side_), 0);
  for (Dir face : kDirs)
    for (int z = -radius_; z <= radius_; ++z)
      for (int y = -radius_; y <= radius_; ++y)
        for (int x = -radius_; x <= radius_; ++x) {
          const RelativeSite t{{x, y, z}, face};
          if (inverse_dock(arm, t).count == 0) continue;
          table_[index(t)] = 1;
          sites_.push_back(t);
        }
}

bool ReachTable::inside(const Vec3i& v) const {
  return std::max({std::llabs(v.x), std::llabs(v.y), std::llabs(v.z)}) <= radius_;
}

std::size_t ReachTable::index(const RelativeSite& t) const {
  const auto s = static_cast<std::size_t>(side_);
  return ((static_cast<std::size_t>(t.face) * s + static_cast<std::size_t>(t.cell.z + radius_)) * s +
          static_cast<std::size_t>(t.cell.y + radius_)) * s + static_cast<std::size_t>(t.cell.x + radius_);
}

bool ReachTable::reachable(const RelativeSite& t, bool carrying) const {
  if (!inside(t.cell) || !table_[index(t)]) return false;
  // Never dock the moving end where the base end is.
  const Vec3i base_end{0, 0, 1};
  if (step(t.cell, t.face) == base_end) return false;
  if (carrying && (t.cell == Vec3i{} || t.cell == base_end)) return false;
  return true;
}

}  // namespace cellsat
