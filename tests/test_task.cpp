// Task layer: the paper's planner (classify, melt, sort, grow) on the examples and on
// seeded random problems. Every plan is replayed here with checks written independently
// of check_task_plan (connectivity of what stays, articulation points, overlaps,
// functional faces, the final body), and check_task_plan itself is tested on broken plans.
#include <gtest/gtest.h>

#include <algorithm>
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

namespace {

std::string example(const std::string& name) {
  return std::string(CELLSAT_SOURCE_DIR) + "/data/examples/" + name + "/problem.yaml";
}

Problem load(const std::string& name) {
  auto p = io::load_problem(example(name));
  if (!p) ADD_FAILURE() << p.error.to_string();
  return *p;
}

// The body of the initial cells at the given positions and orientations, `skip` left out.
Configuration body_of(const Problem& p, const std::vector<Vec3i>& at, const std::vector<Rotation>& rot,
                      const std::vector<bool>& skip, bool* overlap) {
  Configuration c(p.initial.catalog_ptr());
  for (CellIndex i = 0; i < p.initial.size(); ++i) {
    if (!skip.empty() && skip[i]) continue;
    Cell x = p.initial.cell(i);
    x.at = at[i];
    x.orientation = rot[i];
    if (c.add(x) && overlap) *overlap = true;
  }
  return c;
}

// Replays the plan with checks of its own; returns "" or what went wrong.
std::string independent_check(const Problem& p, const TaskPlan& plan) {
  const std::size_t n = p.initial.size();
  std::vector<Vec3i> at;
  std::vector<Rotation> rot;
  for (const Cell& c : p.initial.cells()) {
    at.push_back(c.at);
    rot.push_back(c.orientation);
  }
  for (std::size_t k = 0; k < plan.tasks.size(); ++k) {
    const Task& t = plan.tasks[k];
    const std::string where = "task " + std::to_string(k) + ": ";
    if (t.moves.empty()) return where + "empty";
    std::vector<bool> moving(n, false);
    for (const TaskMove& m : t.moves) {
      if (m.cell >= n || moving[m.cell]) return where + "bad cell";
      if (at[m.cell] != m.from || rot[m.cell] != m.from_orientation) return where + "from is stale";
      moving[m.cell] = true;
    }
    // Rigid: all moves share the displacement and the rotation (the paper planner's groups
    // are translations; a general rigid motion is checked by check_task_plan).
    if (t.group()) {
      const Vec3i d0 = t.moves[0].to - t.moves[0].from;
      for (const TaskMove& m : t.moves)
        if (m.to - m.from != d0 || m.orientation != m.from_orientation) return where + "group is not a translation";
    }
    // What stays is connected without the moved cells.
    bool overlap = false;
    const Configuration rest = body_of(p, at, rot, moving, &overlap);
    if (!rest.is_connected()) return where + "the rest is disconnected";
    if (!t.group()) {
      const Configuration before = body_of(p, at, rot, {}, &overlap);
      const CellIndex c = before.at(t.moves[0].from);
      const auto cuts = before.articulation_points();
      if (std::find(cuts.begin(), cuts.end(), c) != cuts.end()) return where + "moved an articulation point";
    }
    for (const TaskMove& m : t.moves) {
      at[m.cell] = m.to;
      rot[m.cell] = m.orientation;
    }
    const Configuration after = body_of(p, at, rot, {}, &overlap);
    if (overlap) return where + "two cells share a position";
    if (auto d = after.validate(false)) return where + d->message;
  }
  // Final: type, id and orientation per expected position.
  for (CellIndex e = 0; e < p.expected.size(); ++e) {
    const Cell& ec = p.expected.cell(e);
    const Vec3i want = plan.placement.apply(ec.at);
    CellIndex found = kNoCell;
    for (CellIndex i = 0; i < n; ++i)
      if (at[i] == want) found = i;
    if (found == kNoCell) return "final: nothing at " + to_string(want);
    const Cell& ic = p.initial.cell(found);
    if (ic.type != ec.type) return "final: wrong type at " + to_string(want);
    if (!ec.id.empty() && ic.id != ec.id) return "final: wrong id at " + to_string(want);
    const Rotation w = plan.placement.rotation * ec.orientation;
    bool equivalent = false;
    for (const Rotation& s : Rotation::all())
      if (p.initial.catalog().type(ic.type).is_symmetry(s) && w * s == rot[found]) equivalent = true;
    if (!equivalent) return "final: orientation at " + to_string(want);
  }
  return "";
}

std::string describe(const TaskPlan& plan) {
  std::ostringstream o;
  o << to_string(plan.placement.rotation) << " " << to_string(plan.placement.translation) << "\n";
  for (const Task& t : plan.tasks) {
    o << to_string(t.phase);
    for (const TaskMove& m : t.moves)
      o << " " << m.cell << ":" << to_string(m.from) << "->" << to_string(m.to) << to_string(m.orientation);
    o << "\n";
  }
  return o.str();
}

void print_counts(const std::string& name, const TaskPlan& plan, const char* note = "") {
  const TaskStats& s = plan.stats;
  std::cout << "[counts] " << name << note << ": tasks " << s.tasks << ", carries " << s.carries
            << ", group carries " << s.group_carries << ", cells moved " << s.cells_moved << ", cell moves "
            << s.cell_moves << " (melt " << s.melt << ", sort " << s.sort << ", grow " << s.grow << "), layers "
            << s.layers << " of sizes";
  for (const auto& l : plan.layers) std::cout << " " << l.size();
  std::cout << ", lower bound " << s.lower_bound_carries << "\n";
}

// ---- random problems --------------------------------------------------------------

// A random problem of n cells of any types (placement free), or nullopt when the dice
// made none: tests/support/random_problems.
std::optional<Problem> random_problem(std::mt19937_64& rng, std::size_t n) {
  return random_problems::random_problem(rng, n, /*basic_only=*/false);
}

// Whether some frame has a corner with an interface on its outer face (brute force).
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

}  // namespace

