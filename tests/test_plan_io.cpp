// Plan files (DESIGN §5): the JSON round trip is exact and deterministic, every shape
// error is reported at the right FILE:LINE:COL, and write_plan is atomic.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "cellsat/io.hpp"
#include "support/args.hpp"
#include "support/plan_builder.hpp"

namespace {

using namespace cellsat;
namespace fs = std::filesystem;

// ---- plans to write ------------------------------------------------------------------

Joints row(double a, double b, double c, double d, double e) {
  Joints q;
  q << a, b, c, d, e;
  return q;
}

// A small plan with awkward numbers: shortest round-trip doubles, -0.0, tiny and huge
// magnitudes, the largest seed, negative coordinates. Not a valid plan for any problem:
// the file layer does not care.
Plan sample_plan() {
  Plan p;
  p.planner = "direct";
  p.seed = std::numeric_limits<std::uint64_t>::max();
  p.placement = Placement{*Rotation::from_axes(Dir::ny, Dir::pz), Vec3i{-3, 0, 2147483647}};
  p.arm = {Site{"c01", Dir::pz}, Site{"t01", Dir::py}};
  Step crawl;
  crawl.op = StepOp::crawl;
  crawl.base = Site{"c01", Dir::pz};
  crawl.from = Site{"t01", Dir::py};
  crawl.to = Site{"c05", Dir::nx};
  crawl.joints.t = {0.0, 0.5, 1.25};
  crawl.joints.q = {row(0, 0, 0, 0, 0), row(0.5, 0.25, 0.125, 0.0625, 1.5), row(0.1, 1.0 / 3, -0.0, 1e-300, 3.141592653589793)};
  Step carry;
  carry.op = StepOp::carry;
  carry.base = Site{"c05", Dir::nx};
  carry.from = Site{"c07", Dir::px};
  carry.to = Site{"c07", Dir::pz};
  carry.moved = {MovedCell{"c07", Vec3i{2, -1, 0}, *Rotation::from_axes(Dir::px, Dir::nz)}};
  carry.clearance = 0.12;
  carry.joints.t = {0.0, 2.0};
  carry.joints.q = {row(-1, -2, 2, 1, 0.75), row(123456.789, -2.5e-8, 0.2, 0.3, 0.7)};
  p.steps = {crawl, carry};
  p.stats = recount_stats(p, 16);
  p.stats.lower_bound_carries = 1;
  p.stats.time_ms = {1.5, 20.25, 300.125, 321.875};
  return p;
}

bool same_double(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Field by field, doubles bit for bit.
void expect_same(const Plan& a, const Plan& b) {
  EXPECT_EQ(a.planner, b.planner);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.placement, b.placement);
  EXPECT_EQ(a.arm[0], b.arm[0]);
  EXPECT_EQ(a.arm[1], b.arm[1]);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    SCOPED_TRACE("step " + std::to_string(i));
    const Step &x = a.steps[i], &y = b.steps[i];
    EXPECT_EQ(x.op, y.op);
    EXPECT_EQ(x.base, y.base);
    EXPECT_EQ(x.from, y.from);
    EXPECT_EQ(x.to, y.to);
    ASSERT_EQ(x.moved.size(), y.moved.size());
    for (std::size_t m = 0; m < x.moved.size(); ++m) {
      EXPECT_EQ(x.moved[m].cell, y.moved[m].cell);
      EXPECT_EQ(x.moved[m].at, y.moved[m].at);
      EXPECT_EQ(x.moved[m].orientation, y.moved[m].orientation);
    }
    ASSERT_EQ(x.clearance.has_value(), y.clearance.has_value());
    if (x.clearance) {
      EXPECT_TRUE(same_double(*x.clearance, *y.clearance));
    }
    ASSERT_EQ(x.joints.t.size(), y.joints.t.size());
    ASSERT_EQ(x.joints.q.size(), y.joints.q.size());
    for (std::size_t r = 0; r < x.joints.t.size(); ++r) EXPECT_TRUE(same_double(x.joints.t[r], y.joints.t[r]));
    for (std::size_t r = 0; r < x.joints.q.size(); ++r)
      for (int j = 0; j < 5; ++j) EXPECT_TRUE(same_double(x.joints.q[r][j], y.joints.q[r][j])) << "row " << r;
  }
  const PlanStats &s = a.stats, &t = b.stats;
  EXPECT_EQ(s.cells, t.cells);
  EXPECT_EQ(s.motions, t.motions);
  EXPECT_EQ(s.carries, t.carries);
  EXPECT_EQ(s.crawls, t.crawls);
  EXPECT_EQ(s.group_carries, t.group_carries);
  EXPECT_EQ(s.cells_moved, t.cells_moved);
  EXPECT_EQ(s.lower_bound_carries, t.lower_bound_carries);
  EXPECT_TRUE(same_double(s.min_clearance, t.min_clearance));
  EXPECT_TRUE(same_double(s.duration_s, t.duration_s));
  EXPECT_TRUE(same_double(s.time_ms.task, t.time_ms.task));
  EXPECT_TRUE(same_double(s.time_ms.path, t.time_ms.path));
  EXPECT_TRUE(same_double(s.time_ms.joint, t.time_ms.joint));
  EXPECT_TRUE(same_double(s.time_ms.total, t.time_ms.total));
}

