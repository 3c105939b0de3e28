// cellsat_plan batch (docs/batch.md): a study's problems, planned in parallel threads,
// each plan verified like `plan` does, one summary row per problem in the order of the
// sorted problem list, so that the same input gives the same summary for any --jobs
// (apart from the timing columns). One problem that fails is its row, not the end of
// the batch. Printing happens on the main thread only; workers just fill their rows.
#include "batch.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cellsat/io.hpp"
#include "cellsat/planner.hpp"
#include "cellsat/verify.hpp"
#include "exit_status.hpp"

namespace cellsat_plan {

namespace {

namespace fs = std::filesystem;
using namespace cellsat;
using Clock = std::chrono::steady_clock;

constexpr int kSomeFailed = kInvalid;

// Row statuses of the batch's own, beside PlanStatus's words ("ok", "no route", ...).
constexpr const char* kBadInputStatus = "bad input";
constexpr const char* kInvalidPlanStatus = "invalid plan";
constexpr const char* kWriteFailedStatus = "write failed";
constexpr const char* kInternalStatus = "internal error";

io::Diagnostic error_at(const std::string& file, int line, int column, std::string message) {
  io::Diagnostic d;
  d.file = file;
  d.line = line;
  d.column = column;
  d.message = std::move(message);
  return d;
}

// ---- the problem list -------------------------------------------------------------------

// One problem of the study: `key` names it in the summary (its path relative to the
// directory or manifest, '/'-separated) and orders the list; `path` opens it.
struct Entry {
  std::string key, path;
};

struct Listing {
  std::vector<Entry> problems;
  std::optional<io::Diagnostic> error;  // the directory or manifest itself is bad
  std::vector<std::string> skipped;     // YAML files of a directory that are not problems
};

bool is_yaml(const fs::path& p) {
  const std::string ext = p.extension().string();
  return ext == ".yaml" || ext == ".yml";
}

bool mentions_problem_format(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str().find("cellsat-problem") != std::string::npos;
}

// Every *.yaml / *.yml file at or below `dir` whose format is cellsat-problem; hidden
// files and directories (a leading '.') are skipped, symlinked directories not followed.
// A YAML file whose format cannot be read but which mentions cellsat-problem is a broken
// problem, listed so that its row says what is wrong; other unreadable ones are skipped
// with a note.
Listing list_directory(const std::string& dir) {
  Listing out;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
  if (ec) {
    out.error = error_at(dir, 0, 0, "cannot read the directory: " + ec.message());
    return out;
  }
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    const fs::path& p = it->path();
    const bool hidden = p.filename().string().rfind('.', 0) == 0;
    if (hidden) {
      if (it->is_directory(ec)) it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file(ec) || !is_yaml(p)) continue;
    const std::string path = p.string();
    const auto kind = io::detect_kind(path);
    if (kind ? *kind != io::FileKind::problem : !mentions_problem_format(path)) {
      if (!kind) out.skipped.push_back(kind.error.to_string() + " (skipped: not a problem file)");
      continue;
    }
    out.problems.push_back({p.lexically_relative(dir).generic_string(), path});
  }
  if (ec) {
    out.error = error_at(dir, 0, 0, "cannot read the directory: " + ec.message());
    return out;
  }
  if (out.problems.empty())
    out.error = error_at(dir, 0, 0, "no problem files (*.yaml or *.yml with format cellsat-problem) in the directory or below");
  return out;
}

// A manifest: one problem path per line, relative to the manifest's directory (or
// absolute); blank lines and lines whose first non-blank character is '#' are ignored;
// leading and trailing blanks are not part of the path.
Listing read_manifest(const std::string& file) {
  Listing out;
  if (io::detect_kind(file)) {
    out.error = error_at(file, 0, 0,
                         "a cellsat file, not a manifest: pass a directory of problems or a text file that lists "
                         "one problem path per line");
    return out;
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    out.error = error_at(file, 0, 0, std::string("cannot read: ") + std::strerror(errno ? errno : ENOENT));
    return out;
  }
  const fs::path base = fs::path(file).parent_path();
  std::map<std::string, int> line_of;  // key -> the line that listed it first
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::size_t last = line.find_last_not_of(" \t");
    const std::string text = line.substr(first, last - first + 1);
    const int column = static_cast<int>(first) + 1;
    const fs::path listed(text);
    const fs::path path = listed.is_absolute() || base.empty() ? listed : base / listed;
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (!fs::exists(st)) {
      out.error = error_at(file, number, column,
                           "no such problem file '" + text + "' (paths are relative to the manifest's directory)");
      return out;
    }
    if (fs::is_directory(st)) {
      out.error = error_at(file, number, column, "'" + text + "' is a directory; a manifest lists problem files");
      return out;
    }
    if (!fs::is_regular_file(st)) {
      out.error = error_at(file, number, column, "'" + text + "' is not a regular file");
      return out;
    }
    const std::string key = listed.lexically_normal().generic_string();
    const auto [at, fresh] = line_of.emplace(key, number);
    if (!fresh) {
      out.error = error_at(file, number, column,
                           "'" + text + "' is listed twice (first on line " + std::to_string(at->second) + ")");
      return out;
    }
    out.problems.push_back({key, path.string()});
  }
  if (in.bad()) {
    out.error = error_at(file, 0, 0, "cannot read the manifest");
    return out;
  }
  if (out.problems.empty()) out.error = error_at(file, 0, 0, "the manifest lists no problem");
  return out;
}

