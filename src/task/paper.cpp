// The paper's task planner (Zhang et al. 2019, §IV-B): classify, melt, sort, grow.
//
// Geometry (docs/paper-planner.md): the intermediate configuration is a plate in the plane
// through the junction cell C_s spanned by `up` (d) and `along` (e). Its basis chain grows
// from C_s along d, one basis cell per priority layer in order of first arrival; each l_i
// chain grows from its basis cell along e. Every cell in the plate is turned so that its
// functional faces point along the plate's normal n = d x e, where nothing ever is. C_s is a
// corner of the initial body in the frame (d, e): it has the largest d coordinate, and the
// largest e coordinate among the cells of that top layer on its line along e, so the plate
// touches the initial body only at C_s. The sorted plate hangs above the expected shape's
// root l_0, a corner of the expected shape in the same frame, so the growing shape touches
// the plate only at the root.
#include <algorithm>
#include <deque>
#include <map>
#include <memory>
#include <numeric>

#include "cellsat/task.hpp"
#include "detail.hpp"

namespace cellsat {

namespace {

struct Frame {
  Dir up = Dir::pz;
  Dir along = Dir::px;
  Dir normal() const { return cross(up, along); }
};

// The 24 frames: up in file order, then along in file order.
std::vector<Frame> all_frames() {
  std::vector<Frame> out;
  for (Dir d : kDirs)
    for (Dir e : kDirs)
      if (axis_of(d) != axis_of(e)) out.push_back({d, e});
  return out;
}

std::int64_t coord(Vec3i p, Dir d) { return sign_of(d) * p[axis_of(d)]; }
Vec3i times(Dir d, std::int64_t k) {
  const Vec3i u = unit(d);
  return {u.x * k, u.y * k, u.z * k};
}

// Corners of a body in a frame: for each line along `along` in the top layer (largest
// `up` coordinate), the cell farthest along it, when its `up` face carries an interface.
// In index order.
std::vector<CellIndex> corners(const Configuration& c, const Frame& f) {
  std::vector<CellIndex> out;
  if (c.empty()) return out;
  std::int64_t top = coord(c.cell(0).at, f.up);
  for (const Cell& x : c.cells()) top = std::max(top, coord(x.at, f.up));
  std::map<std::int64_t, CellIndex> best;  // normal coordinate -> farthest cell
  for (CellIndex i = 0; i < c.size(); ++i) {
    const Vec3i p = c.cell(i).at;
    if (coord(p, f.up) != top) continue;
    const std::int64_t line = coord(p, f.normal());
    auto it = best.find(line);
    if (it == best.end() || coord(p, f.along) > coord(c.cell(it->second).at, f.along)) best[line] = i;
  }
  for (const auto& [line, i] : best)
    if (c.has_interface(i, f.up)) out.push_back(i);
  std::sort(out.begin(), out.end());
  return out;
}

// Breadth-first layers from a root over the connection graph.
std::vector<std::vector<CellIndex>> bfs_layers(const Configuration& c, CellIndex root) {
  std::vector<std::vector<CellIndex>> layers;
  std::vector<bool> seen(c.size(), false);
  std::vector<CellIndex> frontier{root};
  seen[root] = true;
  while (!frontier.empty()) {
    layers.push_back(frontier);
    std::vector<CellIndex> next;
    for (CellIndex i : frontier)
      for (Dir d : kDirs) {
        const CellIndex j = c.connected_neighbour(i, d);
        if (j != kNoCell && !seen[j]) {
          seen[j] = true;
          next.push_back(j);
        }
      }
    frontier = std::move(next);
  }
  return layers;
}

// An orientation of a type whose functional faces all point along ±normal: the current
// one if it does, else the first in index order. Nullopt when the type has none.
std::optional<Rotation> plate_orientation(const CellType& t, const Rotation& current, Dir normal) {
  const std::uint8_t allowed = bit(normal) | bit(opposite(normal));
  if ((rotate_faces(t.functional, current) & ~allowed) == 0) return current;
  for (const Rotation& r : Rotation::all())
    if ((rotate_faces(t.functional, r) & ~allowed) == 0) return r;
  return std::nullopt;
}

using task_detail::failure;

struct Row {
  std::size_t layer = 0;
  std::vector<CellIndex> cells;  // from the basis cell outward
};

// One run of melt and sort for a frame and a junction, with the expected shape's layers.
class Builder {
 public:
  Builder(const Problem& p, const Frame& f, CellIndex junction, const std::vector<std::size_t>& layer_of_cell)
      : p_(p), f_(f), junction_at_(p.initial.cell(junction).at), layer_of_(layer_of_cell),
        state_(initial_state(p)) {}

