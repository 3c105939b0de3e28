// The reach of the assembling cell in the base frame B (DESIGN §4, docs/kinematics.md):
// the ReachTable against brute force, the relative-site conversions, the lattice
// symmetries that let one table serve every base site, the docking poses, the flat-surface
// reach derived by hand, and the operating conditions (the paper's W_w and W_c) against
// an independent re-derivation from the definitions in docs/kinematics.md §5.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "cellsat/arm.hpp"
#include "support/args.hpp"

namespace {

using namespace cellsat;

const Vec3i kBaseEnd{0, 0, 1};  // the position the base end occupies, in B offsets

// The shared table: building it costs a few milliseconds, and every test reads it only.
const ReachTable& table() {
  static const ReachTable t{ArmModel{}};
  return t;
}

std::string str(const RelativeSite& t) { return to_string(t.cell) + " " + std::string(to_string(t.face)); }

// A site of the arm's own kinematics: the moving end can dock there, whatever the rules
// about where the base end sits.
bool dockable(const ArmModel& arm, const RelativeSite& t) { return inverse_dock(arm, t).count > 0; }

// What ReachTable::reachable promises: dockable, the moving end not where the base end
// is, and a carried payload neither on the base cell nor on the base end.
bool expected_reachable(const ArmModel& arm, const RelativeSite& t, bool carrying) {
  if (step(t.cell, t.face) == kBaseEnd) return false;
  if (carrying && (t.cell == Vec3i{} || t.cell == kBaseEnd)) return false;
  return dockable(arm, t);
}

// The 8 symmetries of the base site act on B offsets as signed permutations of (x, y).
struct Sym {
  int a, b, c, e;  // (x, y) -> (a x + b y, c x + e y)
};
const Sym kRot90{0, -1, 1, 0};   // +90° about z_B: x -> y
const Sym kMirrorX{-1, 0, 0, 1};  // x -> -x
RelativeSite apply(const Sym& g, const RelativeSite& t) {
  const auto m = [&](const Vec3i& v) { return Vec3i{g.a * v.x + g.b * v.y, g.c * v.x + g.e * v.y, v.z}; };
  const Vec3i f = m(unit(t.face));
  const Dir face = f.x ? make_dir(0, static_cast<int>(f.x)) : f.y ? make_dir(1, static_cast<int>(f.y)) : t.face;
  return {m(t.cell), face};
}
std::vector<Sym> d4() {
  std::vector<Sym> out;
  Sym r{1, 0, 0, 1};
  for (int k = 0; k < 4; ++k) {
    out.push_back(r);
    out.push_back({r.a * kMirrorX.a, r.b, r.c * kMirrorX.a, r.e});  // r ∘ mirror
    r = {kRot90.a * r.a + kRot90.b * r.c, kRot90.a * r.b + kRot90.b * r.e, kRot90.c * r.a + kRot90.e * r.c,
         kRot90.c * r.b + kRot90.e * r.e};
  }
  return out;
}
using Key = std::tuple<std::int64_t, std::int64_t, std::int64_t, int>;
Key key_of(const RelativeSite& t) { return {t.cell.x, t.cell.y, t.cell.z, static_cast<int>(t.face)}; }
Key orbit_of(const RelativeSite& t) {
  Key best = key_of(t);
  for (const Sym& g : d4()) best = std::max(best, key_of(apply(g, t)));
  return best;
}

}  // namespace