struct Shard {
  std::size_t index = 0, count = 1;
};

std::optional<Shard> parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) return std::nullopt;
  auto number = [](const std::string& s) -> std::optional<std::size_t> {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
    return static_cast<std::size_t>(std::stoul(s));
  };
  const auto i = number(text.substr(0, slash)), n = number(text.substr(slash + 1));
  if (!i || !n || *n == 0 || *i >= *n) return std::nullopt;
  return Shard{*i, *n};
}

// ---- one problem -------------------------------------------------------------------------

struct Row {
  std::string problem, name, planner, status, message, plan_file;
  std::uint64_t seed = 0;
  std::optional<std::size_t> cells, lower_bound;
  std::optional<PlanStats> stats;  // of a plan that passed verification
  std::size_t tasks_done = 0, tasks_total = 0, evaluations = 0;
  bool planned = false;  // load and plan() ran (the task and evaluation counts mean something)
  double wall_ms = 0.0;
  bool internal = false;  // a bug: counts for exit status 3
  bool ok() const { return status == "ok"; }
};

struct RunOptions {
  std::string planner, plans;
  std::uint64_t seed = 1;
  double time_limit = 0.0;
};

// Where --plans puts a problem's plan: its key, extension .json, under the plans
// directory; a key that leaves its tree (absolute, or through "..") stays inside it.
std::string plan_path_for(const std::string& plans_dir, const std::string& key) {
  fs::path rel;
  for (const fs::path& part : fs::path(key).relative_path()) rel /= (part == ".." ? fs::path("_up_") : part);
  rel.replace_extension(".json");
  return (fs::path(plans_dir) / rel).string();
}

