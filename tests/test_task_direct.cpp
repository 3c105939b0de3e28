// Task layer: the direct planner (plan_tasks_direct) on the examples, on hand-made cases
// that need a park or cannot be planned, and on seeded random problems of 8-128 cells.
// Every plan is checked by check_task_plan and again by a replay written here; the counts
// are compared with the paper planner's and with lower_bound_carries (docs/planners.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "cellsat/io.hpp"
#include "cellsat/task.hpp"
#include "support/args.hpp"
#include "support/plan_builder.hpp"
#include "support/random_problems.hpp"

using namespace cellsat;
using random_problems::random_problem;

namespace {

Problem load(const std::string& name) {
  auto p = io::load_problem(std::string(CELLSAT_SOURCE_DIR) + "/data/examples/" + name + "/problem.yaml");
  if (!p) ADD_FAILURE() << p.error.to_string();
  return *p;
}

// Replays a plan of single carries (and translations of groups) with checks of its own:
// "" or what went wrong.
std::string independent_check(const Problem& p, const TaskPlan& plan) {
  const std::size_t n = p.initial.size();
  std::vector<Cell> cells = p.initial.cells();
  auto body = [&](const std::vector<bool>& skip, bool* overlap) {
    Configuration c(p.initial.catalog_ptr());
    for (CellIndex i = 0; i < n; ++i) {
      if (!skip.empty() && skip[i]) continue;
      if (c.add(cells[i]) && overlap) *overlap = true;
    }
    return c;
  };
  for (std::size_t k = 0; k < plan.tasks.size(); ++k) {
    const Task& t = plan.tasks[k];
    const std::string where = "task " + std::to_string(k) + ": ";
    if (t.moves.empty()) return where + "empty";
    std::vector<bool> moving(n, false);
    for (const TaskMove& m : t.moves) {
      if (m.cell >= n || moving[m.cell]) return where + "bad cell";
      if (cells[m.cell].at != m.from || cells[m.cell].orientation != m.from_orientation) return where + "stale from";
      moving[m.cell] = true;
    }
    if (t.group())
      for (const TaskMove& m : t.moves)
        if (m.to - m.from != t.moves[0].to - t.moves[0].from || m.orientation != m.from_orientation)
          return where + "group is not a translation";
    bool overlap = false;
    if (!body(moving, &overlap).is_connected()) return where + "the rest is disconnected";
    for (const TaskMove& m : t.moves) {
      cells[m.cell].at = m.to;
      cells[m.cell].orientation = m.orientation;
    }
    const Configuration after = body({}, &overlap);
    if (overlap) return where + "two cells share a position";
    if (auto d = after.validate(false)) return where + d->message;
  }
  for (CellIndex e = 0; e < p.expected.size(); ++e) {
    const Cell& ec = p.expected.cell(e);
    const Vec3i want = plan.placement.apply(ec.at);
    const Cell* found = nullptr;
    for (const Cell& c : cells)
      if (c.at == want) found = &c;
    if (!found) return "final: nothing at " + to_string(want);
    if (found->type != ec.type) return "final: wrong type at " + to_string(want);
    if (!ec.id.empty() && found->id != ec.id) return "final: wrong id at " + to_string(want);
    const Rotation w = plan.placement.rotation * ec.orientation;
    bool equivalent = false;
    for (const Rotation& s : Rotation::all())
      if (p.initial.catalog().type(found->type).is_symmetry(s) && w * s == found->orientation) equivalent = true;
    if (!equivalent) return "final: orientation at " + to_string(want);
  }
  return "";
}

std::string describe(const TaskPlan& plan) {
  std::ostringstream o;
  o << plan.planner << " " << to_string(plan.placement.rotation) << " " << to_string(plan.placement.translation)
    << "\n";
  for (const Task& t : plan.tasks) {
    o << to_string(t.phase);
    for (const TaskMove& m : t.moves)
      o << " " << m.cell << ":" << to_string(m.from) << "->" << to_string(m.to) << to_string(m.orientation);
    o << "\n";
  }
  return o.str();
}

// Parks undone at once: a park (a melt task) followed by the same cell's move straight
// back to where the park took it from, turned only by its symmetry. The pair changes
// nothing; the park was made to let another cell move first. The planner takes such a
// move last, so this happens only when no other cell has a direct move (or through a swap).
std::size_t parks_undone(const Problem& p, const TaskPlan& plan) {
  std::size_t n = 0;
  for (std::size_t i = 0; i + 1 < plan.tasks.size(); ++i) {
    const Task& park = plan.tasks[i];
    const Task& next = plan.tasks[i + 1];
    if (park.phase != TaskPhase::melt || park.group() || next.group()) continue;
    const TaskMove &there = park.moves[0], &back = next.moves[0];
    if (back.cell == there.cell && back.to == there.from &&
        p.initial.catalog().equivalent(p.initial.cell(there.cell).type, back.orientation, there.from_orientation))
      ++n;
  }
  return n;
}

// Single carries to a target (grow) that set their cell down with every interface face
// against a cell. The arm holds a cell by an interface face and lets go of it there, so
// that face must face an empty position at the landing: such a task has no route in the
// path layer (no_landing, "no face to hold it by"), whatever the order around it. Counted,
// not forbidden: the direct planner still plans them (docs/planners.md, "A target landing
// with no face to let go of").
std::size_t landings_without_hold(const Problem& p, const TaskPlan& plan) {
  const std::vector<Configuration> bodies = replay(p, plan);
  std::size_t n = 0;
  for (std::size_t i = 0; i < plan.tasks.size(); ++i) {
    if (plan.tasks[i].group() || plan.tasks[i].phase != TaskPhase::grow) continue;
    const Configuration& after = bodies[i + 1];
    const CellIndex c = after.find(p.initial.cell(plan.tasks[i].moves[0].cell).id);
    bool held = false;
    for (Dir d : kDirs) held = held || (after.has_interface(c, d) && !after.occupied(step(after.cell(c).at, d)));
    if (!held) ++n;
  }
  return n;
}

// Sum over tasks of the carry lengths (L1), and the longest.
std::pair<std::int64_t, std::int64_t> carry_lengths(const TaskPlan& plan) {
  std::int64_t sum = 0, longest = 0;
  for (const Task& t : plan.tasks) {
    const Vec3i d = t.moves[0].to - t.moves[0].from;
    const std::int64_t len = std::llabs(d.x) + std::llabs(d.y) + std::llabs(d.z);
    sum += len;
    longest = std::max(longest, len);
  }
  return {sum, longest};
}

// The same problem with the expected shape written where `placement` puts it, fixed.
Problem fixed_at(const Problem& p, const Placement& placement) {
  Problem q = p;
  q.placement = PlacementMode::fixed;
  Configuration placed(p.expected.catalog_ptr());
  for (const Cell& c : p.expected.cells()) {
    Cell x = c;
    x.at = placement.apply(c.at);
    x.orientation = placement.rotation * c.orientation;
    placed.add(x);
  }
  q.expected = placed;
  return q;
}

// Whether some frame has a corner with an interface on its outer face (brute force, as in
// test_task.cpp): without one the paper planner cannot start (no_junction / no_root).
bool has_corner(const Configuration& c) {
  for (Dir d : kDirs)
    for (Dir e : kDirs) {
      if (axis_of(d) == axis_of(e)) continue;
      const Dir nrm = cross(d, e);
      auto co = [](Vec3i p, Dir x) { return sign_of(x) * p[axis_of(x)]; };
      for (CellIndex i = 0; i < c.size(); ++i) {
        bool top = true;
        for (const Cell& o : c.cells()) {
          if (co(o.at, d) > co(c.cell(i).at, d)) top = false;
          if (co(o.at, d) == co(c.cell(i).at, d) && co(o.at, nrm) == co(c.cell(i).at, nrm) &&
              co(o.at, e) > co(c.cell(i).at, e))
            top = false;
        }
        if (top && c.has_interface(i, d)) return true;
      }
    }
  return false;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

// ---- the examples ------------------------------------------------------------------

class DirectExamples : public ::testing::TestWithParam<std::string> {};

TEST_P(DirectExamples, ValidAndFarFewerCarriesThanThePaper) {
  const Problem p = load(GetParam());
  const TaskResult r = plan_tasks_direct(p);
  ASSERT_TRUE(r) << (r.failure ? r.failure->message : "");
  const TaskPlan& plan = *r.plan;
  EXPECT_EQ(plan.planner, "direct");
  EXPECT_FALSE(check_task_plan(p, plan)) << check_task_plan(p, plan)->message;
  EXPECT_EQ(independent_check(p, plan), "");
  const LowerBound lb = lower_bound_carries(p);
  EXPECT_EQ(plan.stats.lower_bound_carries, lb.carries);
  EXPECT_GE(plan.stats.carries, lb.carries);
  EXPECT_EQ(plan.stats.group_carries, 0u);
  EXPECT_LE(plan.stats.cells_moved, p.initial.size());
  const TaskResult paper = plan_tasks_paper(p);
  ASSERT_TRUE(paper);
  const std::size_t paper_tasks = paper.plan->stats.tasks;
  const auto [sum, longest] = carry_lengths(plan);
  const auto [psum, plongest] = carry_lengths(*paper.plan);
  // Far fewer: at most 60 % of the paper's tasks (its minimum is two per cell: melt and
  // grow; the examples need 14-23 of 16-28 cells moved, so half is out of reach), at most
  // half its carry length, and within a quarter of the lower bound.
  EXPECT_LE(10 * plan.stats.tasks, 6 * paper_tasks);
  EXPECT_LE(2 * sum, psum);
  EXPECT_LE(4 * plan.stats.tasks, 5 * lb.carries + 8);
  std::cout << "[counts] " << GetParam() << " (" << p.initial.size() << " cells): direct tasks "
            << plan.stats.tasks << ", carries " << plan.stats.carries << ", cells moved " << plan.stats.cells_moved
            << ", carry length sum " << sum << " max " << longest << " | paper tasks " << paper_tasks
            << ", carries " << paper.plan->stats.carries << ", group carries " << paper.plan->stats.group_carries
            << ", cells moved " << paper.plan->stats.cells_moved << ", carry length sum " << psum << " max "
            << plongest << " | lower bound " << lb.carries << "\n";
}

TEST_P(DirectExamples, Deterministic) {
  const Problem p = load(GetParam());
  const TaskResult a = plan_tasks_direct(p), b = plan_tasks_direct(p);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(describe(*a.plan), describe(*b.plan));
  EXPECT_EQ(a.plan->filled_by, b.plan->filled_by);
}

INSTANTIATE_TEST_SUITE_P(Examples, DirectExamples, ::testing::Values("plate4", "sat16", "sat28", "sat128"));

// ---- hand-made cases -----------------------------------------------------------------

// Moves the path layer found no route for are avoided when the planner plans again: with
// every move of a first plan avoided, the new plan is still valid and makes none of them
// (another cell takes the target, or the cell comes from a park). This is what lets the
// planner layer's re-plans differ from the plan that stalled.
TEST(TaskDirect, AvoidedMovesAreNotMade) {
  for (const char* name : {"plate4", "sat16", "sat28"}) {
    const Problem p = load(name);
    const TaskResult first = plan_tasks_direct(p);
    ASSERT_TRUE(first) << name;
    DirectPlannerOptions o;
    o.paper_fallback = false;
    for (const Task& t : first.plan->tasks)
      for (const TaskMove& m : t.moves) o.avoid.push_back({m.cell, m.from, m.to});
    const TaskResult again = plan_tasks_direct(p, o);
    ASSERT_TRUE(again) << name << ": " << again.failure->message;
    EXPECT_EQ(independent_check(p, *again.plan), "") << name;
    for (const Task& t : again.plan->tasks)
      for (const TaskMove& m : t.moves)
        EXPECT_EQ(std::find(o.avoid.begin(), o.avoid.end(), AvoidedMove{m.cell, m.from, m.to}), o.avoid.end())
            << name << ": '" << p.initial.cell(m.cell).id << "' from " << to_string(m.from) << " to "
            << to_string(m.to) << " was to be avoided";
  }
}

// An eviction (the path layer found a cell in place in the way of a move): the cell leaves
// its position before the blocked cell moves, nothing lands there until the blocked cell is
// in place, and the plan still ends in the expected body.
TEST(TaskDirect, AnEvictedCellStepsAsideFirst) {
  for (const char* name : {"plate4", "sat16", "sat28"}) {
    const Problem p = load(name);
    const TaskResult first = plan_tasks_direct(p);
    ASSERT_TRUE(first) << name;
    ASSERT_FALSE(first.plan->tasks.empty()) << name;
    std::vector<bool> moved(p.initial.size(), false);
    for (const Task& t : first.plan->tasks)
      for (const TaskMove& m : t.moves) moved[m.cell] = true;
    std::vector<bool> cut(p.initial.size(), false);
    for (CellIndex c : p.initial.articulation_points()) cut[c] = true;
    const CellIndex blocked = first.plan->tasks.front().moves.front().cell;
    CellIndex aside = kNoCell;
    for (CellIndex c = 0; c < p.initial.size() && aside == kNoCell; ++c)
      if (!moved[c] && !cut[c]) aside = c;
    ASSERT_NE(aside, kNoCell) << name << ": no cell in place can step aside";
    const Vec3i from = p.initial.cell(aside).at;
    DirectPlannerOptions o;
    o.paper_fallback = false;
    o.evict.push_back({aside, from, blocked});
    const TaskResult again = plan_tasks_direct(p, o);
    ASSERT_TRUE(again) << name << ": " << again.failure->message;
    EXPECT_EQ(independent_check(p, *again.plan), "") << name;
    // The task that puts `blocked` in place for good: its last move.
    const auto& tasks = again.plan->tasks;
    std::size_t placed = tasks.size(), left = tasks.size(), first_blocked = tasks.size();
    for (std::size_t k = 0; k < tasks.size(); ++k)
      for (const TaskMove& m : tasks[k].moves) {
        if (m.cell == blocked) {
          placed = k;
          first_blocked = std::min(first_blocked, k);
        }
        if (m.cell == aside && m.from == from) left = std::min(left, k);
      }
    ASSERT_LT(left, first_blocked) << name << ": '" << p.initial.cell(aside).id << "' did not step aside first";
    for (std::size_t k = left + 1; k <= placed && k < tasks.size(); ++k)
      for (const TaskMove& m : tasks[k].moves)
        EXPECT_NE(m.to, from) << name << ": task " << k << " lands on the kept position before '"
                              << p.initial.cell(blocked).id << "' is in place";
  }
}

TEST(TaskDirect, NothingToDoGivesNoTasks) {
  const Problem src = load("sat16");
  Problem p = plan_builder::make_problem(src.initial, plan_builder::expected_from(src.initial, Placement{}, true));
  const TaskResult r = plan_tasks_direct(p);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r.plan->tasks.empty());
  EXPECT_EQ(r.plan->stats.lower_bound_carries, 0u);
  EXPECT_FALSE(check_task_plan(p, *r.plan));
}

// The free placement is found under a rotation and a translation: a moved and turned copy
// of the initial body needs nothing carried.
TEST(TaskDirect, FreePlacementFindsTurnedCopy) {
  const Problem src = load("sat16");
  const Placement turn{*Rotation::from_axes(Dir::py, Dir::nz), Vec3i{5, -2, 7}};
  // expected_from(body, turn) gives the shape that `turn` maps onto the body.
  Problem p = plan_builder::make_problem(src.initial, plan_builder::expected_from(src.initial, turn, false));
  const TaskResult r = plan_tasks_direct(p);
  ASSERT_TRUE(r);
  EXPECT_EQ(r.plan->stats.tasks, 0u);
  EXPECT_EQ(independent_check(p, *r.plan), "");
}

// Two end cells of a bar trade places (ids pinned, placement fixed): each target is held by
// the other, so one of them is parked first; three carries.
TEST(TaskDirect, SwapNeedsOnePark) {
  using plan_builder::make_cell;
  Configuration bar = plan_builder::make_body(
      {make_cell("a", "controller", {0, 0, 0}), make_cell("b", "power", {1, 0, 0}), make_cell("c", "controller", {2, 0, 0})});
  Configuration want = plan_builder::make_body(
      {make_cell("c", "controller", {0, 0, 0}), make_cell("b", "power", {1, 0, 0}), make_cell("a", "controller", {2, 0, 0})});
  const Problem p = plan_builder::make_problem(bar, want, PlacementMode::fixed);
  const TaskResult r = plan_tasks_direct(p);
  ASSERT_TRUE(r) << (r.failure ? r.failure->message : "");
  EXPECT_EQ(r.plan->planner, "direct");
  EXPECT_EQ(r.plan->stats.lower_bound_carries, 2u);
  EXPECT_EQ(r.plan->stats.carries, 3u);
  EXPECT_EQ(r.plan->stats.melt, 1u);  // the park
  EXPECT_EQ(independent_check(p, *r.plan), "");
}

// A solar panel's plates stand out beside its functional faces, so on its dock line into
// its target they sweep the positions diagonal to it along the line. Here the panel's
// target [1, 0, 1] has one way in, from above, and the controller `b` is to land at
// [2, 0, 2], beside that way in. `b` is nearer the arm's last position, so by distance it
// would go first and leave the panel no way in; the panel must go first.
TEST(TaskDirect, APanelLandsBeforeItsWayInCloses) {
  using plan_builder::make_cell;
  const Rotation plates_along_y = *Rotation::from_axes(Dir::pz, Dir::py);  // functional faces ±y
  const std::vector<Cell> stay = {
      make_cell("k0", "controller", {0, 0, 0}), make_cell("k1", "controller", {1, 0, 0}),
      make_cell("k2", "controller", {2, 0, 0}), make_cell("s1", "power", {1, 1, 0}),
      make_cell("s2", "power", {1, -1, 0}),     make_cell("s3", "power", {1, 1, 1}),
      make_cell("s4", "power", {1, -1, 1}),     make_cell("s5", "power", {2, 1, 1}),
      make_cell("s6", "power", {2, 1, 2})};
  std::vector<Cell> initial = stay, expected = stay;
  initial.push_back(make_cell("b", "controller", {-1, 0, 0}));
  initial.push_back(make_cell("p", "solar_panel", {3, 0, 0}, plates_along_y));
  expected.push_back(make_cell("b", "controller", {2, 0, 2}));
  expected.push_back(make_cell("p", "solar_panel", {1, 0, 1}));  // plates along x: [0|2, 0, 1] stay empty
  const Problem p =
      plan_builder::make_problem(plan_builder::make_body(initial), plan_builder::make_body(expected), PlacementMode::fixed);
  const TaskResult r = plan_tasks_direct(p);
  ASSERT_TRUE(r) << (r.failure ? r.failure->message : "");
  ASSERT_EQ(r.plan->tasks.size(), 2u);
  EXPECT_EQ(p.initial.cell(r.plan->tasks[0].moves[0].cell).id, "p") << "the controller closed the panel's way in";
  EXPECT_EQ(independent_check(p, *r.plan), "");
}

// A thruster turned the wrong way turns in place: one carry back to its own position.
TEST(TaskDirect, WrongOrientationTurnsInPlace) {
  using plan_builder::make_cell;
  Configuration body = plan_builder::make_body(
      {make_cell("c", "controller", {0, 0, 0}), make_cell("t", "thruster", {1, 0, 0}, Rotation::from_z(Dir::pz))});
  Configuration want = plan_builder::make_body(
      {make_cell("c", "controller", {0, 0, 0}), make_cell("t", "thruster", {1, 0, 0}, Rotation::from_z(Dir::py))});
  const Problem p = plan_builder::make_problem(body, want, PlacementMode::fixed);
  DirectPlannerOptions chosen;  // choosing targets keeps the turn in place among them
  chosen.hold_on_landing = chosen.choose_targets = true;
  for (const DirectPlannerOptions& o : {DirectPlannerOptions{}, chosen}) {
    const TaskResult r = plan_tasks_direct(p, o);
    ASSERT_TRUE(r);
    ASSERT_EQ(r.plan->tasks.size(), 1u);
    EXPECT_EQ(r.plan->tasks[0].moves[0].from, r.plan->tasks[0].moves[0].to);
    EXPECT_EQ(independent_check(p, *r.plan), "");
  }
}

// Fixed placement far from the body: no cell can land next to it. Without the fallback
// the direct planner says so (no_order); with it, the paper planner's reason comes back.
TEST(TaskDirect, FixedFarAwayFailsWithReason) {
  Problem p = fixed_at(load("sat16"), Placement{Rotation{}, Vec3i{40, 3, -7}});
  DirectPlannerOptions no_fallback;
  no_fallback.paper_fallback = false;
  const TaskResult a = plan_tasks_direct(p, no_fallback);
  ASSERT_FALSE(a);
  EXPECT_EQ(a.failure->kind, TaskFailure::Kind::no_order);
  const TaskResult b = plan_tasks_direct(p);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.failure->kind, TaskFailure::Kind::fixed_unreachable);
  EXPECT_NE(b.failure->message.find("direct planner"), std::string::npos);
}

