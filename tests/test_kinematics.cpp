// Inverse kinematics of the assembling cell (DESIGN §4), tested as laws: FK∘IK is the
// identity on reachable poses, IK finds nothing (and never NaN) on unreachable ones, and
// the singular and limit cases behave. Case counts scale with --cases.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cellsat/arm.hpp"
#include "support/args.hpp"

namespace {

using namespace cellsat;

Joints random_q(std::mt19937_64& rng, const ArmModel& arm) {
  Joints q;
  for (int j = 0; j < 5; ++j) q[j] = std::uniform_real_distribution<double>(arm.lower[j], arm.upper[j])(rng);
  return q;
}

double pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

bool all_finite(const IkSolutions& s) {
  for (const Joints& q : s)
    if (!q.allFinite()) return false;
  return true;
}

}  // namespace

// The law the planners rely on: every solution IK returns reaches the pose (1e-9), is
// within the joint limits, and the joints that made the pose are among the solutions.
TEST(Kinematics, ForwardOfInverseIsIdentity) {
  const ArmModel arm;
  std::mt19937_64 rng(test_args::seed(2019));
  const int cases = test_args::cases(10000);
  for (int k = 0; k < cases; ++k) {
    const Joints q = random_q(rng, arm);
    const Eigen::Isometry3d pose = forward_end(arm, q);
    const IkSolutions s = inverse(arm, pose);
    ASSERT_GT(s.count, 0) << "case " << k << " q " << q.transpose();
    bool found = false;
    for (const Joints& x : s) {
      ASSERT_TRUE(arm.within_limits(x)) << x.transpose();
      ASSERT_LE(pose_error(forward_end(arm, x), pose), 1e-9) << "case " << k;
      found = found || (x - q).cwiseAbs().maxCoeff() < 1e-7;
    }
    EXPECT_TRUE(found) << "case " << k << ": the generating joints are not among the solutions";
  }
}

// Poses outside the arm's reach: too far, the wrist too close to J2 (the elbow would
// have to fold past its limit), or z_E tilted out of every plane through the base axis
// (a 5-joint arm cannot reach a general 6-dof pose).
TEST(Kinematics, UnreachablePosesHaveNoSolution) {
  const ArmModel arm;
  std::mt19937_64 rng(test_args::seed(5000));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int cases = test_args::cases(5000);
  for (int k = 0; k < cases; ++k) {
    Eigen::Isometry3d pose = forward_end(arm, random_q(rng, arm));
    switch (k % 3) {
      case 0: {  // beyond the stretched arm
        Eigen::Vector3d dir(u(rng), u(rng), u(rng));
        if (dir.norm() < 1e-3) dir = Eigen::Vector3d::UnitX();
        pose.translation() = dir.normalized() * (5.0 + 1e-6 + 3.0 * std::abs(u(rng)));
        break;
      }
      case 1: {  // the wrist point J4 within 0.7 of J2: the elbow would fold past 150°
        const Eigen::Vector3d j4 = Eigen::Vector3d(0, 0, arm.link_lengths[0]) +
                                   0.7 * std::abs(u(rng)) * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
        pose.translation() = j4 + arm.link_lengths[3] * pose.linear().col(2);
        break;
      }
      default: {  // z_E out of the plane of the base axis and the target
        const Eigen::Vector3d p = pose.translation();
        if (Eigen::Vector2d(p.x(), p.y()).norm() < 0.1) { pose.translation().x() += 0.5; }
        const Eigen::Vector3d n = Eigen::Vector3d(-pose.translation().y(), pose.translation().x(), 0).normalized();
        const Eigen::Vector3d axis = pose.linear().col(2).cross(n);
        if (axis.norm() < 1e-6) continue;
        const double tilt = (1e-6 + std::abs(u(rng))) * (kPi / 2.0);
        pose.linear() = Eigen::AngleAxisd(tilt, axis.normalized()).toRotationMatrix() * pose.linear();
        break;
      }
    }
    const IkSolutions s = inverse(arm, pose);
    EXPECT_TRUE(all_finite(s));
    EXPECT_EQ(s.count, 0) << "case " << k << " kind " << k % 3;
  }
}

// Straight up: the target is on the base axis, so θ1 is free; IK answers with the four
// lattice-aligned planes, each reaching the pose exactly.
TEST(Kinematics, StraightArmOnTheBaseAxis) {
  const ArmModel arm;
  const Eigen::Isometry3d pose = forward_end(arm, Joints::Zero());
  const IkSolutions s = inverse(arm, pose);
  ASSERT_EQ(s.count, 4);
  for (const Joints& q : s) {
    EXPECT_LE(pose_error(forward_end(arm, q), pose), 1e-12);
    EXPECT_NEAR(q[2], 0.0, 1e-12);
  }
}

// A target on the base axis with the arm bent: θ1 free again, elbow up and down.
TEST(Kinematics, BentArmOnTheBaseAxis) {
  const ArmModel arm;
  Joints q;
  q << 0.0, 0.6, -1.2, 0.6, 0.0;  // symmetric bend: the end comes back over the base
  const Eigen::Isometry3d pose = forward_end(arm, q);
  ASSERT_LT(Eigen::Vector2d(pose.translation().x(), pose.translation().y()).norm(), 1e-12);
  const IkSolutions s = inverse(arm, pose);
  EXPECT_EQ(s.count, 8);
  for (const Joints& x : s) EXPECT_LE(pose_error(forward_end(arm, x), pose), 1e-9);
}

// Folded back onto itself (θ3 = 180°) is beyond the pitch limit: no solution, no NaN.
TEST(Kinematics, FullyFoldedIsOutOfLimits) {
  ArmModel wide = ArmModel();
  wide.lower[2] = -kPi;
  wide.upper[2] = kPi;
  Joints q;
  q << 0.3, 0.4, kPi, 0.2, 0.1;
  const Eigen::Isometry3d pose = forward_end(wide, q);
  const IkSolutions s = inverse(ArmModel(), pose);
  EXPECT_TRUE(all_finite(s));
  EXPECT_EQ(s.count, 0);
}

// Joint limits cut solutions exactly at the boundary: θ3 at +150° is reachable, a hair
// past it is not (the same pose needs θ3 beyond the limit on every branch).
TEST(Kinematics, PitchLimitBoundary) {
  const ArmModel arm;
  Joints q;
  q << 0.0, 0.2, arm.upper[2], 0.3, 0.0;
  EXPECT_GT(inverse(arm, forward_end(arm, q)).count, 0);
  ArmModel wide = arm;
  wide.upper[2] = kPi;
  q[2] = arm.upper[2] + 1e-6;
  const IkSolutions s = inverse(arm, forward_end(wide, q));
  for (const Joints& x : s) EXPECT_LE(std::abs(x[2]), arm.upper[2] + 1e-9);
  EXPECT_EQ(s.count, 0);
}