Row plan_one(const Entry& e, const RunOptions& o) {
  Row row;
  row.problem = e.key;
  row.planner = o.planner;
  row.seed = o.seed;
  const auto start = Clock::now();
  try {
    const auto problem = io::load_problem(e.path);
    if (!problem) {
      row.status = kBadInputStatus;
      row.message = problem.error.to_string();
    } else {
      row.name = problem->name;
      row.cells = problem->initial.size();
      PlanOptions po;
      po.planner = o.planner;
      po.seed = o.seed;
      po.time_limit_s = o.time_limit;
      const PlanResult r = plan(*problem, po);
      row.planned = true;
      row.tasks_done = r.tasks_done;
      row.tasks_total = r.tasks_total;
      row.evaluations = r.evaluations;
      if (!r) {
        row.status = std::string(to_string(r.status));
        row.message = r.message;
        row.internal = r.status == PlanStatus::internal;
        if (r.status != PlanStatus::invalid_problem) row.lower_bound = lower_bound_carries(*problem).carries;
      } else {
        row.lower_bound = r.plan->stats.lower_bound_carries;
        // Only a plan the verifier accepts counts (and is written), as with `plan`.
        const VerifyReport report = verify(*problem, *r.plan);
        if (!report) {
          const Violation& v = *report.violation;
          row.status = kInvalidPlanStatus;
          row.message = "internal error (please report): the planned plan fails verification at step " +
                        std::to_string(v.step) + ": " + std::string(to_string(v.invariant)) + ": " + v.message;
          row.internal = true;
        } else {
          row.stats = r.plan->stats;
          row.status = "ok";
          if (!o.plans.empty()) {
            const std::string out = plan_path_for(o.plans, e.key);
            std::error_code ec;
            fs::create_directories(fs::path(out).parent_path(), ec);
            if (auto d = io::write_plan(out, *r.plan)) {
              row.status = kWriteFailedStatus;
              row.message = d->to_string();
            } else {
              row.plan_file = out;
            }
          }
        }
      }
    }
  } catch (const std::exception& ex) {
    row.status = kInternalStatus;
    row.message = std::string("internal error (please report): ") + ex.what();
    row.internal = true;
  }
  row.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  return row;
}

// ---- the summary -------------------------------------------------------------------------

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// The columns, in order; the timing ones (time_*, wall_ms) are the only ones that differ
// between two runs of the same batch.
const std::vector<std::string>& columns() {
  static const std::vector<std::string> c = {
      "problem",       "name",         "cells",        "planner",       "seed",
      "status",        "carries",      "group_carries", "crawls",       "motions",
      "cells_moved",   "lower_bound_carries", "min_clearance", "duration_s", "tasks_done",
      "tasks_total",   "evaluations",  "plan_file",    "time_task_ms",  "time_path_ms",
      "time_joint_ms", "time_total_ms", "wall_ms",     "message"};
  return c;
}

// One record as (column, value) in column order: text for CSV, JSON values alike, with
// an absent value empty (CSV) or null (JSON).
nlohmann::ordered_json record(const Row& r) {
  using J = nlohmann::ordered_json;
  auto opt = [](const std::optional<std::size_t>& v) { return v ? J(*v) : J(nullptr); };
  const PlanStats* s = r.stats ? &*r.stats : nullptr;
  auto stat = [&](std::size_t PlanStats::*m) { return s ? J(s->*m) : J(nullptr); };
  auto real = [&](double v) { return s ? J(v) : J(nullptr); };
  auto planned = [&](std::size_t v) { return r.planned ? J(v) : J(nullptr); };
  J j;
  j["problem"] = r.problem;
  j["name"] = r.name;
  j["cells"] = opt(r.cells);
  j["planner"] = r.planner;
  j["seed"] = r.seed;
  j["status"] = r.status;
  j["carries"] = stat(&PlanStats::carries);
  j["group_carries"] = stat(&PlanStats::group_carries);
  j["crawls"] = stat(&PlanStats::crawls);
  j["motions"] = stat(&PlanStats::motions);
  j["cells_moved"] = stat(&PlanStats::cells_moved);
  j["lower_bound_carries"] = opt(r.lower_bound);
  j["min_clearance"] = real(s ? s->min_clearance : 0.0);
  j["duration_s"] = real(s ? s->duration_s : 0.0);
  j["tasks_done"] = planned(r.tasks_done);
  j["tasks_total"] = planned(r.tasks_total);
  j["evaluations"] = planned(r.evaluations);
  j["plan_file"] = r.plan_file.empty() ? J(nullptr) : J(r.plan_file);
  j["time_task_ms"] = real(s ? s->time_ms.task : 0.0);
  j["time_path_ms"] = real(s ? s->time_ms.path : 0.0);
  j["time_joint_ms"] = real(s ? s->time_ms.joint : 0.0);
  j["time_total_ms"] = real(s ? s->time_ms.total : 0.0);
  j["wall_ms"] = r.wall_ms;
  j["message"] = r.message;
  return j;
}