// ---- positions in a text ---------------------------------------------------------------

struct Pos {
  int line = 0, column = 0;
};

// 1-based line and column of the n-th occurrence of needle, plus `offset` bytes.
Pos where(const std::string& text, const std::string& needle, int nth = 1, std::size_t offset = 0) {
  std::size_t at = std::string::npos, from = 0;
  for (int i = 0; i < nth; ++i) {
    at = text.find(needle, from);
    if (at == std::string::npos) {
      ADD_FAILURE() << "'" << needle << "' not found";
      return {};
    }
    from = at + 1;
  }
  at += offset;
  Pos p{1, 1};
  for (std::size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') {
      ++p.line;
      p.column = 1;
    } else {
      ++p.column;
    }
  }
  return p;
}

std::string replace_nth(std::string text, const std::string& from, const std::string& to, int nth = 1) {
  std::size_t at = std::string::npos, start = 0;
  for (int i = 0; i < nth; ++i) {
    at = text.find(from, start);
    if (at == std::string::npos) {
      ADD_FAILURE() << "'" << from << "' not found";
      return text;
    }
    start = at + 1;
  }
  return text.replace(at, from.size(), to);
}

// Parses text that must be rejected at `at`, with a message containing every needle.
::testing::AssertionResult rejected_at(const std::string& text, Pos at, std::initializer_list<const char*> needles) {
  const io::Loaded<Plan> r = io::parse_plan(text, "p.json");
  if (r) return ::testing::AssertionFailure() << "accepted";
  const io::Diagnostic& d = r.error;
  const std::string s = d.to_string();
  if (d.file != "p.json" || d.line != at.line || d.column != at.column)
    return ::testing::AssertionFailure() << s << "; expected at " << at.line << ":" << at.column;
  for (const char* n : needles)
    if (d.message.find(n) == std::string::npos)
      return ::testing::AssertionFailure() << s << "; expected the message to mention '" << n << "'";
  const std::string prefix = "p.json:" + std::to_string(at.line) + ":" + std::to_string(at.column) + ": ";
  if (s.rfind(prefix, 0) != 0) return ::testing::AssertionFailure() << s << " does not start with " << prefix;
  return ::testing::AssertionSuccess() << s;
}

// ---- round trip --------------------------------------------------------------------------

// plan -> JSON -> plan gives the same plan, and the same plan always gives the same bytes.
TEST(PlanIo, RoundTripIsExact) {
  const Plan p = sample_plan();
  const std::string a = io::plan_to_json(p);
  const io::Loaded<Plan> back = io::parse_plan(a, "mem");
  ASSERT_TRUE(back) << back.error.to_string();
  expect_same(p, *back);
  EXPECT_EQ(io::plan_to_json(*back), a);
  EXPECT_EQ(io::plan_to_json(p), a);
}

