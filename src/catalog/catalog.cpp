#include "cellsat/catalog.hpp"

#include <bitset>

namespace cellsat {

std::string_view to_string(CellClass c) { return c == CellClass::basic ? "basic" : "specialized"; }

std::uint8_t rotate_faces(std::uint8_t faces, const Rotation& r) {
  std::uint8_t out = 0;
  for (Dir d : kDirs)
    if (faces & bit(d)) out |= bit(r.apply(d));
  return out;
}

int CellType::symmetry_order() const { return static_cast<int>(std::bitset<32>(symmetry).count()); }

bool Catalog::add(std::string name, CellClass cell_class, std::uint8_t functional, std::string mesh,
                  std::shared_ptr<const TriangleMesh> mesh_geometry) {
  if (by_name_.count(name)) return false;
  CellType t;
  t.name = std::move(name);
  t.cell_class = cell_class;
  t.functional = functional;
  t.mesh = std::move(mesh);
  t.mesh_geometry = std::move(mesh_geometry);
  for (const Rotation& r : Rotation::all())
    if (rotate_faces(functional, r) == functional) t.symmetry |= 1u << r.index();
  by_name_.emplace(t.name, static_cast<TypeIndex>(types_.size()));
  types_.push_back(std::move(t));
  return true;
}

std::optional<TypeIndex> Catalog::find(std::string_view name) const {
  auto it = by_name_.find(std::string(name));
  if (it == by_name_.end()) return std::nullopt;
  return it->second;
}

const Catalog& Catalog::default_catalog() {
  static const Catalog c = [] {
    Catalog k;
    for (const char* name : {"controller", "computation", "navigation", "power"})
      k.add(name, CellClass::basic, 0);
    // The same meshes as data/meshes/*.stl, built in code: the core reads no files.
    k.add("thruster", CellClass::specialized, bit(Dir::pz), {}, std::make_shared<const TriangleMesh>(thruster_mesh()));
    k.add("communication", CellClass::specialized, bit(Dir::pz), {},
          std::make_shared<const TriangleMesh>(antenna_mesh()));
    k.add("solar_panel", CellClass::specialized, bit(Dir::px) | bit(Dir::nx), {},
          std::make_shared<const TriangleMesh>(solar_panel_mesh()));
    k.origin = "default";
    return k;
  }();
  return c;
}

}  // namespace cellsat
