// The direct task planner (docs/planners.md): only the cells that do not already fill
// their expected position move, each (but for parks) once, straight to its target.
//
// 1. Placement: fixed as written; free: the placements lower_bound_carries votes for
//    (every rotation, every translation that makes some initial cell fill an expected
//    one), best first, and when none fills anything, translations voted by type alone.
// 2. Keep: an initial cell that fills the expected cell at its position (type, id,
//    orientation up to symmetry) stays, unless its id is pinned to another position.
// 3. Assign: pinned ids go where they are named; the other moving cells of each type are
//    matched to the free target positions of that type by a Hungarian assignment that
//    minimises the sum of squared carry lengths (long carries cost the path layer parks).
// 4. Order: repeatedly, among the moves whose cell is not an articulation point of the body,
//    whose target is empty and whose landing keeps every functional face clear and
//    connects to the rest, the one nearest to the previous move's end (then the shorter
//    carry, then the lower cell index); before distance, moves the arm can make (grippable)
//    and moves that close no other target's last way in (lanes_closed). With none: a cell
//    takes another free target of its type (assignment swap); with none either, a park: some
//    movable cell goes to a free non-target position next to the body, the park that makes
//    the most direct moves valid.
// 5. A step budget per placement; every placement tried (placements_tried), and the plan
//    with the fewest tasks kept; when none completes, the paper planner.
#include <algorithm>
#include <array>
#include <cstdlib>
#include <limits>
#include <map>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include "cellsat/task.hpp"
#include "detail.hpp"

