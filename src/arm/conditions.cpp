// Operating conditions of the assembling cell (the paper's W_w for crawling and W_c for
// carrying, §III): the targets the arm reaches from a base site in a few canonical local
// geometries of the lattice, each counted once. docs/kinematics.md §5 defines the
// geometries, the dedupe rule and the screens, and lists the result.
//
// Frame and cells: everything is in the base site's frame B. The base site is the +z face
// of the base cell, offset (0,0,0), whose centre is at (0,0,-0.5); offset o names the
// cell centred at (o.x, o.y, o.z - 0.5). Position (0,0,1) is where the base end sits, so
// every geometry leaves it empty. A geometry is a predicate "is offset o occupied" over
// the whole lattice (half-spaces cut by a feature along x_B), so no face is free merely
// because a finite box ended there.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "cellsat/arm.hpp"

namespace cellsat {

namespace {

enum class Family { flat, convex_edge, concave_corner, step_up, step_down, gap };
constexpr std::array<Family, 6> kFamilies = {Family::flat,    Family::convex_edge, Family::concave_corner,
                                             Family::step_up, Family::step_down,   Family::gap};

const char* name(Family f) {
  switch (f) {
    case Family::flat: return "flat";
    case Family::convex_edge: return "convex edge";
    case Family::concave_corner: return "concave corner";
    case Family::step_up: return "step up";
    case Family::step_down: return "step down";
    default: return "gap";
  }
}

// One instance of a family: d is the feature's column along x_B (the last column of the
// top, or the last floor column before a wall), s the step height or gap width.
struct Geometry {
  Family family = Family::flat;
  int d = 0, s = 0;

