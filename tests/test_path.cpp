// Path layer tests (docs/path-planning.md): the motion oracle, crawl routes and one-cell
// carries, as properties. Every route found is assembled into a Plan and passes verify(),
// which replays each step from scratch (collisions and stated clearances included).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "cellsat/path.hpp"
#include "cellsat/task.hpp"
#include "cellsat/planner.hpp"
#include "cellsat/io.hpp"
#include "cellsat/verify.hpp"
#include "support/args.hpp"
#include "support/plan_builder.hpp"

namespace {

using namespace cellsat;
using plan_builder::make_body;
using plan_builder::make_cell;

const char* kTypes[] = {"controller", "computation", "navigation", "power"};

std::string id_of(int x, int y, int z) {
  return "c" + std::to_string(x) + std::to_string(y) + (z ? std::to_string(z) : "");
}

std::vector<Cell> block(int nx, int ny, int nz = 1) {
  std::vector<Cell> cells;
  for (int z = 0; z < nz; ++z)
    for (int x = 0; x < nx; ++x)
      for (int y = 0; y < ny; ++y) cells.push_back(make_cell(id_of(x, y, z), kTypes[(x + y + z) % 4], {x, y, z}));
  return cells;
}

// An L of basic cells: a row of n along x and a row of m along y from the corner.
std::vector<Cell> ell(int n, int m) {
  std::vector<Cell> cells;
  for (int x = 0; x < n; ++x) cells.push_back(make_cell(id_of(x, 0, 0), kTypes[x % 4], {x, 0, 0}));
  for (int y = 1; y < m; ++y) cells.push_back(make_cell(id_of(0, y, 0), kTypes[y % 4], {0, y, 0}));
  return cells;
}

Site site(const std::string& cell, Dir face) { return Site{cell, face}; }

struct Timer {
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  double ms() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
};

// Figures gathered over the whole run, printed by the last test.
struct Figures {
  std::size_t routes = 0, steps = 0, evaluations = 0, cache_hits = 0;
  double search_ms = 0;
} figures;

// Every free site of the body, in the order of `cells` and faces.
std::vector<Site> free_sites(const MotionOracle& o, const std::vector<Cell>& cells) {
  std::vector<Site> out;
  for (const Cell& cell : cells)
    for (Dir d : kDirs)
      if (o.free_site(Site{cell.id, d})) out.push_back(Site{cell.id, d});
  return out;
}

// The start state: docked at both sites in the first docking posture.
DockedState start_state(const MotionOracle& o, const Site& a, const Site& b) {
  DockedState s;
  s.sites = {a, b};
  s.q = *o.docked_posture(a, b);
  return s;
}

// The arm's start docked at a and b in the body of `cells` (start_state on a fresh oracle).
DockedState start_in(const std::vector<Cell>& cells, const Site& a, const Site& b) {
  MotionOracle o(make_body(cells));
  return start_state(o, a, b);
}

// World joint points of posture q seen from base site `base`.
std::array<Eigen::Vector3d, 5> world_points(const Configuration& body, const Site& base, const Joints& q) {
  const Eigen::Isometry3d B = site_frame(body.cell(body.find(base.cell)).at, base.face);
  const ArmPose p = forward(ArmModel{}, q);
  std::array<Eigen::Vector3d, 5> w;
  for (int i = 0; i < 5; ++i) w[static_cast<std::size_t>(i)] = B * p.points[static_cast<std::size_t>(i)];
  return w;
}

// Consecutive steps keep the docked posture: the same rows when the base stays, the same
// joint points in reverse order when the other end becomes the base.
::testing::AssertionResult continuous(const Configuration& body, const DockedState& start,
                                      const std::vector<Step>& steps) {
  Site base = start.sites[0], other = start.sites[1];
  Joints q = start.q;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const Step& st = steps[i];
    const Joints& first = st.joints.q.front();
    if (st.base == base) {
      if (!(first == q)) return ::testing::AssertionFailure() << "step " << i << " does not start at the last row";
    } else if (st.base == other) {
      const auto a = world_points(body, base, q), b = world_points(body, other, first);
      for (int k = 0; k < 5; ++k)
        if ((a[static_cast<std::size_t>(k)] - b[static_cast<std::size_t>(4 - k)]).norm() > 1e-9)
          return ::testing::AssertionFailure() << "step " << i << ": the base switch moves joint point " << k;
    } else {
      return ::testing::AssertionFailure() << "step " << i << " stands on a site that is not docked";
    }
    base = st.base;
    other = st.to;
    q = st.joints.q.back();
    if (st.op != StepOp::crawl) break;  // the body changes: later points are in another body
  }
  return ::testing::AssertionSuccess();
}

// The route as a plan from `cells` with the arm at start.sites, checked by the verifier.
::testing::AssertionResult verified(const std::vector<Cell>& cells, const DockedState& start,
                                    const std::vector<Step>& steps) {
  const Configuration initial = make_body(cells, start.sites);
  std::vector<Cell> final_cells = cells;
  for (const Step& st : steps)
    for (const MovedCell& m : st.moved)
      for (Cell& c : final_cells)
        if (c.id == m.cell) {
          c.at = m.at;
          c.orientation = m.orientation;
        }
  Problem p = plan_builder::make_problem(initial, plan_builder::expected_from(make_body(final_cells), Placement{}));
  Plan plan;
  plan.planner = "path-test";
  plan.seed = 1;
  plan.arm = start.sites;
  plan.steps = steps;
  plan.stats = recount_stats(plan, initial.size());
  plan.stats.lower_bound_carries = lower_bound_carries(p).carries;
  const VerifyReport v = verify(p, plan);
  if (!v)
    return ::testing::AssertionFailure() << to_string(v.violation->invariant) << " at step " << v.violation->step
                                         << ": " << v.violation->message;
  if (v.steps_checked != steps.size()) return ::testing::AssertionFailure() << "not every step checked";
  return ::testing::AssertionSuccess();
}

void count(const Route& r, double ms) {
  ++figures.routes;
  figures.steps += r.steps.size();
  figures.evaluations += r.evaluations;
  figures.cache_hits += r.cache_hits;
  figures.search_ms += ms;
}

bool same_steps(const std::vector<Step>& a, const std::vector<Step>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Step &x = a[i], &y = b[i];
    if (x.op != y.op || x.base != y.base || x.from != y.from || x.to != y.to || x.moved.size() != y.moved.size())
      return false;
    if (x.joints.t.size() != y.joints.t.size() || x.joints.q.size() != y.joints.q.size()) return false;
    if (std::memcmp(x.joints.t.data(), y.joints.t.data(), x.joints.t.size() * sizeof(double)) != 0) return false;
    for (std::size_t r = 0; r < x.joints.q.size(); ++r)
      if (std::memcmp(x.joints.q[r].data(), y.joints.q[r].data(), 5 * sizeof(double)) != 0) return false;
    if (x.clearance.has_value() != y.clearance.has_value() ||
        (x.clearance && std::memcmp(&*x.clearance, &*y.clearance, sizeof(double)) != 0))
      return false;
  }
  return true;
}

// ---- the oracle ------------------------------------------------------------------------------

// The arm's initial posture is open; leavable_posture picks the first docking posture
// from which an end can back out of its site, by brute force over every docking posture
// and both ends. An arm folded onto two sites of a stacked pair cannot back out at all:
// every posture's separate line leaves the joint limits (the planner calls that problem
// invalid: the arm could not have docked there).
TEST(Path, LeavablePostureIsTheFirstFromWhichAnEndBacksOut) {
  const Configuration pair = make_body({make_cell("a", "power", {0, 0, 0}), make_cell("b", "power", {0, 0, 1})});
  MotionOracle stuck_oracle(pair);
  const std::array<Site, 2> folded{site("a", Dir::ny), site("b", Dir::pz)};
  ASSERT_TRUE(stuck_oracle.docked_posture(folded[0], folded[1]));
  bool stuck = false;
  EXPECT_FALSE(stuck_oracle.leavable_posture(folded, &stuck));
  EXPECT_TRUE(stuck);
  const RelativeSite rel = relative_site({0, 0, 0}, Dir::ny, {0, 0, 1}, Dir::pz);
  for (const DockChoice& c : dock_choices(stuck_oracle.arm(), rel, kAnyKey, Joints::Zero()))
    EXPECT_EQ(separate_failure(stuck_oracle.arm(), rel, c.q), MotionFailure::separate_unreachable);

  const Configuration body = make_body(block(3, 3));
  MotionOracle o(body);
  int pairs = 0, moved = 0;
  for (const Site& a : {site("c00", Dir::pz), site("c11", Dir::nz), site("c02", Dir::nx), site("c01", Dir::ny)})
    for (const Site& b : o.crawl_targets(a, a)) {
      const Vec3i pa = body.cell(body.find(a.cell)).at, pb = body.cell(body.find(b.cell)).at;
      const RelativeSite ab = relative_site(pa, a.face, pb, b.face), ba = relative_site(pb, b.face, pa, a.face);
      std::optional<Joints> want;
      for (const DockChoice& c : dock_choices(o.arm(), ab, kAnyKey, Joints::Zero())) {
        const auto other = o.switch_base(a, b, c.q);
        if (separate_failure(o.arm(), ab, c.q) == MotionFailure::none ||
            (other && separate_failure(o.arm(), ba, *other) == MotionFailure::none)) {
          want = c.q;
          break;
        }
      }
      const auto got = o.leavable_posture({a, b});
      ASSERT_EQ(got.has_value(), want.has_value()) << to_string(a) << " / " << to_string(b);
      if (!got) continue;
      EXPECT_EQ(*got, *want);
      ++pairs;
      moved += *got != *o.docked_posture(a, b);
    }
  EXPECT_GT(pairs, 20);
  std::cout << "[ path     ] " << pairs << " site pairs with a leavable posture, " << moved
            << " of them not the nearest docking posture\n";
}

