// cellsat_plan export PROBLEM PLAN -o OUT.glb (docs/export.md).
#include "export.hpp"

#include <chrono>
#include <iostream>

#include "cellsat/export.hpp"
#include "cellsat/io.hpp"
#include "exit_status.hpp"

namespace cellsat_plan {

CLI::App* add_export_command(CLI::App& app, ExportArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "export", "Export a plan as an animated glTF 2.0 binary (.glb): cells, the arm's links, one animation 'plan'");
  cmd->add_option("PROBLEM", args.problem, "The problem file")->required();
  cmd->add_option("PLAN", args.plan, "The plan file (JSON)")->required();
  cmd->add_option("-o,--output", args.out, "The .glb file to write")->required();
  cmd->add_option("--arm", args.arm, "The assembling cell's parameters (YAML; default: data/arm/default.yaml's)");
  return cmd;
}

int export_command(const ExportArgs& a) {
  using namespace cellsat;
  const auto problem = io::load_problem(a.problem);
  if (!problem) return bad_input(problem.error);
  const auto plan = io::load_plan(a.plan);
  if (!plan) return bad_input(plan.error);
  ArmModel arm;
  if (!a.arm.empty()) {
    const auto loaded = io::load_arm_model(a.arm);
    if (!loaded) return bad_input(loaded.error);
    arm = *loaded;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const io::GlbExport e = io::export_glb(a.out, *problem, *plan, arm);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  switch (e.status) {
    case io::GlbExport::Status::ok:
      break;
    case io::GlbExport::Status::plan_does_not_replay:
      std::cerr << a.plan << ": the plan cannot be followed from the problem's initial body: " << e.error.message << "\n";
      return kInvalid;
    case io::GlbExport::Status::write_failed:
      return bad_input(e.error);
    case io::GlbExport::Status::exporter_failed:
      std::cerr << "cellsat_plan: internal error (please report): the export failed: " << e.error.message << "\n";
      return kInternalError;
  }
  std::cout << a.out << ": " << e.nodes << " nodes (" << problem->initial.size() << " cells"
            << (plan->steps.empty() ? "" : ", 4 arm links") << ", the root), " << e.channels << " animated, "
            << e.keys << " keys, animation 'plan' of " << e.duration_s << " s over " << plan->steps.size()
            << " steps; " << static_cast<long>(ms) << " ms\n";
  return kOk;
}

}  // namespace cellsat_plan
