// A program outside the cellsat tree, built against an installed cellsat (find_package)
// or against its source tree (add_subdirectory). It uses a little of each library and
// exits 0 only when they behave, so a packaging mistake (a missing header, an
// unexported or unfound dependency, a library not installed) fails to build or to run.
#include <cellsat/catalog.hpp>
#include <cellsat/configuration.hpp>
#include <cellsat/io.hpp>
#include <cellsat/plan.hpp>
#include <cellsat/problem.hpp>

#include <cstdio>
#include <string>

namespace {

int failures = 0;

void expect(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "package consumer: FAILED: %s\n", what);
    ++failures;
  }
}

cellsat::Cell cell(const char* id, const char* type, cellsat::Vec3i at,
                   cellsat::Rotation orientation = {}) {
  const auto t = cellsat::Catalog::default_catalog().find(type);
  return cellsat::Cell{id, t ? *t : cellsat::TypeIndex{0}, at, orientation};
}

}  // namespace

int main() {
  using namespace cellsat;

  // The core: a controller with a thruster beside it, nozzle (+z local) turned to +x.
  const Catalog& catalog = Catalog::default_catalog();
  expect(catalog.find("controller").has_value() && catalog.find("thruster").has_value(),
         "the default catalog has controller and thruster");

  Configuration body;
  expect(!body.add(cell("c01", "controller", {0, 0, 0})), "add c01");
  expect(!body.add(cell("t01", "thruster", {1, 0, 0}, Rotation::from_z(Dir::px))), "add t01");
  expect(body.is_connected(), "controller and thruster are connected");
  expect(!body.validate(/*initial=*/false), "the two-cell body is valid");

  Configuration split = body;
  expect(!split.add(cell("c02", "controller", {5, 0, 0})), "add c02");
  expect(!split.is_connected(), "a cell four positions away is not connected");

  // A tiny problem: two controllers side by side, wanted one above the other.
  Problem problem;
  problem.name = "package";
  (void)problem.initial.add(cell("a", "controller", {0, 0, 0}));
  (void)problem.initial.add(cell("b", "controller", {1, 0, 0}));
  (void)problem.expected.add(cell("", "controller", {0, 0, 0}));
  (void)problem.expected.add(cell("", "controller", {0, 1, 0}));
  expect(!validate(problem), "the problem is well posed");
  problem.placement = PlacementMode::fixed;
  expect(lower_bound_carries(problem).carries == 1, "fixed placement: one carry at least");
  problem.placement = PlacementMode::free;
  expect(lower_bound_carries(problem).carries == 0, "free placement: a rotation fills both");

  // The io library: diagnostics, a configuration read from YAML (yaml-cpp at link time),
  // a plan written as JSON (nlohmann_json).
  const io::Diagnostic d{"problem.yaml", 3, 7, "bad face"};
  expect(d.to_string() == "problem.yaml:3:7: bad face", "Diagnostic::to_string");

  const auto parsed = io::parse_configuration(
      "format: cellsat-config\nversion: 1\ncells:\n"
      "  - {id: c01, type: controller, at: [0, 0, 0]}\n"
      "  - {id: c02, type: power, at: [0, 0, 1]}\n",
      "inline.yaml", ".");
  if (!parsed) std::fprintf(stderr, "package consumer: %s\n", parsed.error.to_string().c_str());
  expect(parsed && parsed->size() == 2 && parsed->is_connected(), "parse a two-cell configuration");

  Plan plan;
  plan.planner = "package-test";
  plan.seed = 7;
  plan.arm = {Site{"c01", Dir::pz}, Site{"t01", Dir::py}};
  plan.stats.cells = body.size();
  const std::string json = io::plan_to_json(plan);
  expect(json.find("\"cellsat-plan\"") != std::string::npos, "plan JSON names its format");
  expect(json.find("\"package-test\"") != std::string::npos, "plan JSON names its planner");

  if (failures != 0) return 1;
  std::printf("package consumer: ok (%zu cells, plan JSON %zu bytes)\n", body.size(), json.size());
  return 0;
}