// Brute force over a box three cells wider than the table on every side: the table marks
// exactly the dockable offsets, reachable() adds exactly the base-end rules, sites() lists
// them in the documented order, and nothing beyond the table's radius is dockable (so the
// radius, the stretched arm plus one cell, really bounds the reach).
TEST(Reach, TableAgreesWithBruteForce) {
  const ArmModel arm;
  const ReachTable& t = table();
  const int r = t.radius(), box = r + 3;
  std::vector<RelativeSite> dock_sites;
  for (Dir face : kDirs)
    for (int z = -box; z <= box; ++z)
      for (int y = -box; y <= box; ++y)
        for (int x = -box; x <= box; ++x) {
          const RelativeSite s{{x, y, z}, face};
          const bool can = dockable(arm, s);
          const bool inside = std::max({std::abs(x), std::abs(y), std::abs(z)}) <= r;
          if (!inside) {
            EXPECT_FALSE(can) << str(s) << " is dockable beyond the table's radius " << r;
            EXPECT_FALSE(t.reachable(s)) << str(s);
            continue;
          }
          if (can) dock_sites.push_back(s);
          EXPECT_EQ(t.reachable(s, false), expected_reachable(arm, s, false)) << "crawl " << str(s);
          EXPECT_EQ(t.reachable(s, true), expected_reachable(arm, s, true)) << "carry " << str(s);
        }
  // sites() is every dockable offset, by face, then z, y, x (the loop order above).
  ASSERT_EQ(t.sites().size(), dock_sites.size());
  for (std::size_t i = 0; i < dock_sites.size(); ++i) EXPECT_EQ(t.sites()[i], dock_sites[i]) << i;
  // docs/kinematics.md §4 states the size: 321 sites (28 on each side face, 120 +z, 89 -z).
  EXPECT_EQ(t.sites().size(), 321u);
  EXPECT_EQ(r, 6);
}

// relative_site and absolute_site are inverse bijections for every base face, and the
// relative site means what B says: its centre, computed in B with the base cell's centre
// at (0,0,-0.5), maps through site_frame to the world centre of the target site.
TEST(Reach, RelativeAndAbsoluteSitesAreInverse) {
  std::mt19937_64 rng(test_args::seed(31));
  std::uniform_int_distribution<int> big(-1000000, 1000000), small(-8, 8), face(0, 5);
  const int cases = test_args::cases(2000);
  for (Dir base_face : kDirs)
    for (int k = 0; k < cases; ++k) {
      const Vec3i base{big(rng), big(rng), big(rng)};
      const Vec3i cell = base + Vec3i{small(rng), small(rng), small(rng)};
      const Dir f = kDirs[static_cast<std::size_t>(face(rng))];
      const RelativeSite rel = relative_site(base, base_face, cell, f);
      const auto [abs_cell, abs_face] = absolute_site(base, base_face, rel);
      ASSERT_EQ(abs_cell, cell) << to_string(base_face) << " case " << k;
      ASSERT_EQ(abs_face, f);
      ASSERT_EQ(relative_site(base, base_face, abs_cell, abs_face), rel);
      // And the other way round, from a random relative site.
      const RelativeSite r2{{small(rng), small(rng), small(rng)}, kDirs[static_cast<std::size_t>(face(rng))]};
      const auto [c2, f2] = absolute_site(base, base_face, r2);
      ASSERT_EQ(relative_site(base, base_face, c2, f2), r2);
      const Eigen::Vector3d centre_b = r2.cell.cast() + Eigen::Vector3d(0, 0, -0.5) + 0.5 * unit(r2.face).cast();
      const Eigen::Vector3d centre_w = c2.cast() + 0.5 * unit(f2).cast();
      ASSERT_LE((site_frame(base, base_face) * centre_b - centre_w).norm(), 1e-9);
    }
  // The base site itself is {0, +z} from every face.
  for (Dir base_face : kDirs)
    EXPECT_EQ(relative_site({4, 5, 6}, base_face, {4, 5, 6}, base_face), (RelativeSite{{}, Dir::pz}));
}

