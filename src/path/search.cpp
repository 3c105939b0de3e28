// Lazy A* over docked arm states (docs/path-planning.md). A state is the two docked sites
// and the posture; an edge is one crawl (either end the base), or, for a carry, the final
// carry from a state with an end on a grip face. Edges enter the queue unevaluated, with
// f = g + 1 + h(target); an edge's motion is asked of the oracle only when it is popped.
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <queue>
#include <tuple>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "cellsat/path.hpp"

namespace cellsat {

namespace {

// RouteOptions::lazy_crawls: states expanded on trust per motion evaluation charged.
constexpr std::size_t kLazyExpansionsPerEvaluation = 8;

struct Node {
  std::array<Site, 2> sites;
  std::array<std::optional<Joints>, 2> q;  // the posture in the frame of sites[e] (computed lazily)
  int g = 0;
  int parent = -1;
  std::optional<Step> step;  // the step from the parent
  // RouteOptions::lazy_crawls: the crawl from the parent (its end parent_base_end the base,
  // to sites[1]) is not evaluated yet and q[0] is a guess; dead once it failed.
  bool trusted = false;
  bool dead = false;
  int parent_base_end = 0;
};

struct Edge {
  int f = 0;
  int g = 0;             // g of the state the edge leads to
  std::uint64_t seq = 0;  // insertion order: FIFO among equals
  int node = 0;
  int base_end = 0;
  Site to;
  bool final = false;  // the carry
  double near = 0.0;   // tie-break among equal f and g: distance left to a goal, smaller first
};

struct EdgeOrder {
  bool operator()(const Edge& a, const Edge& b) const {  // true: a after b
    if (a.f != b.f) return a.f > b.f;
    if (a.g != b.g) return a.g < b.g;  // deeper first
    if (a.near != b.near) return a.near > b.near;  // closer to a goal first
    return a.seq > b.seq;
  }
};

Eigen::Vector3d site_centre(const Configuration& body, const Site& s) {
  const CellIndex i = body.find(s.cell);
  return body.cell(i).at.cast() + 0.5 * unit(s.face).cast();
}

class Search {
 public:
  Search(MotionOracle& oracle, const RouteOptions& options) : o_(oracle), opt_(options) {}

  // Goal sites (the crawl's goals, or the carry's grip faces).
  std::vector<Site> goals;
  // The carry: set for plan_carry and plan_group_carry. group[0] is the reference cell
  // (the only one for a carry); it lands at `at` in one of `landings`.
  bool carrying = false;
  std::vector<std::string> group;
  Vec3i at;
  std::vector<Rotation> landings;

  // Whether the reach table lets the arm stand on `base` with the moving end on `grip`, and
  // land the group from `base` in one of the landings: the kinematic filter of a carry.
  // With RouteOptions::landing_filter (single carries), some dock line from `base` must also
  // set the cell down in that landing clear of the body.
  bool carry_base(const Site& grip, const Site& base) const {
    MotionOracle* const lands = opt_.landing_filter && group.size() == 1 ? &o_ : nullptr;
    return carry_base_in(o_.body(), o_.reach(), group, at, landings, grip, base, lands);
  }
  // `lands` (an oracle of `body`), when given: a landing counts only if its dock line clears.
  static bool carry_base_in(const Configuration& body, const ReachTable& reach, const std::vector<std::string>& group,
                            Vec3i at, const std::vector<Rotation>& landings, const Site& grip, const Site& base,
                            MotionOracle* lands = nullptr) {
    if (std::find(group.begin(), group.end(), base.cell) != group.end()) return false;
    const CellIndex bi = body.find(base.cell), gi = body.find(grip.cell), ri = body.find(group.front());
    if (bi == kNoCell || gi == kNoCell || ri == kNoCell) return false;
    const Vec3i bat = body.cell(bi).at;
    const Cell& g = body.cell(gi);
    const Cell& ref = body.cell(ri);
    if (!reach.reachable(bat, base.face, g.at, grip.face)) return false;
    for (const Rotation& r : landings) {
      const Rotation D = r * ref.orientation.inverse();
      if (reach.reachable(bat, base.face, at + D.apply(g.at - ref.at), D.apply(grip.face), true) &&
          (!lands || lands->landing_docks_from(base, grip, at, r)))
        return true;
    }
    return false;
  }
  // Whether any free site of `body` is a carry base for one of `grips`.
  static bool any_carry_base(const Configuration& body, const ReachTable& reach, const std::vector<std::string>& group,
                             Vec3i at, const std::vector<Rotation>& landings, const std::vector<Site>& grips) {
    for (const Cell& c : body.cells())
      for (Dir d : kDirs) {
        const CellIndex i = body.find(c.id);
        if (!body.has_interface(i, d) || body.occupied(step(c.at, d))) continue;
        const Site b{c.id, d};
        for (const Site& g : grips)
          if (carry_base_in(body, reach, group, at, landings, g, b)) return true;
      }
    return false;
  }

  Route run(const DockedState& start) {
    Route r;
    start_eval_ = spent();
    start_hits_ = o_.stats().cache_hits;
    const auto done = [&](PathFailure f, std::string reason) {
      r.failure = f;
      r.reason = std::move(reason);
      r.expansions = expansions_;
      r.edges_popped = popped_;
      r.evaluations = spent() - start_eval_;
      r.cache_hits = o_.stats().cache_hits - start_hits_;
      return r;
    };
    // Lazy crawls: confirm() ran out of budget or was asked to stop.
    const auto ended_confirming = [&] {
      return budget_hit_ ? done(PathFailure::budget, reason_)
                         : done(PathFailure::stopped, "the search was asked to stop");
    };
    // The start state must be docked.
    const auto e0 = o_.end_position(start.sites[0]), e1 = o_.end_position(start.sites[1]);
    if (!e0 || !e1 || !o_.free_site(start.sites[0], *e1) || !o_.free_site(start.sites[1], *e0))
      return done(PathFailure::invalid_request, "the start sites are not two free sites of the body");
    {
      const CellIndex b = o_.body().find(start.sites[0].cell), t = o_.body().find(start.sites[1].cell);
      const Eigen::Isometry3d B = site_frame(o_.body().cell(b).at, start.sites[0].face);
      if (!o_.arm().within_limits(start.q) ||
          !docks_at(B * forward_end(o_.arm(), start.q), o_.body().cell(t).at, start.sites[1].face))
        return done(PathFailure::invalid_request, "the start posture is not docked at both sites");
    }
    std::vector<Site> usable;
    for (const Site& g : goals)
      if (o_.body().find(g.cell) != kNoCell) usable.push_back(g);
    goals = std::move(usable);
    if (goals.empty())
      return done(PathFailure::unreachable, carrying ? "the cell has no free grip face" : "no goal site is in the body");
    if (carrying && !any_carry_base(o_.body(), o_.reach(), group, at, landings, goals))
      return done(PathFailure::not_reachable,
                  "no single carry lands the cell: no free site of the body reaches both a grip face and the landing "
                  "(reach table)");
    hops_ = o_.hops_to(goals);

    Node n;
    n.sites = start.sites;
    n.q[0] = start.q;
    const auto key = key_of(n);
    if (!key) return done(PathFailure::posture, "the start posture cannot be re-expressed from its other end");
    if (!carrying && at_goal(n.sites)) {
      r.end = start;
      return done(PathFailure::none, {});
    }
    add(std::move(n), *key);
    if (auto f = expand(0)) return done(*f, reason_);

    while (!queue_.empty()) {
      const Edge e = queue_.top();
      queue_.pop();
      ++popped_;
      if (opt_.stop && opt_.stop()) return done(PathFailure::stopped, "the search was asked to stop");
      if (e.final) {
        if (opt_.lazy_crawls && !confirm(e.node)) {
          if (budget_hit_ || stopped_) return ended_confirming();
          continue;
        }
        const auto step = evaluate_carry(e);
        if (budget_hit_) return done(PathFailure::budget, reason_);
        if (!step) continue;
        std::vector<Step> steps = path_to(e.node);
        steps.push_back(*step);
        r.steps = std::move(steps);
        r.end = DockedState{{r.steps.back().base, r.steps.back().to}, r.steps.back().joints.q.back()};
        return done(PathFailure::none, {});
      }
      if (spent() - start_eval_ >= opt_.max_evaluations)
        return done(PathFailure::budget, "no route within " + std::to_string(opt_.max_evaluations) +
                                             " motion evaluations (" + std::to_string(expansions_) + " states expanded)");
      if (opt_.lazy_crawls && dead_above(e.node)) continue;
      const Node& u = nodes_[static_cast<std::size_t>(e.node)];
      const auto start_q = posture(e.node, e.base_end);
      if (!start_q) continue;
      const Site base = u.sites[static_cast<std::size_t>(e.base_end)];
      const Site from = u.sites[static_cast<std::size_t>(1 - e.base_end)];
      Node v;
      v.sites = {base, e.to};
      v.g = u.g + 1;
      v.parent = e.node;
      if (opt_.lazy_crawls) {
        // Taken on trust: the arm arrives, as a free crawl mostly does, in the docking
        // posture nearest the one it leaves.
        const auto guess = o_.docked_posture(base, e.to, *start_q);
        if (!guess) continue;
        v.q[0] = *guess;
        v.trusted = true;
        v.parent_base_end = e.base_end;
      } else {
        const StepOutcome& out = o_.crawl(base, from, e.to, *start_q);
        if (!out) continue;
        v.q[0] = out.end_joints();
        v.step = *out.step;
      }
      const auto k = key_of(v);
      if (!k || index_.count(*k)) continue;
      const bool goal = !carrying && at_goal(v.sites);
      const int id = add(std::move(v), *k);
      if (goal && opt_.lazy_crawls && !confirm(id)) {
        if (budget_hit_ || stopped_) return ended_confirming();
        continue;
      }
      if (goal) {
        r.steps = path_to(id);
        r.end = DockedState{{r.steps.back().base, r.steps.back().to}, r.steps.back().joints.q.back()};
        return done(PathFailure::none, {});
      }
      if (auto f = expand(id)) return done(*f, reason_);
    }
    return done(PathFailure::unreachable,
                std::string(carrying ? "no single carry lands the cell" : "no route reaches a goal site") +
                    ": every docked state the arm can reach was tried (" + std::to_string(nodes_.size()) +
                    " states, " + std::to_string(spent() - start_eval_) + " evaluations)");
  }

