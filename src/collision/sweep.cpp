// The conservative sweep check and the clearance of an arm motion (docs/collision.md).
//
// Between two rows the joints move linearly, so a point of body b (link k, or the carried
// cells) moves at a speed of at most Σ_j |q̇_j| · R_jb, R_jb bounding its distance from
// joint j's axis: over a stretch of the motion its path is at most the stretch's bound
// β = Σ_j (Σ over segments |Δq_j|) · R_jb long. Split the stretch [a, b] at m: until m
// every point stays within β[a, m] of where it was at a, after m within β[m, b] of where
// it is at b. So the body inflated by β[a, m] at a and by β[m, b] at b covers its whole
// sweep, and when neither inflated body meets anything, nothing meets the body anywhere
// on [a, b]. A stretch whose check fails is halved, down to inflations below `epsilon`,
// where the contact is reported. Checks are boolean (FCL collide); each *track* (a body
// against the world, or a pair of bodies of the arm) is certified on its own, from the
// whole motion down, so a body far from everything costs two checks.
//
// Before those two checks a stretch of at most kHullRows rows tries one *chord hull*: on a
// joint-linear segment every point stays within a second-order bound (∝ Δq²) of the
// straight chord between its end positions, so the body's sweep lies in the hull of its
// boxes at the stretch's rows grown by that bound, and one oriented box in the axes of
// the first pose holds it. For a near-translation (a cell lifted out of its slot) that box
// is barely wider than the body, where the travel bound inflates it on every side.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "fcl_world.hpp"

namespace cellsat {

namespace {

constexpr int kLinks = 4;
constexpr int kCarried = 4;  // body index of the carried cells in the bound table
constexpr double kInf = std::numeric_limits<double>::infinity();
// The chord hull is tried on stretches of at most this many rows: its scan of the rows'
// boxes (~20 ns a row) then costs about one broadphase check; longer stretches are left to
// the travel bounds, which certify a body far from everything in two checks.
constexpr double kHullRows = 96;

std::string quoted(const std::string& id) { return "'" + id + "'"; }

// The motion's fixed geometry: link sizes, the bound table R[j][b], the carried cells'
// FCL objects.
struct Geometry {
  const ArmModel& arm;
  double hw = 0, hd = 0;
  std::array<double, kLinks> L{};
  double R[5][5] = {};  // joint j (0..4), body b (links 0..3, carried 4)
  // D[j][b] bounds the distance of body b's points from a fixed point o_j of joint j's
  // axis (o_0 = J2, o_j = points[j] for the pitch joints, o_4 = E's origin), in any pose.
  // R[j][b] bounds the distance from the axis itself; it equals D except for link 1
  // about θ1 and the carried cells about θ5, where the axis distance is smaller.
  double D[5][5] = {};
  std::array<double, kLinks> link_radius{};  // bounding sphere about each link box's centre

  explicit Geometry(const ArmModel& a, const std::vector<CarriedCell>& load) : arm(a) {
    hw = 0.5 * arm.link_width;
    hd = hw * std::sqrt(2.0);
    for (int k = 0; k < kLinks; ++k) L[static_cast<std::size_t>(k)] = arm.link_lengths[static_cast<std::size_t>(k)];
    auto sum = [&](int from, int to) {
      double s = 0;
      for (int i = from; i <= to; ++i) s += L[static_cast<std::size_t>(i)];
      return s;
    };
    // Links. Joint 0 turns about z_B, which passes through J2 (points[1]); joints 1..3
    // pitch about axes through points[1..3]. Link k starts at points[k]; its box is within
    // hypot(L_k, hd) of that start and within hd of its own axis.
    for (int k = 0; k < kLinks; ++k) {
      const double reach = std::hypot(L[static_cast<std::size_t>(k)], hd);
      R[0][k] = k == 0 ? hd : sum(1, k - 1) + reach;
      for (int j = 1; j <= k; ++j) R[j][k] = sum(j, k - 1) + reach;
      link_radius[static_cast<std::size_t>(k)] = std::hypot(0.5 * L[static_cast<std::size_t>(k)], hd);
    }
    // Carried cells: every point within r of E's origin and within rho of the z_E axis
    // (checked on the unit cubes' corners and the meshes' vertices: distances from a point
    // or an axis are convex, so the hull's extreme is at a vertex).
    double r = 0, rho = 0;
    auto see = [&](const Eigen::Vector3d& p) {
      r = std::max(r, p.norm());
      rho = std::max(rho, std::hypot(p.x(), p.y()));
    };
    for (const CarriedCell& c : load) {
      for (double x : {-0.5, 0.5})
        for (double y : {-0.5, 0.5})
          for (double z : {-0.5, 0.5}) see(c.in_end * Eigen::Vector3d(x, y, z));
      if (c.mesh)
        for (const Eigen::Vector3d& v : c.mesh->vertices) see(c.in_end * v);
    }
    R[0][kCarried] = sum(1, 3) + r;
    for (int j = 1; j <= 3; ++j) R[j][kCarried] = sum(j, 3) + r;
    R[4][kCarried] = rho;
    for (int j = 0; j < 5; ++j)
      for (int b = 0; b < 5; ++b) D[j][b] = R[j][b];
    D[0][0] = std::hypot(L[0], hd);  // from J2 (never used: no joint precedes θ1)
    D[4][kCarried] = r;
  }

  // The chord deviation (docs/collision.md §2.1): along a joint-linear stretch with joint
  // changes d[first..last] (in the frame where joint `first` is the first that moves the
  // body), every point p of body b satisfies ‖p''‖ ≤ Σ_j d_j (2 S_j D_jb + Σ_{i≥j} d_i R_ib),
  // S_j = Σ_{first≤i<j} d_i, so it stays within 1/8 of that of its chord between the
  // stretch's ends.
  double chord_deviation(const double* d, int first, int last, int b) const {
    double s = 0, acc = 0;
    for (int j = first; j <= last; ++j) {
      if (d[j] == 0) continue;
      double inner = 2 * s * D[j][b];
      for (int i = j; i <= last; ++i) inner += d[i] * R[i][b];
      acc += d[j] * inner;
      s += d[j];
    }
    return acc / 8;
  }
};

// Per-joint cumulative |Δq| along the rows, so that any stretch's bound is a difference.
struct Travel {
  std::vector<std::array<double, 5>> acc;  // acc[r][j] = Σ_{i<r} |q[i+1][j] − q[i][j]|
  const std::vector<Joints>* q = nullptr;

