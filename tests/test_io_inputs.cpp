// The YAML input readers of the io layer: catalogs, configurations, problems and
// detect_kind. Each bad input is rejected with its exact FILE:LINE:COL and a key phrase
// of the message; the positive tests check what a valid file loads into.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <initializer_list>
#include <string>
#include <string_view>

#include "cellsat/io.hpp"

namespace {

using namespace cellsat;
namespace fs = std::filesystem;

const std::string kInputs = std::string(CELLSAT_TEST_DATA) + "/inputs";
const std::string kDefaultCatalog = std::string(CELLSAT_SOURCE_DIR) + "/data/catalog/default.yaml";

// Joins lines with '\n', so that line i of the text is element i-1.
std::string lines(std::initializer_list<std::string_view> ls) {
  std::string out;
  for (std::string_view l : ls) {
    out += l;
    out += '\n';
  }
  return out;
}

struct Pos {
  int line = 0, column = 0;
};

// The 1-based position of the nth occurrence of `needle` in `text`.
Pos where(const std::string& text, std::string_view needle, int nth = 1) {
  std::size_t at = std::string::npos;
  for (int i = 0; i < nth; ++i) {
    at = text.find(needle, at == std::string::npos ? 0 : at + 1);
    if (at == std::string::npos) {
      ADD_FAILURE() << "'" << needle << "' (occurrence " << nth << ") is not in the text";
      return {};
    }
  }
  Pos p{1, 1};
  for (std::size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') {
      ++p.line;
      p.column = 1;
    } else {
      ++p.column;
    }
  }
  return p;
}

template <class T>
testing::AssertionResult Rejected(const io::Loaded<T>& r, const std::string& file, Pos p, std::string_view phrase) {
  if (r) return testing::AssertionFailure() << "accepted; wanted " << file << ":" << p.line << ":" << p.column << ": ..."
                                            << phrase;
  const io::Diagnostic& d = r.error;
  if (d.file != file || d.line != p.line || d.column != p.column || d.message.find(phrase) == std::string::npos)
    return testing::AssertionFailure() << "got      " << d.to_string() << "\nwanted   " << file << ":" << p.line << ":"
                                       << p.column << ": ..." << phrase << "...";
  return testing::AssertionSuccess() << d.to_string();
}

template <class T>
testing::AssertionResult Accepted(const io::Loaded<T>& r) {
  if (r) return testing::AssertionSuccess();
  return testing::AssertionFailure() << r.error.to_string();
}

io::Loaded<Configuration> config(const std::string& text, bool initial = false) {
  return io::parse_configuration(text, "t.yaml", kInputs, initial);
}
io::Loaded<Problem> problem(const std::string& text) { return io::parse_problem(text, "p.yaml", kInputs); }
io::Loaded<std::shared_ptr<const Catalog>> catalog(const std::string& text) {
  return io::parse_catalog(text, "c.yaml", kInputs);
}

// A valid initial configuration to vary.
const std::string kValid = lines({
    "format: cellsat-config",
    "version: 1",
    "cells:",
    "  - {id: c01, type: controller, at: [0, 0, 0]}",
    "  - {id: t01, type: thruster, at: [1, 0, 0], orientation: {z: +x}}",
    "arm: [{cell: c01, face: +z}, {cell: t01, face: +z}]",
});

// ---- Diagnostic, FileKind -------------------------------------------------------------

TEST(IoInputs, DiagnosticToString) {
  EXPECT_EQ((io::Diagnostic{"a.yaml", 3, 7, "bad"}).to_string(), "a.yaml:3:7: bad");
  EXPECT_EQ((io::Diagnostic{"a.yaml", 0, 0, "cannot read: No such file or directory"}).to_string(),
            "a.yaml: cannot read: No such file or directory");
  EXPECT_EQ(io::to_string(io::FileKind::catalog), "catalog");
  EXPECT_EQ(io::to_string(io::FileKind::configuration), "configuration");
  EXPECT_EQ(io::to_string(io::FileKind::problem), "problem");
  EXPECT_EQ(io::to_string(io::FileKind::plan), "plan");
}

// ---- positive ---------------------------------------------------------------------------

TEST(IoInputs, ValidConfiguration) {
  const auto r = config(kValid, true);
  ASSERT_TRUE(Accepted(r));
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ(r->cell(0).id, "c01");
  EXPECT_EQ(r->catalog().type(r->cell(0).type).name, "controller");
  EXPECT_EQ(r->cell(1).at, (Vec3i{1, 0, 0}));
  EXPECT_EQ(r->cell(0).orientation, Rotation());
  // {z: +x} takes x = the canonical in-face axis of +x, which is +y.
  EXPECT_EQ(r->cell(1).orientation.z(), Dir::px);
  EXPECT_EQ(r->cell(1).orientation.x(), Dir::py);
  ASSERT_TRUE(r->arm.has_value());
  EXPECT_EQ((*r->arm)[0], (Site{"c01", Dir::pz}));
  EXPECT_EQ((*r->arm)[1], (Site{"t01", Dir::pz}));
  EXPECT_EQ(r->catalog().origin, "default");
}

TEST(IoInputs, DefaultCatalogFileEqualsBuiltIn) {
  const auto r = io::load_catalog(kDefaultCatalog);
  ASSERT_TRUE(Accepted(r));
  const Catalog& file = **r;
  const Catalog& builtin = Catalog::default_catalog();
  ASSERT_EQ(file.size(), builtin.size());
  for (const CellType& t : builtin.types()) {
    const auto i = file.find(t.name);
    ASSERT_TRUE(i.has_value()) << t.name;
    const CellType& f = file.type(*i);
    EXPECT_EQ(f.cell_class, t.cell_class) << t.name;
    EXPECT_EQ(f.functional, t.functional) << t.name;
    EXPECT_EQ(f.symmetry, t.symmetry) << t.name;
    // The file names its meshes, the built-in catalog generates the same triangles in
    // code: equal within 1e-6 (assimp reads STL in single precision).
    EXPECT_EQ(f.mesh.empty(), t.mesh_geometry == nullptr) << t.name;
    EXPECT_TRUE(t.mesh.empty()) << t.name;
    ASSERT_EQ(f.mesh_geometry == nullptr, t.mesh_geometry == nullptr) << t.name;
    if (!t.mesh_geometry) continue;
    const TriangleMesh& fm = *f.mesh_geometry;
    const TriangleMesh& tm = *t.mesh_geometry;
    ASSERT_EQ(fm.triangles.size(), tm.triangles.size()) << t.name;
    for (std::size_t k = 0; k < tm.triangles.size(); ++k)
      for (std::size_t v = 0; v < 3; ++v)
        EXPECT_LE((fm.vertices[fm.triangles[k][v]] - tm.vertices[tm.triangles[k][v]]).cwiseAbs().maxCoeff(), 1e-6)
            << t.name << " triangle " << k << " vertex " << v;
  }
  // Same order too, so type indices agree.
  for (std::size_t i = 0; i < builtin.size(); ++i) EXPECT_EQ(file.types()[i].name, builtin.types()[i].name);
  EXPECT_EQ(file.origin, fs::canonical(kDefaultCatalog).string());
}

