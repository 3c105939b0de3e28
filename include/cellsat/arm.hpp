// The assembling cell (DESIGN §4): a symmetric 5-joint arm docked at a base site.
// Forward kinematics here is the one every planner and the verifier use.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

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

// The world pose of a cell: centre at `at`, axes `orientation`.
Eigen::Isometry3d cell_pose(Vec3i at, const Rotation& orientation);

// Whether a world pose of the moving end E docks at the site: origin at the site
// centre, z_E = -face, x_E along one of the site's four in-face axes (all within tol).
bool docks_at(const Eigen::Isometry3d& world_end, Vec3i cell_at, Dir face, double tol = 1e-6);

// The lattice rotation nearest to the end's orientation, when it is one within tol.
std::optional<Rotation> lattice_rotation(const Eigen::Isometry3d& pose, double tol = 1e-6);

// The eight corners of link k's box (cross-section width × length), in frame B.
std::array<Eigen::Vector3d, 8> link_corners(const ArmModel& arm, const ArmPose& pose, int k);

// Inverse kinematics. The pitch joints θ2..θ4 turn about parallel axes, so the links,
// the wrist point J4 and z_E lie in one plane through the base axis, turned by θ1; a
// pose is reachable only when its z_E and position lie in such a plane. Solutions:
// both θ1 branches (the plane's two normals) × elbow up and down, θ5 from the
// remaining roll; only those within the joint limits. When the target and z_E both lie
// on the base axis θ1 is free; the four lattice-aligned planes (θ1 = 0, ±π/2, π) stand
// for that family.
struct IkSolutions {
  std::array<Joints, 8> q;
  int count = 0;
  const Joints* begin() const { return q.data(); }
  const Joints* end() const { return q.data() + count; }
};
// All solutions reaching `target` = T_BE exactly (within `tol` in position and axes).
IkSolutions inverse(const ArmModel& arm, const Eigen::Isometry3d& target, double tol = 1e-9);

// A target site seen from a base site, in the base frame B: the offset of the target's
// cell from the base cell and the target's face, both in B's axes. Every base site sees
// the lattice the same way in its own frame, so reach is computed once in B.
struct RelativeSite {
  Vec3i cell;
  Dir face = Dir::pz;
  friend bool operator==(const RelativeSite& a, const RelativeSite& b) { return a.cell == b.cell && a.face == b.face; }
};
RelativeSite relative_site(Vec3i base_cell, Dir base_face, Vec3i target_cell, Dir target_face);
// The world site that a relative site names, seen from a base site.
std::pair<Vec3i, Dir> absolute_site(Vec3i base_cell, Dir base_face, const RelativeSite& target);

// The end pose T_BE docked at a relative site with x_E along in-face axis `key` (0..3:
// the canonical in-face axis of the target's face turned by key × 90° about its normal).
Eigen::Isometry3d dock_pose(const RelativeSite& target, int key);
// All joint vectors docking at a relative site, over the four keys.
struct DockSolutions {
  std::array<Joints, 32> q;
  std::array<std::uint8_t, 32> key{};
  int count = 0;
};
DockSolutions inverse_dock(const ArmModel& arm, const RelativeSite& target);

// Which relative sites the moving end can dock at from a base site on an unobstructed
// lattice: kinematics and joint limits only (collisions are the collision layer's). The
// table covers every offset the stretched arm can span and answers in O(1).
class ReachTable {
 public:
  explicit ReachTable(const ArmModel& arm);
  // Crawl: the end docks on the target site. Carry: the end holds a payload whose new
  // position is target.cell with its grip face target.face; the payload must not sit on
  // the base cell or where the base end is.
  bool reachable(const RelativeSite& target, bool carrying = false) const;
  bool reachable(Vec3i base_cell, Dir base_face, Vec3i target_cell, Dir target_face, bool carrying = false) const {
    return reachable(relative_site(base_cell, base_face, target_cell, target_face), carrying);
  }
  // Every reachable relative site, in a fixed order (by face, then z, y, x).
  const std::vector<RelativeSite>& sites() const { return sites_; }
  int radius() const { return radius_; }

 private:
  int radius_ = 0;
  int side_ = 0;
  std::vector<std::uint8_t> table_;  // [face][z][y][x] -> 1 if reachable
  std::vector<RelativeSite> sites_;
  std::size_t index(const RelativeSite& t) const;
  bool inside(const Vec3i& v) const;
};

// The geometric Jacobian at q in frame B: rows 0-2 the linear velocity of E's origin,
// rows 3-5 the angular velocity of E, per unit rate of each joint.
Eigen::Matrix<double, 6, 5> jacobian(const ArmModel& arm, const Joints& q);

// An operating condition (the paper's W_w for crawling, W_c for carrying): a canonical
// local geometry of the lattice around a base site and a target in it that the arm
// reaches, counted once up to the symmetries of the base site, under the first geometry
// it occurs in (docs/kinematics.md §5 defines them and lists the result).
struct OperatingCondition {
  std::string geometry;  // "flat", "convex edge", "concave corner", "step up", "step down", "gap"
  RelativeSite target;   // a representative, in the base frame
  int solutions = 0;     // IK solutions docking there (all keys)
  // The geometry's parameters where it first occurs (docs/kinematics.md): the feature's
  // column offset along x_B, and the step height or gap width (0 where there is none).
  int distance = 0, size = 0;
  // Screens, not verdicts (the collision and joint layers decide):
  bool approach_reachable = true;  // IK exists all along the straight 0.2 approach
  bool approach_clear = true;      // the position two cells in front of the target is empty
  bool docked_clear = true;        // some docked solution's links (and payload) miss the structure
  bool head_on = false;            // carrying: the face opposite the grip face docks to the structure
};
std::vector<OperatingCondition> operating_conditions(const ArmModel& arm, bool carrying);

}  // namespace cellsat
