#!/usr/bin/env bash
# Browser test of the viewer (docs/viewer.md): plans an example, exports it as a .glb,
# builds the viewer, opens both in headless Chromium, scrubs to the middle step, takes a
# screenshot and checks the canvas and the step counter (apps/viewer/test/viewer_test.mjs).
#
#   bash scripts/viewer_test.sh [BUILD_DIR] [--example NAME] [--planner NAME] [--plan FILE] [--no-deps]
#
#   BUILD_DIR       release build tree, relative to the repository root (default: build);
#                   cellsat_plan is built there if needed, the viewer into BUILD_DIR/viewer,
#                   the plan, .glb and screenshot into BUILD_DIR/viewer-test/
#   --example NAME  data/examples/NAME/problem.yaml (default: sat16, or $CELLSAT_VIEWER_EXAMPLE).
#                   sat128 (the 128-cell example) plans in about 13 min with --planner paper.
#   --planner NAME  the planner that plans the example (default: cellsat_plan's, direct)
#   --plan FILE     a plan of the example made already (.ci/run passes the one the Release
#                   suite planned and verified); it is verified again instead of planning
#   --no-deps       do not check scripts/debian-packages-viewer.txt
#
# Installs the missing packages of scripts/debian-packages-viewer.txt (nodejs, npm,
# chromium) with apt-get, as root or through sudo. Runs as root without stdin (Chromium
# then runs with --no-sandbox). Exits 0 when every check passes, 1 when one fails, 2 on
# bad arguments or a failed build.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir=build
example="${CELLSAT_VIEWER_EXAMPLE:-sat16}"
deps=1
planner=""
given_plan=""
die() {
  echo "viewer_test.sh: $*" >&2
  exit 2
}
while [[ $# -gt 0 ]]; do
  case "$1" in
    --example) [[ $# -ge 2 ]] || die "--example needs a name"; example="$2"; shift ;;
    --example=*) example="${1#*=}" ;;
    --planner) [[ $# -ge 2 ]] || die "--planner needs a name"; planner="$2"; shift ;;
    --planner=*) planner="${1#*=}" ;;
    --plan) [[ $# -ge 2 ]] || die "--plan needs a file"; given_plan="$2"; shift ;;
    --plan=*) given_plan="${1#*=}" ;;
    --no-deps) deps=0 ;;
    -h | --help) sed -n '2,21p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) die "unknown argument '$1' (see --help)" ;;
    *) build_dir="$1" ;;
  esac
  shift
done
[[ "$build_dir" = /* ]] || build_dir="$root/$build_dir"
problem="$root/data/examples/$example/problem.yaml"
[[ -r "$problem" ]] || die "no example '$example' ($problem)"
[[ -z "$given_plan" || -r "$given_plan" ]] || die "cannot read the plan '$given_plan'"
[[ -z "$given_plan" || -z "$planner" ]] || die "--plan and --planner exclude each other"

# --- packages (as scripts/setup.sh does it, from the viewer's own list) ---------------
install_missing_packages() {
  local list="$root/scripts/debian-packages-viewer.txt" line pkg
  local -a missing=()
  command -v dpkg-query >/dev/null 2>&1 || { echo "viewer_test.sh: no dpkg here; not checking packages" >&2; return 0; }
  while IFS= read -r line || [[ -n "$line" ]]; do
    line="${line%%#*}"
    for pkg in $line; do
      [[ "$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)" == "install ok installed" ]] && continue
      # A node or npm from elsewhere (NodeSource's nodejs bundles npm; Debian's npm
      # package would conflict with it) is as good.
      case "$pkg" in
        nodejs) command -v node >/dev/null 2>&1 && continue ;;
        npm) command -v npm >/dev/null 2>&1 && continue ;;
      esac
      missing+=("$pkg")
    done
  done <"$list"
  [[ ${#missing[@]} -eq 0 ]] && return 0
  local -a as_root=()
  if [[ "$(id -u)" -ne 0 ]]; then
    command -v sudo >/dev/null 2>&1 || die "missing packages (${missing[*]}), not root and no sudo"
    as_root=(sudo)
  fi
  echo "viewer_test.sh: installing ${missing[*]}"
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q </dev/null
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y -q --no-install-recommends "${missing[@]}" </dev/null
}
[[ "$deps" -eq 1 ]] && install_missing_packages
chromium="$(command -v chromium || true)"
[[ -n "$chromium" ]] || die "chromium not found (scripts/debian-packages-viewer.txt)"

# --- cellsat_plan and the viewer ------------------------------------------------------
generator=()
[[ -f "$build_dir/CMakeCache.txt" ]] || generator=(-G Ninja)
cmake -S "$root" -B "$build_dir" "${generator[@]}" --log-level=WARNING \
  -DCMAKE_BUILD_TYPE=Release -DCELLSAT_BUILD_APPS=ON >/dev/null || die "cannot configure $build_dir"
cmake --build "$build_dir" -j "${CELLSAT_JOBS:-$(nproc 2>/dev/null || echo 2)}" --target cellsat_plan ||
  die "cannot build cellsat_plan in $build_dir"
bash "$root/apps/viewer/build.sh" "$build_dir" </dev/null || die "cannot build the viewer"

# --- plan, export, browse -------------------------------------------------------------
plan_bin="$build_dir/bin/cellsat_plan"
work="$build_dir/viewer-test"
mkdir -p "$work"
plan="$work/$example.json"
glb="$work/$example.glb"
start=$SECONDS
if [[ -n "$given_plan" ]]; then
  # A plan from elsewhere is only shown once it replays: the page trusts what it is given.
  "$plan_bin" verify "$problem" "$given_plan" </dev/null ||
    { echo "viewer_test.sh: $given_plan does not verify on $example" >&2; exit 1; }
  plan="$given_plan"
else
  "$plan_bin" plan "$problem" -o "$plan" ${planner:+--planner "$planner"} </dev/null ||
    { echo "viewer_test.sh: cellsat_plan plan failed on $example" >&2; exit 1; }
fi
"$plan_bin" export "$problem" "$plan" -o "$glb" </dev/null || { echo "viewer_test.sh: cellsat_plan export failed on $example" >&2; exit 1; }
echo "viewer_test.sh: $([[ -n "$given_plan" ]] && echo verified || echo planned) and exported $example in $((SECONDS - start)) s: $(du -h "$glb" | cut -f1) .glb"
timeout 300 node "$build_dir/viewer-node/test/viewer_test.mjs" --viewer "$build_dir/viewer" \
  --glb "$glb" --plan "$plan" --screenshot "$work/$example.png" --chromium "$chromium" </dev/null