TEST(TaskDirect, InvalidProblemIsReported) {
  Problem p = load("sat16");
  Configuration fewer(p.expected.catalog_ptr());
  for (CellIndex e = 1; e < p.expected.size(); ++e) fewer.add(p.expected.cell(e));
  p.expected = fewer;
  const TaskResult r = plan_tasks_direct(p);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.failure->kind, TaskFailure::Kind::invalid_problem);
}

// ---- random problems ---------------------------------------------------------------

// Free placement (and, one case in four, fixed where the lower bound puts the shape),
// 8-128 cells, one case in four of basic types only. Every result is a valid plan or a
// failure whose reason the test confirms. Prints the medians for docs/planners.md.
TEST(TaskDirect, RandomProblemsGiveValidPlans) {
  std::mt19937_64 rng(test_args::seed(0xD1EC7));
  // 220 cases take about 30 s in Release (stalled searches dominate): the suite runs 40
  // (6 under the sanitizers); docs/planners.md's figures are from `--cases 220`.
#ifdef CELLSAT_SANITIZED
  const int cases = test_args::cases(6);
#else
  const int cases = test_args::cases(40);
#endif
  int made = 0, direct = 0, fallback = 0, failed = 0, fixed_failed = 0;
  std::vector<double> ratio, paper_ratio, moved_share;
  std::size_t tasks_sum = 0, paper_tasks_sum = 0, lb_sum = 0, undone_sum = 0, unheld_sum = 0;
  int paper_planned = 0;
  DirectPlannerOptions options;  // --held-landings: the orders of docs/planners.md, "Holes behind strands"
  options.hold_on_landing = options.choose_targets = test_args::held_landings();
  for (int k = 0; k < cases; ++k) {
    const std::size_t n = std::uniform_int_distribution<std::size_t>(8, 128)(rng);
    const bool basic_only = std::uniform_int_distribution<int>(0, 3)(rng) == 0;
    const bool fixed = std::uniform_int_distribution<int>(0, 3)(rng) == 0;
    auto made_p = random_problem(rng, n, basic_only);
    if (!made_p) continue;
    const Problem p = fixed ? fixed_at(*made_p, lower_bound_carries(*made_p).placement) : *made_p;
    ++made;
    const TaskResult r = plan_tasks_direct(p, options);
    if (std::getenv("DIRECT_DIAG") && r && r.plan->planner != "direct") {
      DirectPlannerOptions o;
      o.paper_fallback = false;
      o.placements_tried = 1;
      std::cout << "[diag] case " << k << " (" << n << " cells" << (fixed ? ", fixed" : "") << "): "
                << plan_tasks_direct(p, o).failure->message << "\n";
    }
    if (!r) {
      ASSERT_TRUE(r.failure);
      ++failed;
      // Only after the direct search stalled and the paper planner could not start either.
      if (r.failure->kind == TaskFailure::Kind::no_junction) {
        EXPECT_FALSE(has_corner(p.initial)) << "case " << k;
      } else if (r.failure->kind == TaskFailure::Kind::no_root) {
        EXPECT_FALSE(has_corner(p.expected)) << "case " << k;
      } else if (fixed && r.failure->kind == TaskFailure::Kind::fixed_unreachable) {
        // Known gap (docs/planners.md): the direct search stalled and the paper planner
        // cannot meet a fixed shape. Not a proven impossibility: counted and reported.
        ++fixed_failed;
      } else {
        ADD_FAILURE() << "case " << k << " (" << n << " cells): " << to_string(r.failure->kind) << ": "
                      << r.failure->message;
      }
      continue;
    }
    const TaskPlan& plan = *r.plan;
    ASSERT_FALSE(check_task_plan(p, plan)) << "case " << k << ": " << check_task_plan(p, plan)->message;
    ASSERT_EQ(independent_check(p, plan), "") << "case " << k << " (" << n << " cells)";
    const std::size_t lb = lower_bound_carries(p).carries;
    ASSERT_GE(plan.stats.carries + plan.stats.group_carries, lb) << "case " << k;
    if (plan.planner != "direct") {
      ++fallback;
      continue;
    }
    ++direct;
    EXPECT_LE(plan.stats.cells_moved, p.initial.size()) << "case " << k;
    undone_sum += parks_undone(p, plan);
    unheld_sum += landings_without_hold(p, plan);
    tasks_sum += plan.stats.tasks;
    lb_sum += lb;
    moved_share.push_back(static_cast<double>(plan.stats.cells_moved) / static_cast<double>(p.initial.size()));
    if (lb > 0) ratio.push_back(static_cast<double>(plan.stats.tasks) / static_cast<double>(lb));
    if (k % 10 == 0) {  // determinism on a sample
      const TaskResult again = plan_tasks_direct(p, options);
      ASSERT_TRUE(again);
      EXPECT_EQ(describe(plan), describe(*again.plan)) << "case " << k;
    }
    if (n <= 64 && lb > 0) {  // the paper planner on the same problems, for the table
      const TaskResult pr = plan_tasks_paper(p);
      if (pr) {
        ++paper_planned;
        paper_tasks_sum += pr.plan->stats.tasks;
        paper_ratio.push_back(static_cast<double>(pr.plan->stats.tasks) / static_cast<double>(lb));
      }
    }
  }
  std::cout << std::fixed << std::setprecision(2) << "[random] " << made << " problems (8-128 cells): " << direct
            << " planned directly, " << fallback << " by the paper fallback, " << failed << " failed (" << fixed_failed
            << " fixed placements the fallback cannot meet); direct: "
            << tasks_sum << " tasks for a lower bound of " << lb_sum << " (" << undone_sum
            << " parks undone at once, " << unheld_sum
            << " cells set down with no face to let go of), median tasks / lower bound "
            << median(ratio) << ", median share of cells moved " << median(moved_share) << "; paper (" << paper_planned
            << " problems of <= 64 cells): median tasks / lower bound " << median(paper_ratio) << "\n";
  EXPECT_GE(made, cases * 9 / 10) << "most random problems must be generated";
  // Measured (docs/planners.md): 213 of 220 plan directly since a move that undoes a park
  // comes last (173 before); the rest through the fallback.
  EXPECT_GE(direct, made * 9 / 10);
  EXPECT_EQ(failed, fixed_failed);
}

