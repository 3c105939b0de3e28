// The path layer (DESIGN §6, the paper's Fig. 6 middle layer): sequences of arm motions
// (crawls and carries between footholds) for one task, found by a search over docked arm
// states whose edges are motions the joint layer can really plan in context, checked
// against the body with the collision layer. See docs/path-planning.md.
//
//  - MotionOracle: for one body state, whether one step of the arm is possible (reach
//    table first, then IK at both ends, then plan_checked_step_motion against the body
//    without the carried cell), evaluated lazily and cached; it returns the plan Step.
//  - plan_crawl: the fewest crawls to a state where one end is docked at a goal site
//    (lazy A* over docked states, with a budget and a stop callback).
//  - plan_carry: the crawls and the one carry that put a cell at a position in an
//    orientation equivalent to the one asked.
//
// Everything here computes: no printing, no files, no exceptions through these functions
// (failures are returned as data), randomness only from the caller's seed, and the same
// input and seed give byte-identical steps.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cellsat/arm.hpp"
#include "cellsat/collision.hpp"
#include "cellsat/configuration.hpp"
#include "cellsat/joint.hpp"
#include "cellsat/plan.hpp"

namespace cellsat {

// The arm docked with both ends: at sites[0] and sites[1], in the posture q (joints in the
// frame B of sites[0], the moving end docked at sites[1]). Either end may be the base of
// the next step; MotionOracle::switch_base re-expresses q from the other end.
struct DockedState {
  std::array<Site, 2> sites;
  Joints q = Joints::Zero();
};

enum class PathFailure : std::uint8_t {
  none,
  invalid_request,  // a site not in the body, not docked, not free; a bad cell or landing
  not_reachable,    // the reach table rules the step out (no evaluation spent)
  body_breaks,      // carrying: the body falls apart without the cell, or after landing
  no_landing,       // carrying: from no base can the arm set the cell down at its landing
                    // (every docking posture there meets the body), in the body as it stands
  motion,           // the joint layer found no collision-free motion (see motion_failure)
  posture,          // the posture cannot be re-expressed from the other end
  unreachable,      // search: every docked state it can reach was tried; no route
  budget,           // search: max_expansions or max_evaluations used up
  stopped,          // search: the stop callback asked to stop
};
std::string_view to_string(PathFailure f);

// One evaluated step: the Step ready for a Plan (op, base, from, to, moved, clearance,
// joints) or why there is none.
struct StepOutcome {
  std::optional<Step> step;
  PathFailure failure = PathFailure::none;
  MotionFailure motion_failure = MotionFailure::none;
  std::string reason;
  explicit operator bool() const { return step.has_value(); }
  // The posture after the step: the last joint row, in the base's frame.
  const Joints& end_joints() const { return step->joints.q.back(); }
};

struct OracleStats {
  std::size_t evaluations = 0;        // calls of plan_checked_step_motion
  std::size_t cache_hits = 0;         // queries answered from the cache
  std::size_t reach_rejections = 0;   // queries the reach table (or a cheap check) answered
  std::size_t dock_rejections = 0;    // crawls and carries refused: their dock failed from another start
  // Evaluations (counted above too) whose answer an earlier search of the same oracle had
  // paid for (MotionOracle::restart): answered without planning the motion again.
  std::size_t reused = 0;
};

// Crawl targets per end MotionOracle::can_crawl tries before it calls an arm boxed in.
inline constexpr std::size_t kFirstCrawlsTried = 8;

// Whether steps of the arm are possible in the context of one body state. Not thread-safe
// (it caches and edits its collision world while it evaluates a carry).
class MotionOracle {
 public:
  // `body` needs no arm. Every edge draws its via points from a seed derived from `seed`
  // and the edge's key, so an edge's answer does not depend on what was asked before.
  MotionOracle(Configuration body, ArmModel arm = {}, JointPlanOptions options = {}, std::uint64_t seed = 0);
  // The same, sharing a reach table already built for `arm` (building one takes ~6 ms; a
  // planner makes an oracle per body state). A null table is built here.
  MotionOracle(Configuration body, ArmModel arm, JointPlanOptions options, std::uint64_t seed,
               std::shared_ptr<const ReachTable> reach);
  ~MotionOracle();
  MotionOracle(const MotionOracle&) = delete;
  MotionOracle& operator=(const MotionOracle&) = delete;

