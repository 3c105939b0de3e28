// The joint layer (DESIGN §5, the paper's §IV-D): laws of the planned motions over many
// seeded random cases on an unobstructed lattice (joint limits, docking at both ends,
// straight separate and dock phases, row density for links and payloads, timing within
// the speed and acceleration limits, quintic segments at rest at their ends, determinism),
// the failure reasons, and plans assembled from these motions passing cellsat::verify.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "cellsat/joint.hpp"
#include "cellsat/verify.hpp"
#include "support/args.hpp"
#include "support/plan_builder.hpp"

namespace {

using namespace cellsat;

const ArmModel& arm() {
  static const ArmModel a;
  return a;
}

const ReachTable& reach() {
  static const ReachTable t(arm());
  return t;
}

// ---- random cases ------------------------------------------------------------------

struct Case {
  Vec3i base_cell;
  Dir base_face = Dir::pz;
  MotionRequest request;
  std::uint64_t seed = 0;
  std::string what;  // for messages
};

Dir random_dir(std::mt19937_64& rng) { return kDirs[rng() % 6]; }

// A random base site in the world, a random reachable `from` with a random docked start
// among its IK solutions, a random reachable target, and (two cases in three) a payload:
// one cell held by its grip face, or a rigid group of two or three.
Case random_case(std::mt19937_64& rng) {
  Case c;
  c.base_cell = Vec3i{static_cast<std::int64_t>(rng() % 41) - 20, static_cast<std::int64_t>(rng() % 41) - 20,
                      static_cast<std::int64_t>(rng() % 41) - 20};
  c.base_face = random_dir(rng);
  const auto& sites = reach().sites();
  const int kind = static_cast<int>(rng() % 3);  // 0 crawl, 1 carry, 2 group carry
  const bool carrying = kind != 0;
  auto pick_site = [&] {
    for (;;) {
      const RelativeSite s = sites[rng() % sites.size()];
      if (reach().reachable(s, carrying)) return s;
    }
  };
  MotionRequest& r = c.request;
  r.from = pick_site();
  const DockSolutions starts = inverse_dock(arm(), r.from);
  r.start = starts.q[rng() % static_cast<std::size_t>(starts.count)];
  r.to = pick_site();
  if (carrying) {
    r.keys = static_cast<std::uint8_t>(1u << (rng() % 4));
    Eigen::Isometry3d held = Eigen::Isometry3d::Identity();
    held.linear() = Rotation::from_index(static_cast<int>(rng() % 24)).matrix();
    held.translation() = Eigen::Vector3d(0, 0, 0.5);
    r.payload.push_back(held);
    const int others = kind == 2 ? 1 + static_cast<int>(rng() % 2) : 0;
    for (int k = 0; k < others; ++k) {
      Dir d;
      do d = random_dir(rng);
      while (d == Dir::nz);
      Eigen::Isometry3d o = held;
      o.translation() += (k + 1) * unit(d).cast();
      r.payload.push_back(o);
    }
  }
  c.seed = rng();
  c.what = "base " + to_string(c.base_cell) + " " + std::string(to_string(c.base_face)) + ", from " +
           to_string(r.from.cell) + " " + std::string(to_string(r.from.face)) + ", to " + to_string(r.to.cell) + " " +
           std::string(to_string(r.to.face)) + ", payload " + std::to_string(r.payload.size());
  return c;
}

struct Planned {
  Case c;
  JointMotion motion;
};

// The random campaign, planned once and shared by the law tests.
struct Campaign {
  std::vector<Planned> ok;
  std::map<MotionFailure, int> failures;
  std::vector<std::pair<Case, MotionResult>> failed;
  int cases = 0;
};

// The paper's candidates only (direct + K random): the laws below about candidate counts
// and via points are about those; lift candidates have a test of their own.
JointPlanOptions random_only() {
  JointPlanOptions o;
  o.lift_heights.clear();
  return o;
}

const Campaign& campaign() {
  static const Campaign k = [] {
    Campaign out;
    std::mt19937_64 rng(test_args::seed(0x10147));
    out.cases = test_args::cases(300);
    for (int i = 0; i < out.cases; ++i) {
      Case c = random_case(rng);
      MotionResult r = plan_motion(arm(), c.request, random_only(), c.seed);
      if (r) {
        out.ok.push_back(Planned{c, std::move(*r.motion)});
      } else {
        ++out.failures[r.failure];
        out.failed.emplace_back(c, std::move(r));
      }
    }
    return out;
  }();
  return k;
}

// Every candidate of every planned case.
template <class F>
void for_each_candidate(F&& f) {
  for (const Planned& p : campaign().ok)
    for (std::size_t i = 0; i < p.motion.candidates.size(); ++i) f(p, p.motion.candidates[i], i);
}

Eigen::Isometry3d world_end(const Case& c, const Joints& q) {
  return site_frame(c.base_cell, c.base_face) * forward_end(arm(), q);
}

std::pair<Vec3i, Dir> world_site(const Case& c, const RelativeSite& s) {
  return absolute_site(c.base_cell, c.base_face, s);
}

// The acceleration a row triple implies: twice the second divided difference, which is
// q̈ at some instant for a C² motion. `noise` bounds its rounding error.
double second_difference(const JointTrajectory& tr, std::size_t r, double* noise) {
  const double h1 = tr.t[r] - tr.t[r - 1], h2 = tr.t[r + 1] - tr.t[r];
  const Joints dd = 2.0 * ((tr.q[r + 1] - tr.q[r]) / h2 - (tr.q[r] - tr.q[r - 1]) / h1) / (h1 + h2);
  *noise = 16.0 * 2.3e-16 * 4.0 / (h1 * h2);
  return dd.cwiseAbs().maxCoeff();
}

// ---- the campaign itself ------------------------------------------------------------------

// Most random motions on an unobstructed lattice succeed; the others fail for a stated
// kinematic reason, never an internal one.
TEST(Joint, CampaignMostlySucceeds) {
  const Campaign& k = campaign();
  ASSERT_GT(k.cases, 0);
  // About a sixth of the reach table's sites cannot be approached at all (the pose 0.2 out
  // in front of them is beyond the arm), so a random from or to often fails honestly.
  EXPECT_GE(k.ok.size() * 100, static_cast<std::size_t>(k.cases) * 55) << "fewer than 55% of random motions planned";
  for (const auto& [c, r] : k.failed) {
    EXPECT_NE(r.failure, MotionFailure::internal) << c.what << ": " << r.reason;
    EXPECT_NE(r.failure, MotionFailure::invalid_request) << c.what << ": " << r.reason;
    EXPECT_NE(r.failure, MotionFailure::start_not_docked) << c.what << ": " << r.reason;
    EXPECT_NE(r.failure, MotionFailure::no_target_ik) << c.what << ": " << r.reason;  // targets are reachable
    EXPECT_FALSE(r.reason.empty());
  }
  std::cout << "[ joint    ] " << k.ok.size() << " of " << k.cases << " random motions planned";
  for (const auto& [f, n] : k.failures) std::cout << "; " << to_string(f) << ": " << n;
  std::cout << "\n";
}

// An independent walk along a straight phase: `samples` equal steps out from the docked
// pose, each taking the IK solution nearest the previous one (a roll joint at ±π either
// way). 0: it gets through; 1: a point has no IK; 2: the nearest solution jumps by more
// than 0.05 rad (a joint limit cuts the branch off).
// The solution nearest to q (a roll joint at ±π taken either way); false when none.
bool nearest(const IkSolutions& sols, const Joints& q, Joints& out) {
  double best = 1e300;
  for (Joints c : sols) {
    for (int j : {0, 4})
      for (double w : {c[j] - 2 * kPi, c[j] + 2 * kPi})
        if (std::abs(w) <= kPi + 1e-9 && std::abs(w - q[j]) < std::abs(c[j] - q[j])) c[j] = w;
    if ((c - q).norm() < best) {
      best = (c - q).norm();
      out = c;
    }
  }
  return sols.count > 0;
}

Eigen::Isometry3d out_from(const Eigen::Isometry3d& docked, Dir face, double distance) {
  Eigen::Isometry3d p = docked;
  p.translation() += distance * unit(face).cast();
  return p;
}

int walk_line(const Eigen::Isometry3d& docked, Dir face, Joints q, int samples) {
  for (int i = 1; i <= samples; ++i) {
    Joints next;
    if (!nearest(inverse(arm(), out_from(docked, face, arm().approach * i / samples)), q, next)) return 1;
    if ((next - q).cwiseAbs().maxCoeff() > 0.05) return 2;
    q = next;
  }
  return 0;
}

// Every failure of the campaign is genuine, checked by the independent walk: a separate
// line reported unreachable has a point without IK, one reported discontinuous a jump; a
// failed dock line fails so for every allowed docking solution.
TEST(Joint, FailuresAreGenuine) {
  for (const auto& [c, r] : campaign().failed) {
    const MotionRequest& q = c.request;
    if (r.failure == MotionFailure::separate_unreachable || r.failure == MotionFailure::separate_discontinuous) {
      const auto key = dock_key(q.from, forward_end(arm(), q.start).linear());
      ASSERT_TRUE(key);
      const int how = walk_line(dock_pose(q.from, *key), q.from.face, q.start, 20000);
      EXPECT_EQ(how, r.failure == MotionFailure::separate_unreachable ? 1 : 2) << c.what << ": " << r.reason;
    } else if (r.failure == MotionFailure::dock_unreachable || r.failure == MotionFailure::dock_discontinuous) {
      const auto choices = dock_choices(arm(), q.to, q.keys, q.start);
      ASSERT_FALSE(choices.empty());
      for (const DockChoice& ch : choices)
        EXPECT_NE(walk_line(dock_pose(q.to, ch.key), q.to.face, ch.q, 2000), 0) << c.what << ": " << r.reason;
    }
  }
}

// A straight line along the base axis, where θ1 is free, keeps θ1 (and θ5) where it was.
TEST(Joint, SeparateAlongTheBaseAxisKeepsTheta1) {
  MotionRequest r;
  r.from = RelativeSite{{0, 0, 4}, Dir::nz};  // the end at (0, 0, 3) in B, z_E = +z
  const auto base = dock_choices(arm(), r.from, kAnyKey, Joints::Zero());
  ASSERT_FALSE(base.empty());
  r.start = base.front().q;
  ASSERT_EQ(r.start[0], 0.0);
  // The whole arm turned by 0.3 about the base axis, the end turned back by θ5: same pose.
  r.start[0] = 0.3;
  r.start[4] -= 0.3;
  ASSERT_TRUE(dock_key(r.from, forward_end(arm(), r.start).linear()));
  r.to = RelativeSite{{1, 0, 0}, Dir::pz};
  const MotionResult m = plan_motion(arm(), r);
  ASSERT_TRUE(m) << m.reason;
  const MotionCandidate& c = m.motion->best();
  ASSERT_GT(c.transfer_first, 2u);
  for (std::size_t i = 0; i <= c.transfer_first; ++i) {
    EXPECT_NEAR(c.rows.q[i][0], 0.3, 1e-12) << "row " << i;
    EXPECT_NEAR(c.rows.q[i][4], r.start[4], 1e-9) << "row " << i;
  }
}

TEST(Joint, RowsWithinJointLimits) {
  for_each_candidate([](const Planned& p, const MotionCandidate& m, std::size_t i) {
    for (std::size_t r = 0; r < m.rows.q.size(); ++r)
      ASSERT_TRUE(arm().within_limits(m.rows.q[r])) << p.c.what << " candidate " << i << " row " << r;
    for (const Joints& w : m.waypoints) ASSERT_TRUE(arm().within_limits(w, 0.0)) << p.c.what;
  });
}

TEST(Joint, FirstRowDocksAtFromAndLastAtTo) {
  for_each_candidate([](const Planned& p, const MotionCandidate& m, std::size_t i) {
    const auto [from_cell, from_face] = world_site(p.c, p.c.request.from);
    const auto [to_cell, to_face] = world_site(p.c, p.c.request.to);
    ASSERT_TRUE(docks_at(world_end(p.c, m.rows.q.front()), from_cell, from_face, 1e-9)) << p.c.what << " " << i;
    ASSERT_TRUE(docks_at(world_end(p.c, m.rows.q.back()), to_cell, to_face, 1e-9)) << p.c.what << " " << i;
    EXPECT_EQ(m.rows.q.front(), p.c.request.start);
    EXPECT_EQ(m.rows.q.back(), p.motion.target);
    EXPECT_TRUE(p.c.request.keys & (1u << p.motion.target_key));
  });
}

// The separate phase is the straight line of length `approach` out along from's normal,
// the dock phase the one in along to's, with E's orientation fixed.
TEST(Joint, SeparateAndDockAreStraightAlongTheNormals) {
  for_each_candidate([](const Planned& p, const MotionCandidate& m, std::size_t i) {
    ASSERT_LT(m.transfer_first, m.dock_first + 1);
    ASSERT_LT(m.dock_first, m.rows.q.size());
    auto check = [&](std::size_t first, std::size_t last, const Eigen::Isometry3d& docked, Dir face, bool outward,
                     const char* phase) {
      const Eigen::Vector3d n = unit(face).cast();
      double prev = outward ? -1.0 : 1e9;
      for (std::size_t r = first; r <= last; ++r) {
        const Eigen::Isometry3d e = world_end(p.c, m.rows.q[r]);
        const Eigen::Vector3d off = e.translation() - docked.translation();
        const double d = off.dot(n);
        ASSERT_LE((off - d * n).norm(), 1e-9) << phase << " row " << r << " leaves the normal line; " << p.c.what;
        ASSERT_LE((e.linear() - docked.linear()).cwiseAbs().maxCoeff(), 1e-9) << phase << " row " << r << " turns";
        ASSERT_GE(d, -1e-9);
        ASSERT_LE(d, arm().approach + 1e-9);
        if (outward) {
          ASSERT_GE(d, prev - 1e-12) << phase << " goes back";
        } else {
          ASSERT_LE(d, prev + 1e-12) << phase << " goes back";
        }
        prev = d;
      }
      const Eigen::Isometry3d far = world_end(p.c, m.rows.q[outward ? last : first]);
      EXPECT_NEAR((far.translation() - docked.translation()).dot(n), arm().approach, 1e-9) << phase << " " << i;
    };
    check(0, m.transfer_first, world_end(p.c, m.rows.q.front()), world_site(p.c, p.c.request.from).second, true,
          "separate");
    check(m.dock_first, m.rows.q.size() - 1, world_end(p.c, m.rows.q.back()), world_site(p.c, p.c.request.to).second,
          false, "dock");
  });
}

// No point of a link or of a carried cell moves more than the row bound, by the library's
// check and by the test builder's independent corner computation.
TEST(Joint, RowsAreDenseForLinksAndPayload) {
  for_each_candidate([](const Planned& p, const MotionCandidate& m, std::size_t i) {
    const RowTravel t = max_row_travel(arm(), m.rows, p.c.request.payload);
    EXPECT_LE(t.worst, 0.045 + 1e-12) << p.c.what << " candidate " << i << " rows " << t.row;
    EXPECT_TRUE(rows_dense(arm(), m.rows, p.c.request.payload));
    for (std::size_t r = 0; r + 1 < m.rows.q.size(); ++r)
      ASSERT_LE(plan_builder::max_travel(arm(), m.rows.q[r], m.rows.q[r + 1], p.c.request.payload), 0.05)
          << p.c.what << " candidate " << i << " rows " << r;
  });
}

TEST(Joint, TimesStartAtZeroAndIncreaseStrictly) {
  for_each_candidate([](const Planned& p, const MotionCandidate& m, std::size_t) {
    ASSERT_EQ(m.rows.t.size(), m.rows.q.size());
    ASSERT_GE(m.rows.t.size(), 2u);
    ASSERT_EQ(m.rows.t[0], 0.0);
    for (std::size_t r = 1; r < m.rows.t.size(); ++r) ASSERT_GT(m.rows.t[r], m.rows.t[r - 1]) << p.c.what;
  });
}

TEST(Joint, SpeedAndAccelerationWithinLimits) {
  int slowed = 0, candidates = 0;
  for_each_candidate([&](const Planned& p, const MotionCandidate& m, std::size_t i) {
    ++candidates;
    if (m.time_scale > 1.0) ++slowed;
    const JointTrajectory& tr = m.rows;
    for (std::size_t r = 0; r + 1 < tr.q.size(); ++r) {
      const double v = (tr.q[r + 1] - tr.q[r]).cwiseAbs().maxCoeff() / (tr.t[r + 1] - tr.t[r]);
      ASSERT_LE(v, arm().max_speed * (1 + 1e-6)) << p.c.what << " candidate " << i << " rows " << r;
    }
    for (std::size_t r = 1; r + 1 < tr.q.size(); ++r) {
      double noise = 0;
      const double a = second_difference(tr, r, &noise);
      ASSERT_LE(a, arm().max_accel * (1 + 1e-6) + noise) << p.c.what << " candidate " << i << " row " << r;
    }
  });
  // The straight phases' analytic estimate is good: the final row check rarely has to slow
  // a step down.
  EXPECT_LE(slowed * 20, std::max(candidates, 1)) << slowed << " of " << candidates << " candidates slowed down";
}

// The straight phases between their rows: IK along the line at 2000 instants of the
// septic time scaling, differentiated numerically, stays within the speed and acceleration
// limits, also where a phase starts at the stretched elbow (joint angles ∝ √distance).
TEST(Joint, StraightPhasesWithinLimitsBetweenRows) {
  int checked = 0, stretched = 0;
  double worst_v = 0, worst_a = 0;
  auto check = [&](const Case& c, const Eigen::Isometry3d& docked, Dir face, Joints q, double T) {
    const int n = 2000;
    std::vector<Joints> qs{q};
    for (int k = 1; k <= n; ++k) {
      Joints next;
      ASSERT_TRUE(nearest(inverse(arm(), out_from(docked, face, arm().approach * septic_blend(double(k) / n))),
                          qs.back(), next))
          << c.what;
      qs.push_back(next);
    }
    const double h = T / n;
    for (int k = 1; k < n; ++k) {
      const double v = ((qs[k + 1] - qs[k - 1]) / (2 * h)).cwiseAbs().maxCoeff();
      const double a = ((qs[k + 1] - 2 * qs[k] + qs[k - 1]) / (h * h)).cwiseAbs().maxCoeff();
      worst_v = std::max(worst_v, v / arm().max_speed);
      worst_a = std::max(worst_a, a / arm().max_accel);
      ASSERT_LE(v, arm().max_speed * (1 + 1e-3)) << c.what << " at " << k;
      ASSERT_LE(a, arm().max_accel * (1 + 1e-3)) << c.what << " at " << k;
    }
    ++checked;
    stretched += std::abs(q[2]) < 1e-9;
  };
  const auto& ok = campaign().ok;
  for (std::size_t i = 0; i < ok.size() && i < 20; ++i) {
    const Case& c = ok[i].c;
    const auto key = dock_key(c.request.from, forward_end(arm(), c.request.start).linear());
    ASSERT_TRUE(key);
    check(c, dock_pose(c.request.from, *key), c.request.from.face, c.request.start, ok[i].motion.separate_duration);
    check(c, dock_pose(c.request.to, ok[i].motion.target_key), c.request.to.face, ok[i].motion.target,
          ok[i].motion.dock_duration);
  }
  std::cout << "[ joint    ] " << checked << " straight phases (" << stretched
            << " from a stretched elbow): peak speed " << worst_v << ", peak acceleration " << worst_a
            << " of the limits\n";
}

// The transfer rows lie on the quintic segments, and each segment starts and ends at
// rest: finite differences of its velocity and acceleration vanish there.
TEST(Joint, QuinticSegmentsRestAtTheirEnds) {
  for_each_candidate([](const Planned& p, const MotionCandidate& m, std::size_t i) {
    for (std::size_t r = m.transfer_first; r <= m.dock_first; ++r)
      ASSERT_LE((transfer_at(m, m.rows.t[r]) - m.rows.q[r]).cwiseAbs().maxCoeff(), 1e-9) << p.c.what << " row " << r;
    ASSERT_EQ(m.waypoints.size(), m.waypoint_times.size());
    ASSERT_EQ(m.waypoints.size(), i == 0 ? 2u : 3u);
    for (std::size_t w = 0; w + 1 < m.waypoints.size(); ++w) {
      const double t0 = m.waypoint_times[w], t1 = m.waypoint_times[w + 1], T = t1 - t0;
      if (T <= 0) continue;
      const double h = 1e-4 * T;
      const Joints v0 = (transfer_at(m, t0 + h) - transfer_at(m, t0)) / h;
      const Joints a0 = (transfer_at(m, t0 + 2 * h) - 2 * transfer_at(m, t0 + h) + transfer_at(m, t0)) / (h * h);
      const Joints v1 = (transfer_at(m, t1) - transfer_at(m, t1 - h)) / h;
      const Joints a1 = (transfer_at(m, t1) - 2 * transfer_at(m, t1 - h) + transfer_at(m, t1 - 2 * h)) / (h * h);
      EXPECT_LE(v0.cwiseAbs().maxCoeff(), 1e-6 * arm().max_speed) << p.c.what;
      EXPECT_LE(v1.cwiseAbs().maxCoeff(), 1e-6 * arm().max_speed) << p.c.what;
      EXPECT_LE(a0.cwiseAbs().maxCoeff(), 2e-3 * arm().max_accel) << p.c.what;
      EXPECT_LE(a1.cwiseAbs().maxCoeff(), 2e-3 * arm().max_accel) << p.c.what;
      // And the segment reaches the limit of its dominant joint in the middle.
      const Joints d = m.waypoints[w + 1] - m.waypoints[w];
      const Joints vmid = (transfer_at(m, t0 + T / 2 + h) - transfer_at(m, t0 + T / 2 - h)) / (2 * h);
      const double peak = kQuinticPeakSpeed * d.cwiseAbs().maxCoeff() / T;
      EXPECT_NEAR(vmid.cwiseAbs().maxCoeff(), peak, 1e-6);
      EXPECT_NEAR(T / m.time_scale, quintic_duration(arm(), d), 1e-9 * T);
    }
  });
}

// The separate and dock phases are shared by all candidates of a motion; the direct
// candidate is the shortest and the default pick.
TEST(Joint, CandidatesShareTheStraightPhasesAndTheDirectIsShortest) {
  for (const Planned& p : campaign().ok) {
    const auto& cs = p.motion.candidates;
    ASSERT_EQ(cs.size(), 6u);
    EXPECT_EQ(p.motion.chosen, 0u);
    for (const MotionCandidate& m : cs) {
      EXPECT_GE(m.path_length, cs[0].path_length - 1e-12);
      EXPECT_EQ(m.transfer_first, cs[0].transfer_first);
      if (m.time_scale == 1.0 && cs[0].time_scale == 1.0)
        for (std::size_t r = 0; r <= m.transfer_first; ++r) {
          EXPECT_EQ(m.rows.t[r], cs[0].rows.t[r]);
          EXPECT_EQ(m.rows.q[r], cs[0].rows.q[r]);
        }
      EXPECT_EQ(m.rows.q.size() - m.dock_first, cs[0].rows.q.size() - cs[0].dock_first);
    }
  }
}

// ---- determinism ------------------------------------------------------------------------

bool same_bytes(const JointMotion& a, const JointMotion& b) {
  if (a.candidates.size() != b.candidates.size() || a.chosen != b.chosen || a.target_key != b.target_key ||
      std::memcmp(a.target.data(), b.target.data(), sizeof(double) * 5) != 0)
    return false;
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    const MotionCandidate &x = a.candidates[i], &y = b.candidates[i];
    if (x.rows.t.size() != y.rows.t.size() || x.waypoints.size() != y.waypoints.size()) return false;
    if (std::memcmp(x.rows.t.data(), y.rows.t.data(), sizeof(double) * x.rows.t.size()) != 0) return false;
    for (std::size_t r = 0; r < x.rows.q.size(); ++r)
      if (std::memcmp(x.rows.q[r].data(), y.rows.q[r].data(), sizeof(double) * 5) != 0) return false;
    for (std::size_t w = 0; w < x.waypoints.size(); ++w)
      if (std::memcmp(x.waypoints[w].data(), y.waypoints[w].data(), sizeof(double) * 5) != 0) return false;
  }
  return true;
}

