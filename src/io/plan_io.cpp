// Plan files (DESIGN §5): the cellsat-plan JSON document, read strictly and written
// deterministically.
//
// Reading: nlohmann-json parses the text (the fast path). It knows no positions of
// values, so the schema check below tracks the JSON path of what it looks at; only when
// it finds an error is the text parsed again with yaml-cpp (YAML 1.2 is a superset of
// JSON, and yaml-cpp marks every node) to turn that path into LINE:COL. Syntax errors
// come with nlohmann's byte offset, converted by counting in the text.
//
// Writing: an ordered_json in the schema's key order, laid out by hand: top-level keys
// on their own lines, each step one compact object on its own line. Numbers are
// nlohmann's (shortest round-trip doubles), so the same Plan gives the same bytes.
#include "cellsat/io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "yaml_reader.hpp"

namespace cellsat::io {

namespace {

using detail::did_you_mean;
using detail::join;

using ojson = nlohmann::ordered_json;

// ---- JSON paths ---------------------------------------------------------------------

struct PathElem {
  std::string key;        // an object member, when !is_index
  std::size_t index = 0;  // an array element, when is_index
  bool is_index = false;
};
using JPath = std::vector<PathElem>;

JPath child(const JPath& p, std::string key) {
  JPath out = p;
  out.push_back({std::move(key), 0, false});
  return out;
}
JPath child(const JPath& p, std::size_t index) {
  JPath out = p;
  out.push_back({{}, index, true});
  return out;
}

// "steps[3].joints.q[17]"; the root is "the plan".
std::string path_string(const JPath& p) {
  if (p.empty()) return "the plan";
  std::string s;
  for (const PathElem& e : p) {
    if (e.is_index) {
      s += "[" + std::to_string(e.index) + "]";
    } else {
      if (!s.empty()) s += ".";
      s += e.key;
    }
  }
  return s;
}

// A shape error: what is wrong and where. `at_key` points at the member's key rather
// than its value (unknown and duplicate keys); `occurrence` picks the n-th member of that
// name (duplicates).
struct ShapeError {
  JPath path;
  bool at_key = false;
  int occurrence = 1;
  std::string message;
};

[[noreturn]] void fail(const JPath& path, std::string message, bool at_key = false) {
  throw ShapeError{path, at_key, 1, std::move(message)};
}

// ---- positions ----------------------------------------------------------------------

struct LineCol {
  int line = 1, column = 1;
};

// 1-based line and column of a byte offset, counting in the text (columns in bytes).
LineCol line_col_of_offset(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  LineCol lc;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++lc.line;
      line_start = i + 1;
    }
  }
  lc.column = static_cast<int>(offset - line_start) + 1;
  return lc;
}

// Where the element at `path` is written, from a yaml-cpp parse of the text. When the
// path cannot be followed to its end, the deepest node reached; when yaml-cpp cannot
// parse the text at all, 1:1.
LineCol locate(const std::string& text, const JPath& path, bool at_key, int occurrence) {
  try {
    // Node::operator= assigns into the referenced node; reset() only moves the handle.
    YAML::Node cur;
    cur.reset(YAML::Load(text));
    YAML::Mark mark = cur.Mark();
    for (std::size_t i = 0; i < path.size(); ++i) {
      const PathElem& e = path[i];
      const bool last = i + 1 == path.size();
      if (e.is_index) {
        if (!cur.IsSequence() || e.index >= cur.size()) break;
        const YAML::Node seq = cur;
        cur.reset(seq[e.index]);
        mark = cur.Mark();
        continue;
      }
      if (!cur.IsMap()) break;
      const int wanted = last ? occurrence : 1;
      int seen = 0;
      bool hit = false;
      YAML::Node next;
      for (auto it = cur.begin(); it != cur.end(); ++it) {
        if (!it->first.IsScalar() || it->first.Scalar() != e.key) continue;
        if (++seen < wanted) continue;
        if (last && at_key) {
          mark = it->first.Mark();
        } else {
          mark = it->second.Mark();
          if (it->second.IsNull() && mark.is_null()) mark = it->first.Mark();
        }
        next.reset(it->second);
        hit = true;
        break;
      }
      if (!hit) break;
      cur.reset(next);
    }
    if (mark.is_null() || mark.line < 0 || mark.column < 0) return {};
    return {mark.line + 1, mark.column + 1};
  } catch (...) {
    return {};
  }
}