TEST(Path, SwitchBaseKeepsThePhysicalPosture) {
  const Configuration body = make_body(block(3, 3));
  MotionOracle o(body);
  int checked = 0;
  for (const Site& a : {site("c00", Dir::pz), site("c11", Dir::nz), site("c02", Dir::nx)}) {
    const Vec3i aend = *o.end_position(a);
    for (const Site& b : o.crawl_targets(a, a)) {
      const CellIndex ia = body.find(a.cell), ib = body.find(b.cell);
      const RelativeSite rel = relative_site(body.cell(ia).at, a.face, body.cell(ib).at, b.face);
      for (const DockChoice& c : dock_choices(o.arm(), rel, kAnyKey, Joints::Zero())) {
        const auto r = o.switch_base(a, b, c.q);
        ASSERT_TRUE(r) << to_string(a) << " -> " << to_string(b);
        const auto pa = world_points(body, a, c.q), pb = world_points(body, b, *r);
        for (int k = 0; k < 5; ++k)
          EXPECT_LT((pa[static_cast<std::size_t>(k)] - pb[static_cast<std::size_t>(4 - k)]).norm(), 1e-9);
        // The link boxes coincide too (same segments, same cross-section axes up to sign).
        const ArmPose fa = forward(o.arm(), c.q), fb = forward(o.arm(), *r);
        const Eigen::Isometry3d Ba = site_frame(body.cell(ia).at, a.face), Bb = site_frame(body.cell(ib).at, b.face);
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector3d xa = (Ba * fa.link_frames[static_cast<std::size_t>(k)]).linear().col(0);
          const Eigen::Vector3d xb = (Bb * fb.link_frames[static_cast<std::size_t>(3 - k)]).linear().col(0);
          EXPECT_GT(std::abs(xa.dot(xb)), 1 - 1e-9);
        }
        EXPECT_TRUE(docks_at(Bb * forward_end(o.arm(), *r), body.cell(ia).at, a.face));
        // And back again.
        const auto back = o.switch_base(b, a, *r);
        ASSERT_TRUE(back);
        for (int j = 0; j < 5; ++j) {
          const double d = std::abs((*back)[j] - c.q[j]);
          EXPECT_TRUE(d < 1e-9 || std::abs(d - 2 * kPi) < 1e-9) << j << ": " << (*back)[j] << " vs " << c.q[j];
        }
        ++checked;
      }
      (void)aend;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(Path, OracleCachesEdges) {
  const std::vector<Cell> cells = block(3, 3);
  MotionOracle o(make_body(cells), {}, {}, 5);
  const DockedState s = start_state(o, site("c00", Dir::pz), site("c10", Dir::pz));
  Timer t;
  const StepOutcome& a = o.crawl(s.sites[0], s.sites[1], site("c22", Dir::pz), s.q);
  const double first_ms = t.ms();
  ASSERT_TRUE(a) << a.reason;
  EXPECT_EQ(o.stats().evaluations, 1u);
  Timer t2;
  const StepOutcome& b = o.crawl(s.sites[0], s.sites[1], site("c22", Dir::pz), s.q);
  const double second_ms = t2.ms();
  EXPECT_EQ(o.stats().evaluations, 1u);
  EXPECT_EQ(o.stats().cache_hits, 1u);
  EXPECT_EQ(&a, &b);
  // Out of reach: answered by the reach table, no evaluation.
  const std::vector<Cell> long_row = block(9, 1);
  MotionOracle o2(make_body(long_row));
  const DockedState s2 = start_state(o2, site("c00", Dir::pz), site("c10", Dir::pz));
  const StepOutcome& far = o2.crawl(s2.sites[0], s2.sites[1], site("c80", Dir::pz), s2.q);
  EXPECT_FALSE(far);
  EXPECT_EQ(far.failure, PathFailure::not_reachable);
  EXPECT_EQ(o2.stats().evaluations, 0u);
  EXPECT_EQ(o2.stats().reach_rejections, 1u);
  // The step is a plan step that passes the verifier.
  EXPECT_TRUE(verified(cells, s, {*a.step}));
  std::cout << "[ path     ] one crawl evaluation " << first_ms << " ms, cached " << second_ms << " ms\n";
}

// free_crawls counts the free crawls among the first `targets` crawl targets of either end
// (the planner keeps a task's route only when its end leaves the arm two of them, so that
// the arm is not boxed in): checked against crawls evaluated one by one, and its cap
// `enough` only cuts the count short.
TEST(Path, FreeCrawlsCountsTheFreeOnesItTries) {
  const std::vector<Cell> cells = block(3, 3);
  for (std::size_t targets : {1u, 3u, 8u}) {
    MotionOracle o(make_body(cells), {}, {}, 5);
    const DockedState s = start_state(o, site("c00", Dir::pz), site("c11", Dir::pz));
    std::size_t expected = 0;
    const auto count = [&](const Site& base, const Site& end, const Joints& q) {
      std::size_t tried = 0;
      for (const Site& to : o.crawl_targets(base, end))
        if (++tried <= targets && o.crawl(base, end, to, q)) ++expected;
    };
    count(s.sites[0], s.sites[1], s.q);
    const auto back = o.switch_base(s.sites[0], s.sites[1], s.q);
    ASSERT_TRUE(back);
    count(s.sites[1], s.sites[0], *back);
    EXPECT_GT(expected, 0u) << targets << " targets";
    EXPECT_EQ(o.free_crawls(s, targets, 1000), expected) << targets << " targets";
    for (std::size_t enough = 1; enough <= expected + 1; ++enough)
      EXPECT_EQ(o.free_crawls(s, targets, enough), std::min(enough, expected)) << targets << " targets";
    EXPECT_TRUE(o.can_crawl(s, targets));
  }
}

// ---- crawl routes ----------------------------------------------------------------------------

TEST(Path, CrawlRoutePassesVerify) {
  const std::vector<Cell> cells = block(3, 3);
  const Configuration body = make_body(cells);
  MotionOracle o(body, {}, {}, 1);
  const DockedState s = start_state(o, site("c00", Dir::pz), site("c10", Dir::pz));
  for (const Site& goal : {site("c22", Dir::pz), site("c21", Dir::px), site("c22", Dir::nz), site("c00", Dir::nz)}) {
    Timer t;
    const Route r = plan_crawl(o, s, {goal});
    count(r, t.ms());
    ASSERT_TRUE(r) << to_string(goal) << ": " << r.reason;
    ASSERT_FALSE(r.steps.empty());
    EXPECT_TRUE(r.steps.back().to == goal);
    EXPECT_TRUE(r.end.sites[1] == goal);
    EXPECT_TRUE(verified(cells, s, r.steps)) << to_string(goal);
    EXPECT_TRUE(continuous(body, s, r.steps)) << to_string(goal);
    std::cout << "[ path     ] crawl to " << to_string(goal) << ": " << r.steps.size() << " motions, "
              << r.evaluations << " evaluations, " << r.cache_hits << " cache hits, " << r.expansions
              << " states expanded, " << t.ms() << " ms\n";
  }
}

// Whether a route of fewer than `d` crawls reaches a goal: breadth first over the same
// oracle, every edge of levels 0..d-3 and every goal edge of level d-2.
bool shorter_route_exists(MotionOracle& o, const DockedState& start, const std::vector<Site>& goals, int d) {
  const auto is_goal = [&](const Site& s) { return std::find(goals.begin(), goals.end(), s) != goals.end(); };
  if (is_goal(start.sites[0]) || is_goal(start.sites[1])) return d > 0;
  std::vector<DockedState> level{start};
  std::set<std::string> seen{o.state_key(*o.canonical(start))};
  for (int depth = 0; depth + 2 <= d; ++depth) {
    std::vector<DockedState> next;
    for (const DockedState& s : level)
      for (int e = 0; e < 2; ++e) {
        const Site base = s.sites[static_cast<std::size_t>(e)], from = s.sites[static_cast<std::size_t>(1 - e)];
        const auto q = e == 0 ? std::optional<Joints>(s.q) : o.switch_base(s.sites[0], s.sites[1], s.q);
        if (!q) continue;
        for (const Site& t : o.crawl_targets(base, from)) {
          if (depth + 2 == d && !is_goal(t)) continue;
          const StepOutcome& out = o.crawl(base, from, t, *q);
          if (!out) continue;
          if (is_goal(t)) return true;
          DockedState n{{base, t}, out.end_joints()};
          if (seen.insert(o.state_key(*o.canonical(n))).second) next.push_back(n);
        }
      }
    level = std::move(next);
  }
  return false;
}

TEST(Path, CrawlRouteHasTheFewestMotions) {
  for (const auto& cells : {block(3, 3), ell(4, 3)}) {
    const Configuration body = make_body(cells);
    MotionOracle o(body, {}, {}, 2);
    const DockedState s = start_state(o, site("c00", Dir::pz), site("c10", Dir::pz));
    int compared = 0;
    for (const Site& goal : {site("c20", Dir::pz), site("c20", Dir::nz), site("c00", Dir::ny), site("c02", Dir::px)}) {
      if (!o.free_site(goal)) continue;
      const Route r = plan_crawl(o, s, {goal});
      ASSERT_TRUE(r) << to_string(goal) << ": " << r.reason;
      const int d = static_cast<int>(r.steps.size());
      EXPECT_FALSE(shorter_route_exists(o, s, {goal}, d)) << to_string(goal) << " in " << d;
      EXPECT_TRUE(verified(cells, s, r.steps));
      ++compared;
    }
    EXPECT_GE(compared, 3);
  }
}

// hops_to is a lower bound on crawls (the search's heuristic rests on it): on random
// bodies, from random docked starts, every crawl route found to a random goal has at least
// min(hops) crawls, and breadth first over the oracle finds no route at all where hops says
// no chain of reach-table links leads to the goal.
TEST(Path, HopsAreALowerBoundOnCrawls) {
  std::mt19937_64 rng(test_args::seed(0x40b5ull));
  const int cases = test_args::cases(12);
  int routes = 0, cut_off = 0;
  for (int c = 0; c < cases; ++c) {
    const std::vector<Cell> cells = c % 3 == 0 ? block(5, 1) : c % 3 == 1 ? ell(4, 4) : block(3, 2, 2);
    MotionOracle o(make_body(cells), {}, {}, rng());
    const std::vector<Site> free = free_sites(o, cells);
    const Site a = free[rng() % free.size()];
    const auto partners = o.crawl_targets(a, a);
    ASSERT_FALSE(partners.empty());
    const Site b = partners[rng() % partners.size()];
    const auto q = o.docked_posture(a, b);
    if (!q) continue;
    const DockedState s{{a, b}, *q};
    const Site goal = free[rng() % free.size()];
    const std::vector<int> hops = o.hops_to({goal});
    EXPECT_EQ(hops[static_cast<std::size_t>(o.site_index(goal))], 0);
    const int ha = hops[static_cast<std::size_t>(o.site_index(a))], hb = hops[static_cast<std::size_t>(o.site_index(b))];
    const Route r = plan_crawl(o, s, {goal});
    if (ha < 0 && hb < 0) {
      ++cut_off;
      EXPECT_FALSE(r) << "case " << c;
      EXPECT_FALSE(shorter_route_exists(o, s, {goal}, 5)) << "case " << c;
      continue;
    }
    const int least = ha < 0 ? hb : hb < 0 ? ha : std::min(ha, hb);
    if (!r) continue;
    ++routes;
    EXPECT_GE(static_cast<int>(r.steps.size()), least) << "case " << c << ": " << to_string(a) << ", " << to_string(b)
                                                       << " to " << to_string(goal);
  }
  EXPECT_GT(routes, 0);
  std::cout << "[ path     ] hops bound " << routes << " routes, " << cut_off << " starts with no chain to the goal\n";
}

// A crawl whose dock failed whatever the start (no docking solution, or every one's dock
// line unreachable or meeting the body) is refused from other starts without an evaluation.
// The refusal must be exact: brute force evaluates each refused crawl again in a fresh
// oracle, from the start it was refused at, and it fails there too.
TEST(Path, DockFailuresAreRefusedFromEveryStart) {
  const std::vector<Cell> cells = block(4, 3);
  MotionOracle o(make_body(cells), {}, {}, 7);
  const std::vector<Site> free = free_sites(o, cells);
  std::size_t refused = 0, checked = 0;
  for (const Site& a : free)
    for (const Site& b : o.crawl_targets(a, a)) {
      const auto q = o.docked_posture(a, b);
      if (!q) continue;
      for (const Site& t : o.crawl_targets(a, b)) {
        const std::size_t before = o.stats().dock_rejections;
        const StepOutcome& out = o.crawl(a, b, t, *q);
        if (o.stats().dock_rejections == before) continue;
        ++refused;
        ASSERT_FALSE(out);
        MotionOracle fresh(make_body(cells), {}, {}, 7);
        const StepOutcome& again = fresh.crawl(a, b, t, *q);
        ++checked;
        // It fails in its dock, or earlier (backing out of b, which that start decides).
        EXPECT_FALSE(again) << to_string(a) << " " << to_string(b) << " -> " << to_string(t);
        EXPECT_EQ(again.failure, PathFailure::motion) << again.reason;
        if (checked >= 20) break;
      }
      if (checked >= 20) break;
    }
  EXPECT_GT(refused, 0u);
  std::cout << "[ path     ] dock refusals: " << refused << " (" << checked << " checked against a fresh evaluation)\n";
}

// The same for carries: a carry whose landing dock failed is refused from another start
// that holds the cell by the same grip and docking key (so the end's roll at the landing is
// the same). Each refusal, evaluated again in a fresh oracle, fails.
TEST(Path, CarryDockFailuresAreRefusedFromEveryStart) {
  const std::vector<Cell> cells = block(4, 3);
  MotionOracle o(make_body(cells), {}, {}, 13);
  const std::string held = "c21";  // the middle of the far row: the body holds without it
  std::mt19937_64 rng(test_args::seed(0xd0c5ull));
  std::uniform_real_distribution<double> angle(-2.0, 2.0);
  std::size_t refused = 0, checked = 0;
  for (const Vec3i at : {Vec3i{1, 1, 1}, Vec3i{2, 0, -1}, Vec3i{3, 2, 1}})
    for (const Rotation& turn : Rotation::all())
      for (const Cell& cell : cells) {
        if (cell.id == held) continue;
        for (Dir bf : kDirs) {
          const Site base{cell.id, bf};
          if (!o.free_site(base)) continue;
          for (Dir g : kDirs) {
            const Site grip{held, g};
            if (!o.free_site(grip, step(cell.at, bf))) continue;
            // Several starts at the same grip: the docking postures nearest to random angles.
            for (int k = 0; k < 3; ++k) {
              Joints near;
              for (int j = 0; j < near.size(); ++j) near[j] = angle(rng);
              const auto q = o.docked_posture(base, grip, near);
              if (!q) continue;
              const std::size_t before = o.stats().dock_rejections;
              const StepOutcome& out = o.carry(base, grip, at, turn, *q);
              if (o.stats().dock_rejections == before) continue;
              ++refused;
              ASSERT_FALSE(out);
              if (checked >= static_cast<std::size_t>(test_args::cases(20))) continue;
              MotionOracle fresh(make_body(cells), {}, {}, 13);
              const StepOutcome& again = fresh.carry(base, grip, at, turn, *q);
              ++checked;
              EXPECT_FALSE(again) << to_string(base) << " grip " << to_string(grip) << " to " << to_string(at);
              EXPECT_EQ(again.failure, PathFailure::motion) << again.reason;
            }
          }
        }
      }
  EXPECT_GT(refused, 0u);
  std::cout << "[ path     ] carry dock refusals: " << refused << " (" << checked
            << " checked against a fresh evaluation)\n";
}

// landing_docks_from is exact where it says no: every carry it rules out (base, grip,
// landing) fails when evaluated, from each docking posture at the grip. It is what lets
// plan_carry refuse a landing (PathFailure::no_landing) without spending an evaluation.
// Each "no" also names the body cells its dock lines met (landings_met), which the planner
// moves out of the way: only a "no" adds to them, never the held cell, and some do name one.
TEST(Path, LandingChecksAgreeWithCarryEvaluations) {
  const std::vector<Cell> cells = block(4, 3);
  MotionOracle o(make_body(cells), {}, {}, 11);
  const Configuration& body = o.body();
  const std::string held = "c21";  // the middle of the far row: the body holds without it
  std::vector<Site> free;
  for (const Cell& cell : cells)
    for (Dir d : kDirs)
      if (cell.id != held && o.free_site(Site{cell.id, d})) free.push_back(Site{cell.id, d});
  const Rotation turn = body.cell(body.find(held)).orientation;
  std::size_t ruled_out = 0, allowed = 0, named_by_no = 0;
  for (const Vec3i at : {Vec3i{1, 1, 1}, Vec3i{0, 0, 1}, Vec3i{2, 0, -1}, Vec3i{4, 1, 0}}) {
    for (const Site& base : free)
      for (Dir g : kDirs) {
        const Site grip{held, g};
        if (!o.free_site(grip) || !o.reach().reachable(body.cell(body.find(base.cell)).at, base.face,
                                                        body.cell(body.find(held)).at, g))
          continue;
        const std::map<std::string, std::size_t> met_before = o.landings_met();
        const bool docks = o.landing_docks_from(base, grip, at, turn);
        (docks ? allowed : ruled_out)++;
        if (docks) {
          EXPECT_EQ(o.landings_met(), met_before) << "a landing that docks named a cell in its way";
        }
        for (const auto& [id, n] : o.landings_met()) {
          EXPECT_NE(body.find(id), kNoCell) << id;
          EXPECT_NE(id, held) << "the held cell is in the way of its own landing";
          const auto was = met_before.find(id);
          if (n > (was == met_before.end() ? 0 : was->second)) named_by_no += !docks;
        }
        if (docks || ruled_out > 12) continue;
        const auto q = o.docked_posture(base, grip);
        if (!q) continue;
        const StepOutcome& out = o.carry(base, grip, at, turn, *q);
        EXPECT_FALSE(out) << to_string(base) << " grip " << to_string(grip) << " to " << to_string(at);
      }
  }
  EXPECT_GT(ruled_out, 0u);
  EXPECT_GT(allowed, 0u);
  EXPECT_GT(named_by_no, 0u);
  std::cout << "[ path     ] landing checks: " << ruled_out << " ruled out (" << named_by_no
            << " naming a cell in the way), " << allowed << " allowed\n";
}

// A landing no base can make says why: here a thruster would land in a pocket open only
// above, nozzle up, so each of its interfaces would face a cell and the arm would have no
// face to hold it by. Refused before any evaluation, with that reason (not "every docking
// posture meets the body", which is the answer only when some base was within reach).
TEST(Path, ALandingWithNothingToHoldSaysSo) {
  std::vector<Cell> cells = block(3, 3);
  for (const Vec3i p : {Vec3i{0, 1, 1}, Vec3i{2, 1, 1}, Vec3i{1, 0, 1}, Vec3i{1, 2, 1}})
    cells.push_back(make_cell(id_of(p.x, p.y, p.z), "controller", p));
  cells.push_back(make_cell("t", "thruster", {3, 0, 0}));
  MotionOracle o(make_body(cells));
  const DockedState s = start_state(o, site("c00", Dir::pz), site("c20", Dir::pz));
  const Route r = plan_carry(o, s, "t", {1, 1, 1}, Rotation{});
  EXPECT_EQ(r.failure, PathFailure::no_landing) << r.reason;
  EXPECT_NE(r.reason.find("no face to hold it by"), std::string::npos) << r.reason;
  EXPECT_EQ(r.evaluations, 0u);
}

// A random carry request, for the property tests below: a small body (a block, an L or a
// slab), a cell the body holds together without, an empty target beside another cell, and
// the arm docked at two free sites off that cell. Empty when the draw gives none.
struct CarryCase {
  std::vector<Cell> cells;
  std::string held;
  Vec3i at;
  DockedState start;
};
std::optional<CarryCase> random_carry(std::mt19937_64& rng, int c) {
  CarryCase k;
  k.cells = c % 3 == 0 ? block(3, 3) : c % 3 == 1 ? ell(4, 3) : block(3, 2, 2);
  const Configuration body = make_body(k.cells);
  k.held = k.cells[rng() % k.cells.size()].id;
  std::vector<bool> gone(body.size(), false);
  gone[body.find(k.held)] = true;
  if (!body.is_connected(gone)) return std::nullopt;
  // A target: an empty position beside another cell, away from where the cell is.
  std::vector<Vec3i> targets;
  for (const Cell& cell : k.cells)
    for (Dir d : kDirs) {
      const Vec3i t = step(cell.at, d);
      if (cell.id != k.held && !body.occupied(t)) targets.push_back(t);
    }
  k.at = targets[rng() % targets.size()];
  MotionOracle start_oracle(body);
  const std::vector<Site> free = free_sites(start_oracle, k.cells);
  const Site a = free[rng() % free.size()];
  const auto partners = start_oracle.crawl_targets(a, a);
  if (partners.empty() || a.cell == k.held) return std::nullopt;
  const Site b = partners[rng() % partners.size()];
  if (b.cell == k.held) return std::nullopt;
  const auto q = start_oracle.docked_posture(a, b);
  if (!q) return std::nullopt;
  k.start = DockedState{{a, b}, *q};
  return k;
}

// RouteOptions::landing_filter: a search with it tries carries only from bases whose dock
// line can set the cell down (landing_docks_from). Checked on carries in random bodies: every
// route found with it is verified, and each of its carry steps starts from a base that the
// landing check, asked in the body as it stands at that step, allows. How many carries plan
// with and without it is printed, not asserted: the filter changes which routes are found.
TEST(Path, LandingFilterCarriesOnlyFromBasesThatCanLand) {
  std::mt19937_64 rng(test_args::seed(0x1a4dull));
  const int cases = test_args::cases(16);
  int with = 0, without = 0, tried = 0;
  for (int c = 0; c < cases; ++c) {
    const auto k = random_carry(rng, c);
    if (!k) continue;
    const std::vector<Cell>& cells = k->cells;
    const Configuration body = make_body(cells);
    const std::string& held = k->held;
    const Vec3i at = k->at;
    const DockedState& s = k->start;
    ++tried;
    RouteOptions filtered;
    filtered.landing_filter = true;
    MotionOracle o(body, {}, {}, 5);
    const Route r = plan_carry(o, s, held, at, Rotation{}, filtered);
    MotionOracle plain(body, {}, {}, 5);
    without += plan_carry(plain, s, held, at, Rotation{}) ? 1 : 0;
    if (!r) continue;
    ++with;
    EXPECT_TRUE(verified(cells, s, r.steps)) << "case " << c;
    std::vector<Cell> now = cells;
    for (const Step& st : r.steps) {
      if (st.op == StepOp::carry) {
        MotionOracle here(make_body(now));
        const MovedCell& m = st.moved.at(0);
        EXPECT_TRUE(here.landing_docks_from(st.base, st.from, m.at, m.orientation))
            << "case " << c << ": carry of '" << m.cell << "' to " << to_string(m.at) << " from " << to_string(st.base);
      }
      for (const MovedCell& m : st.moved)
        for (Cell& cell : now)
          if (cell.id == m.cell) {
            cell.at = m.at;
            cell.orientation = m.orientation;
          }
    }
  }
  EXPECT_GT(with, 0);
  std::cout << "[ path     ] landing filter: " << with << " of " << tried << " carries planned with it, " << without
            << " without\n";
}

// A carry search that stops short of its evaluation budget gives the answer the same search
// gives with a larger one: the budget only cuts a search off, it never steers it. The planner
// relies on this when it retries a put-off task with a small budget
// (PlanOptions::retry_evaluations): a failure within the small budget is final, only one that
// used it all is tried again with the full one. Checked on random carries with the planner's
// budgets (3 parks, 3000 evaluations) against small budgets drawn per case.
TEST(Path, SmallerBudgetsOnlyCutSearchesShort) {
  std::mt19937_64 rng(test_args::seed(0xb0d9e7ull));
  const int cases = test_args::cases(16);
  int compared = 0, cut = 0, routed = 0;
  for (int c = 0; c < cases; ++c) {
    const auto k = random_carry(rng, c);
    if (!k) continue;
    RouteOptions full;
    full.max_parks = 3;
    full.max_evaluations = 3000;
    RouteOptions small = full;
    small.max_evaluations = std::size_t{10} << (rng() % 5);  // 10 to 160
    MotionOracle a(make_body(k->cells), {}, {}, 7), b(make_body(k->cells), {}, {}, 7);
    const Route r_small = plan_carry(a, k->start, k->held, k->at, Rotation{}, small);
    EXPECT_LE(r_small.evaluations, small.max_evaluations) << "case " << c;
    if (r_small.evaluations >= small.max_evaluations) {
      ++cut;
      continue;
    }
    ++compared;
    const Route r_full = plan_carry(b, k->start, k->held, k->at, Rotation{}, full);
    EXPECT_EQ(r_small.failure, r_full.failure) << "case " << c << ": " << r_small.reason << " | " << r_full.reason;
    EXPECT_EQ(r_small.evaluations, r_full.evaluations) << "case " << c;
    ASSERT_EQ(r_small.steps.size(), r_full.steps.size()) << "case " << c;
    for (std::size_t i = 0; i < r_small.steps.size(); ++i) {
      const Step &x = r_small.steps[i], &y = r_full.steps[i];
      EXPECT_TRUE(x.op == y.op && x.base == y.base && x.from == y.from && x.to == y.to &&
                  x.joints.q == y.joints.q)
          << "case " << c << ", step " << i;
    }
    if (r_small) ++routed;
  }
  EXPECT_GT(compared, 0);
  std::cout << "[ path     ] smaller budgets: " << compared << " searches ended within them (" << routed
            << " routed), each as with 3000 evaluations; " << cut << " used them all\n";
}

// A restarted oracle answers as a new one: the planner keeps a task's oracle for the tasks
// tried after it in the same body (MotionOracle::restart), so a search after a restart must
// route, count and name the cells in its way exactly as the same search in a new oracle of
// that body and seed, whatever an earlier search asked; only what it costs in time may
// differ (evaluations it finds answered are not planned again, stats().reused). Checked on
// pairs of random carries in one body from one arm state with the planner's budgets: the
// second after the first, then again, against a new oracle; and the search made again
// reuses every evaluation of its oracle.
TEST(Path, ARestartedOracleAnswersAsANewOne) {
  std::mt19937_64 rng(test_args::seed(0x5e57a7ull));
  const int cases = test_args::cases(30);
  int compared = 0;
  std::size_t reused = 0, evaluations = 0;
  const auto same_route = [](const Route& x, const Route& y) {
    if (x.failure != y.failure || x.reason != y.reason || x.evaluations != y.evaluations ||
        x.cache_hits != y.cache_hits || x.parks != y.parks || x.steps.size() != y.steps.size())
      return false;
    for (std::size_t i = 0; i < x.steps.size(); ++i) {
      const Step &a = x.steps[i], &b = y.steps[i];
      if (!(a.op == b.op && a.base == b.base && a.from == b.from && a.to == b.to && a.joints.q == b.joints.q))
        return false;
    }
    return true;
  };
  const auto same_counts = [](const MotionOracle& x, const MotionOracle& y) {
    const OracleStats &a = x.stats(), &b = y.stats();
    return a.evaluations == b.evaluations && a.cache_hits == b.cache_hits && a.dock_rejections == b.dock_rejections &&
           a.reach_rejections == b.reach_rejections && x.carries_stuck_on() == y.carries_stuck_on() &&
           x.landings_met() == y.landings_met();
  };
  for (int c = 0; c < cases; ++c) {
    const auto first = random_carry(rng, c);
    auto second = random_carry(rng, c);  // the same body (c picks it), another carry
    if (!first || !second) continue;
    // From where the first one started, as the planner's searches in one body do.
    if (first->start.sites[0].cell == second->held || first->start.sites[1].cell == second->held) continue;
    second->start = first->start;
    RouteOptions opt;
    opt.max_parks = 3;
    opt.max_evaluations = 3000;
    opt.landing_filter = c % 2 == 0;
    const Configuration body = make_body(second->cells);
    MotionOracle kept(body, {}, {}, 9), fresh(body, {}, {}, 9);
    plan_carry(kept, first->start, first->held, first->at, Rotation{}, opt);
    kept.restart();
    const Route r = plan_carry(kept, second->start, second->held, second->at, Rotation{}, opt);
    const Route expected = plan_carry(fresh, second->start, second->held, second->at, Rotation{}, opt);
    ++compared;
    EXPECT_TRUE(same_route(r, expected)) << "case " << c << ": " << r.reason << " | " << expected.reason;
    EXPECT_TRUE(same_counts(kept, fresh)) << "case " << c;
    reused += kept.stats().reused;
    evaluations += kept.stats().evaluations;
    kept.restart();
    const Route again = plan_carry(kept, second->start, second->held, second->at, Rotation{}, opt);
    EXPECT_TRUE(same_route(again, expected)) << "case " << c << ", made again";
    EXPECT_TRUE(same_counts(kept, fresh)) << "case " << c << ", made again";
    EXPECT_EQ(kept.stats().reused, kept.stats().evaluations) << "case " << c << ", made again";
  }
  EXPECT_GT(compared, 0);
  EXPECT_GT(reused, 0u);
  std::cout << "[ path     ] restarted oracles: " << compared << " searches as in a new oracle; " << reused << " of "
            << evaluations << " evaluations answered from the search before\n";
}

TEST(Path, BudgetAndStopAreHonoured) {
  const std::vector<Cell> cells = block(4, 4);
  MotionOracle o(make_body(cells));
  const DockedState s = start_state(o, site("c00", Dir::pz), site("c10", Dir::pz));
  RouteOptions tiny;
  tiny.max_evaluations = 1;
  Timer t;
  const Route r = plan_crawl(o, s, {site("c33", Dir::nz)}, tiny);
  EXPECT_FALSE(r);
  EXPECT_EQ(r.failure, PathFailure::budget);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_LE(r.evaluations, 1u);
  EXPECT_LT(t.ms(), 5000.0);
  RouteOptions few;
  few.max_expansions = 1;
  const Route r2 = plan_crawl(o, s, {site("c33", Dir::nz)}, few);
  EXPECT_EQ(r2.failure, PathFailure::budget);
  EXPECT_LE(r2.expansions, 1u);
  int asked = 0;
  RouteOptions stop;
  stop.stop = [&] { return ++asked > 3; };
  const Route r3 = plan_crawl(o, s, {site("c33", Dir::nz)}, stop);
  EXPECT_EQ(r3.failure, PathFailure::stopped);
  EXPECT_FALSE(r3.reason.empty());
  // A goal that is no free site: reported, never searched.
  const Route r4 = plan_crawl(o, s, {site("c11", Dir::px)});
  EXPECT_EQ(r4.failure, PathFailure::unreachable);
  EXPECT_FALSE(r4.reason.empty());
  EXPECT_EQ(r4.evaluations, 0u);
}

// A goal that is not a free site (a thruster's nozzle face) is reported at once; on a tiny
// body the search over every reachable state ends, with a route or a reason, never a hang.
TEST(Path, UnreachableGoalIsReported) {
  std::vector<Cell> cells = block(2, 1);
  cells.push_back(make_cell("t", "thruster", {2, 0, 0}, Rotation::from_z(Dir::px)));
  MotionOracle o(make_body(cells));
  const DockedState s = start_state(o, site("c00", Dir::pz), site("c10", Dir::pz));
  const Route r = plan_crawl(o, s, {site("t", Dir::px)});
  EXPECT_EQ(r.failure, PathFailure::unreachable);
  RouteOptions opt;
  opt.max_evaluations = 100000;
  const Route r2 = plan_crawl(o, s, {site("t", Dir::ny)}, opt);
  if (r2) {
    EXPECT_TRUE(verified(cells, s, r2.steps));
  } else {
    EXPECT_EQ(r2.failure, PathFailure::unreachable) << r2.reason;
  }
}

// ---- carry ------------------------------------------------------------------------------------

TEST(Path, CarryRoutePassesVerify) {
  const std::vector<Cell> cells = block(3, 3);
  const Configuration body = make_body(cells);
  MotionOracle o(body, {}, {}, 3);
  const DockedState s = start_state(o, site("c00", Dir::pz), site("c10", Dir::pz));
  Timer t;
  const Route r = plan_carry(o, s, "c22", {1, 1, 1}, Rotation{});
  count(r, t.ms());
  ASSERT_TRUE(r) << r.reason;
  ASSERT_FALSE(r.steps.empty());
  EXPECT_EQ(r.steps.back().op, StepOp::carry);
  EXPECT_EQ(r.steps.back().moved.at(0).at, (Vec3i{1, 1, 1}));
  EXPECT_TRUE(verified(cells, s, r.steps));
  EXPECT_TRUE(continuous(body, s, r.steps));
  std::cout << "[ path     ] carry c22 to [1, 1, 1]: " << r.steps.size() << " motions, " << r.evaluations
            << " evaluations, " << t.ms() << " ms\n";
  // A carry that breaks the body is refused before any motion: c11 in a plus shape.
  std::vector<Cell> plus = {make_cell("a", "power", {0, 0, 0}), make_cell("b", "power", {1, 0, 0}),
                            make_cell("c", "power", {2, 0, 0})};
  MotionOracle o2(make_body(plus));
  const DockedState s2 = start_state(o2, site("a", Dir::pz), site("c", Dir::pz));
  const Route r2 = plan_carry(o2, s2, "b", {1, 0, 1}, Rotation{});
  EXPECT_EQ(r2.failure, PathFailure::body_breaks) << r2.reason;
  EXPECT_EQ(r2.evaluations, 0u);
}

// The oracle answers whether the body holds without a carried cell and after it lands once
// per landing (MotionOracle::check_landing_body), whatever the base, grip or posture that
// asks. The property: that answer is not reused for what does depend on them. A grip whose
// end would face a cell after landing is refused after another grip asked for the same
// landing, and the answers do not depend on which asks first. The postures are not docked,
// so every request ends before any motion: the answers are the body checks' alone.
TEST(Path, LandingBodyCheckIsSharedOnlyWhereItMayBe) {
  // A row of four with cells above both ends of the landing [1, 0, 1]: c30 lands between
  // c01 and c21, its +x grip then facing c21, its +z grip facing nothing.
  std::vector<Cell> cells = block(4, 1);
  cells.push_back(make_cell("c01", "power", {0, 0, 1}));
  cells.push_back(make_cell("c21", "power", {2, 0, 1}));
  const Configuration body = make_body(cells);
  const Site base = site("c00", Dir::ny), up = site("c30", Dir::pz), side = site("c30", Dir::px);
  const Joints zero = Joints::Zero();
  for (bool up_first : {true, false}) {
    MotionOracle o(body);
    const auto ask = [&](const Site& grip) { return o.carry(base, grip, {1, 0, 1}, Rotation{}, zero); };
    const StepOutcome first = ask(up_first ? up : side), second = ask(up_first ? side : up);
    const StepOutcome& by_up = up_first ? first : second;
    const StepOutcome& by_side = up_first ? second : first;
    EXPECT_NE(by_up.reason.find("start posture is not docked"), std::string::npos) << by_up.reason;
    EXPECT_EQ(by_side.failure, PathFailure::invalid_request);
    EXPECT_NE(by_side.reason.find("faces a cell"), std::string::npos) << by_side.reason;
    EXPECT_EQ(o.stats().evaluations, 0u);
    // A landing that breaks the body is refused the same way from every base.
    const StepOutcome breaks = o.carry(base, site("c10", Dir::py), {3, 0, 1}, Rotation{}, zero);
    const StepOutcome again = o.carry(site("c30", Dir::ny), site("c10", Dir::py), {3, 0, 1}, Rotation{}, zero);
    EXPECT_EQ(breaks.failure, PathFailure::body_breaks) << breaks.reason;
    EXPECT_EQ(again.failure, PathFailure::body_breaks) << again.reason;
    EXPECT_EQ(again.reason, breaks.reason);
  }
}

// Lazy crawls (RouteOptions::lazy_crawls, experimental): crawl edges are taken on trust and
// only a route's own crawls are evaluated, when it reaches its goal. The property: lazy
// crawl and carry routes pass the verifier and are continuous (each crawl evaluated from the
// posture the one before really ended in, not the guess it was taken with), end where they
// were sent, and the same input gives the same steps. Fewer evaluations is not a law: on the
// L the crawls taken on trust fail often enough to cost more (24 against 20), on the block
// fewer (8 against 9); both are printed.
TEST(Path, LazyCrawlsRoutePassesVerify) {
  for (const auto& cells : {block(3, 3), ell(4, 3)}) {
    const Configuration body = make_body(cells);
    RouteOptions lazy;
    lazy.lazy_crawls = true;
    std::size_t lazy_evals = 0, eager_evals = 0;
    for (const Site& goal : {site("c20", Dir::pz), site("c20", Dir::nz), site("c00", Dir::ny), site("c02", Dir::px)}) {
      MotionOracle o(body, {}, {}, 2), again(body, {}, {}, 2), eager(body, {}, {}, 2);
      if (!o.free_site(goal)) continue;
      const DockedState s = start_state(o, site("c00", Dir::pz), site("c10", Dir::pz));
      const Route r = plan_crawl(o, s, {goal}, lazy);
      ASSERT_TRUE(r) << to_string(goal) << ": " << r.reason;
      ASSERT_FALSE(r.steps.empty());
      EXPECT_TRUE(r.end.sites[1] == goal);
      EXPECT_TRUE(verified(cells, s, r.steps)) << to_string(goal);
      EXPECT_TRUE(continuous(body, s, r.steps)) << to_string(goal);
      EXPECT_TRUE(same_steps(r.steps, plan_crawl(again, s, {goal}, lazy).steps));
      const Route e = plan_crawl(eager, s, {goal});
      ASSERT_TRUE(e) << e.reason;
      lazy_evals += r.evaluations;
      eager_evals += e.evaluations;
    }
    if (cells.size() == 9) {  // the 3 x 3 block: its corner c22 onto the middle
      MotionOracle o(body, {}, {}, 3), eager(body, {}, {}, 3);
      const DockedState s = start_state(o, site("c00", Dir::pz), site("c10", Dir::pz));
      const Route r = plan_carry(o, s, "c22", {1, 1, 1}, Rotation{}, lazy);
      ASSERT_TRUE(r) << r.reason;
      EXPECT_EQ(r.steps.back().op, StepOp::carry);
      EXPECT_EQ(r.steps.back().moved.at(0).at, (Vec3i{1, 1, 1}));
      EXPECT_TRUE(verified(cells, s, r.steps));
      EXPECT_TRUE(continuous(body, s, r.steps));
      const Route e = plan_carry(eager, s, "c22", {1, 1, 1}, Rotation{});
      ASSERT_TRUE(e) << e.reason;
      lazy_evals += r.evaluations;
      eager_evals += e.evaluations;
    }
    std::cout << "[ path     ] lazy crawls, " << cells.size() << " cells: " << lazy_evals
              << " evaluations for the crawls and the carry; eager " << eager_evals << "\n";
  }
}

// A search run with first_free evaluations (the planner's way) finds the same route as one
// that measures every clearance, and reevaluate() with the freest pick turns each of its
// steps into exactly the step the measuring oracle gives for that edge: same seed, same
// candidates, same end posture. Checked on crawl routes in random bodies and on a carry
// with a park, where the body changes mid-route.
TEST(Path, FirstFreeSearchRefinesToTheFreestSteps) {
  std::mt19937_64 rng(test_args::seed(0x51f7ull));
  const int cases = test_args::cases(6);
  JointPlanOptions first_free;
  first_free.pick = CandidatePick::first_free;
  int routes = 0;
  for (int c = 0; c < cases; ++c) {
    const std::vector<Cell> cells = c % 2 ? block(4, 4) : ell(4, 3);
    const Configuration body = make_body(cells);
    const std::uint64_t seed = rng();
    MotionOracle fast(body, {}, first_free, seed), full(body, {}, {}, seed);
    const std::vector<Site> free = free_sites(fast, cells);
    const Site a = free[rng() % free.size()];
    const auto targets = fast.crawl_targets(a, a);
    if (targets.empty()) continue;
    const Site b = targets[rng() % targets.size()];
    const auto q = fast.docked_posture(a, b);
    if (!q) continue;
    const DockedState s{{a, b}, *q};
    const Site goal = free[rng() % free.size()];
    RouteOptions opt;
    opt.max_evaluations = 150;
    const Route r1 = plan_crawl(fast, s, {goal}, opt), r2 = plan_crawl(full, s, {goal}, opt);
    ASSERT_EQ(r1.ok(), r2.ok()) << "case " << c;
    ASSERT_EQ(r1.steps.size(), r2.steps.size()) << "case " << c;
    routes += r1.ok();
    for (std::size_t k = 0; k < r1.steps.size(); ++k) {
      EXPECT_FALSE(r1.steps[k].clearance.has_value());  // first_free: unmeasured
      const StepOutcome again = fast.reevaluate(r1.steps[k], r1.steps[k].joints.q.front(), CandidatePick::freest);
      ASSERT_TRUE(again) << again.reason;
      EXPECT_EQ(again.step->joints.q, r2.steps[k].joints.q) << "case " << c << " step " << k;
      EXPECT_EQ(again.step->joints.t, r2.steps[k].joints.t);
      EXPECT_EQ(again.step->clearance, r2.steps[k].clearance);
      EXPECT_EQ(again.step->joints.q.back(), r1.steps[k].joints.q.back());
    }
  }
  EXPECT_GT(routes, 0);

  // A carry that has to park on the way (ParkAndRegripPassesVerify's bar of 8).
  const std::vector<Cell> bar = block(8, 1);
  const Configuration body = make_body(bar);
  MotionOracle fast(body, {}, first_free, 7);
  const DockedState s = start_state(fast, site("c00", Dir::pz), site("c10", Dir::pz));
  const Route r = plan_carry(fast, s, "c00", {8, 0, 0}, Rotation{});
  ASSERT_TRUE(r) << r.reason;
  EXPECT_GE(r.parks, 1u);
  // Refine step by step in the body as each step leaves it; the refined route verifies,
  // clearances included.
  std::vector<Cell> now = bar;
  std::vector<Step> refined;
  for (const Step& st : r.steps) {
    MotionOracle o(make_body(now), {}, first_free, 7);
    StepOutcome again = o.reevaluate(st, st.joints.q.front(), CandidatePick::freest);
    ASSERT_TRUE(again) << again.reason;
    EXPECT_EQ(again.step->joints.q.back(), st.joints.q.back());
    EXPECT_TRUE(again.step->clearance.has_value());
    for (const MovedCell& m : st.moved)
      for (Cell& cell : now)
        if (cell.id == m.cell) {
          cell.at = m.at;
          cell.orientation = m.orientation;
        }
    refined.push_back(std::move(*again.step));
  }
  EXPECT_TRUE(verified(bar, s, refined));
}

// A rigid group of two cells (c22 and c12 beside it) moves so that c22 lands on c11 and c12
// on c01: one carry_group step listing both cells, which passes the verifier.
TEST(Path, GroupCarryPassesVerify) {
  const std::vector<Cell> cells = block(3, 3);
  const Configuration body = make_body(cells);
  MotionOracle o(body, {}, {}, 3);
  const DockedState s = start_state(o, site("c00", Dir::pz), site("c10", Dir::pz));
  Timer t;
  const Route r = plan_group_carry(o, s, {"c22", "c12"}, {1, 2, 1}, Rotation{});
  count(r, t.ms());
  ASSERT_TRUE(r) << r.reason;
  const Step& last = r.steps.back();
  EXPECT_EQ(last.op, StepOp::carry_group);
  ASSERT_EQ(last.moved.size(), 2u);
  EXPECT_EQ(last.moved[0].cell, "c22");
  EXPECT_EQ(last.moved[0].at, (Vec3i{1, 2, 1}));
  EXPECT_EQ(last.moved[1].cell, "c12");
  EXPECT_EQ(last.moved[1].at, (Vec3i{0, 2, 1}));
  EXPECT_TRUE(last.from.cell == "c22" || last.from.cell == "c12");
  EXPECT_NE(last.base.cell, "c22");
  EXPECT_NE(last.base.cell, "c12");
  EXPECT_TRUE(verified(cells, s, r.steps));
  EXPECT_TRUE(continuous(body, s, r.steps));
  std::cout << "[ path     ] group carry {c22, c12} to [1, 2, 1]: " << r.steps.size() << " motions, " << r.evaluations
            << " evaluations, " << t.ms() << " ms\n";
  // The oracle's group edge directly, and its cache.
  const std::size_t before = o.stats().evaluations, hits = o.stats().cache_hits;
  const StepOutcome& again =
      o.carry_group(last.base, last.from, {"c22", "c12"}, {1, 2, 1}, Rotation{}, last.joints.q.front());
  ASSERT_TRUE(again) << again.reason;
  EXPECT_EQ(o.stats().evaluations, before);
  EXPECT_EQ(o.stats().cache_hits, hits + 1);
  EXPECT_TRUE(same_steps({*again.step}, {last}));
  // Refused before any motion: a group that is not connected among itself, a group whose
  // removal cuts the body, a landing that overlaps a staying cell.
  const Route r2 = plan_group_carry(o, s, {"c22", "c00"}, {1, 1, 1}, Rotation{});
  EXPECT_EQ(r2.failure, PathFailure::invalid_request) << r2.reason;
  const std::vector<Cell> row = block(4, 1);
  MotionOracle o3(make_body(row));
  const DockedState s3 = start_state(o3, site("c00", Dir::pz), site("c30", Dir::pz));
  const Route r3 = plan_group_carry(o3, s3, {"c10", "c20"}, {1, 0, 1}, Rotation{});
  EXPECT_EQ(r3.failure, PathFailure::body_breaks) << r3.reason;
  EXPECT_EQ(r3.evaluations, 0u);
  const Route r4 = plan_group_carry(o, s, {"c22", "c12"}, {1, 1, 0}, Rotation{});
  EXPECT_EQ(r4.failure, PathFailure::invalid_request) << r4.reason;
  EXPECT_EQ(o3.stats().evaluations, 0u);
}

// Carrying the end cell of a 1×8 bar to the far end, one past the other end cell: no free
// site of the bar reaches both the cell and the landing, so no single carry exists (refused
// by the reach table, no evaluation). With a park the cell is set down part way, the arm
// regrips it, and carries it on; the whole route passes the verifier.
TEST(Path, ParkAndRegripPassesVerify) {
  const std::vector<Cell> cells = block(8, 1);
  const DockedState s0 = start_in(cells, site("c00", Dir::pz), site("c10", Dir::pz));
  {
    MotionOracle o(make_body(cells), {}, {}, 7);
    RouteOptions none;
    none.max_parks = 0;
    const Route r = plan_carry(o, s0, "c00", {8, 0, 0}, Rotation{}, none);
    EXPECT_EQ(r.failure, PathFailure::not_reachable) << r.reason;
    EXPECT_EQ(r.evaluations, 0u);
    EXPECT_FALSE(r.reason.empty());
  }
  std::vector<Step> first;
  for (int run = 0; run < 2; ++run) {
    MotionOracle o(make_body(cells), {}, {}, 7);
    Timer t;
    const Route r = plan_carry(o, s0, "c00", {8, 0, 0}, Rotation{});
    if (run == 0) count(r, t.ms());
    ASSERT_TRUE(r) << r.reason;
    EXPECT_EQ(r.parks, 1u);
    const auto carries = std::count_if(r.steps.begin(), r.steps.end(), [](const Step& st) { return st.op == StepOp::carry; });
    EXPECT_EQ(carries, 2);
    EXPECT_EQ(r.steps.back().moved.at(0).at, (Vec3i{8, 0, 0}));
    EXPECT_TRUE(verified(cells, s0, r.steps));
    if (run == 0) {
      first = r.steps;
      std::cout << "[ path     ] 1x8 bar, c00 to [8, 0, 0] with a park at " << to_string(std::find_if(r.steps.begin(), r.steps.end(), [](const Step& st) { return !st.moved.empty(); })->moved[0].at)
                << ": " << r.steps.size() << " motions, " << r.evaluations << " evaluations, " << t.ms() << " ms\n";
    } else {
      EXPECT_TRUE(same_steps(first, r.steps));  // deterministic across runs
    }
  }
  // A target the reach table allows from some base but no motion achieves within the
  // direct search's share: parked instead (1x6 bar, c00 to [6, 0, 0]).
  const std::vector<Cell> bar6 = block(6, 1);
  MotionOracle o6(make_body(bar6), {}, {}, 7);
  const DockedState s6 = start_state(o6, site("c00", Dir::pz), site("c10", Dir::pz));
  Timer t6;
  const Route r6 = plan_carry(o6, s6, "c00", {6, 0, 0}, Rotation{});
  count(r6, t6.ms());
  ASSERT_TRUE(r6) << r6.reason;
  EXPECT_LE(r6.evaluations, RouteOptions{}.max_evaluations);
  EXPECT_TRUE(verified(bar6, s6, r6.steps));
  std::cout << "[ path     ] 1x6 bar, c00 to [6, 0, 0]: " << r6.steps.size() << " motions, " << r6.parks << " park(s), "
            << r6.evaluations << " evaluations, " << t6.ms() << " ms\n";
}

// Transport: a carry farther than two carries reach (reach table). A chain of parks is planned
// on the reach table before any motion is evaluated, then flown hop by hop with crawls
// between; the whole route passes the verifier and is the same across runs.
void transport_case(const std::vector<Cell>& cells, const Site& a, const Site& b, const std::string& cell, Vec3i at,
                    std::size_t min_parks, const char* name) {
  const DockedState s0 = [&] {
    MotionOracle o(make_body(cells));
    return start_state(o, a, b);
  }();
  RouteOptions opt;
  opt.max_evaluations = 2000;
  {
    MotionOracle o(make_body(cells), {}, {}, 7);
    RouteOptions old = opt;
    old.max_transport_parks = 0;
    old.max_parks = 0;
    const Route r = plan_carry(o, s0, cell, at, Rotation{}, old);
    EXPECT_EQ(r.failure, PathFailure::not_reachable) << r.reason;
    EXPECT_EQ(r.evaluations, 0u);
  }
  std::vector<Step> first;
  for (int run = 0; run < 2; ++run) {
    MotionOracle o(make_body(cells), {}, {}, 7);
    Timer t;
    const Route r = plan_carry(o, s0, cell, at, Rotation{}, opt);
    if (run == 0) count(r, t.ms());
    ASSERT_TRUE(r) << r.reason;
    EXPECT_GE(r.parks, min_parks);
    const auto carries =
        std::count_if(r.steps.begin(), r.steps.end(), [](const Step& st) { return st.op == StepOp::carry; });
    EXPECT_EQ(static_cast<std::size_t>(carries), r.parks + 1);
    EXPECT_EQ(r.steps.back().moved.at(0).at, at);
    EXPECT_LE(r.evaluations, opt.max_evaluations);
    EXPECT_TRUE(verified(cells, s0, r.steps));
    if (run == 0) {
      first = r.steps;
      std::cout << "[ path     ] " << name << ", " << cell << " to " << to_string(at) << ": " << r.steps.size()
                << " motions, " << r.parks << " park(s) at";
      for (const Step& st : r.steps)
        if (st.op == StepOp::carry && st.moved[0].at != at) std::cout << " " << to_string(st.moved[0].at);
      std::cout << ", " << r.evaluations << " evaluations, " << t.ms() << " ms\n";
    } else {
      EXPECT_TRUE(same_steps(first, r.steps));
    }
  }
}

TEST(Path, TransportAlongABarPassesVerify) {
  transport_case(block(12, 1), site("c00", Dir::pz), site("c10", Dir::pz), "c00", {12, 0, 0}, 1, "1x12 bar");
}

TEST(Path, TransportAroundAnLPassesVerify) {
  // The far end of one leg of an L to beyond the far end of the other.
  transport_case(ell(7, 7), site("c06", Dir::pz), site("c05", Dir::pz), "c06", {7, 0, 0}, 1, "7+7 L");
}

// The body of an example before task k+1 of its paper plan (replayed at the task level: cells
// teleported, no arm), that task, and the id of the cell it carries (a group: the held one).
struct PaperTaskBody {
  std::vector<Cell> cells;
  Configuration body;
  Task task;
  std::string cell;
};
std::optional<PaperTaskBody> paper_task(const std::string& example, std::size_t k) {
  auto p = io::load_problem(std::string(CELLSAT_SOURCE_DIR) + "/data/examples/" + example + "/problem.yaml");
  if (!p) return std::nullopt;
  const TaskResult tasks = plan_tasks_paper(*p);
  if (!tasks || k >= tasks.plan->tasks.size()) return std::nullopt;
  PaperTaskBody out{{}, replay(*p, *tasks.plan).at(k), tasks.plan->tasks[k], {}};
  for (CellIndex i = 0; i < out.body.size(); ++i) out.cells.push_back(out.body.cell(i));
  out.cell = out.body.cell(out.task.moves.at(0).cell).id;
  return out;
}

// The route options the planner gives a paper task (route_task): `times` the default
// motion evaluations (16 there; a test may need fewer) and twice the park positions.
RouteOptions paper_route(std::size_t times = 16) {
  RouteOptions o = PlanOptions::default_route();
  o.max_evaluations *= times;
  o.park_candidates *= 2;
  return o;
}
// The paper planner's pick: the first free candidate (about four times faster here).
JointPlanOptions first_free_pick() {
  JointPlanOptions o;
  o.pick = CandidatePick::first_free;
  return o;
}
// Task t's first move carried from s0 with `options`, in a fresh oracle as the paper planner
// has it (the first free candidate, seed 7): each call starts cold, so two calls with one
// switch apart compare that switch alone.
Route carry_paper_task(const PaperTaskBody& t, const DockedState& s0, const RouteOptions& options) {
  MotionOracle o(make_body(t.cells), {}, first_free_pick(), 7);
  const TaskMove& m = t.task.moves.at(0);
  return plan_carry(o, s0, t.cell, m.to, m.orientation, options);
}

// Short hops: the paper plan of sat28 melts 'com01', a communication cell with its dish up,
// from [1, 3, 0] across the plate to [11, 5, 0]. Along the fewest hops (one park) every
// long carry meets the dishes, nozzles and panels of the plate and the search uses its 3000
// evaluations; the second transport, hops of at most 3 cells, gets it there. The property:
// with short hops the route passes the verifier and each of its carries is at most 3 cells
// long (the first transport found nothing), and without them the same search fails (both
// without RouteOptions::last_park_as_landed and remember_failed_legs, below). About 20 s in Release: it skips under
// the sanitizers.
TEST(Path, ShortHopsCarryWhereTheFewestHopsFail) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "about 20 s in Release; its search is exercised by the transport tests";
#endif
  const auto at14 = paper_task("sat28", 13);
  ASSERT_TRUE(at14);
  const std::vector<Cell>& cells = at14->cells;
  const Configuration& body = at14->body;
  const Task& task = at14->task;
  ASSERT_EQ(task.moves.size(), 1u);
  const std::string& cell = at14->cell;
  ASSERT_EQ(cell, "com01");
  const DockedState s0 = start_in(cells, site("pwr05", Dir::pz), site("cmp05", Dir::pz));
  RouteOptions with = PlanOptions::default_route();
  // Since the transports park last as the cell lands, the fewest hops route this carry too
  // (in about 1900 evaluations; 1700 remembering failed legs): the case shows the short hops
  // with both off.
  with.last_park_as_landed = false;
  with.remember_failed_legs = false;
  RouteOptions without = with;
  without.short_hop_cells = 0;
  MotionOracle a(make_body(cells), {}, {}, 7), b(make_body(cells), {}, {}, 7);
  const Route r = plan_carry(a, s0, cell, task.moves[0].to, task.moves[0].orientation, with);
  ASSERT_TRUE(r) << r.reason;
  EXPECT_LE(r.evaluations, with.max_evaluations);
  EXPECT_TRUE(verified(cells, s0, r.steps));
  std::size_t longest = 0;  // in cells (L1), over the route's carries
  Vec3i at = body.cell(body.find(cell)).at;
  for (const Step& st : r.steps)
    if (st.op == StepOp::carry) {
      longest = std::max<std::size_t>(longest, static_cast<std::size_t>(l1(st.moved[0].at - at)));
      at = st.moved[0].at;
    }
  EXPECT_LE(longest, with.short_hop_cells);
  const Route old = plan_carry(b, s0, cell, task.moves[0].to, task.moves[0].orientation, without);
  EXPECT_FALSE(old) << "the fewest hops routed it too: the case no longer shows the short hops";
  std::cout << "[ path     ] sat28 task 14, com01 to " << to_string(task.moves[0].to) << ": " << r.steps.size()
            << " motions, " << r.parks << " parks, " << r.evaluations << " evaluations; along the fewest hops: "
            << to_string(old.failure) << " after " << old.evaluations << "\n";
}

// Short hops start next to the cell: sat128's paper plan melts 'sol02', a solar panel in the
// plate's first row, across the 8 x 16 plate to [11, 17, 0]. With the arm docked far from it
// (at 'nav12' / 'nav13', about 15 cells away) every capped hop also had to cross the plate,
// and none routed; the arm now crawls next to the cell first. The property: the route
// passes the verifier, its first carry comes after crawls that leave an end within 2 cells
// of the cell, and it stays within the budget. (Release only: about 10 s.)
TEST(Path, ShortHopsCrawlNextToAFarCellFirst) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "about 10 s in Release; the transport tests exercise the same search";
#endif
  const auto at7 = paper_task("sat128", 6);
  ASSERT_TRUE(at7);
  const std::vector<Cell>& cells = at7->cells;
  const Configuration& body = at7->body;
  const Task& task = at7->task;
  const std::string& cell = at7->cell;
  ASSERT_EQ(cell, "sol02");
  const DockedState s0 = start_in(cells, site("nav12", Dir::pz), site("nav13", Dir::pz));
  RouteOptions opt = PlanOptions::default_route();
  opt.max_evaluations = 6000;
  opt.park_candidates = 12;
  MotionOracle o(make_body(cells), {}, {}, 7);
  const Route r = plan_carry(o, s0, cell, task.moves[0].to, task.moves[0].orientation, opt);
  ASSERT_TRUE(r) << r.reason;
  EXPECT_LE(r.evaluations, opt.max_evaluations);
  const auto first_carry =
      std::find_if(r.steps.begin(), r.steps.end(), [](const Step& st) { return st.op != StepOp::crawl; });
  ASSERT_NE(first_carry, r.steps.begin()) << "the arm was far: crawls come first";
  const Vec3i from = body.cell(body.find(cell)).at;
  EXPECT_LE(l1(body.cell(body.find(first_carry->base.cell)).at - from), 4)
      << "the first carry's base is far from the cell";
  EXPECT_TRUE(verified(cells, s0, r.steps));
  std::cout << "[ path     ] sat128 task 7, sol02 to " << to_string(task.moves[0].to) << " from an arm 15 cells away: "
            << r.steps.size() << " motions, " << (first_carry - r.steps.begin()) << " crawls first, " << r.parks
            << " parks, " << r.evaluations << " evaluations\n";
}

