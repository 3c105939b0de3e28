// cellsat_bench: runs every planner over the benchmark suite (data/bench/), prints a
// table and writes JSON; compares move counts with the committed baseline so that a
// regression in carries or motions fails the run (issue 7). docs/benchmarks.md.
//
// Each case and planner is one record with two layers of figures:
//  - end to end: cellsat::plan under a per-case time limit, the plan verified; its stats
//    (DESIGN §5) when ok, otherwise its status and why. A case that finds no plan is data,
//    not an error.
//  - task layer: the planner's task plan alone (plan_tasks_paper / plan_tasks_direct),
//    which takes milliseconds even at 1,024 cells, so move-count regressions show on every
//    case even where the arm's planning cannot finish within the limit.
// Times are reported (medians of the repeats), never compared.
//
// Exit status: 0 the benchmark ran (cases without a plan are data) and no move count
// exceeds the baseline; 1 some does (a regression); 2 bad arguments, an unreadable suite
// or baseline, or results that cannot be written; 3 a run ended in a plan the verifier
// rejects or an internal error (bugs of cellsat).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cellsat/io.hpp"
#include "cellsat/planner.hpp"
#include "cellsat/problem.hpp"
#include "cellsat/task.hpp"
#include "cellsat/verify.hpp"

namespace fs = std::filesystem;
using cellsat::Problem;
using nlohmann::json;

namespace {

constexpr int kOk = 0;
constexpr int kRegression = 1;
constexpr int kBadInput = 2;
constexpr int kInternalError = 3;

struct BenchArgs {
  std::string suite;       // directory of problems; empty: data/bench (cwd, then the source tree)
  std::string json_out;    // --json
  std::string baseline;    // empty: SUITE/baseline.json
  std::vector<std::string> planners;  // empty: every planner
  std::string cases;       // regex on the case name (search)
  double time_limit = 30.0;
  // --case-time-limit CASE[/PLANNER]=S, as given; parsed into case_limits by bench().
  std::vector<std::string> case_limit_args;
  std::map<std::pair<std::string, std::string>, double> case_limits;  // (case, planner or "") -> s
  unsigned repeats = 3;
  double repeat_below = 10.0;  // seconds: only runs that finished ok faster are repeated
  unsigned jobs = 1;
  std::uint64_t seed = 1;
  bool task_only = false;
  // The direct planner's hold_on_landing and choose_targets (off by default; the baseline
  // holds the default's counts, so compare with it only to see the difference).
  bool held_landings = false;
  bool no_baseline = false;
  bool update_baseline = false;
};

struct Case {
  std::string name;  // the problem's name, or its path in the suite
  std::string file;  // path relative to the suite
  Problem problem;
  std::size_t lower_bound = 0;
};

// The task layer of one case and planner.
struct TaskFigures {
  bool ok = false;
  std::string failure;  // when not ok
  cellsat::TaskStats stats;
  double median_ms = 0.0;
};

struct Record {
  const Case* c = nullptr;
  std::string planner;
  double time_limit = 0.0;  // of this run end to end: --time-limit, or its --case-time-limit
  TaskFigures tasks;
  bool ran = false;  // end to end (not with --task-only)
  std::string status;
  std::string message;
  std::string fallback;
  std::size_t tasks_done = 0, tasks_total = 0, evaluations = 0;
  std::optional<cellsat::PlanStats> stats;
  std::vector<double> times_ms;  // wall time of each run of cellsat::plan
  // Against the baseline: "same", "improved", "regressed", "new", "not compared"; notes say what.
  std::string verdict;
  std::vector<std::string> notes;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// "model name" of /proc/cpuinfo, or empty where there is none (not Linux, or an ARM kernel).
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon == std::string::npos) break;
      std::string v = line.substr(colon + 1);
      v.erase(0, v.find_first_not_of(" \t"));
      return v;
    }
  return "";
}

std::string suite_dir(const std::string& given) {
  if (!given.empty()) return given;
  if (fs::is_directory("data/bench")) return "data/bench";
#ifdef CELLSAT_SOURCE_DIR
  // An executable of a build tree, run from elsewhere: its source tree's suite.
  const std::string src = std::string(CELLSAT_SOURCE_DIR) + "/data/bench";
  if (fs::is_directory(src)) return src;
#endif
  return "data/bench";
}

