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
    case PathFailure::no_landing: return "no landing";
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

// The collision world without some cells (the carried ones) while it lives.
class WithoutCells {
 public:
  WithoutCells(CollisionWorld& world, const Configuration& body, const std::vector<CellIndex>& cells)
      : world_(world), body_(body) {
    for (CellIndex i : cells) {
      world_.remove_cell(i);
      cells_.push_back(i);
    }
  }
  ~WithoutCells() {
    for (CellIndex i : cells_) world_.restore_cell(i, body_.cell(i).at, body_.cell(i).orientation);
  }
  WithoutCells(const WithoutCells&) = delete;
  WithoutCells& operator=(const WithoutCells&) = delete;

 private:
  CollisionWorld& world_;
  const Configuration& body_;
  std::vector<CellIndex> cells_;
};

}  // namespace

MotionOracle::MotionOracle(Configuration body, ArmModel arm, JointPlanOptions options, std::uint64_t seed)
    : MotionOracle(std::move(body), arm, std::move(options), seed, nullptr) {}

MotionOracle::MotionOracle(Configuration body, ArmModel arm, JointPlanOptions options, std::uint64_t seed,
                           std::shared_ptr<const ReachTable> reach)
    : body_(std::move(body)), arm_(arm), options_(std::move(options)), seed_(seed), reach_(std::move(reach)) {
  if (!reach_) reach_ = std::make_shared<const ReachTable>(arm_);
  if (!options_.straight_cache) options_.straight_cache = make_straight_cache();
  for (const RelativeSite& r : reach_->sites()) {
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

int MotionOracle::site_index(const Site& s) const {
  const CellIndex i = body_.find(s.cell);
  return i == kNoCell ? -1 : static_cast<int>(i) * 6 + static_cast<int>(s.face);
}

std::vector<int> MotionOracle::hops_to(const std::vector<Site>& goals) const {
  const std::size_t n = body_.size() * 6;
  if (!site_links_built_) {
    // Links both ways: the reach table is asked from each free site as a base.
    site_links_.assign(n, {});
    for (CellIndex i = 0; i < body_.size(); ++i)
      for (Dir d : kDirs) {
        if (!body_.has_interface(i, d) || body_.occupied(front_of(body_, i, d))) continue;
        const int a = static_cast<int>(i) * 6 + static_cast<int>(d);
        for (const RelativeSite& r : reach_->sites()) {
          const auto [at, face] = absolute_site(body_.cell(i).at, d, r);
          const CellIndex c = body_.at(at);
          if (c == kNoCell || !body_.has_interface(c, face) || body_.occupied(front_of(body_, c, face))) continue;
          const int b = static_cast<int>(c) * 6 + static_cast<int>(face);
          site_links_[static_cast<std::size_t>(a)].push_back(b);
          site_links_[static_cast<std::size_t>(b)].push_back(a);
        }
      }
    for (std::vector<int>& links : site_links_) {  // a link both ways was added twice
      std::sort(links.begin(), links.end());
      links.erase(std::unique(links.begin(), links.end()), links.end());
    }
    site_links_built_ = true;
  }
  std::vector<int> hops(n, -1);
  std::vector<int> frontier;
  for (const Site& g : goals) {
    const int k = site_index(g);
    if (k < 0 || hops[static_cast<std::size_t>(k)] == 0) continue;
    hops[static_cast<std::size_t>(k)] = 0;
    frontier.push_back(k);
  }
  for (std::size_t h = 0; h < frontier.size(); ++h) {
    const int k = frontier[h];
    for (int j : site_links_[static_cast<std::size_t>(k)])
      if (hops[static_cast<std::size_t>(j)] < 0) {
        hops[static_cast<std::size_t>(j)] = hops[static_cast<std::size_t>(k)] + 1;
        frontier.push_back(j);
      }
  }
  return hops;
}

std::vector<Site> MotionOracle::crawl_targets(const Site& base, const Site& from) const {
  std::vector<Site> out;
  const CellIndex b = body_.find(base.cell);
  if (b == kNoCell) return out;
  const Vec3i bat = body_.cell(b).at;
  const Vec3i base_end = front_of(body_, b, base.face);
  for (const RelativeSite& r : reach_->sites()) {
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

std::optional<Joints> MotionOracle::leavable_posture(const std::array<Site, 2>& sites, bool* stuck) const {
  if (stuck) *stuck = false;
  const CellIndex i = body_.find(sites[0].cell), j = body_.find(sites[1].cell);
  if (i == kNoCell || j == kNoCell) return std::nullopt;
  const Vec3i a = body_.cell(i).at, b = body_.cell(j).at;
  const RelativeSite ab = relative_site(a, sites[0].face, b, sites[1].face);
  const RelativeSite ba = relative_site(b, sites[1].face, a, sites[0].face);
  const std::vector<DockChoice> choices = dock_choices(arm_, ab, kAnyKey, Joints::Zero());
  bool all_outside = !choices.empty();
  for (const DockChoice& c : choices) {
    const MotionFailure first = separate_failure(arm_, ab, c.q, options_);
    if (first == MotionFailure::none) return c.q;
    const auto q_other = switch_base(sites[0], sites[1], c.q);
    const MotionFailure second = q_other ? separate_failure(arm_, ba, *q_other, options_) : first;
    if (second == MotionFailure::none) return c.q;
    all_outside = all_outside && first == MotionFailure::separate_unreachable &&
                  second == MotionFailure::separate_unreachable;
  }
  if (stuck) *stuck = all_outside;
  return std::nullopt;
}

std::size_t MotionOracle::free_crawls(const DockedState& s, std::size_t targets, std::size_t enough,
                                      const std::function<bool()>& stop) {
  std::size_t found = 0;
  bool stopped = false;
  const auto moves = [&](const Site& base, const Site& end, const Joints& q) {
    std::size_t tried = 0;
    for (const Site& to : crawl_targets(base, end)) {
      if (found >= enough || ++tried > targets || (stop && (stopped = stop()))) break;
      if (crawl(base, end, to, q)) ++found;
    }
  };
  moves(s.sites[0], s.sites[1], s.q);
  if (found >= enough || stopped) return found;
  if (const auto back = switch_base(s.sites[0], s.sites[1], s.q)) moves(s.sites[1], s.sites[0], *back);
  return found;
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

namespace {

std::string crawl_key(const Site& base, const Site& from, const Site& to, const Joints& start) {
  std::string key = "crawl|";
  put_site(key, base);
  put_site(key, from);
  put_site(key, to);
  put_joints(key, start);
  return key;
}

// One key for carries and group carries: `cells` empty for a carry of the grip's cell.
std::string carry_key(const Site& base, const Site& grip, const std::vector<std::string>& cells, Vec3i at,
                      const Rotation& orientation, const Joints& start) {
  std::string key = cells.empty() ? "carry|" : "group|";
  put_site(key, base);
  put_site(key, grip);
  for (const std::string& c : cells) {
    key += c;
    key += '\x1e';
  }
  if (!cells.empty()) key += "|";
  key += to_string(at) + "|" + std::to_string(orientation.index()) + "|";
  put_joints(key, start);
  return key;
}

template <class F>
StepOutcome guarded(F&& f) {
  try {
    return f();
  } catch (const std::exception& e) {
    return fail(PathFailure::motion, std::string("internal error: ") + e.what(), MotionFailure::internal);
  } catch (...) {
    return fail(PathFailure::motion, "internal error", MotionFailure::internal);
  }
}

// Failures of a motion that do not depend on its start posture (MotionFailure).
bool dock_fails_anywhere(MotionFailure f) {
  return f == MotionFailure::no_target_ik || f == MotionFailure::dock_unreachable ||
         f == MotionFailure::dock_discontinuous || f == MotionFailure::dock_collision;
}

}  // namespace

void MotionOracle::restart() {
  ++search_;
  stats_ = OracleStats{};
  stuck_on_.clear();
  landings_met_.clear();
}

const StepOutcome* MotionOracle::known_dock_failure(const std::string& dock) const {
  const auto it = dock_fails_.find(dock);
  return it != dock_fails_.end() && it->second.search == search_ ? &it->second.outcome : nullptr;
}

void MotionOracle::learn_dock_failure(const std::string& dock, const StepOutcome& outcome) {
  // The first failure learned in a search stands for the rest of it.
  auto [it, added] = dock_fails_.try_emplace(dock, DockFailure{outcome, search_});
  if (!added && it->second.search != search_) it->second = DockFailure{outcome, search_};
}

const StepOutcome* MotionOracle::refused_by_dock(const std::string& dock) {
  if (recording_) recording_->dock = dock;
  const StepOutcome* d = known_dock_failure(dock);
  if (d) {
    ++stats_.dock_rejections;
    if (recording_) recording_->rejected = true;
  }
  return d;
}

void MotionOracle::learn_from(const std::string& dock, const StepOutcome& out) {
  if (out || !dock_fails_anywhere(out.motion_failure)) return;
  learn_dock_failure(dock, out);
  if (recording_) recording_->taught = true;
}

template <class F>
const StepOutcome& MotionOracle::ask(std::string key, F&& compute) {
  if (auto it = cache_.find(key); it != cache_.end()) {
    Known& k = it->second;
    if (k.search == search_) {
      ++stats_.cache_hits;
      return k.outcome;
    }
    // Asked by an earlier search: what a new oracle would do now. A dock failure this search
    // knows refuses it; else it costs what it cost then, without planning the motion again,
    // unless it was refused then by a dock failure this search has not met (then it is
    // evaluated below).
    k.search = search_;
    if (const StepOutcome* d = k.dock.empty() ? nullptr : known_dock_failure(k.dock)) {
      ++stats_.dock_rejections;
      k.outcome = *d;
      k.rejected = true;
      k.taught = k.evaluated = k.reach_rejected = false;
      k.stuck_on.clear();
      return k.outcome;
    }
    if (!k.rejected) {
      if (k.evaluated) {
        ++stats_.evaluations;
        ++stats_.reused;
      }
      if (k.reach_rejected) ++stats_.reach_rejections;
      if (!k.stuck_on.empty()) ++stuck_on_[k.stuck_on];
      if (k.taught) learn_dock_failure(k.dock, k.outcome);
      return k.outcome;
    }
    cache_.erase(it);
  }
  Known k;
  k.search = search_;
  struct Recording {
    Known*& at;
    Known* outer;
    ~Recording() { at = outer; }
  } recording{recording_, recording_};
  recording_ = &k;
  k.outcome = guarded(compute);
  return cache_.emplace(std::move(key), std::move(k)).first->second.outcome;
}

const StepOutcome& MotionOracle::crawl(const Site& base, const Site& from, const Site& to, const Joints& start) {
  std::string key = crawl_key(base, from, to, start);
  const std::uint64_t seed = edge_seed(seed_, key);
  return ask(std::move(key), [&] {
    // The dock phase is planned from the target's docking solutions alone (the start only
    // orders them), so a dock that failed for all of them fails from every start.
    const std::string dock = quoted(base) + '>' + quoted(to);
    if (const StepOutcome* d = refused_by_dock(dock)) return *d;
    StepOutcome out = evaluate_crawl(base, from, to, start, seed);
    learn_from(dock, out);
    return out;
  });
}

const StepOutcome& MotionOracle::carry(const Site& base, const Site& grip, Vec3i at, const Rotation& orientation,
                                       const Joints& start) {
  std::string key = carry_key(base, grip, {}, at, orientation, start);
  const std::uint64_t seed = edge_seed(seed_, key);
  return ask(std::move(key), [&] { return carry_of(base, grip, {}, at, orientation, start, seed); });
}

const StepOutcome& MotionOracle::carry_group(const Site& base, const Site& grip, const std::vector<std::string>& cells,
                                             Vec3i at, const Rotation& orientation, const Joints& start) {
  if (cells.size() == 1 && cells[0] == grip.cell) return carry(base, grip, at, orientation, start);
  if (cells.empty()) return ask("group|", [] { return fail(PathFailure::invalid_request, "the group is empty"); });
  std::string key = carry_key(base, grip, cells, at, orientation, start);
  const std::uint64_t seed = edge_seed(seed_, key);
  return ask(std::move(key), [&] { return carry_of(base, grip, cells, at, orientation, start, seed); });
}

// `cells` empty: the grip's own cell alone (a carry).
StepOutcome MotionOracle::carry_of(const Site& base, const Site& grip, const std::vector<std::string>& cells, Vec3i at,
                                   const Rotation& orientation, const Joints& start, std::uint64_t seed) {
  std::vector<CellIndex> group;
  if (cells.empty()) {
    const CellIndex x = body_.find(grip.cell);
    if (x == kNoCell) return fail(PathFailure::invalid_request, "a site of the carry is on a cell that is not in the body");
    group.push_back(x);
    return evaluate_carry(base, grip, group, at, orientation, start, seed);
  }
  std::vector<bool> seen(body_.size(), false);
  for (const std::string& c : cells) {
    const CellIndex i = body_.find(c);
    if (i == kNoCell || seen[i])
      return fail(PathFailure::invalid_request,
                  "the group names '" + c + "', which is not in the body or is named twice");
    seen[i] = true;
    group.push_back(i);
  }
  return evaluate_carry(base, grip, group, at, orientation, start, seed);
}

bool MotionOracle::landing_docks_from(const Site& base, const Site& grip, Vec3i at, const Rotation& orientation) {
  const CellIndex b = body_.find(base.cell), x = body_.find(grip.cell);
  if (b == kNoCell || x == kNoCell || b == x) return true;  // not a carry: its evaluation says why
  const Cell& held = body_.cell(x);
  const Dir landed = (orientation * held.orientation.inverse()).apply(grip.face);  // the grip's side after landing
  // A cell without a functional mesh is a cube to the sweep, the same in every orientation:
  // only the side the grip faces after landing matters, whichever face it is.
  std::string key;
  if (!body_.type_of(x).mesh_geometry) {
    key = "cube|";
    put_site(key, base);
    key += to_string(at) + "|" + std::string(to_string(landed));
  } else {
    key = carry_key(base, grip, {}, at, orientation, Joints::Zero());
  }
  const auto answer = [&](const LandingDocks& d) {
    for (const std::string& id : d.met) ++landings_met_[id];
    return d.docks;
  };
  if (auto it = docks_.find(key); it != docks_.end()) return answer(it->second);
  LandingDocks d;
  d.docks = [&] {
    try {
      LandingRequest r;
      r.base_cell = body_.cell(b).at;
      r.base_face = base.face;
      r.to_cell = at;
      r.to_face = landed;
      r.payload_landed.push_back(cell_pose(at, orientation));
      MotionScene scene;
      scene.world = world_.get();
      scene.base_cell = b;
      scene.load_ids.push_back(held.id);
      scene.load_meshes.push_back(body_.type_of(x).mesh_geometry);
      const WithoutCells without(*world_, body_, {x});
      return landing_docks(arm_, r, scene, options_, &d.met);
    } catch (...) {
      return true;
    }
  }();
  if (d.docks) d.met.clear();
  return answer(docks_.emplace(std::move(key), std::move(d)).first->second);
}

StepOutcome MotionOracle::reevaluate(const Step& step, const Joints& start, CandidatePick pick) {
  const CandidatePick kept = options_.pick;
  options_.pick = pick;
  struct Reset {
    JointPlanOptions& o;
    CandidatePick p;
    ~Reset() { o.pick = p; }
  } reset{options_, kept};
  if (step.op == StepOp::crawl) {
    const std::string key = crawl_key(step.base, step.from, step.to, start);
    return guarded([&] { return evaluate_crawl(step.base, step.from, step.to, start, edge_seed(seed_, key)); });
  }
  if (step.moved.empty()) return fail(PathFailure::invalid_request, "the carry moves no cell");
  std::vector<std::string> cells;
  if (step.op == StepOp::carry_group || step.moved.size() != 1 || step.moved[0].cell != step.from.cell)
    for (const MovedCell& m : step.moved) cells.push_back(m.cell);
  const Vec3i at = step.moved[0].at;
  const Rotation& orientation = step.moved[0].orientation;
  const std::string key = carry_key(step.base, step.from, cells, at, orientation, start);
  return guarded([&] { return carry_of(step.base, step.from, cells, at, orientation, start, edge_seed(seed_, key)); });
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
  if (!reach_->reachable(rel)) {
    ++stats_.reach_rejections;
    if (recording_) recording_->reach_rejected = true;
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
  if (recording_) recording_->evaluated = true;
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
  if (!std::isnan(m.motion->clearance)) st.clearance = m.motion->clearance;  // NaN: first_free, unmeasured
  st.joints = std::move(m.motion->motion.candidates[m.motion->motion.chosen].rows);
  o.step = std::move(st);
  return o;
}

// The body's part of a carry's validity: the group hangs together, the body holds without
// it and after it lands at `moved`. nullopt: it does.
std::optional<StepOutcome> MotionOracle::check_landing_body(const std::vector<CellIndex>& group,
                                                            const std::vector<bool>& in_group,
                                                            const std::vector<MovedCell>& moved,
                                                            const std::string& what) const {
  if (group.size() != 1) {
    std::vector<bool> outside(body_.size(), true);
    for (CellIndex i : group) outside[i] = false;
    CellIndex count = 0;
    body_.components(outside, &count);
    if (count != 1) return fail(PathFailure::invalid_request, "the group's cells are not connected among themselves");
  }
  if (!body_.is_connected(in_group)) return fail(PathFailure::body_breaks, "without " + what + " the body falls apart");
  Configuration after(body_.catalog_ptr());
  for (CellIndex i = 0; i < body_.size(); ++i)
    if (!in_group[i] && after.add(body_.cell(i))) return fail(PathFailure::invalid_request, "the body overlaps itself");
  for (std::size_t k = 0; k < group.size(); ++k) {
    Cell c = body_.cell(group[k]);
    c.at = moved[k].at;
    c.orientation = moved[k].orientation;
    if (after.add(std::move(c))) return fail(PathFailure::invalid_request, "the landing overlaps a cell");
  }
  if (auto d = after.validate(false)) return fail(PathFailure::body_breaks, "after landing " + what + ": " + d->message);
  return std::nullopt;
}

// The group `group` (indices; group[0] the reference, landing at `at` in `orientation`)
// moves rigidly with the end docked at `grip` (on one of its cells). One cell: a carry.
StepOutcome MotionOracle::evaluate_carry(const Site& base, const Site& grip, const std::vector<CellIndex>& group,
                                         Vec3i at, const Rotation& orientation, const Joints& start,
                                         std::uint64_t seed) {
  const CellIndex b = body_.find(base.cell), x = body_.find(grip.cell);
  if (b == kNoCell || x == kNoCell)
    return fail(PathFailure::invalid_request, "a site of the carry is on a cell that is not in the body");
  std::vector<bool> in_group(body_.size(), false);
  for (CellIndex i : group) in_group[i] = true;
  const bool single = group.size() == 1;
  const std::string what = single ? "'" + body_.cell(x).id + "'" : "the group of '" + body_.cell(group[0]).id + "'";
  if (!in_group[x]) return fail(PathFailure::invalid_request, "the grip " + quoted(grip) + " is not on a group cell");
  if (in_group[b]) return fail(PathFailure::invalid_request, "the base end stands on the carried cell");
  const Vec3i base_end = front_of(body_, b, base.face);
  if (!free_site(base) || !free_site(grip, base_end))
    return fail(PathFailure::invalid_request, "the docked sites " + quoted(base) + " and " + quoted(grip) + " are not free");
  const Cell& held = body_.cell(x);
  const Cell& ref = body_.cell(group[0]);
  // The rigid motion: D turns the reference's orientation into `orientation`, positions
  // turn about the reference's centre and follow it to `at`.
  const Rotation D = orientation * ref.orientation.inverse();
  const auto moved_at = [&](const Cell& c) { return at + D.apply(c.at - ref.at); };
  const Vec3i held_at = moved_at(held);
  const Rotation held_orientation = D * held.orientation;
  const Dir landing_face = D.apply(grip.face);
  const Vec3i moving_end = step(held_at, landing_face);
  if (moving_end == base_end)
    return fail(PathFailure::invalid_request, "after landing the moving end would sit where the base end is");
  std::vector<MovedCell> moved;
  bool moves = false;
  for (CellIndex i : group) {
    const Cell& c = body_.cell(i);
    const Vec3i p = moved_at(c);
    const Rotation r = D * c.orientation;
    moves = moves || p != c.at || r != c.orientation;
    if (p == base_end)
      return fail(PathFailure::invalid_request, "'" + c.id + "' would land where the base end sits, " + to_string(p));
    const CellIndex there = body_.at(p);
    if (there != kNoCell && !in_group[there])
      return fail(PathFailure::invalid_request, "the landing position " + to_string(p) + " of '" + c.id +
                                                    "' is occupied by '" + body_.cell(there).id + "'");
    moved.push_back(MovedCell{c.id, p, r});
  }
  if (!moves) return fail(PathFailure::invalid_request, "the carry moves nothing");
  // Whether the body holds together without the group and after it lands depends on the
  // group and its landing alone, not on the base, the grip or the start posture: a search
  // asks it again for every base and posture it tries, so it is answered once.
  std::string body_key;
  for (CellIndex i : group) body_key += std::to_string(i) + ",";
  body_key += "|" + to_string(at) + "|" + std::to_string(orientation.index());
  auto checked = body_checks_.find(body_key);
  if (checked == body_checks_.end())
    checked = body_checks_.emplace(std::move(body_key), check_landing_body(group, in_group, moved, what)).first;
  if (checked->second) return *checked->second;
  const CellIndex facing = body_.at(moving_end);
  const bool end_faces_cell =
      (facing != kNoCell && !in_group[facing]) ||
      std::any_of(moved.begin(), moved.end(), [&](const MovedCell& m) { return m.at == moving_end; });
  if (end_faces_cell) return fail(PathFailure::invalid_request, "after landing the grip face faces a cell");
  const Vec3i bat = body_.cell(b).at;
  const Eigen::Isometry3d B = site_frame(bat, base.face);
  const Eigen::Isometry3d end_start = B * forward_end(arm_, start);
  if (!arm_.within_limits(start) || !docks_at(end_start, held.at, grip.face))
    return fail(PathFailure::invalid_request, "the start posture is not docked at " + quoted(grip));
  const Eigen::Isometry3d held_pose = cell_pose(held.at, held.orientation);
  const auto goal = carry_goal(end_start, held_pose, held_at, held_orientation);
  if (!goal || goal->to_cell != held_at || goal->to_face != landing_face)
    return fail(PathFailure::invalid_request, "the carry's landing pose is not on the lattice");
  if (!reach_->reachable(bat, base.face, held_at, landing_face, true)) {
    ++stats_.reach_rejections;
    if (recording_) recording_->reach_rejected = true;
    return fail(PathFailure::not_reachable,
                "landing " + what + " at " + to_string(at) + " is out of the arm's reach from " + quoted(base));
  }
  StepMotionRequest r;
  r.base_cell = bat;
  r.base_face = base.face;
  r.from_cell = held.at;
  r.from_face = grip.face;
  r.to_cell = held_at;
  r.to_face = landing_face;
  r.start = start;
  r.end_rotation = goal->end_rotation;
  MotionScene scene;
  scene.world = world_.get();
  scene.base_cell = b;
  for (CellIndex i : group) {
    const Cell& c = body_.cell(i);
    r.payload_world.push_back(cell_pose(c.at, c.orientation));
    scene.load_ids.push_back(c.id);
    scene.load_meshes.push_back(body_.type_of(i).mesh_geometry);
  }
  // As for crawls, the dock phase depends on the landing's docking solutions alone; here
  // the end's roll at the landing is fixed by how it holds the cell (the grip's docking
  // key), so a dock that failed fails from every start that holds the cell the same way.
  std::vector<std::string> names;
  if (!single)
    for (CellIndex i : group) names.push_back(body_.cell(i).id);
  std::string dock = carry_key(base, grip, names, at, orientation, Joints::Zero());
  if (const auto e = Rotation::nearest(goal->end_rotation)) dock += "|end " + std::to_string(e->index());
  if (const StepOutcome* d = refused_by_dock(dock)) return *d;
  const WithoutCells without(*world_, body_, group);  // for this evaluation only
  ++stats_.evaluations;
  if (recording_) recording_->evaluated = true;
  CheckedMotionResult m = plan_checked_step_motion(arm_, r, scene, options_, seed);
  if (!m && !m.stuck_on.empty()) {
    ++stuck_on_[m.stuck_on];
    if (recording_) recording_->stuck_on = m.stuck_on;
  }
  if (!m) {
    StepOutcome out = fail(PathFailure::motion,
                           std::string(single ? "carry" : "group carry") + " of " + what + " to " + to_string(at) +
                               " from base " + quoted(base) + ": " + m.reason,
                           m.failure);
    learn_from(dock, out);
    return out;
  }
  StepOutcome o;
  Step st;
  st.op = single ? StepOp::carry : StepOp::carry_group;
  st.base = base;
  st.from = grip;
  st.to = Site{held.id, landing_face};
  st.moved = std::move(moved);
  if (!std::isnan(m.motion->clearance)) st.clearance = m.motion->clearance;  // NaN: first_free, unmeasured
  st.joints = std::move(m.motion->motion.candidates[m.motion->motion.chosen].rows);
  o.step = std::move(st);
  return o;
}

}  // namespace cellsat
