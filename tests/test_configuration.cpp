// The voxel graph (DESIGN §3): interface-aware adjacency, connectivity, articulation
// points (against brute force on seeded random bodies) and validity.
#include <gtest/gtest.h>

#include <random>

#include "cellsat/configuration.hpp"
#include "support/args.hpp"

using namespace cellsat;

namespace {
TypeIndex type(const char* name) { return *Catalog::default_catalog().find(name); }

Configuration line(int n) {
  Configuration c;
  for (int i = 0; i < n; ++i) EXPECT_FALSE(c.add({"c" + std::to_string(i), type("controller"), {i, 0, 0}, {}}));
  return c;
}

// A random connected body grown from the origin, seeded.
Configuration random_body(std::mt19937_64& rng, int n) {
  Configuration c;
  std::vector<Vec3i> cells{{0, 0, 0}};
  c.add({"c0", type("computation"), {0, 0, 0}, {}});
  while (static_cast<int>(c.size()) < n) {
    const Vec3i from = cells[rng() % cells.size()];
    const Vec3i to = step(from, kDirs[rng() % 6]);
    if (c.occupied(to)) continue;
    c.add({"c" + std::to_string(c.size()), type("computation"), to, {}});
    cells.push_back(to);
  }
  return c;
}
}  // namespace

TEST(Configuration, LookupByIdAndPosition) {
  Configuration c = line(3);
  EXPECT_EQ(c.find("c1"), 1u);
  EXPECT_EQ(c.find("nope"), kNoCell);
  EXPECT_EQ(c.at({2, 0, 0}), 2u);
  EXPECT_EQ(c.at({3, 0, 0}), kNoCell);
  EXPECT_EQ(c.lower(), (Vec3i{0, 0, 0}));
  EXPECT_EQ(c.upper(), (Vec3i{2, 0, 0}));
}

TEST(Configuration, DuplicatesAreRejected) {
  Configuration c = line(2);
  auto d = c.add({"c0", type("controller"), {5, 5, 5}, {}});
  ASSERT_TRUE(d);
  EXPECT_EQ(d->kind, ConfigDefect::Kind::duplicate_id);
  EXPECT_EQ(d->other, 0u);
  d = c.add({"x", type("controller"), {1, 0, 0}, {}});
  ASSERT_TRUE(d);
  EXPECT_EQ(d->kind, ConfigDefect::Kind::duplicate_position);
  EXPECT_EQ(d->other, 1u);
  EXPECT_EQ(c.size(), 2u);
}

// Two face-adjacent cells connect only when both touching faces carry interfaces.
TEST(Configuration, AdjacencyIsInterfaceAware) {
  Configuration c;
  c.add({"a", type("controller"), {0, 0, 0}, {}});
  c.add({"t", type("thruster"), {1, 0, 0}, Rotation::from_z(Dir::nx)});  // nozzle faces a
  EXPECT_EQ(c.connected_neighbour(0, Dir::px), kNoCell);
  EXPECT_FALSE(c.is_connected());
  auto d = c.validate(false);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->kind, ConfigDefect::Kind::functional_face_blocked);
  EXPECT_EQ(d->cell, 1u);

  Configuration ok;
  ok.add({"a", type("controller"), {0, 0, 0}, {}});
  ok.add({"t", type("thruster"), {1, 0, 0}, Rotation::from_z(Dir::px)});  // nozzle faces out
  EXPECT_EQ(ok.connected_neighbour(0, Dir::px), 1u);
  EXPECT_FALSE(ok.validate(false));
}

TEST(Configuration, DisconnectedNamesTheCutOffPart) {
  Configuration c = line(3);
  c.add({"far", type("power"), {9, 9, 9}, {}});
  auto d = c.validate(false);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->kind, ConfigDefect::Kind::disconnected);
  EXPECT_EQ(d->cell, 3u);
}

TEST(Configuration, ArmSites) {
  Configuration c = line(3);
  EXPECT_EQ(c.validate(true)->kind, ConfigDefect::Kind::arm_missing);
  c.arm = {{{"c0", Dir::pz}, {"c2", Dir::pz}}};
  EXPECT_FALSE(c.validate(true));
  c.arm = {{{"c0", Dir::px}, {"c2", Dir::pz}}};  // faces c1
  EXPECT_EQ(c.validate(true)->kind, ConfigDefect::Kind::arm_face_blocked);
  c.arm = {{{"c0", Dir::pz}, {"zz", Dir::pz}}};
  EXPECT_EQ(c.validate(true)->kind, ConfigDefect::Kind::arm_cell_missing);
  EXPECT_EQ(c.validate(true)->arm_end, 1);
  c.arm = {{{"c0", Dir::pz}, {"c0", Dir::pz}}};
  EXPECT_EQ(c.validate(true)->kind, ConfigDefect::Kind::arm_ends_collide);
}

TEST(Configuration, ArmSiteOnAFunctionalFace) {
  Configuration c;
  c.add({"a", type("controller"), {0, 0, 0}, {}});
  c.add({"t", type("thruster"), {1, 0, 0}, Rotation::from_z(Dir::pz)});
  c.arm = {{{"a", Dir::pz}, {"t", Dir::pz}}};
  auto d = c.validate(true);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->kind, ConfigDefect::Kind::arm_face_functional);
  EXPECT_EQ(d->arm_end, 1);
}

TEST(Configuration, EmptyIsInvalid) {
  Configuration c;
  EXPECT_EQ(c.validate(false)->kind, ConfigDefect::Kind::empty);
}

// A closed cavity is not surface: the cells facing only the hole are interior.
TEST(Configuration, SurfaceExcludesClosedCavities) {
  Configuration c;
  for (int x = 0; x < 5; ++x)
    for (int y = 0; y < 5; ++y)
      for (int z = 0; z < 5; ++z) {
        const bool hole = x == 2 && y == 2 && z == 2;
        if (!hole) c.add({"c" + std::to_string(c.size()), type("navigation"), {x, y, z}, {}});
      }
  // 125 - 27 inner block cells = 98 on the outside shell; the 26 around the hole are not.
  EXPECT_EQ(c.surface_cells().size(), 98u);
  EXPECT_TRUE(c.is_connected());
}

// Articulation points equal brute force: a cell is one iff removing it disconnects the rest.
TEST(Configuration, ArticulationPointsMatchBruteForce) {
  const int cases = test_args::cases(200);
  std::mt19937_64 rng(test_args::seed(7));
  for (int k = 0; k < cases; ++k) {
    const Configuration c = random_body(rng, 2 + static_cast<int>(rng() % 40));
    std::vector<bool> expected(c.size(), false);
    for (CellIndex i = 0; i < c.size(); ++i) {
      std::vector<bool> removed(c.size(), false);
      removed[i] = true;
      expected[i] = !c.is_connected(removed);
    }
    std::vector<bool> got(c.size(), false);
    for (CellIndex i : c.articulation_points()) got[i] = true;
    ASSERT_EQ(got, expected) << "case " << k;
  }
}

TEST(Configuration, LongChainDoesNotOverflowTheStack) {
  const Configuration c = line(200000);
  EXPECT_TRUE(c.is_connected());
  EXPECT_EQ(c.articulation_points().size(), 199998u);
}
