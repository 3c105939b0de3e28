// The collision layer (DESIGN §4, invariant 4): the world's broadphase and distances
// against brute force, the known traps of sweeping an arm (pure translation, rolls past
// π, grazing edges and corners, faces that only touch, a cell sliding into its slot, a
// joint path bowing off its chord, out and back along the same rows), the chord deviation
// bound as a law, and a seeded campaign of random motions over random lattices where the
// conservative sweep must find every contact a dense sampling finds (zero misses), with
// its false-positive rate measured.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <random>
#include <set>
#include <vector>

#include "../src/collision/box_sat.hpp"  // internal, FCL-free: checked here against the textbook
#include "cellsat/collision.hpp"
#include "support/args.hpp"

namespace {

using namespace cellsat;

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

const ArmModel kArm{};
constexpr double kHalf = 0.5 - kCellMargin;  // a shrunk cell's half side

// ---- independent geometry for the brute-force checks -------------------------------------

// Separating-axis test of two oriented boxes (centre and axes `pose`, half extents):
// the textbook 15 axes, written here so that FCL is checked against something else.
bool obb_overlap(const Eigen::Isometry3d& a, const Eigen::Vector3d& ha, const Eigen::Isometry3d& b,
                 const Eigen::Vector3d& hb) {
  const Eigen::Matrix3d A = a.linear(), B = b.linear();
  const Eigen::Vector3d d = b.translation() - a.translation();
  std::vector<Eigen::Vector3d> axes;
  for (int i = 0; i < 3; ++i) {
    axes.push_back(A.col(i));
    axes.push_back(B.col(i));
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d c = A.col(i).cross(B.col(j));
      if (c.norm() > 1e-9) axes.push_back(c.normalized());
    }
  }
  for (const Eigen::Vector3d& u : axes) {
    double ra = 0, rb = 0;
    for (int i = 0; i < 3; ++i) {
      ra += ha[i] * std::abs(A.col(i).dot(u));
      rb += hb[i] * std::abs(B.col(i).dot(u));
    }
    if (std::abs(d.dot(u)) > ra + rb) return false;
  }
  return true;
}

// The largest gap along the same 15 axes, normalized: positive when the boxes are apart.
double obb_gap(const Eigen::Isometry3d& a, const Eigen::Vector3d& ha, const Eigen::Isometry3d& b,
               const Eigen::Vector3d& hb) {
  const Eigen::Matrix3d A = a.linear(), B = b.linear();
  const Eigen::Vector3d d = b.translation() - a.translation();
  double gap = -INFINITY;
  const auto along = [&](const Eigen::Vector3d& u) {
    double ra = 0, rb = 0;
    for (int i = 0; i < 3; ++i) {
      ra += ha[i] * std::abs(A.col(i).dot(u));
      rb += hb[i] * std::abs(B.col(i).dot(u));
    }
    gap = std::max(gap, std::abs(d.dot(u)) - ra - rb);
  };
  for (int i = 0; i < 3; ++i) {
    along(A.col(i));
    along(B.col(i));
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d c = A.col(i).cross(B.col(j));
      if (c.norm() > 1e-9) along(c.normalized());
    }
  }
  return gap;
}

// Whether some triangle of `mesh` keeps a part inside the box (pose `box` in the mesh's
// frame, half extents h) when clipped to the box's six faces (Sutherland-Hodgman): an
// independent proof of a contact.
bool clipped_into_box(const Eigen::Isometry3d& box, const Eigen::Vector3d& h, const TriangleMesh& mesh) {
  const Eigen::Matrix3d Rt = box.linear().transpose();
  for (const auto& t : mesh.triangles) {
    std::vector<Eigen::Vector3d> poly;
    for (std::uint32_t i : t) poly.push_back(Rt * (mesh.vertices[i] - box.translation()));
    for (int axis = 0; axis < 3 && !poly.empty(); ++axis)
      for (double sign : {1.0, -1.0}) {
        std::vector<Eigen::Vector3d> kept;
        for (std::size_t i = 0; i < poly.size(); ++i) {
          const Eigen::Vector3d& a = poly[i];
          const Eigen::Vector3d& b = poly[(i + 1) % poly.size()];
          const double da = h[axis] - sign * a[axis], db = h[axis] - sign * b[axis];  // >= 0 inside
          if (da >= 0) kept.push_back(a);
          if ((da >= 0) != (db >= 0)) kept.push_back(a + (da / (da - db)) * (b - a));
        }
        poly = std::move(kept);
        if (poly.empty()) break;
      }
    if (!poly.empty()) return true;
  }
  return false;
}

// Distance between two axis-aligned boxes: exact, by the per-axis gaps.
double aabb_distance(const Eigen::Vector3d& ca, const Eigen::Vector3d& ha, const Eigen::Vector3d& cb,
                     const Eigen::Vector3d& hb) {
  return ((ca - cb).cwiseAbs() - ha - hb).cwiseMax(0.0).norm();
}

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

// A random connected lattice of `n` cells grown from the origin.
std::vector<Vec3i> random_lattice(std::mt19937_64& rng, int n) {
  std::vector<Vec3i> cells{{0, 0, 0}};
  std::set<Vec3i> taken{{0, 0, 0}};
  std::uniform_int_distribution<int> face(0, 5);
  while (static_cast<int>(cells.size()) < n) {
    const Vec3i from = cells[std::uniform_int_distribution<std::size_t>(0, cells.size() - 1)(rng)];
    const Vec3i p = step(from, kDirs[static_cast<std::size_t>(face(rng))]);
    if (taken.insert(p).second) cells.push_back(p);
  }
  return cells;
}

std::string name(std::size_t i) { return "c" + std::to_string(i); }

// ---- the world ---------------------------------------------------------------------------

// FINDINGS: FCL's default solver gives 3.162 for two unit boxes 4 apart; with GST_INDEP
// (which every request of the layer sets) the distance is exact: 3 plus the margins.
TEST(Collision, DistanceExactForUnitBoxesFourApart) {
  CollisionWorld world;
  world.add_cell("a", {0, 0, 0}, Rotation{});
  WorldCell nearest = kNoWorldCell;
  EXPECT_NEAR(world.distance_to_box(at(4, 0, 0), Eigen::Vector3d::Constant(0.5), &nearest), 3.0 + kCellMargin, 1e-9);
  EXPECT_EQ(nearest, 0u);
  EXPECT_NEAR(world.distance_to_box(at(4, 0, 0), Eigen::Vector3d::Constant(kHalf)), 3.0 + 2 * kCellMargin, 1e-9);
  // Diagonal too: corner to corner.
  EXPECT_NEAR(world.distance_to_box(at(4, 4, 4), Eigen::Vector3d::Constant(0.5)),
              std::sqrt(3.0) * (3.0 + kCellMargin), 1e-9);
}

// Faces that only touch do not count: a unit box against a cell's face is 0.01 away.
TEST(Collision, TouchingFacesAreNotContacts) {
  CollisionWorld world;
  world.add_cell("a", {0, 0, 0}, Rotation{});
  EXPECT_TRUE(world.cells_meeting_box(at(1, 0, 0), Eigen::Vector3d::Constant(0.5)).empty());
  EXPECT_NEAR(world.distance_to_box(at(1, 0, 0), Eigen::Vector3d::Constant(0.5)), kCellMargin, 1e-12);
  EXPECT_TRUE(world.cells_meeting_box(at(0.995, 0, 0), Eigen::Vector3d::Constant(0.5)).empty());  // 0.005 apart
  EXPECT_EQ(world.cells_meeting_box(at(0.985, 0, 0), Eigen::Vector3d::Constant(0.5)).size(), 1u);
}