  Vec3i pos(std::int64_t h, std::int64_t j) const { return junction_at_ + times(f_.up, h) + times(f_.along, j); }

  // Melt: cells in the given order (deepest first) onto the plate.
  void melt(const std::vector<CellIndex>& order, const std::vector<Rotation>& plate_rot) {
    std::map<std::size_t, std::size_t> row_of_layer;
    for (CellIndex c : order) {
      const std::size_t layer = layer_of_[c];
      auto it = row_of_layer.find(layer);
      if (it == row_of_layer.end()) {
        it = row_of_layer.emplace(layer, rows_.size()).first;
        rows_.push_back(Row{layer, {}});
      }
      Row& row = rows_[it->second];
      const Vec3i to = pos(lo_ + static_cast<std::int64_t>(it->second), static_cast<std::int64_t>(row.cells.size()));
      row.cells.push_back(c);
      Task t;
      t.phase = TaskPhase::melt;
      t.moves.push_back({c, state_.at[c], to, state_.orientation[c], plate_rot[c]});
      push(std::move(t));
    }
  }

  // Sort: bubble passes over the column, with one row parked beside it (the "hand").
  void sort() {
    while (!sorted()) {
      const std::size_t n = rows_.size();
      park();
      for (std::size_t i = 1; i < n; ++i) {
        if (rows_.back().layer < hand_->layer) {
          rotate_down();
        } else {
          hand_to_bottom();
          park();
        }
      }
      hand_to_bottom();
    }
  }

  // Full cycles of the column that shift it by `k` heights (k a multiple of the row
  // count; negative: down), keeping its order.
  void shift(std::int64_t k) {
    const auto n = static_cast<std::int64_t>(rows_.size());
    if (n == 0) return;
    for (; k <= -n; k += n)
      for (std::int64_t i = 0; i < n; ++i) rotate_down(true);
    for (; k >= n; k -= n)
      for (std::int64_t i = 0; i < n; ++i) rotate_up();
  }

  // Grow: rows from the top, each from its far end, to the cells' expected positions.
  void grow(const Placement& placement, const std::vector<CellIndex>& target_of_cell) {
    for (std::size_t r = rows_.size(); r-- > 0;) {
      const Row& row = rows_[r];
      for (std::size_t j = row.cells.size(); j-- > 0;) {
        const CellIndex c = row.cells[j];
        const Cell& e = p_.expected.cell(target_of_cell[c]);
        Task t;
        t.phase = TaskPhase::grow;
        t.moves.push_back({c, state_.at[c], placement.apply(e.at), state_.orientation[c],
                           placement.rotation * e.orientation});
        push(std::move(t));
      }
    }
    rows_.clear();
  }

  // The position right under the column's bottom basis cell: where the root must be.
  Vec3i root_position() const { return pos(lo_ - 1, 0); }
  std::int64_t lo() const { return lo_; }
  std::size_t row_count() const { return rows_.size(); }
  std::vector<Task>& tasks() { return tasks_; }

 private:
  bool sorted() const {
    for (std::size_t i = 0; i + 1 < rows_.size(); ++i)
      if (rows_[i].layer < rows_[i + 1].layer) return false;
    return true;
  }
  std::int64_t hi() const { return lo_ + static_cast<std::int64_t>(rows_.size()) - 1; }

  void push(Task t) {
    apply_task(state_, t);
    tasks_.push_back(std::move(t));
  }
  void move_row(const Row& row, Vec3i delta) {
    Task t;
    t.phase = TaskPhase::sort;
    for (CellIndex c : row.cells)
      t.moves.push_back({c, state_.at[c], state_.at[c] + delta, state_.orientation[c], state_.orientation[c]});
    push(std::move(t));
  }

