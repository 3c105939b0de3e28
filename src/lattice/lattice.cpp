#include "cellsat/lattice.hpp"

#include <algorithm>
#include <cmath>

namespace cellsat {

namespace {
constexpr std::array<std::string_view, 6> kDirNames = {"+x", "-x", "+y", "-y", "+z", "-z"};
}

std::string_view to_string(Dir d) { return kDirNames[static_cast<std::size_t>(d)]; }

std::optional<Dir> parse_dir(std::string_view text) {
  for (Dir d : kDirs)
    if (to_string(d) == text) return d;
  return std::nullopt;
}

Dir cross(Dir a, Dir b) {
  const Vec3i u = unit(a), v = unit(b);
  const Vec3i w{u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
  for (Dir d : kDirs)
    if (unit(d) == w) return d;
  return a;  // a and b are parallel: no perpendicular direction; callers never ask.
}

std::string to_string(Vec3i p) {
  return "[" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.z) + "]";
}

// Builds the 24 rotations once, identity first, then in (z, x) order of kDirs.
struct RotationTable {
  std::array<Rotation, 24> rotations;
  std::array<std::array<int, 6>, 6> by_axes{};  // [z][x] -> index, -1 if not perpendicular

  RotationTable() {
    for (auto& row : by_axes) row.fill(-1);
    int n = 0;
    auto add = [&](Dir z, Dir x) {
      if (by_axes[static_cast<int>(z)][static_cast<int>(x)] >= 0) return;
      const Dir y = cross(z, x);
      Rotation r;
      // A proper rotation is fixed by the images of local +x, +y and +z.
      r.map_[static_cast<int>(Dir::px)] = x;
      r.map_[static_cast<int>(Dir::nx)] = opposite(x);
      r.map_[static_cast<int>(Dir::py)] = y;
      r.map_[static_cast<int>(Dir::ny)] = opposite(y);
      r.map_[static_cast<int>(Dir::pz)] = z;
      r.map_[static_cast<int>(Dir::nz)] = opposite(z);
      r.index_ = n;
      by_axes[static_cast<int>(z)][static_cast<int>(x)] = n;
      rotations[static_cast<std::size_t>(n++)] = r;
    };
    add(Dir::pz, Dir::px);
    for (Dir z : kDirs)
      for (Dir x : kDirs)
        if (axis_of(z) != axis_of(x)) add(z, x);
  }
};

namespace {
const RotationTable& table() {
  static const RotationTable t;
  return t;
}
}  // namespace

const std::array<Rotation, 24>& Rotation::all() { return table().rotations; }

std::optional<Rotation> Rotation::from_axes(Dir z, Dir x) {
  const int i = table().by_axes[static_cast<int>(z)][static_cast<int>(x)];
  if (i < 0) return std::nullopt;
  return all()[static_cast<std::size_t>(i)];
}

Vec3i Rotation::apply(Vec3i v) const {
  const Vec3i ex = unit(apply(Dir::px)), ey = unit(apply(Dir::py)), ez = unit(apply(Dir::pz));
  return {ex.x * v.x + ey.x * v.y + ez.x * v.z, ex.y * v.x + ey.y * v.y + ez.y * v.z,
          ex.z * v.x + ey.z * v.y + ez.z * v.z};
}

Rotation Rotation::operator*(const Rotation& rhs) const {
  return *from_axes(apply(rhs.apply(Dir::pz)), apply(rhs.apply(Dir::px)));
}

Rotation Rotation::inverse() const {
  // The inverse maps world d back to the local face that points along d.
  Dir local_z = Dir::pz, local_x = Dir::px;
  for (Dir d : kDirs) {
    if (apply(d) == Dir::pz) local_z = d;
    if (apply(d) == Dir::px) local_x = d;
  }
  return *from_axes(local_z, local_x);
}

Eigen::Matrix3d Rotation::matrix() const {
  Eigen::Matrix3d m;
  m.col(0) = unit(apply(Dir::px)).cast();
  m.col(1) = unit(apply(Dir::py)).cast();
  m.col(2) = unit(apply(Dir::pz)).cast();
  return m;
}

std::optional<Rotation> Rotation::nearest(const Eigen::Matrix3d& m, double tol) {
  for (const Rotation& r : all())
    if ((r.matrix() - m).cwiseAbs().maxCoeff() <= tol) return r;
  return std::nullopt;
}

std::string to_string(const Rotation& r) {
  return "{z: " + std::string(to_string(r.z())) + ", x: " + std::string(to_string(r.x())) + "}";
}

}  // namespace cellsat
