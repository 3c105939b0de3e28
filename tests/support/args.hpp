// Command-line knobs for seeded random tests: `--cases N` sets the case count of every
// random campaign (instead of its default), `--seed S` changes every campaign's seed, and
// `--cells MIN-MAX` the body sizes of the campaigns that take it (the end-to-end planner
// campaign). CELLSAT_TEST_CASES / CELLSAT_TEST_SEED / CELLSAT_TEST_CELLS in the environment
// do the same for ctest runs; see held_landings() below.
#pragma once

#include <cstdint>

namespace test_args {

// The number of random cases a campaign runs: `fallback` unless --cases was given.
int cases(int fallback);
// The seed of a campaign: `fallback` unless --seed was given, then fallback ^ seed.
std::uint64_t seed(std::uint64_t fallback);

// The body sizes of a campaign, [lo, hi]: the fallback unless --cells was given.
struct CellRange {
  int lo, hi;
};
CellRange cells(CellRange fallback);

// --held-landings (CELLSAT_TEST_HELD=1): the end-to-end planner campaign and the direct task
// planner's random campaign plan with its hold_on_landing and choose_targets
// (docs/planners.md, "Holes behind strands").
bool held_landings();

void parse(int argc, char** argv);

}  // namespace test_args