TEST(Joint, SameSeedSameCandidatesByteForByte) {
  const auto& ok = campaign().ok;
  for (std::size_t i = 0; i < ok.size() && i < 20; ++i) {
    const MotionResult again = plan_motion(arm(), ok[i].c.request, random_only(), ok[i].c.seed);
    ASSERT_TRUE(again);
    EXPECT_TRUE(same_bytes(*again.motion, ok[i].motion)) << ok[i].c.what;
    // The engine overload with an engine seeded alike gives the same.
    std::mt19937_64 rng(ok[i].c.seed);
    const MotionResult by_engine = plan_motion(arm(), ok[i].c.request, random_only(), rng);
    ASSERT_TRUE(by_engine);
    EXPECT_TRUE(same_bytes(*by_engine.motion, ok[i].motion));
  }
}

// A straight-phase cache (JointPlanOptions::straight_cache) answers exactly what computing
// the phases again gives: every case of the campaign planned again through one cache, twice
// (the second pass answered from it), is the same motion byte for byte, and every failure
// the same failure; so is it through a cache of one line, which starts over at each new
// line. The phases do not depend on the seed, so the cache may serve every request.
TEST(Joint, StraightCacheGivesTheSameMotionsByteForByte) {
  for (const std::size_t size : {std::size_t{16384}, std::size_t{1}}) {
    JointPlanOptions cached = random_only();
    cached.straight_cache = make_straight_cache(size);
    for (int pass = 0; pass < 2; ++pass) {
      for (const Planned& p : campaign().ok) {
        const MotionResult again = plan_motion(arm(), p.c.request, cached, p.c.seed);
        ASSERT_TRUE(again) << p.c.what;
        EXPECT_TRUE(same_bytes(*again.motion, p.motion)) << p.c.what;
        EXPECT_EQ(again.motion->separate_duration, p.motion.separate_duration) << p.c.what;
        EXPECT_EQ(again.motion->dock_duration, p.motion.dock_duration) << p.c.what;
      }
      for (const auto& [c, r] : campaign().failed) {
        const MotionResult again = plan_motion(arm(), c.request, cached, c.seed);
        EXPECT_EQ(again.failure, r.failure) << c.what;
        EXPECT_EQ(again.reason, r.reason) << c.what;
      }
    }
    const StraightCacheStats st = straight_cache_stats(*cached.straight_cache);
    EXPECT_LE(st.lines, size);
    if (size > 1) {
      EXPECT_GE(2 * st.hits, st.lookups) << "the second pass was not answered from the cache";
    }
    std::cout << "[ joint    ] straight cache of " << size << ": " << st.lookups << " lookups, " << st.hits
              << " hits, " << st.lines << " lines kept\n";
  }
}

