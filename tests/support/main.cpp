// The test runner: GoogleTest's flags first, then ours (see args.hpp).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "support/args.hpp"

namespace test_args {
namespace {
int g_cases = 0;
std::uint64_t g_seed = 0;
bool g_seeded = false;
CellRange g_cells{0, 0};
bool g_held = false;

// "MIN-MAX" or "N" (both ends N). Anything else ends the run: a campaign silently run at
// its default sizes would report on problems nobody asked for.
CellRange parse_cells(const std::string& text) {
  char* end = nullptr;
  const long lo = std::strtol(text.c_str(), &end, 10);
  long hi = lo;
  if (*end == '-') hi = std::strtol(end + 1, &end, 10);
  if (*end != '\0' || lo < 1 || hi < lo || hi > 100000) {
    std::fprintf(stderr, "--cells %s: expected MIN-MAX with 1 <= MIN <= MAX, e.g. 17-32\n", text.c_str());
    std::exit(2);
  }
  return {static_cast<int>(lo), static_cast<int>(hi)};
}
}  // namespace

int cases(int fallback) { return g_cases > 0 ? g_cases : fallback; }
std::uint64_t seed(std::uint64_t fallback) { return g_seeded ? fallback ^ g_seed : fallback; }
CellRange cells(CellRange fallback) { return g_cells.lo > 0 ? g_cells : fallback; }
bool held_landings() { return g_held; }

void parse(int argc, char** argv) {
  if (const char* e = std::getenv("CELLSAT_TEST_CASES")) g_cases = std::atoi(e);
  if (const char* e = std::getenv("CELLSAT_TEST_SEED")) {
    g_seed = std::strtoull(e, nullptr, 10);
    g_seeded = true;
  }
  if (const char* e = std::getenv("CELLSAT_TEST_CELLS")) g_cells = parse_cells(e);
  if (const char* e = std::getenv("CELLSAT_TEST_HELD")) g_held = std::string(e) == "1";
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--held-landings") g_held = true;
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cases") g_cases = std::atoi(argv[++i]);
    else if (a == "--seed") {
      g_seed = std::strtoull(argv[++i], nullptr, 10);
      g_seeded = true;
    } else if (a == "--cells")
      g_cells = parse_cells(argv[++i]);
  }
}
}  // namespace test_args

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  test_args::parse(argc, argv);
  return RUN_ALL_TESTS();
}