// A real plan (hundreds of rows of trigonometry) round-trips too, through a file.
TEST(PlanIo, RoundTripOfBuiltPlanThroughFile) {
  using plan_builder::make_cell;
  const Configuration initial = plan_builder::make_body(
      {make_cell("c0", "controller", {0, 0, 0}), make_cell("c1", "computation", {1, 0, 0}),
       make_cell("c2", "power", {2, 0, 0}), make_cell("t3", "thruster", {3, 0, 0}, Rotation::from_z(Dir::ny))},
      std::array<Site, 2>{Site{"c1", Dir::pz}, Site{"c2", Dir::pz}});
  plan_builder::PlanBuilder b(initial);
  b.crawl(Site{"c1", Dir::pz}, Site{"t3", Dir::pz});
  b.carry(Site{"c1", Dir::pz}, {"t3"}, {0, 0, 1}, *Rotation::from_axes(Dir::pz, Dir::nx)).clearance(0.2);
  const Problem problem = plan_builder::make_problem(initial, plan_builder::expected_from(b.body(), {}));
  const Plan p = b.plan(problem);

  const fs::path dir = fs::temp_directory_path() / ("cellsat-planio-rt-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string file = (dir / "plan.json").string();
  ASSERT_FALSE(io::write_plan(file, p).has_value());
  const io::Loaded<Plan> back = io::load_plan(file);
  ASSERT_TRUE(back) << back.error.to_string();
  expect_same(p, *back);
  std::ifstream in(file, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  EXPECT_EQ(bytes.str(), io::plan_to_json(p));
  fs::remove_all(dir);
}

// The layout: top-level keys one a line in the schema's order, each step one line.
TEST(PlanIo, LayoutOneStepPerLine) {
  const std::string text = io::plan_to_json(sample_plan());
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 13u) << text;
  EXPECT_EQ(lines[0], "{");
  EXPECT_EQ(lines[1], "  \"format\": \"cellsat-plan\",");
  EXPECT_EQ(lines[2], "  \"version\": 1,");
  EXPECT_EQ(lines[3], "  \"planner\": \"direct\",");
  EXPECT_EQ(lines[4], "  \"seed\": 18446744073709551615,");
  EXPECT_EQ(lines[5], "  \"placement\": {\"rotation\": {\"z\": \"-y\", \"x\": \"+z\"}, \"translation\": [-3, 0, 2147483647]},");
  EXPECT_EQ(lines[6], "  \"arm\": [{\"cell\": \"c01\", \"face\": \"+z\"}, {\"cell\": \"t01\", \"face\": \"+y\"}],");
  EXPECT_EQ(lines[7], "  \"steps\": [");
  EXPECT_EQ(lines[8].rfind("    {\"op\": \"crawl\", \"base\": {\"cell\": \"c01\", \"face\": \"+z\"}, \"from\"", 0), 0u);
  EXPECT_EQ(lines[8].find("moved"), std::string::npos);  // a crawl writes no 'moved'
  EXPECT_NE(lines[8].find("\"t\": [0.0, 0.5, 1.25]"), std::string::npos);
  EXPECT_NE(lines[9].find("\"moved\": [{\"cell\": \"c07\", \"at\": [2, -1, 0], \"orientation\": {\"z\": \"+x\", \"x\": \"-z\"}}], \"clearance\": 0.12, \"joints\""), std::string::npos);
  EXPECT_EQ(lines[10], "  ],");
  EXPECT_EQ(lines[11].rfind("  \"stats\": {\"cells\": 16, \"motions\": 2, \"carries\": 1, \"crawls\": 1, \"group_carries\": 0, "
                            "\"cells_moved\": 1, \"lower_bound_carries\": 1, \"min_clearance\": 0.12, \"duration_s\": 3.25, "
                            "\"time_ms\": {\"task\": 1.5, \"path\": 20.25, \"joint\": 300.125, \"total\": 321.875}}", 0),
            0u)
      << lines[11];
  EXPECT_EQ(lines[12], "}");
  // An empty plan writes "steps": [].
  Plan empty = sample_plan();
  empty.steps.clear();
  EXPECT_NE(io::plan_to_json(empty).find("  \"steps\": [],\n"), std::string::npos);
}

// An orientation may omit x (the canonical in-face axis of z), and a moved cell its
// orientation (identity), as in the configuration files (DESIGN §1).
TEST(PlanIo, OrientationShorthand) {
  std::string text = io::plan_to_json(sample_plan());
  text = replace_nth(text, ", \"orientation\": {\"z\": \"+x\", \"x\": \"-z\"}", "");
  text = replace_nth(text, "\"rotation\": {\"z\": \"-y\", \"x\": \"+z\"}", "\"rotation\": {\"z\": \"-y\"}");
  const io::Loaded<Plan> r = io::parse_plan(text, "p.json");
  ASSERT_TRUE(r) << r.error.to_string();
  EXPECT_EQ(r->steps[1].moved[0].orientation, Rotation{});
  EXPECT_EQ(r->placement.rotation, Rotation::from_z(Dir::ny));
}

// ---- shape errors, each at its line and column --------------------------------------------

class PlanIoShape : public ::testing::Test {
 protected:
  std::string text = io::plan_to_json(sample_plan());
};

// A missing key is reported at the object that lacks it.
TEST_F(PlanIoShape, MissingKeyAtItsObject) {
  const std::string t = replace_nth(text, "{\"cell\": \"c05\", \"face\": \"-x\"}", "{\"cell\": \"c05\"}");
  EXPECT_TRUE(rejected_at(t, where(t, "{\"cell\": \"c05\"}"), {"missing 'face' in steps[0].to"}));
  const std::string u = replace_nth(text, "  \"seed\": 18446744073709551615,\n", "");
  EXPECT_TRUE(rejected_at(u, {1, 1}, {"missing 'seed' in the plan"}));
}

// An unknown key is reported at the key, with the nearest known key suggested.
TEST_F(PlanIoShape, UnknownKeyWithSuggestion) {
  const std::string t = replace_nth(text, "\"joints\":", "\"joint\":", 2);
  EXPECT_TRUE(rejected_at(t, where(t, "\"joint\":"), {"unknown key 'joint' in steps[1]", "did you mean 'joints'?"}));
  const std::string u = replace_nth(text, "\"planner\":", "\"zzzz\":");
  EXPECT_TRUE(rejected_at(u, where(u, "\"zzzz\""), {"unknown key 'zzzz'", "known keys: format, version"}));
}

// An unknown op is reported at its value.
TEST_F(PlanIoShape, BadOp) {
  const std::string t = replace_nth(text, "\"op\": \"carry\"", "\"op\": \"cary\"");
  EXPECT_TRUE(rejected_at(t, where(t, "\"cary\""), {"steps[1].op", "unknown op 'cary'", "did you mean 'carry'?"}));
}

// A direction that is not one of the six.
TEST_F(PlanIoShape, BadDir) {
  const std::string t = replace_nth(text, "\"face\": \"+y\"}],\n", "\"face\": \"y\"}],\n");
  EXPECT_TRUE(rejected_at(t, where(t, "\"y\"}]"), {"arm[1].face", "'y' is not a direction"}));
  const std::string u = replace_nth(text, "{\"z\": \"+x\", \"x\": \"-z\"}", "{\"z\": \"+x\", \"x\": \"-x\"}");
  EXPECT_TRUE(rejected_at(u, where(u, "\"-x\"}}]"), {"steps[1].moved[0].orientation", "perpendicular"}));
}

// A row of q must hold exactly 5 finite numbers; the row itself is pointed at.
TEST_F(PlanIoShape, QRowOfFourNumbers) {
  const std::string t = replace_nth(text, "[0.5, 0.25, 0.125, 0.0625, 1.5]", "[0.5, 0.25, 0.125, 0.0625]");
  EXPECT_TRUE(rejected_at(t, where(t, "[0.5, 0.25, 0.125, 0.0625]"), {"steps[0].joints.q[1]", "5 joint angles", "found 4"}));
  const std::string u = replace_nth(text, "0.0625, 1.5]", "0.0625, \"1.5\"]");
  EXPECT_TRUE(rejected_at(u, where(u, "\"1.5\""), {"steps[0].joints.q[1][4] must be a number"}));
}

// Times start at 0 and increase strictly; t and q have one entry per row, 2 rows at least.
TEST_F(PlanIoShape, TimesMustIncrease) {
  const std::string t = replace_nth(text, "[0.0, 0.5, 1.25]", "[0.0, 0.5, 0.5]");
  EXPECT_TRUE(rejected_at(t, where(t, "[0.0, 0.5, 0.5]", 1, 11), {"steps[0].joints.t[2]", "increase strictly"}));
  const std::string u = replace_nth(text, "[0.0, 0.5, 1.25]", "[0.125, 0.5, 1.25]");
  EXPECT_TRUE(rejected_at(u, where(u, "0.125, 0.5, 1.25"), {"steps[0].joints.t[0]", "must be 0"}));
  const std::string v = replace_nth(text, "[0.0, 0.5, 1.25]", "[0.0, 0.5]");
  EXPECT_TRUE(rejected_at(v, where(v, "\"q\": [[0.0", 1, 5), {"t has 2 times but q has 3 rows"}));
}

// Not JSON: the syntax error's byte offset, converted to line and column.
TEST_F(PlanIoShape, NotJson) {
  const std::string t = replace_nth(text, "\"version\": 1,", "\"version\": 1,,");
  EXPECT_TRUE(rejected_at(t, where(t, ",,", 1, 1), {"not valid JSON"}));
  // The position is that of the last character the JSON parser read ("fo" of a YAML file).
  EXPECT_TRUE(rejected_at("format: cellsat-plan\n", {1, 2}, {"not valid JSON", "invalid literal"}));
  EXPECT_TRUE(rejected_at("", {1, 1}, {"not valid JSON"}));
  const std::string cut = text.substr(0, text.find("\"stats\""));
  const std::size_t end = cut.size();
  Pos eof{1, 1};
  for (std::size_t i = 0; i < end; ++i) eof = cut[i] == '\n' ? Pos{eof.line + 1, 1} : Pos{eof.line, eof.column + 1};
  EXPECT_TRUE(rejected_at(cut, eof, {"not valid JSON", "end of input"}));
}

// A key written twice in one object is an error at the second, naming the first.
TEST_F(PlanIoShape, DuplicateKey) {
  const std::string t = replace_nth(text, "  \"planner\": \"direct\",\n", "  \"planner\": \"direct\",\n  \"seed\": 1,\n");
  const Pos first = where(t, "\"seed\"", 1), second = where(t, "\"seed\"", 2);
  EXPECT_TRUE(rejected_at(t, second,
                          {"duplicate key 'seed' in the plan",
                           ("first at " + std::to_string(first.line) + ":" + std::to_string(first.column)).c_str()}));
  const std::string u = replace_nth(text, "\"op\": \"crawl\",", "\"op\": \"crawl\", \"op\": \"crawl\",");
  EXPECT_TRUE(rejected_at(u, where(u, "\"op\"", 2), {"duplicate key 'op' in steps[0]"}));
}

// The header: a plan file names its format and version 1; other files are named as such.
TEST_F(PlanIoShape, FormatAndVersion) {
  const std::string t = replace_nth(text, "\"cellsat-plan\"", "\"cellsat-config\"");
  EXPECT_TRUE(rejected_at(t, where(t, "\"cellsat-config\""), {"format is 'cellsat-config', expected 'cellsat-plan'"}));
  const std::string u = replace_nth(text, "\"version\": 1,", "\"version\": 2,");
  EXPECT_TRUE(rejected_at(u, where(u, "2,"), {"version 2 is not supported"}));
  EXPECT_TRUE(rejected_at("[1, 2]", {1, 1}, {"must be a JSON object"}));
}

// Integer coordinates must be integers that fit in int32.
TEST_F(PlanIoShape, CoordinatesAreInt32) {
  const std::string t = replace_nth(text, "2147483647]", "2147483648]");
  EXPECT_TRUE(rejected_at(t, where(t, "2147483648"), {"placement.translation[2]", "32-bit"}));
  const std::string u = replace_nth(text, "\"at\": [2, -1, 0]", "\"at\": [2, -1.0, 0]");
  EXPECT_TRUE(rejected_at(u, where(u, "-1.0"), {"steps[1].moved[0].at[1] must be an integer"}));
}

// A carry lists the cells it moves; a crawl lists none.
TEST_F(PlanIoShape, MovedMatchesOp) {
  const std::string t = replace_nth(text, "\"moved\": [{\"cell\": \"c07\", \"at\": [2, -1, 0], \"orientation\": {\"z\": \"+x\", \"x\": \"-z\"}}], ", "");
  EXPECT_TRUE(rejected_at(t, where(t, "{\"op\": \"carry\""), {"missing 'moved' in steps[1]"}));
  const std::string u = replace_nth(text, "\"to\": {\"cell\": \"c05\", \"face\": \"-x\"}, ",
                                    "\"to\": {\"cell\": \"c05\", \"face\": \"-x\"}, \"moved\": [{\"cell\": \"c01\", \"at\": [0, 0, 0]}], ");
  EXPECT_TRUE(rejected_at(u, where(u, "[{\"cell\": \"c01\", \"at\""), {"a crawl moves no cell"}));
  const std::string v = replace_nth(text, "\"to\": {\"cell\": \"c05\", \"face\": \"-x\"}, ",
                                    "\"to\": {\"cell\": \"c05\", \"face\": \"-x\"}, \"moved\": [], ");
  EXPECT_TRUE(io::parse_plan(v, "p.json")) << "an empty 'moved' is allowed on a crawl";
}

// Seeded random damage to a valid text (bytes replaced, deleted, duplicated): parse_plan
// never throws, and every rejection has a position inside the text and a message; what
// it accepts writes back to a text that parses to the same bytes again.
TEST_F(PlanIoShape, MutatedTextsNeverThrow) {
  std::mt19937_64 rng(test_args::seed(99));
  const std::string alphabet = "{}[]\",:.-+0123456789eEaxyzqt \n";
  const int lines = static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1;
  int rejected = 0;
  for (int n = 0; n < test_args::cases(400); ++n) {
    std::string t = text;
    for (int k = 0, edits = 1 + static_cast<int>(rng() % 3); k < edits; ++k) {
      const std::size_t at = rng() % t.size();
      switch (rng() % 3) {
        case 0: t[at] = alphabet[rng() % alphabet.size()]; break;
        case 1: t.erase(at, 1 + rng() % 8); break;
        default: t.insert(at, t.substr(at, 1 + rng() % 12)); break;
      }
      if (t.empty()) t = "{";
    }
    io::Loaded<Plan> r;
    ASSERT_NO_THROW(r = io::parse_plan(t, "m.json"));
    if (r) {
      const std::string again = io::plan_to_json(*r);
      const io::Loaded<Plan> r2 = io::parse_plan(again, "m.json");
      ASSERT_TRUE(r2) << r2.error.to_string();
      EXPECT_EQ(io::plan_to_json(*r2), again);
      continue;
    }
    ++rejected;
    EXPECT_FALSE(r.error.message.empty());
    EXPECT_GE(r.error.line, 1) << r.error.to_string();
    EXPECT_LE(r.error.line, lines + 8) << r.error.to_string();
    EXPECT_GE(r.error.column, 1) << r.error.to_string();
  }
  EXPECT_GT(rejected, 0);
}

// ---- files ---------------------------------------------------------------------------------

class PlanIoFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    static int n = 0;
    dir = fs::temp_directory_path() / ("cellsat-planio-" + std::to_string(::getpid()) + "-" + std::to_string(n++));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir;
};

