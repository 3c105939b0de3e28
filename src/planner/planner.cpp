// The planner's entry point: task plan → per task, the arm's route (crawls to a grip and
// the carry) in the body as it stands → one plan. See include/cellsat/planner.hpp and
// docs/paper-planner.md.
#include "cellsat/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <exception>
#include <iomanip>
#include <limits>
#include <locale>
#include <map>
#include <memory>
#include <new>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cellsat/task.hpp"

namespace cellsat {

std::string_view to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::ok: return "ok";
    case PlanStatus::invalid_problem: return "invalid problem";
    case PlanStatus::unknown_planner: return "unknown planner";
    case PlanStatus::no_tasks: return "no task plan";
    case PlanStatus::no_route: return "no route";
    case PlanStatus::stopped: return "stopped";
    case PlanStatus::time_limit: return "time limit";
    case PlanStatus::internal: return "internal error";
  }
  return "unknown";
}

std::vector<std::string_view> planner_names() { return {"paper", "direct"}; }

namespace {

// Seconds as a user wrote them: "400", "0.5" (std::to_string would say "400.000000").
std::string seconds_text(double s) {
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << std::setprecision(6) << s;
  return out.str();
}

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// SplitMix64: a task's seed from the plan's seed and the task's index, so that one task's
// motions do not depend on how many draws the tasks before it made.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

PlanResult failed(PlanStatus s, std::string message) {
  PlanResult r;
  r.status = s;
  r.message = std::move(message);
  return r;
}

std::string task_text(const Problem& p, const Task& t, std::size_t index) {
  std::string s = "task " + std::to_string(index + 1) + " (" + std::string(to_string(t.phase)) + ", ";
  if (t.group()) {
    s += "group of " + std::to_string(t.moves.size()) + " cells held by '" + p.initial.cell(t.moves[0].cell).id + "'";
  } else {
    s += "'" + p.initial.cell(t.moves[0].cell).id + "'";
  }
  const TaskMove& m = t.moves[0];
  return s + " from " + to_string(m.from) + " to " + to_string(m.to) + ")";
}

class Planner {
 public:
  Planner(const Problem& problem, const PlanOptions& options) : p_(problem), opt_(options), joint_(options.joint) {
    // One cache of straight phases for every oracle of this plan (they do not depend on
    // the body, only on the arm and the lines).
    if (!joint_.straight_cache) joint_.straight_cache = make_straight_cache();
  }

  PlanResult run() {
    const Clock::time_point t0 = Clock::now();
    if (opt_.time_limit_s > 0.0)
      deadline_ = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt_.time_limit_s));
    if (auto why = check_problem()) return failed(PlanStatus::invalid_problem, *why);
    if (opt_.planner != "paper" && opt_.planner != "direct")
      return failed(PlanStatus::unknown_planner, "no planner named '" + opt_.planner + "' (known: paper, direct)");

    // 1. Task planning.
    TaskResult tasks = opt_.planner == "paper" ? plan_tasks_paper(p_) : plan_tasks_direct(p_, opt_.direct);
    const double task_ms = ms_since(t0);
    if (!tasks) {
      PlanResult r = failed(PlanStatus::no_tasks, tasks.failure ? tasks.failure->message : "no task plan");
      return r;
    }
    const TaskPlan& tp = *tasks.plan;

    // 2. Path (and joint) planning, task by task, in the body as it stands.
    const Clock::time_point t1 = Clock::now();
    Plan out;
    out.planner = opt_.planner;
    out.seed = opt_.seed;
    out.placement = tp.placement;
    out.arm = *p_.initial.arm;
    PlanResult r;
    r.tasks_total = tp.tasks.size();

    Progress at;
    at.state = initial_state(p_);
    at.docked.sites = *p_.initial.arm;
    {
      MotionOracle oracle(p_.initial, opt_.arm, joint_, opt_.seed);
      // The problem leaves the arm's initial posture open: the first docking posture from
      // which an end can back out of its site. If in none can either end, without leaving
      // the joint limits, the arm is stuck: no step can start, nor could it have docked
      // there (docking is the same straight line, reversed).
      bool stuck = false;
      const auto leaves = oracle.leavable_posture(at.docked.sites, &stuck);
      const auto q = leaves ? leaves : oracle.docked_posture(at.docked.sites[0], at.docked.sites[1]);
      if (!q)
        return failed(PlanStatus::invalid_problem, "no joint angles within the limits dock the arm at its initial sites " +
                                                       to_string(at.docked.sites[0]) + " and " + to_string(at.docked.sites[1]));
      if (stuck)
        return failed(PlanStatus::invalid_problem,
                      "the arm cannot leave its initial sites " + to_string(at.docked.sites[0]) + " and " +
                          to_string(at.docked.sites[1]) +
                          ": in every posture that docks it there, backing either end straight out of its site "
                          "leaves the joint limits, so no step can start (nor could the arm have docked there)");
      at.docked.q = *q;
    }
    const Progress initial = at;

