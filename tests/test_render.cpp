// The isometric SVG snapshots (cellsat::render_svg, cellsat_plan render). A picture is
// right when it draws what a viewer from (+1, +1, +1) sees: of a lattice body exactly the
// +x, +y, +z faces that no cell covers, back to front, a mark on each visible functional
// face and its mesh in front of it, the arm's four links when there is a posture, and the
// payload outlined. The
// command writes a picture at any step of a plan, or nothing and exit 2 for a step the
// plan does not have, exit 1 for a plan that cannot be followed.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <regex>
#include <set>
#include <sstream>

#include "cellsat/io.hpp"
#include "cellsat/planner.hpp"
#include "cellsat/render.hpp"
#include "cellsat/replay.hpp"
#include "support/args.hpp"
#include "support/plan_builder.hpp"
#include "support/random_problems.hpp"
#include "support/run.hpp"

namespace fs = std::filesystem;
using namespace cellsat;
using plan_builder::make_body;
using plan_builder::make_cell;

namespace {

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// Polygons inside the groups of one class ("cell", "arm").
std::size_t polygons_of(const std::string& svg, const std::string& cls) {
  std::size_t n = 0;
  std::istringstream lines(svg);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("<g class=\"" + cls, 0) == 0) n += count_of(line, "<polygon");
  return n;
}

