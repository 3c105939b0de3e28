// Inside the collision layer only: the FCL objects behind CollisionWorld and the small
// helpers the sweep uses. Every FCL include of the project is here or in the .cpp files
// of this folder (FCL costs 2-4 s of compile time per file).
#pragma once

#include <cstdint>
#include <memory>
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