 private:
  MotionOracle& o_;
  const RouteOptions& opt_;
  std::vector<Node> nodes_;
  std::unordered_map<std::string, int> index_;
  std::priority_queue<Edge, std::vector<Edge>, EdgeOrder> queue_;
  std::uint64_t seq_ = 0;
  std::size_t expansions_ = 0, popped_ = 0, start_eval_ = 0, start_hits_ = 0;
  bool budget_hit_ = false;
  bool stopped_ = false;
  std::string reason_;
  std::vector<int> hops_;  // MotionOracle::hops_to(goals): a lower bound on crawls per site
  std::map<std::string, std::size_t> carry_fails_;  // (base, grip) -> carry edges whose motions all failed

  // Motion evaluations spent against the budget: a crawl refused because its dock failed
  // from another start counts as the evaluation it replaces, so budgets run as before.
  // With lazy crawls, every kLazyExpansionsPerEvaluation states expanded on trust count as one
  // more: the budgets that bound a search's time (a transport's capped hops) still do.
  std::size_t spent() const {
    return o_.stats().evaluations + o_.stats().dock_rejections +
           (opt_.lazy_crawls ? expansions_ / kLazyExpansionsPerEvaluation : 0);
  }
  bool is_goal(const Site& s) const { return std::find(goals.begin(), goals.end(), s) != goals.end(); }
  bool at_goal(const std::array<Site, 2>& s) const { return is_goal(s[0]) || is_goal(s[1]); }

  std::optional<std::string> key_of(const Node& n) const {
    const auto c = o_.canonical(DockedState{n.sites, *n.q[0]});
    if (!c) return std::nullopt;
    return o_.state_key(*c);
  }

  int add(Node n, const std::string& key) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back(std::move(n));
    index_.emplace(key, id);
    return id;
  }

  // The posture of node `id` in the frame of its end `e`.
  std::optional<Joints> posture(int id, int e) {
    Node& n = nodes_[static_cast<std::size_t>(id)];
    if (!n.q[static_cast<std::size_t>(e)]) {
      const int k = 1 - e;
      if (!n.q[static_cast<std::size_t>(k)]) return std::nullopt;
      n.q[static_cast<std::size_t>(e)] = o_.switch_base(n.sites[static_cast<std::size_t>(k)],
                                                        n.sites[static_cast<std::size_t>(e)], *n.q[static_cast<std::size_t>(k)]);
    }
    return n.q[static_cast<std::size_t>(e)];
  }

  // The least distance from an end's site centre to a goal's.
  double distance(const Site& a, const Site& b) const {
    const Configuration& body = o_.body();
    double d = std::numeric_limits<double>::infinity();
    for (const Site& g : goals) {
      const Eigen::Vector3d gc = site_centre(body, g);
      d = std::min({d, (site_centre(body, a) - gc).norm(), (site_centre(body, b) - gc).norm()});
    }
    return d;
  }

  // A lower bound on the crawls until one end is on a goal site.
  int h_crawl(const Site& a, const Site& b) const {
    if (is_goal(a) || is_goal(b)) return 0;
    const Configuration& body = o_.body();
    double d = std::numeric_limits<double>::infinity();
    bool one = false;
    const CellIndex ia = body.find(a.cell), ib = body.find(b.cell);
    for (const Site& g : goals) {
      const CellIndex ig = body.find(g.cell);
      const Vec3i gat = body.cell(ig).at;
      one = one || o_.reach().reachable(body.cell(ia).at, a.face, gat, g.face) ||
            o_.reach().reachable(body.cell(ib).at, b.face, gat, g.face);
      const Eigen::Vector3d gc = site_centre(body, g);
      d = std::min({d, (site_centre(body, a) - gc).norm(), (site_centre(body, b) - gc).norm()});
    }
    if (one) return 1;
    const int ha = hops_at(a), hb = hops_at(b);
    const int hop = ha < 0 ? hb : (hb < 0 ? ha : std::min(ha, hb));
    if (hop < 0) return kNoWay;
    return std::max({2, hop, static_cast<int>(std::ceil(d / o_.reach_radius() - 1e-9))});
  }
  // No chain of reach-table links leads from the state to a goal: its edges are dropped.
  static constexpr int kNoWay = std::numeric_limits<int>::max() / 4;
  int hops_at(const Site& s) const {
    const int k = o_.site_index(s);
    return k < 0 || static_cast<std::size_t>(k) >= hops_.size() ? -1 : hops_[static_cast<std::size_t>(k)];
  }
  // A lower bound on the crawls until the carry can start: 0 when one end is on a grip and
  // the other a carry base for it; 1 when an end is on a grip (the other end must move), or
  // an end is a carry base for a grip it reaches (one crawl puts the other end there);
  // else the crawl bound, at least 2.
  int h_carry(const Site& a, const Site& b) const {
    bool on_grip = false, one = false;
    for (const Site& g : goals) {
      if ((a == g && carry_base(g, b)) || (b == g && carry_base(g, a))) return 0;
      on_grip = on_grip || a == g || b == g;
      one = one || carry_base(g, a) || carry_base(g, b);
    }
    if (on_grip || one) return 1;
    return std::max(2, h_crawl(a, b));
  }
  int h(const Site& a, const Site& b) const { return carrying ? 1 + h_carry(a, b) : h_crawl(a, b); }

  // Pushes node id's edges. A failure (budget) when too many states were expanded.
  std::optional<PathFailure> expand(int id) {
    if (expansions_ >= opt_.max_expansions) {
      reason_ = "no route within " + std::to_string(opt_.max_expansions) + " expanded states";
      return PathFailure::budget;
    }
    ++expansions_;
    const Node& n = nodes_[static_cast<std::size_t>(id)];
    for (int e = 0; e < 2; ++e) {
      const Site& base = n.sites[static_cast<std::size_t>(e)];
      const Site& from = n.sites[static_cast<std::size_t>(1 - e)];
      if (carrying && is_goal(from) && carry_base(from, base))
        queue_.push(Edge{n.g + 1, n.g + 1, seq_++, id, e, from, true, 0.0});
      for (Site& t : o_.crawl_targets(base, from)) {
        const int ht = h(base, t);
        if (ht >= kNoWay) continue;
        const int f = n.g + 1 + (carrying ? ht : std::max(opt_.crawl_weight, 1) * ht);
        const double near = distance(base, t);
        queue_.push(Edge{f, n.g + 1, seq_++, id, e, std::move(t), false, near});
      }
    }
    return std::nullopt;
  }

  std::optional<Step> evaluate_carry(const Edge& e) {
    const auto q = posture(e.node, e.base_end);
    if (!q) return std::nullopt;
    const Node& u = nodes_[static_cast<std::size_t>(e.node)];
    const Site base = u.sites[static_cast<std::size_t>(e.base_end)];
    // A carry from the same base and grip that failed from carry_retries postures already is
    // not tried again: another arrival posture seldom changes the carry's outcome.
    const std::string pair = base.cell + '\x1f' + std::to_string(static_cast<int>(base.face)) + '|' + e.to.cell +
                             '\x1f' + std::to_string(static_cast<int>(e.to.face));
    std::size_t& fails = carry_fails_[pair];
    if (opt_.carry_retries > 0 && fails >= opt_.carry_retries) return std::nullopt;
    bool evaluated = false;
    // Landings that put the grip face the same way differ by a roll of the payload about
    // that face's normal: once a motion fails for one, the others of that face are skipped.
    const CellIndex ri = o_.body().find(group.front());
    const Rotation held_inv = o_.body().cell(ri).orientation.inverse();
    std::array<bool, 6> failed_face{};
    for (const Rotation& r : landings) {
      const Dir face = (r * held_inv).apply(e.to.face);
      if (failed_face[static_cast<std::size_t>(face)]) continue;
      if (opt_.stop && opt_.stop()) return std::nullopt;
      if (spent() - start_eval_ >= opt_.max_evaluations) {
        budget_hit_ = true;
        reason_ = "no carry within " + std::to_string(opt_.max_evaluations) + " motion evaluations";
        return std::nullopt;
      }
      const StepOutcome& out =
          group.size() == 1 ? o_.carry(base, e.to, at, r, *q) : o_.carry_group(base, e.to, group, at, r, *q);
      if (out) return *out.step;
      if (out.failure == PathFailure::motion) {
        failed_face[static_cast<std::size_t>(face)] = true;
        evaluated = true;
      }
    }
    if (evaluated) ++fails;
    return std::nullopt;
  }

