// Functional meshes (DESIGN §2): read with assimp into a TriangleMesh, in the cell's local
// frame, for catalog_io.cpp. Never throws.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "cellsat/catalog.hpp"

namespace cellsat::io::detail {

struct MeshRead {
  std::shared_ptr<const TriangleMesh> mesh;  // null on failure
  std::string error;                         // why, when null
};

// Every triangle of every mesh in the file, node transforms applied, identical vertices
// joined. Fails when assimp cannot read the file or it holds no triangle.
MeshRead read_mesh(const std::string& path);

// Empty when every triangle lies in the cell or in the position in front of one of the
// `functional` local faces (each triangle within one such 1 × 1 × 2 box, 1e-9 slack);
// else a description of the first triangle that does not.
std::string mesh_outside(const TriangleMesh& mesh, std::uint8_t functional);

}  // namespace cellsat::io::detail
