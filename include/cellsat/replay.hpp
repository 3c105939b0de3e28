// Replaying a plan for display (export, render, viewer): the body before every step and
// the scene (every cell's world pose, the arm's links) at any moment of the plan. It
// trusts the plan as far as it can be followed; verify() is what checks it.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "cellsat/arm.hpp"
#include "cellsat/configuration.hpp"
#include "cellsat/plan.hpp"

namespace cellsat {

// The scene at one moment. Cells are indexed like the initial configuration's.
struct Scene {
  std::size_t step = 0;  // the step under way; steps() once the plan is over
  double t = 0.0;        // seconds into that step
  std::vector<Eigen::Isometry3d> cells;  // centre and axes of each cell
  std::vector<bool> carried;             // moving with the arm at this moment
  // The arm, when the plan has a step to take its posture from: the base site's world
  // frame and the pose in it (links from the base end).
  std::optional<Eigen::Isometry3d> base;
  ArmPose arm;
  std::array<Site, 2> docked;  // the sites both ends are docked at (between steps) or the base and from (during)
};

class PlanReplay {
 public:
  // Replays the moved cells of every step. Fails (nullopt, with the reason in *why) when
  // a step names a cell that is not in the body, moves a cell onto an occupied position,
  // or has no joint rows.
  static std::optional<PlanReplay> make(const Configuration& initial, const Plan& plan, const ArmModel& arm,
                                        std::string* why = nullptr);

  std::size_t steps() const { return plan_.steps.size(); }
  const Plan& plan() const { return plan_; }
  // The body before step k; k == steps() gives the final body. Same cell order as initial.
  const Configuration& body_before(std::size_t k) const { return bodies_[k]; }
  // When step k starts, in seconds from the plan's start (k == steps(): the duration).
  double start_of(std::size_t k) const { return starts_[k]; }
  double duration() const { return starts_.back(); }
  // The step under way at plan time `time` (clamped to [0, duration]); steps() at the end.
  std::size_t step_at(double time) const;

  // The scene at plan time `time` (clamped): joint rows interpolated linearly, as DESIGN §5
  // allows; carried cells move rigidly with the moving end.
  Scene at(double time) const;
  // The scene when step k is about to start (k == steps(): after the last step).
  Scene before_step(std::size_t k) const;

 private:
  PlanReplay() = default;
  Scene scene(std::size_t k, double t) const;

  Plan plan_;
  ArmModel arm_;
  std::vector<Configuration> bodies_;  // steps() + 1
  std::vector<double> starts_;         // steps() + 1
  std::vector<std::vector<CellIndex>> moved_;  // per step, indices of moved cells
};

}  // namespace cellsat
