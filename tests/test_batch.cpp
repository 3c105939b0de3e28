// cellsat_plan batch as a user runs it over a study: one row per problem in sorted order
// whatever --jobs, shards that partition the list, failures as rows, bad manifests as
// FILE:LINE:COL with exit 2, summaries written whole or not at all, RFC 4180 quoting.
// Runs the real executable on plate4 copies and tiny problems that fail at once.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/run.hpp"

namespace fs = std::filesystem;

namespace {

using test_run::Outcome;
using test_run::quote;
using test_run::slurp;

using Table = std::vector<std::vector<std::string>>;

// An RFC 4180 reader: quoted fields may hold commas, doubled quotes and line breaks.
Table parse_csv(const std::string& text) {
  Table rows(1);
  std::string field;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') field += '"', ++i;
      else if (c == '"') quoted = false;
      else field += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rows.back().push_back(field), field.clear();
    } else if (c == '\n') {
      rows.back().push_back(field), field.clear();
      rows.emplace_back();
    } else if (c != '\r') {
      field += c;
    }
    any = true;
  }
  if (!field.empty() || (any && !rows.back().empty())) rows.back().push_back(field);
  if (rows.back().empty()) rows.pop_back();
  return rows;
}

std::size_t column(const Table& t, const std::string& name) {
  const auto it = std::find(t.at(0).begin(), t.at(0).end(), name);
  return static_cast<std::size_t>(it - t.at(0).begin());
}

// The table without its timing columns: what must not depend on --jobs or the machine.
Table untimed(Table t) {
  std::vector<bool> keep;
  for (const std::string& h : t.at(0)) keep.push_back(h.rfind("time_", 0) != 0 && h != "wall_ms");
  for (auto& row : t) {
    std::vector<std::string> kept;
    for (std::size_t i = 0; i < row.size(); ++i)
      if (keep.at(i)) kept.push_back(row[i]);
    row = kept;
  }
  return t;
}

const char* kPlate4 = CELLSAT_SOURCE_DIR "/data/examples/plate4/problem.yaml";

// Two controllers that must end up nine cells away under a fixed placement: no task
// planner finds a task plan, at once.
const char* kFar = R"(format: cellsat-problem
version: 1
name: far
initial:
  format: cellsat-config
  version: 1
  cells:
    - {id: a, type: controller, at: [0, 0, 0]}
    - {id: b, type: controller, at: [1, 0, 0]}
  arm: [{cell: a, face: +z}, {cell: b, face: +z}]
expected:
  format: cellsat-config
  version: 1
  cells:
    - {id: a, type: controller, at: [9, 0, 0]}
    - {id: b, type: controller, at: [10, 0, 0]}
placement: fixed
)";

// A problem file whose cell names a type the catalog does not have (line 9, column 21).
const char* kBadType = R"(format: cellsat-problem
version: 1
name: bad
initial:
  format: cellsat-config
  version: 1
  cells:
    - {id: a, type: controller, at: [0, 0, 0]}
    - {id: b, type: controler, at: [1, 0, 0]}
  arm: [{cell: a, face: +z}, {cell: b, face: +z}]
expected:
  format: cellsat-config
  version: 1
  cells:
    - {id: a, type: controller, at: [0, 0, 0]}
    - {id: b, type: controller, at: [1, 0, 0]}
)";

class Batch : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cellsat_batch_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  fs::path plate4(const std::string& name) { return write(name, slurp(kPlate4)); }

  // Runs `cellsat_plan batch ARGS` (shell-quoted where needed) from the scratch directory.
  Outcome batch(const std::string& args) {
    return test_run::run_tool("cellsat_plan", "batch " + args, dir_, dir_);
  }

  // Names in `d` (not below) that start with '.' and hold ".tmp-": leftovers of a write.
  bool temporaries_left(const fs::path& d) const {
    for (const auto& e : fs::directory_iterator(d))
      if (e.path().filename().string().find(".tmp-") != std::string::npos) return true;
    return false;
  }

  // A study: three plate4 copies, one that has no task plan, one bad file, and files
  // that are not problems (a configuration, a hidden directory, a text file).
  void make_study() {
    plate4("study/b/problem.yaml");
    plate4("study/a/problem.yaml");
    plate4("study/c.yaml");
    write("study/far.yml", kFar);
    write("study/z/bad.yaml", kBadType);
    write("study/initial.yaml", "format: cellsat-config\nversion: 1\ncells:\n  - {id: a, type: controller, at: [0, 0, 0]}\n");
    plate4("study/.hidden/problem.yaml");
    write("study/notes.txt", "not yaml\n");
  }

  fs::path dir_;
};

