// Running the real executables from tests: a command through the shell, without stdin,
// its stdout and stderr captured through files in a scratch directory.
#pragma once

#include <filesystem>
#include <string>

namespace test_run {

struct Outcome {
  int status = -1;  // the exit status; -1 when the process did not exit normally
  std::string out, err;
};

// The whole file (binary), or "" when it cannot be read.
std::string slurp(const std::filesystem::path& p);

// `'path'` for a shell command line.
std::string quote(const std::filesystem::path& p);

// Runs `command` with `sh -c`, stdin from /dev/null, stdout and stderr into
// `scratch`/.out and .err (created if need be), read back into the outcome.
Outcome run(const std::string& command, const std::filesystem::path& scratch);

// Runs the build's executable `program` (cellsat_plan, cellsat_bench, ...) with `args`
// (already shell-quoted where needed) from `cwd` (or the current directory when empty).
Outcome run_tool(const std::string& program, const std::string& args, const std::filesystem::path& scratch,
                 const std::filesystem::path& cwd = {});

}  // namespace test_run