// The broadphase finds exactly the cells a pairwise separating-axis test finds, over
// random lattices and random boxes, also after cells are removed, added and moved one at
// a time (the tree is updated incrementally, never rebuilt).
TEST(Collision, BroadphaseMatchesPairwiseBruteForce) {
  std::mt19937_64 rng(test_args::seed(11));
  const int cases = test_args::cases(kSanitized ? 40 : 200);
  std::uniform_real_distribution<double> u(-1, 1);
  int hits = 0;
  for (int k = 0; k < cases; ++k) {
    std::vector<Vec3i> cells = random_lattice(rng, 10 + k % 50);
    CollisionWorld world;
    std::vector<bool> live;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      world.add_cell(name(i), cells[i], Rotation::from_index(static_cast<int>(i % 24)));
      live.push_back(true);
    }
    for (int round = 0; round < 6; ++round) {
      // Change the world a little: remove, move or restore a cell.
      const auto i = std::uniform_int_distribution<std::size_t>(0, cells.size() - 1)(rng);
      const int what = std::uniform_int_distribution<int>(0, 2)(rng);
      if (what == 0 && live[i]) {
        ASSERT_TRUE(world.remove_cell(static_cast<WorldCell>(i)));
        live[i] = false;
      } else if (what == 1 && live[i]) {
        cells[i] = Vec3i{cells[i].x + 7, cells[i].y - 3, cells[i].z + 1};
        ASSERT_TRUE(world.move_cell(static_cast<WorldCell>(i), cells[i], Rotation{}));
      } else if (!live[i]) {
        ASSERT_TRUE(world.restore_cell(static_cast<WorldCell>(i), cells[i], Rotation{}));
        live[i] = true;
      }
      ASSERT_EQ(world.size(), static_cast<std::size_t>(std::count(live.begin(), live.end(), true)));
      for (int q = 0; q < 20; ++q) {
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
        const Vec3i c = cells[std::uniform_int_distribution<std::size_t>(0, cells.size() - 1)(rng)];
        pose.translation() = c.cast() + 1.5 * Eigen::Vector3d(u(rng), u(rng), u(rng));
        const Eigen::Vector3d half(0.05 + 0.6 * std::abs(u(rng)), 0.05 + 0.6 * std::abs(u(rng)),
                                   0.05 + 1.2 * std::abs(u(rng)));
        std::vector<WorldCell> want;
        for (std::size_t j = 0; j < cells.size(); ++j)
          if (live[j] && obb_overlap(pose, half, at(cells[j].x, cells[j].y, cells[j].z), Eigen::Vector3d::Constant(kHalf)))
            want.push_back(static_cast<WorldCell>(j));
        EXPECT_EQ(world.cells_meeting_box(pose, half), want) << "case " << k << " round " << round;
        hits += !want.empty();
      }
    }
  }
  EXPECT_GT(hits, cases);  // the queries do meet cells
}

// The sweep's box test (boxes_apart: the separating axes unnormalized, stopping at the
// first that parts the boxes; the sweep's box-against-cell and link-against-link checks)
// agrees with the textbook test above, which BroadphaseMatchesPairwiseBruteForce ties to
// FCL, on seeded random pairs near contact, half of them in lattice orientations whose
// parallel edges make cross products vanish; with a margin too (apart by more than it:
// the distance queries skip such pairs).
// Pairs within 1e-9 of the boundary are not judged: there either answer is right.
TEST(Collision, BoxSeparationMatchesTheTextbookTest) {
  std::mt19937_64 rng(test_args::seed(13));
  const int cases = test_args::cases(kSanitized ? 20000 : 200000);
  std::uniform_real_distribution<double> u(-1, 1);
  const auto rotation = [&](bool lattice) -> Eigen::Matrix3d {
    if (lattice) return Rotation::from_index(std::uniform_int_distribution<int>(0, 23)(rng)).matrix();
    return Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  };
  int apart = 0, meet = 0, judged = 0;
  for (int k = 0; k < cases; ++k) {
    Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = Eigen::Isometry3d::Identity();
    a.linear() = rotation(k % 2 == 0);
    b.linear() = rotation(k % 4 < 2);
    a.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d ha(0.05 + 0.6 * std::abs(u(rng)), 0.05 + 0.6 * std::abs(u(rng)), 0.05 + std::abs(u(rng)));
    const Eigen::Vector3d hb = k % 3 == 0 ? Eigen::Vector3d::Constant(kHalf)
                                          : Eigen::Vector3d(0.05 + std::abs(u(rng)), 0.05 + 0.6 * std::abs(u(rng)),
                                                            0.05 + 0.6 * std::abs(u(rng)));
    // Along a random direction, at about the distance where the boxes begin to touch.
    const Eigen::Vector3d dir = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    b.translation() = a.translation() + (0.6 * (ha.norm() + hb.norm()) + 0.5 * u(rng)) * dir;
    const double margin = k % 5 == 0 ? 0.01 * std::abs(u(rng)) : k % 5 == 1 ? 0.5 * std::abs(u(rng)) : 0.0;
    const double gap = obb_gap(a, ha, b, hb);
    if (std::abs(gap - margin) <= 1e-9) continue;
    ++judged;
    const bool want = gap > margin;
    EXPECT_EQ(boxes_apart(a, ha, b, hb, margin), want) << "case " << k << ": gap " << gap << ", margin " << margin;
    EXPECT_EQ(boxes_apart(b, hb, a, ha, margin), want) << "case " << k << " (swapped)";
    if (margin == 0) {
      EXPECT_EQ(!want, obb_overlap(a, ha, b, hb)) << "case " << k;
    }
    (want ? apart : meet) += 1;
  }
  EXPECT_GT(apart, judged / 10);  // both outcomes are exercised
  EXPECT_GT(meet, judged / 10);
}

