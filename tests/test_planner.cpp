// The planner's entry point (include/cellsat/planner.hpp): what it promises a program that
// embeds it — a status and a message instead of exceptions, a plan only when it is one the
// verifier accepts, the stop callback and the deadline honoured, the same plan for the
// same seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "cellsat/io.hpp"
#include "cellsat/path.hpp"
#include "cellsat/planner.hpp"
#include "cellsat/replay.hpp"
#include "cellsat/verify.hpp"
#include "support/args.hpp"
#include "support/plan_builder.hpp"
#include "support/random_problems.hpp"

namespace {

using namespace cellsat;
using plan_builder::make_body;
using plan_builder::make_cell;

// A 2 × 2 plate turned into a bar of four along x: small enough to plan in a test. With
// one type, cells are interchangeable and the paper planner needs no sort.
Problem small_problem(bool one_type = true) {
  const char* t[] = {"controller", "computation", "navigation", "power"};
  auto type = [&](int i) { return one_type ? "controller" : t[i]; };
  std::vector<Cell> a = {make_cell("a", type(0), {0, 0, 0}), make_cell("b", type(1), {1, 0, 0}),
                         make_cell("c", type(2), {0, 1, 0}), make_cell("d", type(3), {1, 1, 0})};
  std::vector<Cell> b = {make_cell("a", type(0), {0, 0, 0}), make_cell("b", type(1), {1, 0, 0}),
                         make_cell("c", type(2), {2, 0, 0}), make_cell("d", type(3), {3, 0, 0})};
  Configuration initial = make_body(a, std::array<Site, 2>{Site{"a", Dir::pz}, Site{"d", Dir::pz}});
  // Expected cells without ids: any cell of the type will do.
  return plan_builder::make_problem(std::move(initial), plan_builder::expected_from(make_body(b), Placement{}, false));
}

PlanOptions paper_options() {
  PlanOptions o;
  o.planner = "paper";
  return o;
}

TEST(Planner, KnowsThePaperPlanner) {
  const auto names = planner_names();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names[0], "paper");
  EXPECT_NE(std::find(names.begin(), names.end(), "direct"), names.end());
  PlanOptions o;
  o.planner = "magic";
  const PlanResult r = plan(small_problem(), o);
  EXPECT_EQ(r.status, PlanStatus::unknown_planner);
  EXPECT_FALSE(r.plan);
  EXPECT_NE(r.message.find("magic"), std::string::npos) << r.message;
}

// A problem the io layer would reject still gets an answer, not an exception.
TEST(Planner, InvalidProblemIsAStatus) {
  Problem p = small_problem();
  p.initial.arm.reset();
  const PlanResult r = plan(p, {});
  EXPECT_EQ(r.status, PlanStatus::invalid_problem);
  EXPECT_FALSE(r.plan);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(to_string(r.status), "invalid problem");
}

// An arm folded onto two sites of a stacked pair cannot back either end out of its site in
// any docking posture: no step can start. That is a defect of the problem (the arm could
// not have docked there), reported before any planning, by both planners.
TEST(Planner, AnArmThatCannotLeaveItsSitesIsAnInvalidProblem) {
  std::vector<Cell> cells = {make_cell("a", "power", {0, 0, 0}), make_cell("b", "power", {0, 0, 1}),
                             make_cell("c", "power", {1, 0, 0})};
  std::vector<Cell> moved = cells;
  moved[2].at = {-1, 0, 0};
  Configuration initial = make_body(cells, std::array<Site, 2>{Site{"a", Dir::ny}, Site{"b", Dir::pz}});
  const Problem p = plan_builder::make_problem(std::move(initial),
                                               plan_builder::expected_from(make_body(moved), Placement{}),
                                               PlacementMode::fixed);
  for (const char* planner : {"direct", "paper"}) {
    PlanOptions o;
    o.planner = planner;
    const PlanResult r = plan(p, o);
    EXPECT_EQ(r.status, PlanStatus::invalid_problem) << planner << ": " << r.message;
    EXPECT_NE(r.message.find("cannot leave its initial sites"), std::string::npos) << r.message;
    EXPECT_EQ(r.evaluations, 0u);
  }
}

// A body whose functional parts meet where they rest (an antenna and a nozzle reaching into
// one empty position) cannot be, in the initial configuration or the expected one: an
// invalid problem naming both cells, before any planning (a library user builds problems
// without the file reader, which refuses such bodies too).
TEST(Planner, FunctionalPartsThatMeetAtRestMakeAnInvalidProblem) {
  const auto body = [](Dir nozzle) {
    return std::vector<Cell>{make_cell("a01", "communication", {0, 0, 0}, Rotation::from_z(Dir::ny)),
                             make_cell("c01", "controller", {0, 0, 1}),
                             make_cell("t01", "thruster", {0, -1, 1}, Rotation::from_z(nozzle))};
  };
  const std::array<Site, 2> sites{Site{"c01", Dir::pz}, Site{"c01", Dir::px}};
  for (const bool in_initial : {true, false}) {
    const Problem p = plan_builder::make_problem(make_body(body(in_initial ? Dir::nz : Dir::pz), sites),
                                                 make_body(body(in_initial ? Dir::pz : Dir::nz)));
    const PlanResult r = plan(p, {});
    EXPECT_EQ(r.status, PlanStatus::invalid_problem) << r.message;
    EXPECT_NE(r.message.find(in_initial ? "initial configuration: the functional parts of 'a01'"
                                        : "expected configuration: the functional parts of 'a01'"),
              std::string::npos)
        << r.message;
    EXPECT_EQ(r.evaluations, 0u);
  }
}

// An arm that can back out of its sites but whose every first crawl collides (boxed in)
// cannot start any task; the failure says so instead of only naming the first task. The
// boxed-in arms come from seeded random bodies (the first docking the generator would
// have made before it required a first move), and each is checked to be boxed in first.
TEST(Planner, ABoxedInArmIsNamed) {
  std::mt19937_64 rng(test_args::seed(0x5eedca5eull));
  int named = 0;
  for (int c = 0; c < 40 && named < 1; ++c) {
    auto p = random_problems::random_problem(rng, 8 + static_cast<std::size_t>(c % 9), c % 2 == 0);
    if (!p) continue;
    const auto boxed = random_problems::find_docking(
        *p, nullptr, [](MotionOracle& o, const DockedState& s) { return !o.can_crawl(s); });
    if (!boxed) continue;
    p->initial.arm = *boxed;
    PlanOptions po;
    po.planner = "direct";
    po.time_limit_s = 60.0;
    const PlanResult r = plan(*p, po);
    ASSERT_FALSE(r) << "case " << c << ": a boxed-in arm planned";
    EXPECT_EQ(r.status, PlanStatus::no_route) << r.message;
    EXPECT_NE(r.message.find("the arm is boxed in at its initial sites"), std::string::npos) << r.message;
    std::cout << "[ planner  ] case " << c << ": " << r.message.substr(0, 200) << "\n";
    ++named;
  }
  EXPECT_EQ(named, 1) << "no boxed-in arm among the random bodies";
}

