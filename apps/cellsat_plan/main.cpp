// cellsat_plan: the command-line face of cellsat. Subcommands:
//   plan PROBLEM -o PLAN  plan a problem, verify the plan, write it (atomically)
//   check FILE            validate a catalog, configuration or problem and summarise it
//   verify PROBLEM PLAN   replay a plan and check every invariant of DESIGN §5
//   batch DIR_OR_MANIFEST -o SUMMARY.csv  plan many problems in parallel (batch.cpp, docs/batch.md)
//   export PROBLEM PLAN -o OUT.glb  the plan as an animated glTF 2.0 binary (export.cpp, docs/export.md)
//   render PROBLEM [PLAN] --step K -o SNAP.svg  an isometric picture of the body at a step (render.cpp)
// Exit status: 0 ok, 1 no plan or invalid plan, 2 bad input, 3 internal error (a bug).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>
#include <string>

#include "batch.hpp"
#include "exit_status.hpp"
#include "export.hpp"
#include "render.hpp"
#include "cellsat/io.hpp"
#include "cellsat/planner.hpp"
#include "cellsat/verify.hpp"

namespace {

using namespace cellsat;
using namespace cellsat_plan;  // exit statuses, bad_input

std::string cells_by_type(const Configuration& c) {
  std::map<std::string, int> count;
  for (const Cell& cell : c.cells()) ++count[c.catalog().type(cell.type).name];
  std::string out;
  for (const auto& [name, n] : count) out += (out.empty() ? "" : ", ") + name + " " + std::to_string(n);
  return out;
}

void summarise(std::ostream& out, const char* label, const Configuration& c) {
  const Vec3i lo = c.lower(), hi = c.upper();
  const Vec3i size = hi - lo + Vec3i{1, 1, 1};
  out << label << c.size() << " cells (" << cells_by_type(c) << ")\n";
  out << "    bounding box " << to_string(lo) << " .. " << to_string(hi) << " (" << size.x << " x "
      << size.y << " x " << size.z << ")\n";
  out << "    surface cells " << c.surface_cells().size() << ", articulation points "
      << c.articulation_points().size() << "\n";
  if (c.arm) out << "    arm docked at " << to_string((*c.arm)[0]) << " and " << to_string((*c.arm)[1]) << "\n";
}

std::string catalog_name(const Catalog& c) {
  return (c.origin == "default" ? std::string("default") : c.origin) + " (" + std::to_string(c.size()) +
         " types)";
}

std::string faces(std::uint8_t set) {
  std::string out;
  for (Dir d : kDirs)
    if (set & bit(d)) out += (out.empty() ? "" : " ") + std::string(to_string(d));
  return out.empty() ? "none" : out;
}

int check(const std::string& path) {
  const auto kind = io::detect_kind(path);
  if (!kind) return bad_input(kind.error);
  std::ostringstream out;
  switch (*kind) {
    case io::FileKind::catalog: {
      const auto cat = io::load_catalog(path);
      if (!cat) return bad_input(cat.error);
      out << path << ": catalog, valid, " << (*cat)->size() << " types\n";
      for (const CellType& t : (*cat)->types()) {
        out << "  " << t.name << ": " << to_string(t.cell_class) << ", functional faces " << faces(t.functional)
            << ", symmetry group of " << t.symmetry_order();
        if (!t.mesh.empty()) out << ", mesh " << t.mesh;
        out << "\n";
      }
      break;
    }
    case io::FileKind::configuration: {
      const auto c = io::load_configuration(path);
      if (!c) return bad_input(c.error);
      out << path << ": configuration, valid\n";
      out << "  catalog " << catalog_name(c->catalog()) << "\n";
      summarise(out, "  ", *c);
      break;
    }
    case io::FileKind::problem: {
      const auto p = io::load_problem(path);
      if (!p) return bad_input(p.error);
      out << path << ": problem '" << p->name << "', valid\n";
      out << "  catalog " << catalog_name(p->initial.catalog()) << "\n";
      summarise(out, "  initial:  ", p->initial);
      summarise(out, "  expected: ", p->expected);
      const LowerBound lb = lower_bound_carries(*p);
      out << "  placement: " << to_string(p->placement) << "\n";
      out << "  lower_bound_carries: " << lb.carries << " (placement rotation " << to_string(lb.placement.rotation)
          << ", translation " << to_string(lb.placement.translation) << ")\n";
      break;
    }
    case io::FileKind::plan: {
      const auto plan = io::load_plan(path);
      if (!plan) return bad_input(plan.error);
      out << path << ": plan by planner '" << plan->planner << "', " << plan->steps.size()
          << " steps (its shape is valid; check it against its problem with `cellsat_plan verify`)\n";
      break;
    }
  }
  std::cout << out.str();
  return kOk;
}

int verify_command(const std::string& problem_path, const std::string& plan_path) {
  const auto problem = io::load_problem(problem_path);
  if (!problem) return bad_input(problem.error);
  const auto plan = io::load_plan(plan_path);
  if (!plan) return bad_input(plan.error);
  const VerifyReport report = verify(*problem, *plan);
  if (!report) {
    const Violation& v = *report.violation;
    std::cerr << plan_path << ": invalid plan: ";
    if (v.step >= 0) std::cerr << "step " << v.step << ": ";
    std::cerr << to_string(v.invariant) << ": " << v.message << "\n";
    return kInvalid;
  }
  const PlanStats& s = plan->stats;
  std::cout << plan_path << ": valid plan for '" << problem->name << "': " << plan->steps.size() << " motions ("
            << s.carries << " carries, " << s.crawls << " crawls, " << s.group_carries << " group carries), "
            << s.cells_moved << " cells moved, lower bound " << s.lower_bound_carries << " carries, duration "
            << s.duration_s << " s\n";
  return kOk;
}

struct PlanArgs {
  std::string problem, out, planner = "direct";
  std::uint64_t seed = 1;
  double time_limit = 0.0;
  bool no_verify = false;
  bool progress = false;
};

std::string fixed(double v, int digits) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  o << v;
  return o.str();
}

