// cellsat_plan export (docs/export.md): the .glb of a plan, re-imported with assimp, holds
// what the contract promises: a node per cell ("cell <id>") at its initial lattice pose
// (one at exactly (1, 1, 1) too: assimp #5496), the arm's links "arm link 1".."4", one
// animation "plan" as long as the plan, in which carried cells land where the plan puts
// them and link 1 starts every step at the base site's centre; static cells have no
// channel. Checked on planned, verified plans of plate4 and of seeded random problems,
// and through the real executable (exit status, no partial file).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <set>

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/scene.h>

#include "cellsat/export.hpp"
#include "cellsat/io.hpp"
#include "cellsat/planner.hpp"
#include "cellsat/replay.hpp"
#include "cellsat/verify.hpp"
#include "support/args.hpp"
#include "support/plan_builder.hpp"
#include "support/random_problems.hpp"
#include "support/run.hpp"

namespace fs = std::filesystem;
using namespace cellsat;

namespace {

std::string example(const char* name) {
  return std::string(CELLSAT_SOURCE_DIR) + "/data/examples/" + name + "/problem.yaml";
}

Problem load(const char* name) {
  auto p = io::load_problem(example(name));
  if (!p) throw std::runtime_error(p.error.to_string());
  return *p;
}

Plan plan_of(const Problem& p) {
  const PlanResult r = plan(p);
  if (!r) throw std::runtime_error("no plan: " + r.message);
  return *r.plan;
}

// plate4 and its plan, planned once for every test here (planning is deterministic).
const Problem& plate4() {
  static const Problem p = load("plate4");
  return p;
}
const Plan& plate4_plan() {
  static const Plan plan = plan_of(plate4());
  return plan;
}

Eigen::Vector3d v(const aiVector3D& a) { return {a.x, a.y, a.z}; }

// A node's position at `seconds` by its channel's position keys (linear, clamped).
Eigen::Vector3d position_at(const aiNodeAnim& ch, double ticks_per_second, double seconds) {
  const double t = seconds * ticks_per_second;
  const aiVectorKey* k = ch.mPositionKeys;
  const unsigned n = ch.mNumPositionKeys;
  if (t <= k[0].mTime) return v(k[0].mValue);
  for (unsigned i = 1; i < n; ++i)
    if (t <= k[i].mTime) {
      const double u = (t - k[i - 1].mTime) / (k[i].mTime - k[i - 1].mTime);
      return (1 - u) * v(k[i - 1].mValue) + u * v(k[i].mValue);
    }
  return v(k[n - 1].mValue);
}

// A node's rotation at `seconds`: the last rotation key at or before it (enough where the
// cell rests between two equal keys).
Eigen::Matrix3d rotation_at(const aiNodeAnim& ch, double ticks_per_second, double seconds) {
  const double t = seconds * ticks_per_second;
  unsigned i = 0;
  while (i + 1 < ch.mNumRotationKeys && ch.mRotationKeys[i + 1].mTime <= t) ++i;
  const aiQuaternion& q = ch.mRotationKeys[i].mValue;
  return Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
}

const aiNode* child(const aiScene& s, const std::string& name) {
  for (unsigned i = 0; i < s.mRootNode->mNumChildren; ++i)
    if (s.mRootNode->mChildren[i]->mName.C_Str() == name) return s.mRootNode->mChildren[i];
  return nullptr;
}

const aiNodeAnim* channel(const aiAnimation& a, const std::string& name) {
  for (unsigned i = 0; i < a.mNumChannels; ++i)
    if (a.mChannels[i]->mNodeName.C_Str() == name) return a.mChannels[i];
  return nullptr;
}

Eigen::Vector3d site_centre(const Configuration& body, const Site& s) {
  return body.cell(body.find(s.cell)).at.cast() + 0.5 * unit(s.face).cast();
}

// Exports `plan` to a file, re-imports it, and checks the whole contract against the replay.
void check_export(const Problem& p, const Plan& plan, const std::string& what) {
  const fs::path file = fs::temp_directory_path() / ("cellsat_export_" + std::to_string(::getpid()) + ".glb");
  const io::GlbExport e = io::export_glb(file.string(), p, plan, ArmModel{});
  ASSERT_TRUE(e) << what << ": " << e.error.message;
  const auto replay = PlanReplay::make(p.initial, plan, ArmModel{});
  ASSERT_TRUE(replay);

  Assimp::Importer importer;
  const aiScene* s = importer.ReadFile(file.string(), 0);
  fs::remove(file);
  ASSERT_TRUE(s && s->mRootNode) << what << ": " << importer.GetErrorString();
  const Configuration& initial = p.initial;

  // Nodes: the root, every cell, the four links; names unique.
  EXPECT_STREQ(s->mRootNode->mName.C_Str(), io::kExportRootName) << what;
  ASSERT_EQ(s->mRootNode->mNumChildren, initial.size() + 4) << what;
  EXPECT_EQ(e.nodes, initial.size() + 5) << what;
  std::set<std::string> names;
  for (unsigned i = 0; i < s->mRootNode->mNumChildren; ++i) names.insert(s->mRootNode->mChildren[i]->mName.C_Str());
  EXPECT_EQ(names.size(), initial.size() + 4) << what << ": node names are unique";
  for (int k = 1; k <= 4; ++k) EXPECT_TRUE(names.count(io::arm_link_node_name(k))) << what << " link " << k;

  // One animation, as long as the plan; channels: the links and every cell moved at least once.
  ASSERT_EQ(s->mNumAnimations, 1u) << what;
  const aiAnimation& a = *s->mAnimations[0];
  EXPECT_STREQ(a.mName.C_Str(), io::kExportAnimationName) << what;
  ASSERT_GT(a.mTicksPerSecond, 0) << what;
  EXPECT_NEAR(a.mDuration / a.mTicksPerSecond, plan.stats.duration_s, 1e-3 + 1e-6 * plan.stats.duration_s) << what;
  EXPECT_NEAR(e.duration_s, replay->duration(), 1e-9) << what;
  std::set<std::string> moved;
  for (const Step& st : plan.steps)
    for (const MovedCell& m : st.moved) moved.insert(m.cell);
  EXPECT_EQ(a.mNumChannels, 4 + moved.size()) << what;
  EXPECT_EQ(e.channels, 4 + moved.size()) << what;
  const double tps = a.mTicksPerSecond;

  // Every cell node rests at its initial lattice pose (the file's static scene); cells
  // that never move have no channel.
  for (const Cell& c : initial.cells()) {
    const aiNode* n = child(*s, io::cell_node_name(c.id));
    ASSERT_TRUE(n) << what << ": cell " << c.id;
    aiVector3D scale, pos;
    aiQuaternion rot;
    n->mTransformation.Decompose(scale, rot, pos);
    EXPECT_LT((v(pos) - c.at.cast()).norm(), 1e-5) << what << ": cell " << c.id << " rests at " << to_string(c.at);
    const Eigen::Matrix3d r = Eigen::Quaterniond(rot.w, rot.x, rot.y, rot.z).toRotationMatrix();
    EXPECT_LT((r - c.orientation.matrix()).cwiseAbs().maxCoeff(), 1e-5) << what << ": cell " << c.id;
    EXPECT_EQ(channel(a, n->mName.C_Str()) != nullptr, moved.count(c.id) == 1) << what << ": cell " << c.id;
    // Its type's mesh: the cube's 12 triangles and the functional mesh's.
    ASSERT_EQ(n->mNumMeshes, 1u) << what;
    const CellType& type = initial.catalog().type(c.type);
    EXPECT_EQ(s->mMeshes[n->mMeshes[0]]->mNumFaces,
              12 + (type.mesh_geometry ? type.mesh_geometry->triangles.size() : 0))
        << what << ": " << type.name;
  }
  // One material per type in the body, and the arm's (assimp's importer adds a default one).
  std::set<std::string> expected_materials = {"material arm"}, materials;
  for (const Cell& c : initial.cells()) expected_materials.insert("material " + initial.catalog().type(c.type).name);
  for (unsigned i = 0; i < s->mNumMaterials; ++i) {
    aiString name;
    if (s->mMaterials[i]->Get(AI_MATKEY_NAME, name) == AI_SUCCESS && std::string(name.C_Str()).rfind("material ", 0) == 0)
      materials.insert(name.C_Str());
  }
  EXPECT_EQ(materials, expected_materials) << what;

  for (std::size_t k = 0; k < plan.steps.size(); ++k) {
    const Step& st = plan.steps[k];
    const std::string at_step = what + " step " + std::to_string(k);
    // Link 1 starts every step at the base site's centre.
    const aiNodeAnim* link1 = channel(a, io::arm_link_node_name(1));
    ASSERT_TRUE(link1) << at_step;
    EXPECT_LT((position_at(*link1, tps, replay->start_of(k)) - site_centre(replay->body_before(k), st.base)).norm(),
              1e-4)
        << at_step;
    // Mid-step, every link is where the plan's joint rows put it (replayed).
    const std::size_t mid = st.joints.t.size() / 2;
    if (mid > 0 && mid + 1 < st.joints.t.size()) {
      const double t = replay->start_of(k) + st.joints.t[mid];
      const Scene sc = replay->at(t);
      for (int j = 0; j < 4; ++j) {
        const aiNodeAnim* ch = channel(a, io::arm_link_node_name(j + 1));
        ASSERT_TRUE(ch) << at_step;
        EXPECT_LT((position_at(*ch, tps, t) - (*sc.base * sc.arm.link_frames[j]).translation()).norm(), 1e-3)
            << at_step << ": link " << j + 1 << " at row " << mid;
      }
    }
    // Just before the step starts (outside the jump's window) the previous step still
    // holds: link 1 at its base; the keys do not blend across the jump.
    if (k > 0 && replay->start_of(k) - replay->start_of(k - 1) > 0.2) {
      EXPECT_LT((position_at(*link1, tps, replay->start_of(k) - 0.05) -
                 site_centre(replay->body_before(k - 1), plan.steps[k - 1].base))
                    .norm(),
                1e-4)
          << at_step << ": just before it";
    }
    // At the step's end every carried cell stands where and as the plan lands it.
    for (const MovedCell& m : st.moved) {
      const aiNodeAnim* ch = channel(a, io::cell_node_name(m.cell));
      ASSERT_TRUE(ch) << at_step << ": " << m.cell;
      EXPECT_LT((position_at(*ch, tps, replay->start_of(k + 1)) - m.at.cast()).norm(), 1e-4)
          << at_step << ": " << m.cell << " lands at " << to_string(m.at);
      EXPECT_LT((rotation_at(*ch, tps, replay->start_of(k + 1)) - m.orientation.matrix()).cwiseAbs().maxCoeff(), 1e-4)
          << at_step << ": " << m.cell << " lands as " << to_string(m.orientation);
    }
  }
  // The link rests where it is before the first step.
  if (!plan.steps.empty()) {
    const aiNode* n = child(*s, io::arm_link_node_name(1));
    ASSERT_TRUE(n);
    aiVector3D scale, pos;
    aiQuaternion rot;
    n->mTransformation.Decompose(scale, rot, pos);
    EXPECT_LT((v(pos) - site_centre(initial, plan.steps[0].base)).norm(), 1e-5) << what;
  }
}

// plate4's plan moved so that a cell no step moves sits at exactly (1, 1, 1): joint rows are
// in base-site frames, so a translated plan is the same plan for the translated body.
struct Shifted {
  Problem problem;
  Plan plan;
  std::string static_cell;
};
Shifted shifted_to_unit(const Problem& p, const Plan& plan) {
  std::set<std::string> moved;
  for (const Step& st : plan.steps)
    for (const MovedCell& m : st.moved) moved.insert(m.cell);
  Shifted out{p, plan, {}};
  for (const Cell& c : p.initial.cells())
    if (!moved.count(c.id)) {
      out.static_cell = c.id;
      break;
    }
  if (out.static_cell.empty()) throw std::runtime_error("every cell moves");
  const Vec3i offset = Vec3i{1, 1, 1} - p.initial.cell(p.initial.find(out.static_cell)).at;
  Configuration initial(p.initial.catalog_ptr());
  for (Cell c : p.initial.cells()) {
    c.at = c.at + offset;
    initial.add(c);
  }
  initial.arm = p.initial.arm;
  out.problem.initial = initial;
  for (Step& st : out.plan.steps)
    for (MovedCell& m : st.moved) m.at = m.at + offset;
  return out;
}

}  // namespace