// The claim that lets one table, stored once, serve every orientation: reach is invariant
// under the quarter turns about z_B (θ1 turns the arm's plane, and its range is the full
// circle), for crawling and carrying, and so is the number of IK solutions.
TEST(Reach, InvariantUnderQuarterTurnsAboutTheBaseNormal) {
  const ArmModel arm;
  const ReachTable& t = table();
  const int r = t.radius() + 1;
  int reachable = 0;
  for (Dir face : kDirs)
    for (int z = -r; z <= r; ++z)
      for (int y = -r; y <= r; ++y)
        for (int x = -r; x <= r; ++x) {
          const RelativeSite s{{x, y, z}, face};
          const RelativeSite turned = apply(kRot90, s);
          // The table's rotation agrees with the lattice's: +90° about +z maps +x to +y.
          ASSERT_EQ(turned, (RelativeSite{Rotation::from_axes(Dir::pz, Dir::py)->apply(s.cell),
                                          Rotation::from_axes(Dir::pz, Dir::py)->apply(face)}));
          for (bool carrying : {false, true}) EXPECT_EQ(t.reachable(s, carrying), t.reachable(turned, carrying)) << str(s);
          if (t.reachable(s)) {
            ++reachable;
            EXPECT_EQ(inverse_dock(arm, s).count, inverse_dock(arm, turned).count) << str(s);
          }
        }
  EXPECT_GT(reachable, 0);
}

// The arm is symmetric under the mirror x -> -x of B: Rz(θ) conjugates to Rz(-θ) and
// Rx(θ) to itself, so (θ1..θ5) -> (-θ1, θ2, θ3, θ4, -θ5) maps every docking solution of a
// site onto one of its mirror image, within the (symmetric) limits. With the quarter
// turns this gives all 8 symmetries of the base site.
TEST(Reach, InvariantUnderMirrorOfTheBaseFrame) {
  const ArmModel arm;
  const ReachTable& t = table();
  const Eigen::Matrix3d m = Eigen::Vector3d(-1, 1, 1).asDiagonal();
  const int r = t.radius() + 1;
  for (Dir face : kDirs)
    for (int z = -r; z <= r; ++z)
      for (int y = -r; y <= r; ++y)
        for (int x = -r; x <= r; ++x) {
          const RelativeSite s{{x, y, z}, face};
          const RelativeSite mirrored = apply(kMirrorX, s);
          for (bool carrying : {false, true}) EXPECT_EQ(t.reachable(s, carrying), t.reachable(mirrored, carrying)) << str(s);
          const DockSolutions sols = inverse_dock(arm, s);
          for (int i = 0; i < sols.count; ++i) {
            const Joints& q = sols.q[static_cast<std::size_t>(i)];
            Joints qm = q;
            qm[0] = -q[0];
            qm[4] = -q[4];
            ASSERT_TRUE(arm.within_limits(qm));
            const Eigen::Isometry3d e = forward_end(arm, q), em = forward_end(arm, qm);
            ASSERT_LE((em.translation() - m * e.translation()).norm(), 1e-9) << str(s);
            ASSERT_LE((em.linear().col(2) - m * e.linear().col(2)).norm(), 1e-9) << str(s);
            // ... and it docks on the mirrored site (x_E is in-face there too).
            bool docks = false;
            for (int key = 0; key < 4; ++key)
              docks = docks || (dock_pose(mirrored, key).matrix() - em.matrix()).cwiseAbs().maxCoeff() < 1e-9;
            ASSERT_TRUE(docks) << str(s);
          }
        }
}

