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
  // Products and inverses by index: the task planners compose and invert rotations in
  // their inner loops.
  std::array<std::array<int, 24>, 24> product{};  // [a][b] -> index of a * b
  std::array<int, 24> inverse{};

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
    const auto at = [&](Dir z, Dir x) { return by_axes[static_cast<int>(z)][static_cast<int>(x)]; };
    for (const Rotation& a : rotations)
      for (const Rotation& b : rotations) {
        const int ab = at(a.apply(b.apply(Dir::pz)), a.apply(b.apply(Dir::px)));
        product[static_cast<std::size_t>(a.index_)][static_cast<std::size_t>(b.index_)] = ab;
        if (ab == 0) inverse[static_cast<std::size_t>(a.index_)] = b.index_;
      }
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
  return all()[static_cast<std::size_t>(
      table().product[static_cast<std::size_t>(index_)][static_cast<std::size_t>(rhs.index_)])];
}

Rotation Rotation::inverse() const {
  return all()[static_cast<std::size_t>(table().inverse[static_cast<std::size_t>(index_)])];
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
