// PlanReplay follows a plan for display (export, render, viewer). Its scenes must agree
// with the plan itself: at each step's start the cells stand where the replayed body puts
// them and the moving end is docked at `from`; at its end the carried cells have landed
// where the plan declares them and the end is docked at `to`. Checked on planned,
// verified plans of plate4 and of seeded random problems (--cases, --seed). And the arm's
// posture is continuous from one step to the next.
#include <gtest/gtest.h>

#include <random>

#include "cellsat/io.hpp"
#include "cellsat/planner.hpp"
#include "cellsat/replay.hpp"
#include "cellsat/verify.hpp"
#include "support/args.hpp"
#include "support/plan_builder.hpp"
#include "support/random_problems.hpp"

using namespace cellsat;

namespace {

double pose_gap(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::max((a.translation() - b.translation()).norm(), (a.linear() - b.linear()).cwiseAbs().maxCoeff());
}

using plan_builder::pose_of;  // the test helpers' own, independent of the library's

// The scene's cells are exactly the body's, in the same order.
void expect_scene_is_body(const Scene& s, const Configuration& body, const std::string& what) {
  ASSERT_EQ(s.cells.size(), body.size()) << what;
  for (CellIndex i = 0; i < body.size(); ++i)
    EXPECT_LT(pose_gap(s.cells[i], pose_of(body.cell(i))), 1e-6) << what << ": cell " << body.cell(i).id;
}

void check_replay(const Problem& p, const Plan& plan, const std::string& name) {
  std::string why;
  const auto r = PlanReplay::make(p.initial, plan, ArmModel{}, &why);
  ASSERT_TRUE(r) << name << ": " << why;
  ASSERT_EQ(r->steps(), plan.steps.size());
  EXPECT_NEAR(r->duration(), plan.stats.duration_s, 1e-9) << name;
  for (std::size_t k = 0; k < r->steps(); ++k) {
    const std::string what = name + " step " + std::to_string(k);
    const Step& st = plan.steps[k];
    const Configuration& before = r->body_before(k);
    const Configuration& after = r->body_before(k + 1);
    // Start: the body before the step, the moving end at `from`.
    const Scene s0 = r->at(r->start_of(k));
    EXPECT_EQ(s0.step, k) << what;
    expect_scene_is_body(s0, before, what + " start");
    ASSERT_TRUE(s0.base) << what;
    EXPECT_TRUE(docks_at(*s0.base * s0.arm.end, before.cell(before.find(st.from.cell)).at, st.from.face, 1e-6))
        << what;
    // End (the step's own last row): carried cells landed, the end at `to`.
    Scene s1 = r->at(r->start_of(k) + st.joints.duration() * (1.0 - 1e-12));
    if (st.joints.duration() > 0) {
      EXPECT_EQ(s1.step, k) << what;
      for (CellIndex i = 0; i < after.size(); ++i)
        EXPECT_LT(pose_gap(s1.cells[i], pose_of(after.cell(i))), 1e-3) << what << " end: cell " << after.cell(i).id;
      EXPECT_TRUE(docks_at(*s1.base * s1.arm.end, after.cell(after.find(st.to.cell)).at, st.to.face, 1e-3)) << what;
    }
    for (const MovedCell& m : st.moved) {
      const CellIndex i = after.find(m.cell);
      EXPECT_EQ(after.cell(i).at, m.at) << what;
      EXPECT_TRUE(s0.carried[i]) << what;
    }
    EXPECT_EQ(std::count(s0.carried.begin(), s0.carried.end(), true), static_cast<long>(st.moved.size())) << what;
  }
  // Between steps both ends stay docked, so the arm cannot change its shape: the posture
  // that ends step k-1 is the one that starts step k (walked from either end, as the base
  // may switch). DESIGN §5 does not state this; the planners keep it and the viewer relies on it.
  for (std::size_t k = 1; k < r->steps(); ++k) {
    const Scene a = r->at(r->start_of(k) - 1e-9);
    const Scene b = r->before_step(k);
    double same = 0, reversed = 0;
    for (int i = 0; i < 5; ++i) {
      same = std::max(same, (*a.base * a.arm.points[i] - *b.base * b.arm.points[i]).norm());
      reversed = std::max(reversed, (*a.base * a.arm.points[i] - *b.base * b.arm.points[4 - i]).norm());
    }
    EXPECT_LT(std::min(same, reversed), 1e-3) << name << ": the arm jumps between steps " << k - 1 << " and " << k;
  }
  // After the plan: the final body, and time past the end clamps to it.
  const Scene end = r->at(r->duration() + 10.0);
  EXPECT_EQ(end.step, r->steps());
  expect_scene_is_body(end, r->body_before(r->steps()), name + " end");
  EXPECT_EQ(r->step_at(-1.0), 0u);
}

}  // namespace

TEST(Replay, Plate4ScenesAgreeWithThePlan) {
  const auto p = io::load_problem(std::string(CELLSAT_SOURCE_DIR) + "/data/examples/plate4/problem.yaml");
  ASSERT_TRUE(p) << p.error.message;
  for (const char* planner : {"direct", "paper"}) {
    PlanOptions o;
    o.planner = planner;
    const PlanResult res = plan(*p, o);
    ASSERT_TRUE(res) << planner << ": " << res.message;
    ASSERT_TRUE(verify(*p, *res.plan));
    check_replay(*p, *res.plan, planner);
  }
}

TEST(Replay, RandomPlansScenesAgreeWithThePlan) {
  const int cases = test_args::cases(4);
  std::mt19937_64 rng(test_args::seed(0x5ce4eull));
  int checked = 0;
  for (int c = 0; c < cases; ++c) {
    auto p = random_problems::random_problem(rng, 5 + static_cast<std::size_t>(c % 3), c % 2 == 0);
    if (!p || !random_problems::dock_arm(rng, *p)) continue;
    const PlanResult res = plan(*p);
    if (!res || !verify(*p, *res.plan)) continue;
    check_replay(*p, *res.plan, "case " + std::to_string(c));
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(Replay, StepsThatCannotBeFollowedAreRefused) {
  const auto p = io::load_problem(std::string(CELLSAT_SOURCE_DIR) + "/data/examples/plate4/problem.yaml");
  ASSERT_TRUE(p);
  const PlanResult res = plan(*p);
  ASSERT_TRUE(res);
  std::string why;
  Plan bad = *res.plan;
  bad.steps[0].base.cell = "nobody";
  EXPECT_FALSE(PlanReplay::make(p->initial, bad, ArmModel{}, &why));
  EXPECT_NE(why.find("nobody"), std::string::npos) << why;
  bad = *res.plan;
  bad.steps[0].joints = {};
  EXPECT_FALSE(PlanReplay::make(p->initial, bad, ArmModel{}, &why));
  EXPECT_NE(why.find("no joint rows"), std::string::npos) << why;
  // No steps: the initial body, and no arm posture to draw.
  Plan empty = *res.plan;
  empty.steps.clear();
  const auto r = PlanReplay::make(p->initial, empty, ArmModel{});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->duration(), 0.0);
  EXPECT_FALSE(r->at(0.0).base);
}
