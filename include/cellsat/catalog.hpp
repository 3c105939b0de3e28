// Cell types (DESIGN §2): a class and the local faces that carry no standard interface.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "cellsat/lattice.hpp"

namespace cellsat {

enum class CellClass : std::uint8_t { basic, specialized };
std::string_view to_string(CellClass c);

using TypeIndex = std::uint16_t;

// The geometry of a type's functional parts (a nozzle, a dish, panels) as a triangle
// mesh in the cell's local frame: the cell is the unit cube centred at the origin. It may
// occupy only the cell and the empty positions in front of the type's functional faces
// (DESIGN §2: nothing else may be there), which io checks for meshes it reads.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // indices into vertices, CCW seen from outside
};

// The built-in functional meshes, generated in code (data/meshes/*.stl hold the same
// triangles; a test checks it). Each lies in the position in front of its faces, at
// least 0.01 (the collision margin) inside it.
TriangleMesh thruster_mesh();     // a nozzle on +z: a closed frustum 0.35 long, radius 0.12 to 0.3
TriangleMesh antenna_mesh();      // a mast and a dish on +z, 0.3 high, dish radius 0.35
TriangleMesh solar_panel_mesh();  // a thin plate on a short stand-off in front of each of +x and -x

// A cell type. Invariant (kept by Catalog::add): `symmetry` holds exactly the rotations
// (bit i = Rotation::from_index(i)) that map the functional local faces onto themselves.
struct CellType {
  std::string name;
  CellClass cell_class = CellClass::basic;
  std::uint8_t functional = 0;  // bit(Dir) of each functional local face
  std::string mesh;             // path of the functional mesh, resolved by io; may be empty
  // The functional mesh's triangles (read by io from `mesh`, or built in for the default
  // catalog); null when the type has none. Part of the cell's collision geometry.
  std::shared_ptr<const TriangleMesh> mesh_geometry;
  std::uint32_t symmetry = 0;

  bool has_interface(Dir local_face) const { return (functional & bit(local_face)) == 0; }
  bool is_symmetry(const Rotation& r) const { return (symmetry >> r.index()) & 1u; }
  int symmetry_order() const;
};

// The functional-face set a rotation maps `functional` to.
std::uint8_t rotate_faces(std::uint8_t faces, const Rotation& r);

// The set of cell types a configuration may use, looked up by name.
class Catalog {
 public:
  // The built-in catalog, equal to data/catalog/default.yaml (a test checks it).
  static const Catalog& default_catalog();

  // Adds a type and computes its symmetry group. Returns false if the name is taken.
  bool add(std::string name, CellClass cell_class, std::uint8_t functional, std::string mesh = {},
           std::shared_ptr<const TriangleMesh> mesh_geometry = {});

  std::optional<TypeIndex> find(std::string_view name) const;
  const CellType& type(TypeIndex i) const { return types_[i]; }
  const std::vector<CellType>& types() const { return types_; }
  std::size_t size() const { return types_.size(); }

  // Two orientations of a cell of type t are equivalent when they differ by a symmetry
  // of t: a = b * s for some s in the group (s acts on local axes).
  bool equivalent(TypeIndex t, const Rotation& a, const Rotation& b) const {
    return types_[t].is_symmetry(b.inverse() * a);
  }
  // Each orientation of type t (by index) as the least index of the orientations
  // equivalent to it: two orientations are equivalent exactly when their classes are equal
  // (the classes are the cosets a * G of the symmetry group G).
  std::array<int, 24> orientation_classes(TypeIndex t) const {
    std::array<int, 24> least{};
    for (const Rotation& a : Rotation::all()) {
      int l = a.index();
      for (const Rotation& b : Rotation::all())
        if (equivalent(t, a, b)) l = std::min(l, b.index());
      least[static_cast<std::size_t>(a.index())] = l;
    }
    return least;
  }

  // Where a catalog came from: "default" or the file's path (used to tell whether two
  // configurations share a catalog).
  std::string origin = "default";

 private:
  std::vector<CellType> types_;
  std::unordered_map<std::string, TypeIndex> by_name_;
};

}  // namespace cellsat