  // Lazy crawls: whether node id or a state before it had a crawl that failed.
  bool dead_above(int id) const {
    for (int i = id; i >= 0; i = nodes_[static_cast<std::size_t>(i)].parent)
      if (nodes_[static_cast<std::size_t>(i)].dead) return true;
    return false;
  }
  // Lazy crawls: evaluates the crawls taken on trust on the way to node id, first to last,
  // each from the posture the one before really ended in. False when one fails (its state
  // is dead, and so is every state reached through it), or the budget or a stop ends it.
  bool confirm(int id) {
    std::vector<int> chain;
    for (int i = id; i >= 0; i = nodes_[static_cast<std::size_t>(i)].parent) chain.push_back(i);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const auto k = static_cast<std::size_t>(*it);
      if (nodes_[k].dead) return false;
      if (!nodes_[k].trusted) continue;
      if (opt_.stop && opt_.stop()) {
        stopped_ = true;
        return false;
      }
      if (spent() - start_eval_ >= opt_.max_evaluations) {
        budget_hit_ = true;
        reason_ = "no route within " + std::to_string(opt_.max_evaluations) + " motion evaluations (" +
                  std::to_string(expansions_) + " states expanded, lazy crawls)";
        return false;
      }
      const int parent = nodes_[k].parent, pe = nodes_[k].parent_base_end;
      const auto start_q = posture(parent, pe);
      if (!start_q) {
        nodes_[k].dead = true;
        return false;
      }
      const Node& p = nodes_[static_cast<std::size_t>(parent)];
      const Site base = p.sites[static_cast<std::size_t>(pe)], from = p.sites[static_cast<std::size_t>(1 - pe)];
      const StepOutcome& out = o_.crawl(base, from, nodes_[k].sites[1], *start_q);
      Node& n = nodes_[k];
      if (!out) {
        n.dead = true;
        return false;
      }
      n.step = *out.step;
      n.q[0] = out.end_joints();
      n.q[1].reset();  // it was re-expressed from the guess
      n.trusted = false;
    }
    return true;
  }

  std::vector<Step> path_to(int id) const {
    std::vector<Step> steps;
    for (int i = id; i >= 0 && nodes_[static_cast<std::size_t>(i)].step;
         i = nodes_[static_cast<std::size_t>(i)].parent)
      steps.push_back(*nodes_[static_cast<std::size_t>(i)].step);
    std::reverse(steps.begin(), steps.end());
    return steps;
  }
};

Route failed(PathFailure f, std::string reason) {
  Route r;
  r.failure = f;
  r.reason = std::move(reason);
  return r;
}

}  // namespace

Route plan_crawl(MotionOracle& oracle, const DockedState& start, const std::vector<Site>& goals,
                 const RouteOptions& options) {
  try {
    Search s(oracle, options);
    for (const Site& g : goals)
      if (oracle.free_site(g)) s.goals.push_back(g);
    return s.run(start);
  } catch (const std::exception& e) {
    return failed(PathFailure::invalid_request, std::string("internal error: ") + e.what());
  } catch (...) {
    return failed(PathFailure::invalid_request, "internal error");
  }
}

namespace {

// The rotations `x` may land in at `at`, among `wanted` (in that order), that leave a valid
// body.
std::vector<Rotation> valid_landings(const Configuration& body, CellIndex x, Vec3i at,
                                     const std::vector<Rotation>& wanted) {
  std::vector<Rotation> out;
  const Cell& held = body.cell(x);
  for (const Rotation& r : wanted) {
    if (at == held.at && r == held.orientation) continue;  // already there
    Configuration after(body.catalog_ptr());
    bool ok = true;
    for (CellIndex i = 0; i < body.size() && ok; ++i) {
      Cell c = body.cell(i);
      if (i == x) {
        c.at = at;
        c.orientation = r;
      }
      ok = !after.add(std::move(c));
    }
    if (ok && !after.validate(false)) out.push_back(r);
  }
  return out;
}

std::vector<Site> free_faces(const MotionOracle& o, const std::string& cell) {
  std::vector<Site> out;
  for (Dir d : kDirs)
    if (o.free_site(Site{cell, d})) out.push_back(Site{cell, d});
  return out;
}

// One search for the crawls and the single carry of `cell` to `at` in one of `landings`.
Route carry_search(MotionOracle& oracle, const DockedState& start, const std::string& cell, Vec3i at,
                   std::vector<Rotation> landings, const RouteOptions& options) {
  Search s(oracle, options);
  s.carrying = true;
  s.group = {cell};
  s.at = at;
  s.landings = std::move(landings);
  s.goals = free_faces(oracle, cell);
  return s.run(start);
}

void add_counts(Route& to, const Route& from) {
  to.expansions += from.expansions;
  to.edges_popped += from.edges_popped;
  to.evaluations += from.evaluations;
  to.cache_hits += from.cache_hits;
}

// `total` (counts of every search tried) becomes the route `r`: its steps, end and parks.
void take_route(Route& total, Route&& r) {
  total.steps = std::move(r.steps);
  total.end = r.end;
  total.parks = r.parks;
  total.failure = PathFailure::none;
  total.reason.clear();
}

std::int64_t d2(Vec3i a, Vec3i b) {
  const Vec3i d = a - b;
  return static_cast<std::int64_t>(d.x) * d.x + static_cast<std::int64_t>(d.y) * d.y +
         static_cast<std::int64_t>(d.z) * d.z;
}

// ---- transport: chains of parks for a carry farther than one carry reaches ---------------
//
// A graph over positions of the carried cell, built from the reach table and the body's free
// sites only (no motion evaluation): node 0 is the cell's position, node 1 the target, the
// others park positions (empty, face-adjacent to a staying cell's interface, in front of no
// functional face). A hop p -> p' exists when some free site b of the body without the cell
// (not facing p or p') reaches a grip face at p (a free face of the cell at node 0, any free
// face elsewhere) and can land the cell at p' with some face towards an empty position (the
// reach table's carry test). to_go: the fewest hops left to the target (breadth-first on the
// reversed hops), -1 where the target is out of hops.
struct TransportGraph {
  std::vector<Vec3i> nodes;
  std::vector<std::vector<int>> next;
  std::vector<int> to_go;
};

// to_go by breadth-first search from the target on the reversed hops.
void count_hops_to_go(TransportGraph& g) {
  const std::size_t n = g.nodes.size();
  g.to_go.assign(n, -1);
  std::vector<std::vector<int>> prev(n);
  for (std::size_t k = 0; k < n; ++k)
    for (int k2 : g.next[k]) prev[static_cast<std::size_t>(k2)].push_back(static_cast<int>(k));
  std::vector<int> frontier{1};
  g.to_go[1] = 0;
  for (std::size_t h = 0; h < frontier.size(); ++h) {
    const int k = frontier[h];
    for (int k0 : prev[static_cast<std::size_t>(k)])
      if (g.to_go[static_cast<std::size_t>(k0)] < 0) {
        g.to_go[static_cast<std::size_t>(k0)] = g.to_go[static_cast<std::size_t>(k)] + 1;
        frontier.push_back(k0);
      }
  }
}

TransportGraph transport_graph(const Configuration& body, const ReachTable& reach, CellIndex x, Vec3i at,
                               double radius, std::size_t hop_cells = 0) {
  TransportGraph g;
  const Vec3i from = body.cell(x).at;
  const auto occupied = [&](Vec3i p) {
    const CellIndex i = body.at(p);
    return i != kNoCell && i != x;
  };
  g.nodes = {from, at};
  std::vector<Vec3i> parks;
  for (CellIndex i = 0; i < body.size(); ++i) {
    if (i == x) continue;
    for (Dir d : kDirs) {
      const Vec3i p = step(body.cell(i).at, d);
      if (!body.has_interface(i, d) || occupied(p) || p == at || p == from) continue;
      bool blocks = false;
      for (Dir e : kDirs) {
        const Vec3i q = step(p, e);
        if (occupied(q) && !body.has_interface(body.at(q), opposite(e))) blocks = true;
      }
      if (!blocks) parks.push_back(p);
    }
  }
  std::sort(parks.begin(), parks.end(), [](Vec3i a, Vec3i b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); });
  parks.erase(std::unique(parks.begin(), parks.end()), parks.end());
  g.nodes.insert(g.nodes.end(), parks.begin(), parks.end());
  struct Free {
    Vec3i at;
    Dir face;
    Vec3i front;
  };
  std::vector<Free> sites;
  for (CellIndex i = 0; i < body.size(); ++i) {
    if (i == x) continue;
    for (Dir d : kDirs) {
      const Vec3i f = step(body.cell(i).at, d);
      if (body.has_interface(i, d) && !occupied(f)) sites.push_back(Free{body.cell(i).at, d, f});
    }
  }
  const std::int64_t span = static_cast<std::int64_t>(std::ceil(radius + 1.5));
  const std::size_t n = g.nodes.size();
  g.next.assign(n, {});
  std::vector<char> linked(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    if (k == 1) continue;  // the target: the end of the way
    const Vec3i p = g.nodes[k];
    std::fill(linked.begin(), linked.end(), 0);
    for (const Free& b : sites) {
      if (b.front == p) continue;
      bool holds = false;
      for (Dir d : kDirs) {
        const Vec3i e = step(p, d);
        if (occupied(e) || e == b.front || (k == 0 && !body.has_interface(x, d))) continue;
        if (reach.reachable(b.at, b.face, p, d)) {
          holds = true;
          break;
        }
      }
      if (!holds) continue;
      for (std::size_t k2 = 1; k2 < n; ++k2) {
        if (k2 == k || linked[k2]) continue;
        const Vec3i q = g.nodes[k2];
        const Vec3i dd = q - b.at;
        if (std::abs(dd.x) > span || std::abs(dd.y) > span || std::abs(dd.z) > span || q == b.front) continue;
        if (hop_cells > 0 && static_cast<std::size_t>(l1(q - p)) > hop_cells) continue;
        for (Dir d : kDirs) {
          const Vec3i e = step(q, d);
          if (occupied(e) || e == b.front) continue;
          if (reach.reachable(b.at, b.face, q, d, true)) {
            linked[k2] = 1;
            g.next[k].push_back(static_cast<int>(k2));
            break;
          }
        }
      }
    }
    std::sort(g.next[k].begin(), g.next[k].end());
  }
  count_hops_to_go(g);
  return g;
}

Configuration with_cell_at(const Configuration& body, CellIndex x, Vec3i p, const Rotation& r) {
  Configuration out(body.catalog_ptr());
  for (CellIndex i = 0; i < body.size(); ++i) {
    Cell c = body.cell(i);
    if (i == x) {
      c.at = p;
      c.orientation = r;
    }
    out.add(std::move(c));
  }
  return out;
}