// The stop callback is asked before any motion is evaluated: stopping at once costs no
// evaluation and gives no plan.
TEST(Planner, StopCallbackIsHonoured) {
  PlanOptions o;
  int asked = 0;
  o.stop = [&] { return ++asked > 0; };
  const PlanResult r = plan(small_problem(), o);
  EXPECT_EQ(r.status, PlanStatus::stopped);
  EXPECT_FALSE(r.plan);
  EXPECT_EQ(r.evaluations, 0u);
  EXPECT_GE(asked, 1);
  EXPECT_GT(r.tasks_total, 0u);
  EXPECT_EQ(r.tasks_done, 0u);
}

// Stopping in the middle: once the callback has said stop, no motion is evaluated any more
// (it is asked before every evaluation, and one evaluation takes a few milliseconds, so
// the stop is honoured within about that), and it is not asked again.
TEST(Planner, StopInTheMiddleEvaluatesNothingMore) {
  for (int after : {1, 5, 20}) {
    PlanOptions o;
    int asked = 0, asked_after_stop = 0;
    bool said = false;
    o.stop = [&] {
      if (said) ++asked_after_stop;
      ++asked;
      said = said || asked >= after;
      return said;
    };
    const PlanResult r = plan(small_problem(), o);
    EXPECT_EQ(r.status, PlanStatus::stopped) << after;
    EXPECT_FALSE(r.plan);
    EXPECT_LE(r.evaluations, static_cast<std::size_t>(after)) << "an evaluation after the stop";
    EXPECT_EQ(asked_after_stop, 0) << after;
    EXPECT_NE(r.message.find("stopped"), std::string::npos) << r.message;
  }
}

TEST(Planner, DeadlineIsHonoured) {
  PlanOptions o;
  o.time_limit_s = 1e-9;
  const PlanResult r = plan(small_problem(), o);
  EXPECT_EQ(r.status, PlanStatus::time_limit);
  EXPECT_FALSE(r.plan);
  EXPECT_NE(r.message.find("time limit"), std::string::npos) << r.message;
  // The limit reads as the user gave it, not as "0.000000".
  EXPECT_NE(r.message.find("the time limit of 1e-09 s passed"), std::string::npos) << r.message;
}

// A stop (or deadline) that comes only after the last task was routed ends nothing: the
// plan is whole, so it is returned, verified, with status ok. (The bench's sat28 run once
// reached its 30 s limit just after its 38th and last task and reported no plan.)
TEST(Planner, StopAfterTheLastTaskKeepsThePlan) {
  const Problem p = small_problem();
  PlanOptions o;
  bool last_done = false;
  o.progress = [&](const TaskProgress& t) { last_done = last_done || (t.ok && t.index + 1 == t.total); };
  std::size_t asked_after = 0;
  o.stop = [&] {
    if (last_done) ++asked_after;
    return last_done;
  };
  const PlanResult r = plan(p, o);
  ASSERT_TRUE(r) << to_string(r.status) << ": " << r.message;
  EXPECT_GT(asked_after, 0u) << "the planner did not ask after its last task; the test checks nothing";
  EXPECT_EQ(r.tasks_done, r.tasks_total);
  const VerifyReport v = verify(p, *r.plan);
  EXPECT_TRUE(v) << to_string(v.violation->invariant) << ": " << v.violation->message;
}

// The property that matters: a plan is returned only as one the verifier, replaying it
// from scratch, accepts; and the same seed gives the same plan (time_ms aside).
TEST(Planner, SmallProblemPlanPassesVerify) {
  const Problem p = small_problem();
  const PlanResult r = plan(p, {});
  ASSERT_TRUE(r) << to_string(r.status) << ": " << r.message;
  const VerifyReport v = verify(p, *r.plan);
  ASSERT_TRUE(v) << to_string(v.violation->invariant) << " at step " << v.violation->step << ": "
                 << v.violation->message;
  EXPECT_EQ(r.tasks_done, r.tasks_total);
  EXPECT_GE(r.plan->stats.carries + r.plan->stats.group_carries, r.plan->stats.lower_bound_carries);
  // Steps are continuous: when the base stays, a step starts where the last one ended.
  for (std::size_t s = 1; s < r.plan->steps.size(); ++s)
    if (r.plan->steps[s].base == r.plan->steps[s - 1].base) {
      EXPECT_EQ(r.plan->steps[s].joints.q.front(), r.plan->steps[s - 1].joints.q.back()) << "step " << s;
    }
  const PlanResult again = plan(p, {});
  ASSERT_TRUE(again);
  Plan a = *r.plan, b = *again.plan;
  a.stats.time_ms = b.stats.time_ms = {};
  EXPECT_EQ(io::plan_to_json(a), io::plan_to_json(b));
}

// With four types the paper planner sorts its intermediate rows: a group carry.
TEST(Planner, SmallProblemWithASortPassesVerify) {
  const Problem p = small_problem(false);
  const PlanResult r = plan(p, paper_options());
  ASSERT_TRUE(r) << to_string(r.status) << ": " << r.message;
  const VerifyReport v = verify(p, *r.plan);
  ASSERT_TRUE(v) << to_string(v.violation->invariant) << " at step " << v.violation->step << ": "
                 << v.violation->message;
  EXPECT_GE(r.plan->stats.group_carries, 1u);
}

