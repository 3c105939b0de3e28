// Task planning (DESIGN §6, the paper's §IV-B): which cell goes where, in what order, at
// the level of cells and lattice positions. No arm and no joints: the path layer turns
// each task into arm motions. A task moves one cell (a carry) or a rigid group of cells
// (a group carry) from the positions they hold to target positions and orientations.
// The intermediate configurations are derived by replaying the tasks from the initial one.
//
// plan_tasks_paper() is the paper's four-step planner (classify, melt, sort, grow);
// docs/paper-planner.md describes it and every choice the paper leaves open.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cellsat/configuration.hpp"
#include "cellsat/problem.hpp"

namespace cellsat {

enum class TaskPhase : std::uint8_t { melt, sort, grow };
std::string_view to_string(TaskPhase p);

// One cell of a task: `cell` indexes problem.initial.cells() (cells keep their index and
// id throughout a plan); it leaves `from` (held in `from_orientation`) and lands at `to`
// in `orientation`.
struct TaskMove {
  CellIndex cell = kNoCell;
  Vec3i from;
  Vec3i to;
  Rotation from_orientation;
  Rotation orientation;
};

// A carry (one move) or a group carry (several moves). Invariant of a valid task: the
// moves are one rigid motion, to = rotation.apply(from) + translation and
// orientation = rotation * from_orientation for every move, and the group is connected
// among itself.
struct Task {
  TaskPhase phase = TaskPhase::melt;
  std::vector<TaskMove> moves;
  bool group() const { return moves.size() > 1; }
};

struct TaskStats {
  std::size_t tasks = 0;
  std::size_t carries = 0;        // single-cell tasks
  std::size_t group_carries = 0;  // tasks moving a rigid group
  std::size_t cells_moved = 0;    // distinct cells moved at least once
  std::size_t cell_moves = 0;     // sum over tasks of the cells each moves
  std::size_t melt = 0, sort = 0, grow = 0;  // tasks per phase
  std::size_t layers = 0;         // priority layers l_0..l_{layers-1} (paper planner)
  std::size_t lower_bound_carries = 0;
};

// Where the paper planner put its intermediate configuration: the junction cell C_s of
// the initial configuration (index into initial), the direction `up` in which the chain
// of basis cells grows from C_s, the direction `along` in which each l_i chain grows from
// its basis cell, and the root l_0 of the classify tree (index into expected).
struct PaperFrame {
  CellIndex junction = kNoCell;
  Dir up = Dir::pz;
  Dir along = Dir::px;
  CellIndex root = kNoCell;
};

struct TaskPlan {
  std::string planner;
  Placement placement;  // where the expected shape is built (DESIGN §3, §5)
  std::vector<Task> tasks;
  // For each expected cell, the initial cell that fills it at the end.
  std::vector<CellIndex> filled_by;
  // The priority layers l_i of the classify step, as expected cell indices.
  std::vector<std::vector<CellIndex>> layers;
  PaperFrame frame;
  TaskStats stats;
};

// Why no plan was produced. The planner says so as data; it never throws.
struct TaskFailure {
  enum class Kind {
    invalid_problem,     // a configuration is not valid or the problem does not pair them
    no_junction,         // no extreme surface cell of the initial body has a free outward interface
    no_root,             // no extreme surface cell of the expected body has a free outward interface
    unplaceable_type,    // a type's functional faces do not fit the planar intermediate
    fixed_unreachable,   // fixed placement: the intermediate never meets the expected shape at a junction
    internal,            // the planner's own replay check failed (a bug): `message` says where
    no_order,            // direct planner: no valid move order within its step budget (and no fallback)
  };
  Kind kind = Kind::invalid_problem;
  CellIndex cell = kNoCell;
  std::string message;
};
std::string_view to_string(TaskFailure::Kind k);

struct TaskResult {
  std::optional<TaskPlan> plan;
  std::optional<TaskFailure> failure;
  explicit operator bool() const { return plan.has_value(); }
};

struct PaperPlannerOptions {
  // Which initial cell fills which expected position is open in the paper. `deepest`
  // (default) assigns in melt order, each cell to the deepest remaining layer of its
  // type, so that first arrivals come nearly in the sorted order; `in_order` pairs cells
  // of a type in index order.
  enum class Assignment { deepest, in_order };
  Assignment assignment = Assignment::deepest;
};

// The paper's classify / melt / sort / grow. For placement: free, the placement is chosen
// so that the expected shape's root l_0 lands on the junction under the sorted
// intermediate (docs/paper-planner.md); for fixed, the planner searches its frames for one
// where the intermediate meets the expected shape, and fails with fixed_unreachable if none.
TaskResult plan_tasks_paper(const Problem& problem, const PaperPlannerOptions& options = {});

// The direct planner (docs/planners.md): it moves only what must move. The placement
// (free: among the 24 rotations and the translations lower_bound_carries votes for) leaves
// the fewest cells to move; cells that already fill their position stay; the others are
// assigned to the free target positions by type (ids where the expected file names them),
// minimising the squared carry lengths, and moved one at a time in an order that keeps the
// body valid at every step, nearest to the previous move's end first. When no direct move
// is valid, a cell is parked at a free position next to the body (the park that unblocks the
// most direct moves) and moved on later. If that stalls, the next placements are tried,
// then (paper_fallback) the paper's planner; failures are reported as data.
// A move of one cell the planner must not choose (the path layer found no arm route for
// it): `cell` (an index into problem.initial) from `from` to `to`. The same cell to the same
// position from elsewhere (after a park, say) is another move and stays allowed.
struct AvoidedMove {
  CellIndex cell = kNoCell;
  Vec3i from;
  Vec3i to;
  friend bool operator==(const AvoidedMove& a, const AvoidedMove& b) {
    return a.cell == b.cell && a.from == b.from && a.to == b.to;
  }
};

// A cell to move out of another's way (the path layer found that every carry of `blocked`
// from where it stands meets `cell` while backing out): while `blocked` is not in place,
// `cell` is parked away from `from` first, and no cell lands at `from`. Then `blocked`
// moves, and `cell` comes back after it.
struct Eviction {
  CellIndex cell = kNoCell;
  Vec3i from;
  CellIndex blocked = kNoCell;
  friend bool operator==(const Eviction& a, const Eviction& b) {
    return a.cell == b.cell && a.from == b.from && a.blocked == b.blocked;
  }
};

struct DirectPlannerOptions {
  std::size_t placements_tried = 4;  // free placement: how many of the best placements to try (the fewest tasks wins)
  std::size_t max_steps = 0;         // tasks per placement before giving up; 0: 4 n + 16
  bool paper_fallback = true;        // when every placement stalls, plan with plan_tasks_paper
  // Off by default, measured in docs/planners.md ("Holes behind strands"):
  // A move onto its target must leave the cell an interface face onto an empty position,
  // the face the arm lets go of it by (parks are exempt).
  bool hold_on_landing = false;
  // Each move chooses its target among the free targets of its cell's type (the goals of
  // the two cells swap), not only the one the assignment gave it; pinned ids keep theirs.
  bool choose_targets = false;
  // Moves never chosen: the assignment prefers other targets for these cells, and a cell
  // whose only target is avoided from where it stands is swapped or parked first.
  std::vector<AvoidedMove> avoid;
  std::vector<Eviction> evict;
};
TaskResult plan_tasks_direct(const Problem& problem, const DirectPlannerOptions& options = {});

// ---- replay and checking --------------------------------------------------------------

// Positions and orientations of the initial cells (indexed like problem.initial).
struct BodyState {
  std::vector<Vec3i> at;
  std::vector<Rotation> orientation;
};
BodyState initial_state(const Problem& problem);
// The configuration of a state: the initial cells (ids, types) where the state puts them.
// Cells sharing a position are dropped after the first (validate() would then differ from
// the state; check_task_plan reports the overlap itself).
Configuration configuration_of(const Problem& problem, const BodyState& state);
// Applies one task (no checks beyond the move's cell index).
void apply_task(BodyState& state, const Task& task);
// The configurations before the first task and after each one (tasks + 1 entries).
std::vector<Configuration> replay(const Problem& problem, const TaskPlan& plan);

struct TaskViolation {
  enum class Kind {
    empty_task,
    bad_cell,            // a move names no initial cell, or one cell twice in a task
    stale_from,          // `from` / `from_orientation` is not where the cell is
    not_rigid,           // the moves of a group are not one rigid motion
    group_disconnected,  // a group is not connected among itself
    rest_disconnected,   // the cells that stay are not connected without the moved ones
    overlap,             // two cells share a position after the task
    functional_blocked,  // a functional face faces a cell after the task
    body_disconnected,   // the body is not connected after the task
    wrong_final,         // the last body is not the expected configuration under the placement
    stats_mismatch,      // stats do not match the tasks
  };
  Kind kind = Kind::empty_task;
  std::size_t task = 0;  // index of the offending task (tasks.size() for the final check)
  CellIndex cell = kNoCell;
  std::string message;
};
std::string_view to_string(TaskViolation::Kind k);

// Replays the plan and checks every invariant of every task (docs/paper-planner.md):
// the first violation, or nothing.
std::optional<TaskViolation> check_task_plan(const Problem& problem, const TaskPlan& plan);

// Whether the state is the expected configuration under the placement (type per position,
// id where given, orientation up to the type's symmetry).
bool matches_expected(const Problem& problem, const BodyState& state, const Placement& placement);

// The stats the tasks imply (layers and lower bound are taken from `plan.stats`).
TaskStats recount_task_stats(const TaskPlan& plan, std::size_t cells);

}  // namespace cellsat
