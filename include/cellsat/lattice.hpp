// The cubic lattice (DESIGN §1): face directions, integer positions, the 24 proper
// rotations of the cube and the orientation notation {z: DIR, x: DIR}.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace cellsat {

// The six face directions, in the order the files write them: +x -x +y -y +z -z.
enum class Dir : std::uint8_t { px = 0, nx = 1, py = 2, ny = 3, pz = 4, nz = 5 };

inline constexpr std::array<Dir, 6> kDirs = {Dir::px, Dir::nx, Dir::py, Dir::ny, Dir::pz, Dir::nz};

constexpr int axis_of(Dir d) { return static_cast<int>(d) / 2; }          // 0 x, 1 y, 2 z
constexpr int sign_of(Dir d) { return (static_cast<int>(d) % 2) ? -1 : 1; }
constexpr Dir opposite(Dir d) { return static_cast<Dir>(static_cast<int>(d) ^ 1); }
constexpr Dir make_dir(int axis, int sign) { return static_cast<Dir>(axis * 2 + (sign < 0 ? 1 : 0)); }
constexpr std::uint8_t bit(Dir d) { return static_cast<std::uint8_t>(1u << static_cast<int>(d)); }

// "+x", "-x", ... ; parse_dir accepts exactly these six spellings.
std::string_view to_string(Dir d);
std::optional<Dir> parse_dir(std::string_view text);

// The canonical in-face axis of a direction: ±z -> +x, ±x -> +y, ±y -> +z (DESIGN §1).
constexpr Dir canonical_in_face_axis(Dir d) {
  switch (axis_of(d)) {
    case 0: return Dir::py;
    case 1: return Dir::pz;
    default: return Dir::px;
  }
}

// Right-handed cross product of two perpendicular directions (a × b).
Dir cross(Dir a, Dir b);

// A lattice position or offset. Inputs are int32 (DESIGN §1); arithmetic is done in
// int64 so that offsets between any two int32 positions never overflow.
struct Vec3i {
  std::int64_t x = 0, y = 0, z = 0;