// The suite's problems: every *.yaml / *.yml below `dir` whose format is cellsat-problem,
// sorted by path. A file that says it is a problem but does not load is an error of the
// suite (exit 2), since a benchmark with a broken case compares nothing.
bool load_suite(const std::string& dir, std::vector<Case>& out, std::string& error) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    error = dir + ": not a directory (the benchmark suite; see --suite)";
    return false;
  }
  std::vector<std::string> files;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string leaf = it->path().filename().string();
    if (!leaf.empty() && leaf[0] == '.') {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    const std::string ext = it->path().extension().string();
    if (!it->is_regular_file() || (ext != ".yaml" && ext != ".yml")) continue;
    files.push_back(it->path().string());
  }
  if (ec) {
    error = dir + ": " + ec.message();
    return false;
  }
  std::sort(files.begin(), files.end());
  std::map<std::string, std::string> names;
  for (const std::string& f : files) {
    auto kind = cellsat::io::detect_kind(f);
    if (!kind || *kind != cellsat::io::FileKind::problem) continue;  // configurations beside problems
    auto p = cellsat::io::load_problem(f);
    if (!p) {
      error = p.error.to_string();
      return false;
    }
    Case c;
    c.file = fs::relative(f, dir).generic_string();
    c.name = p->name.empty() ? c.file : p->name;
    if (auto [it, fresh] = names.emplace(c.name, c.file); !fresh) {
      error = f + ": case name '" + c.name + "' is also the name of " + it->second;
      return false;
    }
    if (auto defect = cellsat::validate(*p)) {
      error = f + ": " + defect->message;
      return false;
    }
    c.lower_bound = cellsat::lower_bound_carries(*p).carries;
    c.problem = std::move(*p);
    out.push_back(std::move(c));
  }
  if (out.empty()) {
    error = dir + ": no problem file in the suite";
    return false;
  }
  return true;
}

cellsat::DirectPlannerOptions direct_options(const BenchArgs& a) {
  cellsat::DirectPlannerOptions o;
  o.hold_on_landing = o.choose_targets = a.held_landings;
  return o;
}

cellsat::TaskResult plan_tasks(const std::string& planner, const Problem& p, const BenchArgs& a) {
  if (planner == "direct") return cellsat::plan_tasks_direct(p, direct_options(a));
  return cellsat::plan_tasks_paper(p);
}

bool has_task_planner(const std::string& planner) { return planner == "paper" || planner == "direct"; }

// Runs one case with one planner: the task layer, then (unless task_only) end to end,
// repeated when it finished ok and quickly.
void run(Record& r, const BenchArgs& a) {
  const Problem& p = r.c->problem;
  if (has_task_planner(r.planner)) {
    std::vector<double> times;
    // The task layer is cheap; repeat it like the end to end runs, while it takes under a
    // second (a slow direct search on a large case need not be paid for three times).
    for (unsigned i = 0; i < std::max(1u, a.repeats); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      cellsat::TaskResult t = plan_tasks(r.planner, p, a);
      times.push_back(ms_since(t0));
      if (i == 0) {
        r.tasks.ok = bool(t);
        if (t) r.tasks.stats = t.plan->stats;
        else if (t.failure) r.tasks.failure = std::string(cellsat::to_string(t.failure->kind)) + ": " + t.failure->message;
        else r.tasks.failure = "no task plan";
      }
      if (times.back() > 1000.0) break;
    }
    r.tasks.median_ms = median(times);
  } else {
    r.tasks.failure = "no task-layer entry point for this planner";
  }
  if (a.task_only) return;
  r.ran = true;
  cellsat::PlanOptions options;
  options.planner = r.planner;
  options.seed = a.seed;
  options.time_limit_s = r.time_limit;
  options.direct = direct_options(a);
  for (unsigned i = 0; i < std::max(1u, a.repeats); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    cellsat::PlanResult res = cellsat::plan(p, options);
    const double ms = ms_since(t0);
    std::string status(cellsat::to_string(res.status));
    std::optional<cellsat::PlanStats> stats;
    if (res) {
      // As cellsat_plan plan does: a plan counts only once the verifier accepts it.
      cellsat::VerifyReport report = cellsat::verify(p, *res.plan);
      if (!report.valid()) {
        status = "invalid plan";
        res.message = "the verifier rejects the plan: " + report.violation->message;
      } else {
        stats = res.plan->stats;
      }
    }
    r.times_ms.push_back(ms);
    if (i == 0) {
      r.status = status;
      r.message = res.message;
      r.fallback = res.fallback;
      r.tasks_done = res.tasks_done;
      r.tasks_total = res.tasks_total;
      r.evaluations = res.evaluations;
      r.stats = stats;
    } else if (status != r.status ||
               (stats && r.stats && (stats->motions != r.stats->motions || stats->carries != r.stats->carries))) {
      // The planners are deterministic; only a time limit can make repeats differ.
      r.notes.push_back("repeat " + std::to_string(i + 1) + " differs: " + status +
                        (stats ? ", " + std::to_string(stats->motions) + " motions" : std::string()));
      break;
    }
    if (r.status != "ok" || ms > 1000.0 * a.repeat_below) break;
  }
}

