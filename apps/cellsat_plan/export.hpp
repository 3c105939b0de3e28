// cellsat_plan export: a plan as an animated glTF 2.0 binary (.glb) for viewers, written
// atomically. docs/export.md describes the file.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace cellsat_plan {

struct ExportArgs {
  std::string problem;
  std::string plan;
  std::string out;  // -o: the .glb file
  std::string arm;  // --arm: the assembling cell's parameters (default: the paper's)
};

// Adds the `export` subcommand to `app`, filling `args` when it is parsed.
CLI::App* add_export_command(CLI::App& app, ExportArgs& args);

// Runs it. Exit status: 0 written, 1 the plan cannot be followed from the problem's
// initial body, 2 bad input (FILE:LINE:COL) or the file could not be written, 3 an
// internal error (assimp refused the scene).
int export_command(const ExportArgs& args);

}  // namespace cellsat_plan
