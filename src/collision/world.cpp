// CollisionWorld: the staying cells as an FCL dynamic AABB tree (docs/collision.md).
// One shared box geometry of side 1 - 2·margin for every cell; meshes as BVH models
// (OBBRSS) shared per mesh. Cells change incrementally: setTransform, computeAABB, then
// the manager's update of that one object, never a rebuild.
#include <algorithm>
#include <limits>
#include <utility>

#include "fcl_world.hpp"

namespace cellsat {

std::shared_ptr<FclMesh> make_bvh(const TriangleMesh& mesh) {
  auto bvh = std::make_shared<FclMesh>();
  std::vector<fcl::Vector3d> points(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  bvh->beginModel(static_cast<int>(triangles.size()), static_cast<int>(points.size()));
  bvh->addSubModel(points, triangles);
  bvh->endModel();
  bvh->computeLocalAABB();
  return bvh;
}

fcl::Transform3d cell_transform(Vec3i at, const Rotation& orientation) { return cell_pose(at, orientation); }

std::shared_ptr<FclMesh> CollisionWorld::Impl::bvh_for(const std::shared_ptr<const TriangleMesh>& mesh) {
  if (!mesh) return nullptr;
  auto it = bvhs.find(mesh.get());
  if (it != bvhs.end()) return it->second.bvh;
  auto bvh = make_bvh(*mesh);
  bvhs.emplace(mesh.get(), CachedMesh{mesh, bvh});
  return bvh;
}

void CollisionWorld::Impl::place(Entry& e, WorldCell) {
  const fcl::Transform3d t = cell_transform(e.at, e.orientation);
  e.box->setTransform(t);
  e.box->computeAABB();
  if (e.mesh_object) {
    e.mesh_object->setTransform(t);
    e.mesh_object->computeAABB();
  }
}

namespace {
std::unique_ptr<CollisionWorld::Impl> make_impl(double margin) {
  auto impl = std::make_unique<CollisionWorld::Impl>();
  impl->margin = margin;
  const double side = 1.0 - 2.0 * margin;
  impl->cube = std::make_shared<fcl::Boxd>(side, side, side);
  impl->cube->computeLocalAABB();
  impl->manager = std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();
  return impl;
}
}  // namespace

CollisionWorld::CollisionWorld(double margin) : impl_(make_impl(margin)) { impl_->manager->setup(); }

CollisionWorld::CollisionWorld(const Configuration& body, const std::vector<bool>& skip, double margin)
    : impl_(make_impl(margin)) {
  // The catalog's meshes first, so carried cells of any type find their model cached.
  for (const CellType& t : body.catalog().types()) impl_->bvh_for(t.mesh_geometry);
  std::vector<FclObject*> objects;
  impl_->cells.resize(body.size());
  for (CellIndex i = 0; i < body.size(); ++i) {
    const Cell& c = body.cell(i);
    Impl::Entry& e = impl_->cells[i];
    e.id = c.id;
    e.at = c.at;
    e.orientation = c.orientation;
    e.mesh = body.type_of(i).mesh_geometry;
    e.box = std::make_unique<FclObject>(impl_->cube);
    e.box->setUserData(tag(i));
    if (e.mesh) {
      e.mesh_object = std::make_unique<FclObject>(impl_->bvh_for(e.mesh));
      e.mesh_object->setUserData(tag(i));
    }
    impl_->place(e, i);
    if (!skip.empty() && skip[i]) continue;
    e.live = true;
    ++impl_->live_count;
    impl_->by_id.emplace(e.id, i);
    objects.push_back(e.box.get());
    if (e.mesh_object) objects.push_back(e.mesh_object.get());
  }
  impl_->manager->registerObjects(objects);  // one bulk build
  impl_->manager->setup();
}

CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;

WorldCell CollisionWorld::add_cell(std::string id, Vec3i at, const Rotation& orientation,
                                   std::shared_ptr<const TriangleMesh> mesh) {
  const auto h = static_cast<WorldCell>(impl_->cells.size());
  Impl::Entry e;
  e.id = std::move(id);
  e.at = at;
  e.orientation = orientation;
  e.mesh = std::move(mesh);
  e.box = std::make_unique<FclObject>(impl_->cube);
  e.box->setUserData(tag(h));
  if (e.mesh) {
    e.mesh_object = std::make_unique<FclObject>(impl_->bvh_for(e.mesh));
    e.mesh_object->setUserData(tag(h));
  }
  impl_->place(e, h);
  impl_->cells.push_back(std::move(e));
  Impl::Entry& added = impl_->cells.back();
  added.live = true;
  ++impl_->live_count;
  impl_->by_id.emplace(added.id, h);
  impl_->manager->registerObject(added.box.get());
  if (added.mesh_object) impl_->manager->registerObject(added.mesh_object.get());
  impl_->manager->setup();
  return h;
}

bool CollisionWorld::remove_cell(WorldCell cell) {
  if (!live(cell)) return false;
  Impl::Entry& e = impl_->cells[cell];
  impl_->manager->unregisterObject(e.box.get());
  if (e.mesh_object) impl_->manager->unregisterObject(e.mesh_object.get());
  e.live = false;
  --impl_->live_count;
  auto range = impl_->by_id.equal_range(e.id);
  for (auto it = range.first; it != range.second; ++it)
    if (it->second == cell) {
      impl_->by_id.erase(it);
      break;
    }
  return true;
}

bool CollisionWorld::move_cell(WorldCell cell, Vec3i at, const Rotation& orientation) {
  if (!live(cell)) return false;
  Impl::Entry& e = impl_->cells[cell];
  e.at = at;
  e.orientation = orientation;
  impl_->place(e, cell);
  impl_->manager->update(e.box.get());
  if (e.mesh_object) impl_->manager->update(e.mesh_object.get());
  return true;
}

bool CollisionWorld::restore_cell(WorldCell cell, Vec3i at, const Rotation& orientation) {
  if (cell >= impl_->cells.size() || impl_->cells[cell].live) return false;
  Impl::Entry& e = impl_->cells[cell];
  e.at = at;
  e.orientation = orientation;
  impl_->place(e, cell);
  e.live = true;
  ++impl_->live_count;
  impl_->by_id.emplace(e.id, cell);
  impl_->manager->registerObject(e.box.get());
  if (e.mesh_object) impl_->manager->registerObject(e.mesh_object.get());
  impl_->manager->setup();
  return true;
}

void CollisionWorld::cache_mesh(const std::shared_ptr<const TriangleMesh>& mesh) { impl_->bvh_for(mesh); }

bool CollisionWorld::live(WorldCell cell) const { return cell < impl_->cells.size() && impl_->cells[cell].live; }
std::size_t CollisionWorld::size() const { return impl_->live_count; }
WorldCell CollisionWorld::handles() const { return static_cast<WorldCell>(impl_->cells.size()); }
WorldCell CollisionWorld::find(std::string_view id) const {
  auto it = impl_->by_id.find(std::string(id));
  return it == impl_->by_id.end() ? kNoWorldCell : it->second;
}
const std::string& CollisionWorld::id(WorldCell cell) const { return impl_->cells[cell].id; }
Vec3i CollisionWorld::at(WorldCell cell) const { return impl_->cells[cell].at; }
double CollisionWorld::margin() const { return impl_->margin; }

namespace {

struct GatherData {
  fcl::CollisionRequestd request = collision_request();
  std::vector<WorldCell> hits;
};

bool gather(FclObject* a, FclObject* b, void* data) {
  auto* d = static_cast<GatherData*>(data);
  fcl::CollisionResultd result;
  if (fcl::collide(a, b, d->request, result) > 0) {
    const WorldCell c = untag(a) != kNoWorldCell ? untag(a) : untag(b);
    d->hits.push_back(c);
  }
  return false;  // all of them
}

struct NearestData {
  fcl::DistanceRequestd request = distance_request();
  double best = std::numeric_limits<double>::infinity();
  WorldCell nearest = kNoWorldCell;
};

bool nearest(FclObject* a, FclObject* b, void* data, double& dist) {
  auto* d = static_cast<NearestData*>(data);
  if (mesh_farther_than(a, b, d->best) || mesh_farther_than(b, a, d->best)) {
    dist = d->best;
    return false;
  }
  fcl::DistanceResultd result;
  double v = fcl::distance(a, b, d->request, result);
  if (v < 0) v = 0;  // FCL reports a penetration as a negative or zero distance
  if (v < d->best) {
    d->best = v;
    d->nearest = untag(a) != kNoWorldCell ? untag(a) : untag(b);
  }
  dist = d->best;
  return d->best <= 0;
}

// The query is a world cell's own mesh object: its own objects are skipped.
struct MeshHitData {
  WorldCell self = kNoWorldCell;
  fcl::CollisionRequestd request = collision_request();
  std::vector<WorldCell> hits;
};

bool mesh_hit(FclObject* a, FclObject* b, void* data) {
  auto* d = static_cast<MeshHitData*>(data);
  const WorldCell ca = untag(a), cb = untag(b);
  const WorldCell other = ca == d->self ? cb : ca;
  if (other == d->self || other == kNoWorldCell) return false;
  fcl::CollisionResultd result;
  if (fcl::collide(a, b, d->request, result) > 0) d->hits.push_back(other);
  return false;  // all of them
}

}  // namespace

std::vector<WorldCell> CollisionWorld::cells_meeting_mesh(WorldCell cell) const {
  if (!live(cell)) return {};
  const Impl::Entry& e = impl_->cells[cell];
  if (!e.mesh_object) return {};
  MeshHitData d;
  d.self = cell;
  impl_->manager->collide(e.mesh_object.get(), &d, mesh_hit);
  std::sort(d.hits.begin(), d.hits.end());
  d.hits.erase(std::unique(d.hits.begin(), d.hits.end()), d.hits.end());
  return d.hits;
}

std::optional<std::pair<CellIndex, CellIndex>> resting_overlap(const Configuration& body) {
  const CollisionWorld world(body);
  std::optional<std::pair<CellIndex, CellIndex>> first;
  for (CellIndex i = 0; i < body.size(); ++i)
    for (WorldCell j : world.cells_meeting_mesh(i)) {
      const std::pair<CellIndex, CellIndex> p{std::min<CellIndex>(i, j), std::max<CellIndex>(i, j)};
      if (!first || p < *first) first = p;
    }
  return first;
}

std::string resting_overlap_message(const Configuration& body, std::pair<CellIndex, CellIndex> cells) {
  const auto name = [&](CellIndex i) {
    const Cell& c = body.cell(i);
    const std::string where = body.type_of(i).name + " at " + to_string(c.at);
    return c.id.empty() ? "the " + where : "'" + c.id + "' (" + where + ")";
  };
  const auto [a, b] = cells;
  const std::string why = ": neither cell could leave its place without meeting the other";
  if (body.type_of(a).mesh_geometry && body.type_of(b).mesh_geometry)
    return "the functional parts of " + name(a) + " and " + name(b) +
           " meet where the cells rest (both reach into one empty position)" + why;
  // A mesh that reaches another cell's cube (not possible with the default catalog's meshes).
  const bool a_reaches = static_cast<bool>(body.type_of(a).mesh_geometry);
  return "the functional part of " + name(a_reaches ? a : b) + " meets " + name(a_reaches ? b : a) +
         " where the cells rest" + why;
}

std::vector<WorldCell> CollisionWorld::cells_meeting_box(const Eigen::Isometry3d& pose,
                                                         const Eigen::Vector3d& half) const {
  auto box = std::make_shared<fcl::Boxd>(2 * half);
  FclObject query(box, pose);
  query.computeAABB();
  GatherData d;
  impl_->manager->collide(&query, &d, gather);
  std::sort(d.hits.begin(), d.hits.end());
  d.hits.erase(std::unique(d.hits.begin(), d.hits.end()), d.hits.end());
  return d.hits;
}

double CollisionWorld::distance_to_box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half,
                                       WorldCell* nearest_cell) const {
  auto box = std::make_shared<fcl::Boxd>(2 * half);
  FclObject query(box, pose);
  query.computeAABB();
  NearestData d;
  if (impl_->live_count > 0) impl_->manager->distance(&query, &d, nearest);
  if (nearest_cell) *nearest_cell = d.nearest;
  return d.best;
}

}  // namespace cellsat