  explicit Travel(const std::vector<Joints>& rows) : q(&rows) {
    acc.resize(rows.size());
    acc[0].fill(0.0);
    for (std::size_t r = 1; r < rows.size(); ++r)
      for (int j = 0; j < 5; ++j)
        acc[r][static_cast<std::size_t>(j)] =
            acc[r - 1][static_cast<std::size_t>(j)] + std::abs(rows[r][j] - rows[r - 1][j]);
  }
  double at(double t, int j) const {
    const auto r = static_cast<std::size_t>(std::floor(t));
    const std::size_t last = acc.size() - 1;
    if (r >= last) return acc[last][static_cast<std::size_t>(j)];
    const double f = t - static_cast<double>(r);
    return acc[r][static_cast<std::size_t>(j)] + f * (acc[r + 1][static_cast<std::size_t>(j)] - acc[r][static_cast<std::size_t>(j)]);
  }
  Joints joints(double t) const {
    const auto r = static_cast<std::size_t>(std::floor(t));
    const std::size_t last = q->size() - 1;
    if (r >= last) return (*q)[last];
    const double f = t - static_cast<double>(r);
    if (f == 0.0) return (*q)[r];
    return (*q)[r] + f * ((*q)[r + 1] - (*q)[r]);
  }
};

// One thing to certify over the motion: body `body` against the world (frame < 0), or
// against link `frame` of the arm (in that link's frame).
struct Track {
  int body = 0;    // 0..3 links, 4 + p carried cell p
  int frame = -1;  // -1: the world; else the link it is checked against
  int first_joint = 0, last_joint = 0;  // the joints that move it in that frame
  int bound_body() const { return body < kLinks ? body : kCarried; }
};

// A box in some frame: pose of its centre and half extents.
struct BoxPose {
  Eigen::Isometry3d pose;
  Eigen::Vector3d half;
};

// The same, lighter, for the chord hulls: axes R (columns), centre c, half extents.
struct Obb {
  Eigen::Matrix3d R;
  Eigen::Vector3d c, half;
};

class Sweeper {
 public:
  Sweeper(const CollisionWorld& world, const ArmMotion& motion, const SweepOptions& options)
      : w_(world.impl()),
        world_(world),
        m_(motion),
        opt_(options),
        geo_(*motion.arm, motion.load),
        travel_(motion.rows->q),
        phases_(motion_phases(motion)) {
    const std::size_t n = motion.rows->q.size();
    rows_.reserve(n);
    for (const Joints& q : motion.rows->q) rows_.push_back(forward(*motion.arm, q));
    cube_half_ = Eigen::Vector3d::Constant(0.5 - w_.margin);
    for (const CarriedCell& c : motion.load) {
      Load l;
      if (c.mesh) {
        l.bvh = w_.cached_bvh(c.mesh.get());
        if (!l.bvh) l.bvh = make_bvh(*c.mesh);
        l.mesh = std::make_unique<FclObject>(l.bvh);
        const fcl::AABBd& box = l.bvh->aabb_local;
        l.hull_centre = 0.5 * (box.min_ + box.max_);
        l.hull_half = 0.5 * (box.max_ - box.min_);
      }
      double r = cube_half_.norm();
      if (c.mesh)
        for (const Eigen::Vector3d& v : c.mesh->vertices) r = std::max(r, v.norm());
      l.radius = r;
      load_.push_back(std::move(l));
    }
    box_a_ = std::make_shared<fcl::Boxd>(1, 1, 1);
    obj_a_ = std::make_unique<FclObject>(box_a_);
    // Tracks: every body against the world, then the pairs of the arm that may meet.
    for (int k = 0; k < kLinks; ++k) tracks_.push_back(Track{k, -1, 0, k});
    for (std::size_t p = 0; p < motion.load.size(); ++p)
      tracks_.push_back(Track{kLinks + static_cast<int>(p), -1, 0, 4});
    if (options.self_collisions) {
      tracks_.push_back(Track{2, 0, 1, 2});
      tracks_.push_back(Track{3, 0, 1, 3});
      tracks_.push_back(Track{3, 1, 2, 3});
      for (std::size_t p = 0; p < motion.load.size(); ++p)
        for (int i = 0; i < kLinks; ++i) tracks_.push_back(Track{kLinks + static_cast<int>(p), i, i + 1, 4});
    }
  }

  SweepResult run() {
    SweepResult out;
    const double last = static_cast<double>(rows_.size() - 1);
    double best = kInf;
    std::size_t best_track = tracks_.size();
    // The lead body's world track first, then the others in their order. The earliest
    // contact wins, ties to the lower track index, so the order changes only the work.
    const auto certify_track = [&](std::size_t i) {
      const Track& tr = tracks_[i];
      std::optional<Hit> hit;
      if (rows_.size() == 1)
        hit = check(tr, rows_[0], 0.0, 0.0, 0.0, 0.0) ? std::nullopt : std::optional<Hit>(last_hit_);
      else
        hit = certify(tr, 0.0, last, best, rows_.front(), rows_.back());
      if (hit && (hit->param < best || (hit->param == best && i < best_track))) {
        best = hit->param;
        best_track = i;
        out.contact = describe(tr, *hit);
        out.contact_body = tr.frame < 0 ? tr.body : -1;
      }
    };
    std::size_t lead = tracks_.size();
    for (std::size_t i = 0; i < tracks_.size(); ++i)
      if (tracks_[i].frame < 0 && tracks_[i].body == opt_.lead_body) lead = i;
    if (lead < tracks_.size()) certify_track(lead);
    for (std::size_t i = 0; i < tracks_.size(); ++i)
      if (i != lead) certify_track(i);
    out.checks = checks_;
    return out;
  }

