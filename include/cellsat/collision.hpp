// The collision layer (DESIGN §4, §5 invariant 4): a collision world of the lattice's
// cells, the arm's geometry, a conservative sweep check of a whole joint motion and the
// motion's clearance. FCL does the geometry behind this header (docs/collision.md); no
// FCL type appears here, so only src/collision/ pays its compile time.
//
// The model: every cell is a cube of side 1 - 2·margin (margin 0.01: faces that only
// touch do not count), plus its type's functional mesh where it has one; the arm's links
// are boxes link_width × link_width along their segments (ArmPose link frames); the
// carried cells move rigidly with the moving end E, also shrunk by the margin. A motion
// collides when a link or a carried cell meets a staying cell, or two non-adjacent links
// meet (1-3, 1-4, 2-4), or a carried cell meets a link.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cellsat/arm.hpp"
#include "cellsat/catalog.hpp"
#include "cellsat/configuration.hpp"
#include "cellsat/plan.hpp"

namespace cellsat {

// DESIGN §4: cells (staying and carried) are shrunk by this much on every side.
inline constexpr double kCellMargin = 0.01;

// A cell in a CollisionWorld. A world built from a Configuration numbers its cells like
// the configuration (handle i is cell i); add_cell hands out the next number.
using WorldCell = std::uint32_t;
inline constexpr WorldCell kNoWorldCell = std::numeric_limits<WorldCell>::max();

// The cells that stay, as an FCL broadphase (a dynamic AABB tree) of shrunk cubes sharing
// one box geometry, and functional meshes as BVH models shared per mesh. Cells are added,
// removed and moved incrementally, without rebuilding the tree. Queries are const and
// may run concurrently on one world; changes may not run concurrently with anything.
// Invariant: the tree holds exactly the live cells (a cube and, where the type has one,
// its mesh each).
class CollisionWorld {
 public:
  explicit CollisionWorld(double margin = kCellMargin);
  // Every cell of `body` except those marked in `skip` (sized like body.cells(), or empty
  // for none); handles are the body's cell indices (skipped ones are not live).
  explicit CollisionWorld(const Configuration& body, const std::vector<bool>& skip = {},
                          double margin = kCellMargin);
  ~CollisionWorld();
  CollisionWorld(CollisionWorld&&) noexcept;
  CollisionWorld& operator=(CollisionWorld&&) noexcept;
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  // A new live cell; `id` names it in contact messages; `mesh` may be null.
  WorldCell add_cell(std::string id, Vec3i at, const Rotation& orientation,
                     std::shared_ptr<const TriangleMesh> mesh = {});
  // False when the handle is not a live cell.
  bool remove_cell(WorldCell cell);
  bool move_cell(WorldCell cell, Vec3i at, const Rotation& orientation);
  // A removed cell back at `at` (same handle, id and mesh). False when it is live or unknown.
  bool restore_cell(WorldCell cell, Vec3i at, const Rotation& orientation);

  // Builds and keeps the BVH model of a mesh, so that carried cells with that mesh do not
  // build it on every check (a world built from a Configuration does this for every mesh
  // of its catalog).
  void cache_mesh(const std::shared_ptr<const TriangleMesh>& mesh);

  bool live(WorldCell cell) const;
  std::size_t size() const;      // live cells
  WorldCell handles() const;     // handles ever issued: live ones are below this
  WorldCell find(std::string_view id) const;  // a live cell with that id, or kNoWorldCell
  const std::string& id(WorldCell cell) const;
  Vec3i at(WorldCell cell) const;
  double margin() const;