  bool occupied(const Vec3i& o) const {
    const std::int64_t x = o.x, z = o.z;
    switch (family) {
      case Family::flat: return z <= 0;                               // the half-space under the base
      case Family::convex_edge: return z <= 0 && x <= d;              // the top ends at column d
      case Family::concave_corner: return z <= 0 || x >= d + 1;       // an unbounded wall after column d
      case Family::step_up: return z <= 0 || (x >= d + 1 && z <= s);  // the floor rises by s after d
      case Family::step_down: return z <= -s || (z <= 0 && x <= d);   // the floor drops by s after d
      default: return z <= 0 && !(x >= d + 1 && x <= d + s);          // a bottomless trench, s wide, after d
    }
  }
};

// The instances of a family, in the order "first occurrence" refers to: d, then s.
std::vector<Geometry> instances(Family f, int radius) {
  std::vector<Geometry> out;
  if (f == Family::flat) return {Geometry{f, 0, 0}};
  const bool sized = f == Family::step_up || f == Family::step_down || f == Family::gap;
  for (int d = 0; d <= radius; ++d) {
    if (!sized) {
      out.push_back({f, d, 0});
      continue;
    }
    for (int s = 1; s <= radius; ++s) out.push_back({f, d, s});
  }
  return out;
}

// The symmetries of the base site: the 4 rotations about z_B and the 4 reflections in
// planes through z_B, as 2x2 signed permutations of (x, y); z is kept.
struct Sym {
  int a, b, c, e;  // (x, y) -> (a x + b y, c x + e y)
};
constexpr std::array<Sym, 8> kD4 = {{{1, 0, 0, 1},    // identity
                                      {0, -1, 1, 0},   // +90° about z_B
                                      {-1, 0, 0, -1},  // 180°
                                      {0, 1, -1, 0},   // -90°
                                      {1, 0, 0, -1},   // y -> -y
                                      {-1, 0, 0, 1},   // x -> -x
                                      {0, 1, 1, 0},    // x <-> y
                                      {0, -1, -1, 0}}};
using Key = std::tuple<std::int64_t, std::int64_t, std::int64_t, int>;
Key key_of(const RelativeSite& t) { return {t.cell.x, t.cell.y, t.cell.z, -static_cast<int>(t.face)}; }

RelativeSite apply(const Sym& g, const RelativeSite& t) {
  const auto mx = [&](const Vec3i& v) { return Vec3i{g.a * v.x + g.b * v.y, g.c * v.x + g.e * v.y, v.z}; };
  const Vec3i nf = mx(unit(t.face));
  const Dir face = nf.x ? make_dir(0, static_cast<int>(nf.x)) : nf.y ? make_dir(1, static_cast<int>(nf.y)) : t.face;
  return {mx(t.cell), face};
}

// The orbit's canonical element: its largest by (x, y, z, -face), so x >= y >= 0.
RelativeSite canonical(const RelativeSite& t) {
  RelativeSite best = t;
  for (const Sym& g : kD4)
    if (key_of(apply(g, t)) > key_of(best)) best = apply(g, t);
  return best;
}

// ---- Screens -------------------------------------------------------------------------

// An oriented box: centre, axes (columns), half extents.
struct Box {
  Eigen::Vector3d c;
  Eigen::Matrix3d r;
  Eigen::Vector3d h;
};

// Separating-axis test: true when the interiors overlap by more than eps along every one
// of the 15 candidate axes.
bool overlap(const Box& a, const Box& b, double eps = 1e-9) {
  const Eigen::Vector3d t = b.c - a.c;
  std::array<Eigen::Vector3d, 15> axes;
  int n = 0;
  for (int i = 0; i < 3; ++i) axes[static_cast<std::size_t>(n++)] = a.r.col(i);
  for (int i = 0; i < 3; ++i) axes[static_cast<std::size_t>(n++)] = b.r.col(i);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) axes[static_cast<std::size_t>(n++)] = a.r.col(i).cross(b.r.col(j));
  for (const Eigen::Vector3d& l : axes) {
    const double len = l.norm();
    if (len < 1e-9) continue;  // parallel edges: covered by the face axes
    const Eigen::Vector3d u = l / len;
    double ra = 0.0, rb = 0.0;
    for (int i = 0; i < 3; ++i) {
      ra += a.h[i] * std::abs(a.r.col(i).dot(u));
      rb += b.h[i] * std::abs(b.r.col(i).dot(u));
    }
    if (std::abs(t.dot(u)) >= ra + rb - eps) return false;
  }
  return true;
}

constexpr double kMargin = 0.01;  // DESIGN §4: cells shrink by 0.01 so touching faces do not count

Box cell_box(const Vec3i& o) {
  return {Eigen::Vector3d(static_cast<double>(o.x), static_cast<double>(o.y), static_cast<double>(o.z) - 0.5),
          Eigen::Matrix3d::Identity(), Eigen::Vector3d::Constant(0.5 - kMargin)};
}

std::array<Box, 4> link_boxes(const ArmModel& arm, const ArmPose& pose) {
  std::array<Box, 4> out;
  for (std::size_t k = 0; k < 4; ++k) {
    const double len = arm.link_lengths[k];
    out[k] = {pose.link_frames[k] * Eigen::Vector3d(0.0, 0.0, 0.5 * len), pose.link_frames[k].linear(),
              Eigen::Vector3d(0.5 * arm.link_width, 0.5 * arm.link_width, 0.5 * len)};
  }
  return out;
}

// Whether the docked arm at q is free of the structure, of itself (non-adjacent links)
// and, when carrying, of the payload (links 1-3; link 4 is docked on it).
bool docked_pose_clear(const ArmModel& arm, const Geometry& g, const ArmPose& pose, const Vec3i* payload) {
  const std::array<Box, 4> links = link_boxes(arm, pose);
  for (std::size_t k = 0; k < 4; ++k) {
    // Cells whose box can meet link k: those within its bounding box, grown by one.
    const double pad = arm.link_width + 1.0;
    const Eigen::Vector3d lo = pose.points[k].cwiseMin(pose.points[k + 1]).array() - pad;
    const Eigen::Vector3d hi = pose.points[k].cwiseMax(pose.points[k + 1]).array() + pad;
    const auto first = [](double v) { return static_cast<std::int64_t>(std::floor(v)); };
    const auto last = [](double v) { return static_cast<std::int64_t>(std::ceil(v)); };
    for (std::int64_t x = first(lo.x()); x <= last(hi.x()); ++x)
      for (std::int64_t y = first(lo.y()); y <= last(hi.y()); ++y)
        for (std::int64_t z = first(lo.z()); z <= last(hi.z()); ++z) {
          const Vec3i o{x, y, z};
          if (g.occupied(o) && overlap(links[k], cell_box(o))) return false;
        }
    if (payload && k < 3 && overlap(links[k], cell_box(*payload))) return false;
  }
  for (auto [i, j] : {std::pair<std::size_t, std::size_t>{0, 2}, {0, 3}, {1, 3}})
    if (overlap(links[i], links[j])) return false;
  return true;
}

bool docked_clear(const ArmModel& arm, const Geometry& g, const RelativeSite& t, const DockSolutions& sols,
                  const Vec3i* payload) {
  // On the base axis with z_E along it (site centre at x = y = 0 on a ±z face) θ1 is
  // free and IK returns four planes for the whole family: turn the arm through the circle
  // (θ5 turns x_E back onto the key, and the link boxes do not depend on θ5).
  const bool free_theta1 = t.cell.x == 0 && t.cell.y == 0 && axis_of(t.face) == 2;
  const int turns = free_theta1 ? 720 : 1;
  for (int i = 0; i < sols.count; ++i)
    for (int k = 0; k < turns; ++k) {
      Joints q = sols.q[static_cast<std::size_t>(i)];
      q[0] += 2.0 * kPi * k / turns;  // FK does not care about the wrap
      if (docked_pose_clear(arm, g, forward(arm, q), payload)) return true;
    }
  return false;
}

// IK at every 0.01 of the straight 0.2 approach along the target's normal, for one key.
bool approach_reachable(const ArmModel& arm, const RelativeSite& t) {
  const int steps = std::max(1, static_cast<int>(std::ceil(arm.approach / 0.01)));
  for (int key = 0; key < 4; ++key) {
    bool ok = true;
    for (int i = 1; i <= steps && ok; ++i) {
      Eigen::Isometry3d pose = dock_pose(t, key);
      pose.translation() += (arm.approach * i / steps) * unit(t.face).cast();
      ok = inverse(arm, pose).count > 0;
    }
    if (ok) return true;
  }
  return false;
}

// The targets of one geometry instance, before symmetry: crawling, a free face of a
// structure cell; carrying, an empty position next to the structure and a grip face
// towards an empty position. ReachTable::reachable adds the base-end exclusions.
template <typename F>
void for_each_target(const ReachTable& table, const Geometry& g, bool carrying, F&& f) {
  const int r = table.radius();
  for (int z = -r; z <= r; ++z)
    for (int y = -r; y <= r; ++y)
      for (int x = -r; x <= r; ++x) {
        const Vec3i o{x, y, z};
        if (g.occupied(o) == carrying) continue;  // a structure cell to crawl to, an empty position to carry to
        if (carrying && std::none_of(kDirs.begin(), kDirs.end(), [&](Dir d) { return g.occupied(step(o, d)); }))
          continue;  // the payload must dock to the structure
        for (Dir face : kDirs) {
          if (g.occupied(step(o, face))) continue;
          const RelativeSite t{o, face};
          if (table.reachable(t, carrying)) f(t);
        }
      }
}

}  // namespace

