#!/usr/bin/env bash
# The demo: sets the machine up (Release, apps only), then checks the 16-cell example
# problem with cellsat_plan and prints its summary.
#
#   bash scripts/demo.sh [PROBLEM.yaml]     (default: data/examples/sat16/problem.yaml)
#
# Environment: BUILD_DIR (default build), CELLSAT_JOBS (compile jobs).
# Exit status: cellsat_plan's (0 ok, 1 invalid plan, 2 bad input), or 2 when the build
# or the example is missing.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

build_dir="${BUILD_DIR:-build}"
problem="${1:-data/examples/sat16/problem.yaml}"

echo "== cellsat demo: build (Release, $build_dir/)"
bash scripts/setup.sh --build-dir "$build_dir" --build-type Release

plan_bin="$build_dir/bin/cellsat_plan"
if [[ ! -x "$plan_bin" ]]; then
  echo "demo.sh: $plan_bin was not built" >&2
  exit 2
fi
if [[ ! -f "$problem" ]]; then
  echo "demo.sh: $problem does not exist (yet): the example problems are not in the tree" >&2
  exit 2
fi

# When the planner lands, this becomes: plan the problem into a plan file, then
# `cellsat_plan verify PROBLEM PLAN` on it, and print both summaries.
echo "== cellsat_plan check $problem"
status=0
"$plan_bin" check "$problem" || status=$?
if [[ "$status" -eq 0 ]]; then
  echo "== demo: ok"
else
  echo "== demo: cellsat_plan check exited with status $status" >&2
fi
exit "$status"