TEST(Joint, DifferentSeedDifferentViaPoints) {
  const auto& ok = campaign().ok;
  for (std::size_t i = 0; i < ok.size() && i < 20; ++i) {
    const MotionResult other = plan_motion(arm(), ok[i].c.request, random_only(), ok[i].c.seed + 1);
    ASSERT_TRUE(other);
    const auto& a = ok[i].motion.candidates;
    const auto& b = other.motion->candidates;
    ASSERT_EQ(a.size(), b.size());
    EXPECT_TRUE(same_bytes(JointMotion{{a[0]}, 0, ok[i].motion.target, ok[i].motion.target_key, 0, 0},
                           JointMotion{{b[0]}, 0, other.motion->target, other.motion->target_key, 0, 0}))
        << "the direct candidate does not depend on the seed";
    for (std::size_t c = 1; c < a.size(); ++c) EXPECT_NE(a[c].waypoints[1], b[c].waypoints[1]) << ok[i].c.what;
  }
}

// ---- options, scorer, failures ----------------------------------------------------------

const Planned& some_carry() {
  for (const Planned& p : campaign().ok)
    if (p.c.request.payload.size() == 1) return p;
  static const Planned none{};
  return none;
}

TEST(Joint, CandidateCountAndViaPointsAreConfigurable) {
  const Planned& p = some_carry();
  ASSERT_FALSE(p.motion.candidates.empty());
  JointPlanOptions o = random_only();
  o.candidates = 0;
  MotionResult r = plan_motion(arm(), p.c.request, o, 1);
  ASSERT_TRUE(r) << r.reason;
  EXPECT_EQ(r.motion->candidates.size(), 1u);
  o.candidates = 3;
  o.via_points = 4;
  o.via_spread = 10.0;  // far outside the limits: clamped
  r = plan_motion(arm(), p.c.request, o, 1);
  ASSERT_TRUE(r) << r.reason;
  ASSERT_EQ(r.motion->candidates.size(), 4u);
  int at_limit = 0;
  for (std::size_t c = 1; c < 4; ++c) {
    const MotionCandidate& m = r.motion->candidates[c];
    ASSERT_EQ(m.waypoints.size(), 6u);
    for (const Joints& w : m.waypoints) {
      EXPECT_TRUE(arm().within_limits(w, 0.0));
      for (int j = 0; j < 5; ++j) at_limit += (w[j] == arm().lower[j] || w[j] == arm().upper[j]);
    }
    EXPECT_TRUE(rows_dense(arm(), m.rows, p.c.request.payload, 0.045 + 1e-12));
    for (const Joints& q : m.rows.q) EXPECT_TRUE(arm().within_limits(q));
  }
  EXPECT_GT(at_limit, 10);
}