// Suggestions (did_you_mean, join) are the YAML readers' own: one rule for every file.

// ---- typed reads --------------------------------------------------------------------

std::string found(const ojson& j) {
  switch (j.type()) {
    case ojson::value_t::object: return "an object";
    case ojson::value_t::array: return "an array";
    case ojson::value_t::string: return "the string " + j.dump(-1, ' ', false, ojson::error_handler_t::replace);
    case ojson::value_t::boolean: return j.get<bool>() ? "true" : "false";
    case ojson::value_t::null: return "null";
    default: return "the number " + j.dump();
  }
}

// An object whose keys are all in `known`; every key of `required` present. Unknown keys
// are reported in the document's order, before missing ones.
void check_object(const ojson& j, const JPath& path, const std::vector<std::string>& known,
                  const std::vector<std::string>& required, std::string_view shape = {}) {
  if (!j.is_object())
    fail(path, path_string(path) + " must be an object" + (shape.empty() ? "" : " " + std::string(shape)) +
                   ", found " + found(j));
  for (const auto& item : j.items()) {
    if (std::find(known.begin(), known.end(), item.key()) != known.end()) continue;
    std::string hint = did_you_mean(item.key(), known);
    if (hint.empty()) hint = " (known keys: " + join(known) + ")";
    fail(child(path, item.key()), "unknown key '" + item.key() + "' in " + path_string(path) + hint, true);
  }
  for (const std::string& k : required)
    if (!j.contains(k)) fail(path, "missing '" + k + "' in " + path_string(path));
}