const std::vector<std::string> kStudyRows = {"a/problem.yaml", "b/problem.yaml", "c.yaml", "far.yml", "z/bad.yaml"};

std::vector<std::string> keys(const Table& t) {
  std::vector<std::string> out;
  for (std::size_t i = 1; i < t.size(); ++i) out.push_back(t[i].at(0));
  return out;
}

}  // namespace

// One row per problem of the directory (recursively; hidden entries and non-problems
// skipped), sorted by path; with 1 and with 2 jobs the CSV is the same but for timings.
TEST_F(Batch, RowPerProblemOrderIndependentOfJobs) {
  make_study();
  const Outcome one = batch("study -o one.csv --json one.json --jobs 1");
  EXPECT_EQ(one.status, 1) << one.err;  // far and bad have no plan
  const Outcome two = batch("study -o two.csv --json two.json --jobs 2");
  EXPECT_EQ(two.status, 1) << two.err;
  const Table t1 = parse_csv(slurp(dir_ / "one.csv")), t2 = parse_csv(slurp(dir_ / "two.csv"));
  ASSERT_EQ(t1.size(), kStudyRows.size() + 1) << slurp(dir_ / "one.csv");
  EXPECT_EQ(keys(t1), kStudyRows);
  for (const auto& row : t1) EXPECT_EQ(row.size(), t1[0].size());
  EXPECT_EQ(untimed(t1), untimed(t2));

  const std::size_t status = column(t1, "status"), motions = column(t1, "motions"), name = column(t1, "name");
  EXPECT_EQ(t1[1][status], "ok");
  EXPECT_EQ(t1[1][name], "plate4");
  EXPECT_EQ(t1[1][column(t1, "cells")], "4");
  EXPECT_EQ(t1[1][column(t1, "planner")], "direct");  // the default
  EXPECT_EQ(t1[1][column(t1, "lower_bound_carries")], "2");
  EXPECT_FALSE(t1[1][motions].empty());
  EXPECT_FALSE(t1[1][column(t1, "time_total_ms")].empty());
  EXPECT_EQ(t1[4][status], "no task plan");
  EXPECT_EQ(t1[4][column(t1, "lower_bound_carries")], "2");
  EXPECT_TRUE(t1[4][motions].empty());
  EXPECT_FALSE(t1[4][column(t1, "message")].empty());
  EXPECT_EQ(t1[5][status], "bad input");

  // The JSON holds the same records.
  const auto j = nlohmann::json::parse(slurp(dir_ / "one.json"));
  EXPECT_EQ(j.at("format"), "cellsat-batch");
  ASSERT_EQ(j.at("records").size(), kStudyRows.size());
  for (std::size_t i = 0; i < kStudyRows.size(); ++i) {
    EXPECT_EQ(j["records"][i]["problem"], kStudyRows[i]);
    EXPECT_EQ(j["records"][i]["status"], t1[i + 1][status]);
  }
  EXPECT_TRUE(j["records"][0]["motions"].is_number());
  EXPECT_TRUE(j["records"][3]["motions"].is_null()) << "absent values are null (empty in the CSV)";
}

// --shard I/N over I = 0..N-1 plans every problem exactly once: those whose index in
// the sorted list is I modulo N.
TEST_F(Batch, ShardsPartitionTheSortedList) {
  // Quick problems only: fourteen that fail at once and one plate4.
  for (int i = 0; i < 7; ++i) write("s/far" + std::to_string(i) + ".yaml", kFar);
  for (int i = 0; i < 7; ++i) write("s/bad" + std::to_string(i) + ".yaml", kBadType);
  plate4("s/plate4.yaml");
  const Outcome all = batch("s -o all.csv");
  EXPECT_EQ(all.status, 1) << all.err;
  const std::vector<std::string> every = keys(parse_csv(slurp(dir_ / "all.csv")));
  ASSERT_EQ(every.size(), 15u);
  for (std::size_t n : {1u, 2u, 4u, 20u}) {
    std::multiset<std::string> seen;
    for (std::size_t i = 0; i < n; ++i) {
      const std::string out = "shard" + std::to_string(i) + ".csv";
      const Outcome r = batch("s -o " + out + " --shard " + std::to_string(i) + "/" + std::to_string(n));
      ASSERT_LE(r.status, 1) << r.err;
      const std::vector<std::string> mine = keys(parse_csv(slurp(dir_ / out)));
      for (std::size_t k = 0; k < mine.size(); ++k) {
        EXPECT_EQ(mine[k], every.at(i + k * n)) << "shard " << i << "/" << n;
        seen.insert(mine[k]);
      }
      if (mine.empty()) {
        EXPECT_EQ(r.status, 0) << "an empty shard plans nothing and fails nothing";
      }
    }
    EXPECT_EQ(seen, std::multiset<std::string>(every.begin(), every.end())) << n << " shards";
  }
  for (const char* bad : {"2/2", "1/0", "x/3", "1", "-1/2"}) {
    const Outcome r = batch("s -o x.csv --shard " + std::string(bad));
    EXPECT_EQ(r.status, 2) << bad;
  }
  EXPECT_FALSE(fs::exists(dir_ / "x.csv"));
}

