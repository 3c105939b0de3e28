#include "cellsat/arm.hpp"

#include <cmath>

namespace cellsat {

// T_BE = Rz(θ1) Tz(L1) Rx(θ2) Tz(L2) Rx(θ3) Tz(L3) Rx(θ4) Tz(L4) Rz(θ5), in closed form: the
// three pitch joints turn about the same (link-local) x axis, so after the base yaw the
// chain is planar and link k's frame is Rz(θ1) Rx(θ2 + … + θk+1). Forward kinematics runs for
// every row of every motion a search evaluates (about a fifth of planning time with the
// product of nine isometries), so it is written out.
ArmPose forward(const ArmModel& arm, const Joints& q) {
  const auto& L = arm.link_lengths;
  ArmPose p;
  const double c0 = std::cos(q(0)), s0 = std::sin(q(0));
  // R0 Rx(a) = [c0, -s0 ca, s0 sa; s0, c0 ca, -c0 sa; 0, sa, ca].
  const auto pitched = [&](double a) {
    const double ca = std::cos(a), sa = std::sin(a);
    Eigen::Matrix3d m;
    m << c0, -s0 * ca, s0 * sa,  //
        s0, c0 * ca, -c0 * sa,   //
        0.0, sa, ca;
    return m;
  };
  p.points[0] = Eigen::Vector3d::Zero();
  p.link_frames[0].linear() << c0, -s0, 0.0, s0, c0, 0.0, 0.0, 0.0, 1.0;
  p.link_frames[0].translation().setZero();
  Eigen::Vector3d at(0.0, 0.0, L[0]);
  double a = 0.0;
  for (int k = 1; k <= 3; ++k) {
    p.points[static_cast<std::size_t>(k)] = at;
    a += q(k);
    Eigen::Isometry3d& f = p.link_frames[static_cast<std::size_t>(k)];
    f.linear() = pitched(a);
    f.translation() = at;
    at += L[static_cast<std::size_t>(k)] * f.linear().col(2);
  }
  p.points[4] = at;
  const Eigen::Matrix3d& m = p.link_frames[3].linear();
  const double c4 = std::cos(q(4)), s4 = std::sin(q(4));
  p.end.linear().col(0) = c4 * m.col(0) + s4 * m.col(1);
  p.end.linear().col(1) = c4 * m.col(1) - s4 * m.col(0);
  p.end.linear().col(2) = m.col(2);
  p.end.translation() = at;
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
