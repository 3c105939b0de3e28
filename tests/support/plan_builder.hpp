// Test helpers that build valid plans by hand, in code: bodies and problems from cell
// lists (default catalog; no file readers), a small test-only inverse kinematics for
// planar targets, and a trajectory maker that turns docked joint vectors into dense,
// speed-limited joint rows. Independent of the library's planners (and of its own IK),
// so that the verifier is tested against plans nobody else computed.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cellsat/arm.hpp"
#include "cellsat/configuration.hpp"
#include "cellsat/plan.hpp"
#include "cellsat/problem.hpp"

namespace plan_builder {

using cellsat::Joints;

// ---- bodies and problems -----------------------------------------------------------

// A cell of a default-catalog type ("controller", "thruster", ...); throws on a bad name.
cellsat::Cell make_cell(const std::string& id, const std::string& type, cellsat::Vec3i at,
                        cellsat::Rotation orientation = {});
// A body of those cells (throws on duplicates), with the arm docked at `arm` if given.
cellsat::Configuration make_body(const std::vector<cellsat::Cell>& cells,
                                 std::optional<std::array<cellsat::Site, 2>> arm = std::nullopt);
// The expected configuration that `body` realises under `placement`: each cell c becomes
// an expected cell at p with placement.apply(p) == c.at and rotation * o == c's
// orientation. Ids are kept, or dropped (any cell of the type will do).
cellsat::Configuration expected_from(const cellsat::Configuration& body, const cellsat::Placement& placement,
                                     bool keep_ids = true);
cellsat::Problem make_problem(cellsat::Configuration initial, cellsat::Configuration expected,
                              cellsat::PlacementMode mode = cellsat::PlacementMode::free);

// ---- kinematics --------------------------------------------------------------------

// The world pose of the end E docked at a site: origin at the site centre, z_E = -face,
// x_E = x_axis (one of the face's in-face axes).
Eigen::Isometry3d docked_end(cellsat::Vec3i cell_at, cellsat::Dir face, cellsat::Dir x_axis);

// Every joint vector within the limits with forward_end(q) == T_BE (within 1e-7), for a
// target whose position and z_E lie in one plane through z_B (the arm's plane): θ1 turns
// that plane toward the target, θ2-θ4 solve the planar 3-link problem with the end
// pointing along z_E, θ5 turns x_E onto the target's x axis. Empty when unreachable.
std::vector<Joints> planar_ik(const cellsat::ArmModel& arm, const Eigen::Isometry3d& T_BE);

// The solution nearest to `ref` (sum of |Δq|); throws std::runtime_error when none.
Joints nearest_ik(const cellsat::ArmModel& arm, const Eigen::Isometry3d& T_BE, const Joints& ref);

// The largest displacement between two joint vectors of any point of the links and of
// the carried cells (poses in the end's frame), by the corners of their boxes.
double max_travel(const cellsat::ArmModel& arm, const Joints& a, const Joints& b,
                  const std::vector<Eigen::Isometry3d>& payload_in_end = {});

// Rows through the waypoints: each consecutive pair joined linearly in joint space,
// subdivided until no point moves more than `travel` between rows, timed so that every
// joint's average speed is at most `speed_fraction` of the limit (t[0] = 0).
cellsat::JointTrajectory make_trajectory(const cellsat::ArmModel& arm, const std::vector<Joints>& waypoints,
                                         const std::vector<Eigen::Isometry3d>& payload_in_end = {},
                                         double travel = 0.04, double speed_fraction = 0.9);

// ---- plans -------------------------------------------------------------------------

// Builds a plan step by step from an initial body (with its arm), keeping the body and
// the poses of both docked ends. Each motion: separate (straight out `approach` along
// the normal of the site left, by IK samples), transfer (linear in joint space), dock
// (straight in along the target's normal). Throws std::runtime_error when a target is
// out of reach.
class PlanBuilder {
 public:
  explicit PlanBuilder(const cellsat::Configuration& initial, cellsat::ArmModel arm = {});

  // The end at the other docked site moves to `to`, on a cell that stays.
  PlanBuilder& crawl(const cellsat::Site& base, const cellsat::Site& to);
  // Carries `cells` (the first is the one the moving end holds: the other docked site is
  // on it) so that it lands at `at` in `orientation`; the others move rigidly with it.
  // One cell is a carry, more a carry_group.
  PlanBuilder& carry(const cellsat::Site& base, const std::vector<std::string>& cells, cellsat::Vec3i at,
                     cellsat::Rotation orientation);
  // Sets the clearance of the last step (the verifier compares it with the real one).
  PlanBuilder& clearance(double c);
  // Sets the clearance of the last step to the collision layer's (motion_clearance over
  // the step's rows, against the body before the step without the moved cells).
  PlanBuilder& measured_clearance();
  // Extra rise of the moving end beyond the approach, along the normal of the site it
  // leaves (and of the site it docks at), for the next motion only, by IK rows every 0.05: a
  // waypoint that keeps the transfer clear of the body. 0 by default.
  PlanBuilder& lift(double separate_extra, double dock_extra = 0.0);

  // The body now, with the arm where it is docked now.
  cellsat::Configuration body() const;
  const std::array<cellsat::Site, 2>& docked() const { return docked_; }
  const std::vector<cellsat::Step>& steps() const { return steps_; }

  // The plan: steps so far, recounted stats, the problem's lower bound.
  cellsat::Plan plan(const cellsat::Problem& problem, const cellsat::Placement& placement = {},
                     const std::string& planner = "hand") const;

 private:
  void motion(cellsat::Step& st, int base_end, const Eigen::Isometry3d& end_to,
              const std::vector<Eigen::Isometry3d>& payload_in_end);
  cellsat::ArmModel arm_;
  std::shared_ptr<const cellsat::Catalog> catalog_;
  std::vector<cellsat::Cell> cells_;
  std::array<cellsat::Site, 2> docked_;
  std::array<Eigen::Isometry3d, 2> ends_;  // world poses of the ends docked at docked_[i]
  std::vector<cellsat::Step> steps_;
  std::vector<std::vector<cellsat::Cell>> before_;  // the body before each step
  double lift_ = 0.0, dock_lift_ = 0.0;
};

// Cell pose as a world isometry.
Eigen::Isometry3d pose_of(const cellsat::Cell& c);

}  // namespace plan_builder