// dock_pose: for every face and key, z_E = -face, x_E lies in the face and the four keys
// give its four in-face axes, key 0 the canonical one; the origin is the site centre.
// Then, from random base sites in the world on all six faces, every inverse_dock solution
// of every table site, mapped through site_frame, docks on the absolute target site
// (docks_at) with x_E along the key it is filed under.
TEST(Reach, DockPosesAndTheirSolutionsDock) {
  const ArmModel arm;
  for (Dir face : kDirs) {
    const RelativeSite s{{2, -1, 3}, face};
    std::set<Dir> axes;
    for (int key = 0; key < 4; ++key) {
      const Eigen::Isometry3d p = dock_pose(s, key);
      const auto rot = lattice_rotation(p);
      ASSERT_TRUE(rot.has_value());
      EXPECT_EQ(rot->z(), opposite(face));
      EXPECT_NE(axis_of(rot->x()), axis_of(face));
      axes.insert(rot->x());
      if (key == 0) {
        EXPECT_EQ(rot->x(), canonical_in_face_axis(face));
      }
      EXPECT_LE((p.translation() - (s.cell.cast() + Eigen::Vector3d(0, 0, -0.5) + 0.5 * unit(face).cast())).norm(), 1e-12);
    }
    EXPECT_EQ(axes.size(), 4u) << to_string(face);
  }
  std::mt19937_64 rng(test_args::seed(77));
  std::uniform_int_distribution<int> coord(-50, 50);
  const int cases = test_args::cases(6);
  for (int k = 0; k < cases; ++k)
    for (Dir base_face : kDirs) {
      const Vec3i base{coord(rng), coord(rng), coord(rng)};
      const Eigen::Isometry3d x_wb = site_frame(base, base_face);
      for (const RelativeSite& s : table().sites()) {
        const auto [cell, face] = absolute_site(base, base_face, s);
        const DockSolutions sols = inverse_dock(arm, s);
        ASSERT_GT(sols.count, 0);
        for (int i = 0; i < sols.count; ++i) {
          const Joints& q = sols.q[static_cast<std::size_t>(i)];
          ASSERT_TRUE(arm.within_limits(q));
          const Eigen::Isometry3d x_we = x_wb * forward_end(arm, q);
          ASSERT_TRUE(docks_at(x_we, cell, face)) << str(s) << " from " << to_string(base_face);
          const Eigen::Vector3d key_x = x_wb.linear() * dock_pose(s, sols.key[static_cast<std::size_t>(i)]).linear().col(0);
          ASSERT_LE((x_we.linear().col(0) - key_x).norm(), 1e-9);
        }
      }
    }
}

// The flat surface, by hand. A target (x, y, 0) +z on the plane of the base site is
// docked pointing down at horizontal distance ρ = |(x, y)| from the base axis, so J4 is at
// height L4 and J2 at height L1: with L1 = L4 they are level, ρ apart, and J2-J3-J4 is an
// isosceles triangle (L2 = L3). The elbow is cos θ3 = (ρ² - L2² - L3²) / (2 L2 L3) and the
// two shoulders are equal, θ2 = θ4 = (π - θ3)/2, in [15°, 90°) for θ3 in (0, 150°]: only
// ρ ≤ L2 + L3 and |θ3| ≤ 150° can fail, and x_E can take any key (θ5 is free). The table
// must say exactly that; with the default lengths it is 1 ≤ x² + y² ≤ 9: 1, 2, 3 along an
// axis and the diagonals (1,1), (2,1), (2,2), not (3,1) (ρ² = 10).
TEST(Reach, FlatSurfaceReachDerivedByHand) {
  const ArmModel arm;
  const auto& L = arm.link_lengths;
  ASSERT_EQ(L[0], L[3]);
  ASSERT_EQ(L[1], L[2]);
  const double c150 = std::cos(arm.upper[2]);
  int count = 0;
  for (int y = -7; y <= 7; ++y)
    for (int x = -7; x <= 7; ++x) {
      const double rho2 = x * x + y * y;
      const double c3 = (rho2 - L[1] * L[1] - L[2] * L[2]) / (2.0 * L[1] * L[2]);
      const bool by_hand = rho2 > 0 && std::sqrt(rho2) <= L[1] + L[2] + 1e-12 && c3 >= c150 - 1e-12;
      const RelativeSite s{{x, y, 0}, Dir::pz};
      EXPECT_EQ(table().reachable(s), by_hand) << str(s);
      count += by_hand;
      if (by_hand) {
        // Every key docks (θ5 absorbs x_E): each one has a solution.
        const DockSolutions sols = inverse_dock(arm, s);
        std::set<int> keys(sols.key.begin(), sols.key.begin() + sols.count);
        EXPECT_EQ(keys.size(), 4u) << str(s);
      }
    }
  EXPECT_EQ(count, 28);  // 4 + 4 + 4 + 8 + 4 + 4 offsets with x² + y² = 1, 2, 4, 5, 8, 9
  EXPECT_TRUE(table().reachable(RelativeSite{{3, 0, 0}, Dir::pz}));
  EXPECT_TRUE(table().reachable(RelativeSite{{2, 2, 0}, Dir::pz}));
  EXPECT_FALSE(table().reachable(RelativeSite{{3, 1, 0}, Dir::pz}));
}