// A problem file with bad input is a row with status "bad input" and its FILE:LINE:COL;
// the others are planned; the exit status is 1.
TEST_F(Batch, BadProblemFileIsARow) {
  plate4("p/good.yaml");
  write("p/bad.yaml", kBadType);
  write("p/broken.yaml", "format: cellsat-problem\nversion: 1\ninitial: [oops\n");  // YAML syntax error
  const Outcome r = batch("p -o s.csv");
  EXPECT_EQ(r.status, 1) << r.err;
  const Table t = parse_csv(slurp(dir_ / "s.csv"));
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(keys(t), (std::vector<std::string>{"bad.yaml", "broken.yaml", "good.yaml"}));
  const std::size_t status = column(t, "status"), message = column(t, "message");
  EXPECT_EQ(t[1][status], "bad input");
  EXPECT_TRUE(std::regex_search(t[1][message], std::regex("^p/bad\\.yaml:9:21: .*controler")))
      << t[1][message];
  EXPECT_EQ(t[2][status], "bad input");
  EXPECT_TRUE(std::regex_search(t[2][message], std::regex("^p/broken\\.yaml:[0-9]+:[0-9]+: "))) << t[2][message];
  EXPECT_EQ(t[3][status], "ok");
  EXPECT_TRUE(t[3][message].empty());
  EXPECT_NE(r.err.find("bad.yaml: bad input"), std::string::npos) << "plain progress lines: " << r.err;
  EXPECT_NE(r.out.find("3 problems, 1 planned and verified, 2 not (2 bad input)"), std::string::npos) << r.out;
}

// Every problem planned and verified: exit 0; --plans writes each plan, which verifies.
TEST_F(Batch, AllPlannedExitsZeroAndWritesPlans) {
  plate4("one/plate4.yaml");
  const Outcome r = batch("one -o s.csv --planner direct --plans plans");
  EXPECT_EQ(r.status, 0) << r.err;
  const Table t = parse_csv(slurp(dir_ / "s.csv"));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[1][column(t, "planner")], "direct");
  EXPECT_EQ(t[1][column(t, "plan_file")], "plans/plate4.json");
  ASSERT_TRUE(fs::exists(dir_ / "plans/plate4.json"));
  const std::string verify = "cd " + quote(dir_) + " && " + CELLSAT_BIN_DIR +
                             "/cellsat_plan verify one/plate4.yaml plans/plate4.json >/dev/null 2>&1";
  const int raw = std::system(verify.c_str());
  EXPECT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0);
}

// A time limit too short for anything is each problem's row (status "time limit").
TEST_F(Batch, TimeLimitIsARow) {
  plate4("t/plate4.yaml");
  const Outcome r = batch("t -o s.csv --time-limit 0.000001");
  EXPECT_EQ(r.status, 1) << r.err;
  const Table t = parse_csv(slurp(dir_ / "s.csv"));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[1][column(t, "status")], "time limit");
}

// A manifest lists problem paths relative to itself, with comments and blank lines;
// rows are sorted by the listed path.
TEST_F(Batch, ManifestListsProblems) {
  plate4("m/cases/plate4.yaml");
  write("m/cases/far.yaml", kFar);
  write("m/study.txt", "# the study\n\ncases/plate4.yaml\n  cases/far.yaml  \r\n");
  const Outcome r = batch("m/study.txt -o s.csv");
  EXPECT_EQ(r.status, 1) << r.err;
  const Table t = parse_csv(slurp(dir_ / "s.csv"));
  EXPECT_EQ(keys(t), (std::vector<std::string>{"cases/far.yaml", "cases/plate4.yaml"}));
  EXPECT_EQ(t[2][column(t, "status")], "ok");
}

