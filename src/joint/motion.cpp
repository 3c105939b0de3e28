// One motion: separate (straight out), transfer (quintic segments in joint space, direct
// or through seeded random via points), dock (straight in); timed to the joint limits and
// sampled densely. See docs/joint-planning.md.
#include <algorithm>
#include <cmath>
#include <exception>
#include <iterator>
#include <limits>
#include <mutex>
#include <new>
#include <string>
#include <unordered_map>
#include <utility>

#include "detail.hpp"

namespace cellsat {

std::string_view to_string(MotionFailure f) {
  switch (f) {
    case MotionFailure::none: return "none";
    case MotionFailure::invalid_request: return "invalid request";
    case MotionFailure::start_not_docked: return "start not docked";
    case MotionFailure::no_target_ik: return "no target IK";
    case MotionFailure::separate_unreachable: return "separate unreachable";
    case MotionFailure::separate_discontinuous: return "separate discontinuous";
    case MotionFailure::dock_unreachable: return "dock unreachable";
    case MotionFailure::dock_discontinuous: return "dock discontinuous";
    case MotionFailure::scorer_failed: return "scorer failed";
    case MotionFailure::collision: return "collision";
    case MotionFailure::dock_collision: return "dock collision";
    case MotionFailure::internal: return "internal";
  }
  return "unknown";
}

namespace {

using joint_detail::max_abs;

std::string num(double v) {
  // Plain formatting without iostreams: enough digits for a reason string.
  std::string s = std::to_string(v);
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

std::string site_text(const RelativeSite& s) {
  return "cell " + to_string(s.cell) + " face " + std::string(to_string(s.face)) + " (base frame)";
}

MotionResult fail(MotionFailure f, std::string reason) {
  MotionResult r;
  r.failure = f;
  r.reason = std::move(reason);
  return r;
}

// A uniform double in [0, 1) from 53 bits of the engine: the same on every platform
// (std::uniform_real_distribution is not specified bit for bit).
double unit_draw(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// The next trial step of a row search, from how much of its budget the last trial used
// (`used` = the larger of travel/row_travel and joint step/max_joint_step): aim at 90% of
// the budget, assuming travel grows about linearly with the step, within [¼, 2]×.
double next_step(double h, double used) {
  const double f = used > 0.0 ? 0.9 / used : 2.0;
  return h * std::clamp(f, 0.25, 2.0);
}

// ---- the straight phases ---------------------------------------------------------------

// Rows of a straight phase: the end moves from `docked` (s = 0) by s·approach along
// `normal`, orientation fixed, with s = septic_blend(τ); rows at increasing τ, q[0] given.
struct Straight {
  std::vector<double> tau;
  std::vector<Joints> q;
  double duration = 0.0;
};

enum class LineError { none, unreachable, discontinuous };

struct StraightOutcome {
  Straight phase;
  LineError error = LineError::none;
  double at = 0.0;            // distance along the line where it failed
  Joints last = Joints::Zero();  // the last posture reached before the failure
};

// Why IK lost continuity after posture q: the joint nearest to its limit, when one is
// within 0.05 rad of it, else a singularity.
std::string why_discontinuous(const ArmModel& arm, const Joints& q) {
  int worst = -1;
  double gap = 0.05, limit = 0.0;
  for (int j = 0; j < 5; ++j)
    for (double l : {arm.lower[j], arm.upper[j]})
      if (std::abs(q[j] - l) < gap) {
        gap = std::abs(q[j] - l);
        worst = j;
        limit = l;
      }
  if (worst < 0) return "a singularity on the straight line";
  return "joint " + std::to_string(worst + 1) + " reaches its limit " + num(limit) + " rad on the straight line";
}

Eigen::Isometry3d along(const Eigen::Isometry3d& docked, const Eigen::Vector3d& normal, double distance) {
  Eigen::Isometry3d p = docked;
  p.translation() += distance * normal;
  return p;
}

// The duration of a rest-to-rest straight phase: joint rates from IK on a uniform grid in s
// (finite differences), combined with the blend's s'(τ), s''(τ) pointwise:
//   |q̇| = |f'(s)| s'(τ) / T,   |q̈| ≤ (|f''(s)| s'(τ)² + |f'(s)| |s''(τ)|) / T².
StraightOutcome straight_duration(const ArmModel& arm, const Eigen::Isometry3d& docked, const Eigen::Vector3d& normal,
                                  const Joints& q0, const JointPlanOptions& opt, StraightOutcome out) {
  const int n = opt.timing_samples;
  const double h = 1.0 / n;
  // IK on the grid, each sample nearest to the rows interpolated linearly in s there, so
  // that the grid follows the rows' branch (two branches meet at a stretched elbow).
  const Straight& rows = out.phase;
  std::vector<Joints> f(static_cast<std::size_t>(n + 1));
  f[0] = q0;
  std::size_t r = 0;
  for (int k = 1; k <= n; ++k) {
    const double s = k == n ? 1.0 : k * h;
    while (r + 2 < rows.tau.size() && septic_blend(rows.tau[r + 1]) < s) ++r;
    const double s0 = septic_blend(rows.tau[r]), s1 = septic_blend(rows.tau[r + 1]);
    const double w = s1 > s0 ? std::clamp((s - s0) / (s1 - s0), 0.0, 1.0) : 1.0;
    const Joints ref = rows.q[r] + w * (rows.q[r + 1] - rows.q[r]);
    const double d = arm.approach * s;
    const auto q = joint_detail::ik_near(arm, along(docked, normal, d), ref);
    if (!q) return StraightOutcome{{}, LineError::unreachable, d, ref};
    if (max_abs(*q - ref) > opt.max_joint_step) return StraightOutcome{{}, LineError::discontinuous, d, ref};
    f[static_cast<std::size_t>(k)] = *q;
  }
  std::vector<Joints> d1(f.size()), d2(f.size());
  for (int k = 0; k <= n; ++k) {
    const auto K = static_cast<std::size_t>(k);
    if (k == 0) {
      d1[K] = (-3.0 * f[0] + 4.0 * f[1] - f[2]) / (2.0 * h);
      d2[K] = (2.0 * f[0] - 5.0 * f[1] + 4.0 * f[2] - f[3]) / (h * h);
    } else if (k == n) {
      d1[K] = (3.0 * f[K] - 4.0 * f[K - 1] + f[K - 2]) / (2.0 * h);
      d2[K] = (2.0 * f[K] - 5.0 * f[K - 1] + 4.0 * f[K - 2] - f[K - 3]) / (h * h);
    } else {
      d1[K] = (f[K + 1] - f[K - 1]) / (2.0 * h);
      d2[K] = (f[K + 1] - 2.0 * f[K] + f[K - 1]) / (h * h);
    }
  }
  double need = 0.0;  // the least duration, before the safety factor
  const int m = 8 * n;
  for (int i = 0; i <= m; ++i) {
    const double tau = static_cast<double>(i) / m;
    const double s = septic_blend(tau), v = septic_blend_d1(tau), a = std::abs(septic_blend_d2(tau));
    const auto k = static_cast<std::size_t>(std::min(n - 1, static_cast<int>(std::floor(s * n))));
    for (int j = 0; j < 5; ++j) {
      // The larger of the two grid nodes around s: a local bound, not an interpolation.
      const double F1 = std::max(std::abs(d1[k][j]), std::abs(d1[k + 1][j]));
      const double F2 = std::max(std::abs(d2[k][j]), std::abs(d2[k + 1][j]));
      need = std::max({need, F1 * v / arm.max_speed, std::sqrt((F2 * v * v + F1 * a) / arm.max_accel)});
    }
  }
  out.phase.duration = need * opt.timing_safety;
  return out;
}

StraightOutcome compute_straight_phase(const ArmModel& arm, const Eigen::Isometry3d& docked,
                                       const Eigen::Vector3d& normal, const Joints& q0,
                                       const std::vector<Eigen::Vector3d>& pc, const JointPlanOptions& opt) {
  StraightOutcome out;
  out.phase.tau.push_back(0.0);
  out.phase.q.push_back(q0);
  if (!(arm.approach > 0.0)) return out;
  std::vector<Eigen::Vector3d> ca, cb;
  joint_detail::corners(arm, q0, pc, ca);
  double tau = 0.0, h = 0.25;
  Joints q = q0;
  while (tau < 1.0) {
    const double tb = (1.0 - tau <= h) ? 1.0 : tau + h;
    const double d = arm.approach * septic_blend(tb);
    const auto qb = joint_detail::ik_near(arm, along(docked, normal, d), q);
    if (!qb) return StraightOutcome{{}, LineError::unreachable, d, q};
    joint_detail::corners(arm, *qb, pc, cb);
    const double used =
        std::max(joint_detail::travel(ca, cb) / opt.row_travel, max_abs(*qb - q) / opt.max_joint_step);
    if (used > 1.0) {
      h = std::min(0.5 * h, next_step(h, used));
      if (h < opt.min_step) return StraightOutcome{{}, LineError::discontinuous, d, q};
      continue;
    }
    tau = tb;
    q = *qb;
    ca.swap(cb);
    out.phase.tau.push_back(tau);
    out.phase.q.push_back(q);
    h = std::min(0.25, next_step(h, used));
  }
  return straight_duration(arm, docked, normal, q0, opt, std::move(out));
}

// Everything a straight phase is computed from, as bytes: equal keys, equal phases.
std::string straight_key(const ArmModel& arm, const Eigen::Isometry3d& docked, const Eigen::Vector3d& normal,
                         const Joints& q0, const std::vector<Eigen::Vector3d>& pc, const JointPlanOptions& opt) {
  std::string k;
  k.reserve(sizeof(double) * (48 + 3 * pc.size()));
  const auto put = [&k](const double* p, std::size_t n) {
    k.append(reinterpret_cast<const char*>(p), n * sizeof(double));
  };
  const double scalars[] = {arm.link_width,     arm.approach,       arm.max_speed,
                            arm.max_accel,      opt.row_travel,     opt.max_joint_step,
                            opt.min_step,       opt.timing_safety,  static_cast<double>(opt.timing_samples)};
  put(scalars, std::size(scalars));
  put(arm.link_lengths.data(), arm.link_lengths.size());
  put(arm.lower.data(), 5);
  put(arm.upper.data(), 5);
  put(docked.matrix().data(), 16);
  put(normal.data(), 3);
  put(q0.data(), 5);
  for (const Eigen::Vector3d& c : pc) put(c.data(), 3);
  return k;
}

StraightOutcome straight_phase(const ArmModel& arm, const Eigen::Isometry3d& docked, const Eigen::Vector3d& normal,
                               const Joints& q0, const std::vector<Eigen::Vector3d>& pc, const JointPlanOptions& opt);

// ---- the transfer --------------------------------------------------------------------

// Rows of one rest-to-rest quintic segment a → b at τ in (0, 1] (τ = 0 is a's row, which
// the caller already has), dense for the links and the payload.
void segment_rows(const ArmModel& arm, const Joints& a, const Joints& b, const std::vector<Eigen::Vector3d>& pc,
                  const JointPlanOptions& opt, std::vector<double>& taus, std::vector<Joints>& qs) {
  const Joints delta = b - a;
  std::vector<Eigen::Vector3d> ca, cb;
  joint_detail::corners(arm, a, pc, ca);
  double tau = 0.0, h = 1.0 / 16.0;
  Joints q = a;
  while (tau < 1.0) {
    const double tb = (1.0 - tau <= h) ? 1.0 : tau + h;
    const Joints qb = tb == 1.0 ? b : Joints(a + delta * quintic_blend(tb));
    joint_detail::corners(arm, qb, pc, cb);
    // A straight joint line is continuous: only density decides (min_step is a backstop
    // against non-finite input, not a failure).
    const double used =
        std::max(joint_detail::travel(ca, cb) / opt.row_travel, max_abs(qb - q) / opt.max_joint_step);
    if (used > 1.0 && h > opt.min_step) {
      h = std::min(0.5 * h, next_step(h, used));
      continue;
    }
    tau = tb;
    q = qb;
    ca.swap(cb);
    taus.push_back(tau);
    qs.push_back(q);
    h = std::min(0.25, next_step(h, used));
  }
}

Joints clamp_to_limits(const ArmModel& arm, Joints q) {
  for (int j = 0; j < 5; ++j) q[j] = std::clamp(q[j], arm.lower[j], arm.upper[j]);
  return q;
}

// The row-level check: average speed between rows and second divided differences (which
// equal q̈ at some instant for a C² motion) within the limits, up to rounding noise.
// Returns the factor by which time must stretch (1 when within).
double row_time_factor(const ArmModel& arm, const JointTrajectory& tr) {
  double factor = 1.0;
  const std::size_t n = tr.q.size();
  for (std::size_t r = 0; r + 1 < n; ++r) {
    const double dt = tr.t[r + 1] - tr.t[r];
    const double v = max_abs(tr.q[r + 1] - tr.q[r]) / dt;
    factor = std::max(factor, v / arm.max_speed);
  }
  for (std::size_t r = 1; r + 1 < n; ++r) {
    const double h1 = tr.t[r] - tr.t[r - 1], h2 = tr.t[r + 1] - tr.t[r];
    const Joints dd = 2.0 * ((tr.q[r + 1] - tr.q[r]) / h2 - (tr.q[r] - tr.q[r - 1]) / h1) / (h1 + h2);
    const double scale = std::max({max_abs(tr.q[r - 1]), max_abs(tr.q[r]), max_abs(tr.q[r + 1]), 1.0});
    const double noise = 16.0 * std::numeric_limits<double>::epsilon() * scale / (h1 * h2);
    const double a = max_abs(dd) - noise;
    if (a > arm.max_accel) factor = std::max(factor, std::sqrt(a / arm.max_accel));
  }
  return factor;
}

std::optional<std::string> check_options(const ArmModel& arm, const JointPlanOptions& o) {
  auto finite_pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!finite_pos(arm.max_speed) || !finite_pos(arm.max_accel))
    return "the arm's max_speed and max_accel must be positive and finite";
  if (!std::isfinite(arm.approach) || arm.approach < 0.0) return "the arm's approach must be finite and >= 0";
  if (!(arm.lower.array() <= arm.upper.array()).all() || !arm.lower.allFinite() || !arm.upper.allFinite())
    return "the arm's joint limits must be finite with lower <= upper";
  if (o.candidates < 0 || o.candidates > 10000) return "options.candidates must be in [0, 10000]";
  if (o.via_points < 1 || o.via_points > 1000) return "options.via_points must be in [1, 1000]";
  if (o.lift_heights.size() > 100) return "options.lift_heights may hold at most 100 heights";
  for (double h : o.lift_heights)
    if (!std::isfinite(h) || h <= 0.0 || h > 100.0) return "options.lift_heights must be in (0, 100]";
  if (!std::isfinite(o.lift_spacing) || o.lift_spacing < 0.01) return "options.lift_spacing must be finite and >= 0.01";
  if (!std::isfinite(o.via_spread) || o.via_spread < 0.0) return "options.via_spread must be finite and >= 0";
  if (!finite_pos(o.row_travel)) return "options.row_travel must be positive";
  if (!finite_pos(o.max_joint_step)) return "options.max_joint_step must be positive";
  if (!finite_pos(o.min_step) || o.min_step > 0.25) return "options.min_step must be in (0, 0.25]";
  if (!std::isfinite(o.timing_safety) || o.timing_safety < 1.0) return "options.timing_safety must be >= 1";
  if (o.timing_samples < 4 || o.timing_samples > 100000) return "options.timing_samples must be in [4, 100000]";
  return std::nullopt;
}

// The docked key at `site` of an end pose in B, when it docks there within tol.
std::optional<int> docked_key(const RelativeSite& site, const Eigen::Isometry3d& end, double tol) {
  for (int k = 0; k < 4; ++k) {
    const Eigen::Isometry3d d = dock_pose(site, k);
    if ((d.translation() - end.translation()).cwiseAbs().maxCoeff() <= tol &&
        (d.linear() - end.linear()).cwiseAbs().maxCoeff() <= tol)
      return k;
  }
  return std::nullopt;
}

// A candidate drafted: its transfer's waypoints and joint-space length, no rows yet.
MotionCandidate drafted(std::vector<Joints> waypoints) {
  MotionCandidate c;
  for (std::size_t w = 0; w + 1 < waypoints.size(); ++w) c.path_length += (waypoints[w + 1] - waypoints[w]).norm();
  c.waypoints = std::move(waypoints);
  return c;
}

// A drafted candidate's rows: separate, the transfer's quintic segments, dock, timed.
void assemble(const ArmModel& arm, const Straight& sep, const Straight& dock, const std::vector<Eigen::Vector3d>& pc,
              const JointPlanOptions& opt, MotionCandidate& c) {
  const std::vector<Joints>& waypoints = c.waypoints;
  JointTrajectory& tr = c.rows;
  for (std::size_t i = 0; i < sep.tau.size(); ++i) {
    tr.t.push_back(sep.duration * sep.tau[i]);
    tr.q.push_back(sep.q[i]);
  }
  double now = tr.t.back();
  c.transfer_first = tr.q.size() - 1;
  c.waypoint_times.push_back(now);
  for (std::size_t w = 0; w + 1 < waypoints.size(); ++w) {
    const double T = quintic_duration(arm, waypoints[w + 1] - waypoints[w]) * (1.0 + 1e-12);
    if (T > 0.0) {
      std::vector<double> taus;
      std::vector<Joints> qs;
      segment_rows(arm, waypoints[w], waypoints[w + 1], pc, opt, taus, qs);
      for (std::size_t i = 0; i < taus.size(); ++i) {
        tr.t.push_back(now + T * taus[i]);
        tr.q.push_back(qs[i]);
      }
      now += T;
      tr.t.back() = now;
    }
    c.waypoint_times.push_back(now);
  }
  c.dock_first = tr.q.size() - 1;
  // The dock phase was computed outward from the docked target; play it backwards. Its
  // first row (τ = 1, the approach pose) is the transfer's last.
  for (std::size_t i = dock.tau.size() - 1; i-- > 0;) {
    tr.t.push_back(now + dock.duration * (1.0 - dock.tau[i]));
    tr.q.push_back(dock.q[i]);
  }
  if (tr.q.size() < 2) {  // a motionless step (approach 0, back where it started)
    tr.t.push_back(0.1);
    tr.q.push_back(tr.q.back());
  }
  const double f = row_time_factor(arm, tr);
  if (f > 1.0 + 1e-9) {
    c.time_scale = f * (1.0 + 1e-9);
    for (double& t : tr.t) t *= c.time_scale;
    for (double& t : c.waypoint_times) t *= c.time_scale;
  }
}

// A dock phase's rows in the order the arm flies them: from the approach point in to the
// docked posture (straight_phase builds them outward from the docked end).
JointTrajectory flown(const Straight& phase) {
  JointTrajectory out;
  for (std::size_t i = phase.tau.size(); i-- > 0;) {
    out.t.push_back(phase.duration * (1.0 - phase.tau[i]));
    out.q.push_back(phase.q[i]);
  }
  return out;
}

}  // namespace

// What a drafted motion's rows are built from.
struct joint_detail::Lines {
  Straight sep, dock;
  std::vector<Eigen::Vector3d> pc;
};

void joint_detail::build_rows(const ArmModel& arm, const Lines& lines, const JointPlanOptions& opt,
                              MotionCandidate& c) {
  assemble(arm, lines.sep, lines.dock, lines.pc, opt, c);
}

namespace {

// The motion up to its candidates' rows: the separate phase, the target and its dock phase,
// every candidate's waypoints (the random draws in their order).
joint_detail::DraftedMotion draft(const ArmModel& arm, const MotionRequest& req, const JointPlanOptions& opt,
                                  std::mt19937_64& rng) {
  if (auto why = check_options(arm, opt)) return fail(MotionFailure::invalid_request, *why);
  if (!req.start.allFinite()) return fail(MotionFailure::invalid_request, "the start joints are not finite");
  if (!arm.within_limits(req.start))
    return fail(MotionFailure::invalid_request, "the start joints are outside the joint limits");
  for (const Eigen::Isometry3d& p : req.payload)
    if (!p.matrix().allFinite()) return fail(MotionFailure::invalid_request, "a payload pose is not finite");
  if ((req.keys & kAnyKey) == 0) return fail(MotionFailure::invalid_request, "no docking key is allowed at to");

  const auto start_key = docked_key(req.from, forward_end(arm, req.start), 1e-6);
  if (!start_key)
    return fail(MotionFailure::start_not_docked,
                "the start joints do not dock the moving end at from " + site_text(req.from));
  const std::vector<Eigen::Vector3d> pc = joint_detail::payload_corners(req.payload);

  // 1. Separate: straight out along from's normal.
  const Eigen::Vector3d n_from = unit(req.from.face).cast(), n_to = unit(req.to.face).cast();
  StraightOutcome sep = straight_phase(arm, dock_pose(req.from, *start_key), n_from, req.start, pc, opt);
  if (sep.error == LineError::unreachable)
    return fail(MotionFailure::separate_unreachable,
                "separate: no IK solution within the joint limits " + num(sep.at) + " out from " +
                    site_text(req.from));
  if (sep.error == LineError::discontinuous)
    return fail(MotionFailure::separate_discontinuous,
                "separate: IK loses continuity " + num(sep.at) + " out from " + site_text(req.from) + " (" +
                    why_discontinuous(arm, sep.last) + ")");

  // 2. The target: the docking solutions nearest the start first, the first whose dock
  // line is reachable and continuous.
  const std::vector<DockChoice> choices = dock_choices(arm, req.to, req.keys, req.start);
  if (choices.empty())
    return fail(MotionFailure::no_target_ik,
                "no IK solution within the joint limits docks at to " + site_text(req.to) +
                    (req.keys == kAnyKey ? "" : " with the allowed keys"));
  StraightOutcome dock;
  const DockChoice* target = nullptr;
  MotionResult first_failure;
  std::string dock_contact;  // the nearest solution's contact, when the options check dock phases
  for (const DockChoice& ch : choices) {
    StraightOutcome d = straight_phase(arm, dock_pose(req.to, ch.key), n_to, ch.q, pc, opt);
    if (d.error == LineError::none && opt.dock_contact) {
      if (auto contact = opt.dock_contact(flown(d.phase))) {
        if (dock_contact.empty()) dock_contact = *contact;
        continue;
      }
    }
    if (d.error == LineError::none) {
      dock = std::move(d);
      target = &ch;
      break;
    }
    if (first_failure.failure == MotionFailure::none)
      first_failure =
          d.error == LineError::unreachable
              ? fail(MotionFailure::dock_unreachable, "dock: no IK solution within the joint limits " + num(d.at) +
                                                          " out from " + site_text(req.to))
              : fail(MotionFailure::dock_discontinuous,
                     "dock: IK loses continuity " + num(d.at) + " out from " + site_text(req.to) + " (" +
                         why_discontinuous(arm, d.last) + ")");
  }
  if (!target) {
    if (!dock_contact.empty())
      return fail(MotionFailure::dock_collision, "the dock phase meets the body for every one of the " +
                                                std::to_string(choices.size()) +
                                                " docking solutions at to " + site_text(req.to) +
                                                " whose dock line is reachable; the nearest: " + dock_contact);
    first_failure.reason += " (for the nearest of " + std::to_string(choices.size()) +
                            " target solutions; every one fails)";
    return first_failure;
  }

  // 3. Transfer candidates: direct, then K through random via points.
  JointMotion motion;
  motion.target = target->q;
  motion.target_key = target->key;
  motion.separate_duration = sep.phase.duration;
  motion.dock_duration = dock.phase.duration;
  const Joints qa = sep.phase.q.back(), qb = dock.phase.q.back();
  motion.candidates.push_back(drafted({qa, qb}));
  const bool carrying = !req.payload.empty();
  for (int c = 0; c < opt.candidates; ++c) {
    std::vector<Joints> way{qa};
    for (int v = 1; v <= opt.via_points; ++v) {
      Joints q = qa + (qb - qa) * (static_cast<double>(v) / (opt.via_points + 1));
      for (int j = 0; j < 5; ++j) {
        const double u = 2.0 * unit_draw(rng) - 1.0;  // drawn for every joint, used or not
        if (j < 4 || carrying) q[j] += opt.via_spread * u;
      }
      way.push_back(clamp_to_limits(arm, q));
    }
    way.push_back(qb);
    motion.candidates.push_back(drafted(std::move(way)));
  }
  // Lift candidates: on from's normal line out to h beyond the approach, across, and in
  // along to's normal line. The lines are followed through via points at most
  // lift_spacing apart (IK nearest the previous one), so the joint-space segments between
  // them stay close to the lines; a line stops at its last reachable via point.
  const Eigen::Isometry3d from_docked = dock_pose(req.from, *start_key), to_docked = dock_pose(req.to, target->key);
  auto line = [&](const Eigen::Isometry3d& docked, const Eigen::Vector3d& n, const Joints& q0, double h) {
    std::vector<Joints> out;
    const int steps = std::max(1, static_cast<int>(std::ceil(h / opt.lift_spacing - 1e-9)));
    Joints prev = q0;
    for (int k = 1; k <= steps; ++k) {
      const auto q = joint_detail::ik_near(arm, along(docked, n, arm.approach + h * k / steps), prev);
      if (!q) break;
      out.push_back(*q);
      prev = *q;
    }
    return out;
  };
  for (double h : opt.lift_heights) {
    const std::vector<Joints> up = line(from_docked, n_from, qa, h), down = line(to_docked, n_to, qb, h);
    if (up.empty() && down.empty()) continue;  // no lift pose is reachable: the direct candidate covers it
    std::vector<Joints> way{qa};
    way.insert(way.end(), up.begin(), up.end());
    way.insert(way.end(), down.rbegin(), down.rend());
    way.push_back(qb);
    motion.candidates.push_back(drafted(std::move(way)));
  }
  joint_detail::DraftedMotion r;
  r.result.motion = std::move(motion);
  auto lines = std::make_shared<joint_detail::Lines>();
  lines->sep = std::move(sep.phase);
  lines->dock = std::move(dock.phase);
  lines->pc = pc;
  r.lines = std::move(lines);
  return r;
}

MotionResult plan_motion_impl(const ArmModel& arm, const MotionRequest& req, const JointPlanOptions& opt,
                              std::mt19937_64& rng) {
  joint_detail::DraftedMotion d = draft(arm, req, opt, rng);
  if (!d.result) return std::move(d.result);
  JointMotion& motion = *d.result.motion;
  for (MotionCandidate& c : motion.candidates) joint_detail::build_rows(arm, *d.lines, opt, c);
  const auto pick = pick_candidate(motion.candidates, opt.scorer);
  if (!pick) return fail(MotionFailure::scorer_failed, "the candidate scorer threw");
  motion.chosen = *pick;
  return std::move(d.result);
}

}  // namespace

class StraightCache {
 public:
  explicit StraightCache(std::size_t max_lines) : max_(std::max<std::size_t>(max_lines, 1)) {}
  std::optional<StraightOutcome> find(const std::string& key) {
    const std::lock_guard<std::mutex> lock(m_);
    ++lookups_;
    const auto it = lines_.find(key);
    if (it == lines_.end()) return std::nullopt;
    ++hits_;
    return it->second;
  }
  void keep(std::string key, const StraightOutcome& line) {
    const std::lock_guard<std::mutex> lock(m_);
    if (lines_.size() >= max_) lines_.clear();
    lines_.emplace(std::move(key), line);
  }
  StraightCacheStats stats() const {
    const std::lock_guard<std::mutex> lock(m_);
    return StraightCacheStats{lookups_, hits_, lines_.size()};
  }

