// cellsat_bench as CI runs it, on a tiny suite (plate4, which plans in well under a second
// with both planners): one JSON record per case and planner with the fields of DESIGN §5,
// the task-layer sub-record and the machine; the baseline's verdicts (same, improved,
// regressed: exit 1) and --update-baseline; bad arguments and suites exit 2. And every file
// of data/bench/ loads and validates, so the suite CI runs is sound. No 128-cell case is
// planned end to end here: that is the benchmark's job, not the tests'.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cellsat/io.hpp"
#include "cellsat/problem.hpp"
#include "cellsat/task.hpp"
#include "support/run.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kSource = CELLSAT_SOURCE_DIR;
const fs::path kBench = kSource / "data" / "bench";

using test_run::Outcome;
using test_run::slurp;
using test_run::quote;

class Bench : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cellsat_bench_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "suite");
    fs::copy_file(kSource / "data/examples/plate4/problem.yaml", dir_ / "suite/plate4.yaml");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `cellsat_bench ARGS` from the scratch directory.
  Outcome bench(const std::string& args) { return test_run::run_tool("cellsat_bench", args, dir_, dir_); }

  json read_json(const std::string& name) { return json::parse(slurp(dir_ / name)); }

  fs::path dir_;
};

TEST_F(Bench, OneRecordPerCaseAndPlanner) {
  const Outcome r = bench(
      "--suite suite --json out.json --no-baseline --repeats 2 --repeat-below 100000 --time-limit 120");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const json j = read_json("out.json");
  EXPECT_EQ(j["format"], "cellsat-bench");
  EXPECT_TRUE(j["date"].is_string());
  EXPECT_GE(j["machine"]["hardware_threads"].get<int>(), 0);
  EXPECT_TRUE(j["machine"]["cpu"].is_string());
  ASSERT_EQ(j["records"].size(), 2u);
  std::map<std::string, json> by_planner;
  for (const json& rec : j["records"]) by_planner[rec["planner"].get<std::string>()] = rec;
  ASSERT_EQ(by_planner.count("paper"), 1u);
  ASSERT_EQ(by_planner.count("direct"), 1u);
  for (const auto& [planner, rec] : by_planner) {
    SCOPED_TRACE(planner);
    EXPECT_EQ(rec["case"], "plate4");
    EXPECT_EQ(rec["cells"], 4);
    EXPECT_EQ(rec["status"], "ok") << rec["message"];
    for (const char* k : {"motions", "carries", "crawls", "group_carries", "cells_moved", "lower_bound_carries"})
      EXPECT_TRUE(rec[k].is_number_unsigned()) << k;
    EXPECT_TRUE(rec["min_clearance"].is_number());
    EXPECT_TRUE(rec["duration_s"].is_number());
    EXPECT_TRUE(rec["time_ms"]["total"].is_number());
    EXPECT_EQ(rec["lower_bound_carries"], 2);
    EXPECT_GE(rec["carries"].get<int>(), 2);
    EXPECT_EQ(rec["motions"].get<int>(), rec["carries"].get<int>() + rec["crawls"].get<int>() +
                                             rec["group_carries"].get<int>());
    EXPECT_GE(rec["median_ms"].get<double>(), 0.0);
    EXPECT_EQ(rec["runs"], 2);  // ok and within --repeat-below: repeated (a loaded sanitizer run took >10 s)
    EXPECT_EQ(rec["tasks"]["status"], "ok");
    EXPECT_GE(rec["tasks"]["carries"].get<int>(), 1);
    EXPECT_TRUE(rec["tasks"]["tasks"].is_number_unsigned());
    EXPECT_TRUE(rec["tasks"]["group_carries"].is_number_unsigned());
    EXPECT_GE(rec["tasks"]["median_ms"].get<double>(), 0.0);
  }
  // The table names both runs.
  EXPECT_NE(r.out.find("plate4"), std::string::npos);
  EXPECT_NE(r.out.find("direct"), std::string::npos);
  EXPECT_NE(r.out.find("t_carries"), std::string::npos);
}

TEST_F(Bench, TaskOnlyPlansNoArm) {
  const Outcome r = bench("--suite suite --json out.json --no-baseline --task-only --planner paper");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const json j = read_json("out.json");
  ASSERT_EQ(j["records"].size(), 1u);
  EXPECT_EQ(j["records"][0]["status"], "not run");
  EXPECT_TRUE(j["records"][0]["motions"].is_null());
  EXPECT_EQ(j["records"][0]["tasks"]["status"], "ok");
}