// ---- the examples ------------------------------------------------------------------

class TaskExamples : public ::testing::TestWithParam<std::string> {};

TEST_P(TaskExamples, PaperPlannerGivesValidSequence) {
  const Problem p = load(GetParam());
  const TaskResult r = plan_tasks_paper(p);
  ASSERT_TRUE(r) << (r.failure ? r.failure->message : "");
  const TaskPlan& plan = *r.plan;
  EXPECT_FALSE(check_task_plan(p, plan)) << check_task_plan(p, plan)->message;
  EXPECT_EQ(independent_check(p, plan), "");
  const LowerBound lb = lower_bound_carries(p);
  EXPECT_EQ(plan.stats.lower_bound_carries, lb.carries);
  EXPECT_GE(plan.stats.carries, lb.carries);
  EXPECT_EQ(plan.stats.cells_moved, p.initial.size());  // the paper melts every cell
  EXPECT_EQ(plan.stats.melt, p.initial.size());
  EXPECT_EQ(plan.stats.grow, p.initial.size());
  EXPECT_EQ(plan.layers.front().size(), 1u);             // l_0 is the root alone
  EXPECT_EQ(replay(p, plan).size(), plan.tasks.size() + 1);
  print_counts(GetParam(), plan);
  PaperPlannerOptions in_order;
  in_order.assignment = PaperPlannerOptions::Assignment::in_order;
  const TaskResult r2 = plan_tasks_paper(p, in_order);
  ASSERT_TRUE(r2);
  EXPECT_EQ(independent_check(p, *r2.plan), "");
  print_counts(GetParam(), *r2.plan, " (in_order assignment)");
}

TEST_P(TaskExamples, Deterministic) {
  const Problem p = load(GetParam());
  const TaskResult a = plan_tasks_paper(p), b = plan_tasks_paper(p);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(describe(*a.plan), describe(*b.plan));
}

INSTANTIATE_TEST_SUITE_P(Examples, TaskExamples, ::testing::Values("sat16", "sat28", "sat128"));

// ---- random problems ---------------------------------------------------------------

