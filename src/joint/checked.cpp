// Step motions checked against the body: every candidate transfer is swept with the
// collision layer and the one with the most clearance is kept (the paper's §IV-D picks
// among its five sampled trajectories; issue: clearance-picked transfers).
#include <algorithm>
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

// The carried cells of a sweep: the scene's ids and meshes, placed in E's frame.
std::vector<CarriedCell> carried(const MotionScene& scene, const Payload& in_end) {
  std::vector<CarriedCell> out;
  for (std::size_t i = 0; i < in_end.size(); ++i) {
    CarriedCell c;
    c.id = i < scene.load_ids.size() ? scene.load_ids[i] : "carried " + std::to_string(i);
    c.in_end = in_end[i];
    if (i < scene.load_meshes.size()) c.mesh = scene.load_meshes[i];
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace

CheckedMotionResult plan_checked_step_motion(const ArmModel& arm, const StepMotionRequest& req,
                                             const MotionScene& scene, const JointPlanOptions& options,
                                             std::uint64_t seed) {
  try {
    if (!scene.world) return checked_fail(MotionFailure::invalid_request, "the motion scene has no collision world");
    if (!scene.load_ids.empty() && scene.load_ids.size() != req.payload_world.size())
      return checked_fail(MotionFailure::invalid_request, "the scene names a different number of carried cells");
    ArmMotion m;
    m.arm = &arm;
    m.base_frame = site_frame(req.base_cell, req.base_face);
    m.base_cell = scene.base_cell;
    m.from_cell = scene.from_cell;
    m.to_cell = scene.to_cell;
    if (!req.payload_world.empty()) {
      m.load = carried(scene, payload_in_end(m.base_frame * forward_end(arm, req.start), req.payload_world));
    }
    // A sweep of some rows alone, with explicit phases (the filters of the docking cells).
    const auto sweep_rows = [&](const JointTrajectory& rows, MotionPhases phases) {
      ArmMotion pm = m;
      pm.rows = &rows;
      pm.phases = phases;
      return check_sweep(*scene.world, pm);
    };

    JointPlanOptions opt = options;
    opt.scorer = {};  // scored below, once per candidate, keeping the sweep's contact
    // Every candidate ends with the target's dock phase: a docking solution whose dock phase
    // meets the body (a middle link through a neighbour, or the carried cell) is passed over
    // for the next one, so the step docks in a posture that can be reached at all.
    opt.dock_contact = [&](const JointTrajectory& dock_rows) -> std::optional<std::string> {
      const SweepResult s = sweep_rows(dock_rows, MotionPhases{0, 0});
      if (s.contact) return s.contact->what;
      return std::nullopt;
    };
    // Drafted: a candidate's rows are built when the pick visits it (first_free stops at
    // the first free one, most of a search's motions after one or two of the eight).
    joint_detail::DraftedMotion drafted = joint_detail::draft_step_motion(arm, req, opt, seed);
    MotionResult& planned = drafted.result;
    if (!planned) return checked_fail(planned.failure, std::move(planned.reason));
    JointMotion& jm = *planned.motion;
    const auto rowed = [&](std::size_t i) -> const MotionCandidate& {
      MotionCandidate& c = jm.candidates[i];
      if (c.rows.q.empty()) joint_detail::build_rows(arm, *drafted.lines, opt, c);
      return c;
    };

    // The separate phase is the same rows in every candidate (only transfers differ): when
    // it meets the body, every candidate does, and one sweep of it says so at once.
    JointTrajectory piece;
    {
      const MotionCandidate& c0 = rowed(0);
      const std::size_t last = c0.transfer_first;  // the straight rows, not the detected phase
      if (last >= 1 && last < c0.rows.q.size()) {
        piece.t.assign(c0.rows.t.begin(), c0.rows.t.begin() + static_cast<std::ptrdiff_t>(last + 1));
        piece.q.assign(c0.rows.q.begin(), c0.rows.q.begin() + static_cast<std::ptrdiff_t>(last + 1));
        const SweepResult s = sweep_rows(piece, MotionPhases{last, last + 1});
        if (s.contact) {
          CheckedMotionResult r = checked_fail(MotionFailure::collision,
                                               "every one of the " + std::to_string(jm.candidates.size()) +
                                                   " candidate motions collides in the separate phase they share: " +
                                                   s.contact->what);
          if (s.contact->cell != kNoWorldCell) r.stuck_on = scene.world->id(s.contact->cell);
          return r;
        }
      }
    }

    // The freest collision-free candidate, ties to the shorter transfer, then the lower
    // index. Candidates are visited in (transfer length, index) order, so a later one wins
    // only with a strictly larger clearance; its clearance (the least distance over the
    // rows outside separate and dock, each row measured on its own) is measured in pieces,
    // the transfer's two end rows first (every candidate shares them), and the candidate
    // is dropped as soon as a piece's least distance is no larger than the best so far:
    // then it cannot win. A dropped candidate is not swept either. The pick and its
    // clearance are exactly those of measuring every candidate in full.
    CheckedMotion out;
    const std::size_t n_cand = jm.candidates.size();
    out.scores.assign(n_cand, std::numeric_limits<double>::quiet_NaN());
    std::vector<std::size_t> order(n_cand);
    for (std::size_t i = 0; i < n_cand; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return jm.candidates[a].path_length < jm.candidates[b].path_length;
    });
    std::vector<std::string> contacts(n_cand);
    std::size_t best = n_cand;
    double best_score = -std::numeric_limits<double>::infinity();
    // The least distance over rows [first, last] of candidate c, alone.
    const auto piece_min = [&](const MotionCandidate& c, std::size_t first, std::size_t last) {
      piece.t.assign(c.rows.t.begin() + static_cast<std::ptrdiff_t>(first),
                     c.rows.t.begin() + static_cast<std::ptrdiff_t>(last + 1));
      piece.q.assign(c.rows.q.begin() + static_cast<std::ptrdiff_t>(first),
                     c.rows.q.begin() + static_cast<std::ptrdiff_t>(last + 1));
      ArmMotion pm = m;
      pm.rows = &piece;
      pm.phases = MotionPhases{0, last - first};
      return motion_clearance(*scene.world, pm, ClearanceMeasure::least_only).rows_min;
    };
    constexpr std::size_t kPiece = 16;
    SweepOptions lead;
    const bool first_free = options.pick == CandidatePick::first_free;
    for (std::size_t i : order) {
      if (first_free && best != n_cand) break;
      const MotionCandidate& c = rowed(i);
      m.rows = &c.rows;  // phases detected as the verifier detects them, so clearances agree
      m.phases.reset();
      const MotionPhases ph = motion_phases(m);
      const std::size_t lo = std::min(ph.separate_end, ph.dock_begin), hi = std::max(ph.separate_end, ph.dock_begin);
      const bool bounded = best != n_cand;
      double cl = first_free ? std::numeric_limits<double>::quiet_NaN() : std::numeric_limits<double>::infinity();
      if (bounded) {
        cl = std::min(piece_min(c, lo, lo), hi > lo ? piece_min(c, hi, hi) : cl);
        if (!(cl > best_score)) continue;
      }
      m.phases.reset();
      const SweepResult sweep = check_sweep(*scene.world, m, lead);
      if (sweep.contact) {
        lead.lead_body = sweep.contact_body;  // the next candidate likely meets the body there too
        contacts[i] = sweep.contact->what + " (candidate " + std::to_string(i) + ", t = " +
                      std::to_string(sweep.contact->time) + " s)";
        continue;
      }
      if (first_free) {
        // unmeasured: cl stays NaN
      } else if (!bounded) {
        cl = motion_clearance(*scene.world, m, ClearanceMeasure::least_only).rows_min;
      } else {
        for (std::size_t r = lo + 1; r < hi && cl > best_score; r += kPiece)
          cl = std::min(cl, piece_min(c, r, std::min(hi - 1, r + kPiece - 1)));
        if (!(cl > best_score)) continue;
      }
      out.scores[i] = cl;
      best = i;
      best_score = cl;
    }
    std::string first_contact;
    for (const std::string& w : contacts)
      if (!w.empty()) {
        first_contact = w;
        break;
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

bool landing_docks(const ArmModel& arm, const LandingRequest& req, const MotionScene& scene,
                   const JointPlanOptions& options, std::vector<std::string>* met) {
  try {
    if (!scene.world || (!scene.load_ids.empty() && scene.load_ids.size() != req.payload_landed.size())) return true;
    const Eigen::Isometry3d B = site_frame(req.base_cell, req.base_face);
    const RelativeSite to = relative_site(req.base_cell, req.base_face, req.to_cell, req.to_face);
    ArmMotion m;
    m.arm = &arm;
    m.base_frame = B;
    m.base_cell = scene.base_cell;
    m.from_cell = scene.from_cell;
    m.to_cell = scene.to_cell;
    m.phases = MotionPhases{0, 0};  // all dock phase, as plan_checked_step_motion sweeps it
    for (const DockChoice& ch : dock_choices(arm, to, kAnyKey, Joints::Zero())) {
      const Payload in_end = payload_in_end(B * dock_pose(to, ch.key), req.payload_landed);
      const std::optional<JointTrajectory> rows = joint_detail::dock_line(arm, to, ch.key, ch.q, in_end, options);
      if (!rows) continue;
      m.load = carried(scene, in_end);
      m.rows = &*rows;
      const SweepResult sweep = check_sweep(*scene.world, m);
      if (!sweep.contact) return true;
      if (met && sweep.contact->cell != kNoWorldCell) met->push_back(scene.world->id(sweep.contact->cell));
    }
    return false;
  } catch (...) {
    return true;
  }
}

}  // namespace cellsat