    ro_ = opt_.route;
    ro_.stop = [&] {
      if (stopped_ || timed_out_) return true;  // once said, the caller's callback is not asked again
      if (opt_.stop && opt_.stop()) stopped_ = true;
      if (deadline_ && Clock::now() >= *deadline_) timed_out_ = true;
      return stopped_ || timed_out_;
    };
    reach_ = std::make_shared<const ReachTable>(opt_.arm);

    // The direct planner's attempt runs twice at most: if it stalls, it runs again from the
    // start with the landing filter (RouteOptions::landing_filter: carries only from bases
    // that can set the cell down). The routes differ, so the bodies the re-plans see differ,
    // and a greedy task order that stalls one way often plans the other.
    const bool direct = opt_.planner == "direct";
    std::optional<PlanResult> failure;
    std::string first_attempt;  // why the first attempt stalled, when it did
    // Where planning is, for a time limit or a stop: the task counts start again with each
    // attempt and each plan of the whole problem, so a count alone would mislead.
    std::string stage;
    // The re-plans of one attempt (below) need the body where it stands.
    const auto here = [&] {
      Problem h;
      h.name = p_.name;
      h.initial = configuration_of(p_, at.state);
      h.initial.arm = at.docked.sites;
      h.expected = p_.expected;
      h.placement = p_.placement;
      return h;
    };
    const auto going_on = [&] {
      return failure && failure->status == PlanStatus::no_route && direct && !stopped_ && !timed_out_;
    };
    // When the direct tasks left have no route in any order (each refused or failed), the
    // direct task planner plans again from the body as it stands (its cells in place stay),
    // as long as each new plan gets some task routed or its failures teach something.
    // A re-plan from a body that an earlier re-plan of this attempt started from, with
    // nothing learned since, ends them: the next plan would be the same one. (Learned: a
    // move to avoid, a cell to move aside. The task planner is deterministic and what is
    // known only grows, so the sizes tell.) With something learned the plan differs, so a
    // re-plan that routes nothing but learns goes on too: case 9 of 17-32 cells moved a
    // cell aside to parks where no base could set it down, and its attempt ended after 1
    // task; now it plans without the fallback. Ending at any body met again instead took
    // case 1 of 17-32 cells from 346 motions to 245, but case 10 from 229 to 479 and the
    // 8-16-cell campaign from 2781 to 2883 (docs/planners.md).
    // Returns how many plans it made.
    const auto replan_from_here = [&] {
      struct ReplanStart {
        BodyState body;
        std::size_t known;  // moves avoided and evictions, when it started
      };
      const auto known = [&] { return unroutable_.size() + evictions_.size(); };
      std::size_t replans = 0;
      std::vector<ReplanStart> replanned_from;
      while (going_on() && replans < kReplans) {
        const auto met = [&](const ReplanStart& s) {
          return s.body.at == at.state.at && s.body.orientation == at.state.orientation && s.known == known();
        };
        if (std::any_of(replanned_from.begin(), replanned_from.end(), met)) break;
        replanned_from.push_back({at.state, known()});
        const std::size_t before = r.tasks_done, known_before = known();
        // The new plan avoids the moves whose searches failed (from where their cells stand),
        // so it differs from the last one: another cell takes the target, or the cell is
        // parked first and comes from elsewhere. The paper's fallback runs below, not here.
        DirectPlannerOptions again_options = opt_.direct;
        again_options.paper_fallback = false;
        again_options.avoid = unroutable_;
        again_options.evict = evictions_;
        evictions_planned_ = evictions_.size();
        TaskResult again = plan_tasks_direct(here(), again_options);
        if (!again) break;
        ++replans;
        r.tasks_total = r.tasks_done + again.plan->tasks.size();
        out.placement = again.plan->placement;
        failure = route_tasks(*again.plan, at, out, r, true);
        if (r.tasks_done == before && known() == known_before) break;
      }
      return replans;
    };
    for (int attempt = 0; attempt < (direct && !opt_.route.landing_filter ? 2 : 1); ++attempt) {
      if (attempt > 0) {
        first_attempt = failure->message;
        at = initial;
        out.steps.clear();
        out.placement = tp.placement;
        r.tasks_done = 0;
        r.tasks_total = tp.tasks.size();
        forget_learned();
        stage = "the direct planner's second attempt (from the start, with the landing filter)";
      }
      ro_.landing_filter = opt_.route.landing_filter || attempt > 0;
      failure = route_tasks(tp, at, out, r, direct);
      const std::size_t replans = replan_from_here();
      if (!failure) {
        std::string how;
        if (replans > 0) {
          how = "the direct task planner planned again from where its tasks stalled (" + std::to_string(replans) +
                (replans == 1 ? " time" : " times");
          // Which cells those plans moved out of another's way (the evictions they had), in the order found.
          for (std::size_t k = 0; k < evictions_planned_; ++k)
            how += (k == 0 ? "; out of the way: '" : ", '") + p_.initial.cell(evictions_[k].cell).id + "' for '" +
                   p_.initial.cell(evictions_[k].blocked).id + "'";
          how += ")";
        }
        if (attempt > 0)
          how = "the direct plan's " + first_attempt + "; planned again from the start with the landing filter" +
                (how.empty() ? "" : ": " + how);
        r.fallback = how;
      }
      if (!going_on()) break;
    }
    // The direct planner never gives up where the paper's succeeds: the paper's planner goes
    // on from the body as it stands, and if that fails too, it plans the whole problem from
    // the start (without the landing filter, as the paper planner runs).
    ro_.landing_filter = opt_.route.landing_filter;
    failed_searches_.clear();
    if (going_on()) {
      const std::string first_failure = failure->message;
      if (TaskResult rest = plan_tasks_paper(here()); rest) {
        r.tasks_total = r.tasks_done + rest.plan->tasks.size();
        out.placement = rest.plan->placement;
        stage = "the paper's planner, going on from where the direct plans stalled";
        failure = route_tasks(*rest.plan, at, out, r);
      }
      if (failure && failure->status == PlanStatus::no_route && !stopped_ && !timed_out_) {
        if (TaskResult all = plan_tasks_paper(p_); all) {
          at = initial;
          failed_searches_.clear();
          out.steps.clear();
          out.placement = all.plan->placement;
          r.tasks_done = 0;
          r.tasks_total = all.plan->tasks.size();
          r.fallback = "the direct plan's " + first_failure + "; the paper's planner planned the whole problem";
          stage = "the paper's planner, planning the whole problem from the start";
          failure = route_tasks(*all.plan, at, out, r);
          // Where the paper's plan stalls too (a grow carry that no base can set down beside
          // the intermediate, say), the direct task planner goes on from there, with its
          // re-plans and evictions: the body is sorted then, and part grown. If that fails as
          // well, the paper plan's failure is the one reported.
          if (going_on() && r.tasks_done > 0) {
            const PlanResult paper_failure = *failure;
            forget_learned();
            const std::size_t paper_tasks = r.tasks_done;
            stage = "the direct task planner, going on from where the paper's plan stalled";
            const std::size_t replans = replan_from_here();
            if (!failure)
              r.fallback += " as far as its " + paper_failure.message + ", after " + std::to_string(paper_tasks) +
                            " tasks; the direct task planner went on from there (" + std::to_string(replans) +
                            (replans == 1 ? " plan)" : " plans)");
            else if (failure->status == PlanStatus::no_route)
              failure = paper_failure;
          }
        }
      } else if (!failure) {
        r.fallback = "the direct plan's " + first_failure + "; the paper's planner went on from there";
      }
    }
    if (failure && failure->status == PlanStatus::no_route && r.tasks_done == 0 && !stopped_ && !timed_out_) {
      // Nothing was routed: say so when the arm cannot make even a first move.
      MotionOracle oracle(p_.initial, opt_.arm, search_options(), opt_.seed, reach_);
      if (!oracle.can_crawl(initial.docked))
        failure->message = "the arm is boxed in at its initial sites " + to_string(initial.docked.sites[0]) +
                           " and " + to_string(initial.docked.sites[1]) + ": no crawl of either end to another site (" +
                           std::to_string(kFirstCrawlsTried) +
                           " tried per end) is free of collisions, so no task can start; " + failure->message;
    }
    if (failure) return *failure;
    const bool stopped = stopped_, timed_out = timed_out_;
    // A deadline or stop that comes after the last task was routed (the loop asks once more)
    // does not throw the finished plan away.
    const bool complete = r.tasks_done == r.tasks_total;
    if (!complete && !stopped && !timed_out)
      return failed(PlanStatus::internal, "planning ended after " + std::to_string(r.tasks_done) + " of " +
                                              std::to_string(r.tasks_total) + " tasks without a reason");
    if ((stopped || timed_out) && !complete) {
      r.status = stopped ? PlanStatus::stopped : PlanStatus::time_limit;
      r.message = (stopped ? std::string("stopped") : "the time limit of " + seconds_text(opt_.time_limit_s) +
                                                          " s passed") +
                  " after " + std::to_string(r.tasks_done) + " of " + std::to_string(r.tasks_total) + " tasks" +
                  (stage.empty() ? "" : ", in " + stage);
      return r;
    }