TEST(IoInputs, CatalogWithMesh) {
  const auto r = io::load_catalog(kInputs + "/catalog_mesh.yaml");
  ASSERT_TRUE(Accepted(r));
  const Catalog& c = **r;
  ASSERT_EQ(c.size(), 2u);
  const CellType& dish = c.type(*c.find("dish"));
  EXPECT_EQ(dish.cell_class, CellClass::specialized);
  EXPECT_EQ(dish.functional, bit(Dir::pz));
  EXPECT_EQ(dish.symmetry_order(), 4);
  EXPECT_EQ(dish.mesh, fs::canonical(kInputs + "/meshes/dish.stl").string());
  EXPECT_TRUE(c.type(*c.find("hub")).mesh.empty());
  EXPECT_EQ(c.origin, fs::canonical(kInputs + "/catalog_mesh.yaml").string());
}

TEST(IoInputs, ValidProblemWithReferencedConfigurations) {
  const auto r = io::load_problem(kInputs + "/problem.yaml");
  ASSERT_TRUE(Accepted(r));
  EXPECT_EQ(r->name, "problem");  // the file's stem: the problem has no name
  EXPECT_EQ(r->placement, PlacementMode::fixed);
  ASSERT_EQ(r->initial.size(), 4u);
  ASSERT_EQ(r->expected.size(), 4u);
  const Configuration& in = r->initial;
  const CellIndex t = in.find("t01");
  ASSERT_NE(t, kNoCell);
  EXPECT_EQ(in.cell(t).orientation.z(), Dir::py);
  EXPECT_EQ(in.cell(t).orientation.x(), Dir::pz);  // canonical in-face axis of +y
  const CellIndex s = in.find("s01");
  EXPECT_EQ(in.cell(s).orientation, *Rotation::from_axes(Dir::px, Dir::pz));
  ASSERT_TRUE(in.arm.has_value());
  EXPECT_EQ((*in.arm)[1], (Site{"p01", Dir::pz}));
  EXPECT_TRUE(r->expected.cell(1).id.empty());
  EXPECT_EQ(r->expected.cell(1).at, (Vec3i{1, 0, 0}));
  EXPECT_EQ(r->expected.cell(2).orientation.x(), Dir::py);
  EXPECT_FALSE(r->expected.arm.has_value());
}

TEST(IoInputs, ValidProblemInlineAndReferenced) {
  const std::string text = lines({
      "format: cellsat-problem",
      "version: 1",
      "name: inline",
      "initial: initial.yaml",
      "expected:",
      "  cells:",
      "    - {type: controller, at: [0, 0, 0]}",
      "    - {id: p01, type: power, at: [0, 0, 1]}",
      "    - {type: thruster, at: [0, 0, 2], orientation: {z: +z}}",
      "    - {type: solar_panel, at: [0, 0, -1], orientation: {z: +y, x: +x}}",
      "placement: free",
  });
  const auto r = problem(text);
  ASSERT_TRUE(Accepted(r));
  EXPECT_EQ(r->name, "inline");
  EXPECT_EQ(r->placement, PlacementMode::free);
  EXPECT_EQ(r->initial.size(), 4u);
  ASSERT_EQ(r->expected.size(), 4u);
  EXPECT_EQ(r->expected.cell(1).id, "p01");
  EXPECT_EQ(r->expected.cell(3).orientation, *Rotation::from_axes(Dir::py, Dir::px));
  EXPECT_EQ(&r->expected.catalog(), &Catalog::default_catalog());
}

TEST(IoInputs, ProblemNameDefaultsToStemAndPlacementToFree) {
  const auto r = io::parse_problem(lines({"format: cellsat-problem", "version: 1", "initial: initial.yaml",
                                          "expected: initial.yaml"}),
                                   "some/dir/my_problem.yaml", kInputs);
  ASSERT_TRUE(Accepted(r));
  EXPECT_EQ(r->name, "my_problem");
  EXPECT_EQ(r->placement, PlacementMode::free);
}

TEST(IoInputs, ProblemCatalogAppliesToInlineConfigurations) {
  const std::string text = lines({
      "format: cellsat-problem",
      "version: 1",
      "catalog: catalog_mesh.yaml",
      "initial:",
      "  cells:",
      "    - {id: h1, type: hub, at: [0, 0, 0]}",
      "    - {id: d1, type: dish, at: [1, 0, 0], orientation: {z: +y}}",
      "  arm: [{cell: h1, face: +z}, {cell: d1, face: +z}]",
      "expected:",
      "  format: cellsat-config",
      "  version: 1",
      "  cells:",
      "    - {type: hub, at: [0, 0, 0]}",
      "    - {id: d1, type: dish, at: [0, 1, 0], orientation: {z: +y}}",
  });
  const auto r = problem(text);
  ASSERT_TRUE(Accepted(r));
  EXPECT_EQ(r->initial.catalog_ptr(), r->expected.catalog_ptr());  // read once, shared
  EXPECT_EQ(r->initial.catalog().origin, fs::canonical(kInputs + "/catalog_mesh.yaml").string());
  EXPECT_EQ(r->initial.catalog().type(r->initial.cell(1).type).name, "dish");
}