  const Configuration& body() const { return body_; }
  const ArmModel& arm() const { return arm_; }
  const ReachTable& reach() const { return *reach_; }
  const std::shared_ptr<const ReachTable>& shared_reach() const { return reach_; }
  std::uint64_t seed() const { return seed_; }
  const OracleStats& stats() const { return stats_; }
  // Starts another search of the same body: from here on the oracle counts, reports and
  // answers as a new oracle of the same body, arm, options and seed would (stats, the cells
  // carries_stuck_on() and landings_met() name, which dock failures refuse a step), but an
  // answer an earlier search paid an evaluation for is not planned again. Each edge's
  // answer depends on its key and the seed alone, so only the time differs: a planner
  // whose tasks fail in one body, one after another from the same arm state, keeps its
  // oracle for them.
  void restart();
  // The body cells that stopped carries leaving: for each cell id, how many carry
  // evaluations of this oracle failed because every candidate's separate phase (the carried
  // cell or a link backing out) met that cell. A planner can move such a cell out of the way.
  const std::map<std::string, std::size_t>& carries_stuck_on() const { return stuck_on_; }
  // The body cells in the way of landings: for each cell id, how many dock lines that
  // landing_docks_from found blocked (each answer that was false, cached or not) met that
  // cell first. A planner can move such a cell out of the way of a landing no base can make.
  const std::map<std::string, std::size_t>& landings_met() const { return landings_met_; }
  // The reach radius: the largest distance between a base site's centre and the centre of
  // a site it reaches (ReachTable::sites()), in cell units.
  double reach_radius() const { return reach_radius_; }

  // A free site: its cell is in the body, the face carries an interface and faces an
  // empty position, and that position is not `other_end` (where the other end sits).
  bool free_site(const Site& s, std::optional<Vec3i> other_end = std::nullopt) const;
  // The position a docked end at `s` occupies (front_of); nullopt when s.cell is unknown.
  std::optional<Vec3i> end_position(const Site& s) const;
  // The crawl targets for base `base` moving the end at `from`: the free sites the reach
  // table allows from `base`, not `from` itself and not facing the base end, in the
  // table's order.
  std::vector<Site> crawl_targets(const Site& base, const Site& from) const;

  // A lower bound on crawls, for every site of the body (index: cell index × 6 + face): the
  // fewest hops from it to one of `goals` in the graph of the body's free sites, two sites
  // linked when the reach table lets an end docked at one reach the other (either way).
  // Each crawl moves one end to a site the other end reaches, so an arm docked at sites
  // a and b needs at least min(hops[a], hops[b]) crawls before an end is on a goal. -1: no
  // chain of such links leads to a goal, so no crawls do. No motion is evaluated; the graph
  // is built once per oracle (docs/path-planning.md, "Heuristic").
  std::vector<int> hops_to(const std::vector<Site>& goals) const;
  // The index hops_to uses for `s`; -1 when s.cell is not in the body.
  int site_index(const Site& s) const;