// ---- baseline -------------------------------------------------------------------------

using Key = std::pair<std::string, std::string>;  // case, planner

struct Figures {  // what the baseline keeps of a record: move counts only
  std::optional<std::size_t> carries, group_carries, motions;           // end to end
  std::optional<std::size_t> task_tasks, task_carries, task_group_carries;  // task layer
};

std::optional<std::size_t> get_count(const json& j, const char* key) {
  if (j.is_object() && j.contains(key) && j[key].is_number_unsigned()) return j[key].get<std::size_t>();
  return std::nullopt;
}

bool read_baseline(const std::string& path, std::map<Key, Figures>& out, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = path + ": cannot read the baseline (use --no-baseline, or --update-baseline to write one)";
    return false;
  }
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    error = path + ": not JSON: " + e.what();
    return false;
  }
  if (!j.is_object() || j.value("format", "") != "cellsat-bench-baseline" || !j["records"].is_array()) {
    error = path + ": not a cellsat-bench-baseline file (format, records)";
    return false;
  }
  for (const json& r : j["records"]) {
    if (!r.is_object() || !r["case"].is_string() || !r["planner"].is_string()) {
      error = path + ": a record without 'case' and 'planner'";
      return false;
    }
    Figures f;
    f.carries = get_count(r, "carries");
    f.group_carries = get_count(r, "group_carries");
    f.motions = get_count(r, "motions");
    if (r.contains("tasks")) {
      f.task_tasks = get_count(r["tasks"], "tasks");
      f.task_carries = get_count(r["tasks"], "carries");
      f.task_group_carries = get_count(r["tasks"], "group_carries");
    }
    out[{r["case"].get<std::string>(), r["planner"].get<std::string>()}] = f;
  }
  return true;
}

Figures figures_of(const Record& r) {
  Figures f;
  if (r.stats) {
    f.carries = r.stats->carries;
    f.group_carries = r.stats->group_carries;
    f.motions = r.stats->motions;
  }
  if (r.tasks.ok) {
    f.task_tasks = r.tasks.stats.tasks;
    f.task_carries = r.tasks.stats.carries;
    f.task_group_carries = r.tasks.stats.group_carries;
  }
  return f;
}

// Compares one figure: more is a regression, fewer an improvement; absent now (the run
// did not finish, say under its time limit) is not compared, since that depends on speed.
void compare(const char* what, std::optional<std::size_t> base, std::optional<std::size_t> now, Record& r,
             bool& worse, bool& better, bool& compared) {
  if (!base || !now) return;
  compared = true;
  if (*now > *base) {
    worse = true;
    r.notes.push_back(std::string(what) + " " + std::to_string(*base) + " -> " + std::to_string(*now));
  } else if (*now < *base) {
    better = true;
    r.notes.push_back(std::string(what) + " " + std::to_string(*base) + " -> " + std::to_string(*now));
  }
}

