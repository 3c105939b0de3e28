// Laws of the lattice model (DESIGN §1): the 24 rotations form a group, the orientation
// notation round-trips, and equivalence follows each type's symmetry group.
#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <random>
#include <set>

#include <Eigen/LU>

#include "cellsat/catalog.hpp"
#include "cellsat/lattice.hpp"
#include "support/args.hpp"

using namespace cellsat;

TEST(Lattice, DirectionsParseAndPrint) {
  for (Dir d : kDirs) {
    EXPECT_EQ(parse_dir(to_string(d)), d);
    EXPECT_EQ(opposite(opposite(d)), d);
    EXPECT_NE(opposite(d), d);
    EXPECT_EQ(unit(d) + unit(opposite(d)), Vec3i{});
  }
  for (const char* bad : {"x", "+X", "+w", "", "++x", " +x"}) EXPECT_FALSE(parse_dir(bad)) << bad;
}

// The canonical in-face axes of DESIGN §1, used for base frames and orientation shorthand.
TEST(Lattice, CanonicalInFaceAxes) {
  EXPECT_EQ(canonical_in_face_axis(Dir::pz), Dir::px);
  EXPECT_EQ(canonical_in_face_axis(Dir::nz), Dir::px);
  EXPECT_EQ(canonical_in_face_axis(Dir::px), Dir::py);
  EXPECT_EQ(canonical_in_face_axis(Dir::nx), Dir::py);
  EXPECT_EQ(canonical_in_face_axis(Dir::py), Dir::pz);
  EXPECT_EQ(canonical_in_face_axis(Dir::ny), Dir::pz);
  for (Dir d : kDirs) EXPECT_NE(axis_of(canonical_in_face_axis(d)), axis_of(d));
}

// Exactly 24 distinct proper rotations, identity first, each named by (z, x).
TEST(Lattice, TwentyFourProperRotations) {
  const auto& all = Rotation::all();
  EXPECT_EQ(all[0], Rotation());
  EXPECT_EQ(all[0].z(), Dir::pz);
  EXPECT_EQ(all[0].x(), Dir::px);
  std::set<std::pair<int, int>> axes;
  for (int i = 0; i < 24; ++i) {
    const Rotation& r = all[static_cast<std::size_t>(i)];
    EXPECT_EQ(r.index(), i);
    EXPECT_NEAR(r.matrix().determinant(), 1.0, 1e-12);
    EXPECT_TRUE((r.matrix() * r.matrix().transpose()).isIdentity(1e-12));
    axes.insert({static_cast<int>(r.z()), static_cast<int>(r.x())});
    EXPECT_EQ(Rotation::from_axes(r.z(), r.x()), r);
    EXPECT_EQ(Rotation::nearest(r.matrix()), r);
  }
  EXPECT_EQ(axes.size(), 24u);
  for (Dir d : kDirs) EXPECT_FALSE(Rotation::from_axes(d, d));
  for (Dir d : kDirs) EXPECT_FALSE(Rotation::from_axes(d, opposite(d)));
}

// Group laws: closure, inverse, associativity, and apply agrees with the matrix.
TEST(Lattice, RotationGroupLaws) {
  for (const Rotation& a : Rotation::all()) {
    EXPECT_EQ(a * a.inverse(), Rotation());
    EXPECT_EQ(a.inverse() * a, Rotation());
    for (Dir d : kDirs) {
      EXPECT_EQ(a.apply(opposite(d)), opposite(a.apply(d)));
      EXPECT_EQ(a.inverse().apply(a.apply(d)), d);  // the inverse's table against the map itself
      EXPECT_TRUE(a.apply(unit(d)) == unit(a.apply(d)));
      const Eigen::Vector3d v = a.matrix() * unit(d).cast();
      EXPECT_TRUE(v.isApprox(unit(a.apply(d)).cast()));
    }
    for (const Rotation& b : Rotation::all()) {
      const Rotation ab = a * b;
      EXPECT_TRUE(ab.matrix().isApprox(a.matrix() * b.matrix()));
      for (const Rotation& c : {Rotation::all()[5], Rotation::all()[17]})
        EXPECT_EQ((a * b) * c, a * (b * c));
    }
  }
}

TEST(Lattice, CrossProductIsRightHanded) {
  EXPECT_EQ(cross(Dir::px, Dir::py), Dir::pz);
  EXPECT_EQ(cross(Dir::py, Dir::pz), Dir::px);
  EXPECT_EQ(cross(Dir::pz, Dir::px), Dir::py);
  EXPECT_EQ(cross(Dir::py, Dir::px), Dir::nz);
}

// Orientation shorthand: {z: +x} means x is the canonical in-face axis of +x, i.e. +y.
TEST(Lattice, OrientationShorthand) {
  const Rotation r = Rotation::from_z(Dir::px);
  EXPECT_EQ(r.z(), Dir::px);
  EXPECT_EQ(r.x(), Dir::py);
  EXPECT_EQ(r.apply(Dir::py), Dir::pz);
  EXPECT_EQ(to_string(r), "{z: +x, x: +y}");
}