  // The un-inflated check of one pose with the given phase filters.
  std::optional<Contact> pose(const Joints& q, bool separate, bool dock) {
    const ArmPose p = forward(*m_.arm, q);
    use_fixed_ = true;
    fixed_separate_ = separate;
    fixed_dock_ = dock;
    for (const Track& tr : tracks_)
      if (!check(tr, p, 0.0, 0.0, 0.0, 0.0)) return describe(tr, last_hit_);
    return std::nullopt;
  }

 private:
  struct Load {
    std::shared_ptr<FclMesh> bvh;
    std::unique_ptr<FclObject> mesh;
    Eigen::Vector3d hull_centre = Eigen::Vector3d::Zero(), hull_half = Eigen::Vector3d::Zero();
    double radius = 0;
  };
  struct Hit {
    double param = 0;
    WorldCell cell = kNoWorldCell;
  };

  const CollisionWorld::Impl& w_;
  const CollisionWorld& world_;
  const ArmMotion& m_;
  const SweepOptions& opt_;
  Geometry geo_;
  Travel travel_;
  MotionPhases phases_;
  std::vector<ArmPose> rows_;
  std::vector<Load> load_;
  std::vector<Track> tracks_;
  Eigen::Vector3d cube_half_;
  std::shared_ptr<fcl::Boxd> box_a_;
  std::unique_ptr<FclObject> obj_a_;
  std::size_t checks_ = 0;
  Hit last_hit_;
  bool use_fixed_ = false, fixed_separate_ = false, fixed_dock_ = false;
  const Track* cache_track_ = nullptr;  // the track whose row boxes cache_ holds
  std::array<std::vector<Obb>, 2> cache_;
  std::vector<unsigned char> cached_;  // bit part: cache_[part][r] is set
  std::vector<double> seg_dev_;  // the chord deviation of each segment, for cache_track_

  ArmPose pose_at(double t) const {
    const double r = std::floor(t);
    if (t == r) return rows_[static_cast<std::size_t>(r)];
    return forward(*m_.arm, travel_.joints(t));
  }

  // The bound on how far any point of the track's body moves over [a, b], and which joints
  // move it there (bit j). With the pose at one end of the stretch (`anchor`), the static
  // R_jb is tightened to the body's real distance from joint j's axis there plus how far
  // the later joints can move the body relative to that axis over the stretch.
  double bound(const Track& tr, double a, double b, unsigned* moving = nullptr, const ArmPose* anchor = nullptr) const {
    const int bb = tr.bound_body();
    double d[5] = {};
    unsigned mask = 0;
    for (int j = tr.first_joint; j <= tr.last_joint; ++j) {
      d[j] = travel_.at(b, j) - travel_.at(a, j);
      if (d[j] > 0) mask |= 1u << j;
    }
    if (moving) *moving = mask;
    if (mask == 0) return 0.0;
    double near[5] = {kInf, kInf, kInf, kInf, kInf};
    if (anchor) axis_distances(tr.body, *anchor, mask, near);
    double s = 0, later = 0;  // later: how far joints after j move the body about j's axis
    for (int j = tr.last_joint; j >= tr.first_joint; --j) {
      if (d[j] > 0) s += d[j] * std::min(geo_.R[j][bb], near[j] + later);
      later += d[j] * geo_.R[j][bb];
    }
    return s;
  }

  // The points whose hull contains the body: a link box's corners, a carried cell's cube
  // corners (unshrunk) and its mesh's bounding-box corners, in frame B.
  int body_points(int body, const ArmPose& p, Eigen::Vector3d* out) const {
    int n = 0;
    if (body < kLinks) {
      const double len = geo_.L[static_cast<std::size_t>(body)];
      for (double z : {0.0, len})
        for (double y : {-geo_.hw, geo_.hw})
          for (double x : {-geo_.hw, geo_.hw}) out[n++] = p.link_frames[static_cast<std::size_t>(body)] * Eigen::Vector3d(x, y, z);
      return n;
    }
    const auto c = static_cast<std::size_t>(body - kLinks);
    const Eigen::Isometry3d pose = carried_pose(p, c);
    for (double z : {-0.5, 0.5})
      for (double y : {-0.5, 0.5})
        for (double x : {-0.5, 0.5}) out[n++] = pose * Eigen::Vector3d(x, y, z);
    const Load& l = load_[c];
    if (l.mesh)
      for (double z : {-1.0, 1.0})
        for (double y : {-1.0, 1.0})
          for (double x : {-1.0, 1.0})
            out[n++] = pose * (l.hull_centre + l.hull_half.cwiseProduct(Eigen::Vector3d(x, y, z)));
    return n;
  }

  // The body's largest distance from each moving joint's axis at pose p (exact for the
  // hull: a distance from a line is convex, so its maximum is at a vertex).
  void axis_distances(int body, const ArmPose& p, unsigned mask, double* out) const {
    Eigen::Vector3d pts[16];
    const int n = body_points(body, p, pts);
    for (int j = 0; j < 5; ++j) {
      if (!(mask & (1u << j))) continue;
      Eigen::Vector3d o, u;
      if (j == 0) {
        o = p.points[0];
        u = p.link_frames[0].linear().col(2);
      } else if (j < 4) {
        o = p.points[static_cast<std::size_t>(j)];
        u = p.link_frames[static_cast<std::size_t>(j)].linear().col(0);
      } else {
        o = p.end.translation();
        u = p.end.linear().col(2);
      }
      double worst = 0;
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d v = pts[i] - o;
        worst = std::max(worst, (v - v.dot(u) * u).norm());
      }
      out[j] = worst;
    }
  }

  // Where to split [a, b]: the middle for a fraction of a segment, else the row that
  // splits the track's bound most evenly.
  double split(const Track& tr, double a, double b) const {
    if (b - a <= 1.0 + 1e-12 || std::floor(a) != a || std::floor(b) != b) return 0.5 * (a + b);
    const double total = bound(tr, a, b);
    double lo = a + 1, hi = b - 1;  // rows strictly inside
    while (lo < hi) {
      const double mid = std::floor(0.5 * (lo + hi));
      if (bound(tr, a, mid) < 0.5 * total)
        lo = mid + 1;
      else
        hi = mid;
    }
    // lo is the first row with at least half the bound behind it; its predecessor may split better.
    if (lo - 1 > a && std::abs(bound(tr, a, lo - 1) - 0.5 * total) < std::abs(bound(tr, a, lo) - 0.5 * total))
      lo -= 1;
    return lo;
  }