// The direct planner moves only what must move: on the small problem, fewer motions than
// the paper's, and the verifier accepts the plan.
TEST(Planner, DirectPlannerPlansWithFewerMotions) {
  const Problem p = small_problem();
  PlanOptions o;
  o.planner = "direct";
  const PlanResult direct = plan(p, o);
  ASSERT_TRUE(direct) << to_string(direct.status) << ": " << direct.message;
  const VerifyReport v = verify(p, *direct.plan);
  ASSERT_TRUE(v) << to_string(v.violation->invariant) << " at step " << v.violation->step << ": "
                 << v.violation->message;
  EXPECT_EQ(direct.plan->planner, "direct");
  const PlanResult paper = plan(p, paper_options());
  ASSERT_TRUE(paper);
  EXPECT_LT(direct.plan->stats.motions, paper.plan->stats.motions);
  EXPECT_GE(direct.plan->stats.carries, direct.plan->stats.lower_bound_carries);
}

// The progress callback hears of every task once, in order, with the plan's task count and
// what its route took; the plan is the same with and without it.
TEST(Planner, ProgressReportsEveryTaskInOrder) {
  const Problem p = small_problem(false);
  std::vector<TaskProgress> heard;
  PlanOptions o = paper_options();  // the direct planner reports a put-off task each time it is tried
  o.progress = [&](const TaskProgress& t) { heard.push_back(t); };
  const PlanResult r = plan(p, o);
  ASSERT_TRUE(r) << r.message;
  ASSERT_EQ(heard.size(), r.tasks_total);
  std::size_t steps = 0, evaluations = 0;
  for (std::size_t i = 0; i < heard.size(); ++i) {
    EXPECT_EQ(heard[i].index, i);
    EXPECT_EQ(heard[i].total, r.tasks_total);
    EXPECT_TRUE(heard[i].ok);
    EXPECT_NE(heard[i].task.find("task " + std::to_string(i + 1) + " ("), std::string::npos) << heard[i].task;
    EXPECT_GE(heard[i].ms, 0.0);
    steps += heard[i].steps;
    evaluations += heard[i].evaluations;
  }
  EXPECT_EQ(steps, r.plan->steps.size());
  EXPECT_EQ(evaluations, r.evaluations);
  const PlanResult quiet = plan(p, paper_options());
  ASSERT_TRUE(quiet);
  Plan a = *r.plan, b = *quiet.plan;
  a.stats.time_ms = b.stats.time_ms = {};
  EXPECT_EQ(io::plan_to_json(a), io::plan_to_json(b));
}

// A task that fails is reported too, with its reason, before the result says so.
TEST(Planner, ProgressReportsTheTaskThatFails) {
  Problem p = small_problem();
  PlanOptions o = paper_options();
  o.route.max_evaluations = 0;  // no motion may be evaluated: the first task that needs one fails
  std::vector<TaskProgress> heard;
  o.progress = [&](const TaskProgress& t) { heard.push_back(t); };
  const PlanResult r = plan(p, o);
  ASSERT_FALSE(r);
  ASSERT_FALSE(heard.empty());
  EXPECT_FALSE(heard.back().ok);
  EXPECT_FALSE(heard.back().reason.empty());
  EXPECT_EQ(heard.back().index, r.tasks_done);
}

// The direct planner never gives up where the paper's succeeds (issue: complete), on small
// seeded random problems end to end: whenever the paper planner finds a verified plan, the
// direct planner (with its put-off tasks, re-plans and fallbacks) finds one too, and the
// verifier accepts it. `--cases N` raises the count (6 by default, 1 under sanitizers).
TEST(Planner, DirectPlansWhereverThePaperPlans) {
#ifdef CELLSAT_SANITIZED
  const int cases = test_args::cases(1);
#else
  const int cases = test_args::cases(6);
#endif
  std::mt19937_64 rng(test_args::seed(0xd1ec7ull));
  int made = 0, paper_ok = 0, direct_ok = 0, direct_fewer = 0;
  for (int c = 0; c < cases; ++c) {
    const std::size_t n = 5 + static_cast<std::size_t>(c % 4);
    auto p = random_problems::random_problem(rng, n, c % 2 == 0);
    if (!p || !random_problems::dock_arm(rng, *p)) continue;
    ++made;
    PlanOptions po = paper_options();
    po.seed = static_cast<std::uint64_t>(c) + 1;
    const PlanResult paper = plan(*p, po);
    po.planner = "direct";
    const PlanResult direct = plan(*p, po);
    if (direct) {
      ++direct_ok;
      const VerifyReport v = verify(*p, *direct.plan);
      EXPECT_TRUE(v) << "case " << c << ": " << to_string(v.violation->invariant) << " at step " << v.violation->step
                     << ": " << v.violation->message;
    }
    if (!paper) continue;
    ++paper_ok;
    EXPECT_TRUE(verify(*p, *paper.plan)) << "case " << c;
    ASSERT_TRUE(direct) << "case " << c << " (" << n << " cells): the paper plans it, direct does not: "
                        << to_string(direct.status) << ": " << direct.message;
    direct_fewer += direct.plan->stats.motions < paper.plan->stats.motions;
  }
  EXPECT_GT(made, 0);
  std::cout << "[ planner  ] random problems: " << made << " made, the paper plans " << paper_ok << ", direct "
            << direct_ok << " (with fewer motions than the paper's in " << direct_fewer << ")\n";
}

// The campaign's problems are bodies that can be: no two functional parts meet where the
// cells rest (the generator keeps functional faces off one another's positions; four of
// the first 20 problems had such parts before it did, and none of them could plan).
TEST(Planner, GeneratedBodiesHaveNoFunctionalPartsThatMeet) {
  std::mt19937_64 rng(test_args::seed(0x0bd1e5ull));
  const int cases = test_args::cases(40);
  int made = 0;
  for (int c = 0; c < cases; ++c) {
    const auto p = random_problems::random_problem(rng, 8 + static_cast<std::size_t>(c % 57), false);
    if (!p) continue;
    ++made;
    for (const Configuration* body : {&p->initial, &p->expected}) {
      const auto o = resting_overlap(*body);
      EXPECT_FALSE(o) << "case " << c << ": " << resting_overlap_message(*body, *o);
    }
  }
  EXPECT_GE(made, cases * 9 / 10);
}

