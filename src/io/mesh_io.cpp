// Functional meshes read with assimp (any format it reads; the default catalog ships
// ASCII STL). assimp stays private to cellsat_io.
#include "mesh_io.hpp"

#include <cmath>
#include <cstdio>
#include <exception>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

namespace cellsat::io::detail {

namespace {

void collect(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent, TriangleMesh& out) {
  const aiMatrix4x4 t = parent * node.mTransformation;
  for (unsigned i = 0; i < node.mNumMeshes; ++i) {
    const aiMesh& m = *scene.mMeshes[node.mMeshes[i]];
    const auto base = static_cast<std::uint32_t>(out.vertices.size());
    for (unsigned v = 0; v < m.mNumVertices; ++v) {
      const aiVector3D p = t * m.mVertices[v];
      out.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
      const aiFace& face = m.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines are not surfaces
      out.triangles.push_back({base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) collect(scene, *node.mChildren[c], t, out);
}

std::string point(const Eigen::Vector3d& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.6g, %.6g, %.6g)", v.x(), v.y(), v.z());
  return buf;
}

}  // namespace

MeshRead read_mesh(const std::string& path) {
  MeshRead out;
  try {
    Assimp::Importer importer;
    const aiScene* scene =
        importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
    if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
      const char* why = importer.GetErrorString();
      out.error = std::string("assimp cannot read it: ") + (why && *why ? why : "unknown error");
      return out;
    }
    auto mesh = std::make_shared<TriangleMesh>();
    collect(*scene, *scene->mRootNode, aiMatrix4x4(), *mesh);
    if (mesh->triangles.empty()) {
      out.error = "it holds no triangle";
      return out;
    }
    for (const Eigen::Vector3d& v : mesh->vertices)
      if (!v.allFinite()) {
        out.error = "it has a vertex that is not a finite number";
        return out;
      }
    out.mesh = std::move(mesh);
  } catch (const std::exception& e) {
    out.error = std::string("assimp failed: ") + e.what();
  }
  return out;
}

std::string mesh_outside(const TriangleMesh& mesh, std::uint8_t functional) {
  constexpr double slack = 1e-9;
  auto inside = [&](const Eigen::Vector3d& v, int axis, int sign) {
    // The cell [-0.5, 0.5]³, stretched over the position in front of face (axis, sign).
    for (int a = 0; a < 3; ++a) {
      double lo = -0.5, hi = 0.5;
      if (a == axis) (sign > 0 ? hi : lo) = sign * 1.5;
      if (v[a] < lo - slack || v[a] > hi + slack) return false;
    }
    return true;
  };
  for (const auto& t : mesh.triangles) {
    bool ok = false;
    for (int axis = -1; axis < 3 && !ok; ++axis)
      for (int sign : {1, -1}) {
        if (axis >= 0 && !(functional & bit(make_dir(axis, sign)))) continue;
        if (inside(mesh.vertices[t[0]], axis, sign) && inside(mesh.vertices[t[1]], axis, sign) &&
            inside(mesh.vertices[t[2]], axis, sign)) {
          ok = true;
          break;
        }
      }
    if (!ok)
      return "its triangle " + point(mesh.vertices[t[0]]) + " " + point(mesh.vertices[t[1]]) + " " +
             point(mesh.vertices[t[2]]) +
             " reaches outside the cell and the positions in front of the type's functional faces";
  }
  return {};
}

}  // namespace cellsat::io::detail