// Lift candidates come after the random ones; each passes through poses straight out
// along the from and to normals, approach + h away, with the docked orientation, and its
// rows are as dense and within the limits as every other candidate's.
TEST(Joint, LiftCandidatesRiseAlongTheNormals) {
  int lifts = 0;
  JointPlanOptions o;
  o.lift_heights = {0.4, 1.0};
  o.lift_spacing = 0.2;
  for (std::size_t k = 0; k < campaign().ok.size() && k < 40; ++k) {
    const Planned& p = campaign().ok[k];
    const MotionResult r = plan_motion(arm(), p.c.request, o, p.c.seed);
    ASSERT_TRUE(r) << r.reason;
    const auto& cs = r.motion->candidates;
    ASSERT_GE(cs.size(), p.motion.candidates.size());
    ASSERT_LE(cs.size(), p.motion.candidates.size() + 2);
    const Eigen::Isometry3d from_end = forward_end(arm(), p.c.request.start);
    const Eigen::Isometry3d to_end = forward_end(arm(), r.motion->target);
    const Eigen::Vector3d n_from = unit(p.c.request.from.face).cast(), n_to = unit(p.c.request.to.face).cast();
    for (std::size_t i = p.motion.candidates.size(); i < cs.size(); ++i, ++lifts) {
      const MotionCandidate& m = cs[i];
      ASSERT_GE(m.waypoints.size(), 3u);
      // Every via point is on one of the two lines, beyond the approach and at most
      // approach + 1.0 out, with the docked orientation; consecutive ones on a line are
      // at most lift_spacing apart.
      for (std::size_t w = 1; w + 1 < m.waypoints.size(); ++w) {
        const Eigen::Isometry3d e = forward_end(arm(), m.waypoints[w]);
        bool on_a_line = false;
        for (const auto& [end, n] : {std::pair{from_end, n_from}, std::pair{to_end, n_to}}) {
          const Eigen::Vector3d d = e.translation() - end.translation();
          const double along = d.dot(n);
          if ((d - along * n).norm() < 1e-9 && along > arm().approach + 1e-9 &&
              along < arm().approach + 1.0 + 1e-9 && (e.linear() - end.linear()).norm() < 1e-9)
            on_a_line = true;
        }
        EXPECT_TRUE(on_a_line) << p.c.what << " candidate " << i << " via " << w;
      }
      EXPECT_TRUE(rows_dense(arm(), m.rows, p.c.request.payload, 0.045 + 1e-12));
      for (const Joints& q : m.rows.q) EXPECT_TRUE(arm().within_limits(q));
      EXPECT_EQ(m.rows.q.back(), r.motion->target);
    }
  }
  EXPECT_GT(lifts, 20);
}

