#include "cellsat/problem.hpp"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <unordered_map>

namespace cellsat {

std::string_view to_string(PlacementMode m) { return m == PlacementMode::free ? "free" : "fixed"; }

std::optional<ProblemDefect> validate(const Problem& p) {
  using K = ProblemDefect::Kind;
  if (p.initial.catalog_ptr() != p.expected.catalog_ptr() &&
      p.initial.catalog().origin != p.expected.catalog().origin) {
    return ProblemDefect{K::catalog_mismatch, kNoCell,
                         "the initial configuration uses catalog '" + p.initial.catalog().origin +
                             "' and the expected one '" + p.expected.catalog().origin +
                             "': both must use the same catalog"};
  }
  // Compare type multisets by name, in catalog order, so the message is deterministic.
  std::map<std::string, long> count;
  for (const Cell& c : p.initial.cells()) ++count[p.initial.catalog().type(c.type).name];
  for (const Cell& c : p.expected.cells()) --count[p.expected.catalog().type(c.type).name];
  std::string diff;
  for (const auto& [name, n] : count) {
    if (n == 0) continue;
    if (!diff.empty()) diff += ", ";
    diff += name + " " + (n > 0 ? "+" : "") + std::to_string(n);
  }
  if (!diff.empty())
    return ProblemDefect{K::type_counts_differ, kNoCell,
                         "the initial and expected configurations have different cells "
                         "(initial minus expected: " + diff + ")"};
  for (CellIndex e = 0; e < p.expected.size(); ++e) {
    const Cell& ec = p.expected.cell(e);
    if (ec.id.empty()) continue;
    const CellIndex i = p.initial.find(ec.id);
    if (i == kNoCell)
      return ProblemDefect{K::expected_id_missing, e,
                           "expected cell id '" + ec.id + "' is not in the initial configuration"};
    if (p.initial.cell(i).type != ec.type)
      return ProblemDefect{K::expected_id_type, e,
                           "expected cell '" + ec.id + "' is a " + p.expected.type_of(e).name +
                               " but the initial cell '" + ec.id + "' is a " + p.initial.type_of(i).name};
  }
  return std::nullopt;
}

bool fills(const Problem& p, CellIndex initial_cell, CellIndex expected_cell, const Rotation& rotation) {
  const Cell& ic = p.initial.cell(initial_cell);
  const Cell& ec = p.expected.cell(expected_cell);
  if (ic.type != ec.type) return false;
  if (!ec.id.empty() && ec.id != ic.id) return false;
  return p.initial.catalog().equivalent(ic.type, ic.orientation, rotation * ec.orientation);
}

std::size_t unfilled_positions(const Problem& p, const Placement& placement) {
  std::size_t filled = 0;
  for (CellIndex e = 0; e < p.expected.size(); ++e) {
    const CellIndex i = p.initial.at(placement.apply(p.expected.cell(e).at));
    if (i != kNoCell && fills(p, i, e, placement.rotation)) ++filled;
  }
  return p.expected.size() - filled;
}

namespace {

// Whether placement a is preferred over b when both leave the same number to move.
bool preferred(const Placement& a, const Placement& b) {
  if (a.rotation.index() != b.rotation.index()) return a.rotation.index() < b.rotation.index();
  if (l1(a.translation) != l1(b.translation)) return l1(a.translation) < l1(b.translation);
  return a.translation < b.translation;
}
}  // namespace

LowerBound lower_bound_carries(const Problem& p) {
  LowerBound best;
  best.carries = unfilled_positions(p, best.placement);
  if (p.placement == PlacementMode::fixed) return best;
  // Every placement that fills anything maps some expected cell onto an initial cell it
  // fills; vote for the translation of each such pair. Votes count filled positions,
  // because positions are unique on both sides.
  std::unordered_map<TypeIndex, std::vector<CellIndex>> initial_by_type;
  for (CellIndex i = 0; i < p.initial.size(); ++i) initial_by_type[p.initial.cell(i).type].push_back(i);
  std::unordered_map<Vec3i, std::size_t, Vec3iHash> votes;
  for (const Rotation& r : Rotation::all()) {
    votes.clear();
    for (CellIndex e = 0; e < p.expected.size(); ++e) {
      const Vec3i placed = r.apply(p.expected.cell(e).at);
      auto it = initial_by_type.find(p.expected.cell(e).type);
      if (it == initial_by_type.end()) continue;
      for (CellIndex i : it->second)
        if (fills(p, i, e, r)) ++votes[p.initial.cell(i).at - placed];
    }
    for (const auto& [t, n] : votes) {
      const Placement cand{r, t};
      const std::size_t carries = p.expected.size() - n;
      if (carries < best.carries || (carries == best.carries && preferred(cand, best.placement))) {
        best.carries = carries;
        best.placement = cand;
      }
    }
  }
  return best;
}

}  // namespace cellsat
