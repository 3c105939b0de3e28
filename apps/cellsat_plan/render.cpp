// cellsat_plan render: the body before step K of a plan (PlanReplay), or at a moment of it,
// or the problem's expected shape, drawn by cellsat::render_svg and written atomically.
// It follows the plan without verifying it, so that a broken plan can be looked at too.
#include "render.hpp"

#include <array>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>

#include "cellsat/io.hpp"
#include "cellsat/render.hpp"
#include "cellsat/replay.hpp"
#include "exit_status.hpp"

namespace cellsat_plan {

namespace {

using namespace cellsat;


int usage(const std::string& message) {
  std::cerr << "cellsat_plan render: " << message << "\n";
  return kBadInput;
}

// "K" or "end"; nullopt when it is neither.
std::optional<std::size_t> parse_step(const std::string& text, std::size_t steps) {
  if (text.empty()) return 0;
  if (text == "end") return steps;
  if (text.find_first_not_of("0123456789") != std::string::npos || text.size() > 9) return std::nullopt;
  return static_cast<std::size_t>(std::stoul(text));
}

// "+x+y+z" and the like: the signs of the view direction's axes.
std::optional<std::array<int, 3>> parse_view(const std::string& text) {
  if (text.size() != 6) return std::nullopt;
  std::array<int, 3> signs{};
  for (int i = 0; i < 3; ++i) {
    const char sign = text[2 * i], axis = text[2 * i + 1];
    if ((sign != '+' && sign != '-') || axis != "xyz"[i]) return std::nullopt;
    signs[i] = sign == '+' ? 1 : -1;
  }
  return signs;
}

std::string step_words(const Step& st) {
  std::string out(to_string(st.op));
  for (std::size_t i = 0; i < st.moved.size(); ++i) out += (i ? ", " : " ") + st.moved[i].cell;
  return out + " (base " + to_string(st.base) + ")";
}

std::string seconds(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// The expected configuration where `placement` puts it (ids kept where it has them).
Configuration placed(const Configuration& expected, const Placement& placement) {
  Configuration out(expected.catalog_ptr());
  for (Cell c : expected.cells()) {
    c.at = placement.apply(c.at);
    c.orientation = placement.rotation * c.orientation;
    out.add(std::move(c));  // a rotation and a translation keep positions distinct
  }
  return out;
}

}  // namespace

CLI::App* add_render_command(CLI::App& app, RenderArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "render", "Draw the body at a step of a plan (or the expected shape) as an isometric SVG picture");
  cmd->add_option("PROBLEM", a.problem, "The problem file")->required();
  cmd->add_option("PLAN", a.plan, "The plan file (JSON); without it, the initial body (step 0) or --expected");
  cmd->add_option("-o,--output", a.out, "The SVG file to write")->required();
  CLI::Option* step = cmd->add_option(
      "--step", a.step,
      "K: the body before step K, counted from 0; the number of steps or 'end': after the last (default 0)");
  CLI::Option* time = cmd->add_option("--time", a.time, "Seconds into the plan: the body and arm at that moment")
                          ->check(CLI::NonNegativeNumber);
  CLI::Option* expected = cmd->add_flag(
      "--expected", a.expected,
      "The expected configuration, placed as the plan places it (without a plan: as the lower bound does)");
  step->excludes(time)->excludes(expected);
  time->excludes(expected);
  cmd->add_option("--arm", a.arm, "The assembling cell's parameters (YAML; default: the paper's)");
  cmd->add_option("--title", a.title, "The title line (default: the problem and the step)");
  cmd->add_option("--scale", a.scale, "Pixels per cell side")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
  cmd->add_option("--view", a.view, "The corner the body is seen from: +x+y+z, -x+y+z, ..., +x-y-z")
      ->check(CLI::Validator(
          [](std::string& v) { return parse_view(v) ? std::string() : "expected [+-]x[+-]y[+-]z, found '" + v + "'"; },
          "VIEW"))
      ->capture_default_str();
  cmd->add_flag("--no-legend", a.no_legend, "Leave out the key of cell types");
  cmd->add_flag("--no-meshes", a.no_meshes, "Leave out the functional meshes (nozzles, dishes, panels)");
  return cmd;
}

int render_command(const RenderArgs& a) {
  const auto problem = io::load_problem(a.problem);
  if (!problem) return bad_input(problem.error);
  ArmModel arm;
  if (!a.arm.empty()) {
    const auto loaded = io::load_arm_model(a.arm);
    if (!loaded) return bad_input(loaded.error);
    arm = *loaded;
  }
  std::optional<Plan> plan;
  if (!a.plan.empty()) {
    auto loaded = io::load_plan(a.plan);
    if (!loaded) return bad_input(loaded.error);
    plan = std::move(*loaded);
  }

  SvgOptions options;
  options.scale = a.scale;
  options.legend = !a.no_legend;
  options.meshes = !a.no_meshes;
  options.view = *parse_view(a.view);  // checked when parsed
  std::string title;
  std::string svg;
  const std::string& name = problem->name;
  if (a.expected) {
    const Placement placement = plan ? plan->placement : lower_bound_carries(*problem).placement;
    const Configuration body = placed(problem->expected, placement);
    title = name + ": expected configuration (placement " + to_string(placement.rotation) + ", translation " +
            to_string(placement.translation) + ")";
    options.title = a.title.empty() ? title : a.title;
    svg = render_svg(body, resting_scene(body, arm), arm, options);
  } else if (!plan) {
    if (a.time >= 0.0) return usage("--time needs a PLAN");
    if (const auto k = parse_step(a.step, 0); !k || *k != 0)
      return usage("--step " + a.step + " needs a PLAN (without one only step 0, the initial body, can be drawn)");
    title = name + ": initial configuration";
    options.title = a.title.empty() ? title : a.title;
    svg = render_svg(problem->initial, resting_scene(problem->initial, arm), arm, options);
  } else {
    std::string why;
    const auto replay = PlanReplay::make(problem->initial, *plan, arm, &why);
    if (!replay) {
      std::cerr << a.plan << ": the plan cannot be followed from the initial configuration of " << a.problem << ": "
                << why << "\n";
      return kInvalid;
    }
    const std::size_t n = replay->steps();
    Scene scene;
    std::size_t k = 0;
    if (a.time >= 0.0) {
      scene = replay->at(a.time);
      k = scene.step;
      title = name + ": t = " + seconds(std::min(a.time, replay->duration())) + " s of " + seconds(replay->duration()) +
              " s, " +
              (k < n ? "step " + std::to_string(k) + " of " + std::to_string(n) + ": " + step_words(plan->steps[k])
                     : "after the last step");
    } else {
      const auto parsed = parse_step(a.step, n);
      if (!parsed || *parsed > n)
        return usage("--step " + a.step + ": the plan " + a.plan + " has " + std::to_string(n) + " steps: give 0.." +
                     std::to_string(n) + " or 'end'");
      k = *parsed;
      scene = replay->before_step(k);
      title =
          name + ": " +
          (k < n ? "before step " + std::to_string(k) + " of " + std::to_string(n) + ": " + step_words(plan->steps[k])
                 : "after the last step (" + std::to_string(n) + " steps)");
    }
    const Configuration& body = replay->body_before(k);
    // A plan without steps has no posture to take the arm from: it rests docked.
    if (!scene.base) scene = resting_scene(body, arm);
    options.title = a.title.empty() ? title : a.title;
    svg = render_svg(body, scene, arm, options);
  }
  if (auto d = io::write_text_atomically(a.out, svg, "the picture")) return bad_input(*d);
  std::cout << a.out << ": " << title << "\n";
  return kOk;
}

}  // namespace cellsat_plan