  constexpr std::int64_t operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  friend constexpr Vec3i operator+(Vec3i a, Vec3i b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  friend constexpr Vec3i operator-(Vec3i a, Vec3i b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  friend constexpr bool operator==(Vec3i a, Vec3i b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
  friend constexpr bool operator!=(Vec3i a, Vec3i b) { return !(a == b); }
  friend constexpr bool operator<(Vec3i a, Vec3i b) {
    return a.x != b.x ? a.x < b.x : (a.y != b.y ? a.y < b.y : a.z < b.z);
  }
  Eigen::Vector3d cast() const {
    return {static_cast<double>(x), static_cast<double>(y), static_cast<double>(z)};
  }
};

constexpr Vec3i unit(Dir d) {
  Vec3i v;
  const int s = sign_of(d);
  switch (axis_of(d)) {
    case 0: v.x = s; break;
    case 1: v.y = s; break;
    default: v.z = s; break;
  }
  return v;
}

// The neighbouring position across face d.
constexpr Vec3i step(Vec3i p, Dir d) { return p + unit(d); }

constexpr bool fits_int32(Vec3i p) {
  constexpr std::int64_t lo = INT32_MIN, hi = INT32_MAX;
  return p.x >= lo && p.x <= hi && p.y >= lo && p.y <= hi && p.z >= lo && p.z <= hi;
}

std::string to_string(Vec3i p);  // "[x, y, z]"

// How many cell steps apart a displacement is (L1 length).
constexpr std::int64_t l1(Vec3i v) {
  return (v.x < 0 ? -v.x : v.x) + (v.y < 0 ? -v.y : v.y) + (v.z < 0 ? -v.z : v.z);
}

struct Vec3iHash {
  std::size_t operator()(const Vec3i& p) const noexcept {
    // splitmix-style mixing: lattice positions are small and clustered.
    std::uint64_t h = static_cast<std::uint64_t>(p.x) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(p.y) + 0xBF58476D1CE4E5B9ull + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(p.z) + 0x94D049BB133111EBull + (h << 6) + (h >> 2);
    h ^= h >> 31;
    return static_cast<std::size_t>(h);
  }
};

// A map from lattice positions to values: a dense box where the positions are known to
// cluster (a body and its targets), a hash table outside it. A lookup in the box is one
// array index; the direct task planner's look-ahead makes millions of them per park.
// Absent positions read as `none`; setting `none` erases.
template <class T>
class PositionMap {
 public:
  PositionMap() = default;
  // The box [lo, hi], inclusive; an empty box (lo above hi on an axis) or one of more than
  // kMaxBox positions keeps everything in the hash table.
  PositionMap(Vec3i lo, Vec3i hi, T none) : lo_(lo), none_(none) {
    if (hi.x < lo.x || hi.y < lo.y || hi.z < lo.z) return;
    // Unsigned differences: no overflow whatever the positions a file gave.
    const std::uint64_t nx = width(lo.x, hi.x), ny = width(lo.y, hi.y), nz = width(lo.z, hi.z);
    if (nx > kMaxBox || ny > kMaxBox || nx * ny > kMaxBox || nz > kMaxBox || nx * ny * nz > kMaxBox) return;
    nx_ = nx;
    ny_ = ny;
    nz_ = nz;
    box_.assign(static_cast<std::size_t>(nx * ny * nz), none);
  }
  static constexpr std::uint64_t kMaxBox = std::uint64_t{1} << 24;

  T get(Vec3i q) const {
    const std::int64_t i = slot(q);
    if (i >= 0) return box_[static_cast<std::size_t>(i)];
    if (far_.empty()) return none_;
    auto it = far_.find(q);
    return it == far_.end() ? none_ : it->second;
  }
  void set(Vec3i q, T v) {
    const std::int64_t i = slot(q);
    if (i >= 0) box_[static_cast<std::size_t>(i)] = v;
    else if (v == none_) far_.erase(q);
    else far_[q] = v;
  }
  void erase(Vec3i q) { set(q, none_); }
  bool contains(Vec3i q) const { return get(q) != none_; }

 private:
  static std::uint64_t width(std::int64_t lo, std::int64_t hi) {
    return static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo) + 1;
  }
  // The index of q in the box, or -1 outside it (below lo, a difference wraps past the box).
  std::int64_t slot(Vec3i q) const {
    const std::uint64_t x = static_cast<std::uint64_t>(q.x) - static_cast<std::uint64_t>(lo_.x),
                        y = static_cast<std::uint64_t>(q.y) - static_cast<std::uint64_t>(lo_.y),
                        z = static_cast<std::uint64_t>(q.z) - static_cast<std::uint64_t>(lo_.z);
    if (x >= nx_ || y >= ny_ || z >= nz_) return -1;
    return static_cast<std::int64_t>((z * ny_ + y) * nx_ + x);
  }
  Vec3i lo_{};
  std::uint64_t nx_ = 0, ny_ = 0, nz_ = 0;
  T none_{};
  std::vector<T> box_;
  std::unordered_map<Vec3i, T, Vec3iHash> far_;
};

// One of the 24 proper rotations of the cube, mapping local axes to world axes.
// Invariant: the matrix is a signed permutation with determinant +1. Rotations are
// numbered 0..23 by index(); 0 is the identity. The orientation notation names a
// rotation by where local +z and local +x point.
class Rotation {
 public:
  constexpr Rotation() = default;  // identity

  static const std::array<Rotation, 24>& all();
  static const Rotation& from_index(int index) { return all()[static_cast<std::size_t>(index)]; }
  // Local +z to z and local +x to x; nullopt when they are not perpendicular.
  static std::optional<Rotation> from_axes(Dir z, Dir x);
  // Local +z to z, local +x to the canonical in-face axis of z.
  static Rotation from_z(Dir z) { return *from_axes(z, canonical_in_face_axis(z)); }

  Dir apply(Dir local) const { return map_[static_cast<int>(local)]; }
  Vec3i apply(Vec3i v) const;
  Dir z() const { return apply(Dir::pz); }
  Dir x() const { return apply(Dir::px); }
  int index() const { return index_; }

  Rotation operator*(const Rotation& rhs) const;  // (a*b).apply(d) == a.apply(b.apply(d))
  Rotation inverse() const;
  Eigen::Matrix3d matrix() const;
  // The lattice rotation equal to m within tol, if any.
  static std::optional<Rotation> nearest(const Eigen::Matrix3d& m, double tol = 1e-6);

  friend bool operator==(const Rotation& a, const Rotation& b) { return a.index_ == b.index_; }
  friend bool operator!=(const Rotation& a, const Rotation& b) { return a.index_ != b.index_; }

 private:
  std::array<Dir, 6> map_ = kDirs;
  int index_ = 0;
  friend struct RotationTable;
};

// "{z: +x, x: +y}"
std::string to_string(const Rotation& r);

}  // namespace cellsat