TEST(Joint, ScorerPicksTheBestCandidate) {
  const Planned& p = some_carry();
  ASSERT_FALSE(p.motion.candidates.empty());
  JointPlanOptions o;
  // Prefer the longest transfer: a stand-in for a clearance score.
  o.scorer = [](const MotionCandidate& m) { return m.path_length; };
  MotionResult r = plan_motion(arm(), p.c.request, o, p.c.seed);
  ASSERT_TRUE(r);
  std::size_t longest = 0;
  for (std::size_t i = 0; i < r.motion->candidates.size(); ++i)
    if (r.motion->candidates[i].path_length > r.motion->candidates[longest].path_length) longest = i;
  EXPECT_EQ(r.motion->chosen, longest);
  EXPECT_EQ(&r.motion->best(), &r.motion->candidates[longest]);
  // Scores that tie go to the shorter transfer; NaN is the worst.
  o.scorer = [](const MotionCandidate& m) { return m.waypoints.size() == 2 ? std::nan("") : 1.0; };
  r = plan_motion(arm(), p.c.request, o, p.c.seed);
  ASSERT_TRUE(r);
  EXPECT_NE(r.motion->chosen, 0u);
  for (const MotionCandidate& m : r.motion->candidates)
    if (&m != &r.motion->candidates[0]) {
      EXPECT_GE(m.path_length, r.motion->best().path_length);
    }
  // A throwing scorer is a failure, not an exception.
  o.scorer = [](const MotionCandidate&) -> double { throw std::runtime_error("boom"); };
  r = plan_motion(arm(), p.c.request, o, p.c.seed);
  EXPECT_FALSE(r);
  EXPECT_EQ(r.failure, MotionFailure::scorer_failed);
  EXPECT_EQ(pick_candidate({}), std::nullopt);
}

TEST(Joint, FailureReasons) {
  const Planned& p = some_carry();
  ASSERT_FALSE(p.motion.candidates.empty());
  MotionRequest r = p.c.request;
  r.start[1] += 1e-3;
  MotionResult m = plan_motion(arm(), r);
  EXPECT_EQ(m.failure, MotionFailure::start_not_docked) << m.reason;
  EXPECT_FALSE(m.reason.empty());

  r = p.c.request;
  r.to = RelativeSite{{9, 0, 0}, Dir::pz};
  m = plan_motion(arm(), r);
  EXPECT_EQ(m.failure, MotionFailure::no_target_ik) << m.reason;

  r = p.c.request;
  r.start[2] = 10.0;
  EXPECT_EQ(plan_motion(arm(), r).failure, MotionFailure::invalid_request);
  r.start[2] = std::nan("");
  EXPECT_EQ(plan_motion(arm(), r).failure, MotionFailure::invalid_request);
  r = p.c.request;
  r.keys = 0;
  EXPECT_EQ(plan_motion(arm(), r).failure, MotionFailure::invalid_request);
  JointPlanOptions bad;
  bad.row_travel = 0;
  EXPECT_EQ(plan_motion(arm(), p.c.request, bad).failure, MotionFailure::invalid_request);
  ArmModel slow = arm();
  slow.max_speed = 0;
  EXPECT_EQ(plan_motion(slow, p.c.request).failure, MotionFailure::invalid_request);

  // Targets at the edge of the workspace whose approach pose (0.2 out) is beyond reach,
  // and sites that cannot be left straight out: found among the reach table's sites.
  JointPlanOptions quick;
  quick.candidates = 0;
  r = MotionRequest{};
  r.from = RelativeSite{{1, 0, 0}, Dir::pz};
  r.start = dock_choices(arm(), r.from, kAnyKey, Joints::Zero()).front().q;
  bool dock_unreachable = false;
  for (const RelativeSite& s : reach().sites()) {
    if (!reach().reachable(s)) continue;
    r.to = s;
    m = plan_motion(arm(), r, quick);
    if (m.failure == MotionFailure::dock_unreachable) {
      dock_unreachable = true;
      EXPECT_NE(m.reason.find("dock"), std::string::npos) << m.reason;
      // Indeed no docking solution there can back out 0.2.
      for (int k = 0; k < 4; ++k) {
        Eigen::Isometry3d out = dock_pose(s, k);
        out.translation() += arm().approach * unit(s.face).cast();
        EXPECT_EQ(inverse(arm(), out).count, 0) << m.reason;
      }
      break;
    }
  }
  EXPECT_TRUE(dock_unreachable);
  bool separate_unreachable = false;
  for (const RelativeSite& s : reach().sites()) {
    if (!reach().reachable(s)) continue;
    MotionRequest q;
    q.from = s;
    q.start = dock_choices(arm(), s, kAnyKey, Joints::Zero()).front().q;
    q.to = RelativeSite{{1, 0, 0}, Dir::pz};
    m = plan_motion(arm(), q, quick);
    if (m.failure == MotionFailure::separate_unreachable) {
      separate_unreachable = true;
      break;
    }
  }
  EXPECT_TRUE(separate_unreachable);
}

// Phases of length zero: an arm with approach 0 moves in joint space only.
TEST(Joint, ZeroApproach) {
  ArmModel a = arm();
  a.approach = 0.0;
  const Planned& p = some_carry();
  ASSERT_FALSE(p.motion.candidates.empty());
  const MotionResult m = plan_motion(a, p.c.request, {}, 3);
  ASSERT_TRUE(m) << m.reason;
  const MotionCandidate& c = m.motion->best();
  EXPECT_EQ(c.transfer_first, 0u);
  EXPECT_EQ(c.dock_first, c.rows.q.size() - 1);
  EXPECT_TRUE(rows_dense(a, c.rows, p.c.request.payload));
}