std::vector<OperatingCondition> operating_conditions(const ArmModel& arm, bool carrying) {
  const ReachTable table(arm);
  std::vector<OperatingCondition> out;
  // A condition is a relative site up to the 8 symmetries of the base site: the arm's
  // motions to t and to g(t) are congruent (reach is invariant under them). It is listed
  // once, under the first family where it occurs; of its pictures there (instance and
  // target), the one shown passes the most screens, then is head-on, then comes first.
  struct Picture {
    RelativeSite t;
    Geometry g;
    int order = 0;  // the instance's place in the family's order
    bool approach_clear = false, docked_clear = false, head_on = false;
    auto rank() const {
      return std::make_tuple(approach_clear && docked_clear, docked_clear, approach_clear, head_on, -order, key_of(t));
    }
  };
  std::set<Key> seen;  // every orbit of the earlier families
  for (Family f : kFamilies) {
    std::set<Key> here;
    std::map<Key, std::vector<Picture>> fresh;  // this family's new orbits and their pictures
    int order = 0;
    for (const Geometry& g : instances(f, table.radius())) {
      for_each_target(table, g, carrying, [&](const RelativeSite& t) {
        const Key orbit = key_of(canonical(t));
        here.insert(orbit);
        if (!seen.count(orbit)) fresh[orbit].push_back({t, g, order});
      });
      ++order;
    }
    std::vector<OperatingCondition> family;
    for (auto& entry : fresh) {
      std::vector<Picture>& pictures = entry.second;
      const Picture* best = nullptr;
      std::map<Key, DockSolutions> ik;  // per target: the orbit's images have their own joints
      for (Picture& p : pictures) {
        auto it = ik.find(key_of(p.t));
        if (it == ik.end()) it = ik.emplace(key_of(p.t), inverse_dock(arm, p.t)).first;
        p.approach_clear = !p.g.occupied(step(step(p.t.cell, p.t.face), p.t.face));
        p.docked_clear = docked_clear(arm, p.g, p.t, it->second, carrying ? &p.t.cell : nullptr);
        p.head_on = carrying && p.g.occupied(step(p.t.cell, opposite(p.t.face)));
        if (!best || p.rank() > best->rank()) best = &p;
      }
      OperatingCondition c;
      c.geometry = name(f);
      c.target = best->t;
      c.distance = best->g.d;
      c.size = best->g.s;
      c.solutions = ik[key_of(best->t)].count;
      c.approach_reachable = approach_reachable(arm, best->t);
      c.approach_clear = best->approach_clear;
      c.docked_clear = best->docked_clear;
      c.head_on = best->head_on;
      family.push_back(c);
    }
    std::sort(family.begin(), family.end(), [](const OperatingCondition& a, const OperatingCondition& b) {
      const RelativeSite &s = a.target, &t = b.target;
      return std::make_tuple(static_cast<int>(s.face), s.cell.z, s.cell.y, s.cell.x) <
             std::make_tuple(static_cast<int>(t.face), t.cell.z, t.cell.y, t.cell.x);
    });
    out.insert(out.end(), family.begin(), family.end());
    seen.insert(here.begin(), here.end());
  }
  return out;
}

}  // namespace cellsat