  // Certifies [a, b] for one track: returns the earliest contact found, or none when the
  // track's body is clear over the whole stretch. Stretches starting after `limit` (a
  // contact already found elsewhere) are not searched.
  std::optional<Hit> certify(const Track& tr, double a, double b, double limit, const ArmPose& pa,
                             const ArmPose& pb) {
    if (a > limit) return std::nullopt;
    const double m = split(tr, a, b);
    unsigned left_moving = 0, right_moving = 0;
    const double left = bound(tr, a, m, &left_moving, &pa), right = bound(tr, m, b, &right_moving, &pb);
    // First the chord hull: one check covers the whole stretch when the body's poses at
    // its rows span a box not much larger than the body (a near-translation, a slow turn).
    // Tried where it grows the body less than the travel bound's inflation would.
    if ((left > 0 || right > 0) && b - a <= kHullRows) {
      const double old_inflation = std::max(left, right);
      const Hull h = hull(tr, a, b, pa, pb, old_inflation);
      if (h.growth < old_inflation && hull_clear(tr, h, a, b)) return std::nullopt;
    }
    const bool left_clear = check(tr, pa, a, left, a, m, left_moving);
    const Hit left_hit = last_hit_;
    const bool right_clear = check(tr, pb, b, right, m, b, right_moving);
    const Hit right_hit = last_hit_;
    if (left_clear && right_clear) return std::nullopt;
    if (!left_clear && left < opt_.epsilon) return left_hit;
    const ArmPose pm = pose_at(m);
    if (!left_clear)
      if (auto h = certify(tr, a, m, limit, pa, pm)) return h;
    if (!right_clear) {
      if (right < opt_.epsilon) return right_hit;
      if (auto h = certify(tr, m, b, limit, pm, pb)) return h;
    }
    return std::nullopt;
  }

  // ---- the chord hull (docs/collision.md §2, item 3) ----------------------------------

  // The chord deviation bound of the track's body over [a, b]: on each joint-linear
  // segment r it overlaps, the segment's bound scaled by the square of the overlapped
  // fraction (the bound is a quadratic form in the joint changes); the largest.
  double deviation(const Track& tr, double a, double b, double give_up) {
    prepare(tr);
    const auto segments = static_cast<double>(seg_dev_.size());
    double worst = 0;
    for (double r = std::floor(a); r < b && r < segments; r += 1.0) {
      const double f = std::min(b, r + 1) - std::max(a, r);
      worst = std::max(worst, f * f * segment_deviation(tr, static_cast<std::size_t>(r)));
      if (worst >= give_up) break;
    }
    return worst;
  }

  // The box of the track's body (part 0: the link box or the carried cube; part 1: the
  // carried mesh's bounding box) at pose p: in frame B for a world track, in the frame of
  // link tr.frame for a self track.
  Obb body_box(const Track& tr, const ArmPose& p, int part) const {
    Eigen::Matrix3d R;
    Eigen::Vector3d c, half;
    if (tr.body < kLinks) {
      const auto k = static_cast<std::size_t>(tr.body);
      R = p.link_frames[k].linear();
      c = p.link_frames[k] * Eigen::Vector3d(0, 0, 0.5 * geo_.L[k]);
      half = Eigen::Vector3d(geo_.hw, geo_.hw, 0.5 * geo_.L[k]);
    } else {
      const auto i = static_cast<std::size_t>(tr.body - kLinks);
      const Eigen::Isometry3d pose = carried_pose(p, i);
      R = pose.linear();
      c = part == 0 ? pose.translation() : pose * load_[i].hull_centre;
      half = part == 0 ? cube_half_ : load_[i].hull_half;
    }
    if (tr.frame >= 0) {  // into link tr.frame's frame
      const Eigen::Isometry3d& f = p.link_frames[static_cast<std::size_t>(tr.frame)];
      const Eigen::Matrix3d Ft = f.linear().transpose();
      R = Ft * R;
      c = Ft * (c - f.translation());
    }
    return Obb{R, c, half};
  }

  // The per-track tables: the segments' chord deviations, and the row boxes (lazily).
  void prepare(const Track& tr) {
    if (cache_track_ == &tr) return;
    cache_track_ = &tr;
    for (auto& c : cache_) c.resize(rows_.size());
    cached_.assign(rows_.size(), 0);
    seg_dev_.assign(rows_.size() - 1, -1.0);  // computed when first asked for
  }
  double segment_deviation(const Track& tr, std::size_t r) {
    double& v = seg_dev_[r];
    if (v < 0) {
      const auto& q = m_.rows->q;
      double d[5] = {};
      for (int j = tr.first_joint; j <= tr.last_joint; ++j) d[j] = std::abs(q[r + 1][j] - q[r][j]);
      v = geo_.chord_deviation(d, tr.first_joint, tr.last_joint, tr.bound_body());
    }
    return v;
  }
  const Obb& row_box(const Track& tr, std::size_t r, int part) {
    prepare(tr);
    Obb& c = cache_[static_cast<std::size_t>(part)][r];
    if (!(cached_[r] & (1u << part))) {
      c = body_box(tr, rows_[r], part);
      cached_[r] |= static_cast<unsigned char>(1u << part);
    }
    return c;
  }

  struct Hull {
    BoxPose box, mesh;  // in the check's frame; mesh: only for a carried cell with a mesh
    bool has_mesh = false;
    double growth = kInf;  // the most any half extent grew, deviation included
  };