TEST(IoInputs, ExpectedArmIsValidatedButIgnored) {
  const std::string text = lines({
      "format: cellsat-problem",
      "version: 1",
      "initial: initial.yaml",
      "expected:",
      "  cells:",
      "    - {id: c01, type: controller, at: [0, 0, 0]}",
      "    - {id: p01, type: power, at: [1, 0, 0]}",
      "    - {id: t01, type: thruster, at: [0, 1, 0], orientation: {z: +y}}",
      "    - {id: s01, type: solar_panel, at: [-1, 0, 0], orientation: {z: +x, x: +z}}",
      "  arm: [{cell: c01, face: +z}, {cell: p01, face: +z}]",
  });
  const auto ok = problem(text);
  ASSERT_TRUE(Accepted(ok));
  EXPECT_FALSE(ok->expected.arm.has_value());
  // An invalid arm in the expected configuration is still an error.
  std::string bad = text;
  bad.replace(bad.find("{cell: p01, face: +z}"), 21, "{cell: p01, face: -x}");
  EXPECT_TRUE(Rejected(problem(bad), "p.yaml", where(bad, "-x}]"), "faces cell 'c01'"));
}

TEST(IoInputs, ExpectedIdIsOptional) {
  const auto r = config(lines({"format: cellsat-config", "version: 1", "cells:", "  - {type: power, at: [0, 0, 0]}"}));
  ASSERT_TRUE(Accepted(r));
  EXPECT_TRUE(r->cell(0).id.empty());
  EXPECT_FALSE(r->arm.has_value());
}

TEST(IoInputs, LoadConfigurationWithCatalogReference) {
  const std::string text = lines({
      "format: cellsat-config",
      "version: 1",
      "catalog: catalog_mesh.yaml",
      "cells:",
      "  - {id: h1, type: hub, at: [0, 0, 0]}",
  });
  const auto r = config(text);
  ASSERT_TRUE(Accepted(r));
  EXPECT_EQ(r->catalog().size(), 2u);
}

TEST(IoInputs, CoordinatesAtTheInt32LimitsAndLeadingZeros) {
  const auto r = config(lines({"format: cellsat-config", "version: 1", "cells:",
                               "  - {type: power, at: [2147483647, -2147483648, +010]}"}));
  ASSERT_TRUE(Accepted(r));
  EXPECT_EQ(r->cell(0).at, (Vec3i{2147483647, -2147483648LL, 10}));  // "010" is decimal ten
}

TEST(IoInputs, BlockStyleCells) {
  const std::string text = lines({
      "format: cellsat-config",
      "version: 1",
      "cells:",
      "  - id: c01",
      "    type: controller",
      "    at: [0, 0, 0]",
      "  - id: c02",
      "    type: controller",
      "    at:",
      "      - 0",
      "      - 0",
      "      - 1",
      "    orientation:",
      "      z: -z",
  });
  const auto r = config(text);
  ASSERT_TRUE(Accepted(r));
  EXPECT_EQ(r->cell(1).at, (Vec3i{0, 0, 1}));
  EXPECT_EQ(r->cell(1).orientation.z(), Dir::nz);
  EXPECT_EQ(r->cell(1).orientation.x(), Dir::px);
  // A missing field of a block mapping points at the mapping: its first key.
  std::string no_at = text;
  no_at.replace(no_at.find("    at: [0, 0, 0]\n"), 18, "");
  EXPECT_TRUE(Rejected(config(no_at), "t.yaml", Pos{4, 5}, "missing 'at' in cell"));
}

// ---- detect_kind ------------------------------------------------------------------------

TEST(IoInputs, DetectKind) {
  auto kind = [](const std::string& path) { return io::detect_kind(path); };
  ASSERT_TRUE(Accepted(kind(kDefaultCatalog)));
  EXPECT_EQ(*kind(kDefaultCatalog), io::FileKind::catalog);
  EXPECT_EQ(*kind(kInputs + "/initial.yaml"), io::FileKind::configuration);
  EXPECT_EQ(*kind(kInputs + "/problem.yaml"), io::FileKind::problem);
  ASSERT_TRUE(Accepted(kind(kInputs + "/plan.json")));
  EXPECT_EQ(*kind(kInputs + "/plan.json"), io::FileKind::plan);
  const std::string unknown = kInputs + "/unknown_format.yaml";
  EXPECT_TRUE(Rejected(kind(unknown), unknown, Pos{1, 9}, "unknown format 'cellsat-scene'"));
  const std::string missing = kInputs + "/no_such_file.yaml";
  const auto m = kind(missing);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error.to_string(), missing + ": cannot read: No such file or directory");
}

// ---- files that cannot be read ----------------------------------------------------------

TEST(IoInputs, TopLevelFileMissing) {
  const std::string missing = kInputs + "/no_such_file.yaml";
  const auto c = io::load_configuration(missing);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error.line, 0);
  EXPECT_EQ(c.error.to_string(), missing + ": cannot read: No such file or directory");
  const auto p = io::load_problem(kInputs);  // a directory
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error.to_string(), kInputs + ": cannot read: Is a directory");
  EXPECT_FALSE(io::load_catalog(missing));
}

TEST(IoInputs, ReferencedConfigurationMissing) {
  const std::string file = kInputs + "/problem_missing_initial.yaml";
  const auto r = io::load_problem(file);
  const std::string abs = fs::absolute(kInputs + "/no_such_initial.yaml").lexically_normal().string();
  EXPECT_TRUE(Rejected(r, file, Pos{3, 10},
                       "cannot read initial configuration 'no_such_initial.yaml' (" + abs +
                           "): No such file or directory"));
}

TEST(IoInputs, ReferencedConfigurationIsADirectory) {
  const std::string file = kInputs + "/problem_dir_initial.yaml";
  EXPECT_TRUE(Rejected(io::load_problem(file), file, Pos{3, 10}, "cannot read initial configuration 'meshes' ("));
  EXPECT_TRUE(Rejected(io::load_problem(file), file, Pos{3, 10}, "): Is a directory"));
}

TEST(IoInputs, ReferencedConfigurationUnreadable) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: chmod 000 does not stop reading";
  const fs::path dir = fs::temp_directory_path() / ("cellsat_io_inputs_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(kInputs + "/initial.yaml", dir / "locked.yaml", fs::copy_options::overwrite_existing);
  fs::permissions(dir / "locked.yaml", fs::perms::none);
  const std::string text = lines({"format: cellsat-problem", "version: 1", "initial: locked.yaml",
                                  "expected: locked.yaml"});
  const auto r = io::parse_problem(text, "p.yaml", dir.string());
  fs::permissions(dir / "locked.yaml", fs::perms::owner_all);
  fs::remove_all(dir);
  EXPECT_TRUE(Rejected(r, "p.yaml", Pos{3, 10}, "Permission denied"));
}