const ojson* member(const ojson& j, const char* key) {
  auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

std::string read_string(const ojson& j, const JPath& path) {
  if (!j.is_string()) fail(path, path_string(path) + " must be a string, found " + found(j));
  return j.get<std::string>();
}

std::string read_id(const ojson& j, const JPath& path) {
  std::string s = read_string(j, path);
  if (s.empty()) fail(path, path_string(path) + " must name a cell, found an empty string");
  return s;
}

std::uint64_t read_uint(const ojson& j, const JPath& path) {
  if (j.is_number_unsigned()) return j.get<std::uint64_t>();
  if (j.is_number_integer()) {
    const std::int64_t v = j.get<std::int64_t>();
    if (v >= 0) return static_cast<std::uint64_t>(v);
  }
  fail(path, path_string(path) + " must be a non-negative integer, found " + found(j));
}

std::size_t read_count(const ojson& j, const JPath& path) {
  const std::uint64_t v = read_uint(j, path);
  if (v > std::numeric_limits<std::size_t>::max()) fail(path, path_string(path) + " is too large");
  return static_cast<std::size_t>(v);
}

std::int64_t read_int32(const ojson& j, const JPath& path) {
  if (j.is_number_integer() || j.is_number_unsigned()) {
    bool ok = false;
    std::int64_t v = 0;
    if (j.is_number_unsigned()) {
      const std::uint64_t u = j.get<std::uint64_t>();
      ok = u <= static_cast<std::uint64_t>(INT32_MAX);
      v = static_cast<std::int64_t>(std::min<std::uint64_t>(u, INT32_MAX));
    } else {
      v = j.get<std::int64_t>();
      ok = v >= INT32_MIN && v <= INT32_MAX;
    }
    if (!ok) fail(path, path_string(path) + " is " + j.dump() + ", which does not fit in a 32-bit integer");
    return v;
  }
  fail(path, path_string(path) + " must be an integer, found " + found(j));
}

double read_number(const ojson& j, const JPath& path) {
  if (!j.is_number()) fail(path, path_string(path) + " must be a number, found " + found(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(path, path_string(path) + " must be a finite number, found " + j.dump());
  return v;
}

Dir read_dir(const ojson& j, const JPath& path) {
  const std::string s = read_string(j, path);
  if (auto d = parse_dir(s)) return *d;
  fail(path, path_string(path) + ": '" + s + "' is not a direction (expected +x, -x, +y, -y, +z or -z)");
}

Site read_site(const ojson& j, const JPath& path) {
  check_object(j, path, {"cell", "face"}, {"cell", "face"}, "{\"cell\": ID, \"face\": DIR}");
  Site s;
  s.cell = read_id(j["cell"], child(path, "cell"));
  s.face = read_dir(j["face"], child(path, "face"));
  return s;
}

// {"z": DIR, "x": DIR}; x may be omitted (the canonical in-face axis of z, DESIGN §1).
Rotation read_orientation(const ojson& j, const JPath& path) {
  check_object(j, path, {"z", "x"}, {"z"}, "{\"z\": DIR, \"x\": DIR}");
  const Dir z = read_dir(j["z"], child(path, "z"));
  if (const ojson* x = member(j, "x")) {
    const Dir xd = read_dir(*x, child(path, "x"));
    if (auto r = Rotation::from_axes(z, xd)) return *r;
    fail(child(path, "x"), path_string(path) + " is not a rotation: x (" + std::string(to_string(xd)) +
                               ") must be perpendicular to z (" + std::string(to_string(z)) + ")");
  }
  return Rotation::from_z(z);
}

Vec3i read_position(const ojson& j, const JPath& path) {
  if (!j.is_array() || j.size() != 3)
    fail(path, path_string(path) + " must be [x, y, z] (3 integers), found " +
                   (j.is_array() ? "an array of " + std::to_string(j.size()) : found(j)));
  Vec3i v;
  v.x = read_int32(j[0], child(path, std::size_t{0}));
  v.y = read_int32(j[1], child(path, std::size_t{1}));
  v.z = read_int32(j[2], child(path, std::size_t{2}));
  return v;
}

const ojson& require_array(const ojson& j, const JPath& path) {
  if (!j.is_array()) fail(path, path_string(path) + " must be an array, found " + found(j));
  return j;
}

JointTrajectory read_joints(const ojson& j, const JPath& path) {
  check_object(j, path, {"t", "q"}, {"t", "q"}, "{\"t\": [...], \"q\": [[5 numbers], ...]}");
  JointTrajectory tr;
  const JPath tp = child(path, "t"), qp = child(path, "q");
  const ojson& t = require_array(j["t"], tp);
  tr.t.reserve(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double v = read_number(t[i], child(tp, i));
    if (i == 0 && v != 0.0)
      fail(child(tp, i), path_string(child(tp, i)) + ": the first time must be 0, found " + t[i].dump());
    if (i > 0 && !(v > tr.t.back()))
      fail(child(tp, i), path_string(child(tp, i)) + ": times must increase strictly, but " + t[i].dump() +
                             " follows " + t[i - 1].dump());
    tr.t.push_back(v);
  }
  const ojson& q = require_array(j["q"], qp);
  tr.q.reserve(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    const JPath rp = child(qp, i);
    const ojson& row = q[i];
    if (!row.is_array() || row.size() != 5)
      fail(rp, path_string(rp) + ": a row of q must hold 5 joint angles (theta1..theta5), found " +
                   (row.is_array() ? std::to_string(row.size()) + (row.size() == 1 ? " number" : " numbers")
                                   : found(row)));
    Joints r;
    for (std::size_t k = 0; k < 5; ++k) r[static_cast<Eigen::Index>(k)] = read_number(row[k], child(rp, k));
    tr.q.push_back(r);
  }
  if (tr.t.size() != tr.q.size())
    fail(qp, path_string(path) + ": t has " + std::to_string(tr.t.size()) + " times but q has " +
                 std::to_string(tr.q.size()) + " rows; they must match");
  if (tr.t.size() < 2)
    fail(tp, path_string(path) + ": a motion needs at least 2 rows (the docked start and end), found " +
                 std::to_string(tr.t.size()));
  return tr;
}

MovedCell read_moved(const ojson& j, const JPath& path) {
  check_object(j, path, {"cell", "at", "orientation"}, {"cell", "at"},
               "{\"cell\": ID, \"at\": [x, y, z], \"orientation\": {\"z\": DIR, \"x\": DIR}}");
  MovedCell m;
  m.cell = read_id(j["cell"], child(path, "cell"));
  m.at = read_position(j["at"], child(path, "at"));
  if (const ojson* o = member(j, "orientation")) m.orientation = read_orientation(*o, child(path, "orientation"));
  return m;
}

Step read_step(const ojson& j, const JPath& path) {
  check_object(j, path, {"op", "base", "from", "to", "moved", "clearance", "joints"},
               {"op", "base", "from", "to", "joints"});
  Step s;
  const JPath op_path = child(path, "op");
  const std::string op = read_string(j["op"], op_path);
  if (auto parsed = parse_step_op(op)) {
    s.op = *parsed;
  } else {
    std::string hint = did_you_mean(op, {"crawl", "carry", "carry_group"});
    fail(op_path, path_string(op_path) + ": unknown op '" + op + "' (expected crawl, carry or carry_group)" + hint);
  }
  s.base = read_site(j["base"], child(path, "base"));
  s.from = read_site(j["from"], child(path, "from"));
  s.to = read_site(j["to"], child(path, "to"));
  const ojson* moved = member(j, "moved");
  if (moved) {
    const JPath mp = child(path, "moved");
    require_array(*moved, mp);
    for (std::size_t i = 0; i < moved->size(); ++i) s.moved.push_back(read_moved((*moved)[i], child(mp, i)));
    if (s.op == StepOp::crawl && !s.moved.empty())
      fail(mp, path_string(mp) + ": a crawl moves no cell, but 'moved' lists " + std::to_string(s.moved.size()));
    if (s.op != StepOp::crawl && s.moved.empty())
      fail(mp, path_string(mp) + ": a " + std::string(to_string(s.op)) + " must list the cells it moves");
  } else if (s.op != StepOp::crawl) {
    fail(path, "missing 'moved' in " + path_string(path) + ": a " + std::string(to_string(s.op)) +
                   " must list the cells it moves and where they land");
  }
  if (const ojson* c = member(j, "clearance")) s.clearance = read_number(*c, child(path, "clearance"));
  s.joints = read_joints(j["joints"], child(path, "joints"));
  return s;
}

PlanStats read_stats(const ojson& j, const JPath& path) {
  const std::vector<std::string> keys = {"cells",         "motions",      "carries",    "crawls",
                                         "group_carries", "cells_moved",  "lower_bound_carries",
                                         "min_clearance", "duration_s",   "time_ms"};
  check_object(j, path, keys, keys);
  PlanStats s;
  s.cells = read_count(j["cells"], child(path, "cells"));
  s.motions = read_count(j["motions"], child(path, "motions"));
  s.carries = read_count(j["carries"], child(path, "carries"));
  s.crawls = read_count(j["crawls"], child(path, "crawls"));
  s.group_carries = read_count(j["group_carries"], child(path, "group_carries"));
  s.cells_moved = read_count(j["cells_moved"], child(path, "cells_moved"));
  s.lower_bound_carries = read_count(j["lower_bound_carries"], child(path, "lower_bound_carries"));
  s.min_clearance = read_number(j["min_clearance"], child(path, "min_clearance"));
  s.duration_s = read_number(j["duration_s"], child(path, "duration_s"));
  const JPath tp = child(path, "time_ms");
  const ojson& t = j["time_ms"];
  check_object(t, tp, {"task", "path", "joint", "total"}, {"task", "path", "joint", "total"});
  s.time_ms.task = read_number(t["task"], child(tp, "task"));
  s.time_ms.path = read_number(t["path"], child(tp, "path"));
  s.time_ms.joint = read_number(t["joint"], child(tp, "joint"));
  s.time_ms.total = read_number(t["total"], child(tp, "total"));
  return s;
}

Plan read_plan(const ojson& root) {
  const JPath top;
  if (!root.is_object()) fail(top, "a plan must be a JSON object, found " + found(root));
  // The header first, so that another kind of file is named as such.
  const ojson* format = member(root, "format");
  if (!format) fail(top, "missing 'format' in the plan: a plan file starts with \"format\": \"cellsat-plan\"");
  const std::string f = read_string(*format, {{"format", 0, false}});
  if (f != "cellsat-plan")
    fail({{"format", 0, false}}, "format is '" + f + "', expected 'cellsat-plan'");
  const ojson* version = member(root, "version");
  if (!version) fail(top, "missing 'version' in the plan");
  if (!version->is_number_integer() && !version->is_number_unsigned())
    fail({{"version", 0, false}}, "version must be the integer 1, found " + found(*version));
  if (*version != 1)
    fail({{"version", 0, false}}, "plan version " + version->dump() + " is not supported (this reader knows version 1)");

  const std::vector<std::string> keys = {"format", "version", "planner", "seed", "placement",
                                         "arm",    "steps",   "stats"};
  check_object(root, top, keys, keys);
  Plan p;
  p.planner = read_string(root["planner"], {{"planner", 0, false}});
  p.seed = read_uint(root["seed"], {{"seed", 0, false}});

  const JPath pp = {{"placement", 0, false}};
  const ojson& placement = root["placement"];
  check_object(placement, pp, {"rotation", "translation"}, {"rotation", "translation"},
               "{\"rotation\": {\"z\": DIR, \"x\": DIR}, \"translation\": [x, y, z]}");
  p.placement.rotation = read_orientation(placement["rotation"], child(pp, "rotation"));
  p.placement.translation = read_position(placement["translation"], child(pp, "translation"));

  const JPath ap = {{"arm", 0, false}};
  const ojson& arm = root["arm"];
  if (!arm.is_array() || arm.size() != 2)
    fail(ap, "arm must be an array of 2 sites (where the two ends are docked), found " +
                 (arm.is_array() ? "an array of " + std::to_string(arm.size()) : found(arm)));
  p.arm[0] = read_site(arm[0], child(ap, std::size_t{0}));
  p.arm[1] = read_site(arm[1], child(ap, std::size_t{1}));

  const JPath sp = {{"steps", 0, false}};
  const ojson& steps = require_array(root["steps"], sp);
  p.steps.reserve(steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) p.steps.push_back(read_step(steps[i], child(sp, i)));

  p.stats = read_stats(root["stats"], {{"stats", 0, false}});
  return p;
}

// ---- duplicate keys -----------------------------------------------------------------

// Follows nlohmann's parse events to know the JSON path of each key, and records the
// first key that repeats within one object.
class DuplicateFinder {
 public:
  bool operator()(int /*depth*/, nlohmann::detail::parse_event_t event, ojson& parsed) {
    using E = nlohmann::detail::parse_event_t;
    switch (event) {
      case E::object_start:
        element();
        stack_.emplace_back(true);
        break;
      case E::array_start:
        element();
        stack_.emplace_back(false);
        break;
      case E::object_end:
      case E::array_end:
        if (!stack_.empty()) stack_.pop_back();
        break;
      case E::key:
        if (!stack_.empty() && parsed.is_string()) {
          Frame& f = stack_.back();
          f.key = parsed.get<std::string>();
          if (++f.seen[f.key] == 2 && !duplicate) {
            JPath parent = path();
            parent.pop_back();
            duplicate = ShapeError{path(), true, 2, "duplicate key '" + f.key + "' in " + path_string(parent)};
          }
        }
        break;
      case E::value:
        element();
        break;
    }
    return true;
  }

  std::optional<ShapeError> duplicate;

 private:
  struct Frame {
    explicit Frame(bool is_object) : object(is_object) {}
    bool object = true;
    std::string key;
    std::size_t next = 0, index = 0;
    std::unordered_map<std::string, int> seen;
  };
  void element() {
    if (!stack_.empty() && !stack_.back().object) stack_.back().index = stack_.back().next++;
  }
  JPath path() const {
    JPath p;
    for (const Frame& f : stack_) p.push_back(f.object ? PathElem{f.key, 0, false} : PathElem{{}, f.index, true});
    return p;
  }
  std::vector<Frame> stack_;
};

Diagnostic at(const std::string& file, LineCol lc, std::string message) {
  Diagnostic d;
  d.file = file;
  d.line = lc.line;
  d.column = lc.column;
  d.message = std::move(message);
  return d;
}

Diagnostic shape_diagnostic(const std::string& text, const std::string& file, const ShapeError& e) {
  const LineCol lc = locate(text, e.path, e.at_key, e.occurrence);
  std::string message = e.message;
  if (e.occurrence > 1) {
    const LineCol first = locate(text, e.path, e.at_key, 1);
    message += " (first at " + std::to_string(first.line) + ":" + std::to_string(first.column) + ")";
  }
  return at(file, lc, std::move(message));
}

// ---- writing ------------------------------------------------------------------------

ojson site_json(const Site& s) {
  ojson j = ojson::object();
  j["cell"] = s.cell;
  j["face"] = std::string(to_string(s.face));
  return j;
}

ojson rotation_json(const Rotation& r) {
  ojson j = ojson::object();
  j["z"] = std::string(to_string(r.z()));
  j["x"] = std::string(to_string(r.x()));
  return j;
}

ojson position_json(Vec3i p) { return ojson::array({p.x, p.y, p.z}); }

ojson step_json(const Step& s) {
  ojson j = ojson::object();
  j["op"] = std::string(to_string(s.op));
  j["base"] = site_json(s.base);
  j["from"] = site_json(s.from);
  j["to"] = site_json(s.to);
  if (s.op != StepOp::crawl || !s.moved.empty()) {
    ojson moved = ojson::array();
    for (const MovedCell& m : s.moved) {
      ojson c = ojson::object();
      c["cell"] = m.cell;
      c["at"] = position_json(m.at);
      c["orientation"] = rotation_json(m.orientation);
      moved.push_back(std::move(c));
    }
    j["moved"] = std::move(moved);
  }
  if (s.clearance) j["clearance"] = *s.clearance;
  ojson t = ojson::array(), q = ojson::array();
  for (double v : s.joints.t) t.push_back(v);
  for (const Joints& row : s.joints.q) q.push_back(ojson::array({row[0], row[1], row[2], row[3], row[4]}));
  ojson joints = ojson::object();
  joints["t"] = std::move(t);
  joints["q"] = std::move(q);
  j["joints"] = std::move(joints);
  return j;
}

ojson stats_json(const PlanStats& s) {
  ojson j = ojson::object();
  j["cells"] = s.cells;
  j["motions"] = s.motions;
  j["carries"] = s.carries;
  j["crawls"] = s.crawls;
  j["group_carries"] = s.group_carries;
  j["cells_moved"] = s.cells_moved;
  j["lower_bound_carries"] = s.lower_bound_carries;
  j["min_clearance"] = s.min_clearance;
  j["duration_s"] = s.duration_s;
  ojson t = ojson::object();
  t["task"] = s.time_ms.task;
  t["path"] = s.time_ms.path;
  t["joint"] = s.time_ms.joint;
  t["total"] = s.time_ms.total;
  j["time_ms"] = std::move(t);
  return j;
}

// One line, with ", " and ": " between items (readable, and still valid JSON and YAML).
void compact(const ojson& j, std::string& out) {
  if (j.is_object()) {
    out += '{';
    bool first = true;
    for (const auto& item : j.items()) {
      if (!first) out += ", ";
      first = false;
      out += ojson(item.key()).dump(-1, ' ', false, ojson::error_handler_t::replace);
      out += ": ";
      compact(item.value(), out);
    }
    out += '}';
  } else if (j.is_array()) {
    out += '[';
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (i) out += ", ";
      compact(j[i], out);
    }
    out += ']';
  } else {
    out += j.dump(-1, ' ', false, ojson::error_handler_t::replace);
  }
}

// The first non-finite number of the plan, named by its JSON path (JSON has no NaN or
// infinity; nlohmann would write null, which no reader accepts).
std::optional<std::string> non_finite(const Plan& plan) {
  auto bad = [](double v) { return !std::isfinite(v); };
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const Step& s = plan.steps[i];
    const std::string sp = "steps[" + std::to_string(i) + "]";
    if (s.clearance && bad(*s.clearance)) return sp + ".clearance";
    for (std::size_t r = 0; r < s.joints.t.size(); ++r)
      if (bad(s.joints.t[r])) return sp + ".joints.t[" + std::to_string(r) + "]";
    for (std::size_t r = 0; r < s.joints.q.size(); ++r)
      if (!s.joints.q[r].allFinite()) return sp + ".joints.q[" + std::to_string(r) + "]";
  }
  const PlanStats& st = plan.stats;
  if (bad(st.min_clearance)) return std::string("stats.min_clearance");
  if (bad(st.duration_s)) return std::string("stats.duration_s");
  if (bad(st.time_ms.task) || bad(st.time_ms.path) || bad(st.time_ms.joint) || bad(st.time_ms.total))
    return std::string("stats.time_ms");
  return std::nullopt;
}

Diagnostic file_error(const std::string& path, std::string message) {
  Diagnostic d;
  d.file = path;
  d.message = std::move(message);
  return d;
}

bool write_all(int fd, const std::string& text) {
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

std::string plan_to_json(const Plan& plan) {
  ojson root = ojson::object();
  root["format"] = "cellsat-plan";
  root["version"] = 1;
  root["planner"] = plan.planner;
  root["seed"] = plan.seed;
  ojson placement = ojson::object();
  placement["rotation"] = rotation_json(plan.placement.rotation);
  placement["translation"] = position_json(plan.placement.translation);
  root["placement"] = std::move(placement);
  root["arm"] = ojson::array({site_json(plan.arm[0]), site_json(plan.arm[1])});
  root["steps"] = ojson::array();  // laid out below, one step a line
  root["stats"] = stats_json(plan.stats);

  std::string out = "{\n";
  std::size_t n = 0;
  for (const auto& item : root.items()) {
    out += "  ";
    out += ojson(item.key()).dump();
    out += ": ";
    if (item.key() == "steps" && !plan.steps.empty()) {
      out += "[\n";
      for (std::size_t i = 0; i < plan.steps.size(); ++i) {
        out += "    ";
        compact(step_json(plan.steps[i]), out);
        out += i + 1 < plan.steps.size() ? ",\n" : "\n";
      }
      out += "  ]";
    } else {
      compact(item.value(), out);
    }
    out += ++n < root.size() ? ",\n" : "\n";
  }
  out += "}\n";
  return out;
}

Loaded<Plan> parse_plan(std::string_view text_view, const std::string& file) {
  Loaded<Plan> out;
  const std::string text(text_view);
  try {
    DuplicateFinder dups;
    ojson root;
    try {
      root = ojson::parse(text, std::ref(dups), /*allow_exceptions=*/true, /*ignore_comments=*/false);
    } catch (const ojson::parse_error& e) {
      // "[json.exception.parse_error.101] parse error at line 1, column 7: syntax error ..."
      std::string what = e.what();
      const std::size_t col = what.find("column ");
      const std::size_t colon = col == std::string::npos ? std::string::npos : what.find(": ", col);
      if (colon != std::string::npos) what = what.substr(colon + 2);
      const std::size_t offset = e.byte > 0 ? e.byte - 1 : 0;
      out.error = at(file, line_col_of_offset(text, offset), "not valid JSON: " + what);
      return out;
    }
    if (dups.duplicate) {
      out.error = shape_diagnostic(text, file, *dups.duplicate);
      return out;
    }
    try {
      out.value = read_plan(root);
    } catch (const ShapeError& e) {
      out.value.reset();
      out.error = shape_diagnostic(text, file, e);
    }
  } catch (const std::exception& e) {
    out.value.reset();
    out.error = at(file, LineCol{}, std::string("cannot read the plan: ") + e.what());
  } catch (...) {
    out.value.reset();
    out.error = at(file, LineCol{}, "cannot read the plan");
  }
  return out;
}

Loaded<Plan> load_plan(const std::string& path) {
  Loaded<Plan> out;
  try {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
      out.error = file_error(path, "cannot read: Is a directory");
      return out;
    }
    errno = 0;
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      out.error = file_error(path, std::string("cannot read: ") + std::strerror(errno ? errno : ENOENT));
      return out;
    }
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (in.bad()) {
      out.error = file_error(path, "cannot read: input/output error");
      return out;
    }
    return parse_plan(buffer.str(), path);
  } catch (const std::exception& e) {
    out.value.reset();
    out.error = file_error(path, std::string("cannot read: ") + e.what());
  }
  return out;
}

