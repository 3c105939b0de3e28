// The joint layer in world terms: sites as a plan writes them, payloads as world poses,
// and where a carry must dock.
#include <exception>
#include <new>

#include "detail.hpp"

namespace cellsat {

Payload payload_in_end(const Eigen::Isometry3d& end_world, const std::vector<Eigen::Isometry3d>& cells_world) {
  Payload out;
  out.reserve(cells_world.size());
  const Eigen::Isometry3d inv = end_world.inverse();
  for (const Eigen::Isometry3d& c : cells_world) out.push_back(inv * c);
  return out;
}

std::optional<CarryGoal> carry_goal(const Eigen::Isometry3d& end_start_world, const Eigen::Isometry3d& held_start,
                                    Vec3i at, const Rotation& orientation) {
  const Eigen::Isometry3d rigid = cell_pose(at, orientation) * held_start.inverse();
  const Eigen::Isometry3d end = rigid * end_start_world;
  const auto r = Rotation::nearest(end.linear(), 1e-6);
  if (!r) return std::nullopt;
  return CarryGoal{at, opposite(r->z()), r->matrix()};
}

namespace {

// The step in its base site's frame B (into `m`), or the failure that stops it first.
std::optional<MotionResult> relative_request(const ArmModel& arm, const StepMotionRequest& req, MotionRequest& m) {
  m.start = req.start;
  m.from = relative_site(req.base_cell, req.base_face, req.from_cell, req.from_face);
  m.to = relative_site(req.base_cell, req.base_face, req.to_cell, req.to_face);
  const Eigen::Isometry3d B = site_frame(req.base_cell, req.base_face);
  if (req.end_rotation) {
    const auto key = dock_key(m.to, B.linear().transpose() * *req.end_rotation);
    if (!key) {
      MotionResult r;
      r.failure = MotionFailure::invalid_request;
      r.reason = "the required end orientation does not dock at to (cell " + to_string(req.to_cell) + " face " +
                 std::string(to_string(req.to_face)) + ")";
      return r;
    }
    m.keys = static_cast<std::uint8_t>(1u << *key);
  }
  // A non-finite start is reported by the motion planner; the payload needs a finite one.
  if (!req.payload_world.empty() && req.start.allFinite())
    m.payload = payload_in_end(B * forward_end(arm, req.start), req.payload_world);
  return std::nullopt;
}

}  // namespace

MotionResult plan_step_motion(const ArmModel& arm, const StepMotionRequest& req, const JointPlanOptions& options,
                              std::uint64_t seed) {
  try {
    MotionRequest m;
    if (auto failed = relative_request(arm, req, m)) return std::move(*failed);
    return plan_motion(arm, m, options, seed);
  } catch (const std::bad_alloc&) {
    MotionResult r;
    r.failure = MotionFailure::internal;
    r.reason = "out of memory";
    return r;
  } catch (const std::exception& e) {
    MotionResult r;
    r.failure = MotionFailure::internal;
    r.reason = std::string("joint planning failed: ") + e.what();
    return r;
  }
}

// Throws what the drafting throws: plan_checked_step_motion, its only caller, catches it.
joint_detail::DraftedMotion joint_detail::draft_step_motion(const ArmModel& arm, const StepMotionRequest& req,
                                                            const JointPlanOptions& opt, std::uint64_t seed) {
  MotionRequest m;
  if (auto failed = relative_request(arm, req, m)) return std::move(*failed);
  return draft_motion(arm, m, opt, seed);
}

}  // namespace cellsat