TEST(TaskPaper, RandomProblemsGiveValidSequencesOrTrueFailures) {
  std::mt19937_64 rng(test_args::seed(0x7A5C));
  const int cases = test_args::cases(120);
  int planned = 0, failed = 0, made = 0;
  std::map<std::string, int> reasons;
  for (int k = 0; k < cases; ++k) {
    const std::size_t n = std::uniform_int_distribution<std::size_t>(8, 64)(rng);
    auto p = random_problem(rng, n);
    if (!p) continue;
    ++made;
    const TaskResult r = plan_tasks_paper(*p);
    if (!r) {
      ASSERT_TRUE(r.failure);
      ++failed;
      ++reasons[std::string(to_string(r.failure->kind))];
      // Only reasons that hold: the initial (or expected) body has no usable corner.
      if (r.failure->kind == TaskFailure::Kind::no_junction) {
        EXPECT_FALSE(has_corner(p->initial)) << "case " << k;
      } else if (r.failure->kind == TaskFailure::Kind::no_root) {
        EXPECT_FALSE(has_corner(p->expected)) << "case " << k;
      } else {
        ADD_FAILURE() << "case " << k << ": " << r.failure->message;
      }
      continue;
    }
    ++planned;
    const std::string bad = independent_check(*p, *r.plan);
    ASSERT_EQ(bad, "") << "case " << k << " (" << n << " cells)";
    ASSERT_FALSE(check_task_plan(*p, *r.plan)) << "case " << k;
    EXPECT_GE(r.plan->stats.carries, lower_bound_carries(*p).carries);
    if (k % 10 == 0) {  // determinism on a sample
      const TaskResult again = plan_tasks_paper(*p);
      ASSERT_TRUE(again);
      EXPECT_EQ(describe(*r.plan), describe(*again.plan)) << "case " << k;
    }
  }
  std::cout << "[random] " << made << " problems: " << planned << " planned, " << failed << " failed";
  for (const auto& [k, v] : reasons) std::cout << " (" << k << " " << v << ")";
  std::cout << "\n";
  EXPECT_GE(made, cases * 9 / 10);
  EXPECT_GE(planned, made * 9 / 10);
}

// A fixed problem whose expected shape stands where the free planner put it plans as well.
TEST(TaskPaper, FixedPlacementWhereFreePlannerPutIt) {
  std::mt19937_64 rng(test_args::seed(0xF1ED));
  int checked = 0;
  for (int k = 0; k < test_args::cases(30); ++k) {
    auto p = random_problem(rng, std::uniform_int_distribution<std::size_t>(8, 40)(rng));
    if (!p) continue;
    const TaskResult free_r = plan_tasks_paper(*p);
    if (!free_r) continue;
    Problem fixed = *p;
    fixed.placement = PlacementMode::fixed;
    Configuration placed(p->expected.catalog_ptr());
    for (const Cell& c : p->expected.cells()) {
      Cell x = c;
      x.at = free_r.plan->placement.apply(c.at);
      x.orientation = free_r.plan->placement.rotation * c.orientation;
      placed.add(x);
    }
    fixed.expected = placed;
    const TaskResult r = plan_tasks_paper(fixed);
    ASSERT_TRUE(r) << "case " << k << ": " << (r.failure ? r.failure->message : "");
    EXPECT_EQ(r.plan->placement, Placement{});
    EXPECT_EQ(independent_check(fixed, *r.plan), "") << "case " << k;
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

// Far away under fixed placement: the planner says why it cannot, as data.
TEST(TaskPaper, FixedPlacementFarAwayFailsWithReason) {
  const Problem src = load("sat16");
  Problem p = src;
  p.placement = PlacementMode::fixed;
  Configuration moved(p.expected.catalog_ptr());
  for (const Cell& c : p.expected.cells()) {
    Cell x = c;
    x.at = c.at + Vec3i{40, 3, -7};
    moved.add(x);
  }
  p.expected = moved;
  const TaskResult r = plan_tasks_paper(p);
  ASSERT_FALSE(r);
  ASSERT_TRUE(r.failure);
  EXPECT_EQ(r.failure->kind, TaskFailure::Kind::fixed_unreachable);
  EXPECT_FALSE(r.failure->message.empty());
}

// A controller wrapped in six outward thrusters: every extreme cell's outer face is a
// nozzle, so the intermediate cannot start.
TEST(TaskPaper, NoJunctionIsReported) {
  using plan_builder::make_cell;
  std::vector<Cell> cells{make_cell("c", "controller", {0, 0, 0})};
  int k = 0;
  for (Dir d : kDirs) cells.push_back(make_cell("t" + std::to_string(k++), "thruster", unit(d), Rotation::from_z(d)));
  Configuration body = plan_builder::make_body(cells);
  ASSERT_FALSE(body.validate(false));
  const Problem p = plan_builder::make_problem(body, plan_builder::expected_from(body, Placement{}, false));
  const TaskResult r = plan_tasks_paper(p);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.failure->kind, TaskFailure::Kind::no_junction);
  EXPECT_FALSE(has_corner(p.initial));
}

TEST(TaskPaper, InvalidProblemIsReported) {
  const Problem src = load("sat16");
  Problem p = src;
  Configuration fewer(p.expected.catalog_ptr());
  for (CellIndex e = 1; e < p.expected.size(); ++e) fewer.add(p.expected.cell(e));
  p.expected = fewer;
  const TaskResult r = plan_tasks_paper(p);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.failure->kind, TaskFailure::Kind::invalid_problem);
}