TEST(IoInputs, ReferencedExpectedMissing) {
  const std::string text =
      lines({"format: cellsat-problem", "version: 1", "initial: initial.yaml", "expected: nope/expected.yaml"});
  EXPECT_TRUE(Rejected(problem(text), "p.yaml", Pos{4, 11}, "cannot read expected configuration 'nope/expected.yaml'"));
}

TEST(IoInputs, MissingCatalogFile) {
  const std::string text = lines({
      "format: cellsat-config",
      "version: 1",
      "catalog: no_such_catalog.yaml",
      "cells:",
      "  - {id: h1, type: hub, at: [0, 0, 0]}",
  });
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{3, 10},
                       "cannot read catalog 'no_such_catalog.yaml' (" +
                           fs::absolute(kInputs + "/no_such_catalog.yaml").lexically_normal().string() +
                           "): No such file or directory"));
  // The problem's own catalog, too.
  const std::string p = lines({"format: cellsat-problem", "version: 1", "catalog: gone.yaml",
                               "initial: initial.yaml", "expected: expected.yaml"});
  EXPECT_TRUE(Rejected(problem(p), "p.yaml", Pos{3, 10}, "cannot read catalog 'gone.yaml'"));
}

TEST(IoInputs, ErrorInsideReferencedConfigurationUsesItsOwnPosition) {
  const std::string text =
      lines({"format: cellsat-problem", "version: 1", "initial: bad_cell.yaml", "expected: expected.yaml"});
  EXPECT_TRUE(Rejected(problem(text), kInputs + "/bad_cell.yaml", Pos{5, 21},
                       "unknown cell type 'powr'; did you mean 'power'?"));
}

TEST(IoInputs, ErrorInsideReferencedCatalogUsesItsOwnPosition) {
  EXPECT_TRUE(Rejected(io::load_configuration(kInputs + "/config_bad_catalog.yaml"), kInputs + "/catalog_bad.yaml",
                       Pos{5, 17}, "unknown class 'special' of type 'dish' (expected basic or specialized)"));
}

TEST(IoInputs, ExpectedIdMissingInReferencedFile) {
  EXPECT_TRUE(Rejected(io::load_problem(kInputs + "/problem_bad_expected.yaml"), kInputs + "/expected_unknown_id.yaml",
                       Pos{5, 10}, "expected cell id 'p09' is not in the initial configuration"));
}

// ---- not YAML, header -------------------------------------------------------------------

TEST(IoInputs, NotYaml) {
  const std::string text = lines({"format: cellsat-config", "version: 1", "cells: [{id: c01", "arm: x"});
  // yaml-cpp's ParserException position, made 1-based.
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{4, 4}, "invalid YAML: end of map flow not found"));
  const std::string bad_indent = lines({"format: cellsat-config", "version: 1", "cells:", "  - a: 1", "   b: 2"});
  EXPECT_TRUE(Rejected(config(bad_indent), "t.yaml", Pos{5, 4}, "invalid YAML: end of sequence not found"));
}

TEST(IoInputs, NotAMapping) {
  EXPECT_TRUE(Rejected(config("- 1\n- 2\n"), "t.yaml", Pos{1, 1}, "configuration must be a mapping"));
  EXPECT_TRUE(Rejected(config(""), "t.yaml", Pos{1, 1}, "configuration must be a mapping"));
  EXPECT_TRUE(Rejected(catalog("just words\n"), "c.yaml", Pos{1, 1}, "catalog file must be a mapping"));
}

TEST(IoInputs, SecondDocument) {
  const std::string text = kValid + "---\nformat: cellsat-config\n";
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{7, 1}, "a second YAML document begins here"));
}

// yaml-cpp 0.7 skips a stray top-level ',' (Load returns null, LoadAll never ends): the
// reader reports it instead.
TEST(IoInputs, StrayTopLevelComma) {
  EXPECT_TRUE(Rejected(config("# comment\n, format: cellsat-config\n"), "t.yaml", Pos{2, 1}, "invalid YAML: unexpected ','"));
  EXPECT_TRUE(Rejected(config("[1]\n,\n"), "t.yaml", Pos{2, 1}, "invalid YAML: unexpected ','"));
  EXPECT_TRUE(Rejected(catalog("]"), "c.yaml", Pos{1, 1}, "invalid YAML: illegal flow end"));
}

TEST(IoInputs, WrongFormat) {
  EXPECT_TRUE(Rejected(problem(kValid), "p.yaml", Pos{1, 9},
                       "expected format 'cellsat-problem', found 'cellsat-config'"));
  std::string text = kValid;
  text.replace(0, 22, "format: cellsat-configuration");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{1, 9}, "expected format 'cellsat-config', found 'cellsat-configuration'"));
}

TEST(IoInputs, MissingFormat) {
  const std::string text = kValid.substr(kValid.find('\n') + 1);
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{1, 1}, "missing 'format'"));
}

TEST(IoInputs, WrongVersion) {
  std::string text = kValid;
  text.replace(text.find("version: 1"), 10, "version: 2");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{2, 10}, "unsupported version 2"));
  text = kValid;
  text.replace(text.find("version: 1"), 10, "version: 1.0");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{2, 10}, "'version' must be the integer 1, found '1.0'"));
  text = kValid;
  text.replace(text.find("version: 1"), 10, "version: \"1\"");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{2, 10}, "'version' must be the integer 1"));
}

TEST(IoInputs, MissingVersion) {
  std::string text = kValid;
  text.erase(text.find("version: 1\n"), 11);
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{1, 1}, "missing 'version'"));
}

// ---- keys -------------------------------------------------------------------------------

TEST(IoInputs, UnknownKeyWithSuggestion) {
  std::string text = kValid;
  text.replace(text.find("orientation"), 11, "orientaton");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "orientaton"),
                       "unknown key 'orientaton' in cell; did you mean 'orientation'?"));
  text = kValid + "Arm: []\n";
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{7, 1}, "unknown key 'Arm' in configuration; did you mean 'arm'?"));
}

TEST(IoInputs, UnknownKeyWithoutSuggestionListsKnownKeys) {
  const std::string text = kValid + "colour: blue\n";
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{7, 1},
                       "unknown key 'colour' in configuration (known keys: format, version, catalog, cells, arm)"));
}