// The reach table answers docking only: of its 321 sites, 56 cannot be approached along
// the straight 0.2 of DESIGN §5 (no IK somewhere on the line). On the flat surface that is
// (3, 0): the stretched arm (J2-J4 = L2 + L3 = 3) cannot lift J4 by 0.2. docs/kinematics.md
// states the number; OperatingCondition::approach_reachable carries it per condition.
TEST(Reach, SomeDockableSitesHaveNoStraightApproach) {
  const ArmModel arm;
  const auto approachable = [&](const RelativeSite& s) {
    for (int key = 0; key < 4; ++key) {
      bool ok = true;
      for (int i = 1; i <= 20 && ok; ++i) {
        Eigen::Isometry3d p = dock_pose(s, key);
        p.translation() += (arm.approach * i / 20.0) * unit(s.face).cast();
        ok = inverse(arm, p).count > 0;
      }
      if (ok) return true;
    }
    return false;
  };
  int blocked = 0;
  for (const RelativeSite& s : table().sites()) blocked += !approachable(s);
  EXPECT_EQ(blocked, 56);
  EXPECT_FALSE(approachable({{3, 0, 0}, Dir::pz}));
  EXPECT_TRUE(approachable({{2, 0, 0}, Dir::pz}));
  EXPECT_TRUE(approachable({{2, 2, 0}, Dir::pz}));
}

namespace {

// The canonical geometries of docs/kinematics.md §5, written again from the document.
struct Geo {
  std::string family;
  int d = 0, s = 0;
  bool occupied(const Vec3i& o) const {
    const std::int64_t x = o.x, z = o.z;
    if (family == "flat") return z <= 0;
    if (family == "convex edge") return z <= 0 && x <= d;
    if (family == "concave corner") return z <= 0 || x > d;
    if (family == "step up") return z <= 0 || (x > d && z <= s);
    if (family == "step down") return z <= -s || (z <= 0 && x <= d);
    return z <= 0 && (x <= d || x > d + s);  // gap
  }
};
const std::vector<std::string> kFamilies = {"flat", "convex edge", "concave corner", "step up", "step down", "gap"};

std::vector<Geo> instances_of(const std::string& family, int radius) {
  if (family == "flat") return {{family, 0, 0}};
  std::vector<Geo> out;
  const bool sized = family == "step up" || family == "step down" || family == "gap";
  for (int d = 0; d <= radius; ++d)
    for (int s = sized ? 1 : 0; s <= (sized ? radius : 0); ++s) out.push_back({family, d, s});
  return out;
}

// A target of geometry g, by the definitions: crawling, a free face of a structure cell;
// carrying, an empty position next to the structure with its grip face towards an empty
// position; reachable by the table's rules.
bool valid_target(const Geo& g, const RelativeSite& t, bool carrying) {
  if (g.occupied(step(t.cell, t.face))) return false;
  if (!carrying) return g.occupied(t.cell) && table().reachable(t, false);
  if (g.occupied(t.cell)) return false;
  bool touches = false;
  for (Dir d : kDirs) touches = touches || g.occupied(step(t.cell, d));
  return touches && table().reachable(t, true);
}

}  // namespace