TEST(Export, Plate4PlanReimportsWithItsNodesAndAnimation) {
  const Problem& p = plate4();
  const Plan plan = plate4_plan();
  ASSERT_TRUE(verify(p, plan));
  ASSERT_FALSE(plan.steps.empty());
  check_export(p, plan, "plate4");
}

// assimp #5496: with animations, a node translation of exactly (1, 1, 1) is written as the
// origin. The export mends it: a static cell at (1, 1, 1) rests there after re-import.
TEST(Export, StaticCellAtOneOneOneStaysThere) {
  const Problem& p = plate4();
  const Shifted sh = shifted_to_unit(p, plate4_plan());
  ASSERT_EQ(sh.problem.initial.cell(sh.problem.initial.find(sh.static_cell)).at, (Vec3i{1, 1, 1}));
  check_export(sh.problem, sh.plan, "plate4 shifted, static cell " + sh.static_cell + " at (1, 1, 1)");
}

TEST(Export, RandomPlansReimportWithTheirNodesAndAnimation) {
#ifdef CELLSAT_SANITIZED
  const int cases = test_args::cases(4);  // a plan takes many times longer there
#else
  const int cases = test_args::cases(16);
#endif
  std::mt19937_64 rng(test_args::seed(0x5ce4eull));
  int checked = 0;
  for (int c = 0; c < cases; ++c) {
    auto p = random_problems::random_problem(rng, 5 + static_cast<std::size_t>(c % 3), c % 2 == 0);
    if (!p || !random_problems::dock_arm(rng, *p)) {
      std::cerr << "case " << c << ": no problem with a docked arm\n";
      continue;
    }
    // No time limit: which cases plan must not depend on the machine's speed.
    const PlanResult res = plan(*p);
    if (!res || !verify(*p, *res.plan) || res.plan->steps.empty()) {
      std::cerr << "case " << c << ": no verified plan with steps: " << res.message << "\n";
      continue;
    }
    check_export(*p, *res.plan, "case " + std::to_string(c));
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

// The file's own format: a glTF 2 binary whose JSON names one animation and carries the
// plan's steps as extras (start and duration of each on the animation's time axis).
TEST(Export, FileIsGlbWithStepsInExtras) {
  const Problem& p = plate4();
  const Plan plan = plate4_plan();
  const io::GlbExport e = io::make_glb(p, plan, ArmModel{});
  ASSERT_TRUE(e) << e.error.message;
  ASSERT_GT(e.bytes.size(), 20u);
  EXPECT_EQ(e.bytes.substr(0, 4), "glTF");
  EXPECT_EQ(e.bytes.size() % 4, 0u);
  const auto u32 = [&](std::size_t at) {
    std::uint32_t x = 0;
    for (int i = 3; i >= 0; --i) x = (x << 8) | static_cast<unsigned char>(e.bytes[at + static_cast<std::size_t>(i)]);
    return x;
  };
  EXPECT_EQ(u32(8), e.bytes.size()) << "the header's length is the file's";
  const std::string json = e.bytes.substr(20, u32(12));
  EXPECT_NE(json.find("\"cellsat-export\""), std::string::npos);
  EXPECT_NE(json.find("\"start_s\""), std::string::npos);
  // One "name":"plan" animation, not one per channel.
  EXPECT_EQ(json.find("\"plan_0\""), std::string::npos);
  // Assimp reads the bytes as well as the file.
  Assimp::Importer importer;
  const aiScene* s = importer.ReadFileFromMemory(e.bytes.data(), e.bytes.size(), 0, "glb");
  ASSERT_TRUE(s) << importer.GetErrorString();
  EXPECT_EQ(s->mNumAnimations, 1u);
}

// A link k is a box link_width x link_width x L_k along its node's +z, from the origin.
TEST(Export, LinkMeshesAreTheArmsBoxes) {
  const Problem& p = plate4();
  const Plan plan = plate4_plan();
  const ArmModel arm;
  const io::GlbExport e = io::make_glb(p, plan, arm);
  ASSERT_TRUE(e) << e.error.message;
  Assimp::Importer importer;
  const aiScene* s = importer.ReadFileFromMemory(e.bytes.data(), e.bytes.size(), 0, "glb");
  ASSERT_TRUE(s) << importer.GetErrorString();
  for (int k = 0; k < 4; ++k) {
    const aiNode* n = child(*s, io::arm_link_node_name(k + 1));
    ASSERT_TRUE(n && n->mNumMeshes == 1);
    const aiMesh& m = *s->mMeshes[n->mMeshes[0]];
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (unsigned i = 0; i < m.mNumVertices; ++i) {
      lo = lo.cwiseMin(v(m.mVertices[i]));
      hi = hi.cwiseMax(v(m.mVertices[i]));
    }
    const double h = arm.link_width / 2, len = arm.link_lengths[static_cast<std::size_t>(k)];
    EXPECT_LT((lo - Eigen::Vector3d(-h, -h, 0)).norm(), 1e-6) << "link " << k + 1;
    EXPECT_LT((hi - Eigen::Vector3d(h, h, len)).norm(), 1e-6) << "link " << k + 1;
  }
}

// A plan with no steps: the initial body, no arm, no animation.
TEST(Export, PlanWithoutStepsIsTheInitialBody) {
  const Problem& p = plate4();
  Plan plan = plate4_plan();
  plan.steps.clear();
  const io::GlbExport e = io::make_glb(p, plan, ArmModel{});
  ASSERT_TRUE(e) << e.error.message;
  EXPECT_EQ(e.nodes, p.initial.size() + 1);
  EXPECT_EQ(e.channels, 0u);
  Assimp::Importer importer;
  const aiScene* s = importer.ReadFileFromMemory(e.bytes.data(), e.bytes.size(), 0, "glb");
  ASSERT_TRUE(s) << importer.GetErrorString();
  EXPECT_EQ(s->mRootNode->mNumChildren, p.initial.size());
  EXPECT_EQ(s->mNumAnimations, 0u);
}

// A plan that cannot be followed is refused, and no file is left behind.
TEST(Export, PlanThatDoesNotReplayWritesNothing) {
  const Problem& p = plate4();
  Plan plan = plate4_plan();
  plan.steps[0].base.cell = "nobody";
  const fs::path file = fs::temp_directory_path() / ("cellsat_export_bad_" + std::to_string(::getpid()) + ".glb");
  const io::GlbExport e = io::export_glb(file.string(), p, plan, ArmModel{});
  EXPECT_EQ(e.status, io::GlbExport::Status::plan_does_not_replay);
  EXPECT_NE(e.error.message.find("nobody"), std::string::npos) << e.error.message;
  EXPECT_FALSE(fs::exists(file));
}

// ---- the command line ------------------------------------------------------------------

namespace {

using test_run::Outcome;

class ExportCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cellsat_export_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_ / "work");
  }
  void TearDown() override { fs::remove_all(dir_); }
  Outcome run(const std::string& args) { return test_run::run_tool("cellsat_plan", args, dir_); }
  // The files in work/: the output and nothing else (no temporary left over).
  std::set<std::string> work_files() const {
    std::set<std::string> out;
    for (const auto& f : fs::directory_iterator(dir_ / "work")) out.insert(f.path().filename().string());
    return out;
  }
  fs::path dir_;
};

}  // namespace