std::vector<Site> grips_in(const Configuration& body, CellIndex x) {
  std::vector<Site> out;
  for (Dir d : kDirs)
    if (body.has_interface(x, d) && !body.occupied(step(body.cell(x).at, d))) out.push_back(Site{body.cell(x).id, d});
  return out;
}

// The last hops checked with real landings. The reach table answers for each end pose on
// its own, so it links parks to the target from which no carry can set the cell down (sat128's
// task 95: every chain came to the target from the side it cannot land from). For each park
// with a hop to the target: the cell parked there turned as it lands (in any orientation
// when it cannot be), the arm docked on a base and grip the reach table allows, at most
// kLandingProbes carries evaluated; a park from which none lands loses its hop, and the
// distances to go are counted again. Nothing is dropped when every last hop, or the start's
// way to the target, would go. Returns the evaluations spent.
constexpr std::size_t kLandingProbes = 24;
std::size_t check_last_hops(TransportGraph& g, MotionOracle& oracle, CellIndex x, Vec3i at,
                            const std::vector<Rotation>& landings, std::size_t max_parks) {
  const Configuration& body = oracle.body();
  const std::string id = body.cell(x).id;
  std::size_t spent = 0, last = 0;
  std::vector<std::size_t> dead;
  for (std::size_t k = 2; k < g.nodes.size(); ++k) {
    if (std::find(g.next[k].begin(), g.next[k].end(), 1) == g.next[k].end()) continue;
    ++last;
    const Vec3i p = g.nodes[k];
    std::vector<Rotation> turned = valid_landings(body, x, p, landings);
    if (turned.empty())
      turned = valid_landings(body, x, p, std::vector<Rotation>(Rotation::all().begin(), Rotation::all().end()));
    if (turned.empty()) continue;
    bool lands = false;
    std::size_t probes = 0;
    for (const Rotation& pr : turned) {
      if (lands || probes >= kLandingProbes) break;
      MotionOracle o(with_cell_at(body, x, p, pr), oracle.arm(), oracle.joint_options(), oracle.seed(),
                     oracle.shared_reach());
      const Configuration& parked = o.body();
      const std::vector<Site> grips = grips_in(parked, x);
      for (CellIndex i = 0; i < parked.size() && !lands && probes < kLandingProbes; ++i) {
        if (i == x) continue;
        for (Dir d : kDirs) {
          const Site base{parked.cell(i).id, d};
          if (lands || probes >= kLandingProbes) break;
          if (!o.free_site(base)) continue;
          for (const Site& grip : grips) {
            if (lands || probes >= kLandingProbes) break;
            if (!Search::carry_base_in(parked, o.reach(), {id}, at, landings, grip, base)) continue;
            const auto q = o.docked_posture(base, grip);
            if (!q) continue;
            for (const Rotation& r : landings) {
              if (probes >= kLandingProbes) break;
              const std::size_t before = o.stats().evaluations;
              if (o.carry(base, grip, at, r, *q)) lands = true;
              if (o.stats().evaluations > before) ++probes;
              if (lands) break;
            }
          }
        }
      }
      spent += o.stats().evaluations;
    }
    if (!lands) dead.push_back(k);
  }
  if (dead.empty() || dead.size() == last) return spent;
  TransportGraph pruned = g;
  for (std::size_t k : dead) {
    auto& nx = pruned.next[k];
    nx.erase(std::remove(nx.begin(), nx.end(), 1), nx.end());
  }
  count_hops_to_go(pruned);
  if (pruned.to_go[0] >= 0 && static_cast<std::size_t>(std::max(pruned.to_go[0] - 1, 1)) <= max_parks)
    g = std::move(pruned);
  return spent;
}

// Carries the cell hop by hop along the transport graph: from node `node` (where the cell is
// in o's body), a hop to a park one hop nearer the target (nearest the target first, at most
// park_candidates of them), in an orientation from which the reach table allows the next
// hop; then on from there in the parked body. A hop that fails (its capped search included)
// gives way to the next candidate: backtracking.
using FailedLegs = std::unordered_set<std::string>;
class Transport {
 public:
  static constexpr std::size_t kSidewaysHops = 3;
  Transport(const TransportGraph& g, const std::string& cell, Vec3i at, const std::vector<Rotation>& landings,
            const RouteOptions& options, const ReachTable& reach)
      : g_(g), cell_(cell), at_(at), landings_(landings), opt_(options), reach_(reach) {
    for (const Rotation& r : Rotation::all()) any_.push_back(r);
  }
  std::size_t evaluations = 0;
  std::size_t hops_tried = 0;
  Route total;  // counts over every leg tried
  // Level hops at every park, not only at the start (a second pass, when no chain of nearer
  // hops worked): a park on the way may be left only sideways, round a hop that fails.
  bool level_everywhere = false;
  // The legs that failed: kept by this transport, or shared with the other transports of
  // the same carry (the same body, so the same leg fails the same way in each).
  FailedLegs& failed_legs() { return *failed_legs_; }
  void share_failed_legs(FailedLegs& f) { failed_legs_ = &f; }

  // nullopt: failed (total.failure says why when the budget or a stop ended it).
  std::optional<Route> run(MotionOracle& o, const DockedState& start, int node) {
    const int d = to_go(node);
    if (stop_) return std::nullopt;
    if (d == 1 && node != 0) return leg(o, start, at_, landings_);
    const int want = std::max(d - 1, 1);
    const Configuration& body = o.body();
    const CellIndex x = body.find(cell_);
    const Vec3i here = g_.nodes[static_cast<std::size_t>(node)];
    std::vector<int> cand;
    for (int k : g_.next[static_cast<std::size_t>(node)])
      if (k != 1 && to_go(k) == want) cand.push_back(k);
    // Even hops first: the least of max(this hop, the rest's mean hop), in squared lengths
    // (integers, exact), then the shorter way in all, then the node order.
    const std::int64_t rest = std::max(want, 1);
    std::sort(cand.begin(), cand.end(), [&](int a, int b) {
      const Vec3i pa = g_.nodes[static_cast<std::size_t>(a)], pb = g_.nodes[static_cast<std::size_t>(b)];
      const std::int64_t ha = d2(pa, here) * rest * rest, hb = d2(pb, here) * rest * rest;
      const std::int64_t ta = d2(pa, at_), tb = d2(pb, at_);
      const std::int64_t fa = std::max(ha, ta), fb = std::max(hb, tb);
      if (fa != fb) return fa < fb;
      if (ha + ta != hb + tb) return ha + ta < hb + tb;
      return a < b;
    });
    // From the start, after those: a few short hops that bring the cell no nearer, then a
    // few that take it one hop farther (a cell held only from awkward bases, a corner's or
    // a panel's in a plate, is often carried a little way only, and sometimes only away).
    std::size_t nearer = cand.size();
    if (on_path_.empty()) on_path_.assign(g_.nodes.size(), 0);
    struct OnPath {  // the parks of the chain so far: a level hop goes to none of them
      std::vector<char>& v;
      std::size_t k;
      ~OnPath() { v[k] = 0; }
    } on_path{on_path_, static_cast<std::size_t>(node)};
    on_path_[static_cast<std::size_t>(node)] = 1;
    if (node == 0 || level_everywhere) {
      std::vector<int> side;
      for (int k : g_.next[static_cast<std::size_t>(node)])
        if (k != 1 && !on_path_[static_cast<std::size_t>(k)] &&
            (to_go(k) == d || (node == 0 && opt_.hops_back && to_go(k) == d + 1)))
          side.push_back(k);
      std::sort(side.begin(), side.end(), [&](int a, int b) {
        if (to_go(a) != to_go(b)) return to_go(a) < to_go(b);
        const Vec3i pa = g_.nodes[static_cast<std::size_t>(a)], pb = g_.nodes[static_cast<std::size_t>(b)];
        const std::int64_t ha = d2(pa, here), hb = d2(pb, here);
        if (ha != hb) return ha < hb;
        const std::int64_t ta = d2(pa, at_), tb = d2(pb, at_);
        if (ta != tb) return ta < tb;
        return a < b;
      });
      cand.insert(cand.end(), side.begin(), side.end());
    }
    std::size_t tried = 0, tried_level = 0, tried_back = 0;
    for (std::size_t ci = 0; ci < cand.size(); ++ci) {
      const int k = cand[ci];
      if (stop_) break;
      // Each kind of hop has its own count and cap: nearer ones park_candidates, level and
      // back ones kSidewaysHops each.
      const bool sideways = ci >= nearer;
      std::size_t& count = !sideways ? tried : (to_go(k) > d ? tried_back : tried_level);
      if (count >= (sideways ? kSidewaysHops : opt_.park_candidates)) continue;
      const Vec3i p = g_.nodes[static_cast<std::size_t>(k)];
      // Orientations at the park that leave a valid body and let the reach table do the next hop.
      std::vector<Rotation> here_ok;
      for (const Rotation& r : valid_landings(body, x, p, ordered(body.cell(x).orientation))) {
        const Configuration parked = with_cell_at(body, x, p, r);
        if (onward(parked, k)) here_ok.push_back(r);
      }
      if (here_ok.empty() || !Search::any_carry_base(body, o.reach(), {cell_}, p, here_ok, grips_in(body, x))) continue;
      ++count;
      for (const std::vector<Rotation>& rots : park_turns(k, here_ok)) {
        auto l1 = leg(o, start, p, rots);
        if (stop_) return std::nullopt;
        if (!l1) continue;
        const MovedCell& m = l1->steps.back().moved.front();
        MotionOracle next(with_cell_at(body, x, m.at, m.orientation), o.arm(), o.joint_options(), o.seed(),
                          o.shared_reach());
        auto onward_route = run(next, l1->end, k);
        if (onward_route) {
          Route r;
          r.steps = l1->steps;
          r.steps.insert(r.steps.end(), onward_route->steps.begin(), onward_route->steps.end());
          r.end = onward_route->end;
          r.parks = 1 + onward_route->parks;
          return r;
        }
        if (stop_) return std::nullopt;
      }
    }
    return std::nullopt;
  }
  bool stopped() const { return stop_; }