// Robustness on generated problems of 8-16 cells (issue 5's campaign, its fast subset):
// the direct planner, end to end with a time limit, returns either a plan the verifier
// accepts or a failure with its status and a reason; never a plan that does not verify,
// never an internal error. The counts are printed so the campaign can be run larger
// (`--cases N`, 2 by default; 0 under the sanitizers, whose runs take minutes a case) and
// on other sizes (`--cells MIN-MAX`).
TEST(Planner, GeneratedProblemsGetAVerifiedPlanOrAReason) {
#ifdef CELLSAT_SANITIZED
  const int cases = test_args::cases(0);
#else
  const int cases = test_args::cases(2);
#endif
  // Sizes cycle through the range (8-16 unless --cells says otherwise), so any prefix of
  // the campaign covers them evenly.
  const test_args::CellRange sizes = test_args::cells({8, 16});
  std::mt19937_64 rng(test_args::seed(0x5eedca5eull));
  int made = 0, planned = 0, motions = 0, second = 0;
  std::map<std::string, int> failures;
  for (int c = 0; c < cases; ++c) {
    const std::size_t n = static_cast<std::size_t>(sizes.lo + c % (sizes.hi - sizes.lo + 1));
    auto p = random_problems::random_problem(rng, n, c % 2 == 0);
    if (!p || !random_problems::dock_arm(rng, *p)) continue;
    ++made;
    PlanOptions po;
    po.planner = "direct";
    po.seed = static_cast<std::uint64_t>(c) + 1;
    po.time_limit_s = 60.0;
    po.direct.hold_on_landing = po.direct.choose_targets = test_args::held_landings();
    const PlanResult r = plan(*p, po);
    if (r) {
      ++planned;
      motions += static_cast<int>(r.plan->stats.motions);
      if (r.fallback.find("with the landing filter") != std::string::npos) ++second;
      std::cout << "[ planner  ] case " << c << " (" << n << " cells): " << r.plan->stats.motions << " motions"
                << (r.fallback.empty() ? "" : "; " + r.fallback.substr(0, 160)) << "\n";
      const VerifyReport v = verify(*p, *r.plan);
      EXPECT_TRUE(v) << "case " << c << ": " << to_string(v.violation->invariant) << " at step "
                     << v.violation->step << ": " << v.violation->message;
      continue;
    }
    EXPECT_NE(r.status, PlanStatus::internal) << "case " << c << ": " << r.message;
    EXPECT_FALSE(r.message.empty()) << "case " << c;
    ++failures[std::string(to_string(r.status))];
    std::cout << "[ planner  ] case " << c << " (" << n << " cells): " << to_string(r.status) << ": "
              << r.message.substr(0, 240) << "\n";
  }
  std::cout << "[ planner  ] generated problems of " << sizes.lo << "-" << sizes.hi << " cells: " << made
            << " made, " << planned << " planned and verified (" << motions << " motions in all; " << second
            << " by the second attempt, with the landing filter)";
  for (const auto& [status, count] : failures) std::cout << ", " << count << " " << status;
  std::cout << "\n";
}

// Case `k` of GeneratedProblemsGetAVerifiedPlanOrAReason with --cells LO-HI: the same
// draws from the same seed, so a failure the campaign prints can be planned alone.
std::optional<Problem> campaign_case(std::size_t lo, std::size_t hi, int k) {
  std::mt19937_64 rng(0x5eedca5eull);
  std::optional<Problem> p;
  for (int c = 0; c <= k; ++c) {
    p = random_problems::random_problem(rng, lo + static_cast<std::size_t>(c) % (hi - lo + 1), c % 2 == 0);
    if (!p || !random_problems::dock_arm(rng, *p)) p.reset();
  }
  return p;
}

// Plans `p` with `po` and checks that the plan verifies (a failure to plan fails the test
// too); the result, for the caller's own checks.
PlanResult plan_and_verify(const Problem& p, const PlanOptions& po) {
  PlanResult r = plan(p, po);
  if (!r) {
    ADD_FAILURE() << to_string(r.status) << ": " << r.message;
    return r;
  }
  const VerifyReport v = verify(p, *r.plan);
  EXPECT_TRUE(v) << to_string(v.violation->invariant) << " at step " << v.violation->step << ": "
                 << v.violation->message;
  return r;
}

// When no base can set a cell down because a body cell stands in the way of the dock lines
// (PathFailure::no_landing), the failure names that cell, and the next plan moves it aside
// first (an eviction), as for a cell met backing out. Before, the move was only avoided
// from where its cell stood, and the re-plans moved the blocked cell about instead. Case
// 47 of the generated problems above (10 cells) meets this at its sixth task: 'c6' cannot
// be set down, the dock lines meet 'c5', and the re-plan's eviction of 'c5' is named in
// PlanResult::fallback. A park refused so is avoided instead (another park position serves
// as well; since 2026-12-22): case 17 (16 cells) meets it at its ninth task, parking 'c4'
// where the dock lines meet 'c2', and no later plan tries that park again. (Release suite
// only, about 6 s.)
TEST(Planner, ACellInTheWayOfALandingIsMovedAside) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "a 16-cell end-to-end plan runs in the Release suite only";
#endif
  const auto run = [](int k, std::vector<TaskProgress>& heard) {
    const std::optional<Problem> p = campaign_case(8, 16, k);
    if (!p) {
      ADD_FAILURE() << "case " << k << " is not drawn as it was";
      return PlanResult{};
    }
    PlanOptions po;
    po.planner = "direct";
    po.seed = static_cast<std::uint64_t>(k) + 1;
    po.time_limit_s = 120.0;
    po.progress = [&](const TaskProgress& t) { heard.push_back(t); };
    return plan_and_verify(*p, po);
  };
  // The task's text without its index ("task 9 (melt, ...)" -> "(melt, ...)").
  const auto move_of = [](const TaskProgress& t) { return t.task.substr(t.task.find('(')); };
  const std::string mark = " of the dock lines met '";
  {
    std::vector<TaskProgress> heard;
    const PlanResult r = run(47, heard);
    ASSERT_TRUE(r);
    const bool refused = std::any_of(heard.begin(), heard.end(), [&](const TaskProgress& t) {
      return !t.ok && t.task.find("(grow, 'c6'") != std::string::npos && t.reason.find(mark + "c5'") != std::string::npos;
    });
    EXPECT_TRUE(refused) << "case 47's landing of 'c6' was not refused with 'c5' in its way";
    EXPECT_NE(r.fallback.find("out of the way: 'c5' for 'c6'"), std::string::npos) << r.fallback;
  }
  {
    std::vector<TaskProgress> heard;
    const PlanResult r = run(17, heard);
    ASSERT_TRUE(r);
    std::size_t parks_refused = 0;
    for (std::size_t k = 0; k < heard.size(); ++k) {
      const TaskProgress& t = heard[k];
      if (t.ok || t.task.find("(melt,") == std::string::npos || t.reason.find(mark) == std::string::npos ||
          t.reason.find("not searched again") != std::string::npos)
        continue;
      ++parks_refused;
      // Within the same plan the put-off task is reported again from the record of failed
      // searches; a later plan does not make the park at all.
      for (std::size_t l = k + 1; l < heard.size(); ++l) {
        if (heard[l].reason.find("not searched again") != std::string::npos) continue;
        EXPECT_NE(move_of(heard[l]), move_of(t)) << "the park " << move_of(t) << " was tried again: " << heard[l].reason;
      }
    }
    EXPECT_GT(parks_refused, 0u) << "case 17 refused no park with a cell in the way";
    std::cout << "[ planner  ] case 17: " << r.plan->stats.motions << " motions, " << parks_refused
              << " park(s) refused with a cell in the way\n";
  }
}