 private:
  mutable std::mutex m_;
  std::size_t max_;
  std::unordered_map<std::string, StraightOutcome> lines_;
  std::size_t lookups_ = 0, hits_ = 0;
};

std::shared_ptr<StraightCache> make_straight_cache(std::size_t max_lines) {
  return std::make_shared<StraightCache>(max_lines);
}

StraightCacheStats straight_cache_stats(const StraightCache& cache) { return cache.stats(); }

namespace {

StraightOutcome straight_phase(const ArmModel& arm, const Eigen::Isometry3d& docked, const Eigen::Vector3d& normal,
                               const Joints& q0, const std::vector<Eigen::Vector3d>& pc, const JointPlanOptions& opt) {
  if (!opt.straight_cache) return compute_straight_phase(arm, docked, normal, q0, pc, opt);
  std::string key = straight_key(arm, docked, normal, q0, pc, opt);
  if (auto line = opt.straight_cache->find(key)) return std::move(*line);
  StraightOutcome line = compute_straight_phase(arm, docked, normal, q0, pc, opt);
  opt.straight_cache->keep(std::move(key), line);
  return line;
}

}  // namespace

joint_detail::DraftedMotion joint_detail::draft_motion(const ArmModel& arm, const MotionRequest& req,
                                                       const JointPlanOptions& opt, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return draft(arm, req, opt, rng);
}

std::optional<JointTrajectory> joint_detail::dock_line(const ArmModel& arm, const RelativeSite& to, int key,
                                                       const Joints& docked, const Payload& payload_in_end,
                                                       const JointPlanOptions& opt) {
  const StraightOutcome d = straight_phase(arm, dock_pose(to, key), unit(to.face).cast(), docked,
                                           joint_detail::payload_corners(payload_in_end), opt);
  if (d.error != LineError::none) return std::nullopt;
  return flown(d.phase);
}

Joints transfer_at(const MotionCandidate& c, double t) {
  if (c.waypoints.empty()) return c.rows.q.empty() ? Joints::Zero() : c.rows.q.front();
  if (c.waypoints.size() == 1 || c.waypoint_times.size() != c.waypoints.size()) return c.waypoints.front();
  if (t <= c.waypoint_times.front()) return c.waypoints.front();
  for (std::size_t i = 0; i + 1 < c.waypoints.size(); ++i) {
    const double t0 = c.waypoint_times[i], t1 = c.waypoint_times[i + 1];
    if (t > t1) continue;
    if (t1 <= t0) return c.waypoints[i + 1];
    return c.waypoints[i] + (c.waypoints[i + 1] - c.waypoints[i]) * quintic_blend((t - t0) / (t1 - t0));
  }
  return c.waypoints.back();
}

std::optional<std::size_t> pick_candidate(const std::vector<MotionCandidate>& candidates,
                                          const CandidateScorer& scorer) {
  if (candidates.empty()) return std::nullopt;
  try {
    std::size_t best = 0;
    double best_score = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      double s = 0.0;
      if (scorer) {
        s = scorer(candidates[i]);
        if (std::isnan(s)) s = -std::numeric_limits<double>::infinity();
      }
      const bool better = i == 0 || s > best_score ||
                          (s == best_score && candidates[i].path_length < candidates[best].path_length);
      if (better) {
        best = i;
        best_score = s;
      }
    }
    return best;
  } catch (...) {
    return std::nullopt;
  }
}

MotionFailure separate_failure(const ArmModel& arm, const RelativeSite& from, const Joints& start,
                               const JointPlanOptions& opt) {
  try {
    if (check_options(arm, opt) || !start.allFinite() || !arm.within_limits(start)) return MotionFailure::invalid_request;
    const auto key = docked_key(from, forward_end(arm, start), 1e-6);
    if (!key) return MotionFailure::start_not_docked;
    const StraightOutcome sep = straight_phase(arm, dock_pose(from, *key), unit(from.face).cast(), start, {}, opt);
    if (sep.error == LineError::unreachable) return MotionFailure::separate_unreachable;
    if (sep.error == LineError::discontinuous) return MotionFailure::separate_discontinuous;
    return MotionFailure::none;
  } catch (...) {
    return MotionFailure::internal;
  }
}

MotionResult plan_motion(const ArmModel& arm, const MotionRequest& request, const JointPlanOptions& options,
                         std::mt19937_64& rng) {
  try {
    return plan_motion_impl(arm, request, options, rng);
  } catch (const std::bad_alloc&) {
    return fail(MotionFailure::internal, "out of memory");
  } catch (const std::exception& e) {
    return fail(MotionFailure::internal, std::string("joint planning failed: ") + e.what());
  } catch (...) {
    return fail(MotionFailure::internal, "joint planning failed with an unknown error");
  }
}

MotionResult plan_motion(const ArmModel& arm, const MotionRequest& request, const JointPlanOptions& options,
                         std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return plan_motion(arm, request, options, rng);
}

}  // namespace cellsat
