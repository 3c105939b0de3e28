#!/usr/bin/env bash
# The README's pictures (docs/images/*.svg), made with `cellsat_plan render`:
#   sat128_before.svg  the 128-cell example's initial configuration, the arm at rest
#   sat128_sort.svg    its paper plan before the first group carry of the sort (step 3391
#                      of 7037): the body melted into chains on the plate
#   sat128_after.svg   its paper plan after the last step: the expected configuration,
#                      placed where the lower bound puts it, built by the replayed plan
#   sat16_carry.svg    sat16 planned (direct planner, seed 1; about 6 s) at t = 255 s,
#                      in the middle of a carry
#
#   bash scripts/make_readme_pictures.sh [CELLSAT_PLAN] [SAT128_PLAN]
#
#   CELLSAT_PLAN  the program (default: build/bin/cellsat_plan)
#   SAT128_PLAN   a paper plan of sat128 (for instance build/test-plans/sat128-paper.json,
#                 kept by the Release suite under .ci/run); without it sat128 is planned
#                 here with --planner paper, about 13 minutes
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bin="${1:-build/bin/cellsat_plan}"
out=docs/images
mkdir -p "$out"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

sat128=data/examples/sat128/problem.yaml
plan128="${2:-}"
if [[ -z "$plan128" ]]; then
  plan128="$tmp/sat128.json"
  "$bin" plan "$sat128" -o "$plan128" --planner paper
fi
"$bin" render "$sat128" -o "$out/sat128_before.svg"
"$bin" render "$sat128" "$plan128" --step 3391 -o "$out/sat128_sort.svg"
"$bin" render "$sat128" "$plan128" --step end -o "$out/sat128_after.svg"
"$bin" plan data/examples/sat16/problem.yaml -o "$tmp/sat16.json"
"$bin" render data/examples/sat16/problem.yaml "$tmp/sat16.json" --time 255 -o "$out/sat16_carry.svg"