// The sweep's box-against-mesh test (box_meets_triangles: each triangle against the box by
// its 13 separating axes) against two others, over seeded random boxes around a cell with
// each functional mesh (nozzle, antenna, panels) in random lattice orientations: clipping
// the triangles to the box (some part left) agrees on every pair, and FCL (the cell's cube
// or its mesh, CollisionWorld::cells_meeting_box) agrees with "the cube (the textbook test)
// or the mesh" except where FCL misses a contact, at most one pair in a thousand (3 of
// 300,000). A pair whose FCL answer flips when the box grows or shrinks by 1e-6 is at the
// boundary, where either answer is right, and is not judged.
TEST(Collision, BoxAgainstMeshMatchesFcl) {
  std::mt19937_64 rng(test_args::seed(14));
  const int cases = test_args::cases(kSanitized ? 2000 : 20000);
  std::uniform_real_distribution<double> u(-1, 1);
  const std::vector<std::shared_ptr<const TriangleMesh>> meshes = {
      std::make_shared<const TriangleMesh>(thruster_mesh()), std::make_shared<const TriangleMesh>(antenna_mesh()),
      std::make_shared<const TriangleMesh>(solar_panel_mesh())};
  int meet_mesh = 0, judged = 0, fcl_misses = 0;
  for (int k = 0; k < cases; ++k) {
    const TriangleMesh& mesh = *meshes[static_cast<std::size_t>(k % 3)];
    const Rotation r = Rotation::from_index(std::uniform_int_distribution<int>(0, 23)(rng));
    CollisionWorld world;
    world.add_cell("m", {0, 0, 0}, r, meshes[static_cast<std::size_t>(k % 3)]);
    Eigen::Isometry3d box = Eigen::Isometry3d::Identity();
    box.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    box.translation() = 0.9 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d half(0.02 + 0.2 * std::abs(u(rng)), 0.02 + 0.2 * std::abs(u(rng)),
                               0.02 + 0.4 * std::abs(u(rng)));
    const auto fcl_meets = [&](double scale) { return !world.cells_meeting_box(box, scale * half).empty(); };
    const bool fcl = fcl_meets(1.0);
    if (fcl_meets(1.0 + 1e-6) != fcl_meets(1.0 - 1e-6)) continue;
    ++judged;
    const Eigen::Isometry3d local = cell_pose({0, 0, 0}, r).inverse() * box;
    const bool on_mesh = box_meets_triangles(local, half, mesh.vertices, mesh.triangles, mesh.triangles.size());
    const bool on_cube = obb_overlap(box, half, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Constant(kHalf));
    EXPECT_EQ(on_mesh, clipped_into_box(local, half, mesh)) << "case " << k << ": mesh " << k % 3;
    if ((on_mesh || on_cube) != fcl) {
      // FCL's BVH test misses a few boxes that cross a panel's plate (3 of 300,000 such
      // pairs), which the clipping above confirms.
      EXPECT_TRUE(on_mesh && !fcl)
          << "case " << k << ": mesh " << k % 3 << ", on the mesh " << on_mesh << ", FCL " << fcl;
      ++fcl_misses;
    }
    meet_mesh += on_mesh && !on_cube;
  }
  EXPECT_GT(meet_mesh, judged / 50);  // boxes that meet the mesh alone are exercised (3 % of them)
  EXPECT_LT(fcl_misses, judged / 1000 + 1);
  std::printf("[ campaign ] box against mesh: %d judged, %d meet the mesh alone, %d contacts FCL missed\n", judged,
              meet_mesh, fcl_misses);
}

// Distances against brute force: axis-aligned query boxes, whose distance to a cell is the
// norm of the per-axis gaps (exact), over random lattices.
TEST(Collision, DistanceMatchesBruteForce) {
  std::mt19937_64 rng(test_args::seed(12));
  const int cases = test_args::cases(kSanitized ? 20 : 100);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < cases; ++k) {
    const std::vector<Vec3i> cells = random_lattice(rng, 5 + k % 40);
    CollisionWorld world;
    for (std::size_t i = 0; i < cells.size(); ++i) world.add_cell(name(i), cells[i], Rotation{});
    for (int q = 0; q < 20; ++q) {
      const Eigen::Vector3d c = cells[0].cast() + 4.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      const Eigen::Vector3d half(0.05 + 0.5 * std::abs(u(rng)), 0.05 + 0.5 * std::abs(u(rng)), 0.05 + std::abs(u(rng)));
      double want = std::numeric_limits<double>::infinity();
      for (const Vec3i& p : cells) want = std::min(want, aabb_distance(c, half, p.cast(), Eigen::Vector3d::Constant(kHalf)));
      const Eigen::Isometry3d pose = at(c.x(), c.y(), c.z());
      EXPECT_NEAR(world.distance_to_box(pose, half), want, 1e-7) << "case " << k;
    }
  }
}

// ---- motions -------------------------------------------------------------------------------

JointTrajectory rows_through(const std::vector<Joints>& q) {
  JointTrajectory tr;
  for (std::size_t i = 0; i < q.size(); ++i) {
    tr.t.push_back(0.1 * static_cast<double>(i));
    tr.q.push_back(q[i]);
  }
  return tr;
}

Joints joints(double a, double b, double c, double d, double e) { return (Joints() << a, b, c, d, e).finished(); }

// The dense brute force: `per_segment` samples of each segment of the joint-linear
// interpolation (both ends included), each an un-inflated boolean check of the pose.
// Returns the fractional row index of the first contact, or -1.
double dense_first_contact(const CollisionWorld& world, const ArmMotion& m, int per_segment,
                           std::string* what = nullptr) {
  const auto& q = m.rows->q;
  for (std::size_t r = 0; r + 1 < q.size(); ++r)
    for (int s = 0; s <= per_segment; ++s) {
      if (s == per_segment && r + 2 < q.size()) continue;  // the next segment's first sample
      const double f = double(s) / per_segment;
      if (auto c = check_pose(world, m, q[r] + f * (q[r + 1] - q[r]))) {
        if (what) *what = c->what;
        return static_cast<double>(r) + f;
      }
    }
  if (q.size() == 1 && check_pose(world, m, q[0])) return 0;
  return -1;
}

ArmMotion motion_of(const JointTrajectory& tr, const Eigen::Isometry3d& base, std::vector<CarriedCell> load = {}) {
  ArmMotion m;
  m.arm = &kArm;
  m.base_frame = base;
  m.rows = &tr;
  m.load = std::move(load);
  return m;
}

CarriedCell held(const std::string& id, Eigen::Vector3d centre_in_end = Eigen::Vector3d(0, 0, 0.5),
                 std::shared_ptr<const TriangleMesh> mesh = {}) {
  CarriedCell c;
  c.id = id;
  c.in_end = at(centre_in_end.x(), centre_in_end.y(), centre_in_end.z());
  c.mesh = std::move(mesh);
  return c;
}

// Grazing an edge: θ2 alone swings links 2-4 (straight, 4.0 from J2) past a cell's edge
// that lies parallel to the pitch axis at radius R + g from it, R the radius of the tip
// box's far corners. The sweep's nearest approach is exactly g, between two rows 70°
// apart. g = +0.002: free (and the bisection must get there); g = -0.002: a contact.
// The corner variant puts the cell's corner, not the middle of its edge, on the arc.
void graze(double g, double x_shift, bool expect_contact) {
  const double R = std::hypot(4.0, 0.2);
  CollisionWorld world;
  world.add_cell("e", {0, 0, 0}, Rotation{});
  // The cell's edge at y = z = -kHalf; J2 on the 45° diagonal below it.
  const double off = (R + g) / std::sqrt(2.0);
  const Eigen::Vector3d j2(x_shift, -kHalf - off, -kHalf - off);
  const Eigen::Isometry3d base = at(j2.x(), j2.y(), j2.z() - kArm.link_lengths[0]);
  // Link direction after Rx(θ2) is (0, -sin θ2, cos θ2): towards +y+z at θ2 = -45°.
  const JointTrajectory tr = rows_through({joints(0, deg(-80), 0, 0, 0), joints(0, deg(-10), 0, 0, 0)});
  const ArmMotion m = motion_of(tr, base);
  const SweepResult r = check_sweep(world, m);
  EXPECT_EQ(!r.free(), expect_contact) << (r.contact ? r.contact->what : "free") << " g = " << g;
  EXPECT_EQ(dense_first_contact(world, m, 20000) >= 0, expect_contact) << "the dense check disagrees: g = " << g;
  if (r.contact) {
    EXPECT_EQ(r.contact->what, "link 4 meets cell 'e'");
  }
}

TEST(Collision, TrapGrazingAnEdge) {
  graze(+0.002, 0.0, false);
  graze(-0.002, 0.0, true);
}

TEST(Collision, TrapGrazingACorner) {
  // The cell spans x in [-0.49, 0.49]; the links x in [shift - 0.2, shift + 0.2]: the
  // cell's corner edge ends inside the swept width.
  graze(+0.002, 0.6, false);
  graze(-0.002, 0.6, true);
}