void judge(Record& r, const std::map<Key, Figures>& baseline) {
  auto it = baseline.find({r.c->name, r.planner});
  if (it == baseline.end()) {
    r.verdict = "new";
    return;
  }
  const Figures& b = it->second;
  const Figures now = figures_of(r);
  bool worse = false, better = false, compared = false;
  compare("carries", b.carries, now.carries, r, worse, better, compared);
  compare("group carries", b.group_carries, now.group_carries, r, worse, better, compared);
  compare("motions", b.motions, now.motions, r, worse, better, compared);
  compare("task-layer carries", b.task_carries, now.task_carries, r, worse, better, compared);
  compare("task-layer group carries", b.task_group_carries, now.task_group_carries, r, worse, better, compared);
  compare("task-layer tasks", b.task_tasks, now.task_tasks, r, worse, better, compared);
  // Losing the task plan is deterministic (no time limit there): a regression.
  if (b.task_carries && !r.tasks.ok && has_task_planner(r.planner)) {
    worse = compared = true;
    r.notes.push_back("task layer: no task plan any more (" + r.tasks.failure + ")");
  }
  if (b.motions && r.ran && !r.stats) r.notes.push_back("baseline has a plan; this run has none (" + r.status + ")");
  r.verdict = worse ? "regressed" : better ? "improved" : compared ? "same" : "not compared";
}

// The baseline as --update-baseline writes it: the figures measured now, and, for a figure
// this run did not measure (no plan within the time limit), the old baseline's, so that a
// slow machine does not erase what a faster run established.
std::string baseline_text(const std::vector<Record>& records, const std::map<Key, Figures>& old) {
  json out = {{"format", "cellsat-bench-baseline"}, {"version", 1}, {"date", utc_now()}};
  json list = json::array();
  for (const Record& r : records) {
    Figures f = figures_of(r);
    if (auto it = old.find({r.c->name, r.planner}); it != old.end()) {
      const Figures& o = it->second;
      if (!f.motions) {
        f.carries = o.carries;
        f.group_carries = o.group_carries;
        f.motions = o.motions;
      }
      if (!f.task_carries) {
        f.task_tasks = o.task_tasks;
        f.task_carries = o.task_carries;
        f.task_group_carries = o.task_group_carries;
      }
    }
    json j = {{"case", r.c->name}, {"planner", r.planner}};
    if (f.motions) {
      j["carries"] = *f.carries;
      j["group_carries"] = *f.group_carries;
      j["motions"] = *f.motions;
    }
    if (f.task_carries)
      j["tasks"] = {{"tasks", *f.task_tasks}, {"carries", *f.task_carries}, {"group_carries", *f.task_group_carries}};
    list.push_back(j);
  }
  // Records of cases or planners this run filtered out stay as they were.
  for (const auto& [key, f] : old) {
    bool seen = false;
    for (const Record& r : records) seen = seen || (r.c->name == key.first && r.planner == key.second);
    if (seen) continue;
    json j = {{"case", key.first}, {"planner", key.second}};
    if (f.motions) {
      j["carries"] = *f.carries;
      j["group_carries"] = f.group_carries.value_or(0);
      j["motions"] = *f.motions;
    }
    if (f.task_carries)
      j["tasks"] = {{"tasks", f.task_tasks.value_or(0)}, {"carries", *f.task_carries},
                    {"group_carries", f.task_group_carries.value_or(0)}};
    list.push_back(j);
  }
  std::stable_sort(list.begin(), list.end(), [](const json& x, const json& y) {
    return std::make_pair(x["case"].get<std::string>(), x["planner"].get<std::string>()) <
           std::make_pair(y["case"].get<std::string>(), y["planner"].get<std::string>());
  });
  out["records"] = list;
  return out.dump(1) + "\n";
}

// ---- output ---------------------------------------------------------------------------

// The --case-time-limit values: {"CASE": S} or {"CASE/PLANNER": S}.
json case_limits_json(const std::map<std::pair<std::string, std::string>, double>& limits) {
  json j = json::object();
  for (const auto& [key, seconds] : limits) j[key.second.empty() ? key.first : key.first + "/" + key.second] = seconds;
  return j;
}