  // The docking posture at `other` seen from `base`, nearest to `near`: the first of
  // dock_choices. nullopt when there is none.
  std::optional<Joints> docked_posture(const Site& base, const Site& other, const Joints& near = Joints::Zero()) const;
  // The posture of an arm that starts docked at `sites`, which a problem leaves open: the
  // first docking posture (in docked_posture's order, q in the frame of sites[0]) from
  // which one end can back straight out of its site with the other as the base, so that a
  // step can start. nullopt when there is none; then `*stuck` (if given) says whether in
  // every posture both ends leave the joint limits on the way out: a true impossibility
  // (the arm could not have docked there either), not a failure that may be numerical.
  std::optional<Joints> leavable_posture(const std::array<Site, 2>& sites, bool* stuck = nullptr) const;
  // Whether the arm docked as `s` (q in the frame of s.sites[0]) can make a first move: a
  // collision-free crawl of either end to another free site, trying up to `targets` crawl
  // targets per end in the reach table's order. An arm that came to its sites by moving has
  // one; an arm without one is boxed in (within what was tried), and no task can start.
  bool can_crawl(const DockedState& s, std::size_t targets = kFirstCrawlsTried) {
    return free_crawls(s, targets, 1) > 0;
  }
  // How many of those crawls (each to a different docked state) are free, counting no
  // further than `enough`; `stop`, when given, is asked before each crawl is evaluated and
  // ends the count when it says so.
  std::size_t free_crawls(const DockedState& s, std::size_t targets, std::size_t enough,
                          const std::function<bool()>& stop = {});
  // The same physical posture re-expressed from the other end: q is in frame B of `base`
  // with the moving end at `other`; the answer is in frame B of `other` with the moving
  // end at `base`, and its joint points (forward().points) are q's in reverse order.
  // nullopt when no docking solution matches (or the links are not symmetric).
  std::optional<Joints> switch_base(const Site& base, const Site& other, const Joints& q) const;
  // The state with its sites in canonical order (by cell id, then face) and q
  // re-expressed accordingly; nullopt when switch_base fails.
  std::optional<DockedState> canonical(const DockedState& s) const;
  // A key naming a state (canonical sites and q to 1e-9 rad): equal keys, same state.
  std::string state_key(const DockedState& canonical_state) const;

  // A crawl: the end at `from` moves to `to`, the base end at `base` stays; `start` is the
  // posture in base's frame with the moving end at `from`.
  const StepOutcome& crawl(const Site& base, const Site& from, const Site& to, const Joints& start);
  // A carry: the end at `grip` (a face of the cell it holds) carries that cell so that it
  // lands at `at` in exactly `orientation`; the base end at `base` stays.
  const StepOutcome& carry(const Site& base, const Site& grip, Vec3i at, const Rotation& orientation,
                           const Joints& start);
  // A group carry (op carry_group): `cells` is a rigid group of cells connected among
  // themselves; cells[0] is its reference and lands at `at` in exactly `orientation`, every
  // other cell moves with it rigidly. The end at `grip` holds one of them by a free face; the
  // base end stands on a cell outside the group. The body must hold together without the
  // group and after landing; no group cell lands where the base end sits; the moving end
  // faces neither a cell nor the base end after landing. Step::moved lists every group
  // cell, in the order of `cells`, with its new position and orientation. A group of one
  // cell is the same as carry() with that orientation (op carry).
  const StepOutcome& carry_group(const Site& base, const Site& grip, const std::vector<std::string>& cells, Vec3i at,
                                 const Rotation& orientation, const Joints& start);
  const JointPlanOptions& joint_options() const { return options_; }

  // Whether a carry of the grip's cell from `base` to `at` in `orientation` can dock there
  // at all, whatever posture it starts in (joint.hpp: landing_docks, against the body
  // without the cell). False means every such carry fails in its dock phase. Cached; no
  // motion evaluation.
  bool landing_docks_from(const Site& base, const Site& grip, Vec3i at, const Rotation& orientation);

  // `step` (a crawl, carry or group carry this oracle's body allows, from posture `start`)
  // evaluated again from scratch with the candidate pick `pick`: the same edge key, seed and
  // candidates as crawl(), carry() or carry_group() would use, so the same end posture. A
  // search run with CandidatePick::first_free finds a route cheaply; refining each of its
  // steps with `freest` gives the clearance-picked motions a plan carries. Not cached.
  StepOutcome reevaluate(const Step& step, const Joints& start, CandidatePick pick);