// A park whose onward search runs out must leave the next parks something to try
// (RouteOptions::halve_after_park, which the planner's defaults set). Case 5 of the
// campaign with --cells 17-32 (22 cells), planned by the paper's planner: its seventh task,
// a melt carry of the thruster 'c3' to [4, 1, -1], parked it at [2, -1, -1], [4, -1, -1]
// and [3, -1, -1], and the search on from the third park spent all that was left of the
// task's 48,000 evaluations: no route, and no other park tried. Halved at each park, the
// task routes (9457 evaluations) and the whole plan verifies; without halving it still
// fails there. (Release suite only: two 22-cell plans, 46-59 s.)
TEST(Planner, AParkThatLeadsNowhereLeavesTheOtherParksBudget) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "two 22-cell end-to-end plans run in the Release suite only";
#endif
  constexpr int kCase = 5;
  const std::optional<Problem> p = campaign_case(17, 32, kCase);
  ASSERT_TRUE(p) << "case " << kCase << " is not drawn as it was";
  PlanOptions po;
  po.planner = "paper";
  po.seed = kCase + 1;
  ASSERT_TRUE(po.route.halve_after_park);
  const PlanResult r = plan_and_verify(*p, po);
  ASSERT_TRUE(r);
  // The control: the whole rest of the budget after each park.
  po.route.halve_after_park = false;
  const PlanResult whole = plan(*p, po);
  EXPECT_EQ(whole.status, PlanStatus::no_route) << whole.message;
  EXPECT_NE(whole.message.find("'c3' from [0, -1, 1] to [4, 1, -1]"), std::string::npos) << whole.message;
  std::cout << "[ planner  ] case " << kCase << " of 17-32 cells: " << r.plan->stats.motions
            << " motions; with the whole rest after each park: " << whole.message.substr(0, 160) << "\n";
}

// A failed search is not made again in the same body. The reports that follow a failure
// with the same index (no task routed since, so the body and the arm are as they were)
// belong to one attempt; once a task's search failed without being cut short at the small
// budget (`retry_evaluations`), each later report of that task in them spends no
// evaluation (its re-plans and retries meet the same search). Returns how many such
// reports there were.
std::size_t searches_not_repeated(const std::vector<TaskProgress>& reports, std::size_t retry_evaluations) {
  std::size_t not_repeated = 0;
  for (std::size_t k = 0; k < reports.size(); ++k) {
    const TaskProgress& failed = reports[k];
    if (failed.ok || failed.evaluations == 0 || failed.evaluations == retry_evaluations) continue;
    for (std::size_t l = k + 1; l < reports.size() && reports[l].index == failed.index; ++l) {
      if (reports[l].task != failed.task) continue;
      EXPECT_EQ(reports[l].evaluations, 0u) << failed.task << " was searched again in the body it failed in";
      EXPECT_FALSE(reports[l].ok) << failed.task;
      ++not_repeated;
    }
  }
  return not_repeated;
}

// Case k of the campaign with --cells LO-HI, planned by the direct planner (seed k + 1, no
// time limit, so the plan is the same on every machine) and verified; its figures printed.
// `not_repeated`: how many reports were of searches not made again (searches_not_repeated).
PlanResult plan_direct_case(std::size_t lo, std::size_t hi, int k, std::size_t* not_repeated = nullptr) {
  const std::optional<Problem> p = campaign_case(lo, hi, k);
  if (!p) {
    ADD_FAILURE() << "case " << k << " is not drawn as it was";
    return {};
  }
  PlanOptions po;
  po.planner = "direct";
  po.seed = static_cast<std::uint64_t>(k) + 1;
  std::vector<TaskProgress> reports;
  po.progress = [&](const TaskProgress& t) { reports.push_back(t); };
  PlanResult r = plan_and_verify(*p, po);
  const std::size_t n = searches_not_repeated(reports, po.retry_evaluations);
  if (not_repeated) *not_repeated = n;
  if (r)
    std::cout << "[ planner  ] case " << k << " of " << lo << "-" << hi << " cells: " << r.plan->stats.motions
              << " motions; " << n << " searches not made again; " << r.fallback.substr(0, 160) << "\n";
  return r;
}

// A search that failed is not made again while the body and the arm are as they were: the
// re-plan and the retries meet it in the record of failed searches (route_tasks). Case 7
// of the campaign's 8-16 cells has such a search; sat28 had one until its re-plan took
// another placement (2026-12-21). (Release suite only, about 3 s.)
TEST(Planner, AFailedSearchIsNotMadeAgainInTheSameBody) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "a 15-cell end-to-end plan runs in the Release suite only";
#endif
  std::size_t not_repeated = 0;
  const PlanResult r = plan_direct_case(8, 16, 7, &not_repeated);
  ASSERT_TRUE(r);
  EXPECT_GT(not_repeated, 0u);
}

