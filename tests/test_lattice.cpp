// Laws of the lattice model (DESIGN §1): the 24 rotations form a group, the orientation
// notation round-trips, and equivalence follows each type's symmetry group.
#include <gtest/gtest.h>

#include <set>

#include <Eigen/LU>

#include "cellsat/catalog.hpp"
#include "cellsat/lattice.hpp"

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
