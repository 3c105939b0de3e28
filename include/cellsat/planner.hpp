// The planner's entry point (DESIGN §6): from a problem to a plan, through the three
// layers of the paper's Fig. 6 — task planning (which cell goes where, in what order),
// path planning (the crawls and carries of each task, over docked arm states) and joint
// planning (the rows of every motion, clearance-picked and collision-checked).
//
// One call, for embedding in flight-software prototypes: no exception escapes it, it does
// no I/O and keeps no global state, its randomness comes from the explicit seed (the same
// problem, options and seed give the same plan, byte for byte, but for time_ms), and it
// honours a deadline and a stop callback between motion evaluations.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cellsat/joint.hpp"
#include "cellsat/path.hpp"
#include "cellsat/plan.hpp"
#include "cellsat/problem.hpp"
#include "cellsat/task.hpp"

namespace cellsat {

enum class PlanStatus : std::uint8_t {
  ok,
  invalid_problem,  // the problem does not validate (configurations, pairing, arm sites)
  unknown_planner,  // PlanOptions::planner names no planner (see planner_names)
  no_tasks,         // the task planner found no task sequence (message: why)
  no_route,         // a task has no arm route within the budgets (message: which and why)
  stopped,          // the stop callback asked to stop (before the last task was routed)
  time_limit,       // the deadline passed (before the last task was routed)
  internal,         // a bug: an exception or a check of our own failed (message: where)
};
std::string_view to_string(PlanStatus s);

// What the planner reports after each task it turned into arm steps (PlanOptions::progress):
// for a user watching a long run, or a study that wants to know where the effort goes.
struct TaskProgress {
  std::size_t index = 0;        // 0-based task index
  std::size_t total = 0;        // tasks in the task plan
  std::string task;             // "task 3 (melt, 'cmp01' from [0, 1, 0] to [5, 4, 0])"
  bool ok = false;              // the task got a route
  std::size_t steps = 0;        // its motions
  std::size_t parks = 0;        // its intermediate parks
  std::size_t evaluations = 0;  // motion evaluations its search paid for
  double ms = 0.0;              // its wall-clock time (search and refinement)
  std::string reason;           // when not ok: why
};

struct PlanOptions {
  // planner_names(): "direct" (the default: moves only the cells that must move, puts off
  // tasks without a route, re-plans, and falls back to the paper's planner, so it plans
  // wherever "paper" does; docs/planners.md) or "paper" (the paper's classify, melt, sort,
  // grow; docs/paper-planner.md).
  std::string planner = "direct";
  std::uint64_t seed = 1;
  double time_limit_s = 0.0;      // wall-clock budget; 0: none
  // Asked before every motion evaluation (and between tasks): true stops planning.
  std::function<bool()> stop;
  // Called after each task (also the one that fails), on the planning thread; it must not
  // throw. Empty: no reports.
  std::function<void(const TaskProgress&)> progress;
  ArmModel arm;                   // the assembling cell (data/arm/default.yaml: the defaults)
  JointPlanOptions joint;         // candidates per motion, lifts, row density
  // Per-task search budgets (its `stop` is replaced by ours). The planner's defaults allow
  // more than the path layer's own: up to 3 parks and 3000 motion evaluations per task,
  // which the 16-cell example needs (its melt carries reach across the whole plate).
  // The paper's tasks, whose order is fixed, get twice the park positions, sixteen times the
  // evaluations, and short hops and group parks; the direct planner's tasks, which it puts
  // off and re-plans, get neither transport (docs/path-planning.md, "Short hops") nor
  // halve_after_park, which the defaults set.
  // route.landing_filter set: every direct attempt uses it, and there is no second one.
  RouteOptions route = default_route();
  // The direct planner: a task put off after its search failed is tried again with at most
  // this many motion evaluations while other tasks still route; one that needs more waits
  // until none does, and then has route.max_evaluations again. A retry in a body that has not
  // changed enough then costs this, not the full budget (docs/planners.md). 0: every search
  // has the full budget.
  std::size_t retry_evaluations = 300;
  // The direct task planner's own options, for its first plan and every re-plan (whose
  // avoided moves, evictions and paper fallback the planner sets itself): placements tried,
  // and the two orders measured in docs/planners.md, hold_on_landing and choose_targets.
  DirectPlannerOptions direct;
  static RouteOptions default_route() {
    RouteOptions r;
    r.max_parks = 3;
    r.max_evaluations = 3000;
    r.halve_after_park = true;
    return r;
  }
};

struct PlanResult {
  PlanStatus status = PlanStatus::internal;
  std::optional<Plan> plan;       // present exactly when status is ok
  std::string message;            // empty when ok; otherwise a sentence a user can act on
  std::size_t tasks_total = 0;    // tasks of the task plan (0 when there is none)
  std::size_t tasks_done = 0;     // tasks turned into arm steps before the result
  std::size_t evaluations = 0;    // motion evaluations paid for (cache hits excluded)
  // Empty, or how the planner fell back: the direct task planner planned again from where its
  // tasks stalled; its attempt stalled and ran again from the start with the landing filter
  // (RouteOptions::landing_filter); or the tasks that had no route were planned by the
  // paper's planner (from where the direct plan stood, or from the start).
  std::string fallback;
  explicit operator bool() const { return status == PlanStatus::ok; }
};

// The planners `plan` knows, by name.
std::vector<std::string_view> planner_names();

// Plans `problem`. The plan's steps start from the initial configuration's arm sites, in
// the posture of the first docking solution there; its stats are recounted from its steps
// (lower bound from lower_bound_carries; time_ms measured).
PlanResult plan(const Problem& problem, const PlanOptions& options = {});

}  // namespace cellsat
