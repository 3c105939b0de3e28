#!/usr/bin/env bash
# The demo: sets the machine up (Release, apps only), checks the example problem, plans it
# with the default (direct) planner, and verifies the plan file it wrote, printing each summary.
#
#   bash scripts/demo.sh [PROBLEM.yaml]     (default: data/examples/sat16/problem.yaml)
#
# The 16-cell example takes about 16 s of planning on a 2-core machine;
# data/examples/plate4 is the quick one.
# Environment: BUILD_DIR (default build), CELLSAT_JOBS (compile jobs), PLAN_OUT (the plan
# file; default $BUILD_DIR/demo-plan.json), TIME_LIMIT (seconds of planning, default 600).
# Exit status: cellsat_plan's (0 ok, 1 no plan or invalid plan, 2 bad input), or 2 when
# the build or the example is missing.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

build_dir="${BUILD_DIR:-build}"
problem="${1:-data/examples/sat16/problem.yaml}"
plan_out="${PLAN_OUT:-$build_dir/demo-plan.json}"

echo "== cellsat demo: build (Release, $build_dir/)"
bash scripts/setup.sh --build-dir "$build_dir" --build-type Release

plan_bin="$build_dir/bin/cellsat_plan"
if [[ ! -x "$plan_bin" ]]; then
  echo "demo.sh: $plan_bin was not built" >&2
  exit 2
fi
if [[ ! -f "$problem" ]]; then
  echo "demo.sh: $problem does not exist" >&2
  exit 2
fi

run() {
  echo "== cellsat_plan $*"
  local status=0
  "$plan_bin" "$@" || status=$?
  if [[ "$status" -ne 0 ]]; then
    echo "== demo: cellsat_plan $1 exited with status $status" >&2
    exit "$status"
  fi
}

run check "$problem"
run plan "$problem" -o "$plan_out" --time-limit "${TIME_LIMIT:-600}"
run verify "$problem" "$plan_out"
echo "== demo: ok (plan in $plan_out)"