  // Top row to the bottom. With one row in the column it stays where it is, unless
  // `lone_moves` (a shift) asks it to go down by one.
  void rotate_down(bool lone_moves = false) {
    if (rows_.size() < 2) {
      if (lone_moves && rows_.size() == 1) {
        move_row(rows_.front(), times(f_.up, -1));
        --lo_;
      }
      return;
    }
    if (hand_ && hand_h_ == hi()) {  // the hand hangs on the top row: move it to the bottom row first
      move_row(*hand_, times(f_.up, lo_ - hand_h_));
      hand_h_ = lo_;
    }
    Row top = std::move(rows_.back());
    rows_.pop_back();
    move_row(top, times(f_.up, lo_ - 1 - (hi() + 1)));
    rows_.push_front(std::move(top));
    --lo_;
  }
  // Bottom row to the top (no hand is parked when this runs).
  void rotate_up() {
    if (rows_.size() < 2) {
      if (rows_.size() == 1) {  // a lone row shifts by one
        move_row(rows_.front(), times(f_.up, 1));
        ++lo_;
      }
      return;
    }
    Row bottom = std::move(rows_.front());
    rows_.pop_front();
    ++lo_;
    move_row(bottom, times(f_.up, hi() + 1 - (lo_ - 1)));
    rows_.push_back(std::move(bottom));
  }
  // Top row beside the bottom row, on the side opposite `along`.
  void park() {
    Row top = std::move(rows_.back());
    const std::int64_t from_h = hi();
    rows_.pop_back();
    hand_h_ = lo_;
    const auto m = static_cast<std::int64_t>(top.cells.size());
    move_row(top, times(f_.up, hand_h_ - from_h) + times(f_.along, -m));
    hand_ = std::move(top);
  }
  void hand_to_bottom() {
    const auto m = static_cast<std::int64_t>(hand_->cells.size());
    move_row(*hand_, times(f_.up, lo_ - 1 - hand_h_) + times(f_.along, m));
    rows_.push_front(std::move(*hand_));
    hand_.reset();
    --lo_;
  }