// A transport may start by stepping back: sat128's paper plan melts 'sol12', a solar panel
// lying in the plate ([2, 6, 0], its panels up and down) with neighbours on +x and +y, to
// [10, 29, 0]. Only its -x and -y faces can be gripped, only from bases on the side faces of
// the plate's edge, and no carry from there lands it nearer the target: every hop one
// nearer failed, and task 42 stopped the plan. A first hop one hop farther (to the plate's
// edge, from where it can be lifted over the plate) is now tried after the level ones. The
// property: the route passes the verifier within a quarter of the paper tasks' budget (four
// times the defaults' evaluations, twice the park positions), and its first carry takes the
// cell farther from the target; with RouteOptions::hops_back off, the same search fails.
// (Release only: about 15 s.)
TEST(Path, TransportStepsBackWhereNoNearerHopLeaves) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "about 15 s in Release; the transport tests exercise the same search";
#endif
  const auto at42 = paper_task("sat128", 41);
  ASSERT_TRUE(at42);
  const std::vector<Cell>& cells = at42->cells;
  const Configuration& body = at42->body;
  const Task& task = at42->task;
  const std::string& cell = at42->cell;
  ASSERT_EQ(cell, "sol12");
  const DockedState s0 = start_in(cells, site("cmp08", Dir::pz), site("cmp09", Dir::pz));
  RouteOptions opt = PlanOptions::default_route();
  opt.max_evaluations *= 4;
  opt.park_candidates *= 2;
  MotionOracle o(make_body(cells), {}, {}, 7);
  const Route r = plan_carry(o, s0, cell, task.moves[0].to, task.moves[0].orientation, opt);
  ASSERT_TRUE(r) << r.reason;
  EXPECT_LE(r.evaluations, opt.max_evaluations);
  const auto first_carry =
      std::find_if(r.steps.begin(), r.steps.end(), [](const Step& st) { return st.op == StepOp::carry; });
  ASSERT_NE(first_carry, r.steps.end());
  const Vec3i from = body.cell(body.find(cell)).at, to = task.moves[0].to;
  EXPECT_GT(l1(first_carry->moved.at(0).at - to), l1(from - to)) << "the first carry brought the cell nearer";
  EXPECT_TRUE(verified(cells, s0, r.steps));
  RouteOptions level = opt;
  level.hops_back = false;
  MotionOracle o2(make_body(cells), {}, {}, 7);
  const Route old = plan_carry(o2, s0, cell, to, task.moves[0].orientation, level);
  EXPECT_FALSE(old) << "it routes without stepping back: the case no longer shows the hops back";
  std::cout << "[ path     ] sat128 task 42, sol12 to " << to_string(to) << ": first carry to "
            << to_string(first_carry->moved.at(0).at) << ", " << r.steps.size() << " motions, " << r.parks
            << " parks, " << r.evaluations << " evaluations; without hops back: " << to_string(old.failure)
            << " after " << old.evaluations << "\n";
}