// A bad manifest line is FILE:LINE:COL and exit 2, and nothing is written (an old
// summary stays as it was; no temporary is left).
TEST_F(Batch, BadManifestLineExitsTwoWithPosition) {
  plate4("m/plate4.yaml");
  write("s.csv", "old\n");
  struct Case {
    std::string text, where, what;
  };
  const std::vector<Case> cases = {
      {"plate4.yaml\n# next\n  missing.yaml\n", "m/list.txt:3:3: ", "no such problem file 'missing.yaml'"},
      {"plate4.yaml\n./plate4.yaml\n", "m/list.txt:2:1: ", "listed twice (first on line 1)"},
      {"\n.\n", "m/list.txt:2:1: ", "is a directory"},
      {"# nothing\n", "m/list.txt: ", "lists no problem"},
  };
  for (const Case& c : cases) {
    write("m/list.txt", c.text);
    const Outcome r = batch("m/list.txt -o s.csv --json s.json");
    EXPECT_EQ(r.status, 2) << c.text;
    EXPECT_NE(r.err.find(c.where + ""), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.what), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(slurp(dir_ / "s.csv"), "old\n");
    EXPECT_FALSE(fs::exists(dir_ / "s.json"));
    EXPECT_FALSE(temporaries_left(dir_));
  }
  // A problem file given where a manifest belongs is named as such.
  const Outcome r = batch("m/plate4.yaml -o s.csv");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("not a manifest"), std::string::npos) << r.err;
}

// The directory itself bad, or the summary unwritable: exit 2 before planning, nothing
// written.
TEST_F(Batch, BadSourceOrOutputExitsTwo) {
  fs::create_directories(dir_ / "empty");
  plate4("p/plate4.yaml");
  struct Case {
    std::string args, what;
  };
  const std::vector<Case> cases = {
      {"nowhere -o s.csv", "nowhere: no such directory or manifest"},
      {"empty -o s.csv", "empty: no problem files"},
      {"p -o no/such/dir/s.csv", "no/such/dir/s.csv: cannot write the summary"},
      {"p -o p", "cannot write the summary: the path names a directory"},
      {"p", "nothing to write"},
      {"p -o s.csv --planner nosuch", "nosuch"},
      {"p -o s.csv --jobs -1", "jobs"},
  };
  for (const Case& c : cases) {
    const Outcome r = batch(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.what), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "s.csv")) << c.args;
  }
}

// RFC 4180: a field with commas or quotes is quoted and its quotes doubled; a reader
// gets the exact path and message back.
TEST_F(Batch, CsvQuotesCommasAndQuotes) {
  write("q/bad, \"quoted\".yaml", kBadType);
  write("q/far.yaml", kFar);
  const Outcome r = batch("q -o s.csv --planner direct");
  EXPECT_EQ(r.status, 1) << r.err;
  const std::string text = slurp(dir_ / "s.csv");
  EXPECT_NE(text.find("\n\"bad, \"\"quoted\"\".yaml\","), std::string::npos) << text;
  const Table t = parse_csv(text);
  ASSERT_EQ(t.size(), 3u) << text;
  for (const auto& row : t) EXPECT_EQ(row.size(), t[0].size()) << text;
  EXPECT_EQ(t[1][0], "bad, \"quoted\".yaml");
  const std::string message = t[1][column(t, "message")];
  EXPECT_EQ(message.rfind("q/bad, \"quoted\".yaml:9:21: ", 0), 0u) << message;
  // The direct planner's reason for far holds commas and parentheses.
  EXPECT_EQ(t[2][column(t, "status")], "no task plan");
  EXPECT_NE(t[2][column(t, "message")].find(", "), std::string::npos) << t[2][column(t, "message")];
}

// Eight problems planned at once on eight threads (the test to run under
// ThreadSanitizer: -DCELLSAT_SANITIZE=thread): all planned, all rows alike.
TEST_F(Batch, EightProblemsConcurrently) {
  for (int i = 0; i < 8; ++i) plate4("c/p" + std::to_string(i) + ".yaml");
  const Outcome r = batch("c -o s.csv --jobs 8");
  EXPECT_EQ(r.status, 0) << r.err;
  const Table t = untimed(parse_csv(slurp(dir_ / "s.csv")));
  ASSERT_EQ(t.size(), 9u);
  for (std::size_t i = 2; i < t.size(); ++i)
    EXPECT_EQ(std::vector<std::string>(t[i].begin() + 1, t[i].end()),
              std::vector<std::string>(t[1].begin() + 1, t[1].end()));
  EXPECT_NE(r.err.find("8 jobs"), std::string::npos) << r.err;
}
