// The test runner: GoogleTest's flags first, then ours (see args.hpp).
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "support/args.hpp"

namespace test_args {
namespace {
int g_cases = 0;
std::uint64_t g_seed = 0;
bool g_seeded = false;
}  // namespace

int cases(int fallback) { return g_cases > 0 ? g_cases : fallback; }
std::uint64_t seed(std::uint64_t fallback) { return g_seeded ? fallback ^ g_seed : fallback; }

void parse(int argc, char** argv) {
  if (const char* e = std::getenv("CELLSAT_TEST_CASES")) g_cases = std::atoi(e);
  if (const char* e = std::getenv("CELLSAT_TEST_SEED")) {
    g_seed = std::strtoull(e, nullptr, 10);
    g_seeded = true;
  }
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cases") g_cases = std::atoi(argv[++i]);
    else if (a == "--seed") {
      g_seed = std::strtoull(argv[++i], nullptr, 10);
      g_seeded = true;
    }
  }
}
}  // namespace test_args

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  test_args::parse(argc, argv);
  return RUN_ALL_TESTS();
}