// Symmetry groups of DESIGN §2: basic 24, thruster 4 (about z), solar panel 8 (keeping x).
TEST(Lattice, SymmetryGroupsOfTheDefaultCatalog) {
  const Catalog& c = Catalog::default_catalog();
  EXPECT_EQ(c.type(*c.find("controller")).symmetry_order(), 24);
  EXPECT_EQ(c.type(*c.find("power")).symmetry_order(), 24);
  const CellType& thruster = c.type(*c.find("thruster"));
  EXPECT_EQ(thruster.symmetry_order(), 4);
  for (const Rotation& r : Rotation::all())
    EXPECT_EQ(thruster.is_symmetry(r), r.z() == Dir::pz) << to_string(r);
  const CellType& panel = c.type(*c.find("solar_panel"));
  EXPECT_EQ(panel.symmetry_order(), 8);
  for (const Rotation& r : Rotation::all())
    EXPECT_EQ(panel.is_symmetry(r), axis_of(r.x()) == 0) << to_string(r);
}

// Equivalence is an equivalence relation whose classes have the size of the group.
TEST(Lattice, EquivalenceClasses) {
  const Catalog& c = Catalog::default_catalog();
  for (TypeIndex t = 0; t < c.size(); ++t) {
    const int order = c.type(t).symmetry_order();
    for (const Rotation& a : Rotation::all()) {
      int same = 0;
      for (const Rotation& b : Rotation::all()) {
        EXPECT_EQ(c.equivalent(t, a, b), c.equivalent(t, b, a));
        // The class numbers (the planners' test of equivalence, and their bodies' hash)
        // agree with equivalence itself.
        const std::array<int, 24> cls = c.orientation_classes(t);
        EXPECT_EQ(c.equivalent(t, a, b), cls[static_cast<std::size_t>(a.index())] == cls[static_cast<std::size_t>(b.index())]);
        if (c.equivalent(t, a, b)) {
          ++same;
          // Equivalent orientations put the functional faces in the same world places.
          EXPECT_EQ(rotate_faces(c.type(t).functional, a), rotate_faces(c.type(t).functional, b));
        }
      }
      EXPECT_EQ(same, order);
    }
  }
}

// PositionMap is a dense box with a hash table outside it: whatever the mix of positions in
// the box, beside it and far away (up to the int64 limits, where a careless index would
// overflow), it must read back exactly what a plain ordered map holds after the same writes.
TEST(Lattice, PositionMapAgreesWithAPlainMap) {
  std::mt19937_64 rng(test_args::seed(0x5EC7));
  const int cases = test_args::cases(40);
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max(), kMin = std::numeric_limits<std::int64_t>::min();
  for (int k = 0; k < cases; ++k) {
    std::uniform_int_distribution<std::int64_t> corner(-20, 20), size(-1, 6);
    const Vec3i lo{corner(rng), corner(rng), corner(rng)};
    const Vec3i hi{lo.x + size(rng), lo.y + size(rng), lo.z + size(rng)};  // may be empty
    PositionMap<int> map(lo, hi, -1);
    std::map<Vec3i, int> plain;
    auto position = [&]() -> Vec3i {
      switch (rng() % 4) {
        case 0: return {kMax - static_cast<std::int64_t>(rng() % 3), kMin + static_cast<std::int64_t>(rng() % 3), 0};
        case 1: return {kMin, lo.y, lo.z};
        default: {
          std::uniform_int_distribution<std::int64_t> near(-3, 8);
          return {lo.x + near(rng), lo.y + near(rng), lo.z + near(rng)};
        }
      }
    };
    for (int op = 0; op < 400; ++op) {
      const Vec3i q = position();
      const int v = static_cast<int>(rng() % 5) - 1;  // -1 erases
      map.set(q, v);
      if (v == -1) plain.erase(q);
      else plain[q] = v;
      const Vec3i r = position();
      auto it = plain.find(r);
      ASSERT_EQ(map.get(r), it == plain.end() ? -1 : it->second) << "case " << k << " at " << to_string(r);
      ASSERT_EQ(map.contains(r), it != plain.end());
    }
    for (const auto& [q, v] : plain) ASSERT_EQ(map.get(q), v) << "case " << k << " at " << to_string(q);
  }
  // A box too large for memory keeps everything in the hash table, and still works.
  PositionMap<int> huge({kMin, kMin, kMin}, {kMax, kMax, kMax}, -1);
  huge.set({kMax, 0, kMin}, 7);
  EXPECT_EQ(huge.get({kMax, 0, kMin}), 7);
  EXPECT_EQ(huge.get({0, 0, 0}), -1);
}
