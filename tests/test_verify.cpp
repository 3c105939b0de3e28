// The verifier (DESIGN §5): hand-made valid plans are accepted, and for every invariant a
// mutated copy of a valid plan is rejected with exactly that invariant and step.
#include <gtest/gtest.h>

#include <cmath>

#include "cellsat/verify.hpp"
#include "support/plan_builder.hpp"

namespace {

using namespace cellsat;
using plan_builder::make_body;
using plan_builder::make_cell;
using plan_builder::make_problem;
using plan_builder::PlanBuilder;

Site site(const char* cell, Dir face) { return Site{cell, face}; }

// c0, c1, c2 (basic) and the thruster t3 along +x at z = 0; t3's nozzle points -y, out of
// the way. `arm` says where the two ends are docked.
Configuration line_body(std::array<Site, 2> arm) {
  return make_body({make_cell("c0", "controller", {0, 0, 0}), make_cell("c1", "computation", {1, 0, 0}),
                    make_cell("c2", "power", {2, 0, 0}), make_cell("t3", "thruster", {3, 0, 0}, Rotation::from_z(Dir::ny))},
                   arm);
}

// Where the carry puts t3: on top of c0, turned half a turn about z (nozzle +y), its grip
// face (local +x, which the moving end holds at world +z before the move) still on top.
// (It used to land with its grip face turned to -x; with collisions checked that carry
// is impossible here: every transfer the test builder makes from it collides.)
const Vec3i kT3Lands{0, 0, 1};
const Rotation kT3Turned = *Rotation::from_axes(Dir::py, Dir::pz);

// A problem whose expected configuration is what `b` has built (ids kept), placed by
// `placement` (expected positions are written in the placement's frame).
Problem problem_for(const Configuration& initial, const PlanBuilder& b, PlacementMode mode = PlacementMode::free,
                    const Placement& placement = {}) {
  return make_problem(initial, plan_builder::expected_from(b.body(), placement), mode);
}

struct Case {
  Problem problem;
  Plan plan;
};

// One crawl: c1 +z stays, the end at c2 +z moves to t3 +z. Nothing moves: goal = initial.
Case crawl_case() {
  const Configuration initial = line_body({site("c1", Dir::pz), site("c2", Dir::pz)});
  PlanBuilder b(initial);
  b.crawl(site("c1", Dir::pz), site("t3", Dir::pz));
  Problem p = problem_for(initial, b);
  return {p, b.plan(p)};
}

// One carry: the end holds t3 by its +z face and puts it on c0, turned; the end rises 1.0
// before the transfer, so that t3 clears c2.
Case carry_case() {
  const Configuration initial = line_body({site("c1", Dir::pz), site("t3", Dir::pz)});
  PlanBuilder b(initial);
  b.lift(0.8).carry(site("c1", Dir::pz), {"t3"}, kT3Lands, kT3Turned).measured_clearance();
  Problem p = problem_for(initial, b);
  return {p, b.plan(p)};
}

// Crawl to t3, carry it onto c0, crawl back to c2: three steps (the carry and the last
// crawl rise beyond the approach first, to clear the body).
Case multi_case(PlacementMode mode = PlacementMode::free, const Placement& placement = {}) {
  const Configuration initial = line_body({site("c1", Dir::pz), site("c2", Dir::pz)});
  PlanBuilder b(initial);
  b.crawl(site("c1", Dir::pz), site("t3", Dir::pz)).measured_clearance();
  b.lift(0.8).carry(site("c1", Dir::pz), {"t3"}, kT3Lands, kT3Turned).measured_clearance();
  b.lift(0.3).crawl(site("c1", Dir::pz), site("c2", Dir::pz)).measured_clearance();
  Problem p = problem_for(initial, b, mode, placement);
  return {p, b.plan(p, placement)};
}

// A rigid pair c3-c4 at the end of a row of five, carried onto c0 turned half a turn, c4
// beside it at [-1, 0, 1]. (Standing up on c0, the pair's docked pose puts c3 through
// link 2, now that collisions are checked.)
Case group_case() {
  const Configuration initial =
      make_body({make_cell("c0", "controller", {0, 0, 0}), make_cell("c1", "computation", {1, 0, 0}),
                 make_cell("c2", "power", {2, 0, 0}), make_cell("c3", "navigation", {3, 0, 0}),
                 make_cell("c4", "controller", {4, 0, 0})},
                std::array<Site, 2>{site("c1", Dir::pz), site("c3", Dir::pz)});
  PlanBuilder b(initial);
  b.lift(0.8).carry(site("c1", Dir::pz), {"c3", "c4"}, {0, 0, 1}, *Rotation::from_axes(Dir::pz, Dir::nx));
  Problem p = problem_for(initial, b);
  return {p, b.plan(p)};
}

// Each case is built once (the test IK and the dense rows take a moment in Debug) and
// copied by the tests that mutate it.
const Case& crawl_ref() {
  static const Case c = crawl_case();
  return c;
}
const Case& carry_ref() {
  static const Case c = carry_case();
  return c;
}
const Case& multi_ref() {
  static const Case c = multi_case();
  return c;
}
const Case& group_ref() {
  static const Case c = group_case();
  return c;
}

::testing::AssertionResult accepted(const Case& c) {
  const VerifyReport r = verify(c.problem, c.plan);
  if (r) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << to_string(r.violation->invariant) << " at step " << r.violation->step
                                       << ": " << r.violation->message;
}

::testing::AssertionResult rejected(const Case& c, Invariant inv, std::ptrdiff_t step,
                                    const std::string& needle = {}) {
  const VerifyReport r = verify(c.problem, c.plan);
  if (r) return ::testing::AssertionFailure() << "accepted, expected " << to_string(inv) << " at step " << step;
  const Violation& v = *r.violation;
  if (v.invariant != inv || v.step != step || v.message.find(needle) == std::string::npos)
    return ::testing::AssertionFailure() << "got " << to_string(v.invariant) << " at step " << v.step << ": "
                                         << v.message << "; expected " << to_string(inv) << " at step " << step
                                         << (needle.empty() ? "" : " mentioning '" + needle + "'");
  return ::testing::AssertionSuccess() << to_string(v.invariant) << " at step " << v.step << ": " << v.message;
}

// ---- valid plans ---------------------------------------------------------------------

// A single crawl built by the test IK is accepted: the baseline for every crawl mutation.
TEST(Verify, AcceptsCrawl) {
  const Case c = crawl_ref();
  ASSERT_EQ(c.plan.steps.size(), 1u);
  EXPECT_GT(c.plan.steps[0].joints.q.size(), 10u);
  EXPECT_TRUE(accepted(c));
  EXPECT_EQ(verify(c.problem, c.plan).steps_checked, 1u);
}

// A carry to a new position and a new orientation is accepted, and the declared landing
// is the computed one: t3 ends on c0 with its nozzle up and its grip face toward -x.
TEST(Verify, AcceptsCarryToNewPositionAndOrientation) {
  const Case c = carry_ref();
  ASSERT_EQ(c.plan.steps.size(), 1u);
  const Step& st = c.plan.steps[0];
  EXPECT_EQ(st.op, StepOp::carry);
  EXPECT_EQ(st.to, site("t3", Dir::pz));
  ASSERT_EQ(st.moved.size(), 1u);
  EXPECT_EQ(st.moved[0].at, kT3Lands);
  EXPECT_EQ(st.moved[0].orientation, kT3Turned);
  EXPECT_NE(st.moved[0].orientation, c.problem.initial.cell(3).orientation);
  EXPECT_TRUE(accepted(c));
}

// Crawl, carry, crawl: the verifier tracks which sites are docked across steps.
TEST(Verify, AcceptsMultiStepPlan) {
  const Case c = multi_ref();
  ASSERT_EQ(c.plan.steps.size(), 3u);
  EXPECT_TRUE(accepted(c));
  EXPECT_EQ(verify(c.problem, c.plan).steps_checked, 3u);
  EXPECT_EQ(c.plan.stats.lower_bound_carries, 1u);
}

// Two cells carried rigidly: the far one (c4) lands where the rigid motion of the end
// puts it, beside c3.
TEST(Verify, AcceptsGroupCarry) {
  const Case c = group_ref();
  ASSERT_EQ(c.plan.steps.size(), 1u);
  EXPECT_EQ(c.plan.steps[0].op, StepOp::carry_group);
  ASSERT_EQ(c.plan.steps[0].moved.size(), 2u);
  EXPECT_EQ(c.plan.steps[0].moved[1].at, (Vec3i{-1, 0, 1}));
  EXPECT_TRUE(accepted(c));
}

// The goal is checked under the plan's placement: the expected shape is written in
// another frame (rotated and shifted), and the plan names the placement that maps it.
TEST(Verify, AcceptsGoalUnderNonIdentityFreePlacement) {
  const Placement placement{*Rotation::from_axes(Dir::py, Dir::nz), Vec3i{5, -2, 7}};
  const Case c = multi_case(PlacementMode::free, placement);
  ASSERT_NE(c.problem.expected.cell(0).at, c.problem.initial.cell(0).at);
  EXPECT_TRUE(accepted(c));
  // The same plan claiming the identity placement does not reach that goal.
  Case wrong = c;
  wrong.plan.placement = Placement{};
  EXPECT_TRUE(rejected(wrong, Invariant::goal, -1));
}

// Goals compare orientations up to the type's symmetry: a thruster turned about its
// nozzle axis is the same thruster; one whose nozzle points elsewhere is not.
TEST(Verify, GoalOrientationUpToSymmetry) {
  Case c = carry_ref();
  Configuration expected = c.problem.expected;
  Configuration same, other;
  for (Cell e : expected.cells()) {
    Cell f = e;
    if (e.id == "t3") e.orientation = *Rotation::from_axes(Dir::py, Dir::px);  // about the nozzle: equivalent
    if (f.id == "t3") f.orientation = Rotation::from_z(Dir::px);              // nozzle +x: not
    same.add(e);
    other.add(f);
  }
  c.problem.expected = same;
  EXPECT_TRUE(accepted(c));
  c.problem.expected = other;
  c.plan.stats.lower_bound_carries = lower_bound_carries(c.problem).carries;
  EXPECT_TRUE(rejected(c, Invariant::goal, -1, "orientation"));
}

// An expected cell without an id may be filled by any cell of its type; the shape alone
// must still be reached.
TEST(Verify, GoalWithoutIds) {
  Case c = multi_ref();
  c.problem.expected = plan_builder::expected_from(c.problem.expected, {}, false);
  c.plan.stats.lower_bound_carries = lower_bound_carries(c.problem).carries;
  EXPECT_TRUE(accepted(c));
  c.problem.expected = plan_builder::expected_from(c.problem.initial, {}, false);
  c.plan.stats.lower_bound_carries = lower_bound_carries(c.problem).carries;
  EXPECT_TRUE(rejected(c, Invariant::goal, -1, "empty"));
}

// A plan with no steps is valid exactly when the initial body already is the goal.
TEST(Verify, EmptyPlan) {
  Case c = crawl_ref();
  c.plan.steps.clear();
  c.plan.stats = recount_stats(c.plan, c.problem.initial.size());
  c.plan.stats.lower_bound_carries = 0;
  EXPECT_TRUE(accepted(c));
  Case m = multi_ref();
  m.plan.steps.clear();
  const std::size_t bound = m.plan.stats.lower_bound_carries;
  m.plan.stats = recount_stats(m.plan, m.problem.initial.size());
  m.plan.stats.lower_bound_carries = bound;
  EXPECT_TRUE(rejected(m, Invariant::goal, -1, "t3"));
}

// ---- plan header -----------------------------------------------------------------------

// The plan must start where the problem's arm is docked (in either order).
TEST(Verify, HeaderArmMustMatchInitialArm) {
  Case c = crawl_ref();
  std::swap(c.plan.arm[0], c.plan.arm[1]);
  EXPECT_TRUE(accepted(c));
  c.plan.arm[1] = site("c0", Dir::pz);
  EXPECT_TRUE(rejected(c, Invariant::plan_header, -1, "arm"));
}

// Under a fixed placement the expected shape stays where it is written.
TEST(Verify, HeaderFixedPlacementMustBeIdentity) {
  Case c = crawl_ref();
  c.problem.placement = PlacementMode::fixed;
  c.plan.stats.lower_bound_carries = lower_bound_carries(c.problem).carries;
  EXPECT_TRUE(accepted(c));
  c.plan.placement.translation = {0, 0, 1};
  EXPECT_TRUE(rejected(c, Invariant::plan_header, -1, "fixed"));
  c.plan.placement = Placement{Rotation::from_z(Dir::px), {}};
  EXPECT_TRUE(rejected(c, Invariant::plan_header, -1, "fixed"));
}

// A crawl moves nothing; a carry moves exactly the cell it holds; a group carry two or
// more including it; no cell twice; only cells that exist.
TEST(Verify, HeaderStepShapes) {
  {
    Case c = multi_ref();
    c.plan.steps[2].moved.push_back(MovedCell{"c0", {0, 0, 0}, {}});
    EXPECT_TRUE(rejected(c, Invariant::plan_header, 2, "crawl"));
  }
  {
    Case c = multi_ref();
    c.plan.steps[1].moved.push_back(MovedCell{"c2", {2, 0, 0}, {}});
    EXPECT_TRUE(rejected(c, Invariant::plan_header, 1, "exactly one"));
  }
  {
    Case c = multi_ref();
    c.plan.steps[1].moved[0].cell = "c2";
    EXPECT_TRUE(rejected(c, Invariant::plan_header, 1, "'c2'"));
  }
  {
    Case c = group_ref();
    c.plan.steps[0].moved.pop_back();
    EXPECT_TRUE(rejected(c, Invariant::plan_header, 0, "two or more"));
  }
  {
    Case c = group_ref();
    c.plan.steps[0].moved[0].cell = "c2";
    EXPECT_TRUE(rejected(c, Invariant::plan_header, 0, "'c3'"));
  }
  {
    Case c = group_ref();
    c.plan.steps[0].moved[1].cell = "c3";
    EXPECT_TRUE(rejected(c, Invariant::plan_header, 0, "twice"));
  }
  {
    Case c = group_ref();
    c.plan.steps[0].moved[1].cell = "ghost";
    EXPECT_TRUE(rejected(c, Invariant::plan_header, 0, "'ghost'"));
  }
}

// ---- invariant 1 -----------------------------------------------------------------------

// The base must be one of the two docked sites.
TEST(Verify, Inv1BaseNotDocked) {
  Case c = multi_ref();
  c.plan.steps[2].base = site("c0", Dir::pz);
  EXPECT_TRUE(rejected(c, Invariant::docked_sites, 2, "'c0' +z is not a docked site"));
}

// The base must stay: it cannot be on the carried cell.
TEST(Verify, Inv1BaseOnMovedCell) {
  Case c = carry_ref();
  c.plan.steps[0].base = c.plan.steps[0].from;  // t3 +z: docked, but t3 is the payload
  EXPECT_TRUE(rejected(c, Invariant::docked_sites, 0, "moved cell"));
}

// from must be the other docked site (where the moving end really is).
TEST(Verify, Inv1FromNotTheOtherDockedSite) {
  Case c = multi_ref();
  c.plan.steps[0].from = site("c0", Dir::pz);
  EXPECT_TRUE(rejected(c, Invariant::docked_sites, 0, "other docked site"));
  // Later steps start where the earlier ones ended: step 2 leaves t3 +z, not t3 -x.
  Case d = multi_ref();
  d.plan.steps[2].from = site("t3", Dir::nx);
  EXPECT_TRUE(rejected(d, Invariant::docked_sites, 2, "'t3' +z"));
}

// ---- invariant 2 -----------------------------------------------------------------------

// A target site must face an empty position: c1 +x faces c2.
TEST(Verify, Inv2TargetFacesACell) {
  Case c = crawl_ref();
  c.plan.steps[0].to = site("c1", Dir::px);
  EXPECT_TRUE(rejected(c, Invariant::sites_clear, 0, "faces cell 'c2'"));
}

// A target site must be an interface: t3 -y is its nozzle.
TEST(Verify, Inv2TargetOnFunctionalFace) {
  Case c = crawl_ref();
  c.plan.steps[0].to = site("t3", Dir::ny);
  EXPECT_TRUE(rejected(c, Invariant::sites_clear, 0, "functional face"));
}

// No cell may be placed where the base end sits (in front of c1 +z).
TEST(Verify, Inv2MovedCellOnTheBaseEnd) {
  Case c = carry_ref();
  c.plan.steps[0].moved[0].at = {1, 0, 1};
  EXPECT_TRUE(rejected(c, Invariant::sites_clear, 0, "base end"));
}

// The moving end cannot dock facing the base end's position: after the carry, t3 +x
// faces [1, 0, 1], in front of c1 +z.
TEST(Verify, Inv2TargetFacesTheBaseEnd) {
  Case c = multi_ref();
  c.plan.steps[2].to = site("t3", Dir::px);
  EXPECT_TRUE(rejected(c, Invariant::sites_clear, 2, "base end"));
}

// In a carry the moving end stays on the payload: `to` must be on the carried cell.
TEST(Verify, Inv2CarryTargetOnAnotherCell) {
  Case c = carry_ref();
  c.plan.steps[0].to = site("c0", Dir::nx);
  EXPECT_TRUE(rejected(c, Invariant::sites_clear, 0, "carried cell"));
}

// ---- invariant 3 -----------------------------------------------------------------------

// After the step the body must be connected: t3 declared floating at [0, 0, 5].
TEST(Verify, Inv3BodyDisconnectedAfter) {
  Case c = carry_ref();
  c.plan.steps[0].moved[0].at = {0, 0, 5};
  EXPECT_TRUE(rejected(c, Invariant::body_intact, 0, "not connected"));
}

// No two cells in one position: t3 declared onto c0.
TEST(Verify, Inv3CellsOverlap) {
  Case c = carry_ref();
  c.plan.steps[0].moved[0].at = {0, 0, 0};
  EXPECT_TRUE(rejected(c, Invariant::body_intact, 0, "both be at"));
}

// The cells that stay must hold together without the moved one: carrying c2 out of the
// row c0-c1-c2-t3 cuts t3 off (a planner that forgot articulation points).
TEST(Verify, Inv3StayingCellsFallApart) {
  const Configuration initial = line_body({site("c0", Dir::pz), site("c2", Dir::pz)});
  PlanBuilder b(initial);
  b.carry(site("c0", Dir::pz), {"c2"}, {1, 0, 1}, Rotation{});
  const Problem p = problem_for(initial, b);
  const Case c{p, b.plan(p)};
  EXPECT_TRUE(rejected(c, Invariant::body_intact, 0, "'t3'"));
}

// Functional faces stay clear: t3 put on c0 with its nozzle pointing down into c0.
TEST(Verify, Inv3FunctionalFaceBlocked) {
  const Configuration initial = line_body({site("c1", Dir::pz), site("t3", Dir::pz)});
  PlanBuilder b(initial);
  b.carry(site("c1", Dir::pz), {"t3"}, kT3Lands, *Rotation::from_axes(Dir::nz, Dir::nx));
  const Problem p = problem_for(initial, b);
  const Case c{p, b.plan(p)};
  EXPECT_TRUE(rejected(c, Invariant::body_intact, 0, "functional face"));
}

// ---- invariant 4 -----------------------------------------------------------------------

// Every row within the joint limits; the message names row, joint, value and range.
TEST(Verify, Inv4JointLimit) {
  Case c = multi_ref();
  c.plan.steps[1].joints.q[17][2] = 2.71;
  EXPECT_TRUE(rejected(c, Invariant::motion, 1, "row 17: joint 3 is 2.71 rad, outside [-2.618, 2.618]"));
}

// The first row must dock at `from`.
TEST(Verify, Inv4FirstRowNotDocked) {
  Case c = multi_ref();
  c.plan.steps[0].joints.q[0][1] += 0.01;
  EXPECT_TRUE(rejected(c, Invariant::motion, 0, "row 0: the moving end is not docked at from"));
}

// The last row must dock at `to`.
TEST(Verify, Inv4LastRowNotDocked) {
  Case c = crawl_ref();
  c.plan.steps[0].joints.q.back()[4] += 0.3;
  EXPECT_TRUE(rejected(c, Invariant::motion, 0, "(the last): the moving end is not docked at to"));
}

// The verifier computes where a carried cell lands; a plan declaring another
// orientation (here one the type's symmetry would forgive in a goal) is rejected.
TEST(Verify, Inv4MovedCellDeclaredElsewhere) {
  Case c = carry_ref();
  c.plan.steps[0].moved[0].orientation = *Rotation::from_axes(Dir::py, Dir::px);
  EXPECT_TRUE(rejected(c, Invariant::motion, 0, "really lands at [0, 0, 1]"));
  // In a group, the cell the end does not hold is followed too: c4 lands beside c3.
  Case g = group_ref();
  g.plan.steps[0].moved[1].at = {0, 1, 1};
  EXPECT_TRUE(rejected(g, Invariant::motion, 0, "'c4' really lands at [-1, 0, 1]"));
}

// Average joint speed between rows at most max_speed: the same rows in half the time.
TEST(Verify, Inv4Speed) {
  Case c = multi_ref();
  for (double& t : c.plan.steps[1].joints.t) t *= 0.5;
  EXPECT_TRUE(rejected(c, Invariant::motion, 1, "rad/s"));
}

// Rows dense enough to interpolate: only the first and last row kept (with the same
// times, so the average speed is still within the limit).
TEST(Verify, Inv4Density) {
  Case c = multi_ref();
  JointTrajectory& tr = c.plan.steps[2].joints;
  tr.t = {0.0, tr.t.back()};
  tr.q = {tr.q.front(), tr.q.back()};
  EXPECT_TRUE(rejected(c, Invariant::motion, 2, "allowed between rows"));
  // Carried cells count too: the group carry's rows made dense for the arm's links
  // alone (the far cell c4 swings wider than any link) are rejected for c4.
  Case g = group_ref();
  JointTrajectory& gt = g.plan.steps[0].joints;
  std::vector<Joints> way;
  for (std::size_t r = 0; r < gt.q.size(); r += 16) way.push_back(gt.q[r]);
  way.push_back(gt.q.back());
  gt = plan_builder::make_trajectory(ArmModel{}, way, {});
  EXPECT_TRUE(rejected(g, Invariant::motion, 0, "a corner of carried cell 'c4'"));
}

// Collisions: the same carry without the extra rise swings t3 into c2 right after the
// separate phase; the verifier names the rows and what touched what.
TEST(Verify, Inv4Collision) {
  const Configuration initial = line_body({site("c1", Dir::pz), site("t3", Dir::pz)});
  PlanBuilder b(initial);
  b.carry(site("c1", Dir::pz), {"t3"}, kT3Lands, kT3Turned);
  const Problem p = problem_for(initial, b);
  const Case c{p, b.plan(p)};
  EXPECT_TRUE(rejected(c, Invariant::motion, 0, "collision between rows"));
  EXPECT_TRUE(rejected(c, Invariant::motion, 0, "carried cell 't3' meets cell 'c2'"));
}

// A stated clearance must be the motion's (within 1e-6 + 1e-3 relative); absent, it is
// not compared.
TEST(Verify, Inv4StatedClearance) {
  Case c = carry_ref();
  ASSERT_TRUE(c.plan.steps[0].clearance.has_value());
  EXPECT_GT(*c.plan.steps[0].clearance, 0.0);
  const double real = *c.plan.steps[0].clearance;
  c.plan.steps[0].clearance = real * (1 + 5e-4);
  c.plan.stats = recount_stats(c.plan, c.problem.initial.size());
  c.plan.stats.lower_bound_carries = lower_bound_carries(c.problem).carries;
  EXPECT_TRUE(accepted(c));
  c.plan.steps[0].clearance = real + 0.05;
  c.plan.stats.min_clearance = real + 0.05;
  EXPECT_TRUE(rejected(c, Invariant::motion, 0, "states a clearance of"));
  c.plan.steps[0].clearance.reset();
  c.plan.stats.min_clearance = 0;
  EXPECT_TRUE(accepted(c));
}

// Times start at 0 and increase strictly; t and q have the same length, 2 rows at least.
TEST(Verify, Inv4Times) {
  {
    Case c = multi_ref();
    std::swap(c.plan.steps[0].joints.t[3], c.plan.steps[0].joints.t[4]);
    EXPECT_TRUE(rejected(c, Invariant::motion, 0, "row 4"));
  }
  {
    Case c = multi_ref();
    for (double& t : c.plan.steps[0].joints.t) t += 1.0;
    EXPECT_TRUE(rejected(c, Invariant::motion, 0, "row 0: t must be 0"));
  }
  {
    Case c = multi_ref();
    c.plan.steps[1].joints.t.pop_back();
    EXPECT_TRUE(rejected(c, Invariant::motion, 1, "rows"));
  }
  {
    Case c = multi_ref();
    c.plan.steps[1].joints.t.clear();
    c.plan.steps[1].joints.q.clear();
    EXPECT_TRUE(rejected(c, Invariant::motion, 1, "at least 2 rows"));
  }
  {
    Case c = multi_ref();
    c.plan.steps[1].joints.q[5][0] = std::nan("");
    EXPECT_TRUE(rejected(c, Invariant::motion, 1, "row 5: joint 1 is not finite"));
  }
}

// ---- invariant 5 -----------------------------------------------------------------------

// The final body must be the expected one under the plan's placement: shifted by one, the
// same body misses it.
TEST(Verify, Inv5GoalNotReached) {
  Case c = multi_ref();
  c.plan.placement.translation = {1, 0, 0};
  EXPECT_TRUE(rejected(c, Invariant::goal, -1, "expected"));
}

// ---- stats -------------------------------------------------------------------------------

// Stats agree with the steps; the lower bound with the problem; times are not compared.
TEST(Verify, StatsMustAgree) {
  auto with = [](auto mutate) {
    Case c = multi_ref();
    mutate(c.plan.stats);
    return c;
  };
  EXPECT_TRUE(rejected(with([](PlanStats& s) { s.carries += 1; }), Invariant::stats, -1, "carries"));
  EXPECT_TRUE(rejected(with([](PlanStats& s) { s.crawls = 0; }), Invariant::stats, -1, "crawls"));
  EXPECT_TRUE(rejected(with([](PlanStats& s) { s.motions = 2; }), Invariant::stats, -1, "motions"));
  EXPECT_TRUE(rejected(with([](PlanStats& s) { s.group_carries = 1; }), Invariant::stats, -1, "group_carries"));
  EXPECT_TRUE(rejected(with([](PlanStats& s) { s.cells = 5; }), Invariant::stats, -1, "cells"));
  EXPECT_TRUE(rejected(with([](PlanStats& s) { s.cells_moved = 2; }), Invariant::stats, -1, "cells_moved"));
  EXPECT_TRUE(rejected(with([](PlanStats& s) { s.duration_s *= 1.001; }), Invariant::stats, -1, "duration_s"));
  EXPECT_TRUE(rejected(with([](PlanStats& s) { s.min_clearance = 0.3; }), Invariant::stats, -1, "min_clearance"));
  EXPECT_TRUE(rejected(with([](PlanStats& s) { s.lower_bound_carries = 0; }), Invariant::stats, -1,
                       "lower_bound_carries"));
  EXPECT_TRUE(accepted(with([](PlanStats& s) { s.time_ms = {1, 2, 3, 6}; })));
  EXPECT_TRUE(accepted(with([](PlanStats& s) { s.duration_s *= 1 + 1e-12; })));
  // Without any step clearance, min_clearance is not compared.
  Case c = crawl_ref();
  c.plan.stats.min_clearance = 42;
  EXPECT_TRUE(accepted(c));
}

// ---- robustness --------------------------------------------------------------------------

// verify never throws: a problem without an arm is reported, not a crash.
TEST(Verify, NeverThrows) {
  Case c = crawl_ref();
  c.problem.initial.arm.reset();
  VerifyReport r;
  EXPECT_NO_THROW(r = verify(c.problem, c.plan));
  ASSERT_FALSE(r.valid());
  EXPECT_EQ(r.violation->invariant, Invariant::plan_header);
  EXPECT_EQ(to_string(Invariant::body_intact), "invariant 3 (body intact)");
  EXPECT_EQ(to_string(Invariant::plan_header), "plan header");
  EXPECT_EQ(to_string(Invariant::stats), "stats");
}

}  // namespace
