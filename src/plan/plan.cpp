#include "cellsat/plan.hpp"

#include <algorithm>
#include <set>

namespace cellsat {

std::string_view to_string(StepOp op) {
  switch (op) {
    case StepOp::crawl: return "crawl";
    case StepOp::carry: return "carry";
    default: return "carry_group";
  }
}

std::optional<StepOp> parse_step_op(std::string_view text) {
  for (StepOp op : {StepOp::crawl, StepOp::carry, StepOp::carry_group})
    if (to_string(op) == text) return op;
  return std::nullopt;
}

PlanStats recount_stats(const Plan& plan, std::size_t cells) {
  PlanStats s;
  s.cells = cells;
  s.lower_bound_carries = plan.stats.lower_bound_carries;
  s.time_ms = plan.stats.time_ms;
  s.motions = plan.steps.size();
  std::set<std::string> moved;
  bool any_clearance = false;
  for (const Step& st : plan.steps) {
    switch (st.op) {
      case StepOp::crawl: ++s.crawls; break;
      case StepOp::carry: ++s.carries; break;
      case StepOp::carry_group: ++s.group_carries; break;
    }
    for (const MovedCell& m : st.moved) moved.insert(m.cell);
    s.duration_s += st.joints.duration();
    if (st.clearance) {
      s.min_clearance = any_clearance ? std::min(s.min_clearance, *st.clearance) : *st.clearance;
      any_clearance = true;
    }
  }
  s.cells_moved = moved.size();
  return s;
}

}  // namespace cellsat