// A roll of more than 180°: θ1 from -150° to +150° goes the long way, through 0, as the
// joint-linear interpolation does (a screw motion between the end poses would take the
// short way, through 180°, and miss it). A cell at the θ1 = 0 side is hit between two
// rows; a cell on the 180° side is not.
TEST(Collision, TrapRollPastPi) {
  // Links 2-4 horizontal along -y at θ1 = 0 (θ2 = 90°), 1.0 above the base.
  const JointTrajectory tr = rows_through({joints(deg(-150), deg(90), 0, 0, 0), joints(deg(150), deg(90), 0, 0, 0)});
  {
    CollisionWorld world;
    world.add_cell("near0", {0, -3, 1}, Rotation{});
    const ArmMotion m = motion_of(tr, Eigen::Isometry3d::Identity());
    EXPECT_FALSE(check_pose(world, m, tr.q[0]));
    EXPECT_FALSE(check_pose(world, m, tr.q[1]));
    EXPECT_GE(dense_first_contact(world, m, 2000), 0.0);
    const SweepResult r = check_sweep(world, m);
    ASSERT_FALSE(r.free());
    EXPECT_NEAR(r.contact->param, 0.5, 0.1);  // near θ1 = 0
  }
  {
    CollisionWorld world;
    world.add_cell("near180", {0, 3, 1}, Rotation{});  // in the 20° the motion does not sweep
    const ArmMotion m = motion_of(tr, Eigen::Isometry3d::Identity());
    EXPECT_LT(dense_first_contact(world, m, 2000), 0.0);
    EXPECT_TRUE(check_sweep(world, m).free());
  }
  // θ5 past π with a group whose second cell sits off the z_E axis (and higher, so that
  // only it can reach the obstacles): it sweeps a circle around the end the long way.
  {
    const JointTrajectory tr5 = rows_through({joints(0, 0, 0, 0, deg(-170)), joints(0, 0, 0, 0, deg(170))});
    // E at (0, 0, 5) pointing up (z_E = +z); the group: (0, 0, 0.5) and (1, 0, 1.5) in E.
    const std::vector<CarriedCell> group{held("g0"), held("g1", {1, 0, 1.5})};
    CollisionWorld side;
    side.add_cell("side", {-1, 0, 7}, Rotation{});  // where the far cell is at θ5 = ±π
    EXPECT_TRUE(check_pose(side, motion_of(tr5, Eigen::Isometry3d::Identity(), group), tr5.q[0]));
    CollisionWorld front;
    front.add_cell("front", {1, 0, 7}, Rotation{});  // where it is at θ5 = 0
    const ArmMotion mf = motion_of(tr5, Eigen::Isometry3d::Identity(), group);
    EXPECT_FALSE(check_pose(front, mf, tr5.q[0]));
    EXPECT_FALSE(check_pose(front, mf, tr5.q[1]));
    const double dense = dense_first_contact(front, mf, 2000);
    EXPECT_GT(dense, 0.0);
    EXPECT_LT(dense, 0.5);  // before θ5 = 0, on the way through it
    const SweepResult r = check_sweep(front, mf);
    ASSERT_FALSE(r.free());
    EXPECT_EQ(r.contact->what, "carried cell 'g1' meets cell 'front'");
    EXPECT_NEAR(r.contact->param, dense, 0.01);
  }
}

// Rows along a straight line of the end E (orientation fixed) by the library's IK, the
// solution nearest the previous row each time.
std::vector<Joints> straight_line(const Eigen::Isometry3d& from, const Eigen::Vector3d& to, int rows) {
  std::vector<Joints> out;
  for (int i = 0; i <= rows; ++i) {
    Eigen::Isometry3d e = from;
    e.translation() = from.translation() + (to - from.translation()) * (double(i) / rows);
    const IkSolutions s = inverse(kArm, e, 1e-7);
    EXPECT_GT(s.count, 0) << "row " << i << " unreachable";
    if (s.count == 0) return out;
    Joints best = s.q[0];
    for (const Joints& q : s) {
      if (out.empty() ? forward(kArm, q).points[2].z() > forward(kArm, best).points[2].z()  // elbow up
                      : (q - out.back()).norm() < (best - out.back()).norm())
        best = q;
    }
    out.push_back(best);
  }
  return out;
}

// A carried cell sliding down into its slot between two neighbours (the dock phase): the
// shrunk cells are 0.02 apart all the way, so no contact; shifted sideways by 0.025 the
// payload overlaps a neighbour by 0.005 and it is a contact.
void slide(double shift, bool expect_contact) {
  CollisionWorld world;
  for (int x = 0; x <= 3; ++x) world.add_cell("b" + std::to_string(x), {x, 0, 0}, Rotation{});
  world.add_cell("left", {1, 0, 1}, Rotation{});
  world.add_cell("right", {3, 0, 1}, Rotation{});
  const Eigen::Isometry3d B = site_frame({0, 0, 0}, Dir::pz);
  // E held on the payload's top face: z_E = -z, payload centre at E + 0.5 z_E.
  Eigen::Isometry3d end = Eigen::Isometry3d::Identity();
  end.linear() = Rotation::from_axes(Dir::nz, Dir::px)->matrix();
  end.translation() = B.inverse() * Eigen::Vector3d(2 + shift, 0, 1.7);
  const JointTrajectory tr = rows_through(straight_line(end, B.inverse() * Eigen::Vector3d(2 + shift, 0, 1.5), 10));
  ArmMotion m = motion_of(tr, B, {held("p")});
  m.base_cell = 0;
  const SweepResult r = check_sweep(world, m);
  EXPECT_EQ(!r.free(), expect_contact) << (r.contact ? r.contact->what : "free") << " shift " << shift;
  EXPECT_EQ(dense_first_contact(world, m, 200) >= 0, expect_contact);
  if (r.contact) {
    EXPECT_EQ(r.contact->what, "carried cell 'p' meets cell 'right'");
  }
}

TEST(Collision, TrapCellSlidingIntoPlace) {
  slide(0.0, false);
  slide(0.025, true);
}

// Pure translation of a carried cell (the screw-motion trap of FCL's continuous
// collision): the held cell translates along y past a wall, by IK rows along the line, and
// the same with only the first and last rows. It touches nothing at those two rows.
TEST(Collision, TrapPureTranslationOfACarriedCell) {
  const Eigen::Isometry3d B = site_frame({0, 0, 0}, Dir::pz);
  Eigen::Isometry3d end = Eigen::Isometry3d::Identity();
  end.linear() = Rotation::from_axes(Dir::nz, Dir::px)->matrix();
  end.translation() = B.inverse() * Eigen::Vector3d(1.5, -1.1, 1.2);
  const std::vector<Joints> line = straight_line(end, B.inverse() * Eigen::Vector3d(1.5, 1.1, 1.2), 64);
  ASSERT_EQ(line.size(), 65u);
  const JointTrajectory sparse = rows_through({line.front(), line.back()});
  const JointTrajectory dense = rows_through(line);
  CollisionWorld world;
  world.add_cell("base", {0, 0, 0}, Rotation{});
  world.add_cell("wall", {2, 0, 0}, Rotation{});  // the payload (x in [1.01, 1.99], z in [0.21, 1.19]) passes it
  for (const JointTrajectory* tr : {&sparse, &dense}) {
    ArmMotion m = motion_of(*tr, B, {held("p")});
    m.base_cell = 0;
    EXPECT_FALSE(check_pose(world, m, tr->q.front()));
    EXPECT_FALSE(check_pose(world, m, tr->q.back()));
    EXPECT_GE(dense_first_contact(world, m, 4000 / static_cast<int>(tr->q.size())), 0.0);
    const SweepResult r = check_sweep(world, m);
    ASSERT_FALSE(r.free()) << tr->q.size() << " rows";
    EXPECT_EQ(r.contact->what, "carried cell 'p' meets cell 'wall'");
  }
}

