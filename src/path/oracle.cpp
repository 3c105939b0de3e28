// The motion oracle (docs/path-planning.md): whether one step of the arm is possible in
// the context of one body state. Cheap filters first (sites, the reach table, IK at the
// target), then plan_checked_step_motion against the body without the carried cell. Every
// answer is cached under the edge's key (op, base, from, to or landing, start posture).
#include "cellsat/path.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <utility>

namespace cellsat {

std::string_view to_string(PathFailure f) {
  switch (f) {
    case PathFailure::none: return "none";
    case PathFailure::invalid_request: return "invalid request";
    case PathFailure::not_reachable: return "not reachable";
    case PathFailure::body_breaks: return "body breaks";
    case PathFailure::motion: return "no motion";
    case PathFailure::posture: return "posture";
    case PathFailure::unreachable: return "unreachable";
    case PathFailure::budget: return "budget";
    case PathFailure::stopped: return "stopped";
  }
  return "unknown";
}

namespace {

StepOutcome fail(PathFailure f, std::string reason, MotionFailure m = MotionFailure::none) {
  StepOutcome o;
  o.failure = f;
  o.motion_failure = m;
  o.reason = std::move(reason);
  return o;
}

std::string quoted(const Site& s) { return "'" + s.cell + "' " + std::string(to_string(s.face)); }

void put_site(std::string& k, const Site& s) {
  k += s.cell;
  k += '\x1f';
  k += static_cast<char>('0' + static_cast<int>(s.face));
  k += '|';
}

void put_joints(std::string& k, const Joints& q) {
  for (int j = 0; j < 5; ++j) {
    char b[sizeof(double)];
    const double v = q[j];
    std::memcpy(b, &v, sizeof b);
    k.append(b, sizeof b);
  }
}

std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// The edge's own seed: FNV-1a of its key, mixed with the oracle's seed.
std::uint64_t edge_seed(std::uint64_t seed, const std::string& key) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (unsigned char c : key) {
    h ^= c;
    h *= 0x100000001B3ull;
  }
  return mix(h ^ mix(seed));
}

double wrap_pi(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

MotionOracle::MotionOracle(Configuration body, ArmModel arm, JointPlanOptions options, std::uint64_t seed)
    : body_(std::move(body)), arm_(arm), options_(std::move(options)), seed_(seed), reach_(arm_) {
  for (const RelativeSite& r : reach_.sites()) {
    const Eigen::Vector3d c = r.cell.cast() + 0.5 * unit(r.face).cast() - Eigen::Vector3d(0, 0, 0.5);
    reach_radius_ = std::max(reach_radius_, c.norm());
  }
  world_ = std::make_unique<CollisionWorld>(body_);
}

MotionOracle::~MotionOracle() = default;

std::optional<Vec3i> MotionOracle::end_position(const Site& s) const {
  const CellIndex i = body_.find(s.cell);
  if (i == kNoCell) return std::nullopt;
  return front_of(body_, i, s.face);
}

bool MotionOracle::free_site(const Site& s, std::optional<Vec3i> other_end) const {
  const CellIndex i = body_.find(s.cell);
  if (i == kNoCell || !body_.has_interface(i, s.face)) return false;
  const Vec3i f = front_of(body_, i, s.face);
  if (body_.occupied(f)) return false;
  return !(other_end && *other_end == f);
}

std::vector<Site> MotionOracle::crawl_targets(const Site& base, const Site& from) const {
  std::vector<Site> out;
  const CellIndex b = body_.find(base.cell);
  if (b == kNoCell) return out;
  const Vec3i bat = body_.cell(b).at;
  const Vec3i base_end = front_of(body_, b, base.face);
  for (const RelativeSite& r : reach_.sites()) {
    const auto [at, face] = absolute_site(bat, base.face, r);
    const CellIndex c = body_.at(at);
    if (c == kNoCell) continue;
    Site s{body_.cell(c).id, face};
    if (s == from || !free_site(s, base_end)) continue;
    out.push_back(std::move(s));
  }
  return out;
}

std::optional<Joints> MotionOracle::docked_posture(const Site& base, const Site& other, const Joints& near) const {
  const CellIndex b = body_.find(base.cell), o = body_.find(other.cell);
  if (b == kNoCell || o == kNoCell) return std::nullopt;
  const RelativeSite rel = relative_site(body_.cell(b).at, base.face, body_.cell(o).at, other.face);
  const auto choices = dock_choices(arm_, rel, kAnyKey, near);
  if (choices.empty()) return std::nullopt;
  return choices.front().q;
}

// The chain T = Rz(θ1) Tz(L1) Rx(θ2) Tz(L2) Rx(θ3) Tz(L3) Rx(θ4) Tz(L4) Rz(θ5) read backwards
// and conjugated by the flip F = Rx(π) is Rz(θ5) Tz(L4) Rx(−θ4) Tz(L3) Rx(−θ3) Tz(L2) Rx(−θ2)
// Tz(L1) Rz(θ1): the same chain when the link lengths are symmetric, from the frame E·F (at the
// other site, z along its normal) to B·F (docked at the old base). That frame is the other
// site's frame B' turned by φ (a multiple of π/2) about its normal, so θ1' = θ5 + φ. The new
// end's roll takes −φ too, θ5' = θ1 − φ: it turns the docked end by a quarter turns only (the
// interface is 4-fold, the links do not move), and makes the switch an involution, so
// switching back returns q itself.
std::optional<Joints> MotionOracle::switch_base(const Site& base, const Site& other, const Joints& q) const {
  const auto& L = arm_.link_lengths;
  if (std::abs(L[0] - L[3]) > 1e-12 || std::abs(L[1] - L[2]) > 1e-12) return std::nullopt;
  const CellIndex b = body_.find(base.cell), o = body_.find(other.cell);
  if (b == kNoCell || o == kNoCell) return std::nullopt;
  const Vec3i bat = body_.cell(b).at, oat = body_.cell(o).at;
  const Eigen::Isometry3d B = site_frame(bat, base.face);
  const Eigen::Isometry3d E = B * forward_end(arm_, q);
  if (!docks_at(E, oat, other.face)) return std::nullopt;
  Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
  F.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Isometry3d B2 = site_frame(oat, other.face);
  const Eigen::Matrix3d R = (B2.inverse() * E * F).linear();
  const double phi = std::atan2(R(1, 0), R(0, 0));
  Joints r;
  r << wrap_pi(q[4] + phi), -q[3], -q[2], -q[1], wrap_pi(q[0] - phi);
  if (!arm_.within_limits(r)) {
    // A roll at ±π by rounding: take the other end of its range.
    for (int j : {0, 4})
      if (std::abs(std::abs(r[j]) - kPi) < 1e-9) r[j] = r[j] > 0 ? kPi : -kPi;
    if (!arm_.within_limits(r)) return std::nullopt;
  }
  // The physical posture must be the same: points reversed, ends docked.
  const ArmPose p = forward(arm_, q), p2 = forward(arm_, r);
  for (int i = 0; i < 5; ++i)
    if (((B * p.points[static_cast<std::size_t>(i)]) - (B2 * p2.points[static_cast<std::size_t>(4 - i)])).norm() > 1e-9)
      return std::nullopt;
  if (!docks_at(B2 * p2.end, bat, base.face)) return std::nullopt;
  return r;
}

std::optional<DockedState> MotionOracle::canonical(const DockedState& s) const {
  const auto less = [](const Site& a, const Site& b) {
    return a.cell != b.cell ? a.cell < b.cell : static_cast<int>(a.face) < static_cast<int>(b.face);
  };
  if (!less(s.sites[1], s.sites[0])) return s;
  const auto q = switch_base(s.sites[0], s.sites[1], s.q);
  if (!q) return std::nullopt;
  return DockedState{{s.sites[1], s.sites[0]}, *q};
}

std::string MotionOracle::state_key(const DockedState& s) const {
  std::string k;
  put_site(k, s.sites[0]);
  put_site(k, s.sites[1]);
  for (int j = 0; j < 5; ++j) {
    k += std::to_string(static_cast<long long>(std::llround(s.q[j] * 1e9)));
    k += ',';
  }
  return k;
}

const StepOutcome& MotionOracle::remember(std::string key, StepOutcome outcome) {
  return cache_.emplace(std::move(key), std::move(outcome)).first->second;
}

const StepOutcome& MotionOracle::crawl(const Site& base, const Site& from, const Site& to, const Joints& start) {
  std::string key = "crawl|";
  put_site(key, base);
  put_site(key, from);
  put_site(key, to);
  put_joints(key, start);
  if (auto it = cache_.find(key); it != cache_.end()) {
    ++stats_.cache_hits;
    return it->second;
  }
  StepOutcome o;
  try {
    o = evaluate_crawl(base, from, to, start, edge_seed(seed_, key));
  } catch (const std::exception& e) {
    o = fail(PathFailure::motion, std::string("internal error: ") + e.what(), MotionFailure::internal);
  } catch (...) {
    o = fail(PathFailure::motion, "internal error", MotionFailure::internal);
  }
  return remember(std::move(key), std::move(o));
}

const StepOutcome& MotionOracle::carry(const Site& base, const Site& grip, Vec3i at, const Rotation& orientation,
                                       const Joints& start) {
  std::string key = "carry|";
  put_site(key, base);
  put_site(key, grip);
  key += to_string(at) + "|" + std::to_string(orientation.index()) + "|";
  put_joints(key, start);
  if (auto it = cache_.find(key); it != cache_.end()) {
    ++stats_.cache_hits;
    return it->second;
  }
  StepOutcome o;
  try {
    o = evaluate_carry(base, grip, at, orientation, start, edge_seed(seed_, key));
  } catch (const std::exception& e) {
    o = fail(PathFailure::motion, std::string("internal error: ") + e.what(), MotionFailure::internal);
  } catch (...) {
    o = fail(PathFailure::motion, "internal error", MotionFailure::internal);
  }
  return remember(std::move(key), std::move(o));
}

StepOutcome MotionOracle::evaluate_crawl(const Site& base, const Site& from, const Site& to, const Joints& start,
                                         std::uint64_t seed) {
  const CellIndex b = body_.find(base.cell), f = body_.find(from.cell), t = body_.find(to.cell);
  if (b == kNoCell || f == kNoCell || t == kNoCell)
    return fail(PathFailure::invalid_request, "a site of the crawl is on a cell that is not in the body");
  const Vec3i base_end = front_of(body_, b, base.face);
  if (!free_site(base) || !free_site(from, base_end))
    return fail(PathFailure::invalid_request, "the docked sites " + quoted(base) + " and " + quoted(from) + " are not free");
  if (to == from) return fail(PathFailure::invalid_request, "the crawl goes nowhere");
  if (!free_site(to, base_end))
    return fail(PathFailure::invalid_request, "target " + quoted(to) + " is not a free site");
  const Vec3i bat = body_.cell(b).at, fat = body_.cell(f).at, tat = body_.cell(t).at;
  const Eigen::Isometry3d B = site_frame(bat, base.face);
  if (!arm_.within_limits(start) || !docks_at(B * forward_end(arm_, start), fat, from.face))
    return fail(PathFailure::invalid_request, "the start posture is not docked at " + quoted(from));
  const RelativeSite rel = relative_site(bat, base.face, tat, to.face);
  if (!reach_.reachable(rel)) {
    ++stats_.reach_rejections;
    return fail(PathFailure::not_reachable, quoted(to) + " is out of the arm's reach from " + quoted(base));
  }
  StepMotionRequest r;
  r.base_cell = bat;
  r.base_face = base.face;
  r.from_cell = fat;
  r.from_face = from.face;
  r.to_cell = tat;
  r.to_face = to.face;
  r.start = start;
  MotionScene scene;
  scene.world = world_.get();
  scene.base_cell = b;
  scene.from_cell = f;
  scene.to_cell = t;
  ++stats_.evaluations;
  CheckedMotionResult m = plan_checked_step_motion(arm_, r, scene, options_, seed);
  if (!m)
    return fail(PathFailure::motion,
                "crawl " + quoted(from) + " -> " + quoted(to) + " from base " + quoted(base) + ": " + m.reason,
                m.failure);
  StepOutcome o;
  Step st;
  st.op = StepOp::crawl;
  st.base = base;
  st.from = from;
  st.to = to;
  st.clearance = m.motion->clearance;
  st.joints = std::move(m.motion->motion.candidates[m.motion->motion.chosen].rows);
  o.step = std::move(st);
  return o;
}

StepOutcome MotionOracle::evaluate_carry(const Site& base, const Site& grip, Vec3i at, const Rotation& orientation,
                                         const Joints& start, std::uint64_t seed) {
  const CellIndex b = body_.find(base.cell), x = body_.find(grip.cell);
  if (b == kNoCell || x == kNoCell)
    return fail(PathFailure::invalid_request, "a site of the carry is on a cell that is not in the body");
  if (b == x) return fail(PathFailure::invalid_request, "the base end stands on the carried cell");
  const Vec3i base_end = front_of(body_, b, base.face);
  if (!free_site(base) || !free_site(grip, base_end))
    return fail(PathFailure::invalid_request, "the docked sites " + quoted(base) + " and " + quoted(grip) + " are not free");
  const Cell& held = body_.cell(x);
  if (at != held.at && body_.occupied(at))
    return fail(PathFailure::invalid_request, "the landing position " + to_string(at) + " is occupied");
  if (at == base_end)
    return fail(PathFailure::invalid_request, "the cell would land where the base end sits, " + to_string(at));
  const Dir landing_face = orientation.apply(held.orientation.inverse().apply(grip.face));
  const Vec3i moving_end = step(at, landing_face);
  if (moving_end == base_end)
    return fail(PathFailure::invalid_request, "after landing the moving end would sit where the base end is");
  {
    std::vector<bool> removed(body_.size(), false);
    removed[x] = true;
    if (!body_.is_connected(removed))
      return fail(PathFailure::body_breaks, "without '" + held.id + "' the body falls apart");
    Configuration after(body_.catalog_ptr());
    for (CellIndex i = 0; i < body_.size(); ++i) {
      Cell c = body_.cell(i);
      if (i == x) {
        c.at = at;
        c.orientation = orientation;
      }
      if (after.add(std::move(c))) return fail(PathFailure::invalid_request, "the landing overlaps a cell");
    }
    if (auto d = after.validate(false))
      return fail(PathFailure::body_breaks, "after landing '" + held.id + "': " + d->message);
    if (after.occupied(moving_end))
      return fail(PathFailure::invalid_request, "after landing the grip face faces a cell");
  }
  const Vec3i bat = body_.cell(b).at;
  const Eigen::Isometry3d B = site_frame(bat, base.face);
  const Eigen::Isometry3d end_start = B * forward_end(arm_, start);
  if (!arm_.within_limits(start) || !docks_at(end_start, held.at, grip.face))
    return fail(PathFailure::invalid_request, "the start posture is not docked at " + quoted(grip));
  const Eigen::Isometry3d held_pose = cell_pose(held.at, held.orientation);
  const auto goal = carry_goal(end_start, held_pose, at, orientation);
  if (!goal || goal->to_cell != at || goal->to_face != landing_face)
    return fail(PathFailure::invalid_request, "the carry's landing pose is not on the lattice");
  if (!reach_.reachable(bat, base.face, at, landing_face, true)) {
    ++stats_.reach_rejections;
    return fail(PathFailure::not_reachable,
                "landing '" + held.id + "' at " + to_string(at) + " is out of the arm's reach from " + quoted(base));
  }
  StepMotionRequest r;
  r.base_cell = bat;
  r.base_face = base.face;
  r.from_cell = held.at;
  r.from_face = grip.face;
  r.to_cell = at;
  r.to_face = landing_face;
  r.start = start;
  r.end_rotation = goal->end_rotation;
  r.payload_world.push_back(held_pose);
  MotionScene scene;
  scene.world = world_.get();
  scene.base_cell = b;
  scene.load_ids.push_back(held.id);
  scene.load_meshes.push_back(body_.type_of(x).mesh_geometry);
  // The world without the carried cell, for this evaluation only.
  world_->remove_cell(x);
  struct Restore {
    CollisionWorld* w;
    WorldCell c;
    Vec3i at;
    Rotation o;
    ~Restore() { w->restore_cell(c, at, o); }
  } restore{world_.get(), x, held.at, held.orientation};
  ++stats_.evaluations;
  CheckedMotionResult m = plan_checked_step_motion(arm_, r, scene, options_, seed);
  if (!m)
    return fail(PathFailure::motion,
                "carry of '" + held.id + "' to " + to_string(at) + " from base " + quoted(base) + ": " + m.reason,
                m.failure);
  StepOutcome o;
  Step st;
  st.op = StepOp::carry;
  st.base = base;
  st.from = grip;
  st.to = Site{held.id, landing_face};
  st.moved.push_back(MovedCell{held.id, at, orientation});
  st.clearance = m.motion->clearance;
  st.joints = std::move(m.motion->motion.candidates[m.motion->motion.chosen].rows);
  o.step = std::move(st);
  return o;
}

}  // namespace cellsat
