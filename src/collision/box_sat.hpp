// The separating-axis tests of two oriented boxes and of a box against triangles, free of
// FCL so that the tests can check them against FCL and textbook versions
// (tests/test_collision.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <Eigen/Geometry>

namespace cellsat {

// Whether some separating axis parts two oriented boxes by more than `margin`: the largest
// gap over the 15 axes > margin, decided without the gap's value. The 15 axes in the frame
// of `a` (Ericson, Real-Time Collision Detection §4.4.1), the first that parts them ending
// the test; the edge axes A_i × B_j are not normalized, so the margin is scaled by their
// length. A small epsilon on |R| keeps near-parallel edge pairs, whose cross product
// vanishes, from parting boxes by rounding: it can only keep boxes that are apart from
// being called so.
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

// Whether the triangle (v0, v1, v2), in the frame of an axis-aligned box centred at the
// origin with half extents h, meets the box: no separating axis among the box's 3 axes, the
// triangle's normal and the 9 cross products of box axes and edges (Akenine-Möller's test).
// Touching counts as meeting; a 1e-12 slack keeps vanishing cross products (an edge along a
// box axis) from parting them by rounding.
inline bool triangle_meets_box(const Eigen::Vector3d& v0, const Eigen::Vector3d& v1, const Eigen::Vector3d& v2,
                               const Eigen::Vector3d& h) {
  constexpr double kSlack = 1e-12;
  for (int i = 0; i < 3; ++i)
    if (std::min({v0[i], v1[i], v2[i]}) > h[i] + kSlack || std::max({v0[i], v1[i], v2[i]}) < -h[i] - kSlack)
      return false;
  const Eigen::Vector3d e[3] = {v1 - v0, v2 - v1, v0 - v2};
  const Eigen::Vector3d n = e[0].cross(e[1]);
  if (std::abs(n.dot(v0)) > h.dot(n.cwiseAbs()) + kSlack) return false;
  for (const Eigen::Vector3d& edge : e)
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d axis = Eigen::Vector3d::Unit(i).cross(edge);
      const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
      const double r = h.dot(axis.cwiseAbs()) + kSlack;
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  return true;
}

// Whether an oriented box (pose `box` in the triangles' frame, half extents h) meets one of
// the n triangles: tris[k][0..2] index vertices v[...]. A triangle whose bounding box misses
// the box's is skipped before the full test. For FCL's BVH models and for TriangleMesh alike.
template <class Vertices, class Triangles>
bool box_meets_triangles(const Eigen::Isometry3d& box, const Eigen::Vector3d& h, const Vertices& v,
                         const Triangles& tris, std::size_t n) {
  const Eigen::Matrix3d Rt = box.linear().transpose();
  const Eigen::Vector3d c = box.translation();
  const Eigen::Vector3d ext = box.linear().cwiseAbs() * h;
  const Eigen::Vector3d lo = c - ext, hi = c + ext;
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d& a = v[tris[k][0]];
    const Eigen::Vector3d& b = v[tris[k][1]];
    const Eigen::Vector3d& d = v[tris[k][2]];
    bool apart = false;
    for (int i = 0; i < 3 && !apart; ++i)
      apart = std::max({a[i], b[i], d[i]}) < lo[i] || std::min({a[i], b[i], d[i]}) > hi[i];
    if (apart) continue;
    if (triangle_meets_box(Rt * (a - c), Rt * (b - c), Rt * (d - c), h)) return true;
  }
  return false;
}

}  // namespace cellsat