// The last park of a transport: sat128's 60th melt carry takes the thruster `thr09` 34 cells
// across the plate to [12, 32, 0]. The reach table allows landing it from its last park,
// [11, 30, 0], in any orientation, but only parked turned as it lands (nozzle axis +z) can
// any base set it down: a carry cannot make the turns the reach table allows. With the arm
// one cell over from the cheap start, every chain failed at that park in the paper plan. The
// property: the route passes the verifier within four times the defaults' evaluations, the
// carry before the last leaves the cell turned as it lands, and with
// RouteOptions::last_park_as_landed off the same search takes half as many evaluations
// again or more (about 5200 against 3000 here, with the failed legs remembered; about 8500
// without), or fails. (Release only: about 10 s.)
TEST(Path, TransportSetsTheCellDownTurnedAsItLandsAtItsLastPark) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "about 10 s in Release; the transport tests exercise the same search";
#endif
  const auto at60 = paper_task("sat128", 59);
  ASSERT_TRUE(at60);
  const std::vector<Cell>& cells = at60->cells;
  const Configuration& body = at60->body;
  const Task& task = at60->task;
  const std::string& cell = at60->cell;
  ASSERT_EQ(cell, "thr09");
  const DockedState s0 = start_in(cells, site("cmp16", Dir::pz), site("ctl12", Dir::pz));
  const RouteOptions opt = paper_route(4);
  const Vec3i to = task.moves[0].to;
  const Route r = carry_paper_task(*at60, s0, opt);
  ASSERT_TRUE(r) << r.reason;
  EXPECT_LE(r.evaluations, opt.max_evaluations);
  EXPECT_TRUE(verified(cells, s0, r.steps));
  std::vector<const Step*> carries;
  for (const Step& st : r.steps)
    if (st.op == StepOp::carry) carries.push_back(&st);
  ASSERT_GE(carries.size(), 2u);
  const MovedCell& parked = carries[carries.size() - 2]->moved.at(0);
  EXPECT_TRUE(body.catalog().equivalent(body.cell(body.find(cell)).type, parked.orientation, task.moves[0].orientation))
      << "the last park holds the cell turned " << to_string(parked.orientation);
  RouteOptions any_turn = opt;
  any_turn.last_park_as_landed = false;
  const Route old = carry_paper_task(*at60, s0, any_turn);
  EXPECT_TRUE(!old || 3 * r.evaluations < 2 * old.evaluations)
      << "it routes as cheaply with the last park in any turn: the case no longer shows the rule";
  std::cout << "[ path     ] sat128 task 60, thr09 to " << to_string(to) << ": last park " << to_string(parked.at)
            << ", " << r.steps.size() << " motions, " << r.parks << " parks, " << r.evaluations
            << " evaluations; the last park in any turn: " << to_string(old.failure) << " after " << old.evaluations
            << "\n";
}