 private:
  const TransportGraph& g_;
  const std::string& cell_;
  Vec3i at_;
  const std::vector<Rotation>& landings_;
  const RouteOptions& opt_;
  const ReachTable& reach_;
  std::vector<Rotation> any_;
  bool stop_ = false;
  std::vector<char> on_path_;
  FailedLegs own_failures_;
  FailedLegs* failed_legs_ = &own_failures_;

  int to_go(int node) const { return g_.to_go[static_cast<std::size_t>(node)]; }

  std::vector<Rotation> ordered(const Rotation& first) const {
    std::vector<Rotation> out{first};
    for (const Rotation& r : any_)
      if (r != first) out.push_back(r);
    return out;
  }
  // The orientations to park in at node k, in the order of the legs that try them: at the
  // last park, first those the cell lands in (the last carry then only moves it; the reach
  // table cannot tell which turns a carry can make, and sat128's thruster `thr09`, parked
  // beside its target turned another way, could not be set down from any side), then the
  // rest; elsewhere all of them in one leg.
  std::vector<std::vector<Rotation>> park_turns(int k, const std::vector<Rotation>& ok) const {
    if (to_go(k) != 1 || !opt_.last_park_as_landed) return {ok};
    std::vector<Rotation> landed, other;
    for (const Rotation& r : ok)
      (std::find(landings_.begin(), landings_.end(), r) != landings_.end() ? landed : other).push_back(r);
    if (landed.empty() || other.empty()) return {ok};
    return {landed, other};
  }
  // Whether the reach table lets some free site of `parked` carry the cell from park node k
  // on to a node one hop nearer (the target with its landings, or a park in any orientation).
  bool onward(const Configuration& parked, int k) const {
    const CellIndex x = parked.find(cell_);
    const std::vector<Site> grips = grips_in(parked, x);
    if (grips.empty()) return false;
    const int d = to_go(k);
    const ReachTable& reach = reach_;
    if (d == 1) return Search::any_carry_base(parked, reach, {cell_}, at_, landings_, grips);
    for (int k2 : g_.next[static_cast<std::size_t>(k)])
      if (to_go(k2) == d - 1 &&
          Search::any_carry_base(parked, reach, {cell_}, g_.nodes[static_cast<std::size_t>(k2)], any_, grips))
        return true;
    return false;
  }
  // One capped single-carry search (hop_evaluations, within what is left of max_evaluations).
  std::optional<Route> leg(MotionOracle& o, const DockedState& start, Vec3i to, const std::vector<Rotation>& rots) {
    if (evaluations >= opt_.max_evaluations) {
      stop_ = true;
      total.failure = PathFailure::budget;
      total.reason = "no route within " + std::to_string(opt_.max_evaluations) + " motion evaluations";
      return std::nullopt;
    }
    RouteOptions sub = opt_;
    sub.max_evaluations = std::min(opt_.hop_evaluations, opt_.max_evaluations - evaluations);
    // The same leg (the cell where it is, the arm where it is, the same landings) failed
    // before, on another chain through the same park: it would fail the same way again.
    const Cell& held = o.body().cell(o.body().find(cell_));
    std::string key = o.state_key(start) + '|' + to_string(held.at) + std::to_string(held.orientation.index()) + '>' +
                      to_string(to);
    for (const Rotation& r : rots) key += ',' + std::to_string(r.index());
    if (opt_.remember_failed_legs && failed_legs_->count(key)) {
      last_reason = "hop of '" + cell_ + "' to " + to_string(to) + ": failed before from the same state";
      return std::nullopt;
    }
    ++hops_tried;
    const Route r = carry_search(o, start, cell_, to, rots, sub);
    add_counts(total, r);
    evaluations += r.evaluations;
    if (r.failure == PathFailure::stopped) {
      stop_ = true;
      total.failure = PathFailure::stopped;
      total.reason = r.reason;
      return std::nullopt;
    }
    if (!r) {
      last_reason = "hop of '" + cell_ + "' to " + to_string(to) + ": " + r.reason;
      // Only a failure the same leg would meet again: not one cut short by the budget's end.
      if (r.failure != PathFailure::budget || sub.max_evaluations == opt_.hop_evaluations) failed_legs_->insert(key);
      return std::nullopt;
    }
    return r;
  }

 public:
  std::string last_reason;
};

// Whether the arm could set cell x down at `at` in one of `landings` from some base, in this
// body: a face of a staying cell with an interface, in front of an empty position (or x's
// own) other than `at`, that the reach table lets land x with a grip face in front of an
// empty position, and from which some dock line clears the body without x
// (MotionOracle::landing_docks_from). When not, every carry of x to `at` fails in its dock
// phase, whatever crawls, parks or regrips come first, while the other cells stay put; the
// answer says which of the three was missing, for the user's message.
struct LandingCheck {
  bool possible = false;
  std::size_t grips = 0;  // (landing, grip face) pairs whose grip faces an empty position at the landing
  std::size_t bases = 0;  // of those, base sites the reach table lets land x
};
LandingCheck landing_possible(MotionOracle& o, CellIndex x, Vec3i at, const std::vector<Rotation>& landings) {
  const Configuration& body = o.body();
  const Cell& held = body.cell(x);
  const auto empty = [&](Vec3i p) { return p == held.at || !body.occupied(p); };
  LandingCheck check;
  for (const Rotation& r : landings) {
    const Rotation D = r * held.orientation.inverse();
    for (Dir g : kDirs) {
      if (!body.has_interface(x, g)) continue;
      const Dir landed = D.apply(g);
      const Vec3i end_at = step(at, landed);
      if (!empty(end_at)) continue;
      ++check.grips;
      for (CellIndex i = 0; i < body.size(); ++i) {
        if (i == x) continue;
        const Vec3i c = body.cell(i).at;
        for (Dir d : kDirs) {
          const Vec3i f = step(c, d);
          if (!body.has_interface(i, d) || !empty(f) || f == at || f == end_at) continue;
          if (!o.reach().reachable(c, d, at, landed, true)) continue;
          ++check.bases;
          if (o.landing_docks_from(Site{body.cell(i).id, d}, Site{held.id, g}, at, r)) {
            check.possible = true;
            return check;
          }
        }
      }
    }
  }
  return check;
}

// Why no base can set the cell down (landing_possible said no).
std::string no_landing_reason(const LandingCheck& c) {
  if (c.grips == 0)
    return "landed there, each of its interfaces faces a cell, so the arm would have no face to hold it by";
  if (c.bases == 0) return "no free site of the body is within the arm's reach of the landing (reach table)";
  return "from every site within reach, every docking posture meets the body";
}

// The second transport (RouteOptions::short_hop_cells): the transport graph with only the hops
// of at most that many cells, flown with what is left of the budget after `used`. `tried` is
// false when it does not run: off, no budget left, no chain, a chain longer than allowed, or
// (given `same`) no hop dropped, so it would repeat that transport.
constexpr std::int64_t kApproachCells = 2;  // "next to the cell": a docked end this near it (L1)
struct ShortHops {
  bool tried = false;
  std::optional<Route> route;
  Route counts;
  PathFailure failure = PathFailure::unreachable;
  std::string why;
};
ShortHops short_hops(MotionOracle& oracle, const DockedState& start, CellIndex x, const std::string& cell, Vec3i at,
                     const std::vector<Rotation>& landings, const RouteOptions& options, std::size_t used,
                     const TransportGraph* same, FailedLegs* failed = nullptr) {
  ShortHops out;
  if (options.short_hop_cells == 0 || used >= options.max_evaluations) return out;
  TransportGraph g = transport_graph(oracle.body(), oracle.reach(), x, at, oracle.reach_radius(),
                                     options.short_hop_cells);
  if ((same && g.next == same->next) || g.to_go[0] < 0 ||
      static_cast<std::size_t>(std::max(g.to_go[0] - 1, 1)) > options.max_transport_parks)
    return out;
  RouteOptions rest = options;
  rest.max_evaluations = options.max_evaluations - used;
  out.tried = true;
  if (options.check_last_hops && g.to_go[0] >= 2) {
    Route probes;
    probes.evaluations = check_last_hops(g, oracle, x, at, landings, options.max_transport_parks);
    add_counts(out.counts, probes);
    rest.max_evaluations -= std::min(rest.max_evaluations, probes.evaluations);
  }
  const int hops = g.to_go[0];
  // The arm first crawls next to the cell, when neither end is: each hop's search is capped
  // (hop_evaluations), and a first hop that must also cross the body to the cell runs out.
  // In two stages, to within kApproachCells + 1 and then kApproachCells, each a greedy search
  // (RouteOptions::approach_crawl_weight): as one plain A* from far off, the search spent
  // most of its evaluations on the last crawl into the crowd round the cell (sat128's task
  // 220: 29,536 evaluations in one search, 3724 in two), and crossing sat128's grown shape
  // took 18,000-32,000 for 9 crawls that weight 2 finds in 750-4100 (task 293).
  const Configuration& body = oracle.body();
  const Vec3i from = body.cell(x).at;
  Route approach;
  approach.end = start;
  const std::size_t approach_budget = rest.max_evaluations / 2;
  std::size_t approach_used = 0;
  for (std::int64_t radius : {kApproachCells + 1, kApproachCells}) {
    if (radius > kApproachCells && !options.approach_in_stages) continue;
    const auto near = [&](CellIndex i) { return i != kNoCell && i != x && l1(body.cell(i).at - from) <= radius; };
    const DockedState& now = approach.end;
    if (near(body.find(now.sites[0].cell)) || near(body.find(now.sites[1].cell))) continue;
    std::vector<Site> goals;
    for (CellIndex i = 0; i < body.size(); ++i)
      if (near(i))
        for (Dir d : kDirs)
          if (oracle.free_site(Site{body.cell(i).id, d})) goals.push_back(Site{body.cell(i).id, d});
    RouteOptions crawl = rest;
    crawl.max_evaluations = approach_budget - std::min(approach_budget, approach_used);
    crawl.crawl_weight = options.approach_crawl_weight;
    const Route r = plan_crawl(oracle, now, goals, crawl);
    add_counts(out.counts, r);
    approach_used += r.evaluations;
    if (r.failure == PathFailure::stopped) {
      out.failure = PathFailure::stopped;
      out.why = r.reason;
      return out;
    }
    if (!r) break;
    approach.steps.insert(approach.steps.end(), r.steps.begin(), r.steps.end());
    approach.end = r.end;
  }
  rest.max_evaluations -= std::min(rest.max_evaluations, approach_used);
  Transport t(g, cell, at, landings, rest, oracle.reach());
  if (failed) t.share_failed_legs(*failed);
  out.route = t.run(oracle, approach.end, 0);
  if (!out.route && t.total.failure == PathFailure::none && options.level_hops_everywhere &&
      t.evaluations < rest.max_evaluations) {
    // No chain of nearer hops worked, within the budget: again, with level hops at every park.
    RouteOptions wider = rest;
    wider.max_evaluations = rest.max_evaluations - t.evaluations;
    Transport t2(g, cell, at, landings, wider, oracle.reach());
    t2.level_everywhere = true;
    t2.share_failed_legs(t.failed_legs());
    out.route = t2.run(oracle, approach.end, 0);
    add_counts(out.counts, t.total);
    t.total = t2.total;
    t.hops_tried += t2.hops_tried;
    t.last_reason = t2.last_reason;
  }
  if (out.route && !approach.steps.empty())
    out.route->steps.insert(out.route->steps.begin(), approach.steps.begin(), approach.steps.end());
  add_counts(out.counts, t.total);
  out.failure = t.total.failure == PathFailure::none ? PathFailure::unreachable : t.total.failure;
  out.why = "along " + std::to_string(hops) + " hops of at most " + std::to_string(options.short_hop_cells) +
            " cells: " + (t.total.failure == PathFailure::none ? "no chain worked" : t.total.reason) + " (" +
            std::to_string(t.hops_tried) + " hops tried; last: " + t.last_reason + ")";
  return out;
}

