// cellsat_plan as a user runs it: exit status 0 ok, 1 invalid plan, 2 bad input; errors
// as FILE:LINE:COL on stderr; summaries on stdout. Runs the real executable.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "cellsat/io.hpp"
#include "support/plan_builder.hpp"
#include "support/run.hpp"

namespace fs = std::filesystem;
using namespace cellsat;

namespace {

using test_run::Outcome;
using test_run::slurp;

// Runs cellsat_plan with `args` (already shell-quoted where needed).
Outcome invoke(const std::string& args) {
  const fs::path dir = fs::temp_directory_path() / ("cellsat_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Outcome r = test_run::run_tool("cellsat_plan", args, dir);
  fs::remove_all(dir);
  return r;
}

std::string example(const char* name) {
  return std::string(CELLSAT_SOURCE_DIR) + "/data/examples/" + name + "/problem.yaml";
}

// A scratch directory per test, removed afterwards.
class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cellsat_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

std::string cell_yaml(const Configuration& c, CellIndex i) {
  const Cell& cell = c.cell(i);
  std::string s = "  - {";
  if (!cell.id.empty()) s += "id: " + cell.id + ", ";
  s += "type: " + c.type_of(i).name + ", at: " + to_string(cell.at) + ", orientation: " + to_string(cell.orientation) + "}\n";
  return s;
}

std::string config_yaml(const Configuration& c) {
  std::string s = "format: cellsat-config\nversion: 1\ncells:\n";
  for (CellIndex i = 0; i < c.size(); ++i) s += cell_yaml(c, i);
  if (c.arm) s += "arm: [{cell: " + (*c.arm)[0].cell + ", face: " + std::string(to_string((*c.arm)[0].face)) +
                  "}, {cell: " + (*c.arm)[1].cell + ", face: " + std::string(to_string((*c.arm)[1].face)) + "}]\n";
  return s;
}

}  // namespace

// Every example in data/examples/ is valid, and check prints its lower bound.
TEST_F(Cli, CheckExamples) {
  for (const char* name : {"plate4", "sat16", "sat28", "sat128"}) {
    const Outcome r = invoke(example(name));
    EXPECT_EQ(r.status, 2) << "no subcommand is a usage error";
    const Outcome c = invoke("check " + example(name));
    EXPECT_EQ(c.status, 0) << name << ": " << c.err;
    EXPECT_NE(c.out.find("lower_bound_carries: "), std::string::npos) << c.out;
    EXPECT_NE(c.out.find("placement rotation"), std::string::npos) << c.out;
    EXPECT_TRUE(c.err.empty()) << c.err;
  }
}

// check summarises catalogs and configurations too.
TEST_F(Cli, CheckCatalogAndConfiguration) {
  Outcome r = invoke("check " + std::string(CELLSAT_SOURCE_DIR) + "/data/catalog/default.yaml");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("solar_panel: specialized, functional faces +x -x, symmetry group of 8"), std::string::npos)
      << r.out;
  r = invoke("check " + std::string(CELLSAT_SOURCE_DIR) + "/data/examples/sat16/initial.yaml");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("16 cells"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bounding box [0, 0, 0] .. [3, 3, 0] (4 x 4 x 1)"), std::string::npos) << r.out;
}

// Bad input exits 2 with one FILE:LINE:COL line on stderr and nothing on stdout.
TEST_F(Cli, BadInputExitsTwoWithPosition) {
  const fs::path f = write("bad.yaml",
                           "format: cellsat-config\nversion: 1\ncells:\n"
                           "  - {id: a, type: controller, at: [0, 0, 0]}\n"
                           "  - {id: b, type: controler, at: [1, 0, 0]}\n");
  const Outcome r = invoke("check " + f.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_TRUE(std::regex_search(r.err, std::regex("^" + f.string() + ":5:[0-9]+: .*controler.*controller")))
      << r.err;
}

TEST_F(Cli, MissingFileAndUsageErrorsExitTwo) {
  Outcome r = invoke("check " + (dir_ / "nope.yaml").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("nope.yaml"), std::string::npos) << r.err;
  EXPECT_EQ(invoke("").status, 2);
  EXPECT_EQ(invoke("frobnicate").status, 2);
  EXPECT_EQ(invoke("check").status, 2);
  EXPECT_EQ(invoke("verify only-one-arg").status, 2);
  r = invoke("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("verify"), std::string::npos);
}

// verify: a valid plan exits 0; a mutated one exits 1 naming invariant and step; a plan
// that is not a plan file exits 2.
TEST_F(Cli, VerifyValidInvalidAndMalformed) {
  using plan_builder::make_body;
  using plan_builder::make_cell;
  const Configuration initial =
      make_body({make_cell("c0", "controller", {0, 0, 0}), make_cell("c1", "computation", {1, 0, 0}),
                 make_cell("c2", "power", {2, 0, 0}), make_cell("t3", "thruster", {3, 0, 0}, Rotation::from_z(Dir::ny))},
                std::array<Site, 2>{Site{"c1", Dir::pz}, Site{"t3", Dir::pz}});
  plan_builder::PlanBuilder b(initial);
  // The end rises 1.0 before the transfer (t3 clears c2) and t3 lands with its grip face
  // on top: the verifier checks collisions.
  b.lift(0.8).carry(Site{"c1", Dir::pz}, {"t3"}, {0, 0, 1}, *Rotation::from_axes(Dir::py, Dir::pz));
  write("initial.yaml", config_yaml(initial));
  Configuration expected = plan_builder::expected_from(b.body(), Placement{}, false);
  write("expected.yaml", config_yaml(expected));
  const fs::path problem_path = write("problem.yaml",
                                      "format: cellsat-problem\nversion: 1\ninitial: initial.yaml\n"
                                      "expected: expected.yaml\nplacement: fixed\n");
  const auto problem = io::load_problem(problem_path.string());
  ASSERT_TRUE(problem) << problem.error.to_string();
  Plan plan = b.plan(*problem);
  ASSERT_FALSE(io::write_plan((dir_ / "plan.json").string(), plan));
  Outcome r = invoke("verify " + problem_path.string() + " " + (dir_ / "plan.json").string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("valid plan"), std::string::npos) << r.out;

  plan.steps[0].joints.q.back()[1] += 0.3;  // the last row no longer docks
  ASSERT_FALSE(io::write_plan((dir_ / "bad_plan.json").string(), plan));
  r = invoke("verify " + problem_path.string() + " " + (dir_ / "bad_plan.json").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.err.find("step 0: invariant 4"), std::string::npos) << r.err;

  const fs::path junk = write("junk.json", "{\"format\": \"cellsat-plan\", \"version\": 1,\n \"steps\": 3}\n");
  r = invoke("verify " + problem_path.string() + " " + junk.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(std::regex_search(r.err, std::regex("junk.json:[0-9]+:[0-9]+: "))) << r.err;
}

// plan: the smallest example is planned, verified and written; the file verifies again.
// When no plan is found within the limits, the exit status is 1, the reason is on stderr
// and no file (not even a partial one) is left behind. Bad input and an unknown planner
// exit 2.
TEST_F(Cli, PlanWritesAVerifiedPlanOrNothing) {
  const fs::path out = dir_ / "plate4.json";
  Outcome r = invoke("plan " + example("plate4") + " -o " + out.string() + " --seed 3");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("verified"), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(out));
  r = invoke("verify " + example("plate4") + " " + out.string());
  EXPECT_EQ(r.status, 0) << r.err;
  const auto plan = io::load_plan(out.string());
  ASSERT_TRUE(plan) << plan.error.to_string();
  EXPECT_EQ(plan->seed, 3u);
  EXPECT_EQ(plan->planner, "direct");  // the default

  const fs::path none = dir_ / "none.json";
  r = invoke("plan " + example("sat16") + " -o " + none.string() + " --time-limit 0.000001");
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("time limit"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(none));
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path(), out) << "left behind: " << e.path();

  r = invoke("plan " + example("plate4") + " -o " + none.string() + " --planner magic");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("magic"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(none));
  r = invoke("plan " + (dir_ / "missing.yaml").string() + " -o " + none.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(fs::exists(none));
}
