// Task plans: replay from the initial configuration and the invariants of every task.
#include "cellsat/task.hpp"
#include "detail.hpp"

#include <algorithm>
#include <unordered_map>

namespace cellsat {

std::string_view to_string(TaskPhase p) {
  switch (p) {
    case TaskPhase::melt: return "melt";
    case TaskPhase::sort: return "sort";
    case TaskPhase::grow: return "grow";
  }
  return "?";
}

std::string_view to_string(TaskFailure::Kind k) {
  using K = TaskFailure::Kind;
  switch (k) {
    case K::invalid_problem: return "invalid_problem";
    case K::no_junction: return "no_junction";
    case K::no_root: return "no_root";
    case K::unplaceable_type: return "unplaceable_type";
    case K::fixed_unreachable: return "fixed_unreachable";
    case K::internal: return "internal";
    case K::no_order: return "no_order";
  }
  return "?";
}

std::string_view to_string(TaskViolation::Kind k) {
  using K = TaskViolation::Kind;
  switch (k) {
    case K::empty_task: return "empty_task";
    case K::bad_cell: return "bad_cell";
    case K::stale_from: return "stale_from";
    case K::not_rigid: return "not_rigid";
    case K::group_disconnected: return "group_disconnected";
    case K::rest_disconnected: return "rest_disconnected";
    case K::overlap: return "overlap";
    case K::functional_blocked: return "functional_blocked";
    case K::body_disconnected: return "body_disconnected";
    case K::wrong_final: return "wrong_final";
    case K::stats_mismatch: return "stats_mismatch";
  }
  return "?";
}

BodyState initial_state(const Problem& problem) {
  BodyState s;
  s.at.reserve(problem.initial.size());
  s.orientation.reserve(problem.initial.size());
  for (const Cell& c : problem.initial.cells()) {
    s.at.push_back(c.at);
    s.orientation.push_back(c.orientation);
  }
  return s;
}

Configuration configuration_of(const Problem& problem, const BodyState& state) {
  Configuration out(problem.initial.catalog_ptr());
  for (CellIndex i = 0; i < problem.initial.size(); ++i) {
    Cell c = problem.initial.cell(i);
    c.at = state.at[i];
    c.orientation = state.orientation[i];
    out.add(std::move(c));  // a duplicate position is dropped (reported by the checker)
  }
  return out;
}

void apply_task(BodyState& state, const Task& task) {
  for (const TaskMove& m : task.moves) {
    if (m.cell >= state.at.size()) continue;
    state.at[m.cell] = m.to;
    state.orientation[m.cell] = m.orientation;
  }
}

std::vector<Configuration> replay(const Problem& problem, const TaskPlan& plan) {
  std::vector<Configuration> out;
  out.reserve(plan.tasks.size() + 1);
  BodyState s = initial_state(problem);
  out.push_back(configuration_of(problem, s));
  for (const Task& t : plan.tasks) {
    apply_task(s, t);
    out.push_back(configuration_of(problem, s));
  }
  return out;
}

bool matches_expected(const Problem& problem, const BodyState& state, const Placement& placement) {
  std::unordered_map<Vec3i, CellIndex, Vec3iHash> where;
  for (CellIndex i = 0; i < state.at.size(); ++i)
    if (!where.emplace(state.at[i], i).second) return false;
  if (problem.expected.size() != state.at.size()) return false;
  const Catalog& cat = problem.initial.catalog();
  for (CellIndex e = 0; e < problem.expected.size(); ++e) {
    const Cell& ec = problem.expected.cell(e);
    auto it = where.find(placement.apply(ec.at));
    if (it == where.end()) return false;
    const Cell& ic = problem.initial.cell(it->second);
    if (ic.type != ec.type) return false;
    if (!ec.id.empty() && ec.id != ic.id) return false;
    if (!cat.equivalent(ic.type, state.orientation[it->second], placement.rotation * ec.orientation))
      return false;
  }
  return true;
}

TaskStats recount_task_stats(const TaskPlan& plan, std::size_t cells) {
  TaskStats s;
  s.layers = plan.stats.layers;
  s.lower_bound_carries = plan.stats.lower_bound_carries;
  std::vector<bool> moved(cells, false);
  for (const Task& t : plan.tasks) {
    ++s.tasks;
    (t.group() ? s.group_carries : s.carries) += 1;
    s.cell_moves += t.moves.size();
    switch (t.phase) {
      case TaskPhase::melt: ++s.melt; break;
      case TaskPhase::sort: ++s.sort; break;
      case TaskPhase::grow: ++s.grow; break;
    }
    for (const TaskMove& m : t.moves)
      if (m.cell < cells && !moved[m.cell]) {
        moved[m.cell] = true;
        ++s.cells_moved;
      }
  }
  return s;
}

namespace {
TaskViolation violation(TaskViolation::Kind k, std::size_t task, CellIndex cell, std::string msg) {
  TaskViolation v;
  v.kind = k;
  v.task = task;
  v.cell = cell;
  v.message = std::move(msg);
  return v;
}

bool same_stats(const TaskStats& a, const TaskStats& b) {
  return a.tasks == b.tasks && a.carries == b.carries && a.group_carries == b.group_carries &&
         a.cells_moved == b.cells_moved && a.cell_moves == b.cell_moves && a.melt == b.melt &&
         a.sort == b.sort && a.grow == b.grow;
}
}  // namespace

std::optional<TaskViolation> check_task_plan(const Problem& problem, const TaskPlan& plan) {
  using K = TaskViolation::Kind;
  const std::size_t n = problem.initial.size();
  BodyState s = initial_state(problem);
  Configuration body = configuration_of(problem, s);
  std::vector<int> seen(n, -1);
  for (std::size_t k = 0; k < plan.tasks.size(); ++k) {
    const Task& t = plan.tasks[k];
    const std::string where = "task " + std::to_string(k) + " (" + std::string(to_string(t.phase)) + ")";
    if (t.moves.empty()) return violation(K::empty_task, k, kNoCell, where + " moves nothing");
    // Cells, positions, rigidity.
    std::vector<bool> removed(n, false);
    const TaskMove& m0 = t.moves.front();
    if (m0.cell >= n) return violation(K::bad_cell, k, m0.cell, where + " names no initial cell");
    const Rotation rot = m0.orientation * m0.from_orientation.inverse();
    const Vec3i shift = m0.to - rot.apply(m0.from);
    for (const TaskMove& m : t.moves) {
      if (m.cell >= n || seen[m.cell] == static_cast<int>(k))
        return violation(K::bad_cell, k, m.cell, where + " names a cell twice or no cell");
      seen[m.cell] = static_cast<int>(k);
      const std::string& id = problem.initial.cell(m.cell).id;
      if (s.at[m.cell] != m.from || s.orientation[m.cell] != m.from_orientation)
        return violation(K::stale_from, k, m.cell,
                         where + ": cell " + id + " is at " + to_string(s.at[m.cell]) + ", not " +
                             to_string(m.from));
      if (m.to != rot.apply(m.from) + shift || m.orientation != rot * m.from_orientation)
        return violation(K::not_rigid, k, m.cell, where + ": the moves are not one rigid motion");
      removed[m.cell] = true;
    }
    // body's indices equal initial indices while no positions are shared (checked below).
    if (t.group()) {
      std::vector<bool> others(n, true);
      for (const TaskMove& m : t.moves) others[m.cell] = false;
      if (!body.is_connected(others))
        return violation(K::group_disconnected, k, m0.cell, where + ": the group is not connected among itself");
    }
    if (!body.is_connected(removed))
      return violation(K::rest_disconnected, k, m0.cell,
                       where + ": the cells that stay are not connected without the moved ones (cell " +
                           problem.initial.cell(m0.cell).id + " leaves an articulation point)");
    apply_task(s, t);
    body = configuration_of(problem, s);
    if (body.size() != n)
      return violation(K::overlap, k, m0.cell, where + ": two cells share a position");
    if (auto d = body.validate(false)) {
      if (d->kind == ConfigDefect::Kind::functional_face_blocked)
        return violation(K::functional_blocked, k, d->cell, where + ": " + d->message);
      if (d->kind == ConfigDefect::Kind::disconnected)
        return violation(K::body_disconnected, k, d->cell, where + ": " + d->message);
      return violation(K::overlap, k, d->cell, where + ": " + d->message);
    }
  }
  if (!matches_expected(problem, s, plan.placement))
    return violation(K::wrong_final, plan.tasks.size(), kNoCell,
                     "the final body is not the expected configuration under the placement");
  const TaskStats st = recount_task_stats(plan, n);
  if (!same_stats(st, plan.stats))
    return violation(K::stats_mismatch, plan.tasks.size(), kNoCell, "stats do not match the tasks");
  return std::nullopt;
}

namespace task_detail {

TaskFailure failure(TaskFailure::Kind k, CellIndex cell, std::string message) {
  TaskFailure f;
  f.kind = k;
  f.cell = cell;
  f.message = std::move(message);
  return f;
}

std::optional<TaskFailure> invalid_problem(const Problem& p) {
  using K = TaskFailure::Kind;
  if (auto d = p.initial.validate(false))
    return failure(K::invalid_problem, d->cell, "initial configuration: " + d->message);
  if (auto d = p.expected.validate(false))
    return failure(K::invalid_problem, d->cell, "expected configuration: " + d->message);
  if (auto d = validate(p)) return failure(K::invalid_problem, d->cell, d->message);
  return std::nullopt;
}

}  // namespace task_detail

}  // namespace cellsat
