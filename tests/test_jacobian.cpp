// The analytic Jacobian of the assembling cell (arm.hpp) against central finite
// differences of forward_end: linear rows from the end's position, angular rows from the
// rotation difference R(q + h e_j) R(q − h e_j)ᵀ through the log map. Case counts scale
// with --cases, seeds with --seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "cellsat/arm.hpp"
#include "support/args.hpp"

namespace {

using namespace cellsat;
using Jac = Eigen::Matrix<double, 6, 5>;

Joints random_q(std::mt19937_64& rng, const ArmModel& arm) {
  Joints q;
  for (int j = 0; j < 5; ++j) q[j] = std::uniform_real_distribution<double>(arm.lower[j], arm.upper[j])(rng);
  return q;
}

// The log map of a rotation: angle × unit axis.
Eigen::Vector3d log_map(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

Jac numeric_jacobian(const ArmModel& arm, const Joints& q, double h) {
  Jac J;
  for (int j = 0; j < 5; ++j) {
    Joints qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    const Eigen::Isometry3d tp = forward_end(arm, qp), tm = forward_end(arm, qm);
    J.block<3, 1>(0, j) = (tp.translation() - tm.translation()) / (2.0 * h);
    J.block<3, 1>(3, j) = log_map(tp.linear() * tm.linear().transpose()) / (2.0 * h);
  }
  return J;
}

}  // namespace

// Thousands of random joint vectors over the whole joint range of the default arm.
TEST(Jacobian, MatchesFiniteDifferences) {
  const ArmModel arm;
  std::mt19937_64 rng(test_args::seed(3));
  const int cases = test_args::cases(5000);
  double worst = 0.0;
  for (int k = 0; k < cases; ++k) {
    const Joints q = random_q(rng, arm);
    const Jac a = jacobian(arm, q);
    const Jac n = numeric_jacobian(arm, q, 1e-5);
    ASSERT_TRUE(a.allFinite()) << "case " << k;
    const double err = (a - n).cwiseAbs().maxCoeff();
    worst = std::max(worst, err);
    ASSERT_LE(err, 1e-6) << "case " << k << " q " << q.transpose() << "\nanalytic\n" << a << "\nnumeric\n" << n;
  }
  RecordProperty("worst_error", std::to_string(worst));
}

// Other link lengths (each in [0.3, 3]) and angles beyond the default limits: the
// Jacobian depends on the model, not on the defaults.
TEST(Jacobian, MatchesFiniteDifferencesOnOtherArms) {
  std::mt19937_64 rng(test_args::seed(17));
  std::uniform_real_distribution<double> len(0.3, 3.0), angle(-2.0 * kPi, 2.0 * kPi);
  const int cases = test_args::cases(2000);
  for (int k = 0; k < cases; ++k) {
    ArmModel arm;
    for (double& l : arm.link_lengths) l = len(rng);
    Joints q;
    for (int j = 0; j < 5; ++j) q[j] = angle(rng);
    const double err = (jacobian(arm, q) - numeric_jacobian(arm, q, 1e-5)).cwiseAbs().maxCoeff();
    ASSERT_LE(err, 1e-6) << "case " << k << " q " << q.transpose();
  }
}

// Hand-checked columns at the straight arm (q = 0, E at (0, 0, 5)): θ1 and θ5 spin
// about z_B and move nothing; θ2 swings E about x through J2 (lever 4) towards −y.
TEST(Jacobian, StraightArm) {
  const ArmModel arm;
  const Jac J = jacobian(arm, Joints::Zero());
  Jac want = Jac::Zero();
  want.block<3, 1>(3, 0) = Eigen::Vector3d::UnitZ();
  want.block<3, 1>(0, 1) = Eigen::Vector3d(0, -4.0, 0);
  want.block<3, 1>(0, 2) = Eigen::Vector3d(0, -2.5, 0);
  want.block<3, 1>(0, 3) = Eigen::Vector3d(0, -1.0, 0);
  for (int j = 1; j <= 3; ++j) want.block<3, 1>(3, j) = Eigen::Vector3d::UnitX();
  want.block<3, 1>(3, 4) = Eigen::Vector3d::UnitZ();
  EXPECT_LE((J - want).cwiseAbs().maxCoeff(), 1e-15) << J;
}

// The Jacobian predicts small motions: FK at q + ε dq against FK at q plus J dq ε.
TEST(Jacobian, PredictsSmallMotions) {
  const ArmModel arm;
  std::mt19937_64 rng(test_args::seed(99));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int cases = test_args::cases(2000);
  const double eps = 1e-7;
  for (int k = 0; k < cases; ++k) {
    const Joints q = random_q(rng, arm);
    Joints dq;
    for (int j = 0; j < 5; ++j) dq[j] = u(rng);
    const Eigen::Matrix<double, 6, 1> v = jacobian(arm, q) * dq;
    const Eigen::Isometry3d a = forward_end(arm, q), b = forward_end(arm, q + eps * dq);
    const Eigen::Vector3d dp = (b.translation() - a.translation()) / eps;
    const Eigen::Vector3d dw = log_map(b.linear() * a.linear().transpose()) / eps;
    ASSERT_LE((dp - v.head<3>()).cwiseAbs().maxCoeff(), 1e-5) << "case " << k;
    ASSERT_LE((dw - v.tail<3>()).cwiseAbs().maxCoeff(), 1e-5) << "case " << k;
  }
}
