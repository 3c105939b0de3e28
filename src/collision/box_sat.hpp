// The separating-axis test of two oriented boxes, free of FCL so that tests can check it
// against FCL and a textbook version (tests/test_collision.cpp).
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace cellsat {

// Whether some separating axis parts two oriented boxes by more than `margin`: the largest gap over
// the 15 axes > margin, decided without the gap's value. The 15 axes in the frame of `a` (Ericson,
// Real-Time Collision Detection §4.4.1), the first that parts them ending the test; the
// edge axes A_i × B_j are not normalized, so the margin is scaled by their length. A small
// epsilon on |R| keeps near-parallel edge pairs, whose cross product vanishes, from parting
// boxes by rounding: it can only keep boxes that are apart from being called so.
inline bool boxes_apart(const Eigen::Isometry3d& a, const Eigen::Vector3d& ha, const Eigen::Isometry3d& b,
                        const Eigen::Vector3d& hb, double margin = 0.0) {
  const Eigen::Matrix3d At = a.linear().transpose();
  const Eigen::Matrix3d R = At * b.linear();  // b's axes in a's frame
  const Eigen::Vector3d t = At * (b.translation() - a.translation());
  const Eigen::Matrix3d AR = (R.cwiseAbs().array() + 1e-12).matrix();
  for (int i = 0; i < 3; ++i)
    if (std::abs(t[i]) > ha[i] + hb.dot(AR.row(i)) + margin) return true;
  for (int j = 0; j < 3; ++j)
    if (std::abs(t.dot(R.col(j))) > ha.dot(AR.col(j)) + hb[j] + margin) return true;
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = ha[i1] * AR(i2, j) + ha[i2] * AR(i1, j);
      const double rb = hb[j1] * AR(i, j2) + hb[j2] * AR(i, j1);
      const double along = std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j));
      const double length = margin > 0 ? std::sqrt(std::max(0.0, 1.0 - R(i, j) * R(i, j))) : 0.0;
      if (along > ra + rb + margin * length) return true;
    }
  }
  return false;
}

}  // namespace cellsat