  // A box, in the axes of the body's box at a, holding the body's boxes at a, at every row
  // inside (a, b) and at b, grown by the chord deviation on every side. Each point of the
  // body stays within the deviation of its chord on every segment, and the chord between
  // two of the poses lies in the hull of the two boxes: the box covers the body's sweep.
  // Gives up (growth = +inf) as soon as the growth reaches `give_up`.
  Hull hull(const Track& tr, double a, double b, const ArmPose& pa, const ArmPose& pb, double give_up) {
    Hull h;
    const double dev = deviation(tr, a, b, give_up) + 1e-9;  // + rounding of the poses
    if (dev >= give_up) return h;
    h.has_mesh = tr.body >= kLinks && load_[static_cast<std::size_t>(tr.body - kLinks)].mesh != nullptr;
    double growth = 0;
    for (int part = 0; part < (h.has_mesh ? 2 : 1); ++part) {
      const Obb first = std::floor(a) == a ? row_box(tr, static_cast<std::size_t>(a), part) : body_box(tr, pa, part);
      const Eigen::Matrix3d Rt = first.R.transpose();
      Eigen::Vector3d lo = -first.half, hi = first.half;
      auto add = [&](const Obb& o) {
        const Eigen::Vector3d c = Rt * (o.c - first.c);
        const Eigen::Vector3d ext = (Rt * o.R).cwiseAbs() * o.half;
        lo = lo.cwiseMin(c - ext);
        hi = hi.cwiseMax(c + ext);
        return (0.5 * (hi - lo) - first.half).maxCoeff() + dev < give_up;
      };
      // The far end first: a body that turns or travels far gives up at once.
      if (!add(std::floor(b) == b ? row_box(tr, static_cast<std::size_t>(b), part) : body_box(tr, pb, part))) return Hull{};
      for (double r = std::floor(a) + 1; r < b; r += 1.0)
        if (!add(row_box(tr, static_cast<std::size_t>(r), part))) return Hull{};
      const Eigen::Vector3d half = 0.5 * (hi - lo);
      growth = std::max(growth, (half - first.half).maxCoeff() + dev);
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = first.R;
      pose.translation() = first.c + first.R * (0.5 * (lo + hi));
      if (tr.frame < 0) pose = m_.base_frame * pose;
      (part == 0 ? h.box : h.mesh) = BoxPose{pose, half + Eigen::Vector3d::Constant(dev)};
    }
    h.growth = growth;
    return h;
  }

  // True when the hull meets nothing (then the body is clear over the stretch); false
  // says nothing: the caller falls back to the travel bounds.
  bool hull_clear(const Track& tr, const Hull& h, double lo, double hi) {
    ++checks_;
    if (tr.frame < 0) {
      if (w_.live_count == 0) return true;
      QueryData d;
      filters(tr, lo, hi, d);
      if (!query_world(h.box, d)) return false;
      return !h.has_mesh || query_world(h.mesh, d);
    }
    // In the frame of link tr.frame, where that link's box is fixed.
    const BoxPose fixed = link_box_local(tr.frame);
    if (boxes_meet(fixed, h.box)) return false;
    return !h.has_mesh || !boxes_meet(fixed, h.mesh);
  }