  // The live cells whose shrunk cube or mesh meets a box (centre and axes `pose`, half
  // extents `half`), sorted: the broadphase query every arm check uses.
  std::vector<WorldCell> cells_meeting_box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half) const;
  // The other live cells whose cube or mesh meets the functional mesh of `cell`, sorted;
  // empty when it has none or is not live. Shrunk cubes of a lattice never meet, so in a
  // body at rest a hit is a functional part reaching into another cell's (resting_overlap).
  std::vector<WorldCell> cells_meeting_mesh(WorldCell cell) const;
  // The least distance from that box to any live cell (cube or mesh), +inf when empty.
  double distance_to_box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half, WorldCell* nearest = nullptr) const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Two cells of `body` whose collision geometry meets where they rest: a functional mesh
// reaching into another cell's mesh or cube (two parts sharing one empty position, a
// nozzle and an antenna say). The first pair in cell order (lower index first), or nullopt.
// Such a body cannot be: neither cell could leave its place without its sweep meeting the
// other, so the planner calls a problem with one invalid (docs/collision.md).
std::optional<std::pair<CellIndex, CellIndex>> resting_overlap(const Configuration& body);
// What a user reads about such a pair: both cells (id or type, position), what meets, and
// why it matters.
std::string resting_overlap_message(const Configuration& body, std::pair<CellIndex, CellIndex> cells);

// A carried cell: its pose in the frame of the moving end E (a single payload held by its
// grip face has its centre at (0, 0, 0.5)), its functional mesh if any, its id.
struct CarriedCell {
  std::string id;
  Eigen::Isometry3d in_end = Eigen::Isometry3d::Identity();
  std::shared_ptr<const TriangleMesh> mesh;
};

// Rows [0, separate_end] are the separate phase, rows [dock_begin, n-1] the dock phase.
struct MotionPhases {
  std::size_t separate_end = 0;
  std::size_t dock_begin = 0;
};

// One motion of the arm: joint rows in the base frame B (placed in the world by
// base_frame = site_frame(base cell, base face)), interpolated linearly between rows.
struct ArmMotion {
  const ArmModel* arm = nullptr;
  Eigen::Isometry3d base_frame = Eigen::Isometry3d::Identity();
  const JointTrajectory* rows = nullptr;
  std::vector<CarriedCell> load;  // empty for a crawl
  WorldCell base_cell = kNoWorldCell;  // link 1 stands on it: that pair is never checked
  WorldCell from_cell = kNoWorldCell;  // crawls: the cells the moving end leaves and docks on
  WorldCell to_cell = kNoWorldCell;
  // Phase boundaries; when absent they are detected: the separate phase is the longest
  // run of first rows whose end E stays within arm.approach (+1e-6) of row 0's, the dock
  // phase the same for the last rows.
  std::optional<MotionPhases> phases;
};

MotionPhases motion_phases(const ArmMotion& motion);

// What touched what.
struct Contact {
  enum class Kind : std::uint8_t { link_cell, carried_cell, link_link, carried_link };
  Kind kind = Kind::link_cell;
  std::size_t row = 0;  // between rows `row` and `row + 1` (or at `row` for a single pose)
  double param = 0.0;   // where: a fractional row index (row + fraction)
  double time = 0.0;    // seconds from the step's start, interpolated
  int link = 0;         // 1..4 (link_cell, link_link: the lower link, carried_link)
  int other_link = 0;   // link_link: the higher link
  int carried = -1;     // index into ArmMotion::load (carried_cell, carried_link)
  WorldCell cell = kNoWorldCell;  // link_cell, carried_cell
  std::string what;     // "link 3 meets cell 'c07'", "carried cell 't3' meets link 2"
};

struct SweepOptions {
  double epsilon = 1e-4;  // bisection stops when the inflation is below this: a contact
  // Skip link 4 against from_cell in the separate phase and against to_cell in the dock
  // phase. Off by default: with the margin the docked end never touches its cell, so no
  // filter is needed (docs/collision.md).
  bool ignore_docking_cells = false;
  bool self_collisions = true;
  // The body checked against the world first (0..3: links 1..4; 4 + p: carried cell p), or
  // -1 for the usual order. A contact found first limits the other bodies' search to the
  // stretches before it, so a caller sweeping candidates that meet the body in the same
  // place leads with the body the last one met (SweepResult::contact_body). The result
  // does not depend on it: the earliest contact, ties to the usual order.
  int lead_body = -1;
};