TEST(IoInputs, DuplicateYamlKeys) {
  std::string text = kValid;
  text.replace(text.find("type: controller"), 16, "type: controller, type: power");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "type", 2),
                       "duplicate key 'type' in cell (first at line 4, column 15)"));
  text = kValid + "cells: []\n";
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{7, 1}, "duplicate key 'cells' in configuration (first at line 3"));
  const std::string cat = lines({"format: cellsat-catalog", "version: 1", "types:", "  hub: {class: basic}",
                                 "  hub: {class: specialized, functional: [+z]}"});
  EXPECT_TRUE(Rejected(catalog(cat), "c.yaml", Pos{5, 3}, "duplicate key 'hub' in types (first at line 4"));
}

// ---- missing fields ---------------------------------------------------------------------

TEST(IoInputs, MissingCells) {
  const std::string text = lines({"format: cellsat-config", "version: 1"});
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{1, 1}, "missing 'cells' in configuration"));
}

TEST(IoInputs, MissingIdInInitialConfiguration) {
  std::string text = kValid;
  text.replace(text.find("id: t01, "), 9, "");
  EXPECT_TRUE(Rejected(config(text, true), "t.yaml", Pos{5, 5}, "missing 'id' in cell"));
  EXPECT_TRUE(Rejected(config(text, false), "t.yaml", where(text, "t01"), "arm site on cell 't01'"));
}

TEST(IoInputs, MissingType) {
  std::string text = kValid;
  text.replace(text.find("type: thruster, "), 16, "");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{5, 5}, "missing 'type' in cell"));
}

TEST(IoInputs, MissingAt) {
  std::string text = kValid;
  text.replace(text.find(", at: [0, 0, 0]"), 15, "");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{4, 5}, "missing 'at' in cell"));
}

TEST(IoInputs, MissingInitialOrExpected) {
  EXPECT_TRUE(Rejected(problem(lines({"format: cellsat-problem", "version: 1", "expected: expected.yaml"})), "p.yaml",
                       Pos{1, 1}, "missing 'initial' in problem file"));
  EXPECT_TRUE(Rejected(problem(lines({"format: cellsat-problem", "version: 1", "initial: initial.yaml"})), "p.yaml",
                       Pos{1, 1}, "missing 'expected' in problem file"));
}

TEST(IoInputs, MissingSiteFace) {
  std::string text = kValid;
  text.replace(text.find(", face: +z}]"), 10, "");
  EXPECT_TRUE(Rejected(config(text, true), "t.yaml", where(text, "{cell: t01"), "missing 'face' in arm site"));
}

TEST(IoInputs, MissingArmInInitialConfiguration) {
  std::string text = kValid;
  text.erase(text.find("arm:"));
  EXPECT_TRUE(Rejected(config(text, true), "t.yaml", Pos{1, 1}, "an initial configuration needs 'arm'"));
  EXPECT_TRUE(Accepted(config(text, false)));
}

// ---- coordinates ------------------------------------------------------------------------

TEST(IoInputs, NonIntegerCoordinate) {
  for (const char* bad : {"1.0", "0x10", "1e3", "abc", "1_000", "+", "1-"}) {
    std::string text = kValid;
    text.replace(text.find("at: [1, 0, 0]"), 13, std::string("at: [1, ") + bad + ", 0]");
    EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, bad),
                         "coordinate y of 'at' must be a decimal integer, found '" + std::string(bad) + "'"))
        << bad;
  }
  std::string text = kValid;
  text.replace(text.find("at: [1, 0, 0]"), 13, "at: [1, 0, \"0\"]");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "\"0\""), "coordinate z of 'at' must be an integer"));
  text = kValid;
  text.replace(text.find("at: [1, 0, 0]"), 13, "at: [[1], 0, 0]");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "[1]"), "coordinate x of 'at' must be an integer, found a sequence"));
}

TEST(IoInputs, CoordinateOutsideInt32) {
  for (const char* bad : {"2147483648", "-2147483649", "99999999999999999999"}) {
    std::string text = kValid;
    text.replace(text.find("at: [1, 0, 0]"), 13, std::string("at: [1, 0, ") + bad + "]");
    EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, bad),
                         "coordinate z of 'at' is " + std::string(bad) + ", outside the 32-bit integer range"))
        << bad;
  }
}

TEST(IoInputs, WrongLengthAt) {
  std::string text = kValid;
  text.replace(text.find("at: [1, 0, 0]"), 13, "at: [1, 0]");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "[1, 0]"), "'at' must be three integers [x, y, z], found 2 values"));
  text = kValid;
  text.replace(text.find("at: [1, 0, 0]"), 13, "at: [1, 0, 0, 0]");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "[1, 0, 0, 0]"), "found 4 values"));
  text = kValid;
  text.replace(text.find("at: [1, 0, 0]"), 13, "at: 100");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "100"), "found '100'"));
}

// ---- duplicates -------------------------------------------------------------------------

TEST(IoInputs, DuplicateIds) {
  std::string text = kValid;
  text.replace(text.find("id: t01"), 7, "id: c01");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "c01", 2), "duplicate cell id 'c01' (first used on line 4)"));
}

TEST(IoInputs, DuplicatePositions) {
  std::string text = kValid;
  text.replace(text.find("at: [1, 0, 0]"), 13, "at: [0, 0, 0]");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "[0, 0, 0]", 2), "two cells at [0, 0, 0] (the first is on line 4)"));
}

// ---- types and orientations -------------------------------------------------------------

TEST(IoInputs, UnknownCellTypeWithSuggestion) {
  std::string text = kValid;
  text.replace(text.find("thruster"), 8, "thruser");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "thruser"), "unknown cell type 'thruser'; did you mean 'thruster'?"));
  text = kValid;
  text.replace(text.find("thruster"), 8, "Thruster");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "Thruster"), "did you mean 'thruster'?"));
}

TEST(IoInputs, UnknownCellTypeWithoutSuggestion) {
  std::string text = kValid;
  text.replace(text.find("thruster"), 8, "reactor");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "reactor"),
                       "unknown cell type 'reactor' (catalog 'default' has: controller, computation"));
}

TEST(IoInputs, InvalidOrientationDirection) {
  std::string text = kValid;
  text.replace(text.find("{z: +x}"), 7, "{z: +w}");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "+w"), "orientation z must be one of +x -x +y -y +z -z, found '+w'"));
  text = kValid;
  text.replace(text.find("{z: +x}"), 7, "{z: X}");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "X}"), "did you mean '+x'?"));
  text = kValid;
  text.replace(text.find("{z: +x}"), 7, "+x");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "+x}"), "orientation must be a mapping {z: DIR, x: DIR}"));
  text = kValid;
  text.replace(text.find("{z: +x}"), 7, "{x: +y}");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "{x: +y}"), "missing 'z' in orientation"));
}

