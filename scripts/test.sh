#!/usr/bin/env bash
# Sets the machine up with the test suite, builds it, and runs the whole suite.
#
#   bash scripts/test.sh [setup options]      (see scripts/setup.sh --help)
#
# e.g. bash scripts/test.sh --build-dir build-asan --build-type Debug --sanitize address,undefined
# Environment: CTEST_JOBS (default 2), CELLSAT_TEST_TIMEOUT (seconds a test may take,
# default 1500), CELLSAT_JOBS (compile jobs).
# Exit status: ctest's (0 when every test passed), or setup's when the build fails.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

# The build directory setup.sh will use, to point ctest at it.
build_dir=build
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  case "${args[i]}" in
    --build-dir) build_dir="${args[i + 1]:-}" ;;
    --build-dir=*) build_dir="${args[i]#*=}" ;;
    -h | --help) bash scripts/setup.sh --help; exit 0 ;;
  esac
done

bash scripts/setup.sh --tests "$@"

# ctest starts the tests it knows to be long first, from its cost data; a fresh build dir
# has none, and then sat128's paper plan (about 8 minutes) started two thirds of the way
# through and package.add_subdirectory (both cores) only after it. The committed costs
# (seconds in Release, tests/ctest-costs.txt) stand in until ctest has measured its own;
# package.add_subdirectory is listed above sat128 (600, not its 87 s) so that it runs
# first, on both cores, and sat128 then runs beside all the rest.
costs="$build_dir/Testing/Temporary/CTestCostData.txt"
if [ ! -f "$costs" ]; then
  mkdir -p "$(dirname "$costs")"
  cp tests/ctest-costs.txt "$costs"
fi

# --no-tests=error: an empty suite (say, test discovery broke) is a failure, not a pass.
status=0
ctest --test-dir "$build_dir" --output-on-failure --no-tests=error \
  -j "${CTEST_JOBS:-2}" --timeout "${CELLSAT_TEST_TIMEOUT:-1500}" || status=$?
exit "$status"
