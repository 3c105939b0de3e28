// Step motions checked against the body: every candidate transfer is swept with the
// collision layer and the one with the most clearance is kept (the paper's §IV-D picks
// among its five sampled trajectories; issue: clearance-picked transfers).
#include <cmath>
#include <exception>
#include <limits>
#include <new>
#include <string>
#include <utility>

#include "detail.hpp"

namespace cellsat {

namespace {

CheckedMotionResult checked_fail(MotionFailure f, std::string reason) {
  CheckedMotionResult r;
  r.failure = f;
  r.reason = std::move(reason);
  return r;
}

}  // namespace

CheckedMotionResult plan_checked_step_motion(const ArmModel& arm, const StepMotionRequest& req,
                                             const MotionScene& scene, const JointPlanOptions& options,
                                             std::uint64_t seed) {
  try {
    if (!scene.world) return checked_fail(MotionFailure::invalid_request, "the motion scene has no collision world");
    if (!scene.load_ids.empty() && scene.load_ids.size() != req.payload_world.size())
      return checked_fail(MotionFailure::invalid_request, "the scene names a different number of carried cells");
    JointPlanOptions opt = options;
    opt.scorer = {};  // scored below, once per candidate, keeping the sweep's contact
    MotionResult planned = plan_step_motion(arm, req, opt, seed);
    if (!planned) return checked_fail(planned.failure, std::move(planned.reason));
    JointMotion& jm = *planned.motion;

    ArmMotion m;
    m.arm = &arm;
    m.base_frame = site_frame(req.base_cell, req.base_face);
    m.base_cell = scene.base_cell;
    m.from_cell = scene.from_cell;
    m.to_cell = scene.to_cell;
    if (!req.payload_world.empty()) {
      const Payload in_end = payload_in_end(m.base_frame * forward_end(arm, req.start), req.payload_world);
      for (std::size_t i = 0; i < in_end.size(); ++i) {
        CarriedCell c;
        c.id = i < scene.load_ids.size() ? scene.load_ids[i] : "carried " + std::to_string(i);
        c.in_end = in_end[i];
        if (i < scene.load_meshes.size()) c.mesh = scene.load_meshes[i];
        m.load.push_back(std::move(c));
      }
    }

    CheckedMotion out;
    out.scores.assign(jm.candidates.size(), std::numeric_limits<double>::quiet_NaN());
    std::string first_contact;
    std::size_t best = jm.candidates.size();
    for (std::size_t i = 0; i < jm.candidates.size(); ++i) {
      const MotionCandidate& c = jm.candidates[i];
      m.rows = &c.rows;  // phases detected as the verifier detects them, so clearances agree
      const SweepResult sweep = check_sweep(*scene.world, m);
      if (sweep.contact) {
        if (first_contact.empty())
          first_contact = sweep.contact->what + " (candidate " + std::to_string(i) + ", t = " +
                          std::to_string(sweep.contact->time) + " s)";
        continue;
      }
      const double cl = motion_clearance(*scene.world, m).rows_min;
      out.scores[i] = cl;
      if (best == jm.candidates.size() || cl > out.scores[best] ||
          (cl == out.scores[best] && c.path_length < jm.candidates[best].path_length))
        best = i;
    }
    if (best == jm.candidates.size())
      return checked_fail(MotionFailure::collision, "every one of the " + std::to_string(jm.candidates.size()) +
                                                        " candidate motions collides; first: " + first_contact);
    jm.chosen = best;
    out.clearance = out.scores[best];
    out.motion = std::move(jm);
    CheckedMotionResult r;
    r.motion = std::move(out);
    return r;
  } catch (const std::bad_alloc&) {
    return checked_fail(MotionFailure::internal, "out of memory");
  } catch (const std::exception& e) {
    return checked_fail(MotionFailure::internal, std::string("joint planning failed: ") + e.what());
  } catch (...) {
    return checked_fail(MotionFailure::internal, "joint planning failed with an unknown error");
  }
}

}  // namespace cellsat