// A direct re-plan that routes nothing goes on when its failures taught something (a move
// to avoid, a cell to move aside), since the next plan differs; and a cell none of whose
// interface faces is free gets a neighbour covering one moved aside. Case 9 of the
// campaign with --cells 17-32 (26 cells) stalls at its second task. Its re-plan moved
// 'c3' and 'c13' out of the way, to parks where no base could set them down, routed
// nothing, and so ended the re-plans: the paper's planner then failed a grow carry ("no
// route"). Now a park with no landing is avoided (another park serves as well), the
// re-plans go on, and 'c15', covering 'c0', is moved aside: the direct planner plans it
// without the paper's fallback. (Release suite only, about 20 s.)
// A body met again with nothing learned still ends the re-plans; case 1 of 17-32 cells,
// which that check once caught, now learns on every round (346 motions, docs/planners.md).
TEST(Planner, ARePlanThatLearnsGoesOn) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "a 26-cell end-to-end plan runs in the Release suite only";
#endif
  const PlanResult r = plan_direct_case(17, 32, 9);
  ASSERT_TRUE(r);
  EXPECT_EQ(r.fallback.find("the paper's planner"), std::string::npos) << r.fallback;
  EXPECT_NE(r.fallback.find("'c15' for 'c0'"), std::string::npos) << r.fallback;
}

// Where the paper's plan of the whole problem stalls too, the direct task planner goes on
// from there (the fallback's third step, docs/planners.md): the paper's intermediate is
// sorted and part grown, and what stops the paper there (a grow carry no base can set down
// beside the intermediate) is what the direct planner's evictions and re-plans are for.
// Case 7 of 17-32 cells (24 cells): the direct plans stall at a melt carry, the paper's
// planner goes on from there and fails, then plans the whole problem and fails at its task
// 54 ('c8': every dock line meets 'c15', the intermediate's last cell); before 2026-12-25
// that ended in `no route`. Now the direct task planner finishes it, and the plan verifies.
// (Release suite only, about 80 s.)
TEST(Planner, APaperPlanThatStallsIsFinishedByTheDirectPlanner) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "a 24-cell end-to-end plan runs in the Release suite only";
#endif
  const PlanResult r = plan_direct_case(17, 32, 7);
  ASSERT_TRUE(r);
  EXPECT_NE(r.fallback.find("the paper's planner planned the whole problem as far as its task"), std::string::npos)
      << r.fallback;
  EXPECT_NE(r.fallback.find("the direct task planner went on from there"), std::string::npos) << r.fallback;
}

// A stop (or a time limit) names the stage planning was in: the task counts start again
// with the direct planner's second attempt and with each plan of the whole problem, so
// "after 0 of 36 tasks" alone read as if nothing had been done (case 5 of 33-64 cells, at
// 60 s). Case 7 of 17-32 cells: its first attempt stalls at task 32; stopped as soon as a
// report's index falls (the second attempt has begun), the message says so. (Release
// suite only, about 10 s.)
TEST(Planner, AStopNamesTheStageOfPlanning) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "a 24-cell end-to-end plan runs in the Release suite only";
#endif
  const std::optional<Problem> p = campaign_case(17, 32, 7);
  ASSERT_TRUE(p);
  PlanOptions po;
  po.planner = "direct";
  po.seed = 8;
  std::size_t highest = 0;
  bool restarted = false;
  po.progress = [&](const TaskProgress& t) {
    restarted = restarted || t.index < highest;
    highest = std::max(highest, t.index);
  };
  po.stop = [&] { return restarted; };
  const PlanResult r = plan(*p, po);
  EXPECT_EQ(r.status, PlanStatus::stopped) << r.message;
  EXPECT_NE(r.message.find("tasks, in the direct planner's second attempt (from the start, with the landing filter)"),
            std::string::npos)
      << r.message;
}

// The direct task planner's next move after a park does not undo it: the park made room
// for another cell, and the nearest move (from where the arm just set the cell down) was
// most often the parked cell going straight back. Case 6 of
// 17-32 cells parked and brought back 'c18', 'c21', 'c11' and others again and again
// through re-plans: 263 motions. With that move last it planned in 89 motions with one
// re-plan and no paper fallback; since the task plan of the placement with the fewest
// tasks is kept (not the first that completes), in 137. (Release suite only, about 8 s.)
TEST(Planner, AParkIsNotUndoneAtOnce) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "a 23-cell end-to-end plan runs in the Release suite only";
#endif
  const PlanResult r = plan_direct_case(17, 32, 6);
  ASSERT_TRUE(r);
  EXPECT_LT(r.plan->stats.motions, 263u) << r.fallback;
  EXPECT_EQ(r.fallback.find("the paper's planner"), std::string::npos) << r.fallback;
}

// End to end on the 16-cell example: task, path and joint planning with collision checks,
// and the plan the verifier accepts. (Minutes in Release; skipped under the sanitizers.)
TEST(PlannerExamples, Sat16PlansAndVerifies) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "the 16-cell end-to-end plan runs in the Release suite only";
#endif
  const auto p = io::load_problem(std::string(CELLSAT_SOURCE_DIR) + "/data/examples/sat16/problem.yaml");
  ASSERT_TRUE(p) << p.error.to_string();
  const PlanResult r = plan(*p, paper_options());
  ASSERT_TRUE(r) << to_string(r.status) << ": " << r.message;
  const VerifyReport v = verify(*p, *r.plan);
  ASSERT_TRUE(v) << to_string(v.violation->invariant) << " at step " << v.violation->step << ": "
                 << v.violation->message;
  const PlanStats& s = r.plan->stats;
  std::cout << "[ sat16    ] " << s.motions << " motions: " << s.carries << " carries, " << s.group_carries
            << " group carries, " << s.crawls << " crawls; " << s.cells_moved << " cells moved; duration "
            << s.duration_s << " s; min clearance " << s.min_clearance << "; " << r.evaluations
            << " motion evaluations; planning " << s.time_ms.total << " ms (task " << s.time_ms.task << ")\n";
}

// Plans data/examples/NAME end to end with `o` into `r` and checks that the verifier
// accepts the plan (fatal failures otherwise: the caller returns on HasFatalFailure()).
void plan_example_verified(const std::string& name, const PlanOptions& o, std::optional<Problem>& p, PlanResult& r) {
  auto loaded = io::load_problem(std::string(CELLSAT_SOURCE_DIR) + "/data/examples/" + name + "/problem.yaml");
  ASSERT_TRUE(loaded) << loaded.error.to_string();
  p = std::move(*loaded);
  r = plan(*p, o);
  ASSERT_TRUE(r) << to_string(r.status) << ": " << r.message;
  EXPECT_EQ(r.plan->planner, o.planner);
  const VerifyReport v = verify(*p, *r.plan);
  ASSERT_TRUE(v) << to_string(v.violation->invariant) << " at step " << v.violation->step << ": "
                 << v.violation->message;
  // CELLSAT_TEST_PLANS=DIR keeps each verified example plan as DIR/NAME-PLANNER.json: .ci/run
  // hands sat128's to the browser viewer's test rather than planning it again (12 min).
  if (const char* dir = std::getenv("CELLSAT_TEST_PLANS"); dir && *dir) {
    const std::string out = std::string(dir) + "/" + name + "-" + o.planner + ".json";
    const auto failed = io::write_plan(out, *r.plan);
    EXPECT_FALSE(failed) << failed->to_string();
  }
}

