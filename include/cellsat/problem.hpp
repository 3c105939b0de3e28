// A problem (DESIGN §3): an initial and an expected configuration over one catalog, and
// whether the planner may place the expected shape anywhere.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cellsat/configuration.hpp"

namespace cellsat {

enum class PlacementMode : std::uint8_t { free, fixed };
std::string_view to_string(PlacementMode m);

// Where the expected shape goes: expected position p lands on rotation.apply(p) +
// translation, an expected orientation o becomes rotation * o.
struct Placement {
  Rotation rotation;
  Vec3i translation;
  Vec3i apply(Vec3i p) const { return rotation.apply(p) + translation; }
  friend bool operator==(const Placement& a, const Placement& b) {
    return a.rotation == b.rotation && a.translation == b.translation;
  }
};

struct Problem {
  std::string name;
  Configuration initial;
  Configuration expected;
  PlacementMode placement = PlacementMode::free;
};

// Why a problem (with valid configurations) cannot be posed. `cell` indexes the
// expected configuration.
struct ProblemDefect {
  enum class Kind { catalog_mismatch, type_counts_differ, expected_id_missing, expected_id_type };
  Kind kind = Kind::type_counts_differ;
  CellIndex cell = kNoCell;
  std::string message;
};

// Checks what pairs the two configurations: same catalog, same multiset of types, every
// expected id present in the initial configuration with the same type.
std::optional<ProblemDefect> validate(const Problem& p);

// Whether the initial cell fills expected cell e correctly under a placement: right type,
// right id where one is given, equivalent orientation. (Position is the caller's.)
bool fills(const Problem& p, CellIndex initial_cell, CellIndex expected_cell, const Rotation& rotation);

// The least number of expected positions that no initial cell already fills correctly,
// over the placements the problem allows, and a placement that achieves it. Ties go to
// the lowest rotation index, then the smallest |translation|₁, then the lexicographically
// smallest translation, so the answer is deterministic.
struct LowerBound {
  std::size_t carries = 0;
  Placement placement;
};
LowerBound lower_bound_carries(const Problem& p);

// The number of expected positions that no initial cell fills correctly under `placement`.
std::size_t unfilled_positions(const Problem& p, const Placement& placement);

// Placement votes under rotation r: every translation that makes some initial cell fill
// some expected position, with how many positions it fills (type_only: how many get an
// initial cell of their type, whatever its orientation or id). Positions are unique on
// both sides, so a translation's votes are the positions it fills. Sorted by translation.
// One pass over the pairs of a type (and orientation class): lower_bound_carries and the
// direct planner's candidate placements call it for each of the 24 rotations.
class PlacementVotes {
 public:
  explicit PlacementVotes(const Problem& p);
  std::vector<std::pair<Vec3i, std::size_t>> operator()(const Rotation& r, bool type_only = false);

 private:
  const Problem& p_;
  std::vector<std::array<int, 24>> class_of_;  // by type and orientation: least equivalent index
  // Initial cells by type, and by type and orientation class (type * 24 + class).
  std::vector<std::vector<CellIndex>> by_type_, by_class_;
  PositionMap<std::uint32_t> count_;  // votes by translation, zero outside the touched
  std::vector<Vec3i> touched_;
};

}  // namespace cellsat