    out.stats.lower_bound_carries = lower_bound_carries(p_).carries;
    out.stats.time_ms.task = task_ms;
    out.stats.time_ms.path = ms_since(t1);
    out.stats.time_ms.joint = 0.0;  // joint planning runs inside path planning's edge evaluations: counted there
    const PlanStats::TimeMs times = out.stats.time_ms;
    const std::size_t lb = out.stats.lower_bound_carries;
    out.stats = recount_stats(out, p_.initial.size());
    out.stats.lower_bound_carries = lb;
    out.stats.time_ms = times;
    out.stats.time_ms.total = ms_since(t0);
    r.status = PlanStatus::ok;
    r.plan = std::move(out);
    return r;
  }

 private:
  const Problem& p_;
  const PlanOptions& opt_;
  JointPlanOptions joint_;  // opt_.joint, with a straight-phase cache
  std::optional<Clock::time_point> deadline_;
  RouteOptions ro_;
  bool stopped_ = false, timed_out_ = false;
  // What the last task route_task tried came to.
  struct RouteOutcome {
    std::size_t evaluations = 0;
    PathFailure failure = PathFailure::none;
    // The cell in the way: the one most of its failed carries met backing out, or, when no
    // base could set the cell down (no_landing), the one its dock lines met most, or, when
    // the cell has no free grip face (no_grip), a cell covering one of its interface faces.
    CellIndex stuck_on = kNoCell;
    bool no_grip = false;
    std::string why;               // when it failed: the reason (the failure's message after "<task>: ")
  };
  RouteOutcome last_route_;
  std::shared_ptr<const ReachTable> reach_;
  std::vector<AvoidedMove> unroutable_;  // one-cell moves whose route search failed
  // Task searches that failed without their budget cutting them short, by their moves
  // (search_key), with how many tasks were done then. Within one attempt the body and the
  // arm change only when a task routes, so while tasks_done is the same, the same search
  // (same body, start, seed and options) would fail the same way: route_tasks takes its
  // outcome from here instead of searching again. Cleared whenever the body is reset or
  // the route options change.
  struct FailedSearch {
    std::size_t tasks_done;
    RouteOutcome outcome;
  };
  std::map<std::vector<std::int64_t>, FailedSearch> failed_searches_;
  static std::vector<std::int64_t> search_key(const Task& task) {
    std::vector<std::int64_t> key;
    for (const TaskMove& m : task.moves)
      key.insert(key.end(), {static_cast<std::int64_t>(m.cell), m.to.x, m.to.y, m.to.z, m.from_orientation.index(),
                             m.orientation.index()});
    return key;
  }
  std::vector<Eviction> evictions_;      // cells found in the way of such a move
  std::size_t evictions_planned_ = 0;    // the first ones, which a re-plan has had

  // Where planning stands: the body and the docked arm after the steps so far.
  struct Progress {
    BodyState state;
    DockedState docked;
  };

  // Routes the tasks of `tp` from `at`, appending their steps to `out` and counting them in
  // `r` (tasks_done, evaluations). A failure (no route, internal) is returned; a stop or the
  // deadline just ends the loop (the caller reports it).
  //
  // With `defer` (the direct planner's tasks, each a move of one cell to a position in the
  // final shape or to a park), a task without a route is put off and tried again after the
  // others have changed the body, up to kDeferrals times; the later tasks of its cells wait
  // for it, so each cell's moves keep their order and the final body is the same. The path
  // layer checks every move against the body as it stands (connected without the cell,
  // valid after landing, target empty), so an order the task planner did not check is safe.
  static constexpr int kDeferrals = 2;
  // Direct task plans from where the last one stalled. More route more tasks but not more
  // of the goal: on sat128, 24 routed 163 tasks, yet the work left after each re-plan stayed
  // between 70 and 109 tasks (docs/planners.md, "Where sat128 stalls").
  static constexpr std::size_t kReplans = 8;
  // A fixed-order task's carries try these multiples of the route options' park positions
  // per park and motion evaluations (route_task; 12 and 48,000 with the defaults). With 6
  // parks, sat28's paper plan stopped at task 58 (a grow carry, 6 parks tried in 1000
  // evaluations). sat128's seventh melt carry (a solar panel across the plate) needs about
  // 3700 evaluations and its twelfth (`sol03`) 6338; with 6000 the paper plan stopped there,
  // with 12,000 at task 30 (an arm that lands each carry at the intermediate's far tip
  // crawls back 12 times), with 24,000 at task 33 (24,115 needed), with 48,000 at task 60.
  // Four times the parks changed nothing on either example and made failures slower.
  // Multiples, not floors, so that a caller's smaller budget (0: none) holds.
  // Deferrable tasks fly neither short hops nor group parks (RouteOptions::short_hop_cells,
  // group_transport): with them the direct planner's first attempt kept a paper task plan it
  // would otherwise have re-planned, and generated case 13 of 12 cells took 350 motions
  // instead of 198 (docs/path-planning.md, "Short hops"). Nor do they halve their budget
  // after a park (halve_after_park): a task put off is tried again anyway, and with it the
  // direct plans changed both ways (sat16 72 -> 85 motions, sat28 160 -> 102).
  static constexpr std::size_t kFixedOrderParks = 2;
  static constexpr std::size_t kFixedOrderEvaluations = 16;
  // Free crawls a direct task's route must leave the arm (route_task).
  static constexpr std::size_t kFreeCrawlsLeft = 2;
  static constexpr std::size_t kEveryTarget = std::numeric_limits<std::size_t>::max();
  // Searches only ask whether an edge has a motion (first_free: no clearance measured);
  // the steps a route keeps are evaluated again with the caller's pick (refine_steps).
  JointPlanOptions search_options() const {
    JointPlanOptions o = joint_;
    o.pick = CandidatePick::first_free;
    return o;
  }
  std::optional<PlanResult> route_tasks(const TaskPlan& tp, Progress& at, Plan& out, PlanResult& r,
                                        bool defer = false) {
    const JointPlanOptions search_joint = search_options();
    std::vector<std::size_t> pending(tp.tasks.size());
    for (std::size_t j = 0; j < pending.size(); ++j) pending[j] = j;
    std::vector<int> deferred(tp.tasks.size(), 0);
    // Retries are quick (PlanOptions::retry_evaluations): a task put off after a failed search
    // is tried again with the small budget. A retry that used it all waits, uncounted, until a
    // pass in which nothing routes, and then has the full budget once more. A retry that
    // failed within the small budget is final: a search the budget does not cut short is the
    // full search (Path.SmallerBudgetsOnlyCutSearchesShort).
    const std::size_t full_budget = ro_.max_evaluations;
    const std::size_t retry_budget =
        defer && opt_.retry_evaluations > 0 ? std::min(opt_.retry_evaluations, full_budget) : full_budget;
    std::vector<bool> quick(tp.tasks.size(), false);  // the task's next search has the small budget
    std::optional<PlanResult> put_off;  // the first deferred task's failure
    while (!pending.empty()) {
      std::vector<std::size_t> later;
      std::vector<bool> waiting(p_.initial.size(), false);  // cells with a task put off
      bool advanced = false, cut_short = false;
      for (std::size_t j : pending) {
        const Task& task = tp.tasks[j];
        const bool waits = std::any_of(task.moves.begin(), task.moves.end(),
                                       [&](const TaskMove& m) { return waiting[m.cell]; });
        if (waits) {
          later.push_back(j);
          continue;
        }
        const std::size_t budget = quick[j] ? retry_budget : full_budget;
        std::optional<PlanResult> f;
        const std::vector<std::int64_t> key = search_key(task);
        const auto seen = failed_searches_.find(key);
        if (seen != failed_searches_.end() && seen->second.tasks_done == r.tasks_done) {
          // Its outcome with this budget: the same failure, or cut short where the failed
          // search went past the small budget (a search the budget does not cut short is
          // the full search, Path.SmallerBudgetsOnlyCutSearchesShort).
          last_route_ = seen->second.outcome;
          f = r;
          f->status = PlanStatus::no_route;
          f->message = task_text(p_, task, r.tasks_done) + ": " + last_route_.why;
          report_unchanged(task, r);
        } else {
          f = route_task(task, at, out, r, search_joint, budget, defer);
          if (stopped_ || timed_out_) return std::nullopt;
          if (!f) {
            advanced = true;
            continue;
          }
          if (f->status == PlanStatus::no_route && (budget == full_budget || last_route_.evaluations < budget))
            failed_searches_[key] = FailedSearch{r.tasks_done, last_route_};
        }
        if (quick[j] && f->status == PlanStatus::no_route && last_route_.evaluations >= retry_budget) {
          cut_short = true;
          for (const TaskMove& m : task.moves) waiting[m.cell] = true;
          later.push_back(j);
          continue;
        }
        // A refusal that cost nothing (the body as it stands: the cell holds others
        // together, the target is taken) is waiting for other tasks; only searches that
        // failed count against the task's deferrals.
        if (f->status != PlanStatus::no_route || !defer || stopped_ || timed_out_) return f;
        if (last_route_.evaluations > 0) {
          // A cell in the way of every carry is moved aside in the next plan; a move that
          // fails otherwise (or again once that was tried) is avoided from where it starts.
          if (!task.group()) evict_or_avoid(task.moves[0], at.state);
          if (++deferred[j] > kDeferrals) return f;
          quick[j] = retry_budget < full_budget;
        } else if ((last_route_.failure == PathFailure::no_landing || last_route_.no_grip) && !task.group()) {
          // No base can set the cell down there while the body stands as it is, or the arm
          // cannot take hold of the cell: it waits (another task may clear the way), and the
          // next plan moves the cell most in the way of its dock lines aside, or the one
          // covering its face; when there is none, or that was tried, a re-plan avoids the
          // move from here. A park with no landing is avoided at once: another park position
          // serves as well, where moving a cell aside for a park is a move more (case 9 of
          // 17-32 cells parked 'c3' where 'c11' met every dock line, then ended).
          if (task.phase == TaskPhase::melt && !last_route_.no_grip)
            avoid(task.moves[0], at.state);
          else
            evict_or_avoid(task.moves[0], at.state);
        }
        if (!put_off) put_off = f;
        for (const TaskMove& m : task.moves) waiting[m.cell] = true;
        later.push_back(j);
        if (ro_.stop()) return std::nullopt;
      }
      if (ro_.stop()) return std::nullopt;
      if (!advanced && !later.empty()) {
        if (!cut_short) return put_off;
        // Nothing routed in this pass, and some retries were cut short: those get the full
        // budget again.
        std::fill(quick.begin(), quick.end(), false);
      }
      pending = std::move(later);
    }
    return std::nullopt;
  }

  // The oracle of a task's search in the body `state`. Until a task routes, the tasks put
  // off and tried again search the same body from the same arm state with the same seed
  // (the task's index), and their crawls overlap: the oracle is kept for them, each search
  // starting afresh in its counts and answers (MotionOracle::restart) but not planning a
  // motion an earlier one planned. Plans are the same as with an oracle per search. The
  // joint options are not compared: every task searches with search_options().
  MotionOracle& oracle_of(const BodyState& state, const JointPlanOptions& search_joint, std::uint64_t seed) {
    if (task_oracle_ && task_oracle_seed_ == seed && task_oracle_state_.at == state.at &&
        task_oracle_state_.orientation == state.orientation) {
      task_oracle_->restart();
      return *task_oracle_;
    }
    task_oracle_ = std::make_unique<MotionOracle>(configuration_of(p_, state), opt_.arm, search_joint, seed, reach_);
    task_oracle_state_ = state;
    task_oracle_seed_ = seed;
    return *task_oracle_;
  }
  std::unique_ptr<MotionOracle> task_oracle_;
  BodyState task_oracle_state_;
  std::uint64_t task_oracle_seed_ = 0;

  // What the re-plans learned (moves to avoid, cells to move aside) and the failed searches
  // remembered: forgotten when planning starts again from another body.
  void forget_learned() {
    unroutable_.clear();
    failed_searches_.clear();
    evictions_.clear();
    evictions_planned_ = 0;
  }

  // The cell in the way of the last route (last_route_.stuck_on), if there is one, is moved
  // aside in the next plan (an eviction); when there is none, or the eviction was planned
  // once already, the move is avoided from where its cell stands. An eviction known but
  // not yet planned changes nothing.
  void evict_or_avoid(const TaskMove& m, const BodyState& state) {
    const CellIndex y = last_route_.stuck_on;
    const Eviction aside{y, y == kNoCell ? Vec3i{} : state.at[y], m.cell};
    const auto known = std::find(evictions_.begin(), evictions_.end(), aside);
    const bool tried = known < evictions_.begin() + static_cast<std::ptrdiff_t>(evictions_planned_);
    const bool evictable = y != kNoCell && y != m.cell;
    if (evictable && known == evictions_.end())
      evictions_.push_back(aside);
    else if (!evictable || tried)
      avoid(m, state);
  }

  // Re-plans avoid the move `m` from where its cell stands in `state`.
  void avoid(const TaskMove& m, const BodyState& state) {
    const AvoidedMove failed_move{m.cell, state.at[m.cell], m.to};
    if (std::find(unroutable_.begin(), unroutable_.end(), failed_move) == unroutable_.end())
      unroutable_.push_back(failed_move);
  }

  // The progress report of a task whose failure is taken from its last search (route_tasks):
  // no evaluation, and the reason it failed then.
  void report_unchanged(const Task& task, const PlanResult& r) const {
    if (!opt_.progress) return;
    TaskProgress t;
    t.index = r.tasks_done;
    t.total = r.tasks_total;
    t.task = task_text(p_, task, r.tasks_done);
    t.reason = "not searched again, the body is as it was when it failed: " + last_route_.why;
    opt_.progress(t);
  }

  // One task routed from `at` (its steps appended to `out`, counted in `r`); nullopt when
  // it was routed or planning was stopped, else the failure.
  // Its search may spend at most `evaluations` motion evaluations. `deferrable`: a direct
  // task, which route_tasks may put off (it must leave the arm room to move).
  std::optional<PlanResult> route_task(const Task& task, Progress& at, Plan& out, PlanResult& r,
                                       const JointPlanOptions& search_joint, std::size_t evaluations,
                                       bool deferrable) {
    BodyState& state = at.state;
    {
      const std::size_t i = r.tasks_done;  // the task's index in the whole plan
      if (ro_.stop()) return std::nullopt;
      const Clock::time_point task_t0 = Clock::now();
      const std::uint64_t task_seed = mix(opt_.seed ^ mix(i));
      MotionOracle& oracle = oracle_of(state, search_joint, task_seed);
      RouteOptions budget = ro_;
      budget.max_evaluations = evaluations;
      // A task of a fixed order (the paper's) that fails ends the plan, so its carries try
      // more parks, chains of short hops and group parks before giving up. A deferrable task
      // is put off and the order re-planned instead: a better order beats a long detour.
      if (deferrable) {
        budget.short_hop_cells = 0;
        budget.group_transport = false;
        budget.halve_after_park = false;
      } else {
        budget.park_candidates *= kFixedOrderParks;
        budget.max_evaluations *= kFixedOrderEvaluations;
      }
      Route route;
      const TaskMove& held = task.moves[0];
      if (task.group()) {
        std::vector<std::string> ids;
        for (const TaskMove& m : task.moves) ids.push_back(p_.initial.cell(m.cell).id);
        // The group's rigid turn is the task's; its reference cell may sit in an orientation
        // only equivalent to the one the task planner assumed, so the landing orientation
        // asked for is that turn applied to where the reference really is.
        const Rotation turn = held.orientation * held.from_orientation.inverse();
        route = plan_group_carry(oracle, at.docked, ids, held.to, turn * state.orientation[held.cell], budget);
      } else {
        route = plan_carry(oracle, at.docked, p_.initial.cell(held.cell).id, held.to, held.orientation, budget);
      }
      r.evaluations += route.evaluations;
      last_route_ = RouteOutcome{route.evaluations, route.failure, kNoCell, false, {}};
      std::size_t stuck_on_count = 0;
      const bool landing = route.failure == PathFailure::no_landing;
      for (const auto& [id, n] : landing ? oracle.landings_met() : oracle.carries_stuck_on())
        if (n > stuck_on_count) {
          stuck_on_count = n;
          last_route_.stuck_on = p_.initial.find(id);
        }
      const auto report = [&](bool ok, const std::string& why) {
        if (!opt_.progress) return;
        TaskProgress t;
        t.index = i;
        t.total = r.tasks_total;
        t.task = task_text(p_, task, i);
        t.ok = ok;
        t.steps = route.steps.size();
        t.parks = route.parks;
        t.evaluations = route.evaluations;
        t.ms = ms_since(task_t0);
        t.reason = why;
        opt_.progress(t);
      };
      const auto no_route = [&](const std::string& why) {
        report(false, why);
        last_route_.why = why;
        PlanResult f = r;
        f.status = PlanStatus::no_route;
        f.message = task_text(p_, task, i) + ": " + why;
        return f;
      };
      if (!route && !task.group() && route.evaluations == 0) {
        // Every interface face of the cell is covered: the arm cannot take hold of it, now
        // or after whatever refused the task first (its landing, the body without it). The
        // first neighbour on one whose removal keeps the body whole is the cell in the way,
        // moved aside by the next plan. Case 7 of 17-32 cells stalled three tasks from the
        // end so, its re-plans parking cells elsewhere; case 9 plans with such evictions.
        const Configuration& body = oracle.body();
        const CellIndex x = body.find(p_.initial.cell(held.cell).id);
        bool grip = false;
        for (Dir d : kDirs) grip = grip || oracle.free_site(Site{body.cell(x).id, d});
        if (!grip) {
          last_route_.no_grip = true;
          const std::vector<CellIndex> cut = body.articulation_points();
          for (Dir d : kDirs) {
            if (!body.has_interface(x, d)) continue;
            const CellIndex y = body.at(front_of(body, x, d));
            if (y == kNoCell || std::find(cut.begin(), cut.end(), y) != cut.end()) continue;
            last_route_.stuck_on = p_.initial.find(body.cell(y).id);
            break;
          }
        }
      }
      if (!route) {
        // Name the cell in the way, when the carries could not even leave.
        std::string why = route.reason;
        if (last_route_.stuck_on != kNoCell) {
          const std::string& y = p_.initial.cell(last_route_.stuck_on).id;
          if (last_route_.no_grip)
            why += "; none of its interface faces is free ('" + y + "' covers one)";
          else
            why += (landing ? "; " + std::to_string(stuck_on_count) + " of the dock lines met '"
                            : "; backing out of its place, " + std::to_string(stuck_on_count) + " of its carries met '") +
                   y + "'";
        }
        PlanResult f = no_route(why);
        if (stopped_ || timed_out_) return std::nullopt;
        return f;
      }
      // A route after which the arm has one free crawl at most (of either end, to any site
      // within reach) is refused while other tasks remain: with one, the arm can only shuttle
      // between two docked states, and every later task fails there ("every docked state
      // the arm can reach was tried (2 states)": sat128 stalled so at its task 94 of 189,
      // docs/planners.md). The task is put off and its move avoided from here, like a
      // failed search; the last task of all may leave the arm anywhere.
      if (deferrable && i + 1 < r.tasks_total) {
        BodyState after = state;
        for (const Step& st : route.steps) apply_moves(st, after);
        MotionOracle end(configuration_of(p_, after), opt_.arm, search_joint, task_seed, reach_);
        const std::size_t free = end.free_crawls(route.end, kEveryTarget, kFreeCrawlsLeft, ro_.stop);
        r.evaluations += end.stats().evaluations;
        last_route_.evaluations += end.stats().evaluations;
        if (stopped_ || timed_out_) return std::nullopt;
        if (free < kFreeCrawlsLeft) {
          last_route_.stuck_on = kNoCell;
          last_route_.failure = PathFailure::unreachable;
          return no_route("its route would leave the arm nearly boxed in at " + to_string(route.end.sites[0]) +
                          " and " + to_string(route.end.sites[1]) + " (" + std::to_string(free) +
                          " free crawl(s) of either end to any site within reach)");
        }
      }
      if (joint_.pick != CandidatePick::first_free) {
        if (auto why = refine_steps(route.steps, state, task_seed, reach_)) {
          report(false, *why);
          PlanResult f = r;
          f.status = PlanStatus::internal;
          f.message = task_text(p_, task, i) + ": " + *why;
          return f;
        }
      }
      report(true, {});
      // The body as the steps leave it: a carry may land a cell in an orientation only
      // equivalent to the task's (its type's symmetry), and parks move cells on the way.
      for (Step& st : route.steps) {
        apply_moves(st, state);
        out.steps.push_back(std::move(st));
      }
      at.docked = route.end;
      r.tasks_done = i + 1;
    }
    return std::nullopt;
  }

  void apply_moves(const Step& st, BodyState& state) const {
    for (const MovedCell& m : st.moved) {
      const CellIndex c = p_.initial.find(m.cell);
      state.at[c] = m.at;
      state.orientation[c] = m.orientation;
    }
  }

  // Each step of a route found with first_free evaluations, evaluated again with the
  // caller's pick in the body as it stands at that step (an oracle per body state, with the
  // task's seed, so each edge has the same seed and candidates as in the search). The end
  // posture does not depend on the candidate, so the route stays continuous; a refinement
  // that fails or ends elsewhere is an internal error, never a silent change.
  std::optional<std::string> refine_steps(std::vector<Step>& steps, BodyState state, std::uint64_t seed,
                                          const std::shared_ptr<const ReachTable>& reach) const {
    std::unique_ptr<MotionOracle> oracle;
    for (std::size_t k = 0; k < steps.size(); ++k) {
      Step& st = steps[k];
      if (!oracle) oracle = std::make_unique<MotionOracle>(configuration_of(p_, state), opt_.arm, joint_, seed, reach);
      StepOutcome again = oracle->reevaluate(st, st.joints.q.front(), joint_.pick);
      if (!again || again.step->joints.q.back() != st.joints.q.back())
        return "step " + std::to_string(k + 1) + " of its route did not replan with the clearance pick" +
               (again ? std::string(" (it ends in another posture)") : ": " + again.reason);
      if (!st.moved.empty()) {
        apply_moves(st, state);
        oracle.reset();
      }
      st = std::move(*again.step);
    }
    return std::nullopt;
  }

  std::optional<std::string> check_problem() const {
    if (auto d = p_.initial.validate(true)) return "initial configuration: " + d->message;
    if (auto d = p_.expected.validate(false)) return "expected configuration: " + d->message;
    if (auto d = validate(p_)) return d->message;
    if (!p_.initial.arm) return "the initial configuration has no arm sites";
    for (const auto& [side, body] : {std::pair<const char*, const Configuration*>{"initial", &p_.initial},
                                     std::pair<const char*, const Configuration*>{"expected", &p_.expected}})
      if (const auto o = resting_overlap(*body))
        return std::string(side) + " configuration: " + resting_overlap_message(*body, *o);
    return std::nullopt;
  }
};

}  // namespace

PlanResult plan(const Problem& problem, const PlanOptions& options) {
  try {
    return Planner(problem, options).run();
  } catch (const std::bad_alloc&) {
    return failed(PlanStatus::internal, "out of memory");
  } catch (const std::exception& e) {
    return failed(PlanStatus::internal, std::string("planning failed: ") + e.what());
  } catch (...) {
    return failed(PlanStatus::internal, "planning failed with an unknown error");
  }
}

}  // namespace cellsat
