// The joint layer (DESIGN §5, the paper's §IV-D): the dense, timed joint rows of one step
// of the arm. The base end stays docked; the moving end
//   1. separates: backs `approach` straight out along the normal of the site it leaves,
//      orientation fixed, by inverse kinematics at every sample (continuous);
//   2. transfers: a joint-space trajectory of rest-to-rest fifth-order (quintic) segments
//      from the end of separate to the pose `approach` in front of the target site,
//      either direct or through seeded random via points (the paper samples five);
//   3. docks: the last `approach` straight in along the target site's normal.
// Every phase is rest-to-rest and timed to the arm's joint speed and acceleration limits
// (the transfer's quintic segments exactly, the straight phases, which follow a septic
// time scaling, from their IK joint rates), and rows are sampled so that no point of a
// link or of a carried cell moves more than a bound between two rows. See
// docs/joint-planning.md for the formulas and every choice made.
//
// Everything here computes: no printing, no files, no global state, no exceptions through
// these functions (failures are returned as data), randomness only from the caller's seed
// or engine.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cellsat/arm.hpp"
#include "cellsat/collision.hpp"
#include "cellsat/lattice.hpp"
#include "cellsat/plan.hpp"

namespace cellsat {

// ---- the quintic blend -----------------------------------------------------------------

// The rest-to-rest quintic s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on [0, 1] (clamped outside): s(0) = 0,
// s(1) = 1, and s', s'' vanish at both ends. Its peak speed is s'(½) = 15/8 and its peak
// acceleration |s''| = 10/√3, at τ = ½ ∓ √3/6.
double quintic_blend(double tau);
double quintic_blend_d1(double tau);  // ds/dτ
double quintic_blend_d2(double tau);  // d²s/dτ²
inline constexpr double kQuinticPeakSpeed = 1.875;                // max s'
inline constexpr double kQuinticPeakAccel = 5.773502691896257645;  // max |s''| = 10/√3

// The rest-to-rest septic s(τ) = 35τ⁴ − 84τ⁵ + 70τ⁶ − 20τ⁷ (clamped outside [0, 1]) that
// times the straight separate and dock phases: s', s'' and s''' vanish at both ends and
// s ∝ τ⁴ there, so a joint whose angle goes as √distance (leaving or reaching the stretched
// elbow, a singularity) still has a finite acceleration at the docked end, which the
// quintic (s ∝ τ³, angle ∝ τ^1.5) would not give. Peak speed 35/16, peak |s''| ≈ 7.513.
double septic_blend(double tau);
double septic_blend_d1(double tau);
double septic_blend_d2(double tau);

// The least duration T of a rest-to-rest quintic move by `delta` (radians per joint) within
// the arm's limits: T = max over joints of 1.875·|Δ|/max_speed and √(5.7735·|Δ|/max_accel).
// 0 for a zero move.
double quintic_duration(const ArmModel& arm, const Joints& delta);

// ---- density -----------------------------------------------------------------------------

// The carried cells: each one's pose in the frame of the moving end E (a unit cube centred
// at the pose's origin). A single carried cell held by its grip face has its centre at
// (0, 0, 0.5) in E; a group's other cells sit where they are relative to E.
using Payload = std::vector<Eigen::Isometry3d>;

// The largest displacement between joint vectors a and b of any point of the four link
// boxes (link_corners) and of the carried cubes. A point's displacement under a rigid map
// is convex in the point, so it is largest at a corner: this is exact, not a sample.
double max_travel(const ArmModel& arm, const Joints& a, const Joints& b, const Payload& payload = {});

struct RowTravel {
  double worst = 0.0;   // the largest travel between two consecutive rows
  std::size_t row = 0;  // it is between rows `row` and `row + 1`
};
// Over a finished trajectory (0 rows or 1 row: worst 0).
RowTravel max_row_travel(const ArmModel& arm, const JointTrajectory& rows, const Payload& payload = {});
// Whether no point moves more than `limit` between consecutive rows (DESIGN §5: 0.05).
bool rows_dense(const ArmModel& arm, const JointTrajectory& rows, const Payload& payload = {},
                double limit = 0.05);

// ---- docking solutions --------------------------------------------------------------------

// A docking key mask: bit k allows x_E along dock_pose(site, k) (arm.hpp).
inline constexpr std::uint8_t kAnyKey = 0x0F;

// The key whose dock_pose at `site` has rotation R_BE (within tol), if any.
std::optional<int> dock_key(const RelativeSite& site, const Eigen::Matrix3d& R_BE, double tol = 1e-6);

// One joint vector docking at a site, with its key and its distance from a reference.
struct DockChoice {
  Joints q = Joints::Zero();
  int key = 0;
  double distance = 0.0;  // Euclidean ‖q − near‖, radians
};
// All IK solutions docking at `site` with the allowed keys, nearest to `near` first (ties:
// lower key, then the lexicographically smaller q). A roll joint (θ1, θ5) at ±π is taken
// at the end of its range nearer to `near`.
std::vector<DockChoice> dock_choices(const ArmModel& arm, const RelativeSite& site, std::uint8_t keys,
                                     const Joints& near);

// ---- planning one motion -----------------------------------------------------------------

struct MotionCandidate;

// Scores a candidate (e.g. its clearance, once the collision layer exists): larger is
// better; NaN counts as −∞. It sees the whole candidate: its rows and phase boundaries.
using CandidateScorer = std::function<double(const MotionCandidate&)>;

// How plan_checked_step_motion picks among the collision-free candidates.
//  - freest: the one with the most clearance (DESIGN §6; what a plan's steps carry).
//  - first_free: the shortest collision-free one, clearance not measured (NaN). A search
//    only needs to know whether an edge has a motion, and most edges it evaluates are never
//    flown; the planner re-evaluates the steps it keeps with `freest` (same candidates, since
//    the candidates depend on the request and the seed only, and the same end posture).
enum class CandidatePick : std::uint8_t { freest, first_free };

// The straight phases of motions (the separate and dock lines, with their rows and
// durations) depend on the arm, these options, the docked pose, the posture there and the
// carried cells only, never on the body: a path search asks for the same lines thousands of
// times (sat16: 13,439 lines, 3,281 of them distinct), each some 70 IK solutions. A cache
// keeps them by those inputs, bit for bit, so a phase from it is exactly the one computed
// again. Bounded (`max_lines`; when full it starts over empty); safe to share between
// threads. MotionOracle makes one when its options have none, and the oracles made from
// its options share it.
class StraightCache;
std::shared_ptr<StraightCache> make_straight_cache(std::size_t max_lines = 16384);
struct StraightCacheStats {
  std::size_t lookups = 0, hits = 0, lines = 0;
};
StraightCacheStats straight_cache_stats(const StraightCache& cache);

struct JointPlanOptions {
  int candidates = 5;          // K random candidates, besides the direct one (the paper: 5)
  int via_points = 1;          // via points per random candidate
  double via_spread = 0.6;     // rad: each via point is the straight joint line's point plus
                               // a uniform offset in [−spread, spread] per joint, clamped to
                               // the joint limits (θ5 only when something is carried)
  double row_travel = 0.045;   // rows: no point moves more than this between rows (< 0.05)
  double max_joint_step = 0.05;  // rad: no joint moves more than this between rows; in the
                                 // straight phases a larger IK step means lost continuity
  double min_step = 1e-6;      // smallest phase-parameter step before continuity is declared lost
  double timing_safety = 1.1;  // factor on the straight phases' estimated durations (>= 1)
  int timing_samples = 64;     // IK samples along each straight phase for its joint rates (>= 4)
  // Lift candidates, after the random ones: for each height h, the transfer follows the
  // separate line on out to h beyond the approach, crosses, and comes down the dock line
  // from h beyond the approach, orientation fixed, through via points at most
  // `lift_spacing` apart on the lines (IK nearest the previous one). They take a carried
  // cell clear of its neighbours before it swings, which random via points seldom do
  // (docs/joint-planning.md). Empty: none.
  std::vector<double> lift_heights{0.4, 1.0};
  double lift_spacing = 0.2;
  CandidateScorer scorer;      // empty: pick the shortest transfer in joint space
  CandidatePick pick = CandidatePick::freest;  // plan_checked_step_motion only
  // Asked of each docking solution, nearest first, once its dock line is reachable: the
  // dock phase's rows as flown (from the approach pose in to the docked posture); a contact
  // (its description) passes that solution over for the next. Empty: none is refused.
  // plan_checked_step_motion sets it to sweep the rows against its scene.
  std::function<std::optional<std::string>(const JointTrajectory& dock_rows)> dock_contact;
  std::shared_ptr<StraightCache> straight_cache;  // empty: every straight phase is computed
};

// One candidate trajectory for the whole step.
struct MotionCandidate {
  JointTrajectory rows;  // separate, transfer, dock; t[0] = 0, strictly increasing
  // The transfer as quintic segments: waypoints[0] (end of separate), the via points, the
  // last one (start of dock); waypoint_times[i] is the step time at waypoints[i]. Segment
  // i runs from waypoint_times[i] to waypoint_times[i + 1] (equal times: a zero segment).
  std::vector<Joints> waypoints;
  std::vector<double> waypoint_times;
  double path_length = 0.0;         // joint-space length of the transfer: Σ ‖Δ waypoint‖ (rad)
  std::size_t transfer_first = 0;   // row where separate ends and transfer starts
  std::size_t dock_first = 0;       // row where transfer ends and dock starts
  double time_scale = 1.0;          // > 1 when the final row check had to slow the step down
  double duration() const { return rows.duration(); }
};

// The transfer of a candidate at step time t (clamped to the transfer): exactly what its
// quintic segments give; rows between transfer_first and dock_first lie on it.
Joints transfer_at(const MotionCandidate& candidate, double t);

// A motion in the base site's frame B (arm.hpp: relative_site).
struct MotionRequest {
  Joints start = Joints::Zero();  // docked at `from` (within 1e-6), in frame B
  RelativeSite from;              // the site the moving end leaves
  RelativeSite to;                // the site it docks at (a carry: the grip face's new pose)
  std::uint8_t keys = kAnyKey;    // allowed docking keys at `to`; a carry allows exactly one
  Payload payload;                // carried cells in E's frame; empty for a crawl
};

struct JointMotion {
  std::vector<MotionCandidate> candidates;  // [0]: direct; then the random ones, in draw
                                            // order; then the lift candidates
  std::size_t chosen = 0;                   // the scorer's pick (default: shortest transfer)
  Joints target = Joints::Zero();           // docked at `to`: the last row of every candidate
  int target_key = 0;                       // x_E along dock_pose(to, target_key)
  double separate_duration = 0.0;
  double dock_duration = 0.0;
  const MotionCandidate& best() const { return candidates[chosen]; }
};

enum class MotionFailure : std::uint8_t {
  none,
  invalid_request,         // options, arm limits or start not usable (non-finite, outside limits)
  start_not_docked,        // forward(start) does not dock at `from`
  no_target_ik,            // no IK solution docks at `to` with the allowed keys
  separate_unreachable,    // a point of the separate line has no IK solution within the limits
  separate_discontinuous,  // IK jumps along the separate line (a singularity or a joint limit)
  dock_unreachable,        // the same for the dock line, for every target solution
  dock_discontinuous,
  scorer_failed,           // the scorer threw
  collision,               // every candidate meets the body or the arm itself (checked motions)
  dock_collision,          // every docking solution at `to` meets the body in its dock phase
                           // (checked motions; like no_target_ik and dock_*, whatever the start)
  internal,                // e.g. out of memory
};
std::string_view to_string(MotionFailure f);

struct MotionResult {
  std::optional<JointMotion> motion;
  MotionFailure failure = MotionFailure::none;
  std::string reason;  // a sentence naming what failed and where; empty on success
  explicit operator bool() const { return motion.has_value(); }
};

// Plans one motion: the separate phase from `start`, the target solution (among the IK
// solutions at `to` with the allowed keys, nearest to `start` first; the next one is tried
// when a nearer one's dock line fails), the dock phase, and 1 + K transfer candidates. Via
// points draw from `rng` (5 draws of 64 bits per via point).
MotionResult plan_motion(const ArmModel& arm, const MotionRequest& request, const JointPlanOptions& options,
                         std::mt19937_64& rng);
// The same with a fresh std::mt19937_64(seed).
MotionResult plan_motion(const ArmModel& arm, const MotionRequest& request, const JointPlanOptions& options = {},
                         std::uint64_t seed = 0);

// Whether the moving end, docked at `from` in posture `start` (frame B), can back straight
// out along from's normal: MotionFailure::none when it can, else separate_unreachable (a
// point of the line has no IK solution within the limits: no motion from this posture
// leaves `from`, and none could have docked there) or separate_discontinuous, or
// start_not_docked / invalid_request for a bad `start`. No payload, no collision check.
MotionFailure separate_failure(const ArmModel& arm, const RelativeSite& from, const Joints& start,
                               const JointPlanOptions& options = {});

// The candidate a scorer picks: the largest score (NaN as −∞), ties to the shorter
// transfer, then the lower index. Without a scorer: the shortest transfer (the direct
// candidate, by the triangle inequality). nullopt when there is no candidate or the scorer
// throws.
std::optional<std::size_t> pick_candidate(const std::vector<MotionCandidate>& candidates,
                                          const CandidateScorer& scorer = {});

// ---- the same in world terms -----------------------------------------------------------

// One step with world sites, as a plan writes it. Rows come out in frame B =
// site_frame(base_cell, base_face), as the plan stores them.
struct StepMotionRequest {
  Vec3i base_cell;
  Dir base_face = Dir::pz;
  Vec3i from_cell;
  Dir from_face = Dir::pz;
  Vec3i to_cell;  // a carry: where the held cell lands
  Dir to_face = Dir::pz;
  Joints start = Joints::Zero();  // docked at `from`, in frame B
  // World orientation E must have at the end (a carry: fixed by the payload's landing
  // orientation, see carry_goal); nullopt: any of the four keys.
  std::optional<Eigen::Matrix3d> end_rotation;
  std::vector<Eigen::Isometry3d> payload_world;  // the carried cells' world poses at the start
};
MotionResult plan_step_motion(const ArmModel& arm, const StepMotionRequest& request,
                              const JointPlanOptions& options = {}, std::uint64_t seed = 0);


// The payload in E's frame from world poses, E at `end_world` (= B · forward_end(start)).
Payload payload_in_end(const Eigen::Isometry3d& end_world, const std::vector<Eigen::Isometry3d>& cells_world);

// Where the moving end must dock for a carry: the held cell (world pose `held_start`, the
// end docked on it at `end_start_world`) lands at `at` in `orientation`. The end moves
// with it rigidly: E_end = (landing · held_start⁻¹) · E_start. nullopt when E_start is not
// docked on a lattice face (its rotation is not a lattice rotation within 1e-6).
struct CarryGoal {
  Vec3i to_cell;
  Dir to_face = Dir::pz;           // the grip face in the new pose
  Eigen::Matrix3d end_rotation;    // E's world orientation at the end
};
std::optional<CarryGoal> carry_goal(const Eigen::Isometry3d& end_start_world, const Eigen::Isometry3d& held_start,
                                    Vec3i at, const Rotation& orientation);

// ---- checked against the body (the collision layer) ---------------------------------------

// Where a step's motion happens: the cells that stay (a world without the carried ones),
// and which of them the arm stands on, leaves and docks at (collision.hpp: ArmMotion).
// Carried cells' meshes and ids, in the order of StepMotionRequest::payload_world.
struct MotionScene {
  const CollisionWorld* world = nullptr;
  WorldCell base_cell = kNoWorldCell;
  WorldCell from_cell = kNoWorldCell;  // crawls: the cell the moving end leaves
  WorldCell to_cell = kNoWorldCell;    // crawls: the cell it docks on
  std::vector<std::string> load_ids;
  std::vector<std::shared_ptr<const TriangleMesh>> load_meshes;  // may be empty or hold nulls
};

// A step motion whose rows are collision-free, and its clearance (collision.hpp:
// motion_clearance(...).rows_min, what a plan step records).
struct CheckedMotion {
  // Its candidates' rows are built only for those the pick visited (in transfer-length
  // order; first_free stops at the first free one): the others keep empty rows.
  JointMotion motion;
  double clearance = 0.0;
  std::vector<double> scores;  // per candidate: its clearance, NaN where it collides or where it was
                               // dropped unswept or half-measured because it could not win (checked.cpp)
};
struct CheckedMotionResult {
  std::optional<CheckedMotion> motion;
  MotionFailure failure = MotionFailure::none;
  std::string reason;
  // A collision in the separate phase every candidate shares: the id of the body cell it
  // meets (empty when it meets a link, or the failure is elsewhere). No candidate of this
  // motion can leave while that cell stands there.
  std::string stuck_on;
  explicit operator bool() const { return motion.has_value(); }
};

// plan_step_motion, with every candidate swept against the scene (check_sweep) and scored
// by its clearance; the freest candidate wins (ties: shorter transfer, lower index). With
// options.pick == first_free the shortest collision-free candidate wins unmeasured
// (clearance NaN); it is collision-free exactly when the freest pick is. Fails
// with MotionFailure::collision, naming the direct candidate's contact, when every
// candidate collides. `options.scorer` is ignored.
CheckedMotionResult plan_checked_step_motion(const ArmModel& arm, const StepMotionRequest& request,
                                             const MotionScene& scene, const JointPlanOptions& options = {},
                                             std::uint64_t seed = 0);

// Whether a carry can dock at its landing from its base at all, whatever posture it
// starts in: some docking solution at `to` (any of the four keys) has a reachable,
// continuous dock line that clears the scene with the carried cells at their landed
// poses. The dock phase plan_checked_step_motion plans is one of these lines (the start
// only orders them and fixes the key), so false means every carry from that base to that
// landing fails there; plan_carry asks before it spends any motion evaluation
// (PathFailure::no_landing). An internal error answers true (an evaluation then reports it).
// `met`, when given and the answer is false, gets the id of the body cell each dock line's
// first contact was with (a link's or a carried cell's), one entry per line that met one.
struct LandingRequest {
  Vec3i base_cell;
  Dir base_face = Dir::pz;
  Vec3i to_cell;  // the held cell, landed
  Dir to_face = Dir::pz;  // the grip face, landed
  std::vector<Eigen::Isometry3d> payload_landed;  // the carried cells' world poses after landing
};
bool landing_docks(const ArmModel& arm, const LandingRequest& request, const MotionScene& scene,
                   const JointPlanOptions& options = {}, std::vector<std::string>* met = nullptr);

}  // namespace cellsat