TEST(IoInputs, OrientationZParallelToX) {
  std::string text = kValid;
  text.replace(text.find("{z: +x}"), 7, "{z: +x, x: -x}");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "-x}"), "orientation x -x must be perpendicular to z +x"));
}

// ---- validity of configurations --------------------------------------------------------

TEST(IoInputs, FunctionalFaceFacesACell) {
  // The thruster's +z points -x, at the controller.
  std::string text = kValid;
  text.replace(text.find("{z: +x}"), 7, "{z: -x}");
  EXPECT_TRUE(Rejected(config(text), "t.yaml", where(text, "{z: -x}"),
                       "the functional face +z of thruster 't01' points -x at cell 'c01'"));
  // Without an orientation the error points at `at` (the thruster's +z faces [1, 0, 1]).
  const std::string no_orientation = lines({
      "format: cellsat-config",
      "version: 1",
      "cells:",
      "  - {type: thruster, at: [0, 0, 0]}",
      "  - {type: power, at: [0, 0, 1]}",
  });
  EXPECT_TRUE(Rejected(config(no_orientation), "t.yaml", where(no_orientation, "[0, 0, 0]"),
                       "the functional face +z of the thruster at [0, 0, 0] points +z at the power at [0, 0, 1]"));
}

TEST(IoInputs, DisconnectedConfiguration) {
  const std::string text = lines({
      "format: cellsat-config",
      "version: 1",
      "cells:",
      "  - {id: a, type: controller, at: [0, 0, 0]}",
      "  - {id: b, type: controller, at: [1, 0, 0]}",
      "  - {id: c, type: controller, at: [5, 0, 0]}",
      "  - {id: d, type: controller, at: [2, 0, 0]}",
  });
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{6, 5}, "cell 'c' at [5, 0, 0] is not connected to the rest of the body"));
  // Touching is not connecting: the solar panel's -x face (functional) lies against b.
  const std::string panel = lines({
      "format: cellsat-config",
      "version: 1",
      "cells:",
      "  - {id: a, type: controller, at: [0, 0, 0]}",
      "  - {id: b, type: controller, at: [1, 0, 0]}",
      "  - {id: s, type: solar_panel, at: [2, 0, 0]}",
  });
  EXPECT_TRUE(Rejected(config(panel), "t.yaml", where(panel, "[2, 0, 0]"), "the functional face -x of solar_panel 's'"));
}

TEST(IoInputs, EmptyConfiguration) {
  const std::string text = lines({"format: cellsat-config", "version: 1", "cells: []"});
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{3, 1}, "the configuration has no cells"));
  EXPECT_TRUE(Rejected(config(lines({"format: cellsat-config", "version: 1", "cells:"})), "t.yaml", Pos{3, 1},
                       "the configuration has no cells"));
}

// ---- arm sites --------------------------------------------------------------------------

TEST(IoInputs, ArmSiteFaceNotADirection) {
  std::string text = kValid;
  text.replace(text.find("face: +z}]"), 8, "face: up");
  EXPECT_TRUE(Rejected(config(text, true), "t.yaml", where(text, "up"), "arm site face must be one of +x -x +y -y +z -z, found 'up'"));
}

TEST(IoInputs, ArmSiteOnMissingCell) {
  std::string text = kValid;
  text.replace(text.find("cell: t01"), 9, "cell: t02");
  EXPECT_TRUE(Rejected(config(text, true), "t.yaml", where(text, "t02"), "arm site on cell 't02', which is not in the configuration"));
}

TEST(IoInputs, ArmSiteOnFunctionalFace) {
  std::string text = kValid;
  text.replace(text.find("face: +z}]"), 8, "face: +x");
  EXPECT_TRUE(Rejected(config(text, true), "t.yaml", where(text, "+x}]"), "arm site t01 +x is a functional face of a thruster"));
}

TEST(IoInputs, ArmSiteFacingOccupiedPosition) {
  std::string text = kValid;
  text.replace(text.find("face: +z"), 8, "face: +x");
  EXPECT_TRUE(Rejected(config(text, true), "t.yaml", where(text, "+x}, {cell: t01"),
                       "arm site c01 +x faces cell 't01' at [1, 0, 0]: a docked end needs that position empty (that cell is on line 5)"));
}

TEST(IoInputs, ArmEndsInOnePosition) {
  const std::string text = lines({
      "format: cellsat-config",
      "version: 1",
      "cells:",
      "  - {id: a, type: controller, at: [0, 0, 0]}",
      "  - {id: b, type: controller, at: [1, 0, 0]}",
      "  - {id: c, type: controller, at: [1, 1, 0]}",
      "arm: [{cell: a, face: +y}, {cell: c, face: -x}]",
  });
  EXPECT_TRUE(Rejected(config(text, true), "t.yaml", where(text, "-x}]"), "both arm ends would sit at [0, 1, 0]"));
}

TEST(IoInputs, ArmNotTwoSites) {
  std::string text = kValid;
  text.replace(text.find("arm: ["), std::string::npos, "arm: [{cell: c01, face: +z}]\n");
  EXPECT_TRUE(Rejected(config(text, true), "t.yaml", Pos{6, 6}, "'arm' must be a sequence of two sites"));
}

// ---- problems ---------------------------------------------------------------------------

TEST(IoInputs, TypeMultisetsDiffer) {
  const std::string text = lines({
      "format: cellsat-problem",
      "version: 1",
      "initial: initial.yaml",
      "expected:",
      "  cells:",
      "    - {type: controller, at: [0, 0, 0]}",
      "    - {type: power, at: [1, 0, 0]}",
      "    - {type: power, at: [2, 0, 0]}",
      "    - {type: controller, at: [3, 0, 0]}",
  });
  EXPECT_TRUE(Rejected(problem(text), "p.yaml", Pos{4, 1},
                       "different cells (initial minus expected: controller -1, power -1, solar_panel +1, thruster +1)"));
}

TEST(IoInputs, ExpectedIdNotInInitial) {
  const std::string text = lines({
      "format: cellsat-problem",
      "version: 1",
      "initial: initial.yaml",
      "expected:",
      "  cells:",
      "    - {type: controller, at: [0, 0, 0]}",
      "    - {id: p02, type: power, at: [1, 0, 0]}",
      "    - {type: thruster, at: [2, 0, 0], orientation: {z: +x}}",
      "    - {type: solar_panel, at: [-1, 0, 0], orientation: {z: -x, x: +y}}",
  });
  EXPECT_TRUE(Rejected(problem(text), "p.yaml", where(text, "p02"), "expected cell id 'p02' is not in the initial configuration"));
}

