// A configuration (DESIGN §3): cells on the lattice as a voxel graph, looked up by id and
// by position, with interface-aware adjacency, connectivity and articulation points.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "cellsat/catalog.hpp"
#include "cellsat/lattice.hpp"

namespace cellsat {

using CellIndex = std::uint32_t;
inline constexpr CellIndex kNoCell = std::numeric_limits<CellIndex>::max();

// The articulation points of a body of n cells, as flags per cell: `neighbour(v, d)` is
// the cell connected to v across its face d, or kNoCell. Iterative Tarjan (low-link), so
// long chains cannot overflow the call stack. Configuration::articulation_points uses it;
// so does the direct task planner on its own occupancy, where building a Configuration for
// every candidate park was most of its time.
template <class Neighbour>
std::vector<bool> cut_cells(std::size_t n, const Neighbour& neighbour) {
  std::vector<int> disc(n, -1), low(n, 0);
  std::vector<bool> cut(n, false);
  struct Frame {
    CellIndex v, parent;
    int next_dir, children;
  };
  std::vector<Frame> stack;
  int time = 0;
  for (CellIndex root = 0; root < n; ++root) {
    if (disc[root] >= 0) continue;
    stack.push_back({root, kNoCell, 0, 0});
    disc[root] = low[root] = time++;
    while (!stack.empty()) {
      Frame& f = stack.back();
      if (f.next_dir < 6) {
        const CellIndex w = neighbour(f.v, kDirs[static_cast<std::size_t>(f.next_dir++)]);
        if (w == kNoCell || w == f.parent) continue;
        if (disc[w] >= 0) {
          low[f.v] = std::min(low[f.v], disc[w]);
        } else {
          disc[w] = low[w] = time++;
          ++f.children;
          stack.push_back({w, f.v, 0, 0});
        }
        continue;
      }
      const Frame done = f;
      stack.pop_back();
      if (!stack.empty()) {
        Frame& up = stack.back();
        low[up.v] = std::min(low[up.v], low[done.v]);
        if (up.parent != kNoCell && low[done.v] >= disc[up.v]) cut[up.v] = true;
      } else if (done.children > 1) {
        cut[done.v] = true;
      }
    }
  }
  return cut;
}

// One face of one cell, in world directions at that moment.
struct Site {
  std::string cell;
  Dir face = Dir::pz;
  friend bool operator==(const Site& a, const Site& b) { return a.cell == b.cell && a.face == b.face; }
  friend bool operator!=(const Site& a, const Site& b) { return !(a == b); }
};
std::string to_string(const Site& s);  // "c01 +z"

struct Cell {
  std::string id;  // may be empty in an expected configuration
  TypeIndex type = 0;
  Vec3i at;
  Rotation orientation;
};

// Why a configuration is not valid. `cell`/`other` index the offending cells, `arm_end`
// the offending end of `arm` (0 or 1); io turns these into file positions.
struct ConfigDefect {
  enum class Kind {
    empty,
    duplicate_id,
    duplicate_position,
    functional_face_blocked,  // cell's functional face `face` faces cell `other`
    disconnected,             // cell is cut off from the body
    arm_missing,              // an initial configuration needs `arm`
    arm_cell_missing,
    arm_face_functional,
    arm_face_blocked,         // the site faces an occupied position
    arm_ends_collide,         // both ends in one position
  };
  Kind kind = Kind::empty;
  CellIndex cell = kNoCell;
  CellIndex other = kNoCell;
  int arm_end = -1;
  Dir face = Dir::pz;
  std::string message;
};

// Invariant: no two cells share an id (non-empty ids) or a position; `by_position` and
// `by_id` index exactly `cells`. Validity in the DESIGN sense is checked by validate().
class Configuration {
 public:
  Configuration() : catalog_(default_catalog_ptr()) {}
  explicit Configuration(std::shared_ptr<const Catalog> catalog) : catalog_(std::move(catalog)) {}

  static std::shared_ptr<const Catalog> default_catalog_ptr();

  // Adds a cell. On a duplicate id or position nothing is added and the defect names
  // the new cell's would-be index as `cell` and the earlier one as `other`.
  std::optional<ConfigDefect> add(Cell cell);

  const Catalog& catalog() const { return *catalog_; }
  const std::shared_ptr<const Catalog>& catalog_ptr() const { return catalog_; }
  const std::vector<Cell>& cells() const { return cells_; }
  const Cell& cell(CellIndex i) const { return cells_[i]; }
  std::size_t size() const { return cells_.size(); }
  bool empty() const { return cells_.empty(); }

  CellIndex at(Vec3i p) const {
    auto it = by_position_.find(p);
    return it == by_position_.end() ? kNoCell : it->second;
  }
  bool occupied(Vec3i p) const { return by_position_.count(p) != 0; }
  CellIndex find(std::string_view id) const;

  const CellType& type_of(CellIndex i) const { return catalog_->type(cells_[i].type); }
  // Whether the cell's face pointing along world direction `face` carries an interface.
  bool has_interface(CellIndex i, Dir face) const {
    return type_of(i).has_interface(cells_[i].orientation.inverse().apply(face));
  }
  // The cell across `face` when both touching faces carry interfaces, else kNoCell.
  CellIndex connected_neighbour(CellIndex i, Dir face) const;

  // Connectivity of the connection graph, ignoring the cells marked in `removed`
  // (sized like cells(), or empty for none). True for zero remaining cells.
  bool is_connected(const std::vector<bool>& removed = {}) const;
  // Component label per cell (removed cells get kNoCell), labels 0..count-1 in order of
  // each component's first cell.
  std::vector<CellIndex> components(const std::vector<bool>& removed, CellIndex* count) const;
  // Cells whose removal disconnects the rest, in index order.
  std::vector<CellIndex> articulation_points() const;

  // Cells with a face on an empty position reachable from outside the body (a closed
  // cavity does not count), in index order.
  std::vector<CellIndex> surface_cells() const;
  Vec3i lower() const;  // bounding box corners (inclusive); zero for an empty body
  Vec3i upper() const;

  // The sites of the assembling cell's ends (initial configurations).
  std::optional<std::array<Site, 2>> arm;

  // The first way this configuration breaks DESIGN §3, if any. `initial` requires `arm`.
  std::optional<ConfigDefect> validate(bool initial) const;
  // The checks of an arm site alone (exists, interface, faces an empty position).
  std::optional<ConfigDefect> validate_site(const Site& s, int arm_end) const;

 private:
  std::shared_ptr<const Catalog> catalog_;
  std::vector<Cell> cells_;
  std::unordered_map<Vec3i, CellIndex, Vec3iHash> by_position_;
  std::unordered_map<std::string, CellIndex> by_id_;
};

// The world position in front of a site: where a docked end sits.
inline Vec3i front_of(const Configuration& c, CellIndex cell, Dir face) {
  return step(c.cell(cell).at, face);
}

}  // namespace cellsat