// --held-landings plans the direct task layer with hold_on_landing and choose_targets: on
// random_basic_a the options take 103 tasks against the default's 99, so the record must
// be the library's own plan with the options, not the default's.
TEST_F(Bench, HeldLandingsPlanWithTheDirectPlannersOptions) {
  fs::copy_file(kBench / "random_basic_a.yaml", dir_ / "suite/random_basic_a.yaml");
  const auto problem = cellsat::io::load_problem((kBench / "random_basic_a.yaml").string());
  ASSERT_TRUE(problem) << problem.error.to_string();
  cellsat::DirectPlannerOptions held;
  held.hold_on_landing = held.choose_targets = true;
  const cellsat::TaskResult with = cellsat::plan_tasks_direct(*problem, held), without = cellsat::plan_tasks_direct(*problem);
  ASSERT_TRUE(with && without);
  ASSERT_NE(with.plan->tasks.size(), without.plan->tasks.size());  // else this test shows nothing
  for (const bool options : {false, true}) {
    const Outcome r = bench(std::string("--suite suite --json out.json --no-baseline --task-only --planner direct") +
                            (options ? " --held-landings" : ""));
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    const json j = read_json("out.json");
    int seen = 0;
    for (const json& rec : j["records"]) {
      if (rec["case"] != "random_basic_a") continue;
      ++seen;
      EXPECT_EQ(rec["tasks"]["tasks"].get<std::size_t>(), (options ? with : without).plan->tasks.size()) << options;
    }
    EXPECT_EQ(seen, 1) << r.out;
  }
  EXPECT_EQ(bench("--suite suite --held-landings --update-baseline").status, 2);
}

TEST_F(Bench, BaselineVerdicts) {
  // No baseline yet: --update-baseline writes one.
  Outcome r = bench("--suite suite --update-baseline --repeats 1 --time-limit 120");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const fs::path base = dir_ / "suite/baseline.json";
  ASSERT_TRUE(fs::exists(base));
  json b = json::parse(slurp(base));
  EXPECT_EQ(b["format"], "cellsat-bench-baseline");
  ASSERT_EQ(b["records"].size(), 2u);

  r = bench("--suite suite --json out.json --repeats 1 --time-limit 120");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  json out = read_json("out.json");  // a named value: a range-for over a temporary's member dangles
  for (const json& rec : out["records"]) EXPECT_EQ(rec["baseline"]["verdict"], "same");

  // A baseline with fewer carries than the planner now needs: a regression, exit 1.
  json worse = b;
  for (json& rec : worse["records"])
    if (rec["planner"] == "paper") rec["carries"] = rec["carries"].get<int>() - 1;
  std::ofstream(dir_ / "worse.json") << worse.dump();
  r = bench("--suite suite --baseline worse.json --json out.json --repeats 1 --time-limit 120");
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("regressed"), std::string::npos) << r.out;
  out = read_json("out.json");
  for (const json& rec : out["records"])
    EXPECT_EQ(rec["baseline"]["verdict"], rec["planner"] == "paper" ? "regressed" : "same");

  // One with more task-layer carries: an improvement, reported, exit 0.
  json better = b;
  for (json& rec : better["records"]) rec["tasks"]["carries"] = rec["tasks"]["carries"].get<int>() + 1;
  std::ofstream(dir_ / "better.json") << better.dump();
  r = bench("--suite suite --baseline better.json --json out.json --task-only");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  out = read_json("out.json");
  for (const json& rec : out["records"]) EXPECT_EQ(rec["baseline"]["verdict"], "improved");
}