TEST_F(ExportCli, ExportsAPlanAndReportsIt) {
  const fs::path plan_file = dir_ / "plate4.json";
  ASSERT_FALSE(io::write_plan(plan_file.string(), plate4_plan()));
  const fs::path out = dir_ / "work" / "plate4.glb";
  const Outcome r = run("export " + example("plate4") + " " + plan_file.string() + " -o " + out.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("animation 'plan'"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_EQ(work_files(), (std::set<std::string>{"plate4.glb"}));
  Assimp::Importer importer;
  EXPECT_TRUE(importer.ReadFile(out.string(), 0)) << importer.GetErrorString();
  // --arm takes the arm's parameters; a bad arm file is bad input.
  const Outcome with_arm = run("export " + example("plate4") + " " + plan_file.string() + " -o " + out.string() +
                               " --arm " + std::string(CELLSAT_SOURCE_DIR) + "/data/arm/default.yaml");
  EXPECT_EQ(with_arm.status, 0) << with_arm.err;
  std::ofstream(dir_ / "arm.yaml") << "format: cellsat-arm\nversion: 1\nlink_lengths: [1.0, 1.5]\n";
  const Outcome bad_arm = run("export " + example("plate4") + " " + plan_file.string() + " -o " +
                              (dir_ / "work" / "y.glb").string() + " --arm " + (dir_ / "arm.yaml").string());
  EXPECT_EQ(bad_arm.status, 2) << bad_arm.err;
  EXPECT_NE(bad_arm.err.find("arm.yaml:"), std::string::npos) << bad_arm.err;
  EXPECT_EQ(work_files(), (std::set<std::string>{"plate4.glb"}));
}

TEST_F(ExportCli, PlanThatDoesNotReplayExitsOneAndWritesNothing) {
  Plan plan = plate4_plan();
  plan.steps[0].base.cell = "nobody";
  const fs::path plan_file = dir_ / "bad.json";
  ASSERT_FALSE(io::write_plan(plan_file.string(), plan));
  const Outcome r = run("export " + example("plate4") + " " + plan_file.string() + " -o " +
                        (dir_ / "work" / "x.glb").string());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("nobody"), std::string::npos) << r.err;
  EXPECT_TRUE(work_files().empty());
}

TEST_F(ExportCli, BadInputExitsTwoAndWritesNothing) {
  const fs::path plan_file = dir_ / "plate4.json";
  ASSERT_FALSE(io::write_plan(plan_file.string(), plate4_plan()));
  const std::string out = (dir_ / "work" / "x.glb").string();
  // A plan file that is not a plan: FILE:LINE:COL.
  std::ofstream(dir_ / "broken.json") << "{\"format\": \"cellsat-plan\", \"version\": 1, \"steps\": 3}\n";
  Outcome r = run("export " + example("plate4") + " " + (dir_ / "broken.json").string() + " -o " + out);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find((dir_ / "broken.json").string() + ":"), std::string::npos) << r.err;
  // A missing problem, missing arguments.
  r = run("export " + (dir_ / "nope.yaml").string() + " " + plan_file.string() + " -o " + out);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(run("export " + example("plate4") + " " + plan_file.string()).status, 2);
  // An output directory that does not exist.
  r = run("export " + example("plate4") + " " + plan_file.string() + " -o " + (dir_ / "no" / "x.glb").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(work_files().empty());
  EXPECT_FALSE(fs::exists(dir_ / "no"));
}