// RFC 4180: a field with a comma, a quote or a line break is quoted, its quotes doubled.
std::string csv_field(const std::string& v) {
  if (v.find_first_of(",\"\r\n") == std::string::npos) return v;
  std::string out = "\"";
  for (char c : v) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csv_value(const std::string& column, const nlohmann::ordered_json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return csv_field(v.get<std::string>());
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (column == "min_clearance") return fixed(d, 4);
    if (column == "duration_s") return fixed(d, 3);
    return fixed(d, 1);  // milliseconds
  }
  return v.dump();
}

std::string to_csv(const std::vector<Row>& rows) {
  std::string out;
  for (const std::string& c : columns()) out += (c == columns().front() ? "" : ",") + c;
  out += "\n";
  for (const Row& r : rows) {
    const auto j = record(r);
    bool first = true;
    for (const std::string& c : columns()) {
      out += (first ? "" : ",") + csv_value(c, j.at(c));
      first = false;
    }
    out += "\n";
  }
  return out;
}

std::string to_json(const std::vector<Row>& rows, const BatchArgs& a, const Shard& shard, std::size_t listed) {
  nlohmann::ordered_json j;
  j["format"] = "cellsat-batch";
  j["version"] = 1;
  j["source"] = a.source;
  j["planner"] = a.planner;
  j["seed"] = a.seed;
  j["time_limit_s"] = a.time_limit;
  j["shard"] = {{"index", shard.index}, {"count", shard.count}};
  j["problems_listed"] = listed;
  j["records"] = nlohmann::ordered_json::array();
  for (const Row& r : rows) j["records"].push_back(record(r));
  return j.dump(2) + "\n";
}

// Before hours of planning: can the summary be written there at all?
std::optional<io::Diagnostic> check_writable(const std::string& path) {
  const fs::path target(path);
  std::error_code ec;
  if (target.filename().empty() || fs::is_directory(target, ec))
    return error_at(path, 0, 0, "cannot write the summary: the path names a directory, not a file");
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir, ec)) return error_at(path, 0, 0, "cannot write the summary: no directory " + dir.string());
  if (::access(dir.c_str(), W_OK | X_OK) != 0) return error_at(path, 0, 0, std::string("cannot write the summary: ") + std::strerror(errno));
  return std::nullopt;
}

// ---- progress on stderr ------------------------------------------------------------------

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  return s;
}

std::string clock_text(double seconds) {
  const long s = static_cast<long>(seconds);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

// A live bar on a terminal (finished failures printed above it); on anything else one
// plain line per finished problem, in completion order.
class Progress {
 public:
  Progress(std::size_t total) : total_(total), tty_(::isatty(STDERR_FILENO) == 1), start_(Clock::now()) {}

  void finished(const Row& r, std::size_t running) {
    ++done_;
    if (!r.ok()) ++failed_;
    last_ = r.problem;
    std::string line = "[" + std::to_string(done_) + "/" + std::to_string(total_) + "] " + r.problem + ": " + r.status +
                       " (" + fixed(r.wall_ms / 1000.0, 1) + " s)";
    if (r.stats)
      line += ", " + std::to_string(r.stats->motions) + " motions: " + std::to_string(r.stats->carries) + " carries, " +
              std::to_string(r.stats->group_carries) + " group carries, " + std::to_string(r.stats->crawls) + " crawls";
    if (!r.message.empty()) line += ": " + one_line(r.message);
    if (!tty_) {
      std::cerr << line << "\n" << std::flush;
      return;
    }
    if (!r.ok()) std::cerr << "\r\033[K" << line << "\n";
    bar(running);
  }

  void bar(std::size_t running) {
    if (!tty_) return;
    constexpr std::size_t width = 24;
    const std::size_t filled = total_ ? done_ * width / total_ : width;
    std::string line = "batch [" + std::string(filled, '#') + std::string(width - filled, '.') + "] " +
                       std::to_string(done_) + "/" + std::to_string(total_) + ", " + std::to_string(failed_) +
                       " failed, " + std::to_string(running) + " running, " + clock_text(elapsed()) +
                       (last_.empty() ? "" : "  " + last_);
    winsize ws{};
    if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 1 && line.size() >= ws.ws_col)
      line.resize(ws.ws_col - 1);
    std::cerr << "\r" << line << "\033[K" << std::flush;
  }

  void close() {
    if (tty_) std::cerr << "\r\033[K" << std::flush;
  }

  bool live() const { return tty_; }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  std::size_t total_, done_ = 0, failed_ = 0;
  bool tty_;
  Clock::time_point start_;
  std::string last_;
};

