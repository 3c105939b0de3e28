#!/usr/bin/env bash
# Makes a Debian 12 machine ready to build cellsat, then configures and builds it.
#
#   bash scripts/setup.sh [--tests] [--build-dir DIR] [--build-type TYPE]
#                         [--sanitize LIST] [--jobs N] [--target T]... [--no-deps]
#
#   --tests           build the test suite too (-DCELLSAT_BUILD_TESTS=ON; default OFF)
#   --build-dir DIR   build tree, relative to the repository root (default: build)
#   --build-type T    Release (default), Debug, RelWithDebInfo, MinSizeRel
#   --sanitize LIST   e.g. address,undefined (-DCELLSAT_SANITIZE; default: none)
#   --jobs N          parallel compile jobs (default: CELLSAT_JOBS or the number of cores)
#   --target T        build only target T (repeatable; default: everything)
#   --no-deps         skip the package check (for machines that are not Debian)
#
# Packages: installs what scripts/debian-packages.txt lists and dpkg says is missing;
# `apt-get update` runs only then. As root it calls apt-get itself, otherwise through
# sudo when sudo exists. When nothing is missing it says nothing about packages, and
# running it twice rebuilds nothing. scripts/demo.sh and scripts/test.sh use it.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

tests=OFF
build_dir=build
build_type=Release
sanitize=""
jobs="${CELLSAT_JOBS:-$(nproc 2>/dev/null || echo 2)}"
deps=1
targets=()

die() {
  echo "setup.sh: $*" >&2
  exit 2
}
usage() {
  sed -n '2,18p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
}
need_value() {
  [[ $# -ge 2 && -n "$2" ]] || die "$1 needs a value (see --help)"
}

while [[ $# -gt 0 ]]; do
  case "$1" in
    --tests) tests=ON ;;
    --no-tests) tests=OFF ;;
    --build-dir) need_value "$@"; build_dir="$2"; shift ;;
    --build-dir=*) build_dir="${1#*=}" ;;
    --build-type) need_value "$@"; build_type="$2"; shift ;;
    --build-type=*) build_type="${1#*=}" ;;
    --sanitize) need_value "$@"; sanitize="$2"; shift ;;
    --sanitize=*) sanitize="${1#*=}" ;;
    --jobs | -j) need_value "$@"; jobs="$2"; shift ;;
    --jobs=*) jobs="${1#*=}" ;;
    --target) need_value "$@"; targets+=(--target "$2"); shift ;;
    --target=*) targets+=(--target "${1#*=}") ;;
    --no-deps) deps=0 ;;
    -h | --help) usage; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
  shift
done

case "$build_type" in
  Release | Debug | RelWithDebInfo | MinSizeRel) ;;
  *) die "unknown build type '$build_type'" ;;
esac
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || die "--jobs wants a positive number, not '$jobs'"
[[ "$build_dir" = /* ]] || build_dir="$root/$build_dir"

# --- packages -----------------------------------------------------------------------
install_missing_packages() {
  local list="$root/scripts/debian-packages.txt"
  [[ -r "$list" ]] || die "cannot read $list"
  if ! command -v dpkg-query >/dev/null 2>&1; then
    echo "setup.sh: no dpkg here; not checking packages (see $list)" >&2
    return 0
  fi

  local -a wanted=() missing=()
  local line pkg
  while IFS= read -r line || [[ -n "$line" ]]; do
    line="${line%%#*}"
    for pkg in $line; do wanted+=("$pkg"); done
  done <"$list"

  for pkg in "${wanted[@]}"; do
    # "install ok installed" only; half-installed or removed-with-config count as missing.
    if [[ "$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)" != "install ok installed" ]]; then
      missing+=("$pkg")
    fi
  done
  [[ ${#missing[@]} -eq 0 ]] && return 0

  local -a as_root=()
  if [[ "$(id -u)" -ne 0 ]]; then
    command -v sudo >/dev/null 2>&1 ||
      die "missing packages (${missing[*]}) and not root, and there is no sudo: install them as root"
    as_root=(sudo)
  fi
  echo "setup.sh: installing ${missing[*]}"
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y -q --no-install-recommends "${missing[@]}"
}

if [[ "$deps" -eq 1 ]]; then
  install_missing_packages
fi

# --- configure and build ------------------------------------------------------------
# An existing build tree keeps its generator (CMake refuses to switch); a new one gets Ninja.
generator=()
if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
  generator=(-G Ninja)
fi

cmake -S "$root" -B "$build_dir" "${generator[@]}" --log-level=WARNING \
  -DCMAKE_BUILD_TYPE="$build_type" \
  -DCELLSAT_BUILD_APPS=ON \
  -DCELLSAT_BUILD_TESTS="$tests" \
  -DCELLSAT_SANITIZE="$sanitize" \
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON
cmake --build "$build_dir" --parallel "$jobs" "${targets[@]}"
