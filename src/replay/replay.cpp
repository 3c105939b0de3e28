#include "cellsat/replay.hpp"

#include <algorithm>

namespace cellsat {
namespace {

bool fail(std::string* why, std::string text) {
  if (why) *why = std::move(text);
  return false;
}

}  // namespace

std::optional<PlanReplay> PlanReplay::make(const Configuration& initial, const Plan& plan, const ArmModel& arm,
                                           std::string* why) {
  PlanReplay r;
  r.plan_ = plan;
  r.arm_ = arm;
  r.bodies_.reserve(plan.steps.size() + 1);
  r.bodies_.push_back(initial);
  r.starts_.push_back(0.0);
  for (std::size_t k = 0; k < plan.steps.size(); ++k) {
    const Step& st = plan.steps[k];
    const Configuration& now = r.bodies_.back();
    const std::string where = "step " + std::to_string(k) + ": ";
    if (st.joints.q.empty() || st.joints.t.size() != st.joints.q.size()) {
      fail(why, where + "no joint rows");
      return std::nullopt;
    }
    for (const std::string& id : {st.base.cell, st.from.cell})
      if (now.find(id) == kNoCell) {
        fail(why, where + "cell '" + id + "' is not in the body");
        return std::nullopt;
      }
    std::vector<Cell> cells = now.cells();
    std::vector<CellIndex> moved;
    for (const MovedCell& m : st.moved) {
      const CellIndex i = now.find(m.cell);
      if (i == kNoCell) {
        fail(why, where + "moved cell '" + m.cell + "' is not in the body");
        return std::nullopt;
      }
      cells[i].at = m.at;
      cells[i].orientation = m.orientation;
      moved.push_back(i);
    }
    Configuration next(now.catalog_ptr());
    for (Cell& c : cells)
      if (next.add(std::move(c))) {
        fail(why, where + "two cells end up in one position");
        return std::nullopt;
      }
    r.bodies_.push_back(std::move(next));
    r.moved_.push_back(std::move(moved));
    r.starts_.push_back(r.starts_.back() + st.joints.duration());
  }
  return r;
}

std::size_t PlanReplay::step_at(double time) const {
  if (!(time < duration())) return steps();
  // The last step starting at or before `time`; zero-length steps before it are passed.
  const auto it = std::upper_bound(starts_.begin(), starts_.end() - 1, std::max(time, 0.0));
  return static_cast<std::size_t>(it - starts_.begin()) - 1;
}

Scene PlanReplay::at(double time) const {
  const std::size_t k = step_at(time);
  if (k == steps()) return before_step(k);
  return scene(k, std::max(time, 0.0) - starts_[k]);
}

Scene PlanReplay::before_step(std::size_t k) const {
  if (k < steps()) return scene(k, 0.0);
  Scene s;
  s.step = steps();
  const Configuration& body = bodies_.back();
  s.carried.assign(body.size(), false);
  for (const Cell& c : body.cells()) s.cells.push_back(cell_pose(c.at, c.orientation));
  if (steps() == 0) {
    s.docked = plan_.arm;
    return s;
  }
  // After the last step the arm rests in that step's last row.
  const Step& st = plan_.steps.back();
  const Configuration& before = bodies_[steps() - 1];
  s.base = site_frame(before.cell(before.find(st.base.cell)).at, st.base.face);
  s.arm = forward(arm_, st.joints.q.back());
  s.docked = {st.base, st.to};
  s.t = 0.0;
  return s;
}

Scene PlanReplay::scene(std::size_t k, double t) const {
  const Step& st = plan_.steps[k];
  const Configuration& before = bodies_[k];
  const JointTrajectory& tr = st.joints;
  Scene s;
  s.step = k;
  s.t = std::clamp(t, 0.0, tr.duration());
  // Linear interpolation between the rows around t.
  Joints q = tr.q.back();
  const auto hi = std::upper_bound(tr.t.begin(), tr.t.end(), s.t);
  if (hi != tr.t.end()) {
    const std::size_t r = static_cast<std::size_t>(hi - tr.t.begin());
    if (r == 0) {
      q = tr.q.front();
    } else {
      const double span = tr.t[r] - tr.t[r - 1];
      const double u = span > 0 ? (s.t - tr.t[r - 1]) / span : 1.0;
      q = (1.0 - u) * tr.q[r - 1] + u * tr.q[r];
    }
  }
  const Eigen::Isometry3d B = site_frame(before.cell(before.find(st.base.cell)).at, st.base.face);
  s.base = B;
  s.arm = forward(arm_, q);
  s.docked = {st.base, st.from};
  s.carried.assign(before.size(), false);
  for (const Cell& c : before.cells()) s.cells.push_back(cell_pose(c.at, c.orientation));
  // Carried cells keep their pose relative to the moving end from the first row on.
  const Eigen::Isometry3d motion = B * s.arm.end * (B * forward_end(arm_, tr.q.front())).inverse();
  for (CellIndex i : moved_[k]) {
    s.carried[i] = true;
    s.cells[i] = motion * s.cells[i];
  }
  return s;
}

}  // namespace cellsat
