// Command-line knobs for seeded random tests: `--cases N` sets the case count of every
// random campaign (instead of its default), `--seed S` changes every campaign's seed.
// CELLSAT_TEST_CASES / CELLSAT_TEST_SEED in the environment do the same for ctest runs.
#pragma once

#include <cstdint>

namespace test_args {

// The number of random cases a campaign runs: `fallback` unless --cases was given.
int cases(int fallback);
// The seed of a campaign: `fallback` unless --seed was given, then fallback ^ seed.
std::uint64_t seed(std::uint64_t fallback);

void parse(int argc, char** argv);

}  // namespace test_args