  const Problem& p_;
  Frame f_;
  Vec3i junction_at_;
  const std::vector<std::size_t>& layer_of_;
  BodyState state_;
  std::deque<Row> rows_;  // bottom first; rows_[i] at height lo_ + i
  std::int64_t lo_ = 1;
  std::optional<Row> hand_;
  std::int64_t hand_h_ = 0;
  std::vector<Task> tasks_;
};

struct Classified {
  CellIndex root = kNoCell;
  Frame local;  // the frame, in the expected shape's own axes, in which the root is a corner
  std::vector<std::vector<CellIndex>> layers;
};

// Algorithm 1 over the candidate roots: the one whose breadth-first tree has the fewest
// layers (ties: lowest index).
std::optional<Classified> classify(const Configuration& expected, const std::vector<std::pair<CellIndex, Frame>>& candidates) {
  std::optional<Classified> best;
  for (const auto& [r, f] : candidates) {
    if (best && best->root == r) continue;
    auto layers = bfs_layers(expected, r);
    if (!best || layers.size() < best->layers.size() || (layers.size() == best->layers.size() && r < best->root))
      best = Classified{r, f, std::move(layers)};
  }
  return best;
}

// Which initial cell fills each expected cell (expected index -> initial index).
std::vector<CellIndex> assign(const Problem& p, const std::vector<std::size_t>& layer_of_expected,
                              const std::vector<CellIndex>& melt_order, PaperPlannerOptions::Assignment mode) {
  std::vector<CellIndex> filled_by(p.expected.size(), kNoCell);
  std::vector<bool> pinned(p.initial.size(), false);
  for (CellIndex e = 0; e < p.expected.size(); ++e) {
    const std::string& id = p.expected.cell(e).id;
    if (id.empty()) continue;
    filled_by[e] = p.initial.find(id);
    pinned[filled_by[e]] = true;
  }
  std::vector<CellIndex> order;
  if (mode == PaperPlannerOptions::Assignment::deepest) {
    order = melt_order;
  } else {
    order.resize(p.initial.size());
    std::iota(order.begin(), order.end(), CellIndex{0});
  }
  for (CellIndex c : order) {
    if (pinned[c]) continue;
    CellIndex pick = kNoCell;
    for (CellIndex e = 0; e < p.expected.size(); ++e) {
      if (filled_by[e] != kNoCell || p.expected.cell(e).type != p.initial.cell(c).type) continue;
      if (mode == PaperPlannerOptions::Assignment::in_order) {
        pick = e;
        break;
      }
      if (pick == kNoCell || layer_of_expected[e] > layer_of_expected[pick]) pick = e;
    }
    filled_by[pick] = c;  // validate(p) guarantees one exists
  }
  return filled_by;
}

std::vector<CellIndex> melt_order_from(const Configuration& initial, CellIndex junction) {
  std::vector<CellIndex> order;
  for (const auto& layer : bfs_layers(initial, junction)) order.insert(order.end(), layer.begin(), layer.end());
  std::reverse(order.begin(), order.end());  // farthest first: each is a leaf of what remains
  return order;
}

// A rotation mapping direction a to c and b to d (a ⟂ b, c ⟂ d).
Rotation rotation_mapping(Dir a, Dir b, Dir c, Dir d) {
  for (const Rotation& r : Rotation::all())
    if (r.apply(a) == c && r.apply(b) == d) return r;
  return {};
}

}  // namespace

TaskResult plan_tasks_paper(const Problem& p, const PaperPlannerOptions& options) {
  using K = TaskFailure::Kind;
  TaskResult result;
  if (auto f = task_detail::invalid_problem(p)) {
    result.failure = std::move(f);
    return result;
  }
  const std::vector<Frame> frames = all_frames();

  // Junction candidates of the initial body, frame by frame.
  std::vector<std::pair<Frame, CellIndex>> junctions;
  for (const Frame& f : frames)
    for (CellIndex c : corners(p.initial, f)) junctions.push_back({f, c});
  if (junctions.empty()) {
    result.failure = failure(K::no_junction, kNoCell,
                             "no extreme surface cell of the initial configuration has an interface on its "
                             "outer face: the intermediate configuration cannot be started");
    return result;
  }

  // Plate orientations per frame normal are checked per junction below.
  auto plate_rotations = [&](const Frame& f, std::vector<Rotation>& out) -> std::optional<TaskFailure> {
    out.assign(p.initial.size(), Rotation{});
    for (CellIndex c = 0; c < p.initial.size(); ++c) {
      auto r = plate_orientation(p.initial.type_of(c), p.initial.cell(c).orientation, f.normal());
      if (!r)
        return failure(K::unplaceable_type, c,
                       "type '" + p.initial.type_of(c).name +
                           "' has functional faces on more than one axis: it cannot lie in the planar "
                           "intermediate configuration");
      out[c] = *r;
    }
    return std::nullopt;
  };

  // Runs melt + sort for one junction and a classified root; returns the builder.
  auto run = [&](const Frame& f, CellIndex junction, const Classified& cl, std::vector<CellIndex>& filled_by,
                 const std::vector<Rotation>& plate_rot) {
    std::vector<std::size_t> layer_of_expected(p.expected.size(), 0);
    for (std::size_t l = 0; l < cl.layers.size(); ++l)
      for (CellIndex e : cl.layers[l]) layer_of_expected[e] = l;
    const std::vector<CellIndex> order = melt_order_from(p.initial, junction);
    filled_by = assign(p, layer_of_expected, order, options.assignment);
    auto layer_of_cell = std::make_shared<std::vector<std::size_t>>(p.initial.size(), 0);
    for (CellIndex e = 0; e < p.expected.size(); ++e) (*layer_of_cell)[filled_by[e]] = layer_of_expected[e];
    auto b = std::make_shared<Builder>(p, f, junction, *layer_of_cell);
    b->melt(order, plate_rot);
    b->sort();
    return std::make_pair(b, layer_of_cell);
  };

  TaskPlan plan;
  plan.planner = "paper";
  std::optional<TaskFailure> last_failure;

  if (p.placement == PlacementMode::free) {
    // Roots: corners of the expected shape in any of its own frames.
    std::vector<std::pair<CellIndex, Frame>> roots;
    for (const Frame& f : frames)
      for (CellIndex c : corners(p.expected, f)) roots.push_back({c, f});
    // By cell, keeping the first frame in which each cell is a corner.
    std::stable_sort(roots.begin(), roots.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    auto cl = classify(p.expected, roots);
    if (!cl) {
      result.failure = failure(K::no_root, kNoCell,
                               "no extreme surface cell of the expected configuration has an interface on its "
                               "outer face: it cannot be grown from the intermediate configuration");
      return result;
    }
    for (const auto& [f, junction] : junctions) {
      std::vector<Rotation> plate_rot;
      if (auto fail = plate_rotations(f, plate_rot)) {
        last_failure = fail;
        continue;
      }
      std::vector<CellIndex> filled_by;
      auto [b, keep] = run(f, junction, *cl, filled_by, plate_rot);
      Placement pl;
      pl.rotation = rotation_mapping(cl->local.up, cl->local.along, f.up, f.along);
      pl.translation = b->root_position() - pl.rotation.apply(p.expected.cell(cl->root).at);
      std::vector<CellIndex> target_of_cell(p.initial.size(), kNoCell);
      for (CellIndex e = 0; e < p.expected.size(); ++e) target_of_cell[filled_by[e]] = e;
      b->grow(pl, target_of_cell);
      plan.placement = pl;
      plan.tasks = std::move(b->tasks());
      plan.filled_by = filled_by;
      plan.layers = cl->layers;
      plan.frame = PaperFrame{junction, f.up, f.along, cl->root};
      last_failure.reset();
      break;
    }
  } else {
    // Fixed: the root must be a corner of the expected shape as placed, in the junction's
    // frame, on the junction's line along `up`; the sorted column is shifted by whole
    // cycles to stand on it.
    bool found = false;
    last_failure = failure(K::fixed_unreachable, kNoCell,
                           "fixed placement: in no frame does the expected shape offer a corner root under "
                           "the paper's intermediate configuration (the planner does not translate the "
                           "intermediate sideways)");
    for (const auto& [f, junction] : junctions) {
      if (found) break;
      std::vector<Rotation> plate_rot;
      if (auto fail = plate_rotations(f, plate_rot)) continue;
      const Vec3i j_at = p.initial.cell(junction).at;
      std::vector<std::pair<CellIndex, Frame>> roots;
      for (CellIndex r : corners(p.expected, f)) {
        const Vec3i off = p.expected.cell(r).at - j_at;
        if (coord(off, f.along) != 0 || coord(off, f.normal()) != 0) continue;
        roots.push_back({r, f});
      }
      // Try roots by fewest layers first.
      std::vector<Classified> options_cl;
      for (const auto& rf : roots) {
        std::vector<std::pair<CellIndex, Frame>> one{rf};
        options_cl.push_back(*classify(p.expected, one));
      }
      std::stable_sort(options_cl.begin(), options_cl.end(),
                       [](const Classified& a, const Classified& b) { return a.layers.size() < b.layers.size(); });
      for (const Classified& cl : options_cl) {
        std::vector<CellIndex> filled_by;
        auto [b, keep] = run(f, junction, cl, filled_by, plate_rot);
        const std::int64_t need_lo = coord(p.expected.cell(cl.root).at - j_at, f.up) + 1;
        const auto n = static_cast<std::int64_t>(b->row_count());
        const std::int64_t k = need_lo - b->lo();
        if (n == 0 || k % n != 0) continue;
        b->shift(k);
        std::vector<CellIndex> target_of_cell(p.initial.size(), kNoCell);
        for (CellIndex e = 0; e < p.expected.size(); ++e) target_of_cell[filled_by[e]] = e;
        b->grow(Placement{}, target_of_cell);
        plan.placement = Placement{};
        plan.tasks = std::move(b->tasks());
        plan.filled_by = filled_by;
        plan.layers = cl.layers;
        plan.frame = PaperFrame{junction, f.up, f.along, cl.root};
        found = true;
        last_failure.reset();
        break;
      }
    }
  }
  if (last_failure) {
    result.failure = last_failure;
    return result;
  }

  plan.stats.layers = plan.layers.size();
  plan.stats.lower_bound_carries = lower_bound_carries(p).carries;
  plan.stats = recount_task_stats(plan, p.initial.size());
  if (auto v = check_task_plan(p, plan)) {
    result.failure = failure(K::internal, v->cell, "the planner's own replay check failed: " + v->message);
    return result;
  }
  result.plan = std::move(plan);
  return result;
}

}  // namespace cellsat