int plan_command(const PlanArgs& a) {
  const auto problem = io::load_problem(a.problem);
  if (!problem) return bad_input(problem.error);
  PlanOptions o;
  o.planner = a.planner;
  o.seed = a.seed;
  o.time_limit_s = a.time_limit;
  if (a.progress)
    o.progress = [](const TaskProgress& t) {
      std::cerr << "[" << t.index + 1 << "/" << t.total << "] " << t.task << ": "
                << (t.ok ? std::to_string(t.steps) + " motions" + (t.parks ? ", " + std::to_string(t.parks) + " parks" : "")
                         : "no route: " + t.reason)
                << ", " << t.evaluations << " evaluations, " << fixed(t.ms, 0) << " ms\n";
    };
  const PlanResult r = plan(*problem, o);
  if (r.status == PlanStatus::unknown_planner || r.status == PlanStatus::invalid_problem) {
    std::cerr << a.problem << ": " << r.message << "\n";
    return kBadInput;
  }
  if (r.status == PlanStatus::internal) {
    std::cerr << "cellsat_plan: internal error (please report): " << r.message << "\n";
    return kInternalError;
  }
  if (!r) {
    std::cerr << a.problem << ": no plan (" << to_string(r.status) << "): " << r.message << "\n";
    return kInvalid;
  }
  const Plan& plan = *r.plan;
  // A plan is written only once the verifier, replaying it from scratch, accepts it.
  if (!a.no_verify) {
    const VerifyReport report = verify(*problem, plan);
    if (!report) {
      const Violation& v = *report.violation;
      std::cerr << "cellsat_plan: internal error (please report): the planned plan fails verification at step "
                << v.step << ": " << to_string(v.invariant) << ": " << v.message << "\n";
      return kInternalError;
    }
  }
  if (auto d = io::write_plan(a.out, plan)) return bad_input(*d);
  const PlanStats& s = plan.stats;
  std::cout << a.out << ": plan for '" << problem->name << "' by planner '" << plan.planner << "' (seed " << plan.seed
            << ")" << (a.no_verify ? "" : ", verified") << "\n"
            << "  " << s.motions << " motions: " << s.carries << " carries, " << s.group_carries << " group carries, "
            << s.crawls << " crawls; " << s.cells_moved << " cells moved (lower bound " << s.lower_bound_carries
            << " carries)\n"
            << "  duration " << fixed(s.duration_s, 1) << " s, min clearance " << fixed(s.min_clearance, 3)
            << ", planning " << fixed(s.time_ms.total, 0) << " ms (task " << fixed(s.time_ms.task, 0) << ", path "
            << fixed(s.time_ms.path, 0) << ")\n";
  if (!r.fallback.empty()) std::cout << "  fallback: " << r.fallback << "\n";
  return kOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cellsat_plan: plans and checks the self-reconfiguration of cellular satellites"};
  app.require_subcommand(1);
  std::string file, problem_path, plan_path;
  CLI::App* check_cmd = app.add_subcommand("check", "Validate a catalog, configuration, problem or plan file and summarise it");
  check_cmd->add_option("FILE", file, "The file to check")->required();
  PlanArgs plan_args;
  CLI::App* plan_cmd = app.add_subcommand("plan", "Plan a problem; the plan is verified, then written atomically");
  plan_cmd->add_option("PROBLEM", plan_args.problem, "The problem file")->required();
  plan_cmd->add_option("-o,--output", plan_args.out, "The plan file to write (JSON)")->required();
  plan_cmd->add_option("--planner", plan_args.planner, "The planner: direct or paper")->capture_default_str();
  plan_cmd->add_option("--seed", plan_args.seed, "Seed of the random choices")->capture_default_str();
  plan_cmd->add_option("--time-limit", plan_args.time_limit, "Seconds of planning at most (0: no limit)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  plan_cmd->add_flag("--no-verify", plan_args.no_verify, "Write the plan without verifying it first");
  plan_cmd->add_flag("--progress", plan_args.progress, "Report each task on stderr as it is planned");
  CLI::App* verify_cmd = app.add_subcommand("verify", "Replay a plan and check every invariant (exit 1 if invalid)");
  verify_cmd->add_option("PROBLEM", problem_path, "The problem file")->required();
  verify_cmd->add_option("PLAN", plan_path, "The plan file (JSON)")->required();
  cellsat_plan::BatchArgs batch_args;
  CLI::App* batch_cmd = cellsat_plan::add_batch_command(app, batch_args);
  cellsat_plan::ExportArgs export_args;
  CLI::App* export_cmd = cellsat_plan::add_export_command(app, export_args);
  cellsat_plan::RenderArgs render_args;
  CLI::App* render_cmd = cellsat_plan::add_render_command(app, render_args);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kOk : kBadInput;
  }
  try {
    if (*plan_cmd) return plan_command(plan_args);
    if (*check_cmd) return check(file);
    if (*verify_cmd) return verify_command(problem_path, plan_path);
    if (*batch_cmd) return cellsat_plan::batch_command(batch_args);
    if (*export_cmd) return cellsat_plan::export_command(export_args);
    if (*render_cmd) return cellsat_plan::render_command(render_args);
  } catch (const std::exception& e) {
    // The library does not throw; this is the last guard against a crash.
    std::cerr << "cellsat_plan: internal error (please report): " << e.what() << "\n";
    return kInternalError;
  }
  return kBadInput;
}