// The chord hull's trap: a carried cell moved along a straight line with only its two end
// rows. Its orientation is the same at both, so the hull of its two end boxes is the box
// swept along the chord, and the joint interpolation bows away from the chord (by 0.09
// here). A cell on the bow's side, `gap` from the bow's peak: at gap -0.04 it is clear of
// the chord's box by 0.05 and only the deviation term keeps the hull from calling the
// motion free (without it this test fails); at +0.01 it is free.
void bow(double gap, bool expect_contact) {
  const Eigen::Isometry3d B = site_frame({0, 0, 0}, Dir::pz), Binv = B.inverse();
  Eigen::Isometry3d end = Eigen::Isometry3d::Identity();
  end.linear() = Rotation::from_axes(Dir::nz, Dir::px)->matrix();
  const CarriedCell payload = held("p");
  // The payload's centre in the world between two joint rows, at fraction f.
  auto centre = [&](const Joints& a, const Joints& b, double f) {
    return Eigen::Vector3d(B * (forward(kArm, a + f * (b - a)).end * payload.in_end).translation());
  };
  // The line: the payload's centre along y from -0.6 to 0.6 at x = X, z = 1 (level 1).
  // The joint path bows outwards, away from the base axis (+x at y = 0).
  double X = 2.0, sag = 0;
  std::vector<Joints> line;
  for (int iter = 0; iter < 8; ++iter) {
    end.translation() = Binv * Eigen::Vector3d(X, -0.6, 1.5);
    line = straight_line(end, Binv * Eigen::Vector3d(X, 0.6, 1.5), 1);
    ASSERT_EQ(line.size(), 2u);
    const Eigen::Vector3d chord = 0.5 * (centre(line[0], line[1], 0) + centre(line[0], line[1], 1));
    const Eigen::Vector3d dev = centre(line[0], line[1], 0.5) - chord;
    sag = dev.x();
    ASSERT_GT(sag, 0.05) << dev.transpose();
    // Cell (3, 0, 1)'s shrunk face x = 2.51 `gap` beyond the bowed path's face X + sag + 0.49.
    X = 3 - 0.98 - sag - gap;
  }
  CollisionWorld world;
  world.add_cell("base", {0, 0, 0}, Rotation{});
  world.add_cell("beside", {3, 0, 1}, Rotation{});
  const JointTrajectory tr = rows_through(line);
  ArmMotion m = motion_of(tr, B, {payload});
  m.base_cell = 0;
  EXPECT_FALSE(check_pose(world, m, tr.q.front()));
  EXPECT_FALSE(check_pose(world, m, tr.q.back()));
  const double dense = dense_first_contact(world, m, 4000);
  const SweepResult r = check_sweep(world, m);
  EXPECT_EQ(dense >= 0, expect_contact);
  EXPECT_EQ(!r.free(), expect_contact) << (r.contact ? r.contact->what : "free");
}

TEST(Collision, TrapChordBowsIntoACell) {
  bow(-0.04, true);
  bow(0.01, false);
}

// Out and back: a carried cell pushed 0.6 along y into a cell's place and back along the
// same rows, so the first and last rows are the same pose, clear of the cell by 0.02.
// Every row between counts, not only a stretch's ends (a hull of the end poses alone
// would call this free).
TEST(Collision, TrapOutAndBack) {
  const Eigen::Isometry3d B = site_frame({0, 0, 0}, Dir::pz), Binv = B.inverse();
  Eigen::Isometry3d end = Eigen::Isometry3d::Identity();
  end.linear() = Rotation::from_axes(Dir::nz, Dir::px)->matrix();
  end.translation() = Binv * Eigen::Vector3d(2, 0, 1.5);
  std::vector<Joints> rows = straight_line(end, Binv * Eigen::Vector3d(2, 0.6, 1.5), 12);
  ASSERT_EQ(rows.size(), 13u);
  for (int i = 11; i >= 0; --i) rows.push_back(rows[static_cast<std::size_t>(i)]);
  CollisionWorld world;
  world.add_cell("base", {0, 0, 0}, Rotation{});
  world.add_cell("ahead", {2, 1, 1}, Rotation{});
  const JointTrajectory tr = rows_through(rows);
  ArmMotion m = motion_of(tr, B, {held("p")});
  m.base_cell = 0;
  EXPECT_FALSE(check_pose(world, m, tr.q.front()));
  EXPECT_GE(dense_first_contact(world, m, 20), 0.0);
  const SweepResult r = check_sweep(world, m);
  ASSERT_FALSE(r.free());
  EXPECT_EQ(r.contact->what, "carried cell 'p' meets cell 'ahead'");
}

// Faces that only touch: link 2 lying flat on top of a row of cells (its bottom face on
// their top faces) and turning about θ1 is no contact; 0.015 lower it overlaps the shrunk
// cells by 0.005 and is one.
TEST(Collision, TrapFacesThatOnlyTouch) {
  for (double drop : {0.0, 0.015}) {
    CollisionWorld world;
    for (int y = -4; y <= 4; ++y)
      for (int x = -4; x <= 4; ++x)
        if (std::hypot(x, y) > 1.2) world.add_cell("f" + std::to_string(x) + "_" + std::to_string(y), {x, y, 0}, Rotation{});
    // No cell near link 1; links 2-4 horizontal at θ2 = 90°, their bottom faces 1.0 - 0.2
    // above the base frame: on the cells' top faces (z = 0.5).
    const Eigen::Isometry3d base = at(0, 0, 0.5 + 0.2 - 1.0 - drop);
    const JointTrajectory tr = rows_through({joints(0, deg(90), 0, 0, 0), joints(deg(20), deg(90), 0, 0, 0)});
    const ArmMotion m = motion_of(tr, base);
    const SweepResult r = check_sweep(world, m);
    EXPECT_EQ(r.free(), drop == 0.0) << (r.contact ? r.contact->what : "free");
    EXPECT_EQ(dense_first_contact(world, m, 400) < 0, drop == 0.0);
  }
}

// Self collisions: link 4 folded back onto link 1 meets it; a straight arm has none; a
// carried cell meeting link 2 when the arm folds; the payload is never in contact with
// link 4 (they meet only at the grip face, 0.01 apart), whatever θ5 does.
TEST(Collision, SelfCollisions) {
  CollisionWorld world;
  const JointTrajectory fold = rows_through({joints(0, 0, 0, 0, 0), joints(0, 0, deg(150), deg(150), 0)});
  const ArmMotion m = motion_of(fold, Eigen::Isometry3d::Identity());
  EXPECT_FALSE(check_pose(world, m, fold.q[0]));
  const SweepResult r = check_sweep(world, m);
  ASSERT_FALSE(r.free());
  EXPECT_EQ(r.contact->kind, Contact::Kind::link_link);
  EXPECT_GE(dense_first_contact(world, m, 2000), 0.0);
  const JointTrajectory spin = rows_through({joints(0, deg(30), deg(40), 0, -3.1), joints(0, deg(30), deg(40), 0, 3.1)});
  EXPECT_TRUE(check_sweep(world, motion_of(spin, Eigen::Isometry3d::Identity(), {held("p")})).free());
}

// ---- the campaigns -------------------------------------------------------------------------

