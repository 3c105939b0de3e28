// Seeded random problems for the tests (random_problems.hpp).
#include "support/random_problems.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <string>

#include "cellsat/catalog.hpp"
#include "cellsat/path.hpp"
#include "support/plan_builder.hpp"

namespace random_problems {

using namespace cellsat;

std::vector<Vec3i> random_shape(std::mt19937_64& rng, std::size_t n) {
  std::vector<Vec3i> cells{{0, 0, 0}};
  std::set<Vec3i> taken{{0, 0, 0}};
  while (cells.size() < n) {
    const Vec3i from = cells[std::uniform_int_distribution<std::size_t>(0, cells.size() - 1)(rng)];
    const Vec3i to = step(from, kDirs[std::uniform_int_distribution<int>(0, 5)(rng)]);
    if (taken.insert(to).second) cells.push_back(to);
  }
  return cells;
}

namespace {

// The orientations of t at `at` whose functional faces face neither a cell of `shape` nor a
// position in `claimed` (one another functional face faces): functional parts reach into
// the position they face, and two in one position can meet (collision.hpp: resting_overlap).
std::vector<Rotation> free_orientations(const CellType& t, Vec3i at, const std::set<Vec3i>& shape,
                                        const std::set<Vec3i>& claimed) {
  std::vector<Rotation> out;
  for (const Rotation& r : Rotation::all()) {
    bool ok = true;
    for (Dir d : kDirs)
      if (!t.has_interface(r.inverse().apply(d)) && (shape.count(step(at, d)) || claimed.count(step(at, d))))
        ok = false;
    if (ok) out.push_back(r);
  }
  return out;
}

}  // namespace

bool dress(std::mt19937_64& rng, const std::vector<Vec3i>& shape, std::vector<TypeIndex> types,
           std::vector<Cell>& out) {
  const Catalog& cat = Catalog::default_catalog();
  std::set<Vec3i> occupied(shape.begin(), shape.end());
  std::stable_sort(types.begin(), types.end(), [&](TypeIndex a, TypeIndex b) {
    return cat.type(a).functional != 0 && cat.type(b).functional == 0;
  });
  std::vector<std::size_t> free_slots(shape.size());
  for (std::size_t i = 0; i < shape.size(); ++i) free_slots[i] = i;
  std::shuffle(free_slots.begin(), free_slots.end(), rng);
  out.assign(shape.size(), Cell{});
  std::set<Vec3i> claimed;  // positions a functional face faces
  for (TypeIndex t : types) {
    bool placed = false;
    for (std::size_t k = 0; k < free_slots.size(); ++k) {
      const std::size_t s = free_slots[k];
      auto rots = free_orientations(cat.type(t), shape[s], occupied, claimed);
      if (rots.empty()) continue;
      out[s] = Cell{"", t, shape[s], rots[std::uniform_int_distribution<std::size_t>(0, rots.size() - 1)(rng)]};
      for (Dir d : kDirs)
        if (!cat.type(t).has_interface(out[s].orientation.inverse().apply(d))) claimed.insert(step(shape[s], d));
      free_slots.erase(free_slots.begin() + static_cast<std::ptrdiff_t>(k));
      placed = true;
      break;
    }
    if (!placed) return false;
  }
  return true;
}

// A random problem of n cells: two random connected bodies of one type multiset (with
// specialized types unless basic_only), some expected cells naming their id; or nullopt.
std::optional<Problem> random_problem(std::mt19937_64& rng, std::size_t n, bool basic_only) {
  const Catalog& cat = Catalog::default_catalog();
  std::vector<TypeIndex> choices;
  for (TypeIndex t = 0; t < cat.size(); ++t)
    if (!basic_only || cat.type(t).functional == 0) choices.push_back(t);
  std::vector<TypeIndex> types;
  for (std::size_t i = 0; i < n; ++i)
    types.push_back(choices[std::uniform_int_distribution<std::size_t>(0, choices.size() - 1)(rng)]);
  for (int attempt = 0; attempt < 20; ++attempt) {
    std::vector<Cell> a, b;
    if (!dress(rng, random_shape(rng, n), types, a)) continue;
    if (!dress(rng, random_shape(rng, n), types, b)) continue;
    Problem p;
    std::map<TypeIndex, std::vector<std::string>> ids;
    for (std::size_t i = 0; i < a.size(); ++i) {
      a[i].id = "c" + std::to_string(i);
      ids[a[i].type].push_back(a[i].id);
    }
    for (auto& [t, v] : ids) std::shuffle(v.begin(), v.end(), rng);
    std::map<TypeIndex, std::size_t> used;
    for (Cell& c : b) {
      const std::string id = ids[c.type][used[c.type]++];
      if (std::uniform_int_distribution<int>(0, 9)(rng) < 3) c.id = id;
    }
    p.initial = plan_builder::make_body(a);
    p.expected = plan_builder::make_body(b);
    if (p.initial.validate(false) || p.expected.validate(false) || validate(p)) continue;
    return p;
  }
  return std::nullopt;
}

std::optional<std::array<Site, 2>> find_docking(const Problem& p, std::mt19937_64* rng,
                                                 const std::function<bool(MotionOracle&, const DockedState&)>& accept) {
  MotionOracle o(p.initial);
  std::vector<Site> free;
  for (const Cell& c : p.initial.cells())
    for (Dir d : kDirs)
      if (o.free_site(Site{c.id, d})) free.push_back(Site{c.id, d});
  if (rng) std::shuffle(free.begin(), free.end(), *rng);
  for (const Site& a : free)
    for (const Site& b : o.crawl_targets(a, a)) {
      const auto q = o.leavable_posture({a, b});  // an arm that can start moving
      if (q && accept(o, DockedState{{a, b}, *q})) return std::array<Site, 2>{a, b};
    }
  return std::nullopt;
}

bool dock_arm(std::mt19937_64& rng, Problem& p) {
  // ... and is not boxed in.
  const auto sites = find_docking(p, &rng, [](MotionOracle& o, const DockedState& s) { return o.can_crawl(s); });
  if (sites) p.initial.arm = *sites;
  return sites.has_value();
}

}  // namespace random_problems
