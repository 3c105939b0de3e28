#!/usr/bin/env bash
# The README's pictures (docs/images/*.svg), made with `cellsat_plan render`:
#   sat128_before.svg  the 128-cell example's initial configuration, the arm at rest
#   sat128_after.svg   its expected configuration, placed where the lower bound puts it
#                      (no planner plans sat128 yet, so there is no plan to replay)
#   sat16_carry.svg    sat16 planned (direct planner, seed 1; about 45 s) at t = 255 s,
#                      in the middle of a carry
#
#   bash scripts/make_readme_pictures.sh [CELLSAT_PLAN]   (default: build/bin/cellsat_plan)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bin="${1:-build/bin/cellsat_plan}"
out=docs/images
mkdir -p "$out"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

"$bin" render data/examples/sat128/problem.yaml -o "$out/sat128_before.svg"
"$bin" render data/examples/sat128/problem.yaml --expected -o "$out/sat128_after.svg"
"$bin" plan data/examples/sat16/problem.yaml -o "$tmp/sat16.json"
"$bin" render data/examples/sat16/problem.yaml "$tmp/sat16.json" --time 255 -o "$out/sat16_carry.svg"