// The largest displacement of a link-box corner or a carried-cube corner between two joint
// vectors (exact for rigid convex bodies: displacement is convex in the point).
double max_travel(const Joints& a, const Joints& b, const std::vector<CarriedCell>& load) {
  const ArmPose pa = forward(kArm, a), pb = forward(kArm, b);
  double worst = 0;
  for (int k = 0; k < 4; ++k) {
    const auto ca = link_corners(kArm, pa, k), cb = link_corners(kArm, pb, k);
    for (std::size_t i = 0; i < 8; ++i) worst = std::max(worst, (ca[i] - cb[i]).norm());
  }
  for (const CarriedCell& c : load)
    for (double x : {-0.5, 0.5})
      for (double y : {-0.5, 0.5})
        for (double z : {-0.5, 0.5}) {
          const Eigen::Vector3d v(x, y, z);
          worst = std::max(worst, ((pa.end * c.in_end) * v - (pb.end * c.in_end) * v).norm());
        }
  return worst;
}

struct Campaign {
  int motions = 0, contacts = 0, misses = 0, late = 0, false_positives = 0, free_dense = 0;
  std::size_t checks = 0, rows = 0;
  int clearances = 0;                                  // free motions whose two clearances were compared
  std::size_t queries_every_row = 0, queries_least = 0;  // their distance queries
};

// One random motion over a random lattice: a base site on the lattice (its front position
// empty), a random start, a random joint step of up to `span` rad a joint, sometimes a
// payload of one or two cells, sometimes with a thruster's nozzle, some cells with
// nozzles. `dense_rows`: rows as a plan has them (no point moves more than 0.05 between
// rows); else 1 to 4 long segments. The dense check samples each segment `per_segment`
// times; every contact it finds must be found by check_sweep.
void random_motion(std::mt19937_64& rng, const std::shared_ptr<const TriangleMesh>& nozzle, bool dense_rows,
                   double span, int per_segment, int k, Campaign& c) {
  std::uniform_real_distribution<double> u(0, 1);
  const std::vector<Vec3i> cells = random_lattice(rng, 6 + static_cast<int>(u(rng) * 40));
  CollisionWorld world;
  world.cache_mesh(nozzle);
  std::set<Vec3i> taken(cells.begin(), cells.end());
  for (std::size_t i = 0; i < cells.size(); ++i)
    world.add_cell(name(i), cells[i], Rotation::from_index(static_cast<int>(rng() % 24)), u(rng) < 0.15 ? nozzle : nullptr);
  std::size_t bi = 0;
  Dir face = Dir::pz;
  for (int tries = 0; tries < 100; ++tries) {
    bi = static_cast<std::size_t>(rng() % cells.size());
    face = kDirs[static_cast<std::size_t>(rng() % 6)];
    if (!taken.count(step(cells[bi], face))) break;
  }
  std::vector<CarriedCell> load;
  const double lp = u(rng);
  if (lp < 0.45) load.push_back(held("p0", {0, 0, 0.5}, u(rng) < 0.3 ? nozzle : nullptr));
  if (lp < 0.15) load.push_back(held("p1", {1, 0, u(rng) < 0.5 ? 1.5 : 0.5}));
  Joints a, b;
  for (int j = 0; j < 5; ++j) {
    a[j] = kArm.lower[j] + u(rng) * (kArm.upper[j] - kArm.lower[j]);
    b[j] = std::clamp(a[j] + span * (2 * u(rng) - 1), kArm.lower[j], kArm.upper[j]);
  }
  int segments = 1 + static_cast<int>(u(rng) * 4);
  if (dense_rows)
    while (max_travel(a, a + (b - a) / segments, load) > 0.05) segments = segments * 3 / 2 + 1;
  std::vector<Joints> q;
  for (int s = 0; s <= segments; ++s) q.push_back(a + (b - a) * (double(s) / segments));
  const JointTrajectory tr = rows_through(q);
  ArmMotion m = motion_of(tr, site_frame(cells[bi], face), load);
  m.base_cell = static_cast<WorldCell>(bi);

  const SweepResult r = check_sweep(world, m);
  // Whichever body leads (SweepOptions::lead_body), the same contact: the earliest, ties to
  // the usual order. Only the work differs.
  for (int lead = 0; lead < 4 + static_cast<int>(load.size()); ++lead) {
    SweepOptions o;
    o.lead_body = lead;
    const SweepResult again = check_sweep(world, m, o);
    ASSERT_EQ(again.free(), r.free()) << "case " << k << ", lead " << lead;
    if (r.free()) continue;
    EXPECT_EQ(again.contact->param, r.contact->param) << "case " << k << ", lead " << lead;
    EXPECT_EQ(again.contact->what, r.contact->what) << "case " << k << ", lead " << lead;
    EXPECT_EQ(again.contact_body, r.contact_body) << "case " << k << ", lead " << lead;
  }
  const double dense = dense_first_contact(world, m, per_segment);
  ++c.motions;
  c.checks += r.checks;
  c.rows += q.size();
  if (dense >= 0) {
    ++c.contacts;
    if (r.free()) {
      ++c.misses;
      ADD_FAILURE() << "case " << k << ": the dense check finds a contact at row " << dense
                    << " that check_sweep misses";
    } else if (r.contact->row > static_cast<std::size_t>(dense) + 1) {
      ++c.late;
      ADD_FAILURE() << "case " << k << ": the first contact is reported at row " << r.contact->row
                    << ", the dense check finds one at " << dense;
    }
  } else {
    ++c.free_dense;
    if (!r.free()) ++c.false_positives;
  }
  // The clearance measured only where it can be least (ClearanceMeasure::least_only) is
  // the one measured at every row, bit for bit, reached at the same row by the same body,
  // and its lower bound stays below it: a distance changes no faster than its body moves.
  if (dense_rows && r.free()) {
    const Clearance every = motion_clearance(world, m), least = motion_clearance(world, m, ClearanceMeasure::least_only);
    EXPECT_EQ(std::memcmp(&every.rows_min, &least.rows_min, sizeof(double)), 0)
        << "case " << k << ": " << every.rows_min << " vs " << least.rows_min;
    EXPECT_EQ(every.row, least.row) << "case " << k;
    EXPECT_EQ(every.what, least.what) << "case " << k;
    EXPECT_LE(least.lower_bound, every.lower_bound) << "case " << k;
    EXPECT_LE(least.queries, every.queries) << "case " << k;
    ++c.clearances;
    c.queries_every_row += every.queries;
    c.queries_least += least.queries;
  }
}

void report(const char* what, const Campaign& c) {
  std::printf("[ campaign ] %s: %d motions (%.1f rows each), %d with a dense contact, %d misses; %d of %d "
              "dense-free motions reported in contact (false-positive rate %.2f%%); %.1f checks a motion\n",
              what, c.motions, c.motions ? double(c.rows) / c.motions : 0.0, c.contacts, c.misses,
              c.false_positives, c.free_dense, c.free_dense ? 100.0 * c.false_positives / c.free_dense : 0.0,
              c.motions ? double(c.checks) / c.motions : 0.0);
}

// Rows as plans have them, the dense check 20 times finer than the rows: zero misses.
TEST(Collision, SweepNeverMissesADenseContact) {
  std::mt19937_64 rng(test_args::seed(2024));
  const int cases = test_args::cases(kSanitized ? 500 : 2000);
  const auto nozzle = std::make_shared<const TriangleMesh>(thruster_mesh());
  Campaign c;
  for (int k = 0; k < cases; ++k) random_motion(rng, nozzle, true, 0.5, 20, k, c);
  report("dense rows, 20 samples a segment", c);
  std::printf("[ campaign ] clearance of %d free motions: %zu distance queries at every row, %zu where the least "
              "can be\n", c.clearances, c.queries_every_row, c.queries_least);
  EXPECT_GT(c.clearances, cases / 10);
  EXPECT_EQ(c.misses, 0);
  EXPECT_EQ(c.late, 0);
  EXPECT_GT(c.contacts, cases / 10);  // the campaign does exercise contacts
  EXPECT_GT(c.free_dense, cases / 10);
}

