#include "cellsat/arm.hpp"

#include <cmath>

namespace cellsat {

namespace {
Eigen::Isometry3d rz(double a) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
}
Eigen::Isometry3d rx(double a) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()));
}
Eigen::Isometry3d tz(double d) {
  return Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, d));
}
}  // namespace

ArmPose forward(const ArmModel& arm, const Joints& q) {
  const auto& L = arm.link_lengths;
  ArmPose p;
  Eigen::Isometry3d t = rz(q[0]);
  p.points[0] = t.translation();
  p.link_frames[0] = t;
  t = t * tz(L[0]);
  p.points[1] = t.translation();
  t = t * rx(q[1]);
  p.link_frames[1] = t;
  t = t * tz(L[1]);
  p.points[2] = t.translation();
  t = t * rx(q[2]);
  p.link_frames[2] = t;
  t = t * tz(L[2]);
  p.points[3] = t.translation();
  t = t * rx(q[3]);
  p.link_frames[3] = t;
  t = t * tz(L[3]);
  p.points[4] = t.translation();
  p.end = t * rz(q[4]);
  return p;
}

Eigen::Isometry3d forward_end(const ArmModel& arm, const Joints& q) { return forward(arm, q).end; }

Eigen::Isometry3d cell_pose(Vec3i at, const Rotation& orientation) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = orientation.matrix();
  t.translation() = at.cast();
  return t;
}

Eigen::Isometry3d site_frame(Vec3i cell_at, Dir face) {
  Eigen::Isometry3d b = Eigen::Isometry3d::Identity();
  b.linear() = Rotation::from_z(face).matrix();
  b.translation() = cell_at.cast() + 0.5 * unit(face).cast();
  return b;
}

std::optional<Rotation> lattice_rotation(const Eigen::Isometry3d& pose, double tol) {
  return Rotation::nearest(pose.linear(), tol);
}

bool docks_at(const Eigen::Isometry3d& world_end, Vec3i cell_at, Dir face, double tol) {
  const Eigen::Vector3d centre = cell_at.cast() + 0.5 * unit(face).cast();
  if ((world_end.translation() - centre).cwiseAbs().maxCoeff() > tol) return false;
  const auto r = lattice_rotation(world_end, tol);
  return r && r->z() == opposite(face);
}

std::array<Eigen::Vector3d, 8> link_corners(const ArmModel& arm, const ArmPose& pose, int k) {
  const double h = 0.5 * arm.link_width, len = arm.link_lengths[static_cast<std::size_t>(k)];
  std::array<Eigen::Vector3d, 8> out;
  int n = 0;
  for (double z : {0.0, len})
    for (double y : {-h, h})
      for (double x : {-h, h}) out[static_cast<std::size_t>(n++)] = pose.link_frames[static_cast<std::size_t>(k)] * Eigen::Vector3d(x, y, z);
  return out;
}

}  // namespace cellsat
