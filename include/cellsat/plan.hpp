// A plan (DESIGN §5): the arm's steps from the initial configuration to the expected one,
// each with its joint trajectory. The contract between planners, verifier, viewer and
// benchmarks; io reads and writes it as the cellsat-plan JSON file.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cellsat/arm.hpp"
#include "cellsat/configuration.hpp"
#include "cellsat/problem.hpp"

namespace cellsat {

enum class StepOp : std::uint8_t { crawl, carry, carry_group };
std::string_view to_string(StepOp op);
std::optional<StepOp> parse_step_op(std::string_view text);

// Where a moved cell ends up after its step.
struct MovedCell {
  std::string cell;
  Vec3i at;
  Rotation orientation;
};

// Joint rows q[i] (θ1..θ5 in the base site's frame) at times t[i], seconds from the
// step's start. Rows are dense: no point of the arm or its load moves more than 0.05
// between two consecutive rows.
struct JointTrajectory {
  std::vector<double> t;
  std::vector<Joints> q;
  double duration() const { return t.empty() ? 0.0 : t.back(); }
};

struct Step {
  StepOp op = StepOp::crawl;
  Site base;  // the docked end that stays
  Site from;  // where the moving end starts (on the payload, for a carry)
  Site to;    // where it docks at the end (the payload's grip face in its new pose, for a carry)
  std::vector<MovedCell> moved;     // empty for a crawl
  std::optional<double> clearance;  // least distance outside separate and dock
  JointTrajectory joints;
};

struct PlanStats {
  std::size_t cells = 0;
  std::size_t motions = 0;  // steps
  std::size_t carries = 0;
  std::size_t crawls = 0;
  std::size_t group_carries = 0;
  std::size_t cells_moved = 0;  // distinct cells moved at least once
  std::size_t lower_bound_carries = 0;
  double min_clearance = 0.0;
  double duration_s = 0.0;
  struct TimeMs {
    double task = 0, path = 0, joint = 0, total = 0;
  } time_ms;
};

struct Plan {
  std::string planner;
  std::uint64_t seed = 0;
  Placement placement;
  std::array<Site, 2> arm;
  std::vector<Step> steps;
  PlanStats stats;
};

// The stats the steps imply (cells, counts, duration, min clearance); lower bound and
// times are carried over from `plan.stats`.
PlanStats recount_stats(const Plan& plan, std::size_t cells);

}  // namespace cellsat