// Sparse rows (1 to 4 segments of up to 1.2 rad a joint), so the bisection does the work,
// against 400 samples a segment: zero misses.
TEST(Collision, SweepNeverMissesADenseContactOnSparseRows) {
  std::mt19937_64 rng(test_args::seed(4048));
  const int cases = test_args::cases(kSanitized ? 100 : 400);
  const auto nozzle = std::make_shared<const TriangleMesh>(thruster_mesh());
  Campaign c;
  for (int k = 0; k < cases; ++k) random_motion(rng, nozzle, false, 1.2, 400, k, c);
  report("sparse rows, 400 samples a segment", c);
  EXPECT_EQ(c.misses, 0);
  EXPECT_GT(c.contacts, cases / 10);
}

// The chord deviation bound as a law (docs/collision.md §2): on seeded random joint
// segments (from 0.01 to 1.5 rad a joint, some with a single joint or a few moving), with
// and without payloads, no point of a body ever strays farther from its chord than the
// bound, in frame B and in every link's frame (the self checks' frame). The points are
// the bodies' corners and mesh vertices (the deviation is affine in the body point, so its
// norm peaks at a vertex of the hull) and random points inside, at 200 fractions.
TEST(Collision, ChordDeviationBoundHolds) {
  std::mt19937_64 rng(test_args::seed(77));
  std::uniform_real_distribution<double> u(0, 1);
  const int cases = test_args::cases(kSanitized ? 200 : 2000);
  const auto nozzle = std::make_shared<const TriangleMesh>(thruster_mesh());
  constexpr int kSamples = 200;
  const double hw = 0.5 * kArm.link_width;
  double worst_ratio = 0;  // the largest deviation seen over its bound
  int exceeded = 0;
  for (int k = 0; k < cases; ++k) {
    std::vector<CarriedCell> load;
    const double lp = u(rng);
    if (lp < 0.5) load.push_back(held("p0", {0, 0, 0.5}, u(rng) < 0.4 ? nozzle : nullptr));
    if (lp < 0.2) load.push_back(held("p1", {1, 0, u(rng) < 0.5 ? 1.5 : 0.5}));
    const double span = std::exp(std::log(0.01) + u(rng) * (std::log(1.5) - std::log(0.01)));
    const int moving = static_cast<int>(rng() % 4);  // 0: all joints; else 1 to 3 of them
    Joints a, b;
    for (int j = 0; j < 5; ++j) {
      a[j] = kArm.lower[j] + u(rng) * (kArm.upper[j] - kArm.lower[j]);
      const bool moves = moving == 0 || rng() % 5 < static_cast<unsigned>(moving);
      b[j] = a[j] + (moves ? span * (2 * u(rng) - 1) : 0.0);
    }
    // Body-local points: link k in its link frame, carried cells in E's frame.
    std::array<std::vector<Eigen::Vector3d>, 5> pts;
    for (int l = 0; l < 4; ++l) {
      const double len = kArm.link_lengths[static_cast<std::size_t>(l)];
      for (double x : {-hw, hw})
        for (double y : {-hw, hw})
          for (double z : {0.0, len}) pts[static_cast<std::size_t>(l)].emplace_back(x, y, z);
      for (int i = 0; i < 4; ++i) pts[static_cast<std::size_t>(l)].emplace_back(hw * (2 * u(rng) - 1), hw * (2 * u(rng) - 1), len * u(rng));
    }
    for (const CarriedCell& c : load) {
      for (double x : {-0.5, 0.5})
        for (double y : {-0.5, 0.5})
          for (double z : {-0.5, 0.5}) pts[4].push_back(c.in_end * Eigen::Vector3d(x, y, z));
      if (c.mesh)
        for (const Eigen::Vector3d& v : c.mesh->vertices) pts[4].push_back(c.in_end * v);
    }
    for (int frame = -1; frame < 4; ++frame) {
      const auto bound = chord_deviation_bounds(kArm, load, a, b, frame);
      auto place = [&](const ArmPose& p, int body, const Eigen::Vector3d& x) {
        const Eigen::Vector3d w = body < 4 ? Eigen::Vector3d(p.link_frames[static_cast<std::size_t>(body)] * x)
                                           : Eigen::Vector3d(p.end * x);
        return frame < 0 ? w : Eigen::Vector3d(p.link_frames[static_cast<std::size_t>(frame)].inverse() * w);
      };
      const ArmPose pa = forward(kArm, a), pb = forward(kArm, b);
      std::array<double, 5> seen{};
      for (int s = 1; s < kSamples; ++s) {
        const double f = double(s) / kSamples;
        const ArmPose pf = forward(kArm, a + f * (b - a));
        for (int body = frame + 1; body < 5; ++body)
          for (const Eigen::Vector3d& x : pts[static_cast<std::size_t>(body)]) {
            const Eigen::Vector3d chord = (1 - f) * place(pa, body, x) + f * place(pb, body, x);
            seen[static_cast<std::size_t>(body)] = std::max(seen[static_cast<std::size_t>(body)], (place(pf, body, x) - chord).norm());
          }
      }
      for (int body = frame + 1; body < 5; ++body) {
        const auto i = static_cast<std::size_t>(body);
        if (pts[i].empty()) continue;
        if (seen[i] > bound[i] + 1e-12) {
          ++exceeded;
          ADD_FAILURE() << "case " << k << ", frame " << frame << ", body " << body << ": deviation " << seen[i]
                        << " exceeds the bound " << bound[i];
        }
        if (bound[i] > 1e-12) worst_ratio = std::max(worst_ratio, seen[i] / bound[i]);
      }
    }
  }
  std::printf("[ law ] chord deviation: %d segments, %d bounds exceeded; the largest deviation seen is %.4f of its "
              "bound\n", cases, exceeded, worst_ratio);
  EXPECT_EQ(exceeded, 0);
}

// ---- clearance -------------------------------------------------------------------------------

