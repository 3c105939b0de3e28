#include "cellsat/configuration.hpp"

#include <algorithm>
#include <deque>

namespace cellsat {

namespace {
ConfigDefect defect(ConfigDefect::Kind kind, CellIndex cell = kNoCell, CellIndex other = kNoCell,
                    int arm_end = -1, Dir face = Dir::pz) {
  ConfigDefect d;
  d.kind = kind;
  d.cell = cell;
  d.other = other;
  d.arm_end = arm_end;
  d.face = face;
  return d;
}
}  // namespace

std::string to_string(const Site& s) { return s.cell + " " + std::string(to_string(s.face)); }

std::shared_ptr<const Catalog> Configuration::default_catalog_ptr() {
  // Non-owning: the default catalog is a static that outlives every configuration.
  return std::shared_ptr<const Catalog>(std::shared_ptr<const Catalog>{}, &Catalog::default_catalog());
}

std::optional<ConfigDefect> Configuration::add(Cell cell) {
  const auto index = static_cast<CellIndex>(cells_.size());
  if (!cell.id.empty()) {
    auto it = by_id_.find(cell.id);
    if (it != by_id_.end()) {
      ConfigDefect d = defect(ConfigDefect::Kind::duplicate_id, index, it->second);
      d.message = "duplicate cell id '" + cell.id + "'";
      return d;
    }
  }
  auto pos = by_position_.find(cell.at);
  if (pos != by_position_.end()) {
    ConfigDefect d = defect(ConfigDefect::Kind::duplicate_position, index, pos->second);
    d.message = "two cells at " + to_string(cell.at);
    return d;
  }
  by_position_.emplace(cell.at, index);
  if (!cell.id.empty()) by_id_.emplace(cell.id, index);
  cells_.push_back(std::move(cell));
  return std::nullopt;
}

CellIndex Configuration::find(std::string_view id) const {
  auto it = by_id_.find(std::string(id));
  return it == by_id_.end() ? kNoCell : it->second;
}

CellIndex Configuration::connected_neighbour(CellIndex i, Dir face) const {
  const CellIndex j = at(step(cells_[i].at, face));
  if (j == kNoCell) return kNoCell;
  if (!has_interface(i, face) || !has_interface(j, opposite(face))) return kNoCell;
  return j;
}

std::vector<CellIndex> Configuration::components(const std::vector<bool>& removed,
                                                 CellIndex* count) const {
  std::vector<CellIndex> label(cells_.size(), kNoCell);
  auto is_removed = [&](CellIndex i) { return !removed.empty() && removed[i]; };
  CellIndex next = 0;
  std::vector<CellIndex> stack;
  for (CellIndex s = 0; s < cells_.size(); ++s) {
    if (is_removed(s) || label[s] != kNoCell) continue;
    label[s] = next;
    stack.push_back(s);
    while (!stack.empty()) {
      const CellIndex i = stack.back();
      stack.pop_back();
      for (Dir d : kDirs) {
        const CellIndex j = connected_neighbour(i, d);
        if (j == kNoCell || is_removed(j) || label[j] != kNoCell) continue;
        label[j] = next;
        stack.push_back(j);
      }
    }
    ++next;
  }
  if (count) *count = next;
  return label;
}

bool Configuration::is_connected(const std::vector<bool>& removed) const {
  CellIndex n = 0;
  components(removed, &n);
  return n <= 1;
}

std::vector<CellIndex> Configuration::articulation_points() const {
  const std::vector<bool> cut = cut_cells(cells_.size(), [this](CellIndex v, Dir d) { return connected_neighbour(v, d); });
  std::vector<CellIndex> out;
  for (CellIndex i = 0; i < cells_.size(); ++i)
    if (cut[i]) out.push_back(i);
  return out;
}

Vec3i Configuration::lower() const {
  if (cells_.empty()) return {};
  Vec3i lo = cells_[0].at;
  for (const Cell& c : cells_) lo = {std::min(lo.x, c.at.x), std::min(lo.y, c.at.y), std::min(lo.z, c.at.z)};
  return lo;
}

Vec3i Configuration::upper() const {
  if (cells_.empty()) return {};
  Vec3i hi = cells_[0].at;
  for (const Cell& c : cells_) hi = {std::max(hi.x, c.at.x), std::max(hi.y, c.at.y), std::max(hi.z, c.at.z)};
  return hi;
}

std::vector<CellIndex> Configuration::surface_cells() const {
  std::vector<CellIndex> out;
  if (cells_.empty()) return out;
  // Flood the empty space of the bounding box grown by one; what the flood reaches is
  // outside. A connected body of N cells spans at most about (N/3)^3 positions.
  const Vec3i lo = lower() - Vec3i{1, 1, 1}, hi = upper() + Vec3i{1, 1, 1};
  const std::int64_t nx = hi.x - lo.x + 1, ny = hi.y - lo.y + 1, nz = hi.z - lo.z + 1;
  constexpr std::int64_t kMaxVolume = std::int64_t{1} << 27;
  const bool small = nx > 0 && ny > 0 && nz > 0 && nx <= kMaxVolume / ny && nx * ny <= kMaxVolume / nz;
  if (!small) {
    // Too large to flood: count every empty face position as outside.
    for (CellIndex i = 0; i < cells_.size(); ++i)
      for (Dir d : kDirs)
        if (!occupied(step(cells_[i].at, d))) { out.push_back(i); break; }
    return out;
  }
  auto index = [&](Vec3i p) {
    return static_cast<std::size_t>(((p.z - lo.z) * ny + (p.y - lo.y)) * nx + (p.x - lo.x));
  };
  std::vector<bool> outside(static_cast<std::size_t>(nx * ny * nz), false);
  std::vector<Vec3i> stack{lo};
  outside[index(lo)] = true;
  while (!stack.empty()) {
    const Vec3i p = stack.back();
    stack.pop_back();
    for (Dir d : kDirs) {
      const Vec3i q = step(p, d);
      if (q.x < lo.x || q.y < lo.y || q.z < lo.z || q.x > hi.x || q.y > hi.y || q.z > hi.z) continue;
      if (outside[index(q)] || occupied(q)) continue;
      outside[index(q)] = true;
      stack.push_back(q);
    }
  }
  for (CellIndex i = 0; i < cells_.size(); ++i)
    for (Dir d : kDirs)
      if (outside[index(step(cells_[i].at, d))]) { out.push_back(i); break; }
  return out;
}

std::optional<ConfigDefect> Configuration::validate_site(const Site& s, int arm_end) const {
  ConfigDefect d;
  d.arm_end = arm_end;
  d.face = s.face;
  const CellIndex i = find(s.cell);
  if (i == kNoCell) {
    d.kind = ConfigDefect::Kind::arm_cell_missing;
    d.message = "arm site on cell '" + s.cell + "', which is not in the configuration";
    return d;
  }
  d.cell = i;
  if (!has_interface(i, s.face)) {
    d.kind = ConfigDefect::Kind::arm_face_functional;
    d.message = "arm site " + to_string(s) + " is a functional face of a " + type_of(i).name +
                ": the arm can only dock on an interface";
    return d;
  }
  const CellIndex j = at(front_of(*this, i, s.face));
  if (j != kNoCell) {
    d.kind = ConfigDefect::Kind::arm_face_blocked;
    d.other = j;
    d.message = "arm site " + to_string(s) + " faces cell '" + cells_[j].id + "' at " +
                to_string(cells_[j].at) + ": a docked end needs that position empty";
    return d;
  }
  return std::nullopt;
}

std::optional<ConfigDefect> Configuration::validate(bool initial) const {
  using K = ConfigDefect::Kind;
  if (cells_.empty()) {
    ConfigDefect d = defect(K::empty);
    d.message = "the configuration has no cells";
    return d;
  }
  for (CellIndex i = 0; i < cells_.size(); ++i) {
    const CellType& t = type_of(i);
    for (Dir local : kDirs) {
      if (t.has_interface(local)) continue;
      const Dir world = cells_[i].orientation.apply(local);
      const CellIndex j = at(step(cells_[i].at, world));
      if (j == kNoCell) continue;
      ConfigDefect d = defect(K::functional_face_blocked, i, j);
      d.face = world;
      d.message = "the functional face " + std::string(to_string(local)) + " of " + t.name + " '" +
                  cells_[i].id + "' points " + std::string(to_string(world)) + " at cell '" +
                  cells_[j].id + "' at " + to_string(cells_[j].at) + "; it must face an empty position";
      return d;
    }
  }
  CellIndex count = 0;
  const std::vector<CellIndex> label = components({}, &count);
  if (count > 1) {
    // The largest part (the first on ties) is the body; name the first cell of another.
    std::vector<std::size_t> sizes(count, 0);
    for (CellIndex l : label) ++sizes[l];
    const CellIndex body = static_cast<CellIndex>(
        std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
    for (CellIndex i = 0; i < cells_.size(); ++i) {
      if (label[i] == body) continue;
      ConfigDefect d = defect(K::disconnected, i);
      const std::size_t cut = sizes[label[i]];
      d.message = "cell '" + cells_[i].id + "' at " + to_string(cells_[i].at) +
                  " is not connected to the rest of the body (its part has " + std::to_string(cut) +
                  (cut == 1 ? " cell" : " cells") + ", the body " + std::to_string(sizes[body]) + ")";
      return d;
    }
  }
  if (!arm) {
    if (!initial) return std::nullopt;
    ConfigDefect d = defect(K::arm_missing);
    d.message = "an initial configuration needs 'arm': the two sites where the assembling cell is docked";
    return d;
  }
  for (int e = 0; e < 2; ++e)
    if (auto d = validate_site((*arm)[static_cast<std::size_t>(e)], e)) return d;
  const CellIndex a = find((*arm)[0].cell), b = find((*arm)[1].cell);
  if (front_of(*this, a, (*arm)[0].face) == front_of(*this, b, (*arm)[1].face)) {
    ConfigDefect d = defect(K::arm_ends_collide, b, a, 1, (*arm)[1].face);
    d.message = "both arm ends would sit at " + to_string(front_of(*this, b, (*arm)[1].face));
    return d;
  }
  return std::nullopt;
}

}  // namespace cellsat