// The quintic blend and its timing rule.
TEST(Joint, QuinticBlendAndDuration) {
  EXPECT_EQ(quintic_blend(0.0), 0.0);
  EXPECT_EQ(quintic_blend(1.0), 1.0);
  EXPECT_DOUBLE_EQ(quintic_blend(0.5), 0.5);
  EXPECT_EQ(quintic_blend_d1(0.0), 0.0);
  EXPECT_EQ(quintic_blend_d1(1.0), 0.0);
  EXPECT_EQ(quintic_blend_d2(0.0), 0.0);
  EXPECT_EQ(quintic_blend_d2(1.0), 0.0);
  EXPECT_DOUBLE_EQ(quintic_blend_d1(0.5), kQuinticPeakSpeed);
  EXPECT_NEAR(quintic_blend_d2(0.5 - std::sqrt(3.0) / 6.0), kQuinticPeakAccel, 1e-12);
  double vmax = 0, amax = 0;
  for (int i = 0; i <= 100000; ++i) {
    const double t = i / 100000.0;
    vmax = std::max(vmax, quintic_blend_d1(t));
    amax = std::max(amax, std::abs(quintic_blend_d2(t)));
    // The derivatives are those of the blend (central differences).
    if (i > 0 && i < 100000) {
      const double h = 1e-6;
      EXPECT_NEAR((quintic_blend(t + h) - quintic_blend(t - h)) / (2 * h), quintic_blend_d1(t), 1e-6);
    }
  }
  EXPECT_LE(vmax, kQuinticPeakSpeed);
  EXPECT_LE(amax, kQuinticPeakAccel);
  EXPECT_NEAR(amax, kQuinticPeakAccel, 1e-6);
  // Large moves are speed-bound, small ones acceleration-bound.
  Joints d = Joints::Zero();
  d[1] = 2.0;
  EXPECT_DOUBLE_EQ(quintic_duration(arm(), d), 1.875 * 2.0 / 0.5);
  d[1] = -0.1;
  EXPECT_DOUBLE_EQ(quintic_duration(arm(), d), std::sqrt(kQuinticPeakAccel * 0.1 / 0.5));
  EXPECT_EQ(quintic_duration(arm(), Joints::Zero()), 0.0);
}

// The density check finds a sparse trajectory.
TEST(Joint, DensityCheckFindsSparseRows) {
  const Planned& p = some_carry();
  ASSERT_FALSE(p.motion.candidates.empty());
  JointTrajectory tr = p.motion.best().rows;
  ASSERT_GT(tr.q.size(), 10u);
  const std::size_t mid = tr.q.size() / 2;
  tr.q.erase(tr.q.begin() + static_cast<std::ptrdiff_t>(mid) - 3, tr.q.begin() + static_cast<std::ptrdiff_t>(mid) + 3);
  tr.t.erase(tr.t.begin() + static_cast<std::ptrdiff_t>(mid) - 3, tr.t.begin() + static_cast<std::ptrdiff_t>(mid) + 3);
  const RowTravel t = max_row_travel(arm(), tr, p.c.request.payload);
  EXPECT_GT(t.worst, 0.05);
  EXPECT_EQ(t.row, mid - 4);
  EXPECT_FALSE(rows_dense(arm(), tr, p.c.request.payload));
  EXPECT_NEAR(t.worst, plan_builder::max_travel(arm(), tr.q[t.row], tr.q[t.row + 1], p.c.request.payload), 1e-12);
  // θ5 moves no link, only what the end carries.
  Joints a = Joints::Zero(), b = a;
  b[4] = 1.0;
  EXPECT_EQ(max_travel(arm(), a, b), 0.0);
  EXPECT_GT(max_travel(arm(), a, b, {Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.5))}), 0.5);
}

// Docking choices are ordered by distance from the reference, deterministically.
TEST(Joint, DockChoicesNearestFirst) {
  std::mt19937_64 rng(test_args::seed(77));
  const auto& sites = reach().sites();
  for (int i = 0; i < test_args::cases(200); ++i) {
    const RelativeSite s = sites[rng() % sites.size()];
    Joints near;
    for (int j = 0; j < 5; ++j) near[j] = arm().lower[j] + (arm().upper[j] - arm().lower[j]) * (rng() % 1000) / 999.0;
    const auto ch = dock_choices(arm(), s, kAnyKey, near);
    ASSERT_EQ(static_cast<int>(ch.size()), inverse_dock(arm(), s).count);
    for (std::size_t k = 0; k < ch.size(); ++k) {
      EXPECT_NEAR(ch[k].distance, (ch[k].q - near).norm(), 1e-12);
      if (k) {
        EXPECT_LE(ch[k - 1].distance, ch[k].distance);
      }
      const Eigen::Isometry3d e = forward_end(arm(), ch[k].q);
      EXPECT_LE((e.matrix() - dock_pose(s, ch[k].key).matrix()).cwiseAbs().maxCoeff(), 1e-9);
      EXPECT_EQ(dock_key(s, e.linear()), ch[k].key);
    }
    // Only the allowed keys.
    for (const DockChoice& c : dock_choices(arm(), s, 0x4, near)) EXPECT_EQ(c.key, 2);
  }
}