// The clearance over the transfer rows against brute force: rows whose joints are
// multiples of 90° keep every link box axis-aligned, so each body's distance to each cell
// is exact by the per-axis gaps; the least over rows and bodies (link 1 not against the
// base cell) must match, and the lower bound must not exceed it.
TEST(Collision, ClearanceMatchesBruteForce) {
  std::mt19937_64 rng(test_args::seed(31));
  const int cases = test_args::cases(kSanitized ? 20 : 100);
  const double hw = 0.5 * kArm.link_width;
  int compared = 0;
  for (int k = 0; k < cases; ++k) {
    const std::vector<Vec3i> cells = random_lattice(rng, 6 + k % 30);
    std::set<Vec3i> taken(cells.begin(), cells.end());
    CollisionWorld world;
    for (std::size_t i = 0; i < cells.size(); ++i) world.add_cell(name(i), cells[i], Rotation{});
    std::size_t bi = 0;
    Dir face = Dir::pz;
    for (int tries = 0; tries < 100; ++tries) {
      bi = static_cast<std::size_t>(rng() % cells.size());
      face = kDirs[static_cast<std::size_t>(rng() % 6)];
      if (!taken.count(step(cells[bi], face))) break;
    }
    std::vector<Joints> q;
    const int rows = 3 + k % 4;
    for (int r = 0; r < rows; ++r) {
      Joints j;
      for (int i = 0; i < 5; ++i) j[i] = deg(90.0 * (static_cast<int>(rng() % 3) - 1));
      q.push_back(j);
    }
    const JointTrajectory tr = rows_through(q);
    const bool carry = k % 2 == 1;
    ArmMotion m = motion_of(tr, site_frame(cells[bi], face), carry ? std::vector<CarriedCell>{held("p")} : std::vector<CarriedCell>{});
    m.base_cell = static_cast<WorldCell>(bi);
    m.phases = MotionPhases{0, q.size() - 1};
    const Clearance cl = motion_clearance(world, m);
    double want = std::numeric_limits<double>::infinity();
    for (const Joints& row : q) {
      const ArmPose p = forward(kArm, row);
      for (int l = 0; l < 4; ++l) {
        const auto corners = link_corners(kArm, p, l);
        Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
        for (const auto& cr : corners) {
          const Eigen::Vector3d w = m.base_frame * cr;
          lo = lo.cwiseMin(w);
          hi = hi.cwiseMax(w);
        }
        for (std::size_t i = 0; i < cells.size(); ++i) {
          if (l == 0 && i == bi) continue;
          want = std::min(want, aabb_distance(0.5 * (lo + hi), 0.5 * (hi - lo), cells[i].cast(), Eigen::Vector3d::Constant(kHalf)));
        }
      }
      if (carry) {
        const Eigen::Vector3d centre = m.base_frame * (p.end * Eigen::Vector3d(0, 0, 0.5));
        for (const Vec3i& cell : cells)
          want = std::min(want, aabb_distance(centre, Eigen::Vector3d::Constant(kHalf), cell.cast(), Eigen::Vector3d::Constant(kHalf)));
      }
    }
    (void)hw;
    EXPECT_NEAR(cl.rows_min, want, 1e-7) << "case " << k << ": " << cl.what;
    EXPECT_LE(cl.lower_bound, cl.rows_min + 1e-12);
    ++compared;
  }
  EXPECT_EQ(compared, cases);
}

// Clearance is taken outside the separate and dock phases only, and those phases are
// detected from the rows: the first and the last rows within 0.2 of the end's first and
// last positions.
TEST(Collision, ClearanceSkipsSeparateAndDock) {
  CollisionWorld world;
  for (int x = 0; x <= 3; ++x) world.add_cell("b" + std::to_string(x), {x, 0, 0}, Rotation{});
  const Eigen::Isometry3d B = site_frame({0, 0, 0}, Dir::pz);
  Eigen::Isometry3d end = Eigen::Isometry3d::Identity();
  end.linear() = Rotation::from_axes(Dir::nz, Dir::px)->matrix();
  end.translation() = B.inverse() * Eigen::Vector3d(2, 0, 0.5);
  std::vector<Joints> q = straight_line(end, B.inverse() * Eigen::Vector3d(2, 0, 0.7), 4);  // separate
  Eigen::Isometry3d up = end;
  up.translation() = B.inverse() * Eigen::Vector3d(2, 0, 0.7);
  const std::vector<Joints> transfer = straight_line(up, B.inverse() * Eigen::Vector3d(2, 0, 1.6), 18);
  q.insert(q.end(), transfer.begin() + 1, transfer.end());
  const JointTrajectory tr = rows_through(q);
  ArmMotion m = motion_of(tr, B);
  m.base_cell = 0;
  const MotionPhases ph = motion_phases(m);
  EXPECT_EQ(ph.separate_end, 4u);
  EXPECT_EQ(ph.dock_begin, 18u);  // the last 0.2 of the rise, as a dock phase would be
  const Clearance cl = motion_clearance(world, m);
  // At the end of the separate phase the end face is 0.2 above b2's top face.
  EXPECT_NEAR(cl.rows_min, 0.2 + kCellMargin, 1e-7) << cl.what;
  EXPECT_EQ(cl.row, 4u);
  EXPECT_EQ(cl.what, "link 4 to cell 'b2'");
}

// ---- functional parts that meet at rest -----------------------------------------------

// An antenna pointing -y and a nozzle pointing -z reach into one empty position, [0, -1, 0]
// (the pair that stalled a generated problem: neither could move without meeting the other).
std::vector<Cell> antenna_and_nozzle(Dir nozzle) {
  const Catalog& cat = Catalog::default_catalog();
  return {Cell{"a01", *cat.find("communication"), Vec3i{0, 0, 0}, Rotation::from_z(Dir::ny)},
          Cell{"c01", *cat.find("controller"), Vec3i{0, 0, 1}, Rotation()},
          Cell{"t01", *cat.find("thruster"), Vec3i{0, -1, 1}, Rotation::from_z(nozzle)}};
}
Configuration body_of(const std::vector<Cell>& cells) {
  Configuration body;
  for (const Cell& c : cells) EXPECT_FALSE(body.add(c));
  return body;
}

// The pair is found, lower index first, whatever the order the cells were added in; and it
// is the same pair the sweep would meet: a nozzle turned away from the antenna meets nothing.
TEST(RestingOverlap, FunctionalPartsInOneEmptyPositionMeet) {
  std::vector<Cell> cells = antenna_and_nozzle(Dir::nz);
  const Configuration body = body_of(cells);
  ASSERT_FALSE(body.validate(false)) << "the lattice rules allow this body";
  const auto o = resting_overlap(body);
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(*o, (std::pair<CellIndex, CellIndex>{0, 2}));
  const std::string m = resting_overlap_message(body, *o);
  EXPECT_NE(m.find("'a01' (communication at [0, 0, 0])"), std::string::npos) << m;
  EXPECT_NE(m.find("'t01' (thruster at [0, -1, 1])"), std::string::npos) << m;

  std::reverse(cells.begin(), cells.end());
  EXPECT_EQ(resting_overlap(body_of(cells)), (std::pair<CellIndex, CellIndex>{0, 2}));

  const Configuration apart = body_of(antenna_and_nozzle(Dir::pz));
  ASSERT_FALSE(apart.validate(false));
  EXPECT_FALSE(resting_overlap(apart).has_value());
  // The world's own query agrees, from either cell of the pair.
  const CollisionWorld world(body);
  EXPECT_EQ(world.cells_meeting_mesh(0), (std::vector<WorldCell>{2}));
  EXPECT_EQ(world.cells_meeting_mesh(2), (std::vector<WorldCell>{0}));
  EXPECT_TRUE(world.cells_meeting_mesh(1).empty()) << "a controller has no mesh";
}

// Two solar panels facing each other across one empty position reach 0.1 into it each: they
// do not meet, and neither do the cubes of a lattice (shrunk by the margin).
TEST(RestingOverlap, PanelsAcrossAGapAndPlainCubesDoNotMeet) {
  const Catalog& cat = Catalog::default_catalog();
  const TypeIndex sol = *cat.find("solar_panel"), ctl = *cat.find("controller");
  const Configuration body = body_of({Cell{"s1", sol, Vec3i{0, 0, 0}, Rotation()},
                                      Cell{"s2", sol, Vec3i{2, 0, 0}, Rotation()},
                                      Cell{"c1", ctl, Vec3i{0, 1, 0}, Rotation()},
                                      Cell{"c2", ctl, Vec3i{1, 1, 0}, Rotation()},
                                      Cell{"c3", ctl, Vec3i{2, 1, 0}, Rotation()}});
  EXPECT_FALSE(resting_overlap(body).has_value());
}

}  // namespace