TEST(IoInputs, ExpectedIdWithWrongType) {
  const std::string text = lines({
      "format: cellsat-problem",
      "version: 1",
      "initial: initial.yaml",
      "expected:",
      "  cells:",
      "    - {id: p01, type: controller, at: [0, 0, 0]}",
      "    - {type: power, at: [1, 0, 0]}",
      "    - {type: thruster, at: [2, 0, 0], orientation: {z: +x}}",
      "    - {type: solar_panel, at: [-1, 0, 0], orientation: {z: -x, x: +y}}",
  });
  EXPECT_TRUE(Rejected(problem(text), "p.yaml", where(text, "p01"),
                       "expected cell 'p01' is a controller but the initial cell 'p01' is a power"));
}

TEST(IoInputs, CatalogMismatch) {
  const std::string text = lines({
      "format: cellsat-problem",
      "version: 1",
      "catalog: catalog_mesh.yaml",
      "initial: initial.yaml",
      "expected:",
      "  cells:",
      "    - {type: hub, at: [0, 0, 0]}",
  });
  EXPECT_TRUE(Rejected(problem(text), "p.yaml", Pos{5, 1}, "both must use the same catalog"));
}

TEST(IoInputs, BadPlacement) {
  const std::string text = lines({"format: cellsat-problem", "version: 1", "initial: initial.yaml",
                                  "expected: expected.yaml", "placement: anywhere"});
  EXPECT_TRUE(Rejected(problem(text), "p.yaml", Pos{5, 12}, "'placement' must be 'free' or 'fixed', found 'anywhere'"));
  const std::string typo = lines({"format: cellsat-problem", "version: 1", "initial: initial.yaml",
                                  "expected: expected.yaml", "placement: fixd"});
  EXPECT_TRUE(Rejected(problem(typo), "p.yaml", Pos{5, 12}, "did you mean 'fixed'?"));
}

TEST(IoInputs, InlineConfigurationHeaderIsCheckedWhenPresent) {
  const std::string text = lines({
      "format: cellsat-problem",
      "version: 1",
      "initial: initial.yaml",
      "expected:",
      "  format: cellsat-problem",
      "  cells:",
      "    - {type: hub, at: [0, 0, 0]}",
  });
  EXPECT_TRUE(Rejected(problem(text), "p.yaml", Pos{5, 11}, "expected format 'cellsat-config', found 'cellsat-problem'"));
}

TEST(IoInputs, InitialNeitherPathNorMapping) {
  const std::string text = lines({"format: cellsat-problem", "version: 1", "initial: [a, b]", "expected: expected.yaml"});
  EXPECT_TRUE(Rejected(problem(text), "p.yaml", Pos{3, 10}, "'initial' must be the path of a configuration file or an inline"));
}

// ---- catalogs ---------------------------------------------------------------------------

TEST(IoInputs, CatalogUnknownClass) {
  const std::string text = lines({"format: cellsat-catalog", "version: 1", "types:", "  hub: {class: basik}"});
  EXPECT_TRUE(Rejected(catalog(text), "c.yaml", where(text, "basik"), "unknown class 'basik' of type 'hub' (expected basic or specialized); did you mean 'basic'?"));
}

TEST(IoInputs, CatalogBasicWithFunctionalFaces) {
  const std::string text = lines({"format: cellsat-catalog", "version: 1", "types:", "  hub: {class: basic, functional: [+z]}"});
  EXPECT_TRUE(Rejected(catalog(text), "c.yaml", where(text, "[+z]"), "a basic type has no functional faces, but type 'hub' lists +z"));
}

TEST(IoInputs, CatalogSpecializedWithoutFunctionalFaces) {
  const std::string text = lines({"format: cellsat-catalog", "version: 1", "types:", "  dish: {class: specialized}"});
  EXPECT_TRUE(Rejected(catalog(text), "c.yaml", where(text, "{class"), "a specialized type needs at least one functional face"));
  const std::string none = lines({"format: cellsat-catalog", "version: 1", "types:",
                                  "  dish: {class: specialized, functional: []}"});
  EXPECT_TRUE(Rejected(catalog(none), "c.yaml", where(none, "[]"), "needs at least one functional face, but type 'dish' lists none"));
}

TEST(IoInputs, CatalogBadFunctionalFaces) {
  const std::string dup = lines({"format: cellsat-catalog", "version: 1", "types:",
                                 "  panel: {class: specialized, functional: [+x, +x]}"});
  EXPECT_TRUE(Rejected(catalog(dup), "c.yaml", where(dup, "+x]"), "functional face +x of type 'panel' is listed twice"));
  const std::string bad = lines({"format: cellsat-catalog", "version: 1", "types:",
                                 "  panel: {class: specialized, functional: [+x, up]}"});
  EXPECT_TRUE(Rejected(catalog(bad), "c.yaml", where(bad, "up"), "functional face of type 'panel' must be one of"));
  const std::string all = lines({"format: cellsat-catalog", "version: 1", "types:",
                                 "  brick: {class: specialized, functional: [+x, -x, +y, -y, +z, -z]}"});
  EXPECT_TRUE(Rejected(catalog(all), "c.yaml", where(all, "[+x"), "every face of type 'brick' is functional"));
}

TEST(IoInputs, CatalogMissingMesh) {
  const std::string text = lines({"format: cellsat-catalog", "version: 1", "types:",
                                  "  dish: {class: specialized, functional: [+z], mesh: meshes/nope.stl}"});
  EXPECT_TRUE(Rejected(catalog(text), "c.yaml", where(text, "meshes/nope.stl"),
                       "cannot read mesh 'meshes/nope.stl' of type 'dish' (" +
                           fs::absolute(kInputs + "/meshes/nope.stl").lexically_normal().string() +
                           "): No such file or directory"));
  const std::string dir = lines({"format: cellsat-catalog", "version: 1", "types:",
                                 "  dish: {class: specialized, functional: [+z], mesh: meshes}"});
  EXPECT_TRUE(Rejected(catalog(dir), "c.yaml", where(dir, "meshes"), "Is a directory"));
}

