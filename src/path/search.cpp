// Lazy A* over docked arm states (docs/path-planning.md). A state is the two docked sites
// and the posture; an edge is one crawl (either end the base), or, for a carry, the final
// carry from a state with an end on a grip face. Edges enter the queue unevaluated, with
// f = g + 1 + h(target); an edge's motion is asked of the oracle only when it is popped.
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <queue>
#include <unordered_map>
#include <utility>

#include "cellsat/path.hpp"

namespace cellsat {

namespace {

struct Node {
  std::array<Site, 2> sites;
  std::array<std::optional<Joints>, 2> q;  // the posture in the frame of sites[e] (computed lazily)
  int g = 0;
  int parent = -1;
  std::optional<Step> step;  // the step from the parent
};

struct Edge {
  int f = 0;
  int g = 0;             // g of the state the edge leads to
  std::uint64_t seq = 0;  // insertion order: FIFO among equals
  int node = 0;
  int base_end = 0;
  Site to;
  bool final = false;  // the carry
};

struct EdgeOrder {
  bool operator()(const Edge& a, const Edge& b) const {  // true: a after b
    if (a.f != b.f) return a.f > b.f;
    if (a.g != b.g) return a.g < b.g;  // deeper first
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
  // The carry: set for plan_carry.
  bool carrying = false;
  std::string cell;
  Vec3i at;
  std::vector<Rotation> landings;

  Route run(const DockedState& start) {
    Route r;
    start_eval_ = o_.stats().evaluations;
    start_hits_ = o_.stats().cache_hits;
    const auto done = [&](PathFailure f, std::string reason) {
      r.failure = f;
      r.reason = std::move(reason);
      r.expansions = expansions_;
      r.edges_popped = popped_;
      r.evaluations = o_.stats().evaluations - start_eval_;
      r.cache_hits = o_.stats().cache_hits - start_hits_;
      return r;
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
        const auto step = evaluate_carry(e);
        if (budget_hit_) return done(PathFailure::budget, reason_);
        if (!step) continue;
        std::vector<Step> steps = path_to(e.node);
        steps.push_back(*step);
        r.steps = std::move(steps);
        r.end = DockedState{{r.steps.back().base, r.steps.back().to}, r.steps.back().joints.q.back()};
        return done(PathFailure::none, {});
      }
      if (o_.stats().evaluations - start_eval_ >= opt_.max_evaluations)
        return done(PathFailure::budget, "no route within " + std::to_string(opt_.max_evaluations) +
                                             " motion evaluations (" + std::to_string(expansions_) + " states expanded)");
      const Node& u = nodes_[static_cast<std::size_t>(e.node)];
      const auto start_q = posture(e.node, e.base_end);
      if (!start_q) continue;
      const Site base = u.sites[static_cast<std::size_t>(e.base_end)];
      const Site from = u.sites[static_cast<std::size_t>(1 - e.base_end)];
      const StepOutcome& out = o_.crawl(base, from, e.to, *start_q);
      if (!out) continue;
      Node v;
      v.sites = {base, e.to};
      v.q[0] = out.end_joints();
      v.g = u.g + 1;
      v.parent = e.node;
      v.step = *out.step;
      const auto k = key_of(v);
      if (!k || index_.count(*k)) continue;
      const bool goal = !carrying && at_goal(v.sites);
      const int id = add(std::move(v), *k);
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
                    " states, " + std::to_string(o_.stats().evaluations - start_eval_) + " evaluations)");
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
  std::string reason_;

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
    return std::max(2, static_cast<int>(std::ceil(d / o_.reach_radius() - 1e-9)));
  }
  int h(const Site& a, const Site& b) const { return (carrying ? 1 : 0) + h_crawl(a, b); }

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
      if (carrying && is_goal(from) && base.cell != cell)
        queue_.push(Edge{n.g + 1, n.g + 1, seq_++, id, e, from, true});
      for (Site& t : o_.crawl_targets(base, from)) {
        const int f = n.g + 1 + h(base, t);
        queue_.push(Edge{f, n.g + 1, seq_++, id, e, std::move(t), false});
      }
    }
    return std::nullopt;
  }

  std::optional<Step> evaluate_carry(const Edge& e) {
    const auto q = posture(e.node, e.base_end);
    if (!q) return std::nullopt;
    const Node& u = nodes_[static_cast<std::size_t>(e.node)];
    const Site base = u.sites[static_cast<std::size_t>(e.base_end)];
    for (const Rotation& r : landings) {
      if (opt_.stop && opt_.stop()) return std::nullopt;
      if (o_.stats().evaluations - start_eval_ >= opt_.max_evaluations) {
        budget_hit_ = true;
        reason_ = "no carry within " + std::to_string(opt_.max_evaluations) + " motion evaluations";
        return std::nullopt;
      }
      const StepOutcome& out = o_.carry(base, e.to, at, r, *q);
      if (out) return *out.step;
    }
    return std::nullopt;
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

Route plan_carry(MotionOracle& oracle, const DockedState& start, const std::string& cell, Vec3i at,
                 const Rotation& orientation, const RouteOptions& options) {
  try {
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
    Search s(oracle, options);
    s.carrying = true;
    s.cell = cell;
    s.at = at;
    // Landing orientations: every equivalent one whose landing leaves a valid body.
    for (const Rotation& r : Rotation::all()) {
      if (!body.catalog().equivalent(held.type, r, orientation)) continue;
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
      if (ok && !after.validate(false)) s.landings.push_back(r);
    }
    if (s.landings.empty())
      return failed(PathFailure::body_breaks, "landing '" + cell + "' at " + to_string(at) +
                                                  " leaves no valid body (disconnected, or a functional face blocked)");
    for (Dir d : kDirs) {
      const Site g{cell, d};
      if (oracle.free_site(g)) s.goals.push_back(g);
    }
    return s.run(start);
  } catch (const std::exception& e) {
    return failed(PathFailure::invalid_request, std::string("internal error: ") + e.what());
  } catch (...) {
    return failed(PathFailure::invalid_request, "internal error");
  }
}

}  // namespace cellsat
