// Inside the collision layer only: the FCL objects behind CollisionWorld and the small
// helpers the sweep uses. Every FCL include of the project is here or in the .cpp files
// of this folder (FCL costs 2-4 s of compile time per file).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include "box_sat.hpp"
#include "cellsat/collision.hpp"

namespace cellsat {

using FclObject = fcl::CollisionObjectd;
using FclMesh = fcl::BVHModel<fcl::OBBRSSd>;

// FINDINGS: FCL's default GJK solver (libccd) gets distances wrong on lattice-aligned
// poses. Every request of this layer is made here, with the independent solver.
inline fcl::CollisionRequestd collision_request() {
  fcl::CollisionRequestd r(1 /* max contacts */, false /* no contact points */);
  r.gjk_solver_type = fcl::GST_INDEP;
  return r;
}
inline fcl::DistanceRequestd distance_request() {
  fcl::DistanceRequestd r(false /* no nearest points */);
  r.gjk_solver_type = fcl::GST_INDEP;
  return r;
}

// A BVH model of a triangle mesh, in the mesh's own (cell-local) frame.
std::shared_ptr<FclMesh> make_bvh(const TriangleMesh& mesh);

// World objects carry their cell's handle + 1 as user data; query objects carry none.
inline void* tag(WorldCell c) { return reinterpret_cast<void*>(static_cast<std::uintptr_t>(c) + 1); }
inline WorldCell untag(const FclObject* o) {
  const auto v = reinterpret_cast<std::uintptr_t>(o->getUserData());
  return v == 0 ? kNoWorldCell : static_cast<WorldCell>(v - 1);
}

// The half extents of a box object (its geometry must be an fcl::Boxd).
inline Eigen::Vector3d box_half(const FclObject* o) {
  return 0.5 * static_cast<const fcl::Boxd&>(*o->collisionGeometry()).side;
}
// A box query and a world cell's functional mesh's local bounding box (an oriented box in
// the cell's frame, which holds the whole mesh), as boxes_apart sees them: parted by more
// than `margin`, the query is farther than that from the mesh. FCL's mesh tests cost
// several times a box test, and the broadphase only compares world-axis-aligned boxes,
// which for a tilted link are much larger than the link. False (no bound) when the query is
// not a box or the candidate not a mesh.
inline bool mesh_box_apart(const FclObject* query, const FclObject* cell_obj, double margin) {
  if (cell_obj->getObjectType() != fcl::OT_BVH || query->getNodeType() != fcl::GEOM_BOX) return false;
  const fcl::AABBd& local = cell_obj->collisionGeometry()->aabb_local;
  const Eigen::Isometry3d mesh_box = cell_obj->getTransform() * Eigen::Translation3d(local.center());
  return boxes_apart(query->getTransform(), box_half(query), mesh_box, 0.5 * (local.max_ - local.min_), margin);
}
// Whether two box objects meet: no separating axis parts them (boxes_apart; touching
// counts, as in FCL's box-box test). Exact up to boxes_apart's epsilon, and several times
// cheaper than fcl::collide, which builds a contact for every meeting pair.
// Empty when either object is not a box.
inline std::optional<bool> boxes_touch(const FclObject* a, const FclObject* b) {
  if (a->getNodeType() != fcl::GEOM_BOX || b->getNodeType() != fcl::GEOM_BOX) return std::nullopt;
  return !boxes_apart(a->getTransform(), box_half(a), b->getTransform(), box_half(b));
}
// Whether a box object meets a mesh object (a world cell's BVH model), by the triangle-box
// test of each triangle in the mesh's frame (box_meets_triangles): exact, like FCL's, which
// fits a bounding volume around the box by an eigen decomposition on every call. Empty when
// the pair is not a box and a mesh.
inline std::optional<bool> box_meets_mesh(const FclObject* query, const FclObject* cell_obj) {
  if (cell_obj->getObjectType() != fcl::OT_BVH || query->getNodeType() != fcl::GEOM_BOX) return std::nullopt;
  const auto& mesh = static_cast<const FclMesh&>(*cell_obj->collisionGeometry());
  const Eigen::Isometry3d local = cell_obj->getTransform().inverse() * query->getTransform();
  return box_meets_triangles(local, box_half(query), mesh.vertices, mesh.tri_indices,
                             static_cast<std::size_t>(mesh.num_tris));
}
// Two box objects are farther apart than `best` (a separating axis parts them by more):
// a distance query need not ask FCL for the pair. False when either is not a box.
inline bool box_farther_than(const FclObject* a, const FclObject* b, double best) {
  if (!std::isfinite(best) || a->getNodeType() != fcl::GEOM_BOX || b->getNodeType() != fcl::GEOM_BOX) return false;
  return boxes_apart(a->getTransform(), box_half(a), b->getTransform(), box_half(b), best + 1e-9);
}
// The query box cannot meet the mesh (its bounding box is more than 1e-9 away).
inline bool misses_mesh_box(const FclObject* query, const FclObject* cell_obj) {
  return mesh_box_apart(query, cell_obj, 1e-9);
}
// The mesh cannot be nearer to the query than `best`: a separating axis parts its bounding
// box from the query by more.
inline bool mesh_farther_than(const FclObject* query, const FclObject* cell_obj, double best) {
  return std::isfinite(best) && mesh_box_apart(query, cell_obj, best + 1e-9);
}

struct CollisionWorld::Impl {
  double margin = kCellMargin;
  std::shared_ptr<fcl::Boxd> cube;  // every cell's shrunk cube
  struct Entry {
    std::string id;
    Vec3i at;
    Rotation orientation;
    bool live = false;
    std::shared_ptr<const TriangleMesh> mesh;
    std::unique_ptr<FclObject> box;
    std::unique_ptr<FclObject> mesh_object;  // null without a mesh
  };
  std::vector<Entry> cells;
  std::unordered_multimap<std::string, WorldCell> by_id;
  // BVH models shared by every cell (and carried cell) of one mesh. The shared_ptr key
  // keeps the mesh alive while its pointer is the map key.
  struct CachedMesh {
    std::shared_ptr<const TriangleMesh> mesh;
    std::shared_ptr<FclMesh> bvh;
  };
  std::unordered_map<const TriangleMesh*, CachedMesh> bvhs;
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> manager;
  std::size_t live_count = 0;

  std::shared_ptr<FclMesh> bvh_for(const std::shared_ptr<const TriangleMesh>& mesh);
  // The cached model, or null when this world has never seen the mesh.
  std::shared_ptr<FclMesh> cached_bvh(const TriangleMesh* mesh) const {
    auto it = bvhs.find(mesh);
    return it == bvhs.end() ? nullptr : it->second.bvh;
  }
  void place(Entry& e, WorldCell h);
};

// Where a cell's objects go for its pose.
fcl::Transform3d cell_transform(Vec3i at, const Rotation& orientation);

}  // namespace cellsat