  // Link k's box in its own frame.
  BoxPose link_box_local(int k) const {
    const double len = geo_.L[static_cast<std::size_t>(k)];
    return BoxPose{Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.5 * len)), Eigen::Vector3d(geo_.hw, geo_.hw, 0.5 * len)};
  }

  // Half extents of a box inflated by delta for displacements perpendicular to `axis`
  // (when `has_axis`), or in any direction.
  static Eigen::Vector3d inflate(const Eigen::Matrix3d& R, Eigen::Vector3d half, double delta, bool has_axis,
                                 const Eigen::Vector3d& axis) {
    for (int c = 0; c < 3; ++c) {
      double e = delta;
      if (has_axis) {
        const double cos_a = R.col(c).dot(axis);
        e = delta * std::sqrt(std::max(0.0, 1.0 - cos_a * cos_a));
      }
      half[c] += e;
    }
    return half;
  }

  BoxPose link_box(const ArmPose& p, int k) const {
    BoxPose b;
    const double len = geo_.L[static_cast<std::size_t>(k)];
    b.pose = p.link_frames[static_cast<std::size_t>(k)] * Eigen::Translation3d(0, 0, 0.5 * len);
    b.half = Eigen::Vector3d(geo_.hw, geo_.hw, 0.5 * len);
    return b;
  }
  Eigen::Isometry3d carried_pose(const ArmPose& p, std::size_t c) const { return p.end * m_.load[c].in_end; }

  bool check(const Track& tr, const ArmPose& p, double t, double delta, double lo, double hi, unsigned moving = 0) {
    ++checks_;
    // The direction every displacement is perpendicular to, when one joint axis (or the
    // parallel pitch axes) alone moves the body in the frame of the check.
    bool has_axis = false;
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    // From frame B to the check's frame: the world, or the link the body is checked against.
    const Eigen::Isometry3d to_frame =
        tr.frame < 0 ? m_.base_frame : p.link_frames[static_cast<std::size_t>(tr.frame)].inverse();
    if (moving != 0 && (moving & ~1u) == 0) {  // θ1 alone: about z_B
      has_axis = true;
      axis = (to_frame.linear() * Eigen::Vector3d::UnitZ()).normalized();
    } else if (moving != 0 && (moving & ~0xEu) == 0) {  // pitch joints alone: about parallel x axes
      has_axis = true;
      axis = (to_frame.linear() * p.link_frames[1].linear().col(0)).normalized();
    } else if (moving != 0 && (moving & ~0x10u) == 0) {  // θ5 alone: about z_E
      has_axis = true;
      axis = (to_frame.linear() * p.end.linear().col(2)).normalized();
    }

    if (tr.frame < 0) return check_world(tr, p, t, delta, lo, hi, has_axis, axis);
    return check_self(tr, p, t, delta, to_frame, has_axis, axis);
  }

  struct QueryData {
    fcl::CollisionRequestd request = collision_request();
    fcl::DistanceRequestd dreq = distance_request();
    WorldCell skip[2] = {kNoWorldCell, kNoWorldCell};
    FclObject* exact = nullptr;  // a carried mesh: the hull found a cell, now the mesh itself
    double exact_delta = 0;
    WorldCell hit = kNoWorldCell;
  };

  static bool on_candidate(FclObject* a, FclObject* b, void* data) {
    auto* d = static_cast<QueryData*>(data);
    FclObject* cell_obj = untag(a) != kNoWorldCell ? a : b;
    FclObject* query = cell_obj == a ? b : a;
    const WorldCell c = untag(cell_obj);
    if (c == d->skip[0] || c == d->skip[1]) return false;
    if (misses_mesh_box(query, cell_obj)) return false;
    if (const auto meet = boxes_touch(query, cell_obj)) {
      if (!*meet) return false;
    } else if (const auto mesh_meet = box_meets_mesh(query, cell_obj)) {
      if (!*mesh_meet) return false;
    } else {
      fcl::CollisionResultd r;
      if (fcl::collide(query, cell_obj, d->request, r) == 0) return false;
    }
    if (d->exact) {
      fcl::CollisionResultd re;
      if (fcl::collide(d->exact, cell_obj, d->request, re) == 0) {
        if (d->exact_delta <= 0) return false;
        fcl::DistanceResultd dr;
        if (fcl::distance(d->exact, cell_obj, d->dreq, dr) > d->exact_delta) return false;
      }
    }
    d->hit = c;
    return true;
  }

  bool query_world(const BoxPose& box, QueryData& d) {
    box_a_->side = 2 * box.half;
    box_a_->computeLocalAABB();
    obj_a_->setTransform(box.pose);
    obj_a_->computeAABB();
    w_.manager->collide(obj_a_.get(), &d, on_candidate);
    return d.hit == kNoWorldCell;
  }

  // The cells a world check of the track over [lo, hi] skips: link 1's base cell, and the
  // docking cells where the options say so.
  void filters(const Track& tr, double lo, double hi, QueryData& d) const {
    const bool separate = use_fixed_ ? fixed_separate_ : hi <= static_cast<double>(phases_.separate_end);
    const bool dock = use_fixed_ ? fixed_dock_ : lo >= static_cast<double>(phases_.dock_begin);
    if (tr.body == 0) d.skip[0] = m_.base_cell;
    if (tr.body == 3 && opt_.ignore_docking_cells) {
      if (separate) d.skip[0] = m_.from_cell;
      if (dock) d.skip[1] = m_.to_cell;
    }
  }

  bool check_world(const Track& tr, const ArmPose& p, double t, double delta, double lo, double hi, bool has_axis,
                   const Eigen::Vector3d& axis) {
    if (w_.live_count == 0) return true;
    QueryData d;
    filters(tr, lo, hi, d);
    bool clear = true;
    if (tr.body < kLinks) {
      BoxPose b = link_box(p, tr.body);
      b.pose = m_.base_frame * b.pose;
      b.half = inflate(b.pose.linear(), b.half, delta, has_axis, axis);
      clear = query_world(b, d);
    } else {
      const auto c = static_cast<std::size_t>(tr.body - kLinks);
      const Eigen::Isometry3d pose = m_.base_frame * carried_pose(p, c);
      clear = query_world(BoxPose{pose, inflate(pose.linear(), cube_half_, delta, has_axis, axis)}, d);
      const Load& l = load_[c];
      if (clear && l.mesh) {
        // The mesh's local bounding box, inflated, finds the candidates; the mesh itself
        // decides (a contact when it comes within delta).
        l.mesh->setTransform(pose);
        l.mesh->computeAABB();
        d.exact = l.mesh.get();
        d.exact_delta = delta;
        BoxPose hull{pose * Eigen::Translation3d(l.hull_centre), l.hull_half + Eigen::Vector3d::Constant(delta)};
        clear = query_world(hull, d);
      }
    }
    if (!clear) last_hit_ = Hit{t, d.hit};
    return clear;
  }

  // Two boxes meet when no separating axis parts them (as in boxes_touch).
  static bool boxes_meet(const BoxPose& a, const BoxPose& b) { return !boxes_apart(a.pose, a.half, b.pose, b.half); }

  // Body tr.body against link tr.frame, in that link's frame (which moves with joints up to
  // tr.frame, so only the later joints move the body there).
  bool check_self(const Track& tr, const ArmPose& p, double t, double delta, const Eigen::Isometry3d& to_frame,
                  bool has_axis, const Eigen::Vector3d& axis) {
    BoxPose fixed = link_box(p, tr.frame);
    fixed.pose = to_frame * fixed.pose;
    // Quick rejection by the moving body's bounding sphere against the fixed box.
    Eigen::Vector3d centre;
    double radius = 0;
    if (tr.body < kLinks) {
      const double len = geo_.L[static_cast<std::size_t>(tr.body)];
      centre = to_frame * (p.link_frames[static_cast<std::size_t>(tr.body)] * Eigen::Vector3d(0, 0, 0.5 * len));
      radius = geo_.link_radius[static_cast<std::size_t>(tr.body)];
    } else {
      const auto c = static_cast<std::size_t>(tr.body - kLinks);
      centre = to_frame * carried_pose(p, c).translation();
      radius = load_[c].radius;
    }
    const Eigen::Vector3d local = fixed.pose.inverse() * centre;
    const double gap = (local.cwiseAbs() - fixed.half).cwiseMax(0.0).norm();
    if (gap > radius + std::sqrt(3.0) * delta + 1e-9) return true;

    bool meet = false;
    if (tr.body < kLinks) {
      BoxPose moving = link_box(p, tr.body);
      moving.pose = to_frame * moving.pose;
      moving.half = inflate(moving.pose.linear(), moving.half, delta, has_axis, axis);
      meet = boxes_meet(fixed, moving);
    } else {
      const auto c = static_cast<std::size_t>(tr.body - kLinks);
      const Eigen::Isometry3d pose = to_frame * carried_pose(p, c);
      meet = boxes_meet(fixed, BoxPose{pose, inflate(pose.linear(), cube_half_, delta, has_axis, axis)});
      const Load& l = load_[c];
      if (!meet && l.mesh) {
        box_a_->side = 2 * fixed.half;
        box_a_->computeLocalAABB();
        obj_a_->setTransform(fixed.pose);
        l.mesh->setTransform(pose);
        fcl::CollisionResultd r;
        meet = fcl::collide(l.mesh.get(), obj_a_.get(), collision_request(), r) > 0;
        if (!meet && delta > 0) {
          fcl::DistanceResultd dr;
          meet = fcl::distance(l.mesh.get(), obj_a_.get(), distance_request(), dr) <= delta;
        }
      }
    }
    if (meet) last_hit_ = Hit{t, kNoWorldCell};
    return !meet;
  }

  Contact describe(const Track& tr, const Hit& h) const {
    Contact c;
    c.param = h.param;
    c.row = static_cast<std::size_t>(std::floor(h.param));
    const auto& t = m_.rows->t;
    if (c.row + 1 < t.size()) {
      const double f = h.param - static_cast<double>(c.row);
      c.time = t[c.row] + f * (t[c.row + 1] - t[c.row]);
    } else {
      c.row = t.size() - 1;
      c.time = t.back();
    }
    auto body_name = [&](int b) {
      if (b < kLinks) return "link " + std::to_string(b + 1);
      return "carried cell " + quoted(m_.load[static_cast<std::size_t>(b - kLinks)].id);
    };
    if (tr.frame < 0) {
      c.kind = tr.body < kLinks ? Contact::Kind::link_cell : Contact::Kind::carried_cell;
      c.cell = h.cell;
      c.what = body_name(tr.body) + " meets cell " + quoted(world_.id(h.cell));
    } else {
      c.kind = tr.body < kLinks ? Contact::Kind::link_link : Contact::Kind::carried_link;
      c.what = body_name(tr.body) + " meets link " + std::to_string(tr.frame + 1);
    }
    if (tr.body < kLinks) {
      c.link = tr.frame < 0 ? tr.body + 1 : tr.frame + 1;
      if (tr.frame >= 0) c.other_link = tr.body + 1;
    } else {
      c.carried = tr.body - kLinks;
      if (tr.frame >= 0) c.link = tr.frame + 1;
    }
    if (tr.frame >= 0 && tr.body < kLinks)
      c.what = "link " + std::to_string(tr.frame + 1) + " meets link " + std::to_string(tr.body + 1);
    return c;
  }
};