// A mesh file that assimp cannot read, or whose triangles reach outside the cell and the
// positions in front of its functional faces (a +x plate on a +z-only type), is rejected
// at the mesh value.
TEST(IoInputs, CatalogBadMesh) {
  const std::string text = lines({"format: cellsat-catalog", "version: 1", "types:",
                                  "  dish: {class: specialized, functional: [+z], mesh: meshes/garbage.stl}"});
  EXPECT_TRUE(Rejected(catalog(text), "c.yaml", where(text, "meshes/garbage.stl"),
                       "cannot load mesh 'meshes/garbage.stl' of type 'dish' ("));
  const std::string far = lines({"format: cellsat-catalog", "version: 1", "types:",
                                 "  dish: {class: specialized, functional: [+z], mesh: meshes/too_far.stl}"});
  EXPECT_TRUE(Rejected(catalog(far), "c.yaml", where(far, "meshes/too_far.stl"), "in front of its functional faces"));
  const std::string ok = lines({"format: cellsat-catalog", "version: 1", "types:",
                                "  panel: {class: specialized, functional: [+x], mesh: meshes/too_far.stl}"});
  EXPECT_TRUE(Accepted(catalog(ok)));
}

TEST(IoInputs, CatalogMissingOrEmptyTypes) {
  EXPECT_TRUE(Rejected(catalog(lines({"format: cellsat-catalog", "version: 1"})), "c.yaml", Pos{1, 1}, "missing 'types'"));
  EXPECT_TRUE(Rejected(catalog(lines({"format: cellsat-catalog", "version: 1", "types: {}"})), "c.yaml", Pos{3, 8},
                       "'types' must name at least one cell type"));
  EXPECT_TRUE(Rejected(catalog(lines({"format: cellsat-catalog", "version: 1", "types:", "  hub:"})), "c.yaml", Pos{4, 3},
                       "type 'hub' must be a mapping"));
  EXPECT_TRUE(Rejected(catalog(lines({"format: cellsat-catalog", "version: 1", "types:", "  hub: {klass: basic}"})),
                       "c.yaml", Pos{4, 9}, "unknown key 'klass' in type 'hub'; did you mean 'class'?"));
}

// A body the lattice rules allow but whose functional parts meet where they rest (an
// antenna and a nozzle reaching into one empty position) cannot be: it is refused at the
// later cell of the pair, naming both.
TEST(IoInputs, FunctionalPartsThatMeetAtRestAreRefused) {
  const std::string text = lines({
      "format: cellsat-config",
      "version: 1",
      "cells:",
      "  - {id: a01, type: communication, at: [0, 0, 0], orientation: {z: -y}}",
      "  - {id: c01, type: controller, at: [0, 0, 1]}",
      "  - {id: t01, type: thruster, at: [0, -1, 1], orientation: {z: -z}}",
  });
  EXPECT_TRUE(Rejected(config(text), "t.yaml", Pos{6, 5},
                       "the functional parts of 'a01' (communication at [0, 0, 0]) and 't01' (thruster at [0, -1, 1]) "
                       "meet where the cells rest"));
  std::string apart = text;
  apart.replace(apart.find("{z: -z}"), 7, "{z: +z}");
  EXPECT_TRUE(Accepted(config(apart)));
}

}  // namespace

// ---- arm reach (DESIGN §3: the two arm sites must be reachable from each other) ---------

namespace {
// A row of `n` controllers along x on the plate z = 0, the arm on the +z faces of the
// first cell and of cell `other`.
std::string plate_row(int n, int other) {
  std::string text = "format: cellsat-config\nversion: 1\ncells:\n";
  for (int i = 0; i < n; ++i)
    text += "  - {id: c" + std::to_string(i) + ", type: controller, at: [" + std::to_string(i) + ", 0, 0]}\n";
  return text + "arm: [{cell: c0, face: +z}, {cell: c" + std::to_string(other) + ", face: +z}]\n";
}
}  // namespace

TEST(IoInputs, ArmSitesReachableFromEachOther) {
  // Two cells apart on a plate, as in the examples: reachable.
  EXPECT_TRUE(Accepted(config(plate_row(3, 2), true)));
  // Four apart: within the stretched arm's length, but the pitch joints cannot lay the
  // links flat enough to dock facing down there.
  const std::string four = plate_row(5, 4);
  EXPECT_TRUE(Rejected(config(four, true), "t.yaml", where(four, "{cell: c4"),
                       "arm site c4 +z is not reachable from c0 +z: the ends are 4.0 apart; that is within the arm's "
                       "span of 5.0, but no joint angles within the limits dock the end there (see docs/kinematics.md)"));
  // Six apart: beyond every docking site the arm reaches.
  const std::string six = plate_row(7, 6);
  EXPECT_TRUE(Rejected(config(six, true), "t.yaml", where(six, "{cell: c6"),
                       "arm site c6 +z is not reachable from c0 +z: the ends are 6.0 apart; the arm reaches docking "
                       "sites up to 5.0 apart (see docs/kinematics.md)"));
  // Near but turned: the end would have to leave the plane through the base axis.
  std::string turned = kValid;
  turned.replace(turned.find("face: +z}]"), 8, "face: +y");
  EXPECT_TRUE(Rejected(config(turned, true), "t.yaml", where(turned, "{cell: t01"),
                       "arm site t01 +y is not reachable from c01 +z: the ends are 1.22 apart"));
  // The check applies wherever `arm` is given: also to a configuration read with
  // initial=false, and to an expected configuration inside a problem.
  EXPECT_TRUE(Rejected(config(four, false), "t.yaml", where(four, "{cell: c4"), "is not reachable from c0 +z"));
  const std::string p = lines({
      "format: cellsat-problem",
      "version: 1",
      "initial: initial.yaml",
      "expected:",
      "  cells:",
      "    - {id: c01, type: controller, at: [0, 0, 0]}",
      "    - {id: p01, type: power, at: [5, 0, 0]}",
      "    - {type: power, at: [1, 0, 0]}",
      "    - {type: power, at: [2, 0, 0]}",
      "    - {type: power, at: [3, 0, 0]}",
      "    - {type: power, at: [4, 0, 0]}",
      "  arm: [{cell: c01, face: +z}, {cell: p01, face: +z}]",
  });
  EXPECT_TRUE(Rejected(problem(p), "p.yaml", where(p, "{cell: p01"),
                       "arm site p01 +z is not reachable from c01 +z: the ends are 5.0 apart"));
}
