// Forward kinematics and site frames of the assembling cell (DESIGN §4), checked against
// the document's own statements and against an independent product of 4x4 matrices.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cellsat/arm.hpp"
#include "support/args.hpp"

namespace {

using namespace cellsat;

Eigen::Vector3d v(Dir d) { return unit(d).cast(); }

// Homogeneous elementary transforms, written out by hand (no Eigen geometry module).
Eigen::Matrix4d Rz(double a) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = std::cos(a);
  m(0, 1) = -std::sin(a);
  m(1, 0) = std::sin(a);
  m(1, 1) = std::cos(a);
  return m;
}
Eigen::Matrix4d Rx(double a) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(1, 1) = std::cos(a);
  m(1, 2) = -std::sin(a);
  m(2, 1) = std::sin(a);
  m(2, 2) = std::cos(a);
  return m;
}
Eigen::Matrix4d Tz(double d) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(2, 3) = d;
  return m;
}

Joints random_q(std::mt19937_64& rng, const ArmModel& arm) {
  Joints q;
  for (int j = 0; j < 5; ++j) q[j] = std::uniform_real_distribution<double>(arm.lower[j], arm.upper[j])(rng);
  return q;
}

// At q = 0 the arm stands straight up along z_B: the end at the sum of the link lengths
// (1 + 1.5 + 1.5 + 1 = 5 with the default lengths), E's axes equal to B's.
TEST(ArmFk, ZeroPoseStandsStraightUp) {
  const ArmModel arm;
  const ArmPose p = forward(arm, Joints::Zero());
  EXPECT_TRUE(p.end.translation().isApprox(Eigen::Vector3d(0, 0, 5.0), 1e-12));
  EXPECT_TRUE(p.end.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_TRUE(p.points[1].isApprox(Eigen::Vector3d(0, 0, 1.0), 1e-12));
  EXPECT_TRUE(p.points[2].isApprox(Eigen::Vector3d(0, 0, 2.5), 1e-12));
  EXPECT_TRUE(p.points[3].isApprox(Eigen::Vector3d(0, 0, 4.0), 1e-12));
  EXPECT_TRUE(forward_end(arm, Joints::Zero()).isApprox(p.end, 1e-12));
}

// Whatever the joints, consecutive joint points are one link length apart, the first is
// the base site centre, and the last is the end's origin.
TEST(ArmFk, JointPointsMatchLinkLengths) {
  const ArmModel arm;
  std::mt19937_64 rng(test_args::seed(11));
  for (int n = 0; n < test_args::cases(200); ++n) {
    const ArmPose p = forward(arm, random_q(rng, arm));
    EXPECT_NEAR(p.points[0].norm(), 0.0, 1e-12);
    for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR((p.points[k + 1] - p.points[k]).norm(), arm.link_lengths[k], 1e-12);
    EXPECT_TRUE(p.points[4].isApprox(p.end.translation(), 1e-12));
    // Link frames start at the link's first point and point along it.
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_TRUE(p.link_frames[k].translation().isApprox(p.points[k], 1e-12) || p.points[k].norm() < 1e-12);
      const Eigen::Vector3d along = (p.points[k + 1] - p.points[k]) / arm.link_lengths[k];
      EXPECT_TRUE(p.link_frames[k].linear().col(2).isApprox(along, 1e-12));
    }
  }
}

// DESIGN §4: origin at the site centre, z_B the outward normal, x_B its canonical in-face
// axis (±z -> +x, ±x -> +y, ±y -> +z), y_B = z_B × x_B. The table is written out by hand.
TEST(ArmFk, SiteFrameAxesForAllSixFaces) {
  struct Row {
    Dir face, x, y;
  };
  const Row rows[] = {{Dir::px, Dir::py, Dir::pz}, {Dir::nx, Dir::py, Dir::nz}, {Dir::py, Dir::pz, Dir::px},
                      {Dir::ny, Dir::pz, Dir::nx}, {Dir::pz, Dir::px, Dir::py}, {Dir::nz, Dir::px, Dir::ny}};
  const Vec3i at{3, -2, 7};
  for (const Row& r : rows) {
    SCOPED_TRACE(std::string(to_string(r.face)));
    const Eigen::Isometry3d b = site_frame(at, r.face);
    EXPECT_TRUE(b.translation().isApprox(at.cast() + 0.5 * v(r.face), 1e-12));
    EXPECT_TRUE(b.linear().col(2).isApprox(v(r.face), 1e-12));
    EXPECT_TRUE(b.linear().col(0).isApprox(v(r.x), 1e-12));
    EXPECT_TRUE(b.linear().col(1).isApprox(v(r.y), 1e-12));
    EXPECT_NEAR(b.linear().determinant(), 1.0, 1e-12);
  }
}