// Typical figures, for the record.
TEST(Joint, Figures) {
  std::vector<double> dur, sep, dock;
  std::vector<std::size_t> rows;
  for (const Planned& p : campaign().ok) {
    dur.push_back(p.motion.best().duration());
    rows.push_back(p.motion.best().rows.q.size());
    sep.push_back(p.motion.separate_duration);
    dock.push_back(p.motion.dock_duration);
  }
  if (dur.empty()) GTEST_SKIP();
  auto median = [](auto v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  auto maxof = [](const auto& v) { return *std::max_element(v.begin(), v.end()); };
  int slowed = 0, total = 0;
  for_each_candidate([&](const Planned&, const MotionCandidate& m, std::size_t) {
    ++total;
    slowed += m.time_scale > 1.0;
  });
  std::cout << "[ joint    ] " << slowed << " of " << total << " candidates slowed by the row check\n";
  std::cout << "[ joint    ] direct candidate: duration median " << median(dur) << " s (max " << maxof(dur)
            << "), rows median " << median(rows) << " (max " << maxof(rows) << "); separate median " << median(sep)
            << " s, dock median " << median(dock) << " s\n";
  SUCCEED();
}

// ---- plans from these motions pass the verifier ---------------------------------------------

using plan_builder::make_body;
using plan_builder::make_cell;

// A 3 × 3 plate of basic cells at z = 0, named c<x><y>.
std::vector<Cell> plate() {
  const char* types[] = {"controller", "computation", "navigation", "power"};
  std::vector<Cell> cells;
  for (int x = 0; x < 3; ++x)
    for (int y = 0; y < 3; ++y)
      cells.push_back(make_cell("c" + std::to_string(x) + std::to_string(y), types[(x + y) % 4], {x, y, 0}));
  return cells;
}

Cell& named(std::vector<Cell>& cells, const std::string& id) {
  for (Cell& c : cells)
    if (c.id == id) return c;
  throw std::runtime_error("no cell " + id);
}

// Builds a plan from plan_step_motion: crawls and carries with the base end fixed, each
// step starting at the joints where the previous one ended.
class Builder {
 public:
  Builder(std::vector<Cell> cells, std::array<Site, 2> arm_sites) : cells_(std::move(cells)), docked_(arm_sites) {
    initial_ = make_body(cells_, arm_sites);
  }

  ::testing::AssertionResult crawl(const Site& base, const Site& to, Joints& q) {
    Step st;
    st.op = StepOp::crawl;
    st.base = base;
    st.from = other(base);
    st.to = to;
    StepMotionRequest r = request(st, q);
    r.to_cell = named(cells_, to.cell).at;
    r.to_face = to.face;
    const CheckedMotionResult m = checked(r, st, {}, 11);
    if (!m) return ::testing::AssertionFailure() << "crawl: " << m.reason;
    st.joints = m.motion->motion.best().rows;
    st.clearance = m.motion->clearance;
    q = st.joints.q.back();
    finish(std::move(st));
    return ::testing::AssertionSuccess();
  }

  // Carries `ids` (the first is held by the moving end) so that the held one lands at
  // `at` in `orientation`; the landing of every cell is computed from the rows, as the
  // verifier does, and must be the intended one.
  ::testing::AssertionResult carry(const Site& base, const std::vector<std::string>& ids, Vec3i at,
                                   Rotation orientation, Joints& q) {
    Step st;
    st.op = ids.size() == 1 ? StepOp::carry : StepOp::carry_group;
    st.base = base;
    st.from = other(base);
    StepMotionRequest r = request(st, q);
    const Eigen::Isometry3d B = site_frame(r.base_cell, r.base_face);
    const Eigen::Isometry3d end_start = B * forward_end(arm(), q);
    const Cell held = named(cells_, ids[0]);
    const auto goal = carry_goal(end_start, cell_pose(held.at, held.orientation), at, orientation);
    if (!goal) return ::testing::AssertionFailure() << "carry_goal failed";
    r.to_cell = goal->to_cell;
    r.to_face = goal->to_face;
    r.end_rotation = goal->end_rotation;
    for (const std::string& id : ids) {
      const Cell& c = named(cells_, id);
      r.payload_world.push_back(cell_pose(c.at, c.orientation));
    }
    if (!reach().reachable(r.base_cell, r.base_face, r.to_cell, r.to_face, true))
      return ::testing::AssertionFailure() << "the landing is not in the reach table";
    const CheckedMotionResult m = checked(r, st, ids, 12);
    if (!m) return ::testing::AssertionFailure() << "carry: " << m.reason;
    st.joints = m.motion->motion.best().rows;
    st.clearance = m.motion->clearance;
    if (!rows_dense(arm(), st.joints, payload_in_end(end_start, r.payload_world), 0.045 + 1e-12))
      return ::testing::AssertionFailure() << "carry rows not dense for the payload";
    q = st.joints.q.back();
    const Eigen::Isometry3d rigid = (B * forward_end(arm(), q)) * end_start.inverse();
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const Eigen::Isometry3d lands = rigid * r.payload_world[i];
      const Eigen::Vector3d p = lands.translation().array().round().matrix();
      if ((lands.translation() - p).cwiseAbs().maxCoeff() > 1e-9)
        return ::testing::AssertionFailure() << ids[i] << " lands off the lattice";
      const auto rot = Rotation::nearest(lands.linear(), 1e-9);
      if (!rot) return ::testing::AssertionFailure() << ids[i] << " lands turned off the lattice";
      const Vec3i landed{static_cast<std::int64_t>(p.x()), static_cast<std::int64_t>(p.y()),
                         static_cast<std::int64_t>(p.z())};
      if (i == 0 && (landed != at || *rot != orientation))
        return ::testing::AssertionFailure() << "the held cell lands at " << to_string(landed) << " in "
                                             << to_string(*rot) << ", not where intended";
      st.moved.push_back(MovedCell{ids[i], landed, *rot});
    }
    st.to = Site{ids[0], goal->to_face};
    for (const MovedCell& mc : st.moved) {
      named(cells_, mc.cell).at = mc.at;
      named(cells_, mc.cell).orientation = mc.orientation;
    }
    finish(std::move(st));
    return ::testing::AssertionSuccess();
  }

  // Docked joints at the other site for `base`: the first docking solution.
  Joints start(const Site& base) const {
    const Cell& b = named_c(base.cell);
    const Site& o = other(base);
    const RelativeSite rel = relative_site(b.at, base.face, named_c(o.cell).at, o.face);
    return dock_choices(arm(), rel, kAnyKey, Joints::Zero()).front().q;
  }

  ::testing::AssertionResult verified() const {
    const Configuration final_body = make_body(cells_);
    Problem p = plan_builder::make_problem(initial_, plan_builder::expected_from(final_body, Placement{}));
    Plan plan;
    plan.planner = "joint-test";
    plan.seed = 11;
    plan.arm = *initial_.arm;
    plan.steps = steps_;
    plan.stats = recount_stats(plan, initial_.size());
    plan.stats.lower_bound_carries = lower_bound_carries(p).carries;
    const VerifyReport v = verify(p, plan);
    if (!v)
      return ::testing::AssertionFailure() << to_string(v.violation->invariant) << " at step " << v.violation->step
                                           << ": " << v.violation->message;
    if (v.steps_checked != steps_.size()) return ::testing::AssertionFailure() << "not every step checked";
    return ::testing::AssertionSuccess();
  }

  const std::vector<Step>& steps() const { return steps_; }

 private:
  std::vector<Cell> cells_;
  std::array<Site, 2> docked_;
  Configuration initial_;
  std::vector<Step> steps_;

  const Cell& named_c(const std::string& id) const {
    for (const Cell& c : cells_)
      if (c.id == id) return c;
    throw std::runtime_error("no cell " + id);
  }
  const Site& other(const Site& base) const { return docked_[0] == base ? docked_[1] : docked_[0]; }
  StepMotionRequest request(const Step& st, const Joints& q) const {
    StepMotionRequest r;
    r.base_cell = named_c(st.base.cell).at;
    r.base_face = st.base.face;
    r.from_cell = named_c(st.from.cell).at;
    r.from_face = st.from.face;
    r.start = q;
    return r;
  }
  // The step's motion checked against the body as it stands, without the carried cells
  // (the verifier's own world is the same), its clearance stated in the step.
  CheckedMotionResult checked(const StepMotionRequest& r, const Step& st, const std::vector<std::string>& carried,
                              std::uint64_t seed) const {
    const Configuration body = make_body(cells_);
    std::vector<bool> skip(body.size(), false);
    MotionScene scene;
    for (const std::string& id : carried) {
      const CellIndex i = body.find(id);
      skip[i] = true;
      scene.load_ids.push_back(id);
      scene.load_meshes.push_back(body.type_of(i).mesh_geometry);
    }
    const CollisionWorld world(body, skip);
    scene.world = &world;
    scene.base_cell = body.find(st.base.cell);
    const CellIndex from = body.find(st.from.cell);
    scene.from_cell = skip[from] ? kNoWorldCell : from;
    scene.to_cell = carried.empty() ? body.find(st.to.cell) : kNoWorldCell;
    return plan_checked_step_motion(arm(), r, scene, {}, seed);
  }
  void finish(Step st) {
    (docked_[0] == st.base ? docked_[1] : docked_[0]) = st.to;
    steps_.push_back(std::move(st));
  }
};

Site site(const char* cell, Dir face) { return Site{cell, face}; }

TEST(Joint, CrawlPlanPassesVerify) {
  Builder b(plate(), {site("c00", Dir::pz), site("c10", Dir::pz)});
  Joints q = b.start(site("c00", Dir::pz));
  ASSERT_TRUE(b.crawl(site("c00", Dir::pz), site("c22", Dir::pz), q));
  EXPECT_GT(b.steps()[0].joints.q.size(), 20u);
  EXPECT_TRUE(b.verified());
}

TEST(Joint, CarryPlanPassesVerify) {
  // The end holds c21 by its top face and sets it on c10, turned a quarter about z.
  Builder b(plate(), {site("c00", Dir::pz), site("c21", Dir::pz)});
  Joints q = b.start(site("c00", Dir::pz));
  ASSERT_TRUE(b.carry(site("c00", Dir::pz), {"c21"}, {1, 0, 1}, *Rotation::from_axes(Dir::pz, Dir::py), q));
  EXPECT_EQ(b.steps()[0].to, site("c21", Dir::pz));
  EXPECT_TRUE(b.verified());
}

