// Internals shared by the task planners (not installed).
#pragma once

#include <optional>
#include <string>

#include "cellsat/task.hpp"

namespace cellsat::task_detail {

TaskFailure failure(TaskFailure::Kind k, CellIndex cell, std::string message);

// The problem check every task planner starts with: both configurations valid and the
// problem pairing them (invalid_problem naming the offending cell), or nothing.
std::optional<TaskFailure> invalid_problem(const Problem& p);

}  // namespace cellsat::task_detail