// operating_conditions is deterministic, lists each condition once up to the 8 symmetries
// of the base site, lists it under the first geometry it occurs in (in the order flat,
// convex edge, concave corner, step up, step down, gap), misses none, and each listed
// target is a target of the instance it names. Checked against a brute-force walk over
// every instance of every family, from the definitions in the document.
TEST(Reach, OperatingConditionsMatchTheirDefinition) {
  const ArmModel arm;
  const int r = table().radius();
  for (bool carrying : {false, true}) {
    SCOPED_TRACE(carrying ? "carrying" : "crawling");
    const std::vector<OperatingCondition> a = operating_conditions(arm, carrying);
    const std::vector<OperatingCondition> b = operating_conditions(arm, carrying);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].geometry, b[i].geometry);
      EXPECT_EQ(a[i].target, b[i].target);
      EXPECT_EQ(std::tie(a[i].solutions, a[i].distance, a[i].size, a[i].approach_reachable, a[i].approach_clear,
                         a[i].docked_clear, a[i].head_on),
                std::tie(b[i].solutions, b[i].distance, b[i].size, b[i].approach_reachable, b[i].approach_clear,
                         b[i].docked_clear, b[i].head_on));
    }
    // Listed once per orbit, each a target of its own instance.
    std::map<Key, std::string> listed;
    for (const OperatingCondition& c : a) {
      EXPECT_TRUE(listed.emplace(orbit_of(c.target), c.geometry).second) << "listed twice: " << str(c.target);
      EXPECT_TRUE(valid_target(Geo{c.geometry, c.distance, c.size}, c.target, carrying))
          << c.geometry << " d=" << c.distance << " s=" << c.size << " " << str(c.target);
      EXPECT_EQ(c.solutions, inverse_dock(arm, c.target).count);
    }
    // Every target of every instance is listed, under the first family it occurs in.
    std::map<Key, std::string> first;
    for (const std::string& family : kFamilies)
      for (const Geo& g : instances_of(family, r))
        for (int z = -r; z <= r; ++z)
          for (int y = -r; y <= r; ++y)
            for (int x = -r; x <= r; ++x)
              for (Dir face : kDirs) {
                const RelativeSite t{{x, y, z}, face};
                if (valid_target(g, t, carrying)) first.emplace(orbit_of(t), family);
              }
    EXPECT_EQ(first, listed);
  }
}

// The counts docs/kinematics.md §5 tabulates next to the paper's 17 (crawling) and 9
// (carrying), per geometry of first occurrence, and how many of them pass all three
// screens (a straight approach with IK, the position two in front empty, a docked pose
// clear of the structure).
TEST(Reach, OperatingConditionCountsAreTheDocumented) {
  const ArmModel arm;
  const auto census = [&](bool carrying) {
    std::map<std::string, std::pair<int, int>> n;
    for (const OperatingCondition& c : operating_conditions(arm, carrying)) {
      auto& [all, clear] = n[c.geometry];
      ++all;
      clear += c.approach_reachable && c.approach_clear && c.docked_clear;
    }
    return n;
  };
  using C = std::map<std::string, std::pair<int, int>>;
  EXPECT_EQ(census(false), (C{{"flat", {6, 5}},
                              {"convex edge", {3, 1}},
                              {"concave corner", {11, 11}},
                              {"step up", {9, 7}},
                              {"step down", {9, 9}},
                              {"gap", {5, 3}}}));
  EXPECT_EQ(census(true), (C{{"flat", {8, 6}}, {"convex edge", {16, 11}}, {"concave corner", {37, 28}}, {"step down", {5, 3}}}));
  int head_on = 0;
  for (const OperatingCondition& c : operating_conditions(arm, true)) head_on += c.head_on;
  EXPECT_EQ(head_on, 18);
  // In the plane of the paper's side views: an image of the target lies in the x-z plane
  // of B (y = 0, face not ±y).
  const auto in_plane = [](const RelativeSite& t) {
    for (const Sym& g : d4()) {
      const RelativeSite u = apply(g, t);
      if (u.cell.y == 0 && axis_of(u.face) != 1) return true;
    }
    return false;
  };
  for (bool carrying : {false, true}) {
    int n = 0;
    for (const OperatingCondition& c : operating_conditions(arm, carrying)) n += in_plane(c.target);
    EXPECT_EQ(n, carrying ? 44 : 30);
  }
}

