// Internals of the joint layer shared by its source files (not installed).
#pragma once

#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "cellsat/joint.hpp"

namespace cellsat::joint_detail {

// Roll joints (θ1, θ5, whose range spans a full turn) at ±π are one posture: take the
// representative v + 2πk within the limits (1e-9) nearest to ref.
void lift_rolls(const ArmModel& arm, Joints& q, const Joints& ref);

// The IK solution of T_BE nearest to ref (Euclidean; the first of equals in inverse()'s
// order), roll joints lifted toward ref. When the target and z_E both lie on the base
// axis (θ1 free) the solutions with θ1 = ref's θ1 are offered as well, so that a straight
// line along the base axis keeps θ1.
std::optional<Joints> ik_near(const ArmModel& arm, const Eigen::Isometry3d& T_BE, const Joints& ref);

// The corners whose travel bounds every point's: the 8 of each link box, then the 8 of
// each carried cube (payload_corners: the cubes' corners in E's frame).
std::vector<Eigen::Vector3d> payload_corners(const Payload& payload);
void corners(const ArmModel& arm, const Joints& q, const std::vector<Eigen::Vector3d>& payload_corners_e,
             std::vector<Eigen::Vector3d>& out);
double travel(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b);

// The dock line of the docking solution `docked` (key `key`) at `to`, flown in (rows
// from the approach point to docked), as plan_motion builds it; nullopt when IK cannot
// follow the straight line (unreachable or discontinuous).
std::optional<JointTrajectory> dock_line(const ArmModel& arm, const RelativeSite& to, int key, const Joints& docked,
                                         const Payload& payload_in_end, const JointPlanOptions& opt);

// A motion planned up to its candidates' rows (plan_step_motion less the rows and the
// pick): `result` holds the candidates with their waypoints and path_length, rows empty;
// build_rows fills one. plan_checked_step_motion builds only the candidates it visits.
struct Lines;
struct DraftedMotion {
  DraftedMotion() = default;
  DraftedMotion(MotionResult failed) : result(std::move(failed)) {}  // NOLINT: a failure converts
  MotionResult result;
  std::shared_ptr<const Lines> lines;  // set on success
};
DraftedMotion draft_motion(const ArmModel& arm, const MotionRequest& req, const JointPlanOptions& opt,
                           std::uint64_t seed);
DraftedMotion draft_step_motion(const ArmModel& arm, const StepMotionRequest& req, const JointPlanOptions& opt,
                                std::uint64_t seed);
void build_rows(const ArmModel& arm, const Lines& lines, const JointPlanOptions& opt, MotionCandidate& c);

inline double max_abs(const Joints& v) { return v.cwiseAbs().maxCoeff(); }

}  // namespace cellsat::joint_detail