std::optional<Diagnostic> write_text_atomically(const std::string& path, const std::string& text,
                                                const std::string& what) {
  const std::string cannot = "cannot write the " + what + ": ";
  try {
    const std::filesystem::path target(path);
    const std::string name = target.filename().string();
    if (name.empty() || name == "." || name == "..") return file_error(path, cannot + "the path names no file");
    std::filesystem::path dir = target.parent_path();
    if (dir.empty()) dir = ".";

    // A fresh temporary in the target's directory (so that rename is atomic), created
    // with O_EXCL so that two writers never share one; mode 0666 minus the umask, like
    // any new file.
    static std::atomic<unsigned> counter{0};
    const auto stamp = static_cast<unsigned long long>(
        std::chrono::steady_clock::now().time_since_epoch().count());
    std::string tmp;
    int fd = -1;
    for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
      tmp = (dir / ("." + name + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" +
                    std::to_string((stamp + static_cast<unsigned long long>(attempt) * 7919u) % 1000000u)))
                .string();
      fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (fd < 0 && errno != EEXIST) return file_error(path, cannot + std::strerror(errno));
    }
    if (fd < 0) return file_error(path, cannot + "no temporary file name is free");

    auto abandon = [&](int err) {
      if (fd >= 0) ::close(fd);
      ::unlink(tmp.c_str());
      return file_error(path, cannot + std::strerror(err));
    };
    if (!write_all(fd, text)) return abandon(errno);
    if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) return abandon(errno);
    const int closed = ::close(fd);
    fd = -1;
    if (closed != 0) return abandon(errno);
    if (std::rename(tmp.c_str(), path.c_str()) != 0) return abandon(errno);
    return std::nullopt;
  } catch (const std::exception& e) {
    return file_error(path, cannot + e.what());
  }
}

std::optional<Diagnostic> write_plan(const std::string& path, const Plan& plan) {
  try {
    if (auto where = non_finite(plan))
      return file_error(path, "cannot write the plan: " + *where +
                                  " holds a number that is not finite (JSON has no NaN or infinity)");
    return write_text_atomically(path, plan_to_json(plan), "plan");
  } catch (const std::exception& e) {
    return file_error(path, std::string("cannot write the plan: ") + e.what());
  }
}

}  // namespace cellsat::io