// The census of docs/kinematics.md §5: per family, its pictures (instance-free targets up
// to the symmetries that map the family onto itself: all 8 for flat, y -> -y for the
// others, whose feature runs along x_B) and their orbits under all 8, before the
// first-occurrence rule removes the repeats of earlier families.
TEST(Reach, GeometryCensusIsTheDocumented) {
  const int r = table().radius();
  const Sym mirror_y{1, 0, 0, -1};
  std::map<std::string, std::pair<int, int>> crawl, carry;
  for (bool carrying : {false, true})
    for (const std::string& family : kFamilies) {
      std::set<Key> pictures, orbits;
      for (const Geo& g : instances_of(family, r))
        for (int z = -r; z <= r; ++z)
          for (int y = -r; y <= r; ++y)
            for (int x = -r; x <= r; ++x)
              for (Dir face : kDirs) {
                const RelativeSite t{{x, y, z}, face};
                if (!valid_target(g, t, carrying)) continue;
                orbits.insert(orbit_of(t));
                pictures.insert(family == "flat" ? orbit_of(t) : std::max(key_of(t), key_of(apply(mirror_y, t))));
              }
      (carrying ? carry : crawl)[family] = {static_cast<int>(pictures.size()), static_cast<int>(orbits.size())};
    }
  using C = std::map<std::string, std::pair<int, int>>;
  EXPECT_EQ(crawl, (C{{"flat", {6, 6}},
                      {"convex edge", {20, 9}},
                      {"concave corner", {28, 17}},
                      {"step up", {39, 26}},
                      {"step down", {31, 18}},
                      {"gap", {25, 14}}}));
  EXPECT_EQ(carry, (C{{"flat", {8, 8}},
                      {"convex edge", {42, 24}},
                      {"concave corner", {85, 45}},
                      {"step up", {87, 45}},
                      {"step down", {47, 29}},
                      {"gap", {47, 29}}}));
}

// The screens on cases worked out by hand. The flat surface is clear: the arm stays above
// the plane. Flat (3,0) is dockable but has no straight approach (the arm is stretched).
// Across a gap one cell wide, the far wall's face has the near wall two positions in front
// (the approach pushes link 4 into it) and J4 lies on the near wall's face, so link 3's
// box, 0.4 wide, cuts into the wall whatever the pitch: no clear docked pose. A payload
// set on the flat surface and held by its top face docks head-on.
TEST(Reach, OperatingConditionScreensOnKnownCases) {
  const ArmModel arm;
  const auto find = [](const std::vector<OperatingCondition>& v, const RelativeSite& t) -> const OperatingCondition* {
    for (const OperatingCondition& c : v)
      if (c.target == t) return &c;
    return nullptr;
  };
  const std::vector<OperatingCondition> crawl = operating_conditions(arm, false);
  for (const OperatingCondition& c : crawl)
    if (c.geometry == "flat") {
      EXPECT_TRUE(c.docked_clear && c.approach_clear) << str(c.target);
      EXPECT_EQ(c.approach_reachable, !(c.target == RelativeSite{{3, 0, 0}, Dir::pz})) << str(c.target);
    }
  const OperatingCondition* far_wall = find(crawl, {{2, 0, 0}, Dir::nx});
  ASSERT_NE(far_wall, nullptr);
  EXPECT_EQ(far_wall->geometry, "gap");
  EXPECT_EQ(far_wall->size, 1);
  EXPECT_FALSE(far_wall->approach_clear);
  EXPECT_FALSE(far_wall->docked_clear);
  EXPECT_TRUE(far_wall->approach_reachable);

  const std::vector<OperatingCondition> carry = operating_conditions(arm, true);
  for (const RelativeSite& t : {RelativeSite{{1, 0, 1}, Dir::pz}, RelativeSite{{2, 0, 1}, Dir::pz},
                               RelativeSite{{1, 1, 1}, Dir::pz}, RelativeSite{{2, 1, 1}, Dir::pz},
                               RelativeSite{{2, 2, 1}, Dir::pz}}) {
    const OperatingCondition* c = find(carry, t);
    ASSERT_NE(c, nullptr) << str(t);
    EXPECT_EQ(c->geometry, "flat");
    EXPECT_TRUE(c->head_on);
    EXPECT_TRUE(c->docked_clear);
  }
}