// The options of the examples' direct end-to-end runs, and how their figures are printed.
PlanOptions direct_options() {
  PlanOptions o;
  o.planner = "direct";
  return o;
}
std::string motion_counts(const PlanStats& s) {
  return std::to_string(s.motions) + " motions: " + std::to_string(s.carries) + " carries, " +
         std::to_string(s.crawls) + " crawls";
}
std::string fallback_text(const PlanResult& r) { return r.fallback.empty() ? "none" : r.fallback; }

// End to end with the direct planner on the 16-cell example: it moves only what must move,
// so its verified plan has fewer motions than the paper's on the same problem. Its third
// task has no route at first (a thruster beside the body); put off, it is routed once the
// others have changed the body. (Release suite only, like the paper's sat16 run.)
//
// Its put-off tasks are retried with PlanOptions::retry_evaluations (300) while other tasks
// route: the reports show such retries cut short at 300, each followed by a later search of
// the same move, and no search past the full budget.
TEST(PlannerExamples, Sat16DirectPlansWithFewerMotionsThanThePaper) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "the 16-cell end-to-end plan runs in the Release suite only";
#endif
  std::optional<Problem> p;
  PlanResult r;
  PlanOptions o = direct_options();
  std::vector<TaskProgress> reports;
  o.progress = [&](const TaskProgress& t) { reports.push_back(t); };
  plan_example_verified("sat16", o, p, r);
  if (HasFatalFailure()) return;
  // The move of a report: its text without the leading "task N (".
  const auto move_of = [](const TaskProgress& t) { return t.task.substr(t.task.find('(')); };
  std::size_t cut_short = 0;
  for (std::size_t k = 0; k < reports.size(); ++k) {
    EXPECT_LE(reports[k].evaluations, o.route.max_evaluations) << reports[k].task;
    if (reports[k].ok || reports[k].evaluations != o.retry_evaluations) continue;
    ++cut_short;
    const bool again = std::any_of(reports.begin() + static_cast<std::ptrdiff_t>(k) + 1, reports.end(),
                                   [&](const TaskProgress& t) { return move_of(t) == move_of(reports[k]); });
    EXPECT_TRUE(again) << reports[k].task << " was cut short and never searched again";
  }
  EXPECT_GT(cut_short, 0u);
  const PlanResult paper = plan(*p, paper_options());
  ASSERT_TRUE(paper) << paper.message;
  EXPECT_LT(r.plan->stats.motions, paper.plan->stats.motions);
  EXPECT_GE(r.plan->stats.carries + r.plan->stats.group_carries, r.plan->stats.lower_bound_carries);
  std::cout << "[ sat16    ] direct: " << motion_counts(r.plan->stats) << "; planning " << r.plan->stats.time_ms.total
            << " ms; " << cut_short << " retries cut short; paper: " << paper.plan->stats.motions
            << " motions; fallback: " << fallback_text(r) << "\n";
}

// The direct planner with the path layer's landing filter in every attempt
// (PlanOptions::route.landing_filter): carries only from bases that can set the cell down.
// Its sat16 plan is verified like the default one. (Release suite only.)
TEST(PlannerExamples, Sat16DirectWithTheLandingFilterPlansAndVerifies) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "the 16-cell end-to-end plan runs in the Release suite only";
#endif
  std::optional<Problem> p;
  PlanOptions o = direct_options();
  o.route.landing_filter = true;
  PlanResult r;
  plan_example_verified("sat16", o, p, r);
  if (HasFatalFailure()) return;
  EXPECT_GE(r.plan->stats.carries + r.plan->stats.group_carries, r.plan->stats.lower_bound_carries);
  EXPECT_EQ(r.fallback.find("with the landing filter"), std::string::npos) << "one attempt only: " << r.fallback;
  std::cout << "[ sat16    ] direct, landing filter: " << motion_counts(r.plan->stats) << "; planning "
            << r.plan->stats.time_ms.total << " ms; fallback: " << fallback_text(r) << "\n";
}

// End to end with the direct planner on the 28-cell example. A solar panel ('sol03') can
// leave its place only before its neighbour's panel ('sol02') lands beside it: every carry
// out meets that panel. The path layer names the cell in the way, and the re-plan moves it
// aside and back (an eviction), so the whole plan is found and verified.
TEST(PlannerExamples, Sat28DirectPlansAndVerifies) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "the 28-cell end-to-end plan runs in the Release suite only";
#endif
  std::optional<Problem> p;
  PlanOptions o = direct_options();
  std::vector<TaskProgress> reports;
  o.progress = [&](const TaskProgress& t) { reports.push_back(t); };
  PlanResult r;
  plan_example_verified("sat28", o, p, r);
  if (HasFatalFailure()) return;
  EXPECT_GE(r.plan->stats.carries + r.plan->stats.group_carries, r.plan->stats.lower_bound_carries);
  // A failed search is not made again in the same body (sat28 plans in the first attempt).
  const std::size_t not_repeated = searches_not_repeated(reports, o.retry_evaluations);
  // The eviction: 'sol03' lands in place for good while 'sol02', which had been at
  // [3, 0, -1] before, is away from there (it comes back after: the verifier checked the
  // final body).
  const auto replay = PlanReplay::make(p->initial, *r.plan, o.arm);
  ASSERT_TRUE(replay);
  const Vec3i in_place{3, 0, -1};
  std::size_t sol03_placed = r.plan->steps.size(), sol02_there = r.plan->steps.size();
  for (std::size_t k = 0; k < r.plan->steps.size(); ++k)
    for (const MovedCell& m : r.plan->steps[k].moved) {
      if (m.cell == "sol03") sol03_placed = k;
      if (m.cell == "sol02" && m.at == in_place && sol02_there == r.plan->steps.size()) sol02_there = k;
    }
  ASSERT_LT(sol02_there, sol03_placed) << "'sol02' was not at " << to_string(in_place) << " before 'sol03' moved";
  const Configuration& then = replay->body_before(sol03_placed);
  EXPECT_NE(then.cell(then.find("sol02")).at, in_place) << "'sol03' left with 'sol02' in its way";
  const PlanStats& s = r.plan->stats;
  std::cout << "[ sat28    ] direct: " << motion_counts(s) << "; lower bound " << s.lower_bound_carries
            << " carries; planning " << s.time_ms.total << " ms; " << r.evaluations << " evaluations; "
            << not_repeated << " searches not made again; fallback: " << fallback_text(r) << "\n";
}