bool valid_motion(const ArmMotion& m) {
  return m.arm && m.rows && !m.rows->q.empty() && m.rows->t.size() == m.rows->q.size();
}

}  // namespace

MotionPhases motion_phases(const ArmMotion& motion) {
  if (motion.phases) return *motion.phases;
  MotionPhases ph;
  if (!valid_motion(motion)) return ph;
  const auto& q = motion.rows->q;
  const std::size_t n = q.size();
  const double reach = motion.arm->approach + 1e-6;
  const Eigen::Vector3d first = forward_end(*motion.arm, q.front()).translation();
  const Eigen::Vector3d last = forward_end(*motion.arm, q.back()).translation();
  std::size_t s = 0;
  while (s + 1 < n && (forward_end(*motion.arm, q[s + 1]).translation() - first).norm() <= reach) ++s;
  std::size_t d = n - 1;
  while (d > 0 && (forward_end(*motion.arm, q[d - 1]).translation() - last).norm() <= reach) --d;
  ph.separate_end = s;
  ph.dock_begin = d;
  return ph;
}

namespace {
// travel_bounds with the geometry already built (a clearance needs it for every segment).
std::array<double, 5> segment_bounds(const Geometry& g, const Joints& a, const Joints& b) {
  std::array<double, 5> out{};
  for (int body = 0; body < 5; ++body) {
    const int last = body < kLinks ? body : 4;
    for (int j = 0; j <= last; ++j) out[static_cast<std::size_t>(body)] += std::abs(b[j] - a[j]) * g.R[j][body];
  }
  return out;
}
}  // namespace

std::array<double, 5> travel_bounds(const ArmModel& arm, const std::vector<CarriedCell>& load, const Joints& a,
                                    const Joints& b) {
  return segment_bounds(Geometry(arm, load), a, b);
}

std::array<double, 5> chord_deviation_bounds(const ArmModel& arm, const std::vector<CarriedCell>& load,
                                             const Joints& a, const Joints& b, int in_link) {
  const Geometry g(arm, load);
  double d[5];
  for (int j = 0; j < 5; ++j) d[j] = std::abs(b[j] - a[j]);
  std::array<double, 5> out{};
  const int first = std::clamp(in_link + 1, 0, 4);
  for (int body = first; body < 5; ++body)
    out[static_cast<std::size_t>(body)] = g.chord_deviation(d, first, body < kLinks ? body : 4, body);
  return out;
}

SweepResult check_sweep(const CollisionWorld& world, const ArmMotion& motion, const SweepOptions& options) {
  if (!valid_motion(motion)) {
    SweepResult r;
    r.contact = Contact{};
    r.contact->what = "the motion has no rows";
    return r;
  }
  try {
    Sweeper s(world, motion, options);
    return s.run();
  } catch (const std::exception& e) {
    SweepResult r;  // never called free on a failure
    r.contact = Contact{};
    r.contact->what = std::string("the collision check failed: ") + e.what();
    return r;
  }
}

std::optional<Contact> check_pose(const CollisionWorld& world, const ArmMotion& motion, const Joints& q,
                                  bool separate, bool dock, const SweepOptions& options) {
  if (!motion.arm) {
    Contact c;
    c.what = "no arm model";
    return c;
  }
  // One row: the pose itself (the filters come from the flags, not from phases).
  const JointTrajectory one_row{{0.0}, {q}};
  ArmMotion one = motion;
  one.rows = &one_row;
  one.phases = MotionPhases{0, 0};
  try {
    Sweeper s(world, one, options);
    return s.pose(q, separate, dock);
  } catch (const std::exception& e) {
    Contact c;
    c.what = std::string("the collision check failed: ") + e.what();
    return c;
  }
}

// ---- clearance -----------------------------------------------------------------------

namespace {

struct NearData {
  fcl::DistanceRequestd request = distance_request();
  WorldCell skip = kNoWorldCell;
  double best = kInf;
  WorldCell nearest = kNoWorldCell;
};

bool on_near(FclObject* a, FclObject* b, void* data, double& dist) {
  auto* d = static_cast<NearData*>(data);
  FclObject* cell_obj = untag(a) != kNoWorldCell ? a : b;
  FclObject* query = cell_obj == a ? b : a;
  const WorldCell c = untag(cell_obj);
  if (c == d->skip || mesh_farther_than(query, cell_obj, d->best) || box_farther_than(query, cell_obj, d->best)) {
    dist = d->best;
    return false;
  }
  fcl::DistanceResultd r;
  double v = fcl::distance(query, cell_obj, d->request, r);
  if (v < 0) v = 0;
  if (v < d->best) {
    d->best = v;
    d->nearest = c;
  }
  dist = d->best;
  return d->best <= 0;
}

}  // namespace

