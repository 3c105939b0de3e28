// Configuration files (DESIGN §3): format, version, catalog, cells, arm.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cellsat/collision.hpp"
#include "yaml_reader.hpp"

namespace cellsat::io {

namespace detail {

namespace {

std::string line_of(const YAML::Mark& m) { return std::to_string(m.line + 1); }

// "'c01'", or "the thruster at [1, 0, 0]" for a cell without an id.
std::string name_of(const Configuration& c, CellIndex i) {
  const Cell& cell = c.cell(i);
  if (!cell.id.empty()) return "'" + cell.id + "'";
  return "the " + c.type_of(i).name + " at " + to_string(cell.at);
}

Site read_site(const Source& src, const YAML::Node& node, const YAML::Mark& fallback, SiteMarks& marks) {
  const MapReader m(src, node, "arm site", fallback, "{cell: ID, face: DIR}");
  m.check_keys({"cell", "face"});
  marks.site = m.mark();
  const MapReader::Entry& cell = m.require("cell", "(the id of the cell the arm end is docked on)");
  const MapReader::Entry& face = m.require("face", "(one of +x -x +y -y +z -z)");
  Site s;
  s.cell = read_string(src, cell, "the 'cell' of an arm site");
  marks.cell = cell.value_mark();
  if (s.cell.empty()) fail(src, marks.cell, "the 'cell' of an arm site must be a cell id, found an empty string");
  marks.face = face.value_mark();
  s.face = read_dir(src, face.value, marks.face, "arm site face");
  return s;
}

[[noreturn]] void report(const Source& src, const ConfigRead& r, const ConfigDefect& d) {
  using K = ConfigDefect::Kind;
  const Configuration& c = r.config;
  const ConfigMarks& m = r.marks;
  auto cell_marks = [&](CellIndex i) -> const CellMarks& { return m.cells.at(i); };
  auto site_marks = [&]() -> const SiteMarks& { return m.arm->at(static_cast<std::size_t>(d.arm_end)); };
  switch (d.kind) {
    case K::empty:
      fail(src, m.cells_key, d.message);
    case K::duplicate_id: {
      // The new cell is not in the configuration: its marks are the last ones read.
      const CellMarks& second = cell_marks(d.cell);
      const CellMarks& first = cell_marks(d.other);
      fail(src, second.id ? *second.id : second.cell, d.message + " (first used on line " + line_of(*first.id) + ")");
    }
    case K::duplicate_position: {
      const CellMarks& second = cell_marks(d.cell);
      const CellMarks& first = cell_marks(d.other);
      fail(src, second.at, d.message + " (the first is on line " + line_of(first.cell) + ")");
    }
    case K::functional_face_blocked: {
      const CellMarks& cm = cell_marks(d.cell);
      std::string message = d.message;
      if (c.cell(d.cell).id.empty() || c.cell(d.other).id.empty()) {
        // The core names cells by id; an expected cell may have none.
        const Dir local = c.cell(d.cell).orientation.inverse().apply(d.face);
        message = "the functional face " + std::string(to_string(local)) + " of " + name_of(c, d.cell) +
                  " points " + std::string(to_string(d.face)) + " at " + name_of(c, d.other) +
                  "; it must face an empty position";
      }
      fail(src, cm.orientation ? *cm.orientation : cm.at,
           message + " (the blocking cell is on line " + line_of(cell_marks(d.other).cell) + ")");
    }
    case K::disconnected: {
      std::string message = d.message;
      if (c.cell(d.cell).id.empty()) {
        const std::size_t tail = d.message.find(" (its part");
        message = "the " + c.type_of(d.cell).name + " at " + to_string(c.cell(d.cell).at) +
                  " is not connected to the rest of the body" +
                  (tail == std::string::npos ? std::string() : d.message.substr(tail));
      }
      fail(src, cell_marks(d.cell).cell, message);
    }
    case K::arm_missing:
      fail(src, m.root, d.message);
    case K::arm_cell_missing:
      fail(src, site_marks().cell, d.message);
    case K::arm_face_functional:
      fail(src, site_marks().face, d.message);
    case K::arm_face_blocked: {
      std::string message = d.message;
      if (d.other != kNoCell) {
        if (c.cell(d.other).id.empty())
          message = "arm site " + to_string((*c.arm)[static_cast<std::size_t>(d.arm_end)]) + " faces " +
                    name_of(c, d.other) + ": a docked end needs that position empty";
        message += " (that cell is on line " + line_of(cell_marks(d.other).cell) + ")";
      }
      fail(src, site_marks().face, message);
    }
    case K::arm_ends_collide:
      fail(src, site_marks().face, d.message);
  }
  fail(src, m.root, d.message);
}

// The reach of the default arm (DESIGN §4), built once per process (~10 ms) on first use,
// and the farthest docking site it reaches: the largest distance between the centres of
// the base site and a reachable site.
struct DefaultReach {
  ReachTable table{ArmModel{}};
  double span = 0.0;
  DefaultReach() {
    for (const RelativeSite& t : table.sites()) {
      const Eigen::Vector3d centre =
          t.cell.cast() + Eigen::Vector3d(0.0, 0.0, -0.5) + 0.5 * unit(t.face).cast();  // in frame B
      span = std::max(span, centre.norm());
    }
  }
};
const DefaultReach& default_reach() {
  static const DefaultReach reach;
  return reach;
}

// A distance for messages: two decimals, trailing zeros dropped but one ("4.0", "4.12").
std::string distance_text(double d) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", d);
  std::string s = buffer;
  while (s.size() > 1 && s.back() == '0' && s[s.size() - 2] != '.') s.pop_back();
  return s;
}

// DESIGN §3: the two arm sites must be reachable from each other. With the default arm,
// the second site must be reachable with the first as the base (kinematics and joint
// limits only; the chain is symmetric, so the other way round follows). The sites have
// passed validate(): both cells exist and both sites face empty positions.
void check_arm_reach(const Source& src, const ConfigRead& r) {
  const Configuration& c = r.config;
  const std::array<Site, 2>& sites = *c.arm;
  const Cell& base = c.cell(c.find(sites[0].cell));
  const Cell& other = c.cell(c.find(sites[1].cell));
  const DefaultReach& reach = default_reach();
  if (reach.table.reachable(base.at, sites[0].face, other.at, sites[1].face)) return;
  const Eigen::Vector3d a = base.at.cast() + 0.5 * unit(sites[0].face).cast();
  const Eigen::Vector3d b = other.at.cast() + 0.5 * unit(sites[1].face).cast();
  const double d = (b - a).norm();
  std::string message = "arm site " + to_string(sites[1]) + " is not reachable from " + to_string(sites[0]) +
                        ": the ends are " + distance_text(d) + " apart; ";
  if (d > reach.span + 1e-9)
    message += "the arm reaches docking sites up to " + distance_text(reach.span) + " apart";
  else
    message += "that is within the arm's span of " + distance_text(reach.span) +
               ", but no joint angles within the limits dock the end there";
  fail(src, r.marks.arm->at(1).site, message + " (see docs/kinematics.md)");
}

}  // namespace

ConfigRead read_configuration(const Source& src, const YAML::Node& root, bool initial, bool inline_in_problem,
                              const std::shared_ptr<const Catalog>& inherited, CatalogCache& cache,
                              const std::string& what) {
  try {
    const MapReader top(src, root, what, YAML::Mark(),
                        inline_in_problem ? "{catalog, cells, arm}" : "with 'format: cellsat-config'");
    check_header(top, "cellsat-config", !inline_in_problem);
    top.check_keys({"format", "version", "catalog", "cells", "arm"});

    std::shared_ptr<const Catalog> catalog = inherited ? inherited : Configuration::default_catalog_ptr();
    if (const MapReader::Entry* e = top.find("catalog")) catalog = resolve_catalog(src, *e, cache);

    ConfigRead r{Configuration(catalog), ConfigMarks{}};
    r.marks.file = src.file;
    r.marks.root = top.mark();

    const MapReader::Entry& cells = top.require("cells", "(a sequence of {id, type, at, orientation})");
    r.marks.cells_key = cells.key_mark();
    if (cells.value.IsNull() || (cells.value.IsSequence() && cells.value.size() == 0))
      fail(src, cells.key_mark(), "the configuration has no cells");
    if (!cells.value.IsSequence())
      fail(src, cells.value_mark(), "'cells' must be a sequence of cells, found " + describe(cells.value));

    std::vector<std::string> type_names;
    for (const CellType& t : catalog->types()) type_names.push_back(t.name);

    for (std::size_t k = 0; k < cells.value.size(); ++k) {
      const YAML::Node item = cells.value[k];
      const MapReader m(src, item, "cell", item ? item.Mark() : cells.value_mark(),
                        "{id: ID, type: TYPE, at: [x, y, z], orientation: {z: DIR, x: DIR}}");
      m.check_keys({"id", "type", "at", "orientation"});
      CellMarks marks;
      marks.cell = m.mark();
      Cell cell;

      if (const MapReader::Entry* id = m.find("id")) {
        cell.id = read_string(src, *id, "'id'");
        marks.id = id->value_mark();
        if (cell.id.empty()) fail(src, *marks.id, "'id' must not be empty");
      } else if (initial) {
        fail(src, m.mark(), "missing 'id' in cell (every cell of an initial configuration needs one)");
      }

      const MapReader::Entry& type = m.require("type");
      const std::string type_name = read_string(src, type, "'type'");
      marks.type = type.value_mark();
      const std::optional<TypeIndex> t = catalog->find(type_name);
      if (!t) {
        std::string message = "unknown cell type '" + type_name + "'";
        const std::string hint = did_you_mean(type_name, type_names);
        if (!hint.empty())
          message += hint;
        else if (type_names.size() <= 12)
          message += " (catalog '" + catalog->origin + "' has: " + join(type_names) + ")";
        else
          message += " (not in catalog '" + catalog->origin + "')";
        fail(src, marks.type, message);
      }
      cell.type = *t;

      const MapReader::Entry& at = m.require("at", "(its position [x, y, z])");
      marks.at = at.value_mark();
      cell.at = read_position(src, at);

      if (const MapReader::Entry* o = m.find("orientation")) {
        marks.orientation = o->value_mark();
        cell.orientation = read_orientation(src, *o);
      }

      r.marks.cells.push_back(marks);
      if (std::optional<ConfigDefect> d = r.config.add(std::move(cell))) report(src, r, *d);
    }

    if (const MapReader::Entry* arm = top.find("arm")) {
      const YAML::Node& v = arm->value;
      if (!v.IsSequence() || v.size() != 2) {
        std::string found = describe(v);
        if (v.IsSequence()) found = std::to_string(v.size()) + (v.size() == 1 ? " site" : " sites");
        fail(src, arm->value_mark(),
             "'arm' must be a sequence of two sites [{cell: ID, face: DIR}, {cell: ID, face: DIR}], found " + found);
      }
      std::array<Site, 2> sites;
      std::array<SiteMarks, 2> marks;
      for (std::size_t e = 0; e < 2; ++e) {
        const YAML::Node item = v[e];
        sites[e] = read_site(src, item, item ? item.Mark() : arm->value_mark(), marks[e]);
      }
      r.config.arm = sites;
      r.marks.arm = marks;
    }

    if (std::optional<ConfigDefect> d = r.config.validate(initial)) report(src, r, *d);
    if (r.config.arm) check_arm_reach(src, r);
    // After the lattice rules, the geometry: functional meshes that meet at rest (marked at
    // the later cell of the pair).
    if (const auto o = resting_overlap(r.config))
      fail(src, r.marks.cells.at(o->second).cell, resting_overlap_message(r.config, *o));
    return r;
  } catch (const YAML::Exception& e) {
    throw ReadError{diagnostic_at(src.file, e.mark, e.msg)};
  }
}

}  // namespace detail

Loaded<Configuration> parse_configuration(std::string_view text, const std::string& file, const std::string& base_dir,
                                          bool initial) {
  using namespace detail;
  return guarded<Configuration>(file, [&] {
    const Source src{file, base_dir};
    CatalogCache cache;
    return read_configuration(src, parse_document(text, src), initial, false, nullptr, cache,
                              initial ? "initial configuration" : "configuration")
        .config;
  });
}

Loaded<Configuration> load_configuration(const std::string& path, bool initial) {
  using namespace detail;
  return guarded<Configuration>(path, [&] {
    const FileText f = read_file(path);
    if (!f.text) fail_unreadable(path, f.error);
    const Source src{path, directory_of(path)};
    CatalogCache cache;
    return read_configuration(src, parse_document(*f.text, src), initial, false, nullptr, cache,
                              initial ? "initial configuration" : "configuration")
        .config;
  });
}

}  // namespace cellsat::io