// Level hops on the way: sat128's 61st melt carry takes the panel `sol09` from the plate at
// [7, 4, 0] to [9, 25, 0]. Along short hops, every chain whose every hop brings it nearer
// fails (from [8, 14, 0] the hops nearer lead only to parks from which no hop gets through);
// the way that works first steps sideways under the plate, to a park no nearer the target.
// The property: with RouteOptions::level_hops_everywhere, the short hops run again with
// such level hops at every park once the nearer chains are spent, and the route passes the
// verifier within the paper planner's budget (sixteen times the defaults' evaluations; it
// takes about 7300); without it, the same search ends with no chain found, after about
// 6300 evaluations (not for want of budget). (Release only: about 25 s.)
TEST(Path, ShortHopsStepSidewaysAtAParkWhenNoNearerChainWorks) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "about 25 s in Release; the transport tests exercise the same search";
#endif
  const auto at61 = paper_task("sat128", 60);
  ASSERT_TRUE(at61);
  const std::vector<Cell>& cells = at61->cells;
  const Task& task = at61->task;
  const std::string& cell = at61->cell;
  ASSERT_EQ(cell, "sol09");
  const DockedState s0 = start_in(cells, site("nav05", Dir::pz), site("cmp14", Dir::pz));
  const RouteOptions opt = paper_route();
  const Vec3i to = task.moves[0].to;
  RouteOptions nearer_only = opt;
  nearer_only.level_hops_everywhere = false;
  const Route old = carry_paper_task(*at61, s0, nearer_only);
  ASSERT_FALSE(old) << "it routes with nearer hops only: the case no longer shows the level hops";
  EXPECT_EQ(old.failure, PathFailure::unreachable) << old.reason;
  EXPECT_LT(old.evaluations, opt.max_evaluations);
  const Route r = carry_paper_task(*at61, s0, opt);
  ASSERT_TRUE(r) << r.reason;
  EXPECT_LE(r.evaluations, opt.max_evaluations);
  EXPECT_GT(r.evaluations, old.evaluations) << "the level pass runs after the nearer chains are spent";
  EXPECT_TRUE(verified(cells, s0, r.steps));
  std::cout << "[ path     ] sat128 task 61, sol09 to " << to_string(to) << ": " << r.steps.size() << " motions, "
            << r.parks << " parks, " << r.evaluations << " evaluations; nearer hops only: " << to_string(old.failure)
            << " after " << old.evaluations << "\n";
}