// A write into a directory that does not exist fails and creates nothing.
TEST_F(PlanIoFiles, NoFileWhenDirectoryMissing) {
  const fs::path target = dir / "missing" / "plan.json";
  const auto err = io::write_plan(target.string(), sample_plan());
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(err->file, target.string());
  EXPECT_NE(err->message.find("cannot write"), std::string::npos) << err->to_string();
  EXPECT_FALSE(fs::exists(dir / "missing"));
  EXPECT_TRUE(listing().empty());
}

// A successful write leaves exactly the target, with the bytes of plan_to_json; writing
// again over it gives the same bytes and still no temporary files.
TEST_F(PlanIoFiles, WriteLeavesNoTemporaries) {
  const fs::path target = dir / "plan.json";
  ASSERT_FALSE(io::write_plan(target.string(), sample_plan()).has_value());
  ASSERT_FALSE(io::write_plan(target.string(), sample_plan()).has_value());
  EXPECT_EQ(listing(), std::vector<std::string>{"plan.json"});
  std::ifstream in(target, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  EXPECT_EQ(bytes.str(), io::plan_to_json(sample_plan()));
  const io::Loaded<Plan> back = io::load_plan(target.string());
  ASSERT_TRUE(back) << back.error.to_string();
  expect_same(sample_plan(), *back);
}

// When the final rename fails (the target is a directory), the temporary is removed.
TEST_F(PlanIoFiles, FailedRenameRemovesTemporary) {
  fs::create_directories(dir / "plan.json" / "inside");
  const auto err = io::write_plan((dir / "plan.json").string(), sample_plan());
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(listing(), std::vector<std::string>{"plan.json"});
  EXPECT_TRUE(fs::is_directory(dir / "plan.json"));
}

// JSON has no NaN: such a plan is refused before any file is created, naming the number.
TEST_F(PlanIoFiles, NonFiniteNumberRefused) {
  Plan p = sample_plan();
  p.steps[1].joints.q[1][3] = std::numeric_limits<double>::quiet_NaN();
  const auto err = io::write_plan((dir / "plan.json").string(), p);
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->message.find("steps[1].joints.q[1]"), std::string::npos) << err->to_string();
  EXPECT_TRUE(listing().empty());
}

// Reading: a missing file and a directory are reported without a position.
TEST_F(PlanIoFiles, UnreadableFiles) {
  const io::Loaded<Plan> a = io::load_plan((dir / "nope.json").string());
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error.line, 0);
  EXPECT_NE(a.error.message.find("cannot read"), std::string::npos);
  const io::Loaded<Plan> b = io::load_plan(dir.string());
  ASSERT_FALSE(b);
  EXPECT_NE(b.error.message.find("directory"), std::string::npos) << b.error.to_string();
}

}  // namespace