// plan_carry with at most `parks` intermediate parks (the budget covers the whole route);
// `after_park`: the cell was parked on the way already.
Route carry_with_parks(MotionOracle& oracle, const DockedState& start, const std::string& cell, Vec3i at,
                       const Rotation& orientation, const RouteOptions& options, int parks, bool after_park = false) {
  const Configuration& body = oracle.body();
  const CellIndex x = body.find(cell);
  if (x == kNoCell) return failed(PathFailure::invalid_request, "no cell '" + cell + "' in the body");
  const Cell& held = body.cell(x);
  if (at != held.at && body.occupied(at))
    return failed(PathFailure::invalid_request, "the target position " + to_string(at) + " is occupied");
  std::vector<bool> removed(body.size(), false);
  removed[x] = true;
  if (!body.is_connected(removed))
    return failed(PathFailure::body_breaks, "without '" + cell + "' the body falls apart: it cannot be carried");
  if (at == held.at && body.catalog().equivalent(held.type, held.orientation, orientation)) {
    Route r;  // already there
    r.end = start;
    return r;
  }
  // Landing orientations: every equivalent one whose landing leaves a valid body.
  std::vector<Rotation> wanted;
  for (const Rotation& r : Rotation::all())
    if (body.catalog().equivalent(held.type, r, orientation)) wanted.push_back(r);
  std::vector<Rotation> landings = valid_landings(body, x, at, wanted);
  if (landings.empty())
    return failed(PathFailure::body_breaks, "landing '" + cell + "' at " + to_string(at) +
                                                " leaves no valid body (disconnected, or a functional face blocked)");
  // Parks and regrips move only this cell, so the body it lands against is the same
  // whatever comes first: asked once, at the start of the route.
  if (!after_park) {
    const LandingCheck check = landing_possible(oracle, x, at, landings);
    if (!check.possible)
      return failed(PathFailure::no_landing,
                    "no base can set '" + cell + "' down at " + to_string(at) + ": " + no_landing_reason(check));
  }
  if (parks <= 0) return carry_search(oracle, start, cell, at, landings, options);
  RouteOptions first = options;
  first.max_evaluations = std::min(options.max_evaluations, options.direct_evaluations);
  Route direct = carry_search(oracle, start, cell, at, landings, first);
  const bool capped = direct.failure == PathFailure::budget && first.max_evaluations < options.max_evaluations;
  if (direct || !(capped || direct.failure == PathFailure::unreachable || direct.failure == PathFailure::not_reachable))
    return direct;

  Route total;
  add_counts(total, direct);
  // Transport: no single carry reaches the target (reach table); a chain of parks does.
  // First along the fewest hops; if that fails, along short hops (more parks, but short
  // carries get through where long ones meet functional parts and crowded parks).
  if (direct.failure == PathFailure::not_reachable && options.max_transport_parks > 0) {
    const TransportGraph g = transport_graph(body, oracle.reach(), x, at, oracle.reach_radius());
    const int hops = g.to_go[0];
    if (hops < 0)
      return failed(PathFailure::not_reachable,
                    direct.reason + "; and no chain of parks leads there (reach table, " +
                        std::to_string(g.nodes.size() - 2) + " park positions)");
    if (static_cast<std::size_t>(std::max(hops - 1, 1)) > options.max_transport_parks)
      return failed(PathFailure::not_reachable, direct.reason + "; the shortest chain of parks needs " +
                                                    std::to_string(hops - 1) + " parks, more than " +
                                                    std::to_string(options.max_transport_parks) + " allowed");
    RouteOptions first_transport = options;
    if (options.short_hop_cells > 0)
      first_transport.max_evaluations = std::min(options.max_evaluations, options.transport_evaluations);
    Transport t(g, cell, at, landings, first_transport, oracle.reach());
    auto r = t.run(oracle, start, 0);
    add_counts(total, t.total);
    std::string why = "carrying '" + cell + "' along a chain of " + std::to_string(hops - 1) + " park(s): " +
                      (t.total.failure == PathFailure::none ? "no chain worked" : t.total.reason) + " (" +
                      std::to_string(t.hops_tried) + " hops tried; last: " + t.last_reason + ")";
    PathFailure failure = t.total.failure == PathFailure::none ? PathFailure::unreachable : t.total.failure;
    // The short hops, when the first transport failed within its share (or used the share, not
    // the whole budget).
    const bool cut_by_budget = t.total.failure == PathFailure::budget &&
                               first_transport.max_evaluations >= options.max_evaluations;
    if (!r && t.total.failure != PathFailure::stopped && !cut_by_budget) {
      ShortHops s = short_hops(oracle, start, x, cell, at, landings, options, t.evaluations, &g, &t.failed_legs());
      add_counts(total, s.counts);
      if (s.tried) {
        r = std::move(s.route);
        why += "; then " + s.why;
        failure = s.failure;
      }
    }
    if (r) {
      take_route(total, std::move(*r));
      return total;
    }
    total.failure = failure;
    total.reason = failure == PathFailure::unreachable ? direct.reason + "; " + why : why;
    return total;
  }
  // Park: put the cell down on a free position next to the body, as near the middle of the
  // way as possible, then carry it on from there (regripping by any free face, from any base).
  std::vector<Rotation> any{held.orientation};
  for (const Rotation& r : Rotation::all())
    if (r != held.orientation) any.push_back(r);
  struct Park {
    std::int64_t far, sum;
    Vec3i p;
  };
  std::vector<Park> positions;
  for (CellIndex i = 0; i < body.size(); ++i) {
    if (i == x) continue;
    for (Dir d : kDirs) {
      const Vec3i p = step(body.cell(i).at, d);
      if (body.occupied(p) || p == at) continue;
      const std::int64_t a = d2(p, held.at), b = d2(p, at);
      positions.push_back(Park{std::max(a, b), a + b, p});
    }
  }
  std::sort(positions.begin(), positions.end(), [](const Park& a, const Park& b) {
    if (a.far != b.far) return a.far < b.far;
    if (a.sum != b.sum) return a.sum < b.sum;
    return std::tie(a.p.x, a.p.y, a.p.z) < std::tie(b.p.x, b.p.y, b.p.z);
  });
  positions.erase(std::unique(positions.begin(), positions.end(),
                              [](const Park& a, const Park& b) { return a.p == b.p; }),
                  positions.end());
  const std::vector<Site> grips = free_faces(oracle, cell);
  std::size_t tried = 0;
  for (const Park& park : positions) {
    if (tried >= options.park_candidates) break;
    if (total.evaluations >= options.max_evaluations) break;
    const std::vector<Rotation> here = valid_landings(body, x, park.p, any);
    if (here.empty() || !Search::any_carry_base(body, oracle.reach(), {cell}, park.p, here, grips)) continue;
    // From the park on: some parked orientation must let a carry base reach the target.
    bool onward = false;
    for (const Rotation& r : here) {
      Configuration parked(body.catalog_ptr());
      for (CellIndex i = 0; i < body.size(); ++i) {
        Cell c = body.cell(i);
        if (i == x) {
          c.at = park.p;
          c.orientation = r;
        }
        parked.add(std::move(c));
      }
      std::vector<Site> g2;
      for (Dir d : kDirs) {
        const CellIndex xi = parked.find(cell);
        if (parked.has_interface(xi, d) && !parked.occupied(step(park.p, d))) g2.push_back(Site{cell, d});
      }
      if (Search::any_carry_base(parked, oracle.reach(), {cell}, at, landings, g2)) {
        onward = true;
        break;
      }
    }
    if (!onward) continue;
    ++tried;
    RouteOptions sub = options;
    sub.max_evaluations = std::min(options.hop_evaluations, options.max_evaluations - total.evaluations);
    const Route leg1 = carry_search(oracle, start, cell, park.p, here, sub);
    add_counts(total, leg1);
    const bool leg_capped = sub.max_evaluations < options.max_evaluations - (total.evaluations - leg1.evaluations);
    if (leg1.failure == PathFailure::budget && leg_capped) continue;  // this park costs too much: the next one
    if (leg1.failure == PathFailure::budget || leg1.failure == PathFailure::stopped) {
      total.failure = leg1.failure;
      total.reason = "while parking '" + cell + "' at " + to_string(park.p) + ": " + leg1.reason;
      return total;
    }
    if (!leg1) continue;
    const MovedCell& m = leg1.steps.back().moved.front();
    Configuration parked(body.catalog_ptr());
    for (CellIndex i = 0; i < body.size(); ++i) {
      Cell c = body.cell(i);
      if (i == x) {
        c.at = m.at;
        c.orientation = m.orientation;
      }
      parked.add(std::move(c));
    }
    MotionOracle next(std::move(parked), oracle.arm(), oracle.joint_options(), oracle.seed(), oracle.shared_reach());
    const std::size_t left = options.max_evaluations - total.evaluations;
    sub.max_evaluations = options.halve_after_park ? left / 2 : left;
    const Route leg2 = carry_with_parks(next, leg1.end, cell, at, orientation, sub, parks - 1, true);
    add_counts(total, leg2);
    if (leg2.failure == PathFailure::budget && sub.max_evaluations < left) continue;  // its half spent: the next park
    if (leg2) {
      total.steps = leg1.steps;
      total.steps.insert(total.steps.end(), leg2.steps.begin(), leg2.steps.end());
      total.end = leg2.end;
      total.parks = 1 + leg2.parks;
      total.failure = PathFailure::none;
      total.reason.clear();
      return total;
    }
    if (leg2.failure == PathFailure::budget || leg2.failure == PathFailure::stopped) {
      total.failure = leg2.failure;
      total.reason = "after parking '" + cell + "' at " + to_string(park.p) + ": " + leg2.reason;
      return total;
    }
  }
  total.failure = total.evaluations >= options.max_evaluations ? PathFailure::budget : direct.failure;
  total.reason = direct.reason + "; and no park leads there (" + std::to_string(tried) + " park positions tried, " +
                 std::to_string(parks) + " park(s) at most)";
  // Last, from the route's start only: a chain of short hops (the parks above are near the
  // middle of the way, so one long carry on either side).
  if (!after_park && total.failure != PathFailure::budget) {
    ShortHops s = short_hops(oracle, start, x, cell, at, landings, options, total.evaluations, nullptr);
    add_counts(total, s.counts);
    if (s.route) {
      take_route(total, std::move(*s.route));
    } else if (s.tried) {
      total.failure = s.failure;
      total.reason += "; then " + s.why;
    }
  }
  return total;
}

}  // namespace