// Failed legs: a transport's backtracking reaches the same park from the same arm state on
// many chains, and a leg that failed from there fails again (sat128's melt carries repeated
// most of their failed legs). sat128's 12th melt carry, `sol03` from the plate's corner to
// [11, 18, 0], along 9 parks. The property: with RouteOptions::remember_failed_legs (the
// default) and without, both routes pass the verifier, and remembering takes a fifth fewer
// evaluations or more (about 7300 against 10,000 here). Not the same route by law: a
// skipped leg leaves the next leg's oracle cache colder, and cache hits are not counted
// against a hop's cap. (Release only: about 20 s.)
TEST(Path, TransportDoesNotFlyAFailedLegAgain) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "about 20 s in Release; the transport tests exercise the same search";
#endif
  const auto at12 = paper_task("sat128", 11);
  ASSERT_TRUE(at12);
  const std::vector<Cell>& cells = at12->cells;
  ASSERT_EQ(at12->cell, "sol03");
  const DockedState s0 = start_in(cells, site("nav01", Dir::pz), site("cmp02", Dir::pz));
  const RouteOptions opt = paper_route();
  RouteOptions forgetful = opt;
  forgetful.remember_failed_legs = false;
  const Route r = carry_paper_task(*at12, s0, opt);
  const Route old = carry_paper_task(*at12, s0, forgetful);
  ASSERT_TRUE(r) << r.reason;
  ASSERT_TRUE(old) << old.reason;
  EXPECT_TRUE(verified(cells, s0, r.steps));
  EXPECT_TRUE(verified(cells, s0, old.steps));
  EXPECT_LE(5 * r.evaluations, 4 * old.evaluations);
  std::cout << "[ path     ] sat128 task 12, sol03: " << r.steps.size() << " motions, " << r.evaluations
            << " evaluations; without remembering failed legs " << old.steps.size() << " motions, "
            << old.evaluations << "\n";
}

