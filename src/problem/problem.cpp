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
  // fills: it is among the votes.
  PlacementVotes votes(p);
  for (const Rotation& r : Rotation::all())
    for (const auto& [t, n] : votes(r)) {
      const Placement cand{r, t};
      const std::size_t carries = p.expected.size() - n;
      if (carries < best.carries || (carries == best.carries && preferred(cand, best.placement))) {
        best.carries = carries;
        best.placement = cand;
      }
    }
  return best;
}

PlacementVotes::PlacementVotes(const Problem& p) : p_(p) {
  const Catalog& catalog = p.initial.catalog();
  for (TypeIndex t = 0; t < catalog.size(); ++t) class_of_.push_back(catalog.orientation_classes(t));
  by_type_.resize(catalog.size());
  by_class_.resize(catalog.size() * 24);
  for (CellIndex i = 0; i < p.initial.size(); ++i) {
    const Cell& c = p.initial.cell(i);
    by_type_[c.type].push_back(i);
    by_class_[c.type * 24 + static_cast<std::size_t>(class_of_[c.type][static_cast<std::size_t>(c.orientation.index())])]
        .push_back(i);
  }
  // Translations take initial positions minus rotated expected ones; a rotated expected
  // position stays within the largest coordinate of the expected ones, whatever the
  // rotation, so one box serves all 24 (what falls outside goes to the map's hash table).
  if (p.initial.size() == 0) return;
  std::int64_t reach = 0;
  for (const Cell& e : p.expected.cells())
    for (int k = 0; k < 3; ++k) reach = std::max(reach, std::abs(e.at[k]));
  Vec3i lo = p.initial.cell(0).at, hi = lo;
  for (const Cell& c : p.initial.cells()) {
    lo = {std::min(lo.x, c.at.x), std::min(lo.y, c.at.y), std::min(lo.z, c.at.z)};
    hi = {std::max(hi.x, c.at.x), std::max(hi.y, c.at.y), std::max(hi.z, c.at.z)};
  }
  // A box of more than a million translations is not worth allocating (a body spread far
  // apart has few votes in a vast box): the hash table takes them all then.
  // (In doubles: the library takes any position, and the differences must not overflow.)
  auto span = [&](int k) { return double(hi[k]) - double(lo[k]) + 2.0 * double(reach) + 1.0; };
  auto small = [](double v) { return std::abs(v) < 0x1p60; };
  if (small(double(lo.x) - reach) && small(double(lo.y) - reach) && small(double(lo.z) - reach) &&
      small(double(hi.x) + reach) && small(double(hi.y) + reach) && small(double(hi.z) + reach) &&
      span(0) * span(1) * span(2) <= 0x1p20)
    count_ = PositionMap<std::uint32_t>(lo - Vec3i{reach, reach, reach}, hi + Vec3i{reach, reach, reach}, 0);
}

std::vector<std::pair<Vec3i, std::size_t>> PlacementVotes::operator()(const Rotation& r, bool type_only) {
  for (CellIndex e = 0; e < p_.expected.size(); ++e) {
    const Cell& ec = p_.expected.cell(e);
    const Vec3i placed = r.apply(ec.at);
    auto vote = [&](CellIndex i) {
      const Vec3i t = p_.initial.cell(i).at - placed;
      const std::uint32_t n = count_.get(t);
      if (n == 0) touched_.push_back(t);
      count_.set(t, n + 1);
    };
    if (type_only) {
      for (CellIndex i : by_type_[ec.type]) vote(i);
    } else if (!ec.id.empty()) {
      const CellIndex i = p_.initial.find(ec.id);
      if (i != kNoCell && fills(p_, i, e, r)) vote(i);
    } else {
      const Rotation want = r * ec.orientation;
      for (CellIndex i : by_class_[ec.type * 24 + static_cast<std::size_t>(
                                       class_of_[ec.type][static_cast<std::size_t>(want.index())])])
        vote(i);
    }
  }
  std::sort(touched_.begin(), touched_.end());
  std::vector<std::pair<Vec3i, std::size_t>> out;
  out.reserve(touched_.size());
  for (const Vec3i& t : touched_) {
    out.emplace_back(t, count_.get(t));
    count_.erase(t);
  }
  touched_.clear();
  return out;
}

}  // namespace cellsat
