// The built-in functional meshes of the default catalog (DESIGN §2), generated in code so
// that the core reads no file. data/meshes/*.stl were written from these functions and
// hold the same triangles (IoInputs.DefaultCatalogFileEqualsBuiltIn checks it).
//
// Each mesh is closed and lies in the position in front of its functional face(s), at
// least 0.01 (the collision margin) inside that position's other faces, so it can touch
// nothing but its own cell: a functional face always faces an empty position.
#include <cmath>
#include <cstdint>

#include "cellsat/arm.hpp"  // kPi
#include "cellsat/catalog.hpp"

namespace cellsat {

namespace {

constexpr int kSegments = 16;  // facets around a round part

std::uint32_t add_vertex(TriangleMesh& m, double x, double y, double z) {
  m.vertices.emplace_back(x, y, z);
  return static_cast<std::uint32_t>(m.vertices.size() - 1);
}

void add_triangle(TriangleMesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  m.triangles.push_back({a, b, c});
}

// A closed frustum about the z axis from z0 (radius r0) to z1 (radius r1), z0 < z1;
// a radius of 0 makes an apex.
void add_frustum(TriangleMesh& m, double z0, double r0, double z1, double r1) {
  const std::uint32_t c0 = add_vertex(m, 0, 0, z0), c1 = add_vertex(m, 0, 0, z1);
  std::uint32_t ring0[kSegments], ring1[kSegments];
  for (int i = 0; i < kSegments; ++i) {
    const double a = 2 * kPi * i / kSegments, c = std::cos(a), s = std::sin(a);
    ring0[i] = r0 > 0 ? add_vertex(m, r0 * c, r0 * s, z0) : c0;
    ring1[i] = r1 > 0 ? add_vertex(m, r1 * c, r1 * s, z1) : c1;
  }
  for (int i = 0; i < kSegments; ++i) {
    const int j = (i + 1) % kSegments;
    if (r0 > 0) add_triangle(m, c0, ring0[j], ring0[i]);  // bottom, facing -z
    if (r1 > 0) add_triangle(m, c1, ring1[i], ring1[j]);  // top, facing +z
    if (r0 > 0) add_triangle(m, ring0[i], ring0[j], ring1[j]);
    if (r1 > 0) add_triangle(m, ring0[i], ring1[j], ring1[i]);
  }
}

// A closed axis-aligned box [lo, hi].
void add_box(TriangleMesh& m, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::uint32_t v[8];
  for (int i = 0; i < 8; ++i)
    v[i] = add_vertex(m, (i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
  // Two triangles a face, counter-clockwise seen from outside.
  const int faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& f : faces) {
    add_triangle(m, v[f[0]], v[f[1]], v[f[2]]);
    add_triangle(m, v[f[0]], v[f[2]], v[f[3]]);
  }
}

}  // namespace

TriangleMesh thruster_mesh() {
  TriangleMesh m;
  add_frustum(m, 0.5, 0.12, 0.85, 0.3);  // throat on the face, exit 0.35 out
  return m;
}

TriangleMesh antenna_mesh() {
  TriangleMesh m;
  add_frustum(m, 0.5, 0.04, 0.66, 0.04);  // the mast
  add_frustum(m, 0.62, 0.0, 0.8, 0.35);   // the dish: a shallow cone closed by its aperture
  return m;
}

TriangleMesh solar_panel_mesh() {
  TriangleMesh m;
  for (double s : {1.0, -1.0}) {
    // A stand-off 0.06 long, then a plate 0.04 thick, 0.9 × 0.9.
    add_box(m, Eigen::Vector3d(s > 0 ? 0.5 : -0.56, -0.05, -0.05), Eigen::Vector3d(s > 0 ? 0.56 : -0.5, 0.05, 0.05));
    add_box(m, Eigen::Vector3d(s > 0 ? 0.56 : -0.6, -0.45, -0.45), Eigen::Vector3d(s > 0 ? 0.6 : -0.56, 0.45, 0.45));
  }
  return m;
}

}  // namespace cellsat