namespace cellsat {

namespace {

using Cost = std::int64_t;

std::int64_t sq(Vec3i v) { return v.x * v.x + v.y * v.y + v.z * v.z; }

using task_detail::failure;

// Minimum-cost perfect assignment of rows to columns (square matrix), the classic
// potentials formulation (O(n^3)). Deterministic: ties go to the lowest column index.
std::vector<std::size_t> hungarian(const std::vector<std::vector<Cost>>& a) {
  const std::size_t n = a.size();
  if (n == 0) return {};
  const Cost inf = std::numeric_limits<Cost>::max() / 4;
  std::vector<Cost> u(n + 1, 0), v(n + 1, 0);
  std::vector<std::size_t> p(n + 1, 0), way(n + 1, 0);
  for (std::size_t i = 1; i <= n; ++i) {
    p[0] = i;
    std::size_t j0 = 0;
    std::vector<Cost> minv(n + 1, inf);
    std::vector<bool> used(n + 1, false);
    do {
      used[j0] = true;
      const std::size_t i0 = p[j0];
      Cost delta = inf;
      std::size_t j1 = 0;
      for (std::size_t j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const Cost cur = a[i0 - 1][j - 1] - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (std::size_t j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const std::size_t j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<std::size_t> row_to_col(n, 0);
  for (std::size_t j = 1; j <= n; ++j) row_to_col[p[j] - 1] = j - 1;
  return row_to_col;
}

// Candidate placements, best first.
std::vector<Placement> candidate_placements(const Problem& p, std::size_t limit) {
  std::vector<Placement> out;
  if (p.placement == PlacementMode::fixed) {
    out.push_back(Placement{});
    return out;
  }
  // (carries, rotation, |t|1, t): the order lower_bound_carries breaks ties in, so the
  // least key is its placement (the identity when nothing fills anything). Keys are
  // distinct (one per rotation and translation): only the first few need sorting.
  using Key = std::tuple<std::size_t, int, std::int64_t, Vec3i>;
  PlacementVotes votes(p);
  auto collect = [&](bool type_only) {
    std::vector<Key> keys;
    for (const Rotation& r : Rotation::all())
      for (const auto& [t, n] : votes(r, type_only)) keys.emplace_back(p.expected.size() - n, r.index(), l1(t), t);
    const std::size_t first = std::min(keys.size(), limit + 1);
    std::partial_sort(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(first), keys.end());
    keys.resize(first);
    return keys;
  };
  std::vector<Key> keys = collect(false);
  out.push_back(keys.empty() ? Placement{} : Placement{Rotation::from_index(std::get<1>(keys[0])), std::get<3>(keys[0])});
  if (keys.empty()) keys = collect(true);
  for (const Key& k : keys) {
    if (out.size() >= limit) break;
    const Placement c{Rotation::from_index(std::get<1>(k)), std::get<3>(k)};
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  }
  return out;
}

// One run of the direct planner under one placement.
class Direct {
 public:
  Direct(const Problem& p, const Placement& pl, const DirectPlannerOptions& options)
      : p_(p),
        pl_(pl),
        state_(initial_state(p)),
        hold_(options.hold_on_landing),
        choose_(options.choose_targets),
        avoid_(options.avoid),
        evict_(options.evict) {
    const std::size_t n = p.initial.size();
    for (CellIndex e = 0; e < p.expected.size(); ++e) {
      const Cell& ec = p.expected.cell(e);
      tpos_.push_back(pl.apply(ec.at));
      trot_.push_back(pl.rotation * ec.orientation);
    }
    // Dense maps over the box of the body and its targets, with room for parks beside them
    // (a position further out falls to the maps' hash tables).
    {
      Vec3i lo = n ? state_.at[0] : Vec3i{}, hi = lo;
      auto widen = [&](Vec3i q) {
        lo = {std::min(lo.x, q.x), std::min(lo.y, q.y), std::min(lo.z, q.z)};
        hi = {std::max(hi.x, q.x), std::max(hi.y, q.y), std::max(hi.z, q.z)};
      };
      for (const Vec3i& q : state_.at) widen(q);
      for (const Vec3i& q : tpos_) widen(q);
      const Vec3i pad{3, 3, 3};
      occ_ = PositionMap<CellIndex>(lo - pad, hi + pad, kNoCell);
      target_at_ = PositionMap<CellIndex>(lo - pad, hi + pad, kNoCell);
    }
    for (CellIndex e = 0; e < p.expected.size(); ++e) target_at_.set(tpos_[e], e);
    for (CellIndex i = 0; i < n; ++i) occ_.set(state_.at[i], i);
    // Each cell's interface faces in the world, by orientation: interface() is asked for
    // every face of every cell the look-ahead's articulation-point search visits. They are
    // the faces not functional, so the complement of the rotated functional faces.
    const Catalog& types = p.initial.catalog();
    world_faces_.resize(types.size());
    for (TypeIndex t = 0; t < types.size(); ++t)
      for (const Rotation& o : Rotation::all())
        world_faces_[t][static_cast<std::size_t>(o.index())] =
            static_cast<std::uint8_t>(~rotate_faces(types.type(t).functional, o) & 0x3Fu);
    for (CellIndex i = 0; i < n; ++i) type_index_.push_back(p.initial.cell(i).type);
    // For the bodies seen: each orientation of each type as the least index among those
    // its symmetry makes equivalent, so a cell turned only by its symmetry is the same body.
    for (TypeIndex t = 0; t < types.size(); ++t) class_of_.push_back(types.orientation_classes(t));
    for (CellIndex d = 0; d < n; ++d) body_hash_ += cell_hash(d, state_.at[d], state_.orientation[d]);
    no_cut_.assign(n, false);
    // Pinned ids.
    pinned_to_.assign(n, kNoCell);
    for (CellIndex e = 0; e < p.expected.size(); ++e)
      if (!p.expected.cell(e).id.empty()) pinned_to_[p.initial.find(p.expected.cell(e).id)] = e;
    // Keep what already fills its position.
    goal_.assign(n, kNoCell);
    std::vector<bool> taken(p.expected.size(), false);
    for (CellIndex e = 0; e < p.expected.size(); ++e) {
      const CellIndex c = p.initial.at(tpos_[e]);
      if (c == kNoCell || !fills(p, c, e, pl.rotation)) continue;
      if (pinned_to_[c] != kNoCell && pinned_to_[c] != e) continue;
      goal_[c] = e;
      taken[e] = true;
    }
    for (CellIndex c = 0; c < n; ++c)
      if (goal_[c] == kNoCell && pinned_to_[c] != kNoCell) {
        goal_[c] = pinned_to_[c];
        taken[pinned_to_[c]] = true;
      }
    // The rest, type by type.
    std::map<TypeIndex, std::pair<std::vector<CellIndex>, std::vector<CellIndex>>> pools;
    for (CellIndex c = 0; c < n; ++c)
      if (goal_[c] == kNoCell) pools[p.initial.cell(c).type].first.push_back(c);
    for (CellIndex e = 0; e < p.expected.size(); ++e)
      if (!taken[e]) pools[p.expected.cell(e).type].second.push_back(e);
    for (auto& [type, pool] : pools) {
      const auto& [cells, targets] = pool;
      std::vector<std::vector<Cost>> cost(cells.size(), std::vector<Cost>(targets.size(), 0));
      for (std::size_t i = 0; i < cells.size(); ++i)
        for (std::size_t j = 0; j < targets.size(); ++j) {
          const CellIndex c = cells[i], e = targets[j];
          // Squared carry length; a cell already at the position (only its orientation is
          // wrong) costs the least, so it turns in place.
          // An avoided move costs more than any carry, so another cell of the type takes
          // the target where one can.
          cost[i][j] = 4 * sq(tpos_[e] - state_.at[c]) +
                       (p.initial.catalog().equivalent(type, state_.orientation[c], trot_[e]) ? 0 : 1) +
                       (avoided(c, tpos_[e]) ? kAvoidCost : 0);
        }
      const auto match = hungarian(cost);  // validate(p) makes the pools the same size
      for (std::size_t i = 0; i < cells.size(); ++i) goal_[cells[i]] = targets[match[i]];
    }
    if (p.initial.arm) {
      const CellIndex a = p.initial.find(p.initial.arm->front().cell);
      if (a != kNoCell) last_ = front_of(p.initial, a, p.initial.arm->front().face);
    } else if (n > 0) {
      last_ = state_.at[0];
    }
  }

  // Runs to the end or to the budget: true when every cell is where it belongs.
  bool run(std::size_t max_steps) {
    while (tasks_.size() <= max_steps) {
      rebuild();
      if (remaining_ == 0) return true;
      if (evict_move()) continue;
      if (direct_move()) continue;
      if (swap_move()) continue;
      if (park_move()) continue;
      diagnose("no valid move or park");
      return false;
    }
    rebuild();
    diagnose("the step budget ran out");
    return false;
  }

  // Why the run stopped: what holds each remaining cell back.
  void diagnose(const std::string& why) {
    std::size_t cut = 0, occupied = 0, other = 0;
    for (CellIndex c = 0; c < goal_.size(); ++c) {
      if (done(c)) continue;
      const CellIndex o = occupant(tpos_[goal_[c]]);
      if (cut_[c]) ++cut;
      else if (o != kNoCell && o != c) ++occupied;
      else ++other;
    }
    diagnosis_ = why + " after " + std::to_string(tasks_.size()) + " tasks: " + std::to_string(remaining_) +
                 " cells not yet placed (" + std::to_string(cut) + " articulation points, " +
                 std::to_string(occupied) + " with their target held, " + std::to_string(other) +
                 " with a landing that touches no interface or faces a functional face)";
  }
  const std::string& diagnosis() const { return diagnosis_; }

  std::vector<Task>& tasks() { return tasks_; }
  std::vector<CellIndex> filled_by() const {
    std::vector<CellIndex> out(p_.expected.size(), kNoCell);
    for (CellIndex c = 0; c < goal_.size(); ++c) out[goal_[c]] = c;
    return out;
  }

 private:
  bool done(CellIndex c) const {
    const CellIndex e = goal_[c];
    return state_.at[c] == tpos_[e] && orientation_class(c, state_.orientation[c]) == orientation_class(c, trot_[e]);
  }
  // c's orientation o up to its type's symmetry (equal classes: equivalent orientations).
  int orientation_class(CellIndex c, const Rotation& o) const {
    return class_of_[type_index_[c]][static_cast<std::size_t>(o.index())];
  }
  bool is_target(Vec3i q) const { return target_at_.contains(q); }
  static constexpr Cost kAvoidCost = Cost{1} << 40;
  // Whether moving c from where it stands to q is one of the avoided moves.
  bool avoided(CellIndex c, Vec3i q) const {
    const AvoidedMove m{c, state_.at[c], q};
    return std::find(avoid_.begin(), avoid_.end(), m) != avoid_.end();
  }
  bool known(const Eviction& v) const { return v.cell < goal_.size() && v.blocked < goal_.size(); }
  // Whether q is kept empty for an eviction: its cell has left (or is to leave) q, and the
  // cell it blocked is not yet in place.
  bool reserved(Vec3i q) const {
    return std::any_of(evict_.begin(), evict_.end(),
                       [&](const Eviction& v) { return known(v) && v.from == q && !done(v.blocked); });
  }
  // Whether c is a blocked cell whose blocker has left: it goes first, before another
  // landing closes the way out again.
  bool freed(CellIndex c) const {
    return std::any_of(evict_.begin(), evict_.end(), [&](const Eviction& v) {
      return known(v) && v.blocked == c && state_.at[v.cell] != v.from;
    });
  }
  CellIndex occupant(Vec3i q) const {
    return occ_.get(q);
  }
  // Whether x is empty, or where c itself stands (it leaves when it moves).
  bool empty_for(CellIndex c, Vec3i x) const {
    const CellIndex d = occupant(x);
    return d == kNoCell || d == c;
  }
  const CellType& type_of(CellIndex c) const { return p_.initial.type_of(c); }
  bool interface(CellIndex c, const Rotation& o, Dir world) const {
    return (world_faces_[type_index_[c]][static_cast<std::size_t>(o.index())] & bit(world)) != 0;
  }

  // The articulation points of the body as state_ and occ_ hold it (connections: faces
  // touching with an interface on each side, as in a Configuration, without building one).
  std::vector<bool> cut_cells() const {
    return cellsat::cut_cells(state_.at.size(), [this](CellIndex v, Dir d) {
      const CellIndex w = occupant(step(state_.at[v], d));
      if (w == kNoCell || !interface(v, state_.orientation[v], d) || !interface(w, state_.orientation[w], opposite(d)))
        return kNoCell;
      return w;
    });
  }

  void rebuild() {
    cut_ = cut_cells();
    remaining_ = 0;
    for (CellIndex c = 0; c < goal_.size(); ++c)
      if (!done(c)) ++remaining_;
  }

  // Whether cell c may go to q in orientation o now: q is empty (or c's own position),
  // c is no articulation point, the landing clears every functional face and touches the
  // rest through two interfaces; `cut` marks the articulation points of the body. With
  // hold_on_landing, a move onto a target (not a park) leaves c a face to be let go of by.
  bool valid(CellIndex c, Vec3i q, const Rotation& o, const std::vector<bool>& cut, bool target = true) const {
    auto occupant_ex = [&](Vec3i x) {
      const CellIndex d = occupant(x);
      return d == c ? kNoCell : d;
    };
    if (occupant_ex(q) != kNoCell) return false;
    if (cut[c]) return false;
    bool touches = false, free_face = false;  // free_face: one the arm can let go of c by
    for (Dir w : kDirs) {
      const CellIndex d = occupant_ex(step(q, w));
      const bool mine = interface(c, o, w);
      if (d == kNoCell) {
        free_face = free_face || mine;
        continue;
      }
      const bool theirs = interface(d, state_.orientation[d], opposite(w));
      if (!mine || !theirs) return false;  // a functional face would face a cell
      touches = true;
    }
    if (target && hold_ && p_.initial.size() > 1 && !free_face) return false;
    return touches || p_.initial.size() == 1;
  }

  // Whether the arm can hold c by a free face now (an interface facing an empty position),
  // and it has a way into q in o (has_lane). A move without them has no carry in the path
  // layer (a solar panel in the middle of a plate has no free face but its panel), so moves
  // with them go first; as a hard rule it stalled the task search on half the random problems.
  bool grippable(CellIndex c, Vec3i q, const Rotation& o) const {
    auto empty = [&](Vec3i x) { return empty_for(c, x); };
    bool grip = false;
    for (Dir w : kDirs) grip = grip || (interface(c, state_.orientation[c], w) && empty(step(state_.at[c], w)));
    return grip && has_lane(c, q, o, empty);
  }

  // Whether c could come into q in orientation o along a dock line: the arm holds c by an
  // interface that faces an empty position w after landing, and c enters q from w. A type
  // with a functional mesh (a panel's plates, a dish) carries it beside its functional
  // faces, at right angles to the line: on the way in it sweeps the position beside w in
  // that direction (diagonal to q), which must be empty too. (The path layer's dock check,
  // MotionOracle::landing_docks_from, is the exact test; this is its lattice shadow.)
  template <class Empty>
  bool has_lane(CellIndex c, Vec3i q, const Rotation& o, const Empty& empty) const {
    const CellType& type = type_of(c);
    for (Dir w : kDirs) {
      if (!interface(c, o, w) || !empty(step(q, w))) continue;
      bool clear = true;
      if (type.mesh_geometry)
        for (Dir f : kDirs)
          if (f != w && f != opposite(w) && !interface(c, o, f) && !empty(step(step(q, w), f))) clear = false;
      if (clear) return true;
    }
    return false;
  }

  // How many cells not in place would lose their last lane into their target (has_lane)
  // if c went to q now: such a target can take its cell only after a cell beside it moves
  // away again.
  std::size_t lanes_closed(CellIndex c, Vec3i q, const std::vector<CellIndex>& filled_by) const {
    const Vec3i from = state_.at[c];
    std::size_t closed = 0;
    for (int dx = -2; dx <= 2; ++dx)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dz = -2; dz <= 2; ++dz) {
          if (std::abs(dx) + std::abs(dy) + std::abs(dz) > 2 || (dx == 0 && dy == 0 && dz == 0)) continue;
          const Vec3i t{q.x + dx, q.y + dy, q.z + dz};
          const CellIndex e = target_at_.get(t);
          if (e == kNoCell) continue;
          const CellIndex d = filled_by[e];
          if (d == kNoCell || d == c || done(d)) continue;
          auto now = [&](Vec3i x) { return empty_for(d, x); };
          auto after = [&](Vec3i x) { return x != q && (x == from || now(x)); };
          if (has_lane(d, t, trot_[goal_[d]], now) && !has_lane(d, t, trot_[goal_[d]], after)) ++closed;
        }
    return closed;
  }

  void push(CellIndex c, Vec3i q, const Rotation& o, TaskPhase phase) {
    if (visited_.empty()) visited_.insert(body_hash_);
    body_hash_ = hash_after(c, q, o);
    visited_.insert(body_hash_);
    Task t;
    t.phase = phase;
    t.moves.push_back({c, state_.at[c], q, state_.orientation[c], o});
    occ_.erase(state_.at[c]);
    occ_.set(q, c);
    apply_task(state_, t);
    tasks_.push_back(std::move(t));
    last_ = q;
  }

  // The cell the last task parked (a melt task), or kNoCell.
  CellIndex parked_last() const {
    if (tasks_.empty() || tasks_.back().phase != TaskPhase::melt) return kNoCell;
    return tasks_.back().moves.front().cell;
  }

  // Whether c going to q in o would undo the last task, a park of c: back where it stood,
  // turned only by its type's symmetry. The pair would change nothing.
  bool undoes_park(CellIndex c, Vec3i q, const Rotation& o) const {
    if (c != parked_last()) return false;
    const TaskMove& park = tasks_.back().moves.front();
    return q == park.from && p_.initial.catalog().equivalent(p_.initial.cell(c).type, o, park.from_orientation);
  }

  // (distance from the previous move's end, carry length, cell): smaller is better.
  using Score = std::tuple<std::int64_t, std::int64_t, CellIndex>;
  Score score(CellIndex c, Vec3i q) const { return {l1(state_.at[c] - last_), l1(q - state_.at[c]), c}; }

  // An eviction due: its cell still stands where it blocks a cell not yet in place. It
  // goes to its own target when it has one it can take now, else to a park.
  bool evict_move() {
    for (const Eviction& v : evict_) {
      if (!known(v)) continue;
      const CellIndex c = v.cell;
      if (state_.at[c] != v.from || done(v.blocked) || cut_[c]) continue;
      const CellIndex e = goal_[c];
      if (!done(c) && valid(c, tpos_[e], trot_[e], cut_) && !avoided(c, tpos_[e]) && !reserved(tpos_[e])) {
        push(c, tpos_[e], trot_[e], TaskPhase::grow);
        return true;
      }
      if (park_move(c, v.blocked)) return true;
    }
    return false;
  }

  // choose_targets: every unpinned moving cell may take any free target of its type not
  // yet filled, so the pair is chosen, not the cell alone (the goals of the two cells swap).
  // The key is direct_move's; cells are visited in the order of its parts that depend on
  // the cell alone (freed, then distance from the arm), so once a pair with nothing against
  // it is found (grippable, closing no way in) only a cell at the same distance can win:
  // the pick is that of trying every pair.
  bool paired_move() {
    using Key = std::tuple<bool, bool, bool, std::size_t, Score>;
    std::optional<Key> best;
    CellIndex pick = kNoCell, pick_e = kNoCell;
    const std::vector<CellIndex> by = filled_by();
    std::map<TypeIndex, std::vector<CellIndex>> open;  // free targets not yet filled, by type
    for (CellIndex d = 0; d < goal_.size(); ++d)
      if (!done(d) && pinned_to_[d] == kNoCell && occupant(tpos_[goal_[d]]) == kNoCell && !reserved(tpos_[goal_[d]]))
        open[p_.initial.cell(d).type].push_back(goal_[d]);
    std::vector<std::tuple<bool, std::int64_t, CellIndex>> cells;
    for (CellIndex c = 0; c < goal_.size(); ++c)
      if (!done(c) && !cut_[c]) cells.emplace_back(!freed(c), l1(state_.at[c] - last_), c);
    std::sort(cells.begin(), cells.end());
    for (const auto& [not_freed, dist, c] : cells) {
      if (best && !std::get<0>(*best) && !std::get<2>(*best) && std::get<3>(*best) == 0 &&
          (not_freed > std::get<1>(*best) || dist > std::get<0>(std::get<4>(*best))))
        break;
      const auto consider = [&, not_freed = not_freed, c = c](CellIndex e) {
        if (!valid(c, tpos_[e], trot_[e], cut_) || avoided(c, tpos_[e]) || reserved(tpos_[e])) return;
        const Key k = std::make_tuple(undoes_park(c, tpos_[e], trot_[e]), not_freed, !grippable(c, tpos_[e], trot_[e]),
                                      lanes_closed(c, tpos_[e], by), score(c, tpos_[e]));
        if (!best || k < *best) {
          best = k;
          pick = c;
          pick_e = e;
        }
      };
      // Its own target always (where c stands, only its orientation wrong, it is not free),
      // then the free ones of its type.
      consider(goal_[c]);
      if (pinned_to_[c] == kNoCell)
        if (auto it = open.find(p_.initial.cell(c).type); it != open.end())
          for (CellIndex e : it->second) consider(e);
    }
    if (pick == kNoCell) return false;
    take_target(pick, pick_e);
    return true;
  }

  bool direct_move() {
    if (choose_) return paired_move();
    std::optional<std::tuple<bool, bool, bool, std::size_t, Score>> best;
    CellIndex pick = kNoCell;
    const std::vector<CellIndex> by = filled_by();
    for (CellIndex c = 0; c < goal_.size(); ++c) {
      if (done(c)) continue;
      const CellIndex e = goal_[c];
      if (!valid(c, tpos_[e], trot_[e], cut_) || avoided(c, tpos_[e]) || reserved(tpos_[e])) continue;
      // A move that undoes the last task's park comes last: the park made room for another
      // move, and the nearest move (score) would most often be the parked cell going back.
      const auto s = std::make_tuple(undoes_park(c, tpos_[e], trot_[e]), !freed(c), !grippable(c, tpos_[e], trot_[e]),
                                     lanes_closed(c, tpos_[e], by), score(c, tpos_[e]));
      if (!best || s < *best) {
        best = s;
        pick = c;
      }
    }
    if (pick == kNoCell) return false;
    push(pick, tpos_[goal_[pick]], trot_[goal_[pick]], TaskPhase::grow);
    return true;
  }

  // A cell takes another unpinned free target of its type; the cell assigned to that
  // target takes over its goal.
  bool swap_move() {
    std::optional<std::tuple<bool, bool, Score>> best;
    CellIndex pick = kNoCell, pick_e = kNoCell;
    for (CellIndex c = 0; c < goal_.size(); ++c) {
      if (pinned_to_[c] != kNoCell || cut_[c]) continue;
      // Cells already in place do not relay: measured, it churns more than it unblocks.
      if (done(c)) continue;
      const bool c_done = false;
      for (CellIndex d = 0; d < goal_.size(); ++d) {
        if (d == c || done(d) || pinned_to_[d] != kNoCell) continue;
        if (p_.initial.cell(d).type != p_.initial.cell(c).type) continue;
        const CellIndex e = goal_[d];
        if (!valid(c, tpos_[e], trot_[e], cut_) || avoided(c, tpos_[e]) || reserved(tpos_[e])) continue;
        const auto s = std::make_tuple(c_done, !grippable(c, tpos_[e], trot_[e]), score(c, tpos_[e]));
        if (!best || s < *best) {
          best = s;
          pick = c;
          pick_e = e;
        }
      }
    }
    if (pick == kNoCell) return false;
    take_target(pick, pick_e);
    return true;
  }

  // c goes to target e, which becomes its goal; the cell whose goal e was takes c's.
  void take_target(CellIndex c, CellIndex e) {
    for (CellIndex d = 0; d < goal_.size(); ++d)
      if (goal_[d] == e) {
        std::swap(goal_[c], goal_[d]);
        break;
      }
    push(c, tpos_[e], trot_[e], TaskPhase::grow);
  }

  // Parks: some cell (not done first; the last moved cell never) to a free non-target
  // position next to the body, in an orientation that keeps the body valid; the one after
  // which the most direct moves are valid, then the cheaper one.
  // `only`: park that cell alone (an eviction), and not next to `clear` (the cell it blocked,
  // which must keep its way out).
  bool park_move(CellIndex only = kNoCell, CellIndex clear = kNoCell) {
    const std::size_t n = p_.initial.size();
    struct Cand {
      bool on_target;  // a free target position: a park of last resort
      std::size_t unblocked;
      std::size_t stuck;  // cells not in place that are articulation points after the park
      bool was_done;
      std::int64_t cost;
      CellIndex c;
      Vec3i q;
      Rotation o;
    };
    std::optional<Cand> best;
    auto better = [](const Cand& a, const Cand& b) {
      if (a.on_target != b.on_target) return !a.on_target;
      if (a.unblocked != b.unblocked) return a.unblocked > b.unblocked;
      if (a.stuck != b.stuck) return a.stuck < b.stuck;
      if (a.was_done != b.was_done) return !a.was_done;
      if (a.cost != b.cost) return a.cost < b.cost;
      if (a.c != b.c) return a.c < b.c;
      return a.q < b.q;
    };
    const CellIndex last_cell = tasks_.empty() ? kNoCell : tasks_.back().moves.front().cell;
    // Free positions next to the body that no target holds, sorted.
    std::vector<Vec3i> spots;
    {
      std::unordered_set<Vec3i, Vec3iHash> seen;
      for (CellIndex d = 0; d < n; ++d)
        for (Dir w : kDirs) {
          const Vec3i q = step(state_.at[d], w);
          if (occupant(q) == kNoCell && seen.insert(q).second) spots.push_back(q);
        }
      std::sort(spots.begin(), spots.end());
    }
    // Every candidate's look-ahead would cost a search for articulation points over the
    // whole body; a bound on its count comes cheaply, so candidates are weighed best bound
    // first and the weighing stops when no bound left can beat the best count. The bound
    // (could_move) starts from the cells that could move now and changes only for those
    // whose goal is beside where the candidate leaves or lands, or whose goal an eviction
    // keeps empty for the candidate.
    std::vector<bool> movable(n, false);
    std::size_t movable_count = 0;
    for (CellIndex d = 0; d < n; ++d)
      if (could_move(d)) {
        movable[d] = true;
        ++movable_count;
      }
    const std::vector<CellIndex> by = filled_by();
    auto bound = [&](CellIndex c, Vec3i q, const Rotation& o) {
      std::vector<CellIndex> near_goal;
      auto add = [&](Vec3i x) {
        const CellIndex e = target_at_.get(x);
        if (e != kNoCell && by[e] != c) near_goal.push_back(by[e]);
      };
      for (const Vec3i& x : {state_.at[c], q}) {
        add(x);
        for (Dir w : kDirs) add(step(x, w));
      }
      for (const Eviction& v : evict_)
        if (known(v) && v.blocked == c) add(v.from);
      std::sort(near_goal.begin(), near_goal.end());
      near_goal.erase(std::unique(near_goal.begin(), near_goal.end()), near_goal.end());
      std::size_t count = movable_count - (movable[c] ? 1 : 0);
      for (CellIndex d : near_goal) count -= movable[d] ? 1 : 0;
      with_moved(c, q, o, [&] {
        for (CellIndex d : near_goal) count += could_move(d) ? 1 : 0;
      });
      return count;
    };
    std::vector<std::pair<std::size_t, Cand>> cands;  // (bound, candidate)
    for (CellIndex c = 0; c < n; ++c) {
      if (cut_[c] || c == last_cell || (only != kNoCell && c != only)) continue;
      const Vec3i goal_at = tpos_[goal_[c]];
      // The nearest few spots (park there, then on to the goal), each in the first
      // orientation that is valid: the current, the goal's, then all 24. A heap, not a
      // sort: only the first few are taken.
      std::vector<std::pair<std::int64_t, Vec3i>> near;
      near.reserve(spots.size());
      for (const Vec3i& q : spots) near.push_back({l1(q - state_.at[c]) + l1(goal_at - q), q});
      const auto nearer = std::greater<std::pair<std::int64_t, Vec3i>>();
      std::make_heap(near.begin(), near.end(), nearer);
      std::size_t tried = 0;
      for (auto end = near.end(); end != near.begin() && tried < 4; --end) {
        std::pop_heap(near.begin(), end, nearer);
        const auto [cost, q] = *(end - 1);
        if (avoided(c, q) || reserved(q)) continue;
        if (clear != kNoCell && l1(q - state_.at[clear]) <= 1) continue;
        std::optional<Rotation> o;
        if (valid(c, q, state_.orientation[c], cut_, false)) {
          o = state_.orientation[c];
        } else if (valid(c, q, trot_[goal_[c]], cut_, false)) {
          o = trot_[goal_[c]];
        } else {
          for (const Rotation& r : Rotation::all())
            if (valid(c, q, r, cut_, false)) {
              o = r;
              break;
            }
        }
        if (!o) continue;
        const std::uint64_t h = hash_after(c, q, *o);
        if (visited_.count(h)) continue;  // never back to a body seen before
        ++tried;
        cands.push_back({bound(c, q, *o), Cand{is_target(q), 0, 0, done(c), cost, c, q, *o}});
      }
    }
    // Off targets first (a park on a target is of last resort), then by bound.
    std::sort(cands.begin(), cands.end(), [](const auto& a, const auto& b) {
      if (a.second.on_target != b.second.on_target) return !a.second.on_target;
      return a.first > b.first;
    });
    for (auto& [most, cand] : cands) {
      if (best && (cand.on_target != best->on_target || most < best->unblocked)) break;
      std::tie(cand.unblocked, cand.stuck) = lookahead(cand.c, cand.q, cand.o);
      if (!best || better(cand, *best)) best = cand;
    }
    if (!best) return false;
    push(best->c, best->q, best->o, TaskPhase::melt);
    return true;
  }

  // One cell's share of the body's hash: where it stands and its orientation up to its
  // type's symmetry.
  std::uint64_t cell_hash(CellIndex d, Vec3i x, const Rotation& o) const {
    std::uint64_t h = 0x9E3779B97F4A7C15ull ^ d;
    for (std::uint64_t v : {static_cast<std::uint64_t>(x.x), static_cast<std::uint64_t>(x.y),
                            static_cast<std::uint64_t>(x.z), static_cast<std::uint64_t>(orientation_class(d, o))}) {
      h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
      h *= 0xBF58476D1CE4E5B9ull;
      h ^= h >> 31;
    }
    return h;
  }
  // A hash of the body (positions and orientations of every cell, up to each type's
  // symmetry) after c goes to q in o: the sum of the cells' shares, so one move updates it
  // in O(1) (a park weighs thousands of candidates on a 1,024-cell body).
  std::uint64_t hash_after(CellIndex c, Vec3i q, const Rotation& o) const {
    return body_hash_ - cell_hash(c, state_.at[c], state_.orientation[c]) + cell_hash(c, q, o);
  }

  // Runs f with c moved to q in o, then puts c back.
  template <class F>
  void with_moved(CellIndex c, Vec3i q, const Rotation& o, const F& f) {
    const Vec3i from = state_.at[c];
    const Rotation was = state_.orientation[c];
    occ_.erase(from);
    occ_.set(q, c);
    state_.at[c] = q;
    state_.orientation[c] = o;
    f();
    state_.at[c] = from;
    state_.orientation[c] = was;
    occ_.erase(q);
    occ_.set(from, c);
  }

  // Whether direct_move could take d to its goal now, its articulation status aside: a
  // bound of what lookahead counts for d.
  bool could_move(CellIndex d) const {
    const CellIndex e = goal_[d];
    return !done(d) && valid(d, tpos_[e], trot_[e], no_cut_) && !avoided(d, tpos_[e]) && !reserved(tpos_[e]);
  }

  // After c moves to q in orientation o: how many direct moves would be valid, and how
  // many cells not in place would be articulation points.
  std::pair<std::size_t, std::size_t> lookahead(CellIndex c, Vec3i q, const Rotation& o) {
    std::size_t count = 0, stuck = 0;
    with_moved(c, q, o, [&] {
      const std::vector<bool> cut = cut_cells();
      for (CellIndex d = 0; d < goal_.size(); ++d) {
        if (done(d)) continue;
        if (cut[d]) ++stuck;
        // The moves direct_move could make: not avoided, not onto a position kept empty.
        if (d != c && valid(d, tpos_[goal_[d]], trot_[goal_[d]], cut) && !avoided(d, tpos_[goal_[d]]) &&
            !reserved(tpos_[goal_[d]]))
          ++count;
      }
    });
    return {count, stuck};
  }

  const Problem& p_;
  Placement pl_;
  BodyState state_;
  bool hold_, choose_;
  std::vector<Vec3i> tpos_;
  std::vector<Rotation> trot_;
  PositionMap<CellIndex> target_at_, occ_;  // target by position; cell by position
  std::vector<std::array<std::uint8_t, 24>> world_faces_;  // by type and orientation: interface faces, bit per Dir
  std::vector<TypeIndex> type_index_;                       // by cell
  std::vector<CellIndex> pinned_to_, goal_;
  std::vector<bool> cut_;
  std::size_t remaining_ = 0;
  Vec3i last_;
  std::vector<Task> tasks_;
  std::string diagnosis_;
  std::unordered_set<std::uint64_t> visited_;  // bodies passed through (hashes)
  std::uint64_t body_hash_ = 0;                // of the body now (hash_after)
  std::vector<bool> no_cut_;                   // no articulation point: for could_move
  std::vector<std::array<int, 24>> class_of_;   // by type and orientation index: hash_after's class
  const std::vector<AvoidedMove>& avoid_;
  const std::vector<Eviction>& evict_;
};

}  // namespace

TaskResult plan_tasks_direct(const Problem& p, const DirectPlannerOptions& options) {
  using K = TaskFailure::Kind;
  TaskResult result;
  if (auto f = task_detail::invalid_problem(p)) {
    result.failure = std::move(f);
    return result;
  }
  const std::size_t n = p.initial.size();
  const std::size_t budget = options.max_steps ? options.max_steps : 4 * n + 16;
  const std::size_t lower = lower_bound_carries(p).carries;
  std::string first_diagnosis;
  for (const Placement& pl : candidate_placements(p, std::max<std::size_t>(options.placements_tried, 1))) {
    Direct d(p, pl, options);
    // The fewest tasks of the placements tried, the first of them on a tie: once a plan
    // is kept (with more tasks than the lower bound, so at least one), a later run stops as
    // soon as it cannot need fewer.
    const std::size_t steps = result.plan ? std::min(budget, result.plan->tasks.size() - 1) : budget;
    if (!d.run(steps)) {
      if (first_diagnosis.empty()) first_diagnosis = d.diagnosis();
      continue;
    }
    TaskPlan plan;
    plan.planner = "direct";
    plan.placement = pl;
    plan.tasks = std::move(d.tasks());
    plan.filled_by = d.filled_by();
    plan.stats.lower_bound_carries = lower;
    plan.stats = recount_task_stats(plan, n);
    if (auto v = check_task_plan(p, plan)) {
      result.failure = failure(K::internal, v->cell, "the direct planner's own replay check failed: " + v->message);
      return result;
    }
    result.plan = std::move(plan);
    if (result.plan->tasks.size() <= lower) return result;  // no placement needs fewer
  }
  if (result.plan) return result;
  const std::string why = "the direct planner found no valid move order within " + std::to_string(budget) +
                          " tasks under any of the placements it tried (under the first: " +
                          first_diagnosis + ")";
  if (options.paper_fallback) {
    TaskResult paper = plan_tasks_paper(p);
    if (paper) {
      paper.plan->planner = "direct (paper fallback)";
      return paper;
    }
    result.failure = paper.failure;
    result.failure->message = why + ", and the paper planner failed too: " + result.failure->message;
    return result;
  }
  result.failure = failure(K::no_order, kNoCell, why);
  return result;
}

}  // namespace cellsat