Route plan_carry(MotionOracle& oracle, const DockedState& start, const std::string& cell, Vec3i at,
                 const Rotation& orientation, const RouteOptions& options) {
  try {
    return carry_with_parks(oracle, start, cell, at, orientation, options, options.max_parks);
  } catch (const std::exception& e) {
    return failed(PathFailure::invalid_request, std::string("internal error: ") + e.what());
  } catch (...) {
    return failed(PathFailure::invalid_request, "internal error");
  }
}

namespace {

// A single group carry (no parks): the crawls and the one carry_group.
Route group_carry_search(MotionOracle& oracle, const DockedState& start, const std::vector<std::string>& cells, Vec3i at,
                         const Rotation& orientation, const RouteOptions& options) {
  if (cells.size() == 1) {
    RouteOptions one = options;
    one.max_parks = 0;
    return plan_carry(oracle, start, cells[0], at, orientation, one);
  }
  const Configuration& body = oracle.body();
  if (cells.empty()) return failed(PathFailure::invalid_request, "the group is empty");
  std::vector<bool> in_group(body.size(), false);
  std::vector<CellIndex> idx;
  for (const std::string& c : cells) {
    const CellIndex i = body.find(c);
    if (i == kNoCell) return failed(PathFailure::invalid_request, "no cell '" + c + "' in the body");
    if (in_group[i]) return failed(PathFailure::invalid_request, "the group names '" + c + "' twice");
    in_group[i] = true;
    idx.push_back(i);
  }
  {
    std::vector<bool> outside(body.size(), true);
    for (CellIndex i : idx) outside[i] = false;
    CellIndex count = 0;
    body.components(outside, &count);
    if (count != 1)
      return failed(PathFailure::invalid_request, "the group's cells are not connected among themselves");
  }
  if (!body.is_connected(in_group))
    return failed(PathFailure::body_breaks, "without the group the body falls apart: it cannot be carried");
  const Cell& ref = body.cell(idx[0]);
  const Rotation D = orientation * ref.orientation.inverse();
  Configuration after(body.catalog_ptr());
  bool moves = false;
  for (CellIndex i = 0; i < body.size(); ++i)
    if (!in_group[i]) after.add(body.cell(i));
  for (CellIndex i : idx) {
    Cell c = body.cell(i);
    const Vec3i p = at + D.apply(c.at - ref.at);
    const Rotation r = D * c.orientation;
    moves = moves || p != c.at || r != c.orientation;
    c.at = p;
    c.orientation = r;
    if (after.add(std::move(c)))
      return failed(PathFailure::invalid_request, "the group's landing overlaps a cell at " + to_string(p));
  }
  if (!moves) {
    Route r;  // already there
    r.end = start;
    return r;
  }
  if (auto d = after.validate(false))
    return failed(PathFailure::body_breaks, "landing the group leaves no valid body: " + d->message);
  Search s(oracle, options);
  s.carrying = true;
  s.group = cells;
  s.at = at;
  s.landings = {orientation};
  for (const std::string& c : cells)
    for (const Site& g : free_faces(oracle, c)) s.goals.push_back(g);
  return s.run(start);
}

// A group carry that no single carry makes, flown through group parks: the group set down
// on the way, translated in its orientation as it stands, in a valid body. The parks form a
// graph (every translation of the group inside the body's box grown by one, that overlaps no
// cell and leaves a valid body; a hop links two within kGroupHopCells cells, L1, and a park
// that near the target links to it); to_go counts the fewest hops left, breadth-first from
// the target, without any motion evaluated. The chain is flown depth-first: at each park,
// the hops one nearer (nearest the target first, park_candidates of them; refusals of the
// reach table do not count), then up to kSidewaysHops hops no nearer, to parks not already
// on the chain; max_transport_parks deep; each hop a group carry search capped at
// hop_evaluations of what is left of the budget. A hop that failed from the same arm state
// is not flown again (RouteOptions::remember_failed_legs).
class GroupTransport {
 public:
  static constexpr std::int64_t kGroupHopCells = 3;
  static constexpr std::size_t kSidewaysHops = 3;
  GroupTransport(const std::vector<std::string>& cells, Vec3i at, const Rotation& orientation,
                 const RouteOptions& options)
      : cells_(cells), at_(at), orientation_(orientation), opt_(options) {}
  Route total;  // counts over every hop tried; failure and reason when the budget or a stop ended it
  std::size_t hops_tried = 0;
  std::string last_reason;

