// Exporting a plan as an animated glTF 2.0 binary (.glb) for viewers: every cell a node,
// the arm's four links as nodes, one animation `plan` on the plan's own time axis.
// The file's contract (node names, times, extras) is docs/export.md. Part of the io
// library: it writes files; nothing here throws, prints or exits.
#pragma once

#include <cstddef>
#include <string>

#include "cellsat/arm.hpp"
#include "cellsat/io.hpp"
#include "cellsat/plan.hpp"
#include "cellsat/problem.hpp"

namespace cellsat::io {

// Node names (docs/export.md): a viewer finds the nodes by them.
std::string cell_node_name(const std::string& cell_id);  // "cell <id>"
std::string arm_link_node_name(int k);                   // "arm link <k>", k = 1..4 from the base end
inline constexpr const char* kExportRootName = "cellsat plan";
inline constexpr const char* kExportAnimationName = "plan";

struct GlbExport {
  enum class Status {
    ok,
    plan_does_not_replay,  // the plan's steps cannot be followed from the initial body (error.message says why)
    exporter_failed,       // assimp refused the scene (a bug of ours or assimp's)
    write_failed,          // the file could not be written (error is FILE: message)
  };
  Status status = Status::ok;
  Diagnostic error;    // when not ok
  std::string bytes;   // the .glb file (make_glb only; export_glb leaves it empty)
  std::size_t nodes = 0;     // every node, the root included
  std::size_t channels = 0;  // animated nodes
  std::size_t keys = 0;      // position keys over all channels (rotation keys are as many)
  double duration_s = 0.0;   // the animation's length: the plan's duration
  explicit operator bool() const { return status == Status::ok; }
};

// The .glb of a plan of `problem` in memory. A plan with no steps gives the initial body
// with no arm and no animation (there is no posture to show).
GlbExport make_glb(const Problem& problem, const Plan& plan, const ArmModel& arm);

// make_glb, written atomically to `path` (a temporary file in the same directory renamed
// over it): a failure leaves no partial file.
GlbExport export_glb(const std::string& path, const Problem& problem, const Plan& plan, const ArmModel& arm);

}  // namespace cellsat::io