// A checked motion is refused, naming a contact, when something stands where every
// candidate must pass: here a cell sits right on the face the moving end leaves.
TEST(Joint, CheckedMotionFailsWhenEveryCandidateCollides) {
  std::vector<Cell> cells = plate();
  cells.push_back(make_cell("block", "power", {1, 0, 1}));
  const Configuration body = make_body(cells);
  const CollisionWorld world(body);
  StepMotionRequest r;
  r.base_cell = {0, 0, 0};
  r.base_face = Dir::pz;
  r.from_cell = {1, 0, 0};
  r.from_face = Dir::pz;
  r.to_cell = {2, 2, 0};
  r.to_face = Dir::pz;
  r.start = dock_choices(arm(), relative_site(r.base_cell, r.base_face, r.from_cell, r.from_face), kAnyKey,
                         Joints::Zero()).front().q;
  MotionScene scene;
  scene.world = &world;
  scene.base_cell = body.find("c00");
  scene.from_cell = body.find("c10");
  scene.to_cell = body.find("c22");
  const CheckedMotionResult m = plan_checked_step_motion(arm(), r, scene, {}, 3);
  ASSERT_FALSE(m);
  // The links meet the block in every docking solution's dock phase already, which is
  // checked before the candidates: that failure has its own kind (it holds from any start).
  EXPECT_TRUE(m.failure == MotionFailure::dock_collision || m.failure == MotionFailure::collision) << m.reason;
  EXPECT_NE(m.reason.find("'block'"), std::string::npos) << m.reason;
  // Without the block the same request is planned, and the pick is free of contact with the
  // clearance the collision layer measures for it.
  std::vector<Cell> plain = plate();
  const Configuration body2 = make_body(plain);
  const CollisionWorld world2(body2);
  scene.world = &world2;
  const CheckedMotionResult ok = plan_checked_step_motion(arm(), r, scene, {}, 3);
  ASSERT_TRUE(ok) << ok.reason;
  ArmMotion am;
  am.arm = &arm();
  am.base_frame = site_frame(r.base_cell, r.base_face);
  am.rows = &ok.motion->motion.best().rows;
  am.base_cell = scene.base_cell;
  am.from_cell = scene.from_cell;
  am.to_cell = scene.to_cell;
  EXPECT_TRUE(check_sweep(world2, am).free());
  EXPECT_EQ(ok.motion->clearance, motion_clearance(world2, am).rows_min);
  for (std::size_t i = 0; i < ok.motion->scores.size(); ++i)
    if (!std::isnan(ok.motion->scores[i])) {
      EXPECT_LE(ok.motion->scores[i], ok.motion->clearance);
    }
}

// first_free (what path searches use) finds a motion exactly when the clearance pick does,
// picks a collision-free candidate, measures nothing, and ends in the same posture: the
// planner's refinement with the freest pick cannot lose a route the search found. Crawls
// from c00 to every free top face of a 3 x 3 plate with a block on it, and several seeds.
TEST(Joint, FirstFreeAgreesWithTheFreestPick) {
  std::vector<Cell> cells = plate();
  cells.push_back(make_cell("block", "power", {1, 1, 1}));
  const Configuration body = make_body(cells);
  const CollisionWorld world(body);
  JointPlanOptions ff;
  ff.pick = CandidatePick::first_free;
  int planned = 0, refused = 0, unbuilt = 0;
  const int seeds = test_args::cases(4);
  for (int seed = 0; seed < seeds; ++seed)
    for (const char* to : {"c02", "c12", "c20", "c21", "c22", "c01"}) {
      StepMotionRequest r;
      r.base_cell = {0, 0, 0};
      r.base_face = Dir::pz;
      r.from_cell = {1, 0, 0};
      r.from_face = Dir::pz;
      r.to_cell = named(cells, to).at;
      r.to_face = Dir::pz;
      const auto choices =
          dock_choices(arm(), relative_site(r.base_cell, r.base_face, r.from_cell, r.from_face), kAnyKey, Joints::Zero());
      ASSERT_FALSE(choices.empty());
      r.start = choices.front().q;
      MotionScene scene;
      scene.world = &world;
      scene.base_cell = body.find("c00");
      scene.from_cell = body.find("c10");
      scene.to_cell = body.find(to);
      const CheckedMotionResult full = plan_checked_step_motion(arm(), r, scene, {}, static_cast<std::uint64_t>(seed));
      const CheckedMotionResult fast = plan_checked_step_motion(arm(), r, scene, ff, static_cast<std::uint64_t>(seed));
      ASSERT_EQ(bool(full), bool(fast)) << to << " seed " << seed << ": " << full.reason << " / " << fast.reason;
      if (!full) {
        ++refused;
        EXPECT_EQ(fast.failure, full.failure);
        continue;
      }
      ++planned;
      EXPECT_TRUE(std::isnan(fast.motion->clearance));
      EXPECT_EQ(fast.motion->motion.best().rows.q.back(), full.motion->motion.best().rows.q.back());
      // The rows are built only for the candidates a pick visits, and they are the rows
      // plan_step_motion gives those candidates, byte for byte.
      const MotionResult eager = plan_step_motion(arm(), r, {}, static_cast<std::uint64_t>(seed));
      ASSERT_TRUE(eager) << eager.reason;
      for (const CheckedMotionResult* pick : {&full, &fast})
        for (std::size_t i = 0; i < pick->motion->motion.candidates.size(); ++i) {
          const MotionCandidate& c = pick->motion->motion.candidates[i];
          if (c.rows.q.empty()) {
            ++unbuilt;
            continue;
          }
          EXPECT_TRUE(same_bytes(JointMotion{{c}, 0, eager.motion->target, eager.motion->target_key, 0, 0},
                                 JointMotion{{eager.motion->candidates[i]}, 0, eager.motion->target,
                                             eager.motion->target_key, 0, 0}))
              << to << " seed " << seed << " candidate " << i;
        }
      ArmMotion am;
      am.arm = &arm();
      am.base_frame = site_frame(r.base_cell, r.base_face);
      am.rows = &fast.motion->motion.best().rows;
      am.base_cell = scene.base_cell;
      am.from_cell = scene.from_cell;
      am.to_cell = scene.to_cell;
      EXPECT_TRUE(check_sweep(world, am).free());
      // The shortest collision-free candidate: none shorter is free.
      const auto& cands = fast.motion->motion.candidates;
      const double len = cands[fast.motion->motion.chosen].path_length;
      for (std::size_t i = 0; i < cands.size(); ++i) {
        if (!(cands[i].path_length < len)) continue;
        am.rows = &cands[i].rows;
        am.phases.reset();
        EXPECT_FALSE(check_sweep(world, am).free()) << "candidate " << i << " is shorter and free";
      }
    }
  EXPECT_GT(planned, 0);
  EXPECT_GT(unbuilt, 0) << "first_free built the rows of candidates it never visited";
  std::cout << "[ joint    ] first_free vs freest: " << planned << " planned, " << refused << " refused by both; "
            << unbuilt << " candidates never visited, rows not built\n";
}

TEST(Joint, CrawlCarryCrawlGroupCarryPassVerify) {
  Builder b(plate(), {site("c00", Dir::pz), site("c10", Dir::pz)});
  Joints q = b.start(site("c00", Dir::pz));
  ASSERT_TRUE(b.crawl(site("c00", Dir::pz), site("c21", Dir::pz), q));
  // c21 onto c20, upright. (Onto c10 lying on its side, its top face to +x, is in reach
  // but every candidate swings it into c20: the path planner, not this test, finds other
  // ways.)
  ASSERT_TRUE(b.carry(site("c00", Dir::pz), {"c21"}, {2, 0, 1}, Rotation{}, q));
  EXPECT_EQ(b.steps()[1].to, site("c21", Dir::pz));
  ASSERT_TRUE(b.crawl(site("c00", Dir::pz), site("c22", Dir::pz), q));
  // c22 with c12 beside it, one cell up and one toward -x: onto c12's place and c02.
  ASSERT_TRUE(b.carry(site("c00", Dir::pz), {"c22", "c12"}, {1, 2, 1}, Rotation{}, q));
  EXPECT_EQ(b.steps()[3].op, StepOp::carry_group);
  EXPECT_EQ(b.steps()[3].moved[1].at, (Vec3i{0, 2, 1}));
  EXPECT_TRUE(b.verified());
  // Each step starts where the previous one ended (the verifier does not check this).
  for (std::size_t s = 1; s < b.steps().size(); ++s)
    EXPECT_EQ(b.steps()[s].joints.q.front(), b.steps()[s - 1].joints.q.back());
}

}  // namespace