  // The parks of the group in `body` and the hops left from each; the fewest hops from the
  // group where it stands, -1 when no chain of parks reaches the target.
  int map(const Configuration& body) {
    in_.assign(body.size(), false);
    std::vector<Vec3i> offsets;
    const Vec3i here = body.cell(body.find(cells_[0])).at;
    for (const std::string& c : cells_) {
      const CellIndex i = body.find(c);
      in_[i] = true;
      offsets.push_back(body.cell(i).at - here);
    }
    const auto low = [](Vec3i a, Vec3i b) { return Vec3i{std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; };
    const auto high = [](Vec3i a, Vec3i b) { return Vec3i{std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; };
    Vec3i lo = here, hi = here, olo{}, ohi{};  // the body's box; the group's, from its reference cell
    for (CellIndex i = 0; i < body.size(); ++i) {
      lo = low(lo, body.cell(i).at);
      hi = high(hi, body.cell(i).at);
    }
    for (const Vec3i& v : offsets) {
      olo = low(olo, v);
      ohi = high(ohi, v);
    }
    // A park overlaps no staying cell and touches one (else the body falls apart): checked
    // cell by cell before the whole body is validated.
    const auto may_park = [&](Vec3i q) {
      bool touches = false;
      for (const Vec3i& v : offsets) {
        const Vec3i p = q + v;
        const CellIndex i = body.at(p);
        if (i != kNoCell && !in_[i]) return false;
        for (Dir d : kDirs) {
          const CellIndex j = body.at(step(p, d));
          touches = touches || (j != kNoCell && !in_[j]);
        }
      }
      return touches;
    };
    parks_ = {here, at_};
    for (std::int64_t x = lo.x - 1 - ohi.x; x <= hi.x + 1 - olo.x; ++x)
      for (std::int64_t y = lo.y - 1 - ohi.y; y <= hi.y + 1 - olo.y; ++y)
        for (std::int64_t z = lo.z - 1 - ohi.z; z <= hi.z + 1 - olo.z; ++z) {
          const Vec3i q{x, y, z};
          if (q == here || q == at_ || !may_park(q) || !translated(body, q - here)) continue;
          parks_.push_back(q);
        }
    index_.clear();
    for (std::size_t k = 0; k < parks_.size(); ++k) index_.emplace(parks_[k], static_cast<int>(k));
    // Breadth-first from the target (node 1); hops are symmetric between parks.
    to_go_.assign(parks_.size(), -1);
    to_go_[1] = 0;
    std::vector<int> frontier{1};
    for (std::size_t h = 0; h < frontier.size(); ++h) {
      const int k = frontier[h];
      for (int k2 : hops_from(parks_[static_cast<std::size_t>(k)]))
        if (k2 != 1 && to_go_[static_cast<std::size_t>(k2)] < 0) {
          to_go_[static_cast<std::size_t>(k2)] = to_go_[static_cast<std::size_t>(k)] + 1;
          frontier.push_back(k2);
        }
    }
    return to_go_[0];
  }

  std::optional<Route> run(MotionOracle& o, const DockedState& start, std::size_t depth) {
    const Configuration& body = o.body();
    const Cell& ref = body.cell(body.find(cells_[0]));
    const Vec3i here = ref.at;
    const int d = to_go_[static_cast<std::size_t>(index_.at(here))];
    if (d == 1)
      if (auto last = hop(o, start, at_, orientation_)) return last;
    if (ended() || depth >= opt_.max_transport_parks) return std::nullopt;
    if (path_.empty()) path_.push_back(here);
    std::vector<int> next;
    for (int k : hops_from(here)) {
      const int dk = to_go_[static_cast<std::size_t>(k)];
      const Vec3i q = parks_[static_cast<std::size_t>(k)];
      if (k == 1 || dk < 0 || dk > d || std::find(path_.begin(), path_.end(), q) != path_.end()) continue;
      next.push_back(k);
    }
    std::sort(next.begin(), next.end(), [&](int ka, int kb) {
      const int da = to_go_[static_cast<std::size_t>(ka)], db = to_go_[static_cast<std::size_t>(kb)];
      if (da != db) return da < db;
      const Vec3i a = parks_[static_cast<std::size_t>(ka)], b = parks_[static_cast<std::size_t>(kb)];
      const std::int64_t la = l1(a - at_), lb = l1(b - at_);
      if (la != lb) return la < lb;
      if (d2(a, at_) != d2(b, at_)) return d2(a, at_) < d2(b, at_);
      return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
    });
    std::size_t nearer = 0, sideways = 0;
    for (int k : next) {
      const bool level = to_go_[static_cast<std::size_t>(k)] == d;
      std::size_t& tried = level ? sideways : nearer;
      if (tried >= (level ? kSidewaysHops : opt_.park_candidates)) continue;
      const Vec3i q = parks_[static_cast<std::size_t>(k)];
      auto leg = hop(o, start, q, ref.orientation);
      if (ended()) return std::nullopt;
      if (!leg) {
        if (last_failure_ != PathFailure::not_reachable) ++tried;  // the reach table's refusals cost nothing
        continue;
      }
      ++tried;
      MotionOracle next_oracle(*translated(body, q - here), o.arm(), o.joint_options(), o.seed(), o.shared_reach());
      path_.push_back(q);
      auto rest = run(next_oracle, leg->end, depth + 1);
      path_.pop_back();
      if (rest) {
        leg->steps.insert(leg->steps.end(), rest->steps.begin(), rest->steps.end());
        leg->end = rest->end;
        leg->parks = 1 + rest->parks;
        return leg;
      }
      if (ended()) return std::nullopt;
    }
    return std::nullopt;
  }
  bool ended() const { return total.failure == PathFailure::budget || total.failure == PathFailure::stopped; }

 private:
  const std::vector<std::string>& cells_;
  Vec3i at_;
  Rotation orientation_;
  const RouteOptions& opt_;
  PathFailure last_failure_ = PathFailure::none;
  std::vector<Vec3i> path_;  // where the group was set down so far (and its start): never again
  std::vector<Vec3i> parks_;  // [0] where the group stands, [1] the target, then the parks
  std::unordered_map<Vec3i, int, Vec3iHash> index_;
  std::vector<int> to_go_;
  // in_[i]: cell i is one of the group. Set by map(); it holds for every translated body too,
  // since a translation keeps the cells in the body's order.
  std::vector<bool> in_;
  FailedLegs failed_hops_;

  // The parks (and the target) one hop from p, in the order of parks_.
  std::vector<int> hops_from(Vec3i p) const {
    std::vector<int> out;
    for (std::int64_t x = -kGroupHopCells; x <= kGroupHopCells; ++x)
      for (std::int64_t y = -kGroupHopCells; y <= kGroupHopCells; ++y)
        for (std::int64_t z = -kGroupHopCells; z <= kGroupHopCells; ++z) {
          const Vec3i v{x, y, z};
          if (l1(v) == 0 || l1(v) > kGroupHopCells) continue;
          const auto f = index_.find(p + v);
          if (f != index_.end()) out.push_back(f->second);
        }
    std::sort(out.begin(), out.end());
    return out;
  }
  // The body with the group moved by v (orientations kept); nullopt when that overlaps a cell
  // or leaves no valid body.
  std::optional<Configuration> translated(const Configuration& body, Vec3i v) const {
    Configuration out(body.catalog_ptr());  // the cells in the body's order, as with_cell_at keeps it
    for (CellIndex i = 0; i < body.size(); ++i) {
      Cell c = body.cell(i);
      if (in_[i]) c.at = c.at + v;
      if (out.add(std::move(c))) return std::nullopt;  // overlap
    }
    if (out.validate(false)) return std::nullopt;
    return out;
  }
  // One group carry search to `to` (the reference cell's position) in `orientation`.
  std::optional<Route> hop(MotionOracle& o, const DockedState& start, Vec3i to, const Rotation& orientation) {
    if (total.evaluations >= opt_.max_evaluations) {
      total.failure = PathFailure::budget;
      total.reason = "no route within " + std::to_string(opt_.max_evaluations) + " motion evaluations";
      return std::nullopt;
    }
    RouteOptions sub = opt_;
    sub.max_evaluations = std::min(opt_.hop_evaluations, opt_.max_evaluations - total.evaluations);
    // The same hop from the same arm state failed before, reached along another chain.
    const std::string key = o.state_key(start) + '|' + to_string(o.body().cell(o.body().find(cells_[0])).at) + '>' +
                            to_string(to);
    if (opt_.remember_failed_legs && failed_hops_.count(key)) {
      last_failure_ = PathFailure::unreachable;
      return std::nullopt;
    }
    const Route r = group_carry_search(o, start, cells_, to, orientation, sub);
    add_counts(total, r);
    last_failure_ = r.failure;
    if (r.failure != PathFailure::not_reachable) ++hops_tried;
    if (r.failure == PathFailure::stopped) {
      total.failure = PathFailure::stopped;
      total.reason = r.reason;
      return std::nullopt;
    }
    if (!r) {
      if (r.failure != PathFailure::not_reachable)
        last_reason = "hop of the group to " + to_string(to) + ": " + r.reason;
      if (r.failure != PathFailure::budget || sub.max_evaluations == opt_.hop_evaluations) failed_hops_.insert(key);
      return std::nullopt;
    }
    return r;
  }
};

}  // namespace

Route plan_group_carry(MotionOracle& oracle, const DockedState& start, const std::vector<std::string>& cells, Vec3i at,
                       const Rotation& orientation, const RouteOptions& options) {
  try {
    const bool parks = cells.size() >= 2 && options.group_transport && options.max_transport_parks > 0;
    // As for one cell: with parks allowed, the single carry may use direct_evaluations; a carry
    // the reach table allows but no motion achieves would spend the whole budget proving it.
    RouteOptions first = options;
    if (parks) first.max_evaluations = std::min(options.max_evaluations, options.direct_evaluations);
    Route direct = group_carry_search(oracle, start, cells, at, orientation, first);
    const bool capped = direct.failure == PathFailure::budget && first.max_evaluations < options.max_evaluations;
    if (!parks || direct ||
        !(capped || direct.failure == PathFailure::unreachable || direct.failure == PathFailure::not_reachable))
      return direct;
    GroupTransport t(cells, at, orientation, options);
    add_counts(t.total, direct);  // the budget covers the single carry tried first
    const int hops = t.map(oracle.body());
    if (hops < 0 || static_cast<std::size_t>(std::max(hops - 1, 1)) > options.max_transport_parks) {
      Route out = t.total;
      out.failure = PathFailure::not_reachable;
      out.reason = direct.reason + "; and " +
                   (hops < 0 ? std::string("no chain of group parks (valid bodies, hops of at most ") +
                                   std::to_string(GroupTransport::kGroupHopCells) + " cells) reaches the target"
                             : "the fewest group parks on the way, " + std::to_string(hops - 1) + ", exceed the " +
                                   std::to_string(options.max_transport_parks) + " allowed");
      return out;
    }
    auto r = t.run(oracle, start, 0);
    Route out = t.total;
    if (r) {
      take_route(out, std::move(*r));
      return out;
    }
    if (!t.ended()) {
      out.failure = t.hops_tried == 0 ? PathFailure::not_reachable : PathFailure::unreachable;
      out.reason = direct.reason + "; and no chain of group parks worked (" + std::to_string(t.hops_tried) +
                   " hops tried" + (t.last_reason.empty() ? "" : "; last: " + t.last_reason) + ")";
    } else {
      out.reason = "carrying the group along parks: " + t.total.reason + " (" + std::to_string(t.hops_tried) +
                   " hops tried" + (t.last_reason.empty() ? "" : "; last: " + t.last_reason) + ")";
    }
    return out;
  } catch (const std::exception& e) {
    return failed(PathFailure::invalid_request, std::string("internal error: ") + e.what());
  } catch (...) {
    return failed(PathFailure::invalid_request, "internal error");
  }
}


}  // namespace cellsat