// Docked: origin at the site centre, z_E = -normal, x_E along any of the four in-face
// axes; anything else (x_E turned 45°, z_E along the normal, off-centre) is not docked.
TEST(ArmFk, DocksAtAcceptsTheFourInFaceAxes) {
  const Vec3i at{1, 0, -4};
  for (Dir face : kDirs) {
    SCOPED_TRACE(std::string(to_string(face)));
    const Eigen::Vector3d centre = at.cast() + 0.5 * v(face), z = -v(face);
    int accepted = 0;
    for (Dir x : kDirs) {
      if (axis_of(x) == axis_of(face)) continue;
      Eigen::Isometry3d e = Eigen::Isometry3d::Identity();
      e.linear().col(0) = v(x);
      e.linear().col(1) = z.cross(v(x));
      e.linear().col(2) = z;
      e.translation() = centre;
      EXPECT_TRUE(docks_at(e, at, face));
      accepted += docks_at(e, at, face);
      // Off the site centre by 0.01: no.
      Eigen::Isometry3d off = e;
      off.translation() += 0.01 * v(x);
      EXPECT_FALSE(docks_at(off, at, face));
      // Turned 45° about z_E: no.
      Eigen::Isometry3d turned = e;
      turned.linear() = e.linear() * Eigen::AngleAxisd(kPi / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      EXPECT_FALSE(docks_at(turned, at, face));
      // z_E along the outward normal (pointing away from the cell): no.
      Eigen::Isometry3d flipped = e;
      flipped.linear().col(2) = -z;
      flipped.linear().col(1) = -e.linear().col(1);
      EXPECT_FALSE(docks_at(flipped, at, face));
      // At another face's centre: no.
      EXPECT_FALSE(docks_at(e, at, x));
    }
    EXPECT_EQ(accepted, 4);
  }
}

// T_BE = Rz(θ1) Tz(L1) Rx(θ2) Tz(L2) Rx(θ3) Tz(L3) Rx(θ4) Tz(L4) Rz(θ5), as a plain
// product of 4x4 matrices, agrees with forward() on seeded random joints (forward() is
// written out in closed form, so this is its definition); the joint points are the partial
// products' origins and the link frames the partial products at each link's start.
TEST(ArmFk, AgreesWithMatrixProduct) {
  const ArmModel arm;
  const auto& L = arm.link_lengths;
  std::mt19937_64 rng(test_args::seed(2024));
  for (int n = 0; n < test_args::cases(500); ++n) {
    const Joints q = random_q(rng, arm);
    const Eigen::Matrix4d p1 = Rz(q[0]) * Tz(L[0]);
    const Eigen::Matrix4d p2 = p1 * Rx(q[1]) * Tz(L[1]);
    const Eigen::Matrix4d p3 = p2 * Rx(q[2]) * Tz(L[2]);
    const Eigen::Matrix4d p4 = p3 * Rx(q[3]) * Tz(L[3]);
    const Eigen::Matrix4d t = p4 * Rz(q[4]);
    const ArmPose pose = forward(arm, q);
    EXPECT_TRUE(pose.end.matrix().isApprox(t, 1e-12)) << "q = " << q.transpose();
    EXPECT_TRUE(pose.points[1].isApprox(p1.block<3, 1>(0, 3), 1e-12));
    EXPECT_TRUE(pose.points[2].isApprox(p2.block<3, 1>(0, 3), 1e-12));
    EXPECT_TRUE(pose.points[3].isApprox(p3.block<3, 1>(0, 3), 1e-12));
    EXPECT_TRUE(pose.points[4].isApprox(p4.block<3, 1>(0, 3), 1e-12));
    EXPECT_TRUE(pose.points[0].isZero(0.0));
    EXPECT_TRUE(pose.link_frames[0].matrix().isApprox(Rz(q[0]), 1e-12));
    EXPECT_TRUE(pose.link_frames[1].matrix().isApprox(p1 * Rx(q[1]), 1e-12));
    EXPECT_TRUE(pose.link_frames[2].matrix().isApprox(p2 * Rx(q[2]), 1e-12));
    EXPECT_TRUE(pose.link_frames[3].matrix().isApprox(p3 * Rx(q[3]), 1e-12));
  }
}

// The link boxes: 8 corners at the link's two ends, ±width/2 across; their centroid is the
// link's midpoint.
TEST(ArmFk, LinkCornersSpanTheLinkBox) {
  const ArmModel arm;
  std::mt19937_64 rng(test_args::seed(5));
  const ArmPose p = forward(arm, random_q(rng, arm));
  for (int k = 0; k < 4; ++k) {
    const auto c = link_corners(arm, p, k);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& x : c) mean += x / 8.0;
    const auto ku = static_cast<std::size_t>(k);
    EXPECT_TRUE(mean.isApprox(0.5 * (p.points[ku] + p.points[ku + 1]), 1e-12) || mean.norm() < 1e-12);
    const double half_diag = std::sqrt(2 * 0.25 * arm.link_width * arm.link_width + 0.25 * std::pow(arm.link_lengths[ku], 2));
    for (const auto& x : c) EXPECT_NEAR((x - mean).norm(), half_diag, 1e-12);
  }
}

}  // namespace