// --case-time-limit: one case (of one planner) gets its own end-to-end limit, so CI can give
// a case that needs a little longer (sat28 paper, about 32 s) the time to be compared with
// the baseline without raising every other run's limit. Here plate4's paper runs get a
// limit far too short to plan, the direct ones keep --time-limit: the property is that only
// the named runs change, and each record says which limit it had.
TEST_F(Bench, CaseTimeLimitAppliesToTheNamedRunsOnly) {
  const Outcome r = bench(
      "--suite suite --json out.json --no-baseline --repeats 1 --time-limit 120 --case-time-limit plate4/paper=1e-9");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  const json j = read_json("out.json");
  EXPECT_EQ(j["options"]["case_time_limits"]["plate4/paper"], 1e-9);
  ASSERT_EQ(j["records"].size(), 2u);
  for (const json& rec : j["records"]) {
    SCOPED_TRACE(rec["planner"].get<std::string>());
    if (rec["planner"] == "paper") {
      EXPECT_EQ(rec["time_limit_s"], 1e-9);
      EXPECT_EQ(rec["status"], "time limit") << rec["message"];
      EXPECT_TRUE(rec["motions"].is_null());
    } else {
      EXPECT_EQ(rec["time_limit_s"], 120);
      EXPECT_EQ(rec["status"], "ok") << rec["message"];
    }
  }
  // Without a planner the limit is the case's for every planner.
  const Outcome all = bench("--suite suite --json out.json --no-baseline --repeats 1 --case-time-limit plate4=1e-9");
  ASSERT_EQ(all.status, 0) << all.out << all.err;
  const json both = read_json("out.json");  // a named value: a range-for over a temporary's member dangles
  for (const json& rec : both["records"]) EXPECT_EQ(rec["status"], "time limit") << rec["planner"];
}

TEST_F(Bench, BadArgumentsExit2) {
  EXPECT_EQ(bench("--no-such-option").status, 2);
  EXPECT_EQ(bench("--suite nowhere --no-baseline").status, 2);
  EXPECT_EQ(bench("--suite suite --no-baseline --planner nope").status, 2);
  EXPECT_EQ(bench("--suite suite --no-baseline --cases '('").status, 2);
  EXPECT_EQ(bench("--suite suite --no-baseline --cases '^nothing$'").status, 2);
  EXPECT_EQ(bench("--suite suite --no-baseline --repeats 0").status, 2);
  EXPECT_EQ(bench("--suite suite --no-baseline --update-baseline").status, 2);
  // A case limit that is malformed, or names no case of the suite (a typo would do nothing).
  for (const char* bad : {"plate4", "plate4=", "=5", "plate4=abc", "plate4=-1", "nope=5", "plate4/nope=5"}) {
    const Outcome o = bench(std::string("--suite suite --no-baseline --task-only --case-time-limit ") + quote(bad));
    EXPECT_EQ(o.status, 2) << bad << ": " << o.err;
    EXPECT_NE(o.err.find("--case-time-limit"), std::string::npos) << o.err;
  }
  // No baseline in the suite and none asked for.
  Outcome r = bench("--suite suite --task-only");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("baseline"), std::string::npos) << r.err;
  // A broken problem in the suite: its FILE:LINE:COL, and nothing runs.
  std::ofstream(dir_ / "suite/broken.yaml") << "format: cellsat-problem\nversion: 1\nname: broken\ninitial: nope.yaml\n";
  r = bench("--suite suite --no-baseline --task-only");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("broken.yaml:"), std::string::npos) << r.err;
}

// Every problem of data/bench/ loads and validates (configurations, pairing, arm sites),
// and the suite has the sizes the benchmark promises.
TEST(BenchSuite, EveryProblemLoadsAndValidates) {
  std::map<std::size_t, int> by_cells;
  int problems = 0;
  for (const auto& e : fs::recursive_directory_iterator(kBench)) {
    if (e.path().extension() != ".yaml") continue;
    auto kind = cellsat::io::detect_kind(e.path().string());
    ASSERT_TRUE(kind) << kind.error.to_string();
    if (*kind != cellsat::io::FileKind::problem) continue;
    auto p = cellsat::io::load_problem(e.path().string());
    ASSERT_TRUE(p) << p.error.to_string();
    EXPECT_FALSE(cellsat::validate(*p)) << e.path();
    EXPECT_EQ(p->initial.size(), p->expected.size()) << e.path();
    ++by_cells[p->initial.size()];
    ++problems;
  }
  EXPECT_GE(by_cells[128], 8);
  for (std::size_t n : {16, 28, 512, 1024}) EXPECT_GE(by_cells[n], 1) << n << " cells";
  EXPECT_GE(problems, 12);
}

// The baseline is readable and names only cases of the suite.
TEST(BenchSuite, BaselineIsWellFormed) {
  const json b = json::parse(slurp(kBench / "baseline.json"));
  EXPECT_EQ(b["format"], "cellsat-bench-baseline");
  EXPECT_GE(b["records"].size(), 2u * 12u);
  for (const json& rec : b["records"]) {
    EXPECT_TRUE(rec["case"].is_string());
    EXPECT_TRUE(rec["planner"].is_string());
  }
}

}  // namespace