// The last hops, checked with real landings: sat128's 95th melt carry takes the panel
// `sol20` from [5, 10, 0] to [13, 30, 0]. The reach table links 15 parks to the target, but
// from those on the near side (`−x`, `−y`: [10, 30, 0], [11, 29, 0], ... [13, 28, ±1]) no
// carry sets the panel down; every chain of short hops came that way, and every last hop
// failed. With RouteOptions::check_last_hops, a few real landings from each such park (at
// most 24 carries evaluated) drop the hops of 10 of them, and the chains come round to the
// far side. The property: with the check the route passes the verifier within four times the
// defaults' evaluations (about 2900 here), and the landing from its last park comes from a
// park the check kept (not on the near side of the target: x > 13 or y > 30); without it,
// the same search spends the whole budget. (Release only: about 15 s.)
TEST(Path, ShortHopsLastHopsAreCheckedWithRealLandings) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "about 15 s in Release; the transport tests exercise the same search";
#endif
  const auto at95 = paper_task("sat128", 94);
  ASSERT_TRUE(at95);
  const std::vector<Cell>& cells = at95->cells;
  const Task& task = at95->task;
  ASSERT_EQ(at95->cell, "sol20");
  const DockedState s0 = start_in(cells, site("pwr16", Dir::pz), site("nav11", Dir::pz));
  const RouteOptions opt = paper_route(4);
  const Vec3i to = task.moves[0].to;
  const Route r = carry_paper_task(*at95, s0, opt);
  ASSERT_TRUE(r) << r.reason;
  EXPECT_LE(r.evaluations, opt.max_evaluations);
  EXPECT_TRUE(verified(cells, s0, r.steps));
  std::vector<const Step*> carries;
  for (const Step& st : r.steps)
    if (st.op == StepOp::carry) carries.push_back(&st);
  ASSERT_GE(carries.size(), 2u);
  const Vec3i last_park = carries[carries.size() - 2]->moved.at(0).at;
  EXPECT_TRUE(last_park.x > to.x || last_park.y > to.y) << "last park " << to_string(last_park);
  RouteOptions unchecked = opt;
  unchecked.check_last_hops = false;
  const Route old = carry_paper_task(*at95, s0, unchecked);
  EXPECT_FALSE(old) << "it routes without the check: the case no longer shows it";
  EXPECT_EQ(old.failure, PathFailure::budget) << old.reason;
  std::cout << "[ path     ] sat128 task 95, sol20 to " << to_string(to) << ": last park " << to_string(last_park)
            << ", " << r.steps.size() << " motions, " << r.parks << " parks, " << r.evaluations
            << " evaluations; unchecked: " << to_string(old.failure) << " after " << old.evaluations << "\n";
}

// Approach in stages: sat128's paper grow carries 'com08' from the far end of the plate's
// top row, [-17, 36, 0], among thrusters, to [-24, 15, -3] under the growing shape, with the
// arm where the last carry left it, on the shape (cmp16 −y, thr15 −y). Before the short hops
// the arm crawls next to the cell; as one plain A* crawl that search spent the 24,000
// evaluations it may use (29,536 needed) on the last crawl into the crowd round the cell,
// and every capped hop after it then had to cross the body as well: the task failed. In two
// stages (within 3 cells, then 2), each greedy (approach_crawl_weight 2), the crawl costs a
// few thousand or less. The property: with the planner's budget for a paper task, the route
// passes the verifier, and with one plain crawl the same search fails. (Release only:
// about 15 s.)
TEST(Path, ShortHopsApproachTheCellInStages) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "about 15 s in Release; the transport tests exercise the same search";
#endif
  const auto at220 = paper_task("sat128", 219);
  ASSERT_TRUE(at220);
  const std::vector<Cell>& cells = at220->cells;
  const Task& task = at220->task;
  ASSERT_EQ(at220->cell, "com08");
  const DockedState s0 = start_in(cells, site("cmp16", Dir::ny), site("thr15", Dir::ny));
  const RouteOptions opt = paper_route();
  RouteOptions at_once = opt;
  at_once.approach_in_stages = false;
  at_once.approach_crawl_weight = 1;
  const Route r = carry_paper_task(*at220, s0, opt);
  const Route old = carry_paper_task(*at220, s0, at_once);
  ASSERT_TRUE(r) << r.reason;
  EXPECT_LE(r.evaluations, opt.max_evaluations);
  EXPECT_TRUE(verified(cells, s0, r.steps));
  EXPECT_FALSE(old) << "routes with one plain approach crawl too: the case no longer shows the stages";
  std::cout << "[ path     ] sat128 task 220, com08 to " << to_string(task.moves[0].to) << ": " << r.steps.size()
            << " motions, " << r.parks << " parks, " << r.evaluations << " evaluations; one plain approach crawl: "
            << to_string(old.failure) << " after " << old.evaluations << "\n";
}

// Group transport: the paper plan of sat28 sorts its rows with group carries; its first
// (task 31) moves a row of 5 cells, held by 'sol02', by (−5, −5, 0), farther than one carry
// reaches, so the reach table refuses it with 0 evaluations. With group parks it is set
// down on the way, translated, and carried on. The property: the route passes the verifier,
// every group carry moves the 5 cells as one rigid translation, the row ends where the task
// puts it, and the same input gives the same steps.
TEST(Path, GroupTransportCarriesARowFartherThanOneCarryReaches) {
  const auto at31 = paper_task("sat28", 30);
  ASSERT_TRUE(at31);
  const std::vector<Cell>& cells = at31->cells;
  const Configuration& body = at31->body;
  const Task& task = at31->task;
  ASSERT_EQ(task.moves.size(), 5u);
  std::vector<std::string> group;
  for (const TaskMove& m : task.moves) group.push_back(body.cell(m.cell).id);
  const DockedState s0 = start_in(cells, site("nav02", Dir::pz), site("nav03", Dir::pz));
  const Rotation landing = task.moves[0].orientation;
  RouteOptions opt = PlanOptions::default_route();
  {
    RouteOptions none = opt;
    none.max_transport_parks = 0;
    MotionOracle o(make_body(cells), {}, {}, 7);
    const Route r = plan_group_carry(o, s0, group, task.moves[0].to, landing, none);
    EXPECT_EQ(r.failure, PathFailure::not_reachable) << r.reason;
    EXPECT_EQ(r.evaluations, 0u);
  }
  std::vector<Step> first;
  for (int run = 0; run < 2; ++run) {
    MotionOracle o(make_body(cells), {}, {}, 7);
    const Route r = plan_group_carry(o, s0, group, task.moves[0].to, landing, opt);
    ASSERT_TRUE(r) << r.reason;
    EXPECT_GE(r.parks, 1u);
    EXPECT_LE(r.evaluations, opt.max_evaluations);
    std::size_t group_carries = 0;
    Vec3i before = task.moves[0].from;  // the reference cell's position before each carry
    for (const Step& st : r.steps) {
      if (st.op != StepOp::carry_group) continue;
      ++group_carries;
      ASSERT_EQ(st.moved.size(), group.size());
      EXPECT_NE(st.moved[0].at, before);
      for (std::size_t i = 0; i < group.size(); ++i) {
        EXPECT_EQ(st.moved[i].cell, group[i]);
        EXPECT_EQ(st.moved[i].at, task.moves[i].from + (st.moved[0].at - task.moves[0].from)) << "not rigid";
      }
      before = st.moved[0].at;
    }
    EXPECT_EQ(group_carries, r.parks + 1);
    for (std::size_t i = 0; i < group.size(); ++i) EXPECT_EQ(r.steps.back().moved.at(i).at, task.moves[i].to);
    EXPECT_TRUE(verified(cells, s0, r.steps));
    if (run == 0) {
      first = r.steps;
      std::cout << "[ path     ] sat28 task 31, a row of 5 to " << to_string(task.moves[0].to) << ": "
                << r.steps.size() << " motions, " << r.parks << " parks, " << r.evaluations << " evaluations\n";
    } else {
      EXPECT_TRUE(same_steps(first, r.steps));
    }
  }
}