// Plans every entry on `jobs` threads; rows[i] is entries[i]'s.
std::vector<Row> run(const std::vector<Entry>& entries, const RunOptions& o, unsigned jobs, Progress& progress) {
  std::vector<Row> rows(entries.size());
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::size_t> finished;  // indices not yet reported, under m
  std::size_t running = 0;            // under m
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i; (i = next++) < entries.size();) {
      {
        std::lock_guard<std::mutex> lock(m);
        ++running;
      }
      Row r = plan_one(entries[i], o);
      {
        std::lock_guard<std::mutex> lock(m);
        rows[i] = std::move(r);
        finished.push_back(i);
        --running;
      }
      cv.notify_one();
    }
  };
  std::vector<std::thread> threads;
  for (unsigned k = 0; k < jobs && k < entries.size(); ++k) {
    try {
      threads.emplace_back(work);
    } catch (const std::system_error&) {
      break;  // fewer threads than asked: the ones there are do the rest
    }
  }
  if (threads.empty()) work();
  std::size_t reported = 0;
  while (reported < entries.size()) {
    std::vector<std::size_t> batch;
    std::size_t now_running = 0;
    {
      std::unique_lock<std::mutex> lock(m);
      cv.wait_for(lock, std::chrono::milliseconds(progress.live() ? 250 : 2000), [&] { return !finished.empty(); });
      batch.swap(finished);
      now_running = running;
    }
    // Rows listed in `finished` are complete and no longer touched by any worker.
    for (std::size_t i : batch) progress.finished(rows[i], now_running);
    if (batch.empty()) progress.bar(now_running);
    reported += batch.size();
  }
  for (std::thread& t : threads) t.join();
  progress.close();
  return rows;
}

}  // namespace

CLI::App* add_batch_command(CLI::App& app, BatchArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "batch", "Plan every problem of a directory or manifest in parallel; one summary row per problem (docs/batch.md)");
  cmd->add_option("DIR_OR_MANIFEST", a.source,
                  "A directory (its *.yaml problems, recursively) or a manifest (one problem path per line)")
      ->required();
  cmd->add_option("-o,--output", a.csv, "The summary to write (CSV)");
  cmd->add_option("--json", a.json, "Also (or instead) write the summary as JSON");
  cmd->add_option("--plans", a.plans, "Write each verified plan under this directory (PROBLEM path, .json)");
  std::vector<std::string> planners;
  for (std::string_view p : planner_names()) planners.emplace_back(p);
  cmd->add_option("--planner", a.planner, "The planner: direct or paper")
      ->check(CLI::IsMember(planners))
      ->capture_default_str();
  cmd->add_option("--seed", a.seed, "Seed of the random choices (the same for every problem)")->capture_default_str();
  cmd->add_option("--time-limit", a.time_limit, "Seconds of planning per problem at most (0: no limit)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("-j,--jobs", a.jobs, "Problems planned at once (0: one per hardware thread)")->capture_default_str();
  cmd->add_option("--shard", a.shard, "I/N: plan only the problems whose index in the sorted list is I modulo N")
      ->check(CLI::Validator(
          [](std::string& s) { return parse_shard(s) ? std::string() : "expected I/N with 0 <= I < N, found '" + s + "'"; },
          "I/N"));
  return cmd;
}