// End to end with the paper's planner on the 28-cell example: its melt carries cross the
// plate through chains of short hops, and its sort moves whole rows through group parks
// (docs/path-planning.md), so every one of its 65 tasks is routed and the plan verified.
// Its direct plan, moving only what must move, has fewer motions. (Release suite only.)
TEST(PlannerExamples, Sat28PaperPlansAndVerifies) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "the 28-cell end-to-end plan runs in the Release suite only";
#endif
  std::optional<Problem> p;
  PlanResult r;
  plan_example_verified("sat28", paper_options(), p, r);
  if (HasFatalFailure()) return;
  const PlanStats& s = r.plan->stats;
  EXPECT_EQ(r.tasks_done, r.tasks_total);
  EXPECT_GT(s.group_carries, 0u) << "the sort's rows move as groups";
  EXPECT_GE(s.carries + s.group_carries, 2 * p->initial.size()) << "the paper carries every cell twice at least";
  EXPECT_TRUE(r.fallback.empty()) << r.fallback;
  std::cout << "[ sat28    ] paper: " << motion_counts(s) << ", " << s.group_carries << " group carries; duration "
            << s.duration_s << " s; planning " << s.time_ms.total << " ms; " << r.evaluations << " evaluations\n";
}

// sat128 end to end with the paper's planner: 312 tasks (128 melt carries across the 8 x 16
// plate to the intermediate, 56 sort tasks, 50 of them group carries of up to 24 cells,
// and 128 grow carries) must all route, and the plan must pass the verifier. The paper's
// order is fixed, so its carries get sixteen times the route options' motion evaluations
// (route_task). Each of these stopped the plan once:
// - task 42, `sol12`, a panel lying in the plate, leaves only by a first hop away from its
//   target (Path.TransportStepsBackWhereNoNearerHopLeaves);
// - task 60, `thr09`, lands only from a last park where it is turned as it lands
//   (Path.TransportSetsTheCellDownTurnedAsItLandsAtItsLastPark);
// - task 61, `sol09`, needs a level hop at a park on the way
//   (Path.ShortHopsStepSidewaysAtAParkWhenNoNearerChainWorks);
// - task 142, the top row of 15 cells to the column's foot, goes round the column
//   (Path.GroupTransportGoesRoundTheColumnByHopsToGo);
// - tasks 220 and 293, grow carries from the plate with the arm on the grown shape, need the
//   approach in greedy stages (Path.ShortHopsApproachTheCellInStages).
// Some tasks need more than four times the default 3000 evaluations. (About 13 minutes in
// Release; the longest test of the suite.)
// Lazy crawls (RouteOptions::lazy_crawls, experimental, off by default) through the whole
// paper planner on the 16-cell example: every route's crawls are evaluated only once the
// route reaches its carry, from the postures the arm really ends in. The property: the plan
// verifies. (Release only, about 5 s; 177 motions against 192 eager when measured.)
TEST(PlannerExamples, Sat16PaperWithLazyCrawlsVerifies) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "about 5 s in Release; the path tests run lazy crawls in every build";
#endif
  PlanOptions o = paper_options();
  o.route.lazy_crawls = true;
  std::optional<Problem> p;
  PlanResult r;
  plan_example_verified("sat16", o, p, r);
  if (HasFatalFailure()) return;
  std::cout << "[ sat16    ] paper, lazy crawls: " << motion_counts(r.plan->stats) << "; " << r.evaluations
            << " evaluations, planning " << r.plan->stats.time_ms.total << " ms\n";
}

TEST(PlannerExamples, Sat128PaperPlansAndVerifies) {
#ifdef CELLSAT_SANITIZED
  GTEST_SKIP() << "the 128-cell plan runs in the Release suite only";
#endif
  PlanOptions o = paper_options();
  std::vector<TaskProgress> heard;
  o.progress = [&](const TaskProgress& t) { heard.push_back(t); };
  std::optional<Problem> p;
  PlanResult r;
  plan_example_verified("sat128", o, p, r);
  if (HasFatalFailure()) return;
  ASSERT_EQ(r.tasks_total, 312u);
  EXPECT_EQ(r.tasks_done, r.tasks_total);
  ASSERT_EQ(heard.size(), 312u) << "a paper task is searched once: no task failed";
  std::size_t most = 0;
  for (const TaskProgress& t : heard) {
    EXPECT_TRUE(t.ok) << t.task << ": " << t.reason;
    most = std::max(most, t.evaluations);
  }
  EXPECT_GT(most, 4 * PlanOptions::default_route().max_evaluations);
  EXPECT_NE(heard[41].task.find("'sol12'"), std::string::npos) << heard[41].task;
  EXPECT_NE(heard[59].task.find("'thr09'"), std::string::npos) << heard[59].task;
  EXPECT_NE(heard[60].task.find("'sol09'"), std::string::npos) << heard[60].task;
  EXPECT_NE(heard[141].task.find("group of 15 cells held by 'cmp01'"), std::string::npos) << heard[141].task;
  EXPECT_NE(heard[219].task.find("'com08'"), std::string::npos) << heard[219].task;
  EXPECT_NE(heard[292].task.find("'com02'"), std::string::npos) << heard[292].task;
  const PlanStats& s = r.plan->stats;
  EXPECT_GT(s.group_carries, 0u) << "the sort's rows move as groups";
  EXPECT_GE(s.carries + s.group_carries, 2 * p->initial.size()) << "the paper carries every cell twice at least";
  EXPECT_TRUE(r.fallback.empty()) << r.fallback;
  std::cout << "[ sat128   ] paper: " << motion_counts(s) << ", " << s.group_carries << " group carries; duration "
            << s.duration_s << " s; planning " << s.time_ms.total << " ms; " << r.evaluations
            << " evaluations, at most " << most << " a task\n";
}

}  // namespace