Clearance motion_clearance(const CollisionWorld& world, const ArmMotion& motion, ClearanceMeasure measure) {
  Clearance out;
  if (!valid_motion(motion)) return out;
  const CollisionWorld::Impl& w = world.impl();
  if (w.live_count == 0) return out;
  try {
    const MotionPhases ph = motion_phases(motion);
    const std::size_t lo = std::min(ph.separate_end, ph.dock_begin), hi = std::max(ph.separate_end, ph.dock_begin);
    const auto& q = motion.rows->q;
    const Geometry geo(*motion.arm, motion.load);
    const double hw = geo.hw, m = w.margin;
    auto box = std::make_shared<fcl::Boxd>(1, 1, 1);
    FclObject obj(box);
    std::vector<std::shared_ptr<FclMesh>> keep;
    std::vector<std::unique_ptr<FclObject>> meshes;
    for (const CarriedCell& c : motion.load) {
      if (!c.mesh) {
        meshes.emplace_back();
        continue;
      }
      auto bvh = w.cached_bvh(c.mesh.get());
      if (!bvh) bvh = make_bvh(*c.mesh);
      keep.push_back(bvh);
      meshes.push_back(std::make_unique<FclObject>(bvh));
    }
    auto near_distance = [&](FclObject& o, WorldCell not_this, WorldCell* nearest) {
      o.computeAABB();
      NearData d;
      d.skip = not_this;
      w.manager->distance(&o, &d, on_near);
      ++out.queries;
      *nearest = d.nearest;
      return d.best;
    };
    // seg[r - lo]: the travel bounds of segment r → r + 1, each computed once.
    std::vector<std::array<double, 5>> seg(hi - lo);
    for (std::size_t r = lo; r < hi; ++r) seg[r - lo] = segment_bounds(geo, q[r], q[r + 1]);
    // least_only: per measured thing (links, then each carried cell's box and mesh), its
    // distance where last measured and the travel bound since.
    const bool least = measure == ClearanceMeasure::least_only;
    constexpr double kTolerance = 1e-6;  // FCL's rounding, so a skip never changes the least
    std::vector<double> last_d(kLinks + 2 * motion.load.size(), kInf), moved(last_d.size(), 0.0);
    for (std::size_t r = lo; r <= hi; ++r) {
      // The travel bound of half of each adjacent segment inside [lo, hi].
      std::array<double, 5> half{};
      for (std::size_t i = 0; i < 5; ++i) {
        if (r > lo) half[i] = std::max(half[i], 0.5 * seg[r - 1 - lo][i]);
        if (r < hi) half[i] = std::max(half[i], 0.5 * seg[r - lo][i]);
      }
      // Whether thing `t` (travel-bound body `b`) can be left unmeasured at this row.
      const auto skip = [&](std::size_t t, std::size_t b) {
        if (!least || r == lo) return false;
        moved[t] += seg[r - 1 - lo][b];
        const double floor = last_d[t] - moved[t];
        if (!(floor > out.rows_min + kTolerance)) return false;
        out.lower_bound = std::min(out.lower_bound, floor - half[b]);
        return true;
      };
      const auto measured = [&](std::size_t t, double d) {
        last_d[t] = d;
        moved[t] = 0.0;
        return d;
      };
      std::optional<ArmPose> pose_here;
      const auto pose_at_row = [&]() -> const ArmPose& {
        if (!pose_here) pose_here = forward(*motion.arm, q[r]);
        return *pose_here;
      };
      auto note = [&](double d, double slack, WorldCell cell, int body) {
        if (d < out.rows_min) {
          out.rows_min = d;
          out.row = r;
          out.what = (body < kLinks ? "link " + std::to_string(body + 1)
                                    : "carried cell '" + motion.load[static_cast<std::size_t>(body - kLinks)].id + "'") +
                     " to cell '" + (cell == kNoWorldCell ? std::string() : world.id(cell)) + "'";
        }
        out.lower_bound = std::min(out.lower_bound, d - slack);
      };
      for (int k = 0; k < kLinks; ++k) {
        const auto t = static_cast<std::size_t>(k);
        if (skip(t, t)) continue;
        const double len = geo.L[t];
        box->side = Eigen::Vector3d(2 * hw, 2 * hw, len);
        box->computeLocalAABB();
        obj.setTransform(motion.base_frame * pose_at_row().link_frames[t] * Eigen::Translation3d(0, 0, 0.5 * len));
        WorldCell nearest = kNoWorldCell;
        const double d = measured(t, near_distance(obj, k == 0 ? motion.base_cell : kNoWorldCell, &nearest));
        note(d, half[t], nearest, k);
      }
      for (std::size_t c = 0; c < motion.load.size(); ++c) {
        const std::size_t t_box = kLinks + 2 * c, t_mesh = t_box + 1;
        const bool skip_box = skip(t_box, kCarried), skip_mesh = !meshes[c] || skip(t_mesh, kCarried);
        if (skip_box && skip_mesh) continue;
        const Eigen::Isometry3d pose = motion.base_frame * pose_at_row().end * motion.load[c].in_end;
        const int name = kLinks + static_cast<int>(c);
        WorldCell nearest = kNoWorldCell;
        if (!skip_box) {
          box->side = Eigen::Vector3d::Constant(1.0 - 2 * m);
          box->computeLocalAABB();
          obj.setTransform(pose);
          note(measured(t_box, near_distance(obj, kNoWorldCell, &nearest)), half[4], nearest, name);
        }
        if (!skip_mesh) {
          meshes[c]->setTransform(pose);
          note(measured(t_mesh, near_distance(*meshes[c], kNoWorldCell, &nearest)), half[4], nearest, name);
        }
      }
    }
  } catch (const std::exception&) {
    out.rows_min = out.lower_bound = -kInf;  // unknown: never more clearance than there is
    out.what = "the clearance query failed";
  }
  return out;
}

}  // namespace cellsat