// ---- the checker ------------------------------------------------------------------

TEST(TaskCheck, DetectsBrokenPlans) {
  const Problem p = load("sat16");
  const TaskResult r = plan_tasks_paper(p);
  ASSERT_TRUE(r);
  using K = TaskViolation::Kind;
  {  // Two tasks swapped: the second one's cell is not where it says.
    TaskPlan bad = *r.plan;
    std::swap(bad.tasks[0], bad.tasks[1]);
    auto v = check_task_plan(p, bad);
    ASSERT_TRUE(v);
    EXPECT_TRUE(v->kind == K::stale_from || v->kind == K::rest_disconnected || v->kind == K::body_disconnected)
        << v->message;
  }
  {  // A cell dropped far away: the body falls apart.
    TaskPlan bad = *r.plan;
    bad.tasks[0].moves[0].to = bad.tasks[0].moves[0].to + Vec3i{100, 0, 0};
    auto v = check_task_plan(p, bad);
    ASSERT_TRUE(v);
    EXPECT_EQ(v->kind, K::body_disconnected);
    EXPECT_EQ(v->task, 0u);
  }
  {  // A cell onto another one.
    TaskPlan bad = *r.plan;
    bad.tasks[0].moves[0].to = p.initial.cell(bad.tasks[0].moves[0].cell == 0 ? 1 : 0).at;
    auto v = check_task_plan(p, bad);
    ASSERT_TRUE(v);
    EXPECT_EQ(v->kind, K::overlap);
  }
  {  // The last task left out: the final body is not the expected one.
    TaskPlan bad = *r.plan;
    bad.tasks.pop_back();
    bad.stats = recount_task_stats(bad, p.initial.size());
    auto v = check_task_plan(p, bad);
    ASSERT_TRUE(v);
    EXPECT_EQ(v->kind, K::wrong_final);
  }
  {  // A group whose moves are not one rigid motion.
    TaskPlan bad = *r.plan;
    auto it = std::find_if(bad.tasks.begin(), bad.tasks.end(), [](const Task& t) { return t.group(); });
    if (it != bad.tasks.end()) {
      it->moves[1].to = it->moves[1].to + Vec3i{0, 0, 5};
      auto v = check_task_plan(p, bad);
      ASSERT_TRUE(v);
      EXPECT_EQ(v->kind, K::not_rigid);
    }
  }
  {  // Moving an articulation point: the middle of a chain of three.
    TaskPlan bad;
    bad.placement = r.plan->placement;
    Configuration chain;
    for (int i = 0; i < 3; ++i) chain.add(plan_builder::make_cell("k" + std::to_string(i), "controller", {i, 0, 0}));
    const Problem q = plan_builder::make_problem(chain, plan_builder::expected_from(chain, Placement{}, false));
    Task t;
    t.moves.push_back({1, {1, 0, 0}, {1, 1, 0}, Rotation{}, Rotation{}});
    bad.tasks.push_back(t);
    auto v = check_task_plan(q, bad);
    ASSERT_TRUE(v);
    EXPECT_EQ(v->kind, K::rest_disconnected);
  }
}