json record_json(const Record& r) {
  json j = {{"case", r.c->name},
            {"file", r.c->file},
            {"cells", r.c->problem.initial.size()},
            {"planner", r.planner},
            {"lower_bound_carries", r.c->lower_bound}};
  if (r.ran) {
    j["time_limit_s"] = r.time_limit;
    j["status"] = r.status;
    j["message"] = r.message;
    j["fallback"] = r.fallback;
    j["tasks_done"] = r.tasks_done;
    j["tasks_total"] = r.tasks_total;
    j["evaluations"] = r.evaluations;
    j["runs"] = r.times_ms.size();
    j["times_ms"] = r.times_ms;
    j["median_ms"] = median(r.times_ms);
  } else {
    j["status"] = "not run";
    j["median_ms"] = nullptr;
  }
  // DESIGN §5's stats, null without a verified plan.
  for (const char* k : {"motions", "carries", "crawls", "group_carries", "cells_moved", "min_clearance", "duration_s",
                        "time_ms"})
    j[k] = nullptr;
  if (r.stats) {
    const cellsat::PlanStats& s = *r.stats;
    j["motions"] = s.motions;
    j["carries"] = s.carries;
    j["crawls"] = s.crawls;
    j["group_carries"] = s.group_carries;
    j["cells_moved"] = s.cells_moved;
    j["min_clearance"] = s.min_clearance;
    j["duration_s"] = s.duration_s;
    j["time_ms"] = {{"task", s.time_ms.task}, {"path", s.time_ms.path}, {"joint", s.time_ms.joint},
                    {"total", s.time_ms.total}};
  }
  json t = {{"status", r.tasks.ok ? "ok" : "failed"}, {"median_ms", r.tasks.median_ms}};
  if (r.tasks.ok) {
    const cellsat::TaskStats& s = r.tasks.stats;
    t["tasks"] = s.tasks;
    t["carries"] = s.carries;
    t["group_carries"] = s.group_carries;
    t["cells_moved"] = s.cells_moved;
    t["cell_moves"] = s.cell_moves;
    t["lower_bound_carries"] = s.lower_bound_carries;
  } else {
    t["message"] = r.tasks.failure;
  }
  j["tasks"] = t;
  j["baseline"] = {{"verdict", r.verdict}, {"notes", r.notes}};
  return j;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

void print_table(std::ostream& out, const std::vector<Record>& records) {
  const std::vector<std::string> head = {"case",    "cells", "planner", "status",  "carries", "crawls",
                                         "groups",  "motions", "lb",    "dur_s",   "median_s", "|", "tasks",
                                         "t_carries", "t_groups", "t_ms", "baseline"};
  std::vector<std::vector<std::string>> rows;
  for (const Record& r : records) {
    const auto n = [](std::size_t v) { return std::to_string(v); };
    std::vector<std::string> row = {r.c->name, n(r.c->problem.initial.size()), r.planner, r.ran ? r.status : "-"};
    if (r.stats) {
      row.insert(row.end(), {n(r.stats->carries), n(r.stats->crawls), n(r.stats->group_carries),
                             n(r.stats->motions)});
    } else {
      row.insert(row.end(), {"-", "-", "-", "-"});
    }
    row.push_back(n(r.c->lower_bound));
    row.push_back(r.stats ? fixed(r.stats->duration_s, 1) : "-");
    row.push_back(r.ran ? fixed(median(r.times_ms) / 1000.0, 1) : "-");
    if (r.tasks.ok) {
      row.insert(row.end(), {"|", n(r.tasks.stats.tasks), n(r.tasks.stats.carries), n(r.tasks.stats.group_carries),
                             fixed(r.tasks.median_ms, 1)});
    } else {
      row.insert(row.end(), {"|", "failed", "-", "-", fixed(r.tasks.median_ms, 1)});
    }
    row.push_back(r.verdict);
    rows.push_back(row);
  }
  std::vector<std::size_t> width(head.size());
  for (std::size_t i = 0; i < head.size(); ++i) width[i] = head[i].size();
  for (const auto& row : rows)
    for (std::size_t i = 0; i < row.size(); ++i) width[i] = std::max(width[i], row[i].size());
  const auto line = [&](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      // Names and words left, numbers right.
      const bool left = i == 0 || i == 2 || i == 3 || i == 11 || i == row.size() - 1;
      out << (left ? std::left : std::right) << std::setw(static_cast<int>(width[i])) << row[i]
          << (i + 1 < row.size() ? "  " : "\n");
    }
  };
  line(head);
  for (const auto& row : rows) line(row);
}

