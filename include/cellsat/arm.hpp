// The assembling cell (DESIGN §4): a symmetric 5-joint arm docked at a base site.
// Forward kinematics here is the one every planner and the verifier use.
#pragma once

#include <array>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cellsat/lattice.hpp"

namespace cellsat {

using Joints = Eigen::Matrix<double, 5, 1>;  // θ1..θ5, radians

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double deg(double d) { return d * kPi / 180.0; }

// Arm parameters; defaults are the paper's (data/arm/default.yaml).
struct ArmModel {
  std::array<double, 4> link_lengths{1.0, 1.5, 1.5, 1.0};
  double link_width = 0.4;  // square cross-section side
  Joints lower = (Joints() << -kPi, -deg(150), -deg(150), -deg(150), -kPi).finished();
  Joints upper = (Joints() << kPi, deg(150), deg(150), deg(150), kPi).finished();
  double approach = 0.2;   // separate / dock distance along the site normal
  double max_speed = 0.5;  // rad/s, every joint
  double max_accel = 0.5;  // rad/s²

  bool within_limits(const Joints& q, double tol = 1e-9) const {
    return ((q - lower).array() >= -tol).all() && ((upper - q).array() >= -tol).all();
  }
};

// The arm at one joint vector, in the base site's frame B.
struct ArmPose {
  Eigen::Isometry3d end = Eigen::Isometry3d::Identity();  // T_BE
  // Base site centre, J2, J3, J4, end: the segments the link boxes lie along.
  std::array<Eigen::Vector3d, 5> points;
  // Frame of link k (0..3) at its start, z along the link.
  std::array<Eigen::Isometry3d, 4> link_frames;
};

// T_BE = Rz(θ1) Tz(L1) Rx(θ2) Tz(L2) Rx(θ3) Tz(L3) Rx(θ4) Tz(L4) Rz(θ5).
ArmPose forward(const ArmModel& arm, const Joints& q);
Eigen::Isometry3d forward_end(const ArmModel& arm, const Joints& q);

// Frame B of a site: origin at the site centre, z = the outward normal `face`, x = its
// canonical in-face axis (DESIGN §4). `cell_at` is the centre of the site's cell.
Eigen::Isometry3d site_frame(Vec3i cell_at, Dir face);

// Whether a world pose of the moving end E docks at the site: origin at the site
// centre, z_E = -face, x_E along one of the site's four in-face axes (all within tol).
bool docks_at(const Eigen::Isometry3d& world_end, Vec3i cell_at, Dir face, double tol = 1e-6);

// The lattice rotation nearest to the end's orientation, when it is one within tol.
std::optional<Rotation> lattice_rotation(const Eigen::Isometry3d& pose, double tol = 1e-6);

// The eight corners of link k's box (cross-section width × length), in frame B.
std::array<Eigen::Vector3d, 8> link_corners(const ArmModel& arm, const ArmPose& pose, int k);

}  // namespace cellsat
