// Cell types (DESIGN §2): a class and the local faces that carry no standard interface.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "cellsat/lattice.hpp"

namespace cellsat {

enum class CellClass : std::uint8_t { basic, specialized };
std::string_view to_string(CellClass c);

using TypeIndex = std::uint16_t;

// A cell type. Invariant (kept by Catalog::add): `symmetry` holds exactly the rotations
// (bit i = Rotation::from_index(i)) that map the functional local faces onto themselves.
struct CellType {
  std::string name;
  CellClass cell_class = CellClass::basic;
  std::uint8_t functional = 0;  // bit(Dir) of each functional local face
  std::string mesh;             // path of the functional mesh, resolved by io; may be empty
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
  bool add(std::string name, CellClass cell_class, std::uint8_t functional, std::string mesh = {});

  std::optional<TypeIndex> find(std::string_view name) const;
  const CellType& type(TypeIndex i) const { return types_[i]; }
  const std::vector<CellType>& types() const { return types_; }
  std::size_t size() const { return types_.size(); }

  // Two orientations of a cell of type t are equivalent when they differ by a symmetry
  // of t: a = b * s for some s in the group (s acts on local axes).
  bool equivalent(TypeIndex t, const Rotation& a, const Rotation& b) const {
    return types_[t].is_symmetry(b.inverse() * a);
  }

  // Where a catalog came from: "default" or the file's path (used to tell whether two
  // configurations share a catalog).
  std::string origin = "default";

 private:
  std::vector<CellType> types_;
  std::unordered_map<std::string, TypeIndex> by_name_;
};

}  // namespace cellsat