struct SweepResult {
  std::optional<Contact> contact;  // the first contact found (earliest segment first)
  std::size_t checks = 0;          // inflated boolean checks made
  int contact_body = -1;           // the contact's body against the world (as lead_body); -1: none or a self contact
  bool free() const { return !contact; }
  explicit operator bool() const { return !contact; }
};

// The conservative sweep check (docs/collision.md): never reports a motion free when the
// linear joint interpolation of its rows meets anything at any instant. A reported contact
// is within `epsilon` of a real one (up to the box inflation's corners).
SweepResult check_sweep(const CollisionWorld& world, const ArmMotion& motion, const SweepOptions& options = {});

// The un-inflated check of one pose, with the pair filters of the segment's phase
// (`separate`/`dock`: in that phase). This is what a dense sampling would test.
std::optional<Contact> check_pose(const CollisionWorld& world, const ArmMotion& motion, const Joints& q,
                                  bool separate = false, bool dock = false, const SweepOptions& options = {});

// The least distance between the arm (links and carried cells) and the staying cells over
// the rows outside the separate and dock phases, rows [separate_end, dock_begin] (when the
// phases overlap, the rows between the two boundaries). Link 1 is not measured against
// the base cell (0.01 away by construction). Self distances are not part of it.
struct Clearance {
  double rows_min = std::numeric_limits<double>::infinity();  // the least over those rows
  // A conservative lower bound over the whole interpolated transfer: each row's distance
  // minus the travel bound of half an adjacent segment, the least over rows and bodies.
  double lower_bound = std::numeric_limits<double>::infinity();
  std::size_t row = 0;  // where rows_min is reached
  std::string what;     // "link 4 to cell 'c2'"
  std::size_t queries = 0;
};
// How much motion_clearance measures.
//  - every_row: every body at every row (lower_bound as stated above).
//  - least_only: what rows_min, row and what need, which are the same as every_row's. A
//    body is not measured at a row where its distance at the row it was last measured at,
//    less the travel bound since then, is already more than the least so far plus 1e-6 (a
//    distance changes by no more than the body moves): that row cannot hold the least.
//    lower_bound then takes that floor for the row's distance, so it stays conservative
//    but is looser. What plan_checked_step_motion and the verifier use.
enum class ClearanceMeasure : std::uint8_t { every_row, least_only };
Clearance motion_clearance(const CollisionWorld& world, const ArmMotion& motion,
                           ClearanceMeasure measure = ClearanceMeasure::every_row);

// Per-segment travel bounds (docs/collision.md): between rows a and b of a linear
// joint-space segment no point of link k (0..3) moves more than bound[k], no point of the
// carried cells more than bound[4]. Σ_j |Δq_j| · R_jk with R_jk bounding the distance
// from joint j's axis to the body.
std::array<double, 5> travel_bounds(const ArmModel& arm, const std::vector<CarriedCell>& load, const Joints& a,
                                    const Joints& b);

// Per-segment chord deviation bounds (docs/collision.md §2.1): along the linear joint-space
// segment from a to b, at every fraction s of it, every point of link k (0..3) is within
// bound[k] of (1 − s)·p(a) + s·p(b), its chord between its positions at a and b; bound[4]
// for the carried cells. A second-order bound: it shrinks with the square of the joint
// changes. With `in_link` = i (0..3) the bounds hold in the frame of link i instead of
// frame B, for the bodies after link i (the self checks' frame; earlier bodies get 0).
std::array<double, 5> chord_deviation_bounds(const ArmModel& arm, const std::vector<CarriedCell>& load,
                                             const Joints& a, const Joints& b, int in_link = -1);

}  // namespace cellsat