int batch_command(const BatchArgs& a) {
  if (a.csv.empty() && a.json.empty()) {
    std::cerr << "cellsat_plan batch: nothing to write: give -o SUMMARY.csv, --json SUMMARY.json or both\n";
    return kBadInput;
  }
  if (!a.csv.empty() && a.csv == a.json) {
    std::cerr << "cellsat_plan batch: -o and --json name the same file " << a.csv << "\n";
    return kBadInput;
  }
  for (const std::string* out : {&a.csv, &a.json})
    if (!out->empty())
      if (auto d = check_writable(*out)) {
        std::cerr << d->to_string() << "\n";
        return kBadInput;
      }
  if (!a.plans.empty()) {
    std::error_code ec;
    fs::create_directories(a.plans, ec);
    if (!fs::is_directory(a.plans, ec)) {
      std::cerr << a.plans << ": cannot create the plans directory" << (ec ? ": " + ec.message() : "") << "\n";
      return kBadInput;
    }
  }
  const Shard shard = a.shard.empty() ? Shard{} : *parse_shard(a.shard);

  std::error_code ec;
  const bool is_dir = fs::is_directory(a.source, ec);
  if (!is_dir && !fs::exists(a.source, ec)) {
    std::cerr << a.source << ": no such directory or manifest\n";
    return kBadInput;
  }
  Listing listing = is_dir ? list_directory(a.source) : read_manifest(a.source);
  for (const std::string& note : listing.skipped) std::cerr << note << "\n";
  if (listing.error) {
    std::cerr << listing.error->to_string() << "\n";
    return kBadInput;
  }
  std::sort(listing.problems.begin(), listing.problems.end(),
            [](const Entry& x, const Entry& y) { return x.key < y.key; });
  std::vector<Entry> mine;
  for (std::size_t i = 0; i < listing.problems.size(); ++i)
    if (i % shard.count == shard.index) mine.push_back(listing.problems[i]);

  unsigned jobs = a.jobs ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  jobs = static_cast<unsigned>(std::min<std::size_t>(jobs, std::max<std::size_t>(mine.size(), 1)));
  std::cerr << "batch: " << mine.size() << " problem" << (mine.size() == 1 ? "" : "s");
  if (shard.count > 1) std::cerr << " (shard " << shard.index << "/" << shard.count << " of " << listing.problems.size() << ")";
  std::cerr << ", planner " << a.planner << ", " << jobs << " job" << (jobs == 1 ? "" : "s") << "\n";

  RunOptions o;
  o.planner = a.planner;
  o.plans = a.plans;
  o.seed = a.seed;
  o.time_limit = a.time_limit;
  Progress progress(mine.size());
  const std::vector<Row> rows = run(mine, o, jobs, progress);

  if (!a.json.empty())
    if (auto d = io::write_text_atomically(a.json, to_json(rows, a, shard, listing.problems.size()), "summary")) {
      std::cerr << d->to_string() << "\n";
      return kBadInput;
    }
  if (!a.csv.empty())
    if (auto d = io::write_text_atomically(a.csv, to_csv(rows), "summary")) {
      std::cerr << d->to_string() << "\n";
      return kBadInput;
    }

  std::map<std::string, std::size_t> failures;
  std::size_t ok = 0;
  bool internal = false;
  for (const Row& r : rows) {
    if (r.ok()) ++ok;
    else ++failures[r.status];
    internal = internal || r.internal;
  }
  std::string written = a.csv.empty() ? a.json : a.json.empty() ? a.csv : a.csv + " and " + a.json;
  std::cout << written << ": " << rows.size() << " problem" << (rows.size() == 1 ? "" : "s") << ", " << ok
            << " planned and verified";
  if (ok < rows.size()) {
    std::cout << ", " << rows.size() - ok << " not (";
    bool first = true;
    for (const auto& [status, n] : failures) {
      std::cout << (first ? "" : ", ") << n << " " << status;
      first = false;
    }
    std::cout << ")";
  }
  std::cout << "; " << fixed(progress.elapsed(), 1) << " s\n";
  if (internal) {
    std::cerr << "cellsat_plan batch: internal error (please report): see the rows with status '" << kInternalStatus
              << "' or '" << kInvalidPlanStatus << "'\n";
    return kInternalError;
  }
  return ok == rows.size() ? kOk : kSomeFailed;
}

}  // namespace cellsat_plan