// "CASE=S" or "CASE/PLANNER=S" (PLANNER one of cellsat::planner_names(); otherwise the
// slash belongs to the case's name) into `out`; false when malformed.
bool parse_case_limit(const std::string& arg, std::map<std::pair<std::string, std::string>, double>& out) {
  const auto eq = arg.rfind('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size()) return false;
  std::string name = arg.substr(0, eq), planner;
  if (const auto slash = name.rfind('/'); slash != std::string::npos) {
    const auto names = cellsat::planner_names();
    const std::string tail = name.substr(slash + 1);
    if (std::find(names.begin(), names.end(), tail) != names.end()) {
      planner = tail;
      name.erase(slash);
    }
  }
  const std::string value = arg.substr(eq + 1);
  char* end = nullptr;
  const double seconds = std::strtod(value.c_str(), &end);
  if (name.empty() || end != value.c_str() + value.size() || !(seconds >= 0.0) || !std::isfinite(seconds)) return false;
  out[{name, planner}] = seconds;
  return true;
}

int bench(const BenchArgs& a) {
  const std::string dir = suite_dir(a.suite);
  std::vector<std::string> planners = a.planners;
  if (planners.empty())
    for (auto name : cellsat::planner_names()) planners.emplace_back(name);
  for (const std::string& p : planners) {
    const auto names = cellsat::planner_names();
    if (std::find(names.begin(), names.end(), p) == names.end()) {
      std::cerr << "cellsat_bench: unknown planner '" << p << "'\n";
      return kBadInput;
    }
  }
  std::optional<std::regex> filter;
  if (!a.cases.empty()) {
    try {
      filter.emplace(a.cases, std::regex::ECMAScript);
    } catch (const std::regex_error& e) {
      std::cerr << "cellsat_bench: --cases '" << a.cases << "': not a regular expression: " << e.what() << "\n";
      return kBadInput;
    }
  }
  std::vector<Case> cases;
  std::string error;
  if (!load_suite(dir, cases, error)) {
    std::cerr << error << "\n";
    return kBadInput;
  }
  const std::string baseline_path = a.baseline.empty() ? (fs::path(dir) / "baseline.json").string() : a.baseline;
  std::map<Key, Figures> baseline;
  const bool use_baseline = !a.no_baseline && (fs::exists(baseline_path) || !a.update_baseline);
  if (use_baseline && !read_baseline(baseline_path, baseline, error)) {
    std::cerr << error << "\n";
    return kBadInput;
  }
  // A case limit must name a case of the suite: a typo would otherwise leave the run at
  // --time-limit without a word. (Its planner, if any, is one: parse_case_limit took a
  // slash before anything else as part of the case's name.)
  for (const auto& [key, seconds] : a.case_limits) {
    if (std::none_of(cases.begin(), cases.end(), [&](const Case& c) { return c.name == key.first; })) {
      std::cerr << "cellsat_bench: --case-time-limit " << key.first << (key.second.empty() ? "" : "/" + key.second)
                << ": no case '" << key.first << "' in " << dir << "\n";
      return kBadInput;
    }
  }
  std::vector<Record> records;
  for (const Case& c : cases) {
    if (filter && !std::regex_search(c.name, *filter)) continue;
    for (const std::string& p : planners) {
      Record r;
      r.c = &c;
      r.planner = p;
      r.time_limit = a.time_limit;
      if (auto it = a.case_limits.find({c.name, p}); it != a.case_limits.end()) r.time_limit = it->second;
      else if (auto any = a.case_limits.find({c.name, ""}); any != a.case_limits.end()) r.time_limit = any->second;
      records.push_back(std::move(r));
    }
  }
  if (records.empty()) {
    std::cerr << "cellsat_bench: --cases '" << a.cases << "' matches no case of " << dir << "\n";
    return kBadInput;
  }
  const std::string machine_cpu = cpu_model();
  const unsigned threads = std::thread::hardware_concurrency();
  std::cerr << "cellsat_bench: " << records.size() << " runs (" << records.size() / planners.size() << " cases x "
            << planners.size() << " planners) from " << dir << ", time limit " << a.time_limit << " s, "
            << a.repeats << " repeats below " << a.repeat_below << " s, " << a.jobs << " job(s)\n";

  const auto t0 = std::chrono::steady_clock::now();
  std::atomic<std::size_t> next{0};
  std::size_t finished = 0;
  std::mutex mutex;
  const auto worker = [&] {
    for (std::size_t i; (i = next++) < records.size();) {
      Record& r = records[i];
      run(r, a);
      std::lock_guard<std::mutex> lock(mutex);
      std::ostringstream line;
      line << "[" << ++finished << "/" << records.size() << "] " << r.c->name << " " << r.planner << ": task layer "
           << (r.tasks.ok ? std::to_string(r.tasks.stats.tasks) + " tasks" : "failed") << " ("
           << fixed(r.tasks.median_ms, 1) << " ms)";
      if (r.ran) {
        line << "; " << r.status << " (" << fixed(median(r.times_ms) / 1000.0, 1) << " s)";
        if (r.stats) line << ", " << r.stats->motions << " motions";
        else if (!r.message.empty()) line << ": " << r.message.substr(0, 160);
      }
      std::cerr << line.str() << "\n";
    }
  };
  const unsigned jobs = std::max(1u, std::min<unsigned>(a.jobs ? a.jobs : std::max(1u, threads),
                                                        static_cast<unsigned>(records.size())));
  std::vector<std::thread> pool;
  for (unsigned i = 1; i < jobs; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  const double wall_s = ms_since(t0) / 1000.0;

  std::size_t regressed = 0, improved = 0;
  for (Record& r : records) {
    if (use_baseline) judge(r, baseline);
    else r.verdict = "-";
    regressed += r.verdict == "regressed";
    improved += r.verdict == "improved";
  }

  print_table(std::cout, records);
  std::cout << "\n" << records.size() << " runs in " << fixed(wall_s, 1) << " s on " << threads
            << " hardware threads" << (machine_cpu.empty() ? "" : " (" + machine_cpu + ")") << "; time limit "
            << a.time_limit << " s per run end to end";
  for (const auto& [key, seconds] : a.case_limits)
    std::cout << ", " << key.first << (key.second.empty() ? "" : " " + key.second) << " " << seconds << " s";
  std::size_t ok = 0;
  for (const Record& r : records) ok += r.status == "ok";
  if (!a.task_only) std::cout << "; " << ok << " planned end to end and verified";
  std::cout << "\n";
  for (const Record& r : records)
    if (r.verdict == "regressed" || r.verdict == "improved" || !r.notes.empty()) {
      std::cout << "  " << r.c->name << " " << r.planner << ": " << r.verdict;
      for (const std::string& n : r.notes) std::cout << "; " << n;
      std::cout << "\n";
    }
  if (use_baseline)
    std::cout << "baseline " << baseline_path << ": " << regressed << " regressed, " << improved << " improved\n";

  if (!a.json_out.empty()) {
    json out = {{"format", "cellsat-bench"},
                {"version", 1},
                {"date", utc_now()},
                {"machine", {{"hardware_threads", threads}, {"cpu", machine_cpu}}},
                {"suite", dir},
                {"options",
                 {{"time_limit_s", a.time_limit},
                  {"case_time_limits", case_limits_json(a.case_limits)},
                  {"repeats", a.repeats},
                  {"repeat_below_s", a.repeat_below},
                  {"jobs", jobs},
                  {"seed", a.seed},
                  {"task_only", a.task_only}}},
                {"wall_s", wall_s},
                {"baseline", use_baseline ? json(baseline_path) : json(nullptr)},
                {"regressed", regressed},
                {"improved", improved}};
    json list = json::array();
    for (const Record& r : records) list.push_back(record_json(r));
    out["records"] = list;
    if (auto err = cellsat::io::write_text_atomically(a.json_out, out.dump(1) + "\n", "the benchmark results")) {
      std::cerr << err->to_string() << "\n";
      return kBadInput;
    }
  }
  if (a.update_baseline) {
    if (auto err = cellsat::io::write_text_atomically(baseline_path, baseline_text(records, baseline), "the baseline")) {
      std::cerr << err->to_string() << "\n";
      return kBadInput;
    }
    std::cout << "baseline " << baseline_path << " updated\n";
  }
  // A plan the verifier rejects, or an internal error, is a bug of cellsat, not data.
  std::size_t bugs = 0;
  for (const Record& r : records) bugs += r.status == "invalid plan" || r.status == "internal";
  if (bugs) {
    std::cerr << "cellsat_bench: " << bugs << " run(s) ended in an invalid plan or an internal error (please report)\n";
    return kInternalError;
  }
  if (a.update_baseline) return kOk;
  return regressed ? kRegression : kOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cellsat_bench: runs every planner over the benchmark suite and compares move counts with its baseline"};
  BenchArgs a;
  app.add_option("--suite", a.suite, "Directory of problems (default: data/bench)");
  app.add_option("--json", a.json_out, "Write one record per case and planner as JSON");
  app.add_option("--planner", a.planners, "Only this planner (repeatable; default: every planner)");
  app.add_option("--cases,--filter", a.cases, "Only the cases whose name matches this regular expression");
  app.add_option("--time-limit", a.time_limit, "Seconds of planning per run end to end (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--case-time-limit", a.case_limit_args,
                 "CASE[/PLANNER]=S: this case's runs (of this planner) get S seconds instead (repeatable)");
  app.add_option("--repeats", a.repeats, "Runs per case and planner, of those that finish ok quickly")
      ->check(CLI::Range(1u, 1000u))
      ->capture_default_str();
  app.add_option("--repeat-below", a.repeat_below, "Only runs that finish ok within this many seconds are repeated")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("-j,--jobs", a.jobs, "Runs at once (0: one per hardware thread; timings are cleaner with 1)")
      ->capture_default_str();
  app.add_option("--seed", a.seed, "Seed of every plan")->capture_default_str();
  app.add_flag("--task-only", a.task_only, "Only the task layer (seconds, even for 1,024 cells)");
  app.add_flag("--held-landings", a.held_landings,
               "Direct planner: hold_on_landing and choose_targets (docs/planners.md); the baseline is the default's");
  app.add_option("--baseline", a.baseline, "Baseline of move counts (default: SUITE/baseline.json)");
  app.add_flag("--no-baseline", a.no_baseline, "Compare with no baseline");
  app.add_flag("--update-baseline", a.update_baseline, "Write this run's move counts into the baseline");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kOk : kBadInput;
  }
  if (a.held_landings && a.update_baseline) {
    std::cerr << "cellsat_bench: --held-landings and --update-baseline: the baseline holds the default planners' counts\n";
    return kBadInput;
  }
  if (a.no_baseline && a.update_baseline) {
    std::cerr << "cellsat_bench: --no-baseline and --update-baseline contradict each other\n";
    return kBadInput;
  }
  for (const std::string& arg : a.case_limit_args) {
    if (!parse_case_limit(arg, a.case_limits)) {
      std::cerr << "cellsat_bench: --case-time-limit '" << arg
                << "': expected CASE=SECONDS or CASE/PLANNER=SECONDS, seconds a number >= 0\n";
      return kBadInput;
    }
  }
  try {
    return bench(a);
  } catch (const std::exception& e) {
    // The library does not throw; this is the last guard against a crash.
    std::cerr << "cellsat_bench: internal error (please report): " << e.what() << "\n";
    return kInternalError;
  }
}