// The data-id of every cell group, in drawing order.
std::vector<std::string> drawn_cells(const std::string& svg) {
  std::vector<std::string> ids;
  const std::regex id("<g class=\"cell[^\"]*\" data-id=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), id); it != std::sregex_iterator(); ++it)
    ids.push_back((*it)[1]);
  return ids;
}

// A document a viewer opens: one svg element, balanced groups, finite numbers.
void expect_well_formed(const std::string& svg) {
  EXPECT_EQ(svg.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
  EXPECT_EQ(count_of(svg, "<svg"), 1u);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  EXPECT_EQ(count_of(svg, "<g"), count_of(svg, "</g>"));
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

Scene at_rest(const Configuration& body) { return resting_scene(body, ArmModel{}); }

// An n × n × n block of controllers.
Configuration block(int n) {
  std::vector<Cell> cells;
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int z = 0; z < n; ++z)
        cells.push_back(make_cell("c" + std::to_string(cells.size()), "controller", {x, y, z}));
  return make_body(cells);
}

}  // namespace

// One cube: its three faces towards the viewer, nothing else; no arm without arm sites.
TEST(Render, OneCellShowsThreeFaces) {
  const Configuration body = make_body({make_cell("c0", "controller", {0, 0, 0})});
  const std::string svg = render_svg(body, at_rest(body), ArmModel{});
  expect_well_formed(svg);
  EXPECT_EQ(polygons_of(svg, "cell"), 3u);
  EXPECT_EQ(polygons_of(svg, "arm"), 0u);
  EXPECT_NE(svg.find("data-type=\"controller\""), std::string::npos);
}

// Faces between cells are hidden: a 3 × 3 × 3 block shows 9 faces on each of its three
// visible sides, and only its 19 cells with a visible face are drawn.
TEST(Render, BlockShowsOnlyItsOuterFaces) {
  const Configuration body = block(3);
  const std::string svg = render_svg(body, at_rest(body), ArmModel{});
  expect_well_formed(svg);
  EXPECT_EQ(polygons_of(svg, "cell"), 27u);
  EXPECT_EQ(drawn_cells(svg).size(), 27u - 8u);
}

// Back to front: cells are drawn in order of x + y + z, the depth towards the viewer, so
// nearer cells paint over farther ones (exact for cells on the lattice).
TEST(Render, CellsAreDrawnBackToFront) {
  const Configuration body = block(3);
  const std::vector<std::string> ids = drawn_cells(render_svg(body, at_rest(body), ArmModel{}));
  ASSERT_FALSE(ids.empty());
  std::int64_t last = -1;
  for (const std::string& id : ids) {
    const Cell& c = body.cell(body.find(id));
    EXPECT_GE(c.at.x + c.at.y + c.at.z, last) << id;
    last = c.at.x + c.at.y + c.at.z;
  }
}

// From any of the eight corners a block shows 9 faces on each of the three sides facing
// that corner, drawn in order of depth along the view direction.
TEST(Render, EveryCornerViewShowsThreeSidesBackToFront) {
  const Configuration body = block(3);
  for (int corner = 0; corner < 8; ++corner) {
    SvgOptions o;
    o.view = {corner & 1 ? -1 : 1, corner & 2 ? -1 : 1, corner & 4 ? -1 : 1};
    const std::string svg = render_svg(body, at_rest(body), ArmModel{}, o);
    expect_well_formed(svg);
    EXPECT_EQ(polygons_of(svg, "cell"), 27u) << corner;
    std::int64_t last = std::numeric_limits<std::int64_t>::min();
    for (const std::string& id : drawn_cells(svg)) {
      const Cell& c = body.cell(body.find(id));
      const std::int64_t depth = o.view[0] * c.at.x + o.view[1] * c.at.y + o.view[2] * c.at.z;
      EXPECT_GE(depth, last) << corner << " " << id;
      last = depth;
    }
  }
}

// The face law on seeded random bodies (--cases, --seed): the cell polygons are exactly
// one per cell face pointing +x, +y or +z onto an empty position, plus one mark for each
// of those that is functional; from the opposite corner, the same with -x, -y, -z.
TEST(Render, RandomBodiesShowExactlyTheirUncoveredFaces) {
  const int cases = test_args::cases(20);
  std::mt19937_64 rng(test_args::seed(0x5a9e11ull));
  int checked = 0;
  for (int c = 0; c < cases; ++c) {
    const auto p = random_problems::random_problem(rng, 4 + static_cast<std::size_t>(c % 24), c % 3 == 0);
    if (!p) continue;
    const Configuration& body = p->initial;
    for (int sign : {1, -1}) {
      std::size_t expected = 0;
      for (CellIndex i = 0; i < body.size(); ++i)
        for (Dir local : kDirs) {
          const Dir world = body.cell(i).orientation.apply(local);
          if (sign_of(world) != sign || body.occupied(step(body.cell(i).at, world))) continue;
          expected += body.type_of(i).has_interface(local) ? 1 : 2;
        }
      SvgOptions o;
      o.view = {sign, sign, sign};
      EXPECT_EQ(polygons_of(render_svg(body, at_rest(body), ArmModel{}, o), "cell"), expected)
          << "case " << c << " view " << sign;
    }
    ++checked;
  }
  EXPECT_GT(checked, cases / 2);
}

// A functional face towards the viewer carries a mark (one more polygon); turned away
// from the viewer, it is not drawn at all.
TEST(Render, VisibleFunctionalFacesAreMarked) {
  const Configuration up = make_body({make_cell("t0", "thruster", {0, 0, 0})});
  EXPECT_EQ(polygons_of(render_svg(up, at_rest(up), ArmModel{}), "cell"), 4u);
  const Configuration down = make_body({make_cell("t0", "thruster", {0, 0, 0}, Rotation::from_z(Dir::nz))});
  EXPECT_EQ(polygons_of(render_svg(down, at_rest(down), ArmModel{}), "cell"), 3u);
}

// A type's functional mesh is drawn in front of its face, after the cell (it stands in
// the nearer position), and only when asked for.
TEST(Render, FunctionalMeshesStandInFrontOfTheirFaces) {
  const Configuration up = make_body({make_cell("t0", "thruster", {0, 0, 0})});
  ASSERT_TRUE(up.catalog().type(up.cell(0).type).mesh_geometry);
  SvgOptions o;
  const std::string svg = render_svg(up, at_rest(up), ArmModel{}, o);
  expect_well_formed(svg);
  EXPECT_GT(polygons_of(svg, "mesh"), 0u);
  EXPECT_LT(svg.find("<g class=\"cell\""), svg.find("<g class=\"mesh\""));
  o.meshes = false;
  EXPECT_EQ(polygons_of(render_svg(up, at_rest(up), ArmModel{}, o), "mesh"), 0u);
  // A controller has no mesh.
  const Configuration plain = make_body({make_cell("c0", "controller", {0, 0, 0})});
  EXPECT_EQ(polygons_of(render_svg(plain, at_rest(plain), ArmModel{}), "mesh"), 0u);
}

// One colour per type, distinct across the default catalog, "#rrggbb" for any name.
TEST(Render, TypeColours) {
  std::set<std::string> colours;
  for (const CellType& t : Configuration::default_catalog_ptr()->types()) colours.insert(type_colour(t.name));
  EXPECT_EQ(colours.size(), Configuration::default_catalog_ptr()->size());
  for (const char* name : {"", "x", "a_type_of_our_own"})
    EXPECT_TRUE(std::regex_match(type_colour(name), std::regex("#[0-9a-f]{6}"))) << name;
  EXPECT_EQ(type_colour("a_type_of_our_own"), type_colour("a_type_of_our_own"));
}

// A body at rest with arm sites: the arm is posed docked at both (both ends where the
// sites are) and its four links are drawn; the legend counts the types.
TEST(Render, RestingArmDocksAtBothSites) {
  const auto p = io::load_problem(std::string(CELLSAT_SOURCE_DIR) + "/data/examples/plate4/problem.yaml");
  ASSERT_TRUE(p) << p.error.message;
  const Configuration& body = p->initial;
  ASSERT_TRUE(body.arm);
  const Scene s = at_rest(body);
  ASSERT_TRUE(s.base);
  const Site& base = (*body.arm)[0];
  const Site& other = (*body.arm)[1];
  EXPECT_LT((s.base->translation() - site_frame(body.cell(body.find(base.cell)).at, base.face).translation()).norm(),
            1e-9);
  EXPECT_TRUE(docks_at(*s.base * s.arm.end, body.cell(body.find(other.cell)).at, other.face, 1e-6));
  SvgOptions o;
  o.title = "plate4 <before> & after";
  const std::string svg = render_svg(body, s, ArmModel{}, o);
  expect_well_formed(svg);
  std::set<std::string> links;
  const std::regex link("data-link=\"([0-9])\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), link); it != std::sregex_iterator(); ++it)
    links.insert((*it)[1]);
  EXPECT_EQ(links, (std::set<std::string>{"0", "1", "2", "3"}));
  EXPECT_NE(svg.find("plate4 &lt;before&gt; &amp; after"), std::string::npos);
  EXPECT_EQ(svg.find("<before>"), std::string::npos);
  EXPECT_NE(svg.find("class=\"legend\""), std::string::npos);
  o.legend = false;
  EXPECT_EQ(render_svg(body, s, ArmModel{}, o).find("class=\"legend\""), std::string::npos);
}

// Over a planned plate4 plan: before each step exactly its payload is outlined, in the
// middle of a carry the payload is off the lattice and still drawn whole (six faces at
// most, three at least), and the same scene gives the same text.
TEST(Render, PlanStepsOutlineTheirPayload) {
  const auto p = io::load_problem(std::string(CELLSAT_SOURCE_DIR) + "/data/examples/plate4/problem.yaml");
  ASSERT_TRUE(p);
  const PlanResult res = plan(*p);
  ASSERT_TRUE(res) << res.message;
  const auto r = PlanReplay::make(p->initial, *res.plan, ArmModel{});
  ASSERT_TRUE(r);
  for (std::size_t k = 0; k <= r->steps(); ++k) {
    const Scene s = r->before_step(k);
    const std::string svg = render_svg(r->body_before(k), s, ArmModel{});
    expect_well_formed(svg);
    const std::size_t moved = k < r->steps() ? res.plan->steps[k].moved.size() : 0;
    EXPECT_EQ(count_of(svg, "class=\"cell carried\""), moved) << "step " << k;
    EXPECT_EQ(count_of(svg, "stroke=\"#ff1493\""), moved) << "step " << k;
    EXPECT_GT(polygons_of(svg, "arm"), 0u) << "step " << k;
    EXPECT_EQ(svg, render_svg(r->body_before(k), s, ArmModel{})) << "step " << k;
  }
  for (std::size_t k = 0; k < r->steps(); ++k) {
    if (res.plan->steps[k].moved.empty()) continue;
    const Scene s = r->at(r->start_of(k) + 0.5 * res.plan->steps[k].joints.duration());
    const std::string svg = render_svg(r->body_before(k), s, ArmModel{});
    std::istringstream lines(svg);
    for (std::string line; std::getline(lines, line);)
      if (line.rfind("<g class=\"cell carried\"", 0) == 0) {
        EXPECT_GE(count_of(line, "<polygon"), 3u) << line;
        EXPECT_LE(count_of(line, "<polygon"), 12u) << line;  // six faces and their marks at most
      }
    EXPECT_EQ(count_of(svg, "class=\"cell carried\""), res.plan->steps[k].moved.size());
    break;
  }
}

// ---- the command --------------------------------------------------------------------

namespace {

using test_run::Outcome;
using test_run::slurp;

class RenderCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cellsat_render_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  Outcome run(const std::string& args) { return test_run::run_tool("cellsat_plan", args, dir_); }
  fs::path dir_;
};

const std::string kPlate4 = std::string(CELLSAT_SOURCE_DIR) + "/data/examples/plate4/problem.yaml";

}  // namespace

// Before the first step, after the last ('end' and the step count alike), at a moment, the
// expected shape, and the initial body without a plan: each a picture, exit 0.
TEST_F(RenderCli, WritesPicturesOfAPlan) {
  const std::string plan = (dir_ / "plan.json").string();
  ASSERT_EQ(run("plan " + kPlate4 + " -o " + plan).status, 0);
  const auto loaded = io::load_plan(plan);
  ASSERT_TRUE(loaded);
  const std::string n = std::to_string(loaded->steps.size());
  const std::string svg = (dir_ / "snap.svg").string();
  for (const std::string& what :
       std::vector<std::string>{"--step 0", "--step end", "--step " + n, "--time 1.5", "--expected"}) {
    fs::remove(svg);
    const Outcome r = run("render " + kPlate4 + " " + plan + " " + what + " -o " + svg);
    ASSERT_EQ(r.status, 0) << what << ": " << r.err;
    EXPECT_NE(r.out.find(svg + ": plate4"), std::string::npos) << r.out;
    expect_well_formed(slurp(svg));
  }
  EXPECT_EQ(run("render " + kPlate4 + " " + plan + " --step end -o " + svg).status, 0);
  const std::string end = slurp(svg);
  EXPECT_EQ(run("render " + kPlate4 + " " + plan + " --step " + n + " -o " + svg).status, 0);
  EXPECT_EQ(slurp(svg), end);
  EXPECT_NE(end.find("after the last step"), std::string::npos);
  const Outcome r = run("render " + kPlate4 + " -o " + svg + " --title 'plate4, before'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(slurp(svg).find("plate4, before"), std::string::npos);
  const Outcome v =
      run("render " + kPlate4 + " " + plan + " --view=-x+y-z --scale 10 --no-legend --no-meshes -o " + svg);
  ASSERT_EQ(v.status, 0) << v.err;
  EXPECT_EQ(slurp(svg).find("class=\"legend\""), std::string::npos);
}

// A step the plan does not have, a step without a plan, a bad file, an unwritable
// output: exit 2 and no picture. A plan that names a cell the body lacks: exit 1.
TEST_F(RenderCli, RefusesWhatItCannotDraw) {
  const std::string plan = (dir_ / "plan.json").string();
  ASSERT_EQ(run("plan " + kPlate4 + " -o " + plan).status, 0);
  const auto loaded = io::load_plan(plan);
  ASSERT_TRUE(loaded);
  const std::string svg = (dir_ / "snap.svg").string();
  const std::string past = std::to_string(loaded->steps.size() + 1);
  for (const std::string& args :
       {kPlate4 + " " + plan + " --step " + past, kPlate4 + " " + plan + " --step -1",
        kPlate4 + " " + plan + " --step x", kPlate4 + " --step 1", kPlate4 + " --time 1",
        kPlate4 + " " + plan + " --step 0 --expected", kPlate4 + " " + plan + " --view x+y+z",
        (dir_ / "missing.yaml").string() + " " + plan, kPlate4 + " " + (dir_ / "missing.json").string()}) {
    const Outcome r = run("render " + args + " -o " + svg);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
    EXPECT_FALSE(fs::exists(svg)) << args;
  }
  const Outcome r = run("render " + kPlate4 + " " + plan + " -o " + (dir_ / "no" / "such" / "dir.svg").string());
  EXPECT_EQ(r.status, 2);
  Plan bad = *loaded;
  bad.steps[0].base.cell = "nobody";
  const std::string bad_path = (dir_ / "bad.json").string();
  ASSERT_FALSE(io::write_plan(bad_path, bad));
  const Outcome b = run("render " + kPlate4 + " " + bad_path + " -o " + svg);
  EXPECT_EQ(b.status, 1) << b.err;
  EXPECT_NE(b.err.find("nobody"), std::string::npos) << b.err;
  EXPECT_FALSE(fs::exists(svg));
}
