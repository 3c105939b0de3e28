// cellsat_plan render: an isometric SVG snapshot of a plan's body at one step (or moment),
// or of a problem's expected shape; written atomically. docs/render.md.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace cellsat_plan {

struct RenderArgs {
  std::string problem;
  std::string plan;             // optional: without it only the initial (step 0) or expected body
  std::string out;              // -o: the SVG file
  std::string step;             // K (0..steps; steps: after the last) or "end"; empty: 0
  double time = -1.0;           // --time: seconds into the plan instead of a step; < 0: not given
  bool expected = false;        // the expected configuration, placed as the plan (or lower bound) places it
  std::string arm;              // --arm: the assembling cell's parameters (default: the paper's)
  std::string title;            // replaces the generated title
  double scale = 32.0;          // pixels per cell side
  std::string view = "+x+y+z";  // the corner the body is seen from
  bool no_legend = false;
  bool no_meshes = false;
};

// Adds the `render` subcommand to `app`, filling `args` when it is parsed.
CLI::App* add_render_command(CLI::App& app, RenderArgs& args);

// Runs it. Exit status: 0 written, 1 the plan cannot be followed from the problem's
// initial body, 2 bad input or arguments (a step out of range) or the file could not be
// written, 3 an internal error.
int render_command(const RenderArgs& args);

}  // namespace cellsat_plan