// Group parks by hops to go: sat128's paper sort moves its top row (15 cells, held by
// 'cmp01') from [10, 15, 0] to the column's foot at [1, 15, 0]. Every other row and the
// parked hand are in the way in the plate's plane, and above or below the plate the row
// would cover functional faces, so the only chains of valid parks go round the column's
// free side: at least 14 hops of 3 cells. The first group transport (parks nearest the
// target first, by distance) wandered among the rows and spent 48,000 evaluations (1067
// hops) there. The property: counting the hops to go over the valid parks first, the row
// routes within the default budget of one task; the route passes the verifier, every group
// carry is a rigid translation, the row ends where the task puts it, and no chain has fewer
// parks than the graph's fewest hops allow.
TEST(Path, GroupTransportGoesRoundTheColumnByHopsToGo) {
  const auto at142 = paper_task("sat128", 141);
  ASSERT_TRUE(at142);
  const std::vector<Cell>& cells = at142->cells;
  const Task& task = at142->task;
  ASSERT_EQ(task.moves.size(), 15u);
  std::vector<std::string> group;
  for (const TaskMove& m : task.moves) group.push_back(at142->body.cell(m.cell).id);
  ASSERT_EQ(group[0], "cmp01");
  ASSERT_EQ(task.moves[0].from, (Vec3i{10, 15, 0}));
  ASSERT_EQ(task.moves[0].to, (Vec3i{1, 15, 0}));
  const DockedState s0 = start_in(cells, site("ctl01", Dir::pz), site("nav01", Dir::pz));
  const RouteOptions opt = PlanOptions::default_route();
  const JointPlanOptions quick = first_free_pick();
  MotionOracle o(make_body(cells), {}, quick, 7);
  const Route r = plan_group_carry(o, s0, group, task.moves[0].to, task.moves[0].orientation, opt);
  ASSERT_TRUE(r) << r.reason;
  EXPECT_LE(r.evaluations, opt.max_evaluations);
  EXPECT_GE(r.parks, 13u) << "fewer parks than hops of 3 cells round the column allow";
  std::size_t group_carries = 0;
  for (const Step& st : r.steps) {
    if (st.op != StepOp::carry_group) continue;
    ++group_carries;
    ASSERT_EQ(st.moved.size(), group.size());
    for (std::size_t i = 0; i < group.size(); ++i)
      EXPECT_EQ(st.moved[i].at, task.moves[i].from + (st.moved[0].at - task.moves[0].from)) << "not rigid";
  }
  EXPECT_EQ(group_carries, r.parks + 1);
  for (std::size_t i = 0; i < group.size(); ++i) EXPECT_EQ(r.steps.back().moved.at(i).at, task.moves[i].to);
  EXPECT_TRUE(verified(cells, s0, r.steps));
  std::cout << "[ path     ] sat128 task 142, a row of 15 to " << to_string(task.moves[0].to) << ": " << r.steps.size()
            << " motions, " << r.parks << " parks, " << r.evaluations << " evaluations\n";
}

// ---- random bodies -----------------------------------------------------------------------------

TEST(Path, RandomBodiesCrawlsVerifyOrFailWithAReason) {
  std::mt19937_64 rng(test_args::seed(0x7a7bull));
  const int cases = test_args::cases(8);
  int found = 0, failed = 0, budget = 0;
  for (int c = 0; c < cases; ++c) {
    std::vector<Cell> cells;
    switch (c % 4) {
      case 0: cells = block(3, 3); break;
      case 1: cells = block(4, 4); break;
      case 2: cells = ell(4, 3); break;
      default: cells = block(3, 2, 2); break;
    }
    const Configuration body = make_body(cells);
    MotionOracle o(body, {}, {}, rng());
    // Every free site, in a fixed order.
    const std::vector<Site> free = free_sites(o, cells);
    // A random docked start: a free site and a reachable free partner with a posture.
    DockedState s;
    for (int tries = 0; tries < 100; ++tries) {
      const Site a = free[rng() % free.size()];
      const auto targets = o.crawl_targets(a, a);
      if (targets.empty()) continue;
      const Site b = targets[rng() % targets.size()];
      const auto q = o.docked_posture(a, b);
      if (!q) continue;
      s = DockedState{{a, b}, *q};
      break;
    }
    ASSERT_FALSE(s.sites[0].cell.empty());
    const Site goal = free[rng() % free.size()];
    RouteOptions opt;
    opt.max_evaluations = 150;
    Timer t;
    const Route r = plan_crawl(o, s, {goal}, opt);
    count(r, t.ms());
    if (r) {
      ++found;
      EXPECT_TRUE(verified(cells, s, r.steps)) << "case " << c;
      EXPECT_TRUE(continuous(body, s, r.steps)) << "case " << c;
      if (!r.steps.empty()) {
        EXPECT_TRUE(r.steps.back().to == goal);
      }
    } else {
      ++failed;
      budget += r.failure == PathFailure::budget;
      if (std::getenv("CELLSAT_PATH_DEBUG"))
        std::cout << "  case " << c << " from " << to_string(s.sites[0]) << ", " << to_string(s.sites[1]) << " to "
                  << to_string(goal) << ": " << r.reason << " (" << r.expansions << " expanded)\n";
      EXPECT_TRUE(r.failure == PathFailure::unreachable || r.failure == PathFailure::budget) << r.reason;
      EXPECT_FALSE(r.reason.empty());
      EXPECT_LE(r.evaluations, opt.max_evaluations);
    }
  }
  std::cout << "[ path     ] random crawls: " << found << " found and verified, " << failed
            << " failed with a reason (" << budget << " of them on the budget)\n";
}

TEST(Path, SameInputAndSeedGiveIdenticalSteps) {
  const std::vector<Cell> cells = block(3, 3);
  std::vector<Step> first;
  for (int run = 0; run < 2; ++run) {
    MotionOracle o(make_body(cells), {}, {}, 42);
    const DockedState s = start_state(o, site("c00", Dir::pz), site("c10", Dir::pz));
    const Route r = plan_crawl(o, s, {site("c22", Dir::nz)});
    ASSERT_TRUE(r) << r.reason;
    const Route c = plan_carry(o, s, "c22", {1, 1, 1}, Rotation{});
    ASSERT_TRUE(c) << c.reason;
    std::vector<Step> all = r.steps;
    all.insert(all.end(), c.steps.begin(), c.steps.end());
    if (run == 0)
      first = all;
    else
      EXPECT_TRUE(same_steps(first, all));
  }
}

// Where an evaluation's time goes: the joint layer's planning (separate and dock lines by
// IK, 1 + K + lifts candidates, dense rows), the sweep of each candidate and the clearance
// of each collision-free one, over every crawl target of a 3×3 plate from one start.
TEST(Path, EvaluationCostBreakdown) {
  const std::vector<Cell> cells = block(3, 3);
  const Configuration body = make_body(cells);
  MotionOracle o(body, {}, {}, 11);
  const CollisionWorld world(body);
  const DockedState s = start_state(o, site("c00", Dir::pz), site("c10", Dir::pz));
  double plan_ms = 0, sweep_ms = 0, clear_ms = 0, oracle_ms = 0;
  std::size_t edges = 0, candidates = 0, free = 0, compared = 0;
  for (const Site& t : o.crawl_targets(s.sites[0], s.sites[1])) {
    StepMotionRequest r;
    r.base_cell = body.cell(body.find(s.sites[0].cell)).at;
    r.base_face = s.sites[0].face;
    r.from_cell = body.cell(body.find(s.sites[1].cell)).at;
    r.from_face = s.sites[1].face;
    r.to_cell = body.cell(body.find(t.cell)).at;
    r.to_face = t.face;
    r.start = s.q;
    Timer tp;
    const MotionResult m = plan_step_motion(o.arm(), r, o.joint_options(), 11);
    plan_ms += tp.ms();
    Timer to;
    (void)o.crawl(s.sites[0], s.sites[1], t, s.q);
    oracle_ms += to.ms();
    ++edges;
    if (!m) continue;
    std::size_t ref = m.motion->candidates.size();  // the old rule: every candidate measured
    double ref_cl = 0;
    for (const MotionCandidate& c : m.motion->candidates) {
      ArmMotion am;
      am.arm = &o.arm();
      am.base_frame = site_frame(r.base_cell, r.base_face);
      am.rows = &c.rows;
      am.base_cell = body.find(s.sites[0].cell);
      am.from_cell = body.find(s.sites[1].cell);
      am.to_cell = body.find(t.cell);
      ++candidates;
      Timer ts;
      const SweepResult sw = check_sweep(world, am);
      sweep_ms += ts.ms();
      if (!sw.free()) continue;
      ++free;
      Timer tc;
      const double cl = motion_clearance(world, am).rows_min;
      clear_ms += tc.ms();
      const std::size_t i = static_cast<std::size_t>(&c - m.motion->candidates.data());
      if (ref == m.motion->candidates.size() || cl > ref_cl ||
          (cl == ref_cl && c.path_length < m.motion->candidates[ref].path_length)) {
        ref = i;
        ref_cl = cl;
      }
    }
    // plan_checked_step_motion's pruned pick is the same candidate with the same clearance.
    MotionScene scene;
    scene.world = &world;
    scene.base_cell = body.find(s.sites[0].cell);
    scene.from_cell = body.find(s.sites[1].cell);
    scene.to_cell = body.find(t.cell);
    const CheckedMotionResult cm = plan_checked_step_motion(o.arm(), r, scene, o.joint_options(), 11);
    EXPECT_EQ(bool(cm), ref != m.motion->candidates.size()) << to_string(t);
    if (cm && ref != m.motion->candidates.size()) {
      EXPECT_EQ(cm.motion->motion.chosen, ref) << to_string(t);
      EXPECT_EQ(std::memcmp(&cm.motion->clearance, &ref_cl, sizeof(double)), 0) << to_string(t);
      ++compared;
    }
  }
  EXPECT_GT(compared, 3u);
  std::cout << "[ path     ] cost breakdown over " << edges << " crawl edges (" << candidates << " candidates, " << free
            << " free): oracle " << oracle_ms / edges << " ms per edge = joint planning " << plan_ms / edges
            << " + sweeps " << sweep_ms / edges << " + clearances " << clear_ms / edges << " (per candidate: sweep "
            << sweep_ms / std::max<std::size_t>(1, candidates) << " ms, clearance "
            << clear_ms / std::max<std::size_t>(1, free) << " ms)\n";
  EXPECT_GT(edges, 0u);
}

TEST(Path, Figures) {
  if (figures.routes == 0) GTEST_SKIP() << "no routes were planned in this run";
  std::cout << "[ path     ] " << figures.routes << " searches: " << figures.steps << " motions, "
            << figures.evaluations << " evaluations (" << double(figures.evaluations) / figures.routes
            << " per search), " << figures.cache_hits << " cache hits, "
            << figures.search_ms / std::max<std::size_t>(1, figures.evaluations) << " ms per evaluation\n";
  SUCCEED();
}

}  // namespace

