// cellsat_plan batch: plans every problem of a directory or a manifest in parallel threads
// and writes one summary row per problem (CSV and/or JSON, atomically). docs/batch.md.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

namespace cellsat_plan {

struct BatchArgs {
  std::string source;     // a directory (searched recursively) or a manifest file
  std::string csv;        // -o: the CSV summary
  std::string json;       // --json: the same records as JSON
  std::string plans;      // --plans: where each verified plan is written, if anywhere
  std::string planner = "direct";
  std::string shard;      // "I/N": problems whose index in the sorted list is I modulo N
  std::uint64_t seed = 1;
  double time_limit = 0.0;  // seconds per problem; 0: none
  unsigned jobs = 0;        // threads; 0: the hardware's
};

// Adds the `batch` subcommand to `app`, filling `args` when it is parsed.
CLI::App* add_batch_command(CLI::App& app, BatchArgs& args);

// Runs it. Exit status: 0 every problem got a verified plan, 1 some did not, 2 the
// arguments, the directory or the manifest are bad or the summary could not be written,
// 3 an internal error (a bug; the summary is still written when it can be).
int batch_command(const BatchArgs& args);

}  // namespace cellsat_plan