 private:
  // A crawl's or carry's answer by its key, computed by `compute` when this search has not
  // asked it (restart).
  template <class F>
  const StepOutcome& ask(std::string key, F&& compute);
  // The dock failure known in this search by that key, or null.
  const StepOutcome* known_dock_failure(const std::string& dock) const;
  void learn_dock_failure(const std::string& dock, const StepOutcome& outcome);
  // A step whose path looks up dock failure `dock`: that failure when this search knows it
  // (a refusal, counted), else null.
  const StepOutcome* refused_by_dock(const std::string& dock);
  // Learns `out` as the dock failure `dock` when it is one.
  void learn_from(const std::string& dock, const StepOutcome& out);
  StepOutcome evaluate_crawl(const Site& base, const Site& from, const Site& to, const Joints& start,
                             std::uint64_t seed);
  StepOutcome carry_of(const Site& base, const Site& grip, const std::vector<std::string>& cells, Vec3i at,
                       const Rotation& orientation, const Joints& start, std::uint64_t seed);
  StepOutcome evaluate_carry(const Site& base, const Site& grip, const std::vector<CellIndex>& group, Vec3i at,
                             const Rotation& orientation, const Joints& start, std::uint64_t seed);
  std::optional<StepOutcome> check_landing_body(const std::vector<CellIndex>& group, const std::vector<bool>& in_group,
                                                const std::vector<MovedCell>& moved, const std::string& what) const;

