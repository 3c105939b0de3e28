// The verifier: replays a plan from the initial configuration and checks every invariant
// of DESIGN §5 at every step, rebuilding the body from scratch each time. It trusts
// nothing a planner computed except the plan itself.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "cellsat/arm.hpp"
#include "cellsat/plan.hpp"
#include "cellsat/problem.hpp"

namespace cellsat {

// What a plan can violate. The numbered ones are DESIGN §5's invariants 1-5.
enum class Invariant : std::uint8_t {
  docked_sites = 1,   // 1: base is a docked site, not on a moved cell; from is the other
  sites_clear = 2,    // 2: sites are interfaces facing empty positions; no cell in an end's position
  body_intact = 3,    // 3: staying cells connected, body connected after, no overlap, functional faces clear
  motion = 4,         // 4: reachable within joint limits, docking poses, dense rows, collision-free
  goal = 5,           // 5: the final body is the expected configuration under the placement
  plan_header = 6,    // the plan's own fields: arm, placement, step shapes
  stats = 7,          // the stats agree with the steps
};
std::string_view to_string(Invariant i);  // "invariant 3 (body intact)"

struct VerifyOptions {
  ArmModel arm;
  double tolerance = 1e-6;      // docking pose, positions
  double max_row_travel = 0.05;  // DESIGN §5 row density
  double density_slack = 1e-9;
};

struct Violation {
  Invariant invariant = Invariant::plan_header;
  std::ptrdiff_t step = -1;  // 0-based index of the step; -1 for the plan as a whole
  std::string message;
};

struct VerifyReport {
  std::optional<Violation> violation;  // the first one found; none when valid
  std::size_t steps_checked = 0;
  explicit operator bool() const { return !violation; }
  bool valid() const { return !violation; }
};

// Never throws. The problem must be valid (as io's loaders guarantee).
VerifyReport verify(const Problem& problem, const Plan& plan, const VerifyOptions& options = {});

}  // namespace cellsat