// With hold_on_landing and choose_targets (off by default; docs/planners.md, "Holes behind
// strands"), the same kind of random problems: every plan the direct planner makes is valid
// (the replay checks and the independent lattice check), deterministic, and sets no cell
// down with every interface face against a cell, which the default order does (291 times in
// 220 problems): the rule is what the options promise, checked on what they plan.
TEST(TaskDirect, HeldLandingsAndChosenTargetsGiveValidPlansWithAFaceToLetGoBy) {
  std::mt19937_64 rng(test_args::seed(0x401D));
#ifdef CELLSAT_SANITIZED
  const int cases = test_args::cases(6);
#else
  const int cases = test_args::cases(30);
#endif
  DirectPlannerOptions o;
  o.hold_on_landing = true;
  o.choose_targets = true;
  int made = 0, direct = 0, swapped = 0;
  for (int k = 0; k < cases; ++k) {
    const std::size_t n = std::uniform_int_distribution<std::size_t>(8, 128)(rng);
    const bool basic_only = std::uniform_int_distribution<int>(0, 3)(rng) == 0;
    auto made_p = random_problem(rng, n, basic_only);
    if (!made_p) continue;
    const Problem& p = *made_p;
    ++made;
    const TaskResult r = plan_tasks_direct(p, o);
    ASSERT_TRUE(r) << "case " << k << ": " << r.failure->message;
    const TaskPlan& plan = *r.plan;
    ASSERT_FALSE(check_task_plan(p, plan)) << "case " << k << ": " << check_task_plan(p, plan)->message;
    ASSERT_EQ(independent_check(p, plan), "") << "case " << k << " (" << n << " cells)";
    if (plan.planner != "direct") continue;  // the paper fallback's carries are not the rule's
    ++direct;
    EXPECT_EQ(landings_without_hold(p, plan), 0u) << "case " << k << " (" << n << " cells)";
    // The options change which cell fills which target on some problem (else choose_targets
    // would do nothing).
    const TaskResult d = plan_tasks_direct(p);
    if (d && d.plan->planner == "direct" && d.plan->placement == plan.placement && d.plan->filled_by != plan.filled_by)
      ++swapped;
    if (k % 5 == 0) {
      const TaskResult again = plan_tasks_direct(p, o);
      ASSERT_TRUE(again);
      EXPECT_EQ(describe(plan), describe(*again.plan)) << "case " << k;
    }
  }
  std::cout << "[held] " << made << " problems: " << direct << " planned directly, " << swapped
            << " filled otherwise than by the default order\n";
  EXPECT_GE(made, cases * 9 / 10);
  EXPECT_GE(direct, made * 9 / 10);
  EXPECT_GT(swapped, 0) << "choose_targets never chose another target";
}