  Configuration body_;
  ArmModel arm_;
  JointPlanOptions options_;
  std::uint64_t seed_ = 0;
  std::shared_ptr<const ReachTable> reach_;
  double reach_radius_ = 0.0;
  std::unique_ptr<CollisionWorld> world_;  // the whole body; a carry removes its cell and restores it
  // An answer, with what asking it cost the search that computed it: a later search
  // (restart) that asks it pays the same again in its counts, or is refused by a dock
  // failure it knows by then, as a new oracle would be.
  struct Known {
    StepOutcome outcome;
    std::size_t search = 0;      // the search that asked it last
    std::string dock;            // the dock failure its path looks up (empty: it ended before)
    bool rejected = false;       // answered by that dock failure
    bool taught = false;         // its failure taught that dock failure
    bool evaluated = false;      // it cost a motion evaluation
    bool reach_rejected = false;
    std::string stuck_on;        // a carry that failed backing out: the cell it met
  };
  std::map<std::string, Known> cache_;
  Known* recording_ = nullptr;   // the answer being computed (ask), which the evaluations fill in
  std::size_t search_ = 0;       // restarts so far
  OracleStats stats_;
  std::map<std::string, std::size_t> stuck_on_;
  // Crawls whose dock failed whatever the start (no docking solution, or each one's dock line
  // unreachable or meeting the body), by base and target site: a crawl there from any other
  // start posture fails the same way, so it is answered without an evaluation. Carries the
  // same, by base, grip, landing and the end's roll there (the grip's docking key). Each
  // known in the search that learned it (and later ones that learn it again).
  struct DockFailure {
    StepOutcome outcome;
    std::size_t search = 0;
  };
  std::map<std::string, DockFailure> dock_fails_;
  struct LandingDocks {
    bool docks = true;
    std::vector<std::string> met;  // when not: the body cells its dock lines met
  };
  // check_landing_body's answers, by group (indices) and landing: nullopt, the body holds.
  std::map<std::string, std::optional<StepOutcome>> body_checks_;
  std::map<std::string, LandingDocks> docks_;  // landing_docks_from, by carry key (start zero)
  std::map<std::string, std::size_t> landings_met_;
  // hops_to's graph, built on first use: for each site index, the free sites linked to it.
  mutable std::vector<std::vector<int>> site_links_;
  mutable bool site_links_built_ = false;
};

// ---- searches --------------------------------------------------------------------------

struct RouteOptions {
  std::size_t max_expansions = 5000;   // docked states whose edges are enumerated
  std::size_t max_evaluations = 400;   // new motion evaluations (cache hits are free)
  std::function<bool()> stop;          // asked before every evaluation: true stops the search
  // plan_carry: when no single carry lands the cell, it may be set down this many times on
  // an intermediate park position and regripped (0: never park).
  int max_parks = 1;
  std::size_t park_candidates = 6;     // park positions tried per park (nearest the middle first)
  // With parks allowed, the single-carry search may use this many evaluations of
  // max_evaluations before parking is tried instead (a carry the reach table allows but no
  // motion achieves otherwise spends the whole budget proving it).
  std::size_t direct_evaluations = 100;
  // plan_carry, when the reach table says no single carry lands the cell: it is carried
  // along a chain of parks planned on the reach table (transport; see docs/path-planning.md),
  // with up to this many parks (0: no transport; then the max_parks parking above).
  std::size_t max_transport_parks = 16;
  // When the transport along the fewest hops fails, a second one flies a chain of short hops
  // (each at most this many cells, L1, from park to park): more parks, but each carry is
  // short, so it works among functional parts and crowded parks where long ones collide
  // (docs/path-planning.md). 0: no second transport. The first may then use at most
  // transport_evaluations of max_evaluations; the second has what is left. (A fixed share,
  // not a fraction of the budget, so a smaller budget still only cuts a search short.)
  std::size_t short_hop_cells = 3;
  std::size_t transport_evaluations = 1500;
  // A transport's first hop may take the cell one hop farther from its target when no hop
  // nearer or level with it works (a panel lying in a plate leaves only towards the plate's
  // edge; docs/path-planning.md, "Transport").
  bool hops_back = true;
  // A transport first tries to set the cell down at its last park turned as it will land,
  // so that the last carry only moves it (the reach table cannot tell which turns a carry
  // makes; docs/path-planning.md, "Transport").
  bool last_park_as_landed = true;
  // When no chain of short hops, each nearer the target, works within the budget, the short
  // hops run again with hops level with the park allowed at every park, not only the start.
  bool level_hops_everywhere = true;
  // A transport's leg that failed is not flown again from the same state (the cell's pose,
  // the arm's sites and joints, the same landings) on another chain: it would fail again.
  bool remember_failed_legs = true;
  // The short hops' last hops into the target are checked with a few real landings first;
  // parks from which none lands lose that hop (the reach table cannot tell).
  bool check_last_hops = true;
  // Before the short hops, an arm far from the cell crawls next to it in two stages (to
  // within 3 cells, then 2): one crawl from far off spends most of its search on the last
  // crawl into the crowd round the cell.
  bool approach_in_stages = true;
  // Crawl searches order their edges by g + 1 + crawl_weight · h: 1 is plain A* (the fewest
  // crawls, within the budget); more is greedier, fewer evaluations for routes that may be
  // longer. The short hops' approach crawls use approach_crawl_weight instead
  // (docs/path-planning.md, "Short hops").
  int crawl_weight = 1;
  int approach_crawl_weight = 2;
  // Lazy crawls (experimental, off by default; docs/path-planning.md, "Lazy crawls"): a
  // search takes a crawl edge on trust, with the docking posture nearest its start as the
  // posture it arrives in, and evaluates the crawls of a route only when the route reaches
  // its goal (a carry edge is popped, or a crawl search's goal site is reached). A crawl
  // that fails then drops every state reached through it. max_expansions bounds the trust.
  bool lazy_crawls = false;
  // plan_group_carry: a group carry that no single carry makes is flown through group parks
  // (the group set down on the way, translated), with max_transport_parks > 0.
  bool group_transport = true;
  // A carry to a park (or a transport's last hop) may use at most this many evaluations;
  // past that the next park is tried (backtracking).
  std::size_t hop_evaluations = 150;
  // plan_carry's parks: the route on from a park may use at most half the evaluations left,
  // so that a park from which the target proves hard leaves the next parks something to
  // try (each level of parks halves again). Without it, the first park whose carry
  // succeeds takes the whole rest of the budget, and when the search on from there runs
  // out, the other parks are never tried (docs/path-planning.md, "Parking and
  // regripping"). PlanOptions::route sets it for the paper's tasks, whose order is fixed.
  bool halve_after_park = false;
  // A carry from one base and grip whose motions failed from this many arrival postures is
  // not tried from another (0: always tried; the default, since the arrival posture does
  // decide the carry often: 2 made sat28 lose three of its first seven tasks).
  std::size_t carry_retries = 0;
  // Single carries: a carry is tried (and counted in the heuristic) only from bases from
  // which some dock line can set the cell down clear of the body (landing_docks_from), so
  // the budget goes to carries that can land. Off by default: it changes which routes are
  // found, and the planner decides when to use it (docs/planners.md).
  bool landing_filter = false;
};

struct Route {
  std::vector<Step> steps;  // in order; each starts at the previous one's last row, or at
                            // that posture re-expressed from the other end
  DockedState end;          // the state after the last step (q in frame of end.sites[0])
  PathFailure failure = PathFailure::none;
  std::string reason;
  std::size_t expansions = 0;
  std::size_t edges_popped = 0;
  std::size_t evaluations = 0;  // new motion evaluations this search paid for
  std::size_t cache_hits = 0;
  std::size_t parks = 0;        // plan_carry: intermediate parks in the route
  bool ok() const { return failure == PathFailure::none; }
  explicit operator bool() const { return ok(); }
};

// The fewest crawls from `start` to a state where one end is docked at one of `goals`
// (lazy A*: an edge's motion is evaluated only when the edge is popped; heuristic: 0 at a
// goal, 1 when the reach table lets an end reach a goal, else ⌈distance / reach radius⌉
// and at least 2). Already there: an empty route.
Route plan_crawl(MotionOracle& oracle, const DockedState& start, const std::vector<Site>& goals,
                 const RouteOptions& options = {});

// The crawls and carries that put cell `cell` at `at` in an orientation equivalent to
// `orientation` under its type's symmetry group, fewest motions first. A carry is held by a
// free grip face, from a base end not on the cell; the body must hold together without the
// cell and after landing; the cell lands neither where the base end sits nor so that the
// moving end would face it. First a single carry is searched for (refused at once, without
// an evaluation, when the reach table lets no free site of the body reach both a grip face
// and the landing: PathFailure::not_reachable). When no single carry works and
// options.max_parks > 0, the cell is parked: carried to a free position next to the body
// (valid body, reachable, nearest the middle of the way first, options.park_candidates of
// them tried), and the search goes on from there in the parked body (crawls, a regrip by
// any free face, from any base), up to max_parks times. Route::parks counts the parks;
// max_evaluations covers the whole route. When the reach table says no single carry
// exists and options.max_transport_parks > 0, a transport runs instead: a chain of parks
// planned on the reach table (no evaluation), flown hop by hop, each hop capped at
// options.hop_evaluations, backtracking to the next park when a hop fails
// (docs/path-planning.md, "Transport").
Route plan_carry(MotionOracle& oracle, const DockedState& start, const std::string& cell, Vec3i at,
                 const Rotation& orientation, const RouteOptions& options = {});

// The crawls and the group carries (op carry_group) that move the rigid group `cells`
// (connected among themselves; cells[0] the reference) so that cells[0] lands at `at` in
// exactly `orientation` (a group has no symmetry to use) and the others move with it. The
// arm grips any free face of any group cell, from a base outside the group; the body holds
// together without the group and after landing; functional faces stay clear. One group
// carry first; when none routes, options.group_transport is set and
// options.max_transport_parks > 0, the group is set down
// on group parks on the way (translated, each at most 3 cells from the last, in a valid
// body) and carried on: Route::parks counts them (docs/path-planning.md, "Group
// transport"). One cell: plan_carry without parks.
Route plan_group_carry(MotionOracle& oracle, const DockedState& start, const std::vector<std::string>& cells, Vec3i at,
                       const Rotation& orientation, const RouteOptions& options = {});

}  // namespace cellsat
