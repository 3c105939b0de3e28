// The verifier (DESIGN §5). It replays a plan from the problem's initial configuration
// and checks every invariant at every step. At each step it builds the body afresh (a new
// Configuration from the current list of cells) before and after the step and recomputes
// connectivity from scratch: it trusts no incremental state, neither a planner's nor its
// own. Where a carried cell lands is computed from the joint rows (the payload moves
// rigidly with the end E) and compared with what the plan declares.
//
// Order of the checks, so that the first violation is well defined: the plan header;
// then step by step: the step's shape (plan header), invariant 1, invariant 2 on the body
// before the step, invariant 3's overlap check while building the body after it,
// invariant 2 on the body after, invariant 3, invariant 4; after the last step
// invariant 5; last the stats.
#include "cellsat/verify.hpp"

#include "cellsat/collision.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <set>
#include <unordered_map>
#include <utility>
#include <vector>

namespace cellsat {

std::string_view to_string(Invariant i) {
  switch (i) {
    case Invariant::docked_sites: return "invariant 1 (docked sites)";
    case Invariant::sites_clear: return "invariant 2 (sites clear)";
    case Invariant::body_intact: return "invariant 3 (body intact)";
    case Invariant::motion: return "invariant 4 (motion)";
    case Invariant::goal: return "invariant 5 (goal)";
    case Invariant::plan_header: return "plan header";
    case Invariant::stats: return "stats";
  }
  return "unknown invariant";
}

namespace {

// Thrown inside the verifier for the first violation; caught in verify().
struct Reject {
  Violation violation;
};

[[noreturn]] void reject(Invariant inv, std::ptrdiff_t step, std::string message) {
  throw Reject{Violation{inv, step, std::move(message)}};
}

std::string num(double v, int digits = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// Coordinates for messages: rounding noise below 1e-12 (and -0) printed as 0.
std::string vec(const Eigen::Vector3d& v) {
  auto c = [](double x) { return num(std::abs(x) < 1e-12 ? 0.0 : x, 6); };
  return "(" + c(v.x()) + ", " + c(v.y()) + ", " + c(v.z()) + ")";
}

std::string quoted(const std::string& id) { return "'" + id + "'"; }

std::string site_str(const Site& s) { return quoted(s.cell) + " " + std::string(to_string(s.face)); }

Eigen::Isometry3d cell_pose(const Cell& c) { return cellsat::cell_pose(c.at, c.orientation); }

// A site's cell in a body, or kNoCell.
CellIndex site_cell(const Configuration& body, const Site& s) { return body.find(s.cell); }

// The collision part of invariant 4 (DESIGN §4, §5): the arm's links and the carried
// cells swept through the rows, linearly interpolated in joint space, against the cells
// that stay (the body before the step without the moved ones) and against the arm itself,
// by the collision layer's conservative check, in a collision world of the verifier's own.
// Then, when the step states a clearance, the layer's clearance is recomputed and
// compared. Returns the first problem found.
std::optional<std::string> check_collisions(const ArmModel& arm, const Eigen::Isometry3d& base_frame,
                                            const JointTrajectory& rows, const Configuration& before,
                                            const std::vector<bool>& moving, CellIndex base_i, CellIndex from_i,
                                            CellIndex to_i, const std::vector<CarriedCell>& load,
                                            std::optional<double> stated_clearance) {
  const CollisionWorld world(before, moving);  // handles are before's cell indices
  ArmMotion m;
  m.arm = &arm;
  m.base_frame = base_frame;
  m.rows = &rows;
  m.load = load;
  m.base_cell = base_i;
  m.from_cell = moving[from_i] ? kNoWorldCell : from_i;
  m.to_cell = to_i;
  const SweepResult sweep = check_sweep(world, m);
  if (sweep.contact) {
    const Contact& c = *sweep.contact;
    const std::size_t n = rows.q.size();
    const std::string where = c.row + 1 < n && c.param > static_cast<double>(c.row)
                                  ? "between rows " + std::to_string(c.row) + " and " + std::to_string(c.row + 1)
                                  : "at row " + std::to_string(c.row);
    return "collision " + where + " (t = " + num(c.time) + " s): " + c.what;
  }
  if (stated_clearance) {
    const Clearance cl = motion_clearance(world, m, ClearanceMeasure::least_only);
    const double want = cl.rows_min, got = *stated_clearance;
    if (!(std::abs(got - want) <= 1e-6 + 1e-3 * std::abs(want)))
      return "the step states a clearance of " + num(got, 6) + ", but its least distance outside the separate and "
             "dock phases is " + num(want, 6) + " (" + cl.what + ", row " + std::to_string(cl.row) + ")";
  }
  return std::nullopt;
}

class Verifier {
 public:
  Verifier(const Problem& problem, const Plan& plan, const VerifyOptions& options)
      : problem_(problem), plan_(plan), opt_(options) {}

  std::size_t steps_checked = 0;
  std::ptrdiff_t current_step = -1;

  void run() {
    check_header();
    cells_ = problem_.initial.cells();
    docked_ = *problem_.initial.arm;
    for (std::size_t s = 0; s < plan_.steps.size(); ++s) {
      current_step = static_cast<std::ptrdiff_t>(s);
      check_step(plan_.steps[s]);
      ++steps_checked;
    }
    current_step = -1;
    check_goal();
    check_stats();
  }

 private:
  const Problem& problem_;
  const Plan& plan_;
  const VerifyOptions& opt_;
  std::vector<Cell> cells_;     // the body now, in the initial configuration's order
  std::array<Site, 2> docked_;  // where the two ends are docked now

  std::ptrdiff_t step_index() const { return current_step; }

  Configuration build(const std::vector<Cell>& cells, Invariant inv, const char* when) const {
    Configuration body(problem_.initial.catalog_ptr());
    for (const Cell& c : cells) {
      if (auto d = body.add(c)) {
        const Cell& other = body.cell(d->other);
        if (d->kind == ConfigDefect::Kind::duplicate_position)
          reject(inv, step_index(),
                 std::string(when) + ": cells " + quoted(other.id) + " and " + quoted(c.id) + " would both be at " +
                     to_string(c.at));
        reject(inv, step_index(), std::string(when) + ": " + d->message);
      }
    }
    return body;
  }

  // ---- the plan header ---------------------------------------------------------------

  void check_header() {
    const auto& arm = problem_.initial.arm;
    if (!arm) reject(Invariant::plan_header, -1, "the problem's initial configuration has no arm");
    const bool same = (plan_.arm[0] == (*arm)[0] && plan_.arm[1] == (*arm)[1]) ||
                      (plan_.arm[0] == (*arm)[1] && plan_.arm[1] == (*arm)[0]);
    if (!same)
      reject(Invariant::plan_header, -1,
             "the plan's arm is docked at " + site_str(plan_.arm[0]) + " and " + site_str(plan_.arm[1]) +
                 ", but the initial configuration's at " + site_str((*arm)[0]) + " and " + site_str((*arm)[1]));
    const Placement& pl = plan_.placement;
    if (!fits_int32(pl.translation))
      reject(Invariant::plan_header, -1,
             "the placement's translation " + to_string(pl.translation) + " does not fit in 32-bit integers");
    // pl.rotation is one of the 24 lattice rotations by construction (class Rotation).
    if (problem_.placement == PlacementMode::fixed && !(pl == Placement{}))
      reject(Invariant::plan_header, -1,
             "the problem's placement is fixed, so the plan's placement must be the identity with zero "
             "translation, but it is rotation " + to_string(pl.rotation) + ", translation " +
                 to_string(pl.translation));
  }

  // The step's own fields, before anything is replayed (plan header).
  void check_shape(const Step& st) const {
    const auto s = step_index();
    const std::size_t n = st.moved.size();
    switch (st.op) {
      case StepOp::crawl:
        if (n != 0)
          reject(Invariant::plan_header, s, "a crawl moves no cell, but this one lists " + std::to_string(n) + " moved");
        break;
      case StepOp::carry:
        if (n != 1)
          reject(Invariant::plan_header, s,
                 "a carry moves exactly one cell, but this one lists " + std::to_string(n) +
                     " (a rigid group is a carry_group)");
        if (st.moved[0].cell != st.from.cell)
          reject(Invariant::plan_header, s,
                 "a carry moves the cell its moving end holds (from " + site_str(st.from) + "), but it lists " +
                     quoted(st.moved[0].cell));
        break;
      case StepOp::carry_group: {
        if (n < 2)
          reject(Invariant::plan_header, s,
                 "a carry_group moves two or more cells, but this one lists " + std::to_string(n) +
                     " (one cell is a carry)");
        const bool holds = std::any_of(st.moved.begin(), st.moved.end(),
                                       [&](const MovedCell& m) { return m.cell == st.from.cell; });
        if (!holds)
          reject(Invariant::plan_header, s,
                 "a carry_group must include the cell its moving end holds (" + quoted(st.from.cell) +
                     ", from " + site_str(st.from) + ")");
        break;
      }
    }
    std::set<std::string> seen;
    for (const MovedCell& m : st.moved) {
      if (!seen.insert(m.cell).second)
        reject(Invariant::plan_header, s, "cell " + quoted(m.cell) + " is listed twice in 'moved'");
      if (problem_.initial.find(m.cell) == kNoCell)
        reject(Invariant::plan_header, s, "moved cell " + quoted(m.cell) + " is not in the body");
      if (!fits_int32(m.at))
        reject(Invariant::plan_header, s,
               "moved cell " + quoted(m.cell) + " lands at " + to_string(m.at) + ", outside 32-bit coordinates");
    }
  }

  // ---- one step ----------------------------------------------------------------------

  void check_step(const Step& st) {
    const auto s = step_index();
    check_shape(st);

    // The body before the step, rebuilt from the list of cells.
    const Configuration before = build(cells_, Invariant::body_intact, "before the step");

    // Which cells move (indices into cells_, which is in the initial order).
    std::vector<bool> moving(cells_.size(), false);
    std::vector<std::pair<CellIndex, const MovedCell*>> moves;
    for (const MovedCell& m : st.moved) {
      const CellIndex i = before.find(m.cell);
      moving[i] = true;
      moves.emplace_back(i, &m);
    }

    // Invariant 1: base is a docked site and stays; from is the other docked site.
    int base_end = -1;
    for (int e = 0; e < 2; ++e)
      if (st.base == docked_[static_cast<std::size_t>(e)]) base_end = e;
    if (base_end < 0)
      reject(Invariant::docked_sites, s,
             "base " + site_str(st.base) + " is not a docked site (the arm is docked at " + site_str(docked_[0]) +
                 " and " + site_str(docked_[1]) + ")");
    if (std::any_of(st.moved.begin(), st.moved.end(), [&](const MovedCell& m) { return m.cell == st.base.cell; }))
      reject(Invariant::docked_sites, s,
             "base " + site_str(st.base) + " is on a moved cell: the base end must stay on a cell that stays");
    const Site& other = docked_[static_cast<std::size_t>(1 - base_end)];
    if (st.from != other)
      reject(Invariant::docked_sites, s,
             "from " + site_str(st.from) + " is not the other docked site (" + site_str(other) + ")");

    // Invariant 2 before the step: the two docked sites are interfaces facing empty
    // positions.
    const CellIndex base_i = site_cell(before, st.base), from_i = site_cell(before, st.from);
    if (base_i == kNoCell || from_i == kNoCell)
      reject(Invariant::sites_clear, s, "a docked site is on a cell that is not in the body");
    check_site_clear(before, base_i, st.base, "base", "before the step");
    check_site_clear(before, from_i, st.from, "from", "before the step");
    const Vec3i base_end_at = front_of(before, base_i, st.base.face);
    for (const auto& [i, m] : moves)
      if (m->at == base_end_at)
        reject(Invariant::sites_clear, s,
               "moved cell " + quoted(m->cell) + " would be placed at " + to_string(m->at) +
                   ", where the base end (docked at " + site_str(st.base) + ") sits");

    // The body after the step: staying cells where they are, moved ones where the plan
    // declares them (invariant 4 checks below that this is where they really land).
    std::vector<Cell> next = cells_;
    for (const auto& [i, m] : moves) {
      next[i].at = m->at;
      next[i].orientation = m->orientation;
    }
    const Configuration after = build(next, Invariant::body_intact, "after the step");

    // Invariant 2 after the step: `to`.
    const CellIndex to_i = site_cell(after, st.to);
    if (to_i == kNoCell)
      reject(Invariant::sites_clear, s, "to " + site_str(st.to) + " is on a cell that is not in the body");
    if (st.op == StepOp::crawl) {
      if (moving[to_i])
        reject(Invariant::sites_clear, s, "to " + site_str(st.to) + " is on a moved cell");
    } else if (st.to.cell != st.from.cell) {
      reject(Invariant::sites_clear, s,
             "to " + site_str(st.to) + " must be on the carried cell " + quoted(st.from.cell) +
                 ": the moving end stays docked on the payload's grip face");
    }
    check_site_clear(after, to_i, st.to, "to", "after the step");
    if (front_of(after, to_i, st.to.face) == base_end_at)
      reject(Invariant::sites_clear, s,
             "to " + site_str(st.to) + " faces " + to_string(base_end_at) + ", where the base end (docked at " +
                 site_str(st.base) + ") sits");

    // Invariant 3: the staying cells hold together without the moved ones; the body after
    // the step is valid (no overlap, functional faces clear, connected).
    if (!moves.empty()) {
      CellIndex count = 0;
      const std::vector<CellIndex> label = before.components(moving, &count);
      if (count > 1) {
        for (CellIndex i = 0; i < before.size(); ++i) {
          if (moving[i] || label[i] == label[base_i]) continue;
          reject(Invariant::body_intact, s,
                 "without the moved cells the body falls apart: " + quoted(before.cell(i).id) + " at " +
                     to_string(before.cell(i).at) + " is cut off from the base cell " + quoted(st.base.cell));
        }
      }
    }
    if (auto d = after.validate(false)) reject(Invariant::body_intact, s, "after the step: " + d->message);

    check_motion(st, before, after, base_i, from_i, to_i, moves);

    cells_ = std::move(next);
    docked_[static_cast<std::size_t>(1 - base_end)] = st.to;
  }

  void check_site_clear(const Configuration& body, CellIndex i, const Site& site, const char* role,
                        const char* when) const {
    if (!body.has_interface(i, site.face))
      reject(Invariant::sites_clear, step_index(),
             std::string(role) + " " + site_str(site) + " is a functional face of " + body.type_of(i).name + " " +
                 quoted(site.cell) + " (" + when + "): an end docks only on an interface");
    const CellIndex j = body.at(front_of(body, i, site.face));
    if (j != kNoCell)
      reject(Invariant::sites_clear, step_index(),
             std::string(role) + " " + site_str(site) + " faces cell " + quoted(body.cell(j).id) + " at " +
                 to_string(body.cell(j).at) + " (" + when + "): a docked end needs that position empty");
  }

  // ---- invariant 4 -------------------------------------------------------------------

  void check_motion(const Step& st, const Configuration& before, const Configuration& after, CellIndex base_i,
                    CellIndex from_i, CellIndex to_i,
                    const std::vector<std::pair<CellIndex, const MovedCell*>>& moves) const {
    const auto s = step_index();
    const ArmModel& arm = opt_.arm;
    const JointTrajectory& tr = st.joints;
    const std::size_t n = tr.q.size();
    if (tr.t.size() != n)
      reject(Invariant::motion, s,
             "joints: t has " + std::to_string(tr.t.size()) + " times but q has " + std::to_string(n) + " rows");
    if (n < 2)
      reject(Invariant::motion, s,
             "joints: a motion needs at least 2 rows (docked at from, docked at to), found " + std::to_string(n));
    for (std::size_t r = 0; r < n; ++r) {
      if (!std::isfinite(tr.t[r])) reject(Invariant::motion, s, "row " + std::to_string(r) + ": t is not finite");
      for (int j = 0; j < 5; ++j)
        if (!std::isfinite(tr.q[r][j]))
          reject(Invariant::motion, s, "row " + std::to_string(r) + ": joint " + std::to_string(j + 1) + " is not finite");
    }

    // Joint limits, row by row.
    for (std::size_t r = 0; r < n; ++r) {
      if (arm.within_limits(tr.q[r])) continue;
      for (int j = 0; j < 5; ++j) {
        const double v = tr.q[r][j];
        if (v >= arm.lower[j] - 1e-9 && v <= arm.upper[j] + 1e-9) continue;
        reject(Invariant::motion, s,
               "row " + std::to_string(r) + ": joint " + std::to_string(j + 1) + " is " + num(v) + " rad, outside [" +
                   num(arm.lower[j]) + ", " + num(arm.upper[j]) + "]");
      }
    }

    // Docking at both ends; the payload lands where the rows put it.
    const Eigen::Isometry3d B = site_frame(before.cell(base_i).at, st.base.face);
    const Eigen::Isometry3d end_first = B * forward_end(arm, tr.q.front());
    const Eigen::Isometry3d end_last = B * forward_end(arm, tr.q.back());
    if (!docks_at(end_first, before.cell(from_i).at, st.from.face, opt_.tolerance))
      reject(Invariant::motion, s,
             "row 0: the moving end is not docked at from " + site_str(st.from) + ": " +
                 describe_end(end_first, before.cell(from_i).at, st.from.face));
    std::vector<Eigen::Isometry3d> payload_in_end;  // each moved cell's pose in the frame of E
    const Eigen::Isometry3d rigid = end_last * end_first.inverse();
    for (const auto& [i, m] : moves) {
      const Eigen::Isometry3d old_pose = cell_pose(before.cell(i));
      payload_in_end.push_back(end_first.inverse() * old_pose);
      const Eigen::Isometry3d lands = rigid * old_pose;
      const Eigen::Vector3d p = lands.translation();
      const Eigen::Vector3d rounded = p.array().round().matrix();
      const auto rot = Rotation::nearest(lands.linear(), opt_.tolerance);
      const std::string declared = to_string(m->at) + " in orientation " + to_string(m->orientation);
      if ((p - rounded).cwiseAbs().maxCoeff() > opt_.tolerance || !rot)
        reject(Invariant::motion, s,
               "carried cell " + quoted(m->cell) + " really lands at " + vec(p) +
                   (rot ? "" : " turned off the lattice") + ", not on a lattice position in a lattice orientation; the plan declares " +
                   declared);
      const Vec3i at{static_cast<std::int64_t>(rounded.x()), static_cast<std::int64_t>(rounded.y()),
                     static_cast<std::int64_t>(rounded.z())};
      if (at != m->at || *rot != m->orientation)
        reject(Invariant::motion, s,
               "carried cell " + quoted(m->cell) + " really lands at " + to_string(at) + " in orientation " +
                   to_string(*rot) + ", but the plan declares " + declared);
    }
    if (!docks_at(end_last, after.cell(to_i).at, st.to.face, opt_.tolerance))
      reject(Invariant::motion, s,
             "row " + std::to_string(n - 1) + " (the last): the moving end is not docked at to " + site_str(st.to) +
                 ": " + describe_end(end_last, after.cell(to_i).at, st.to.face));

    // Times.
    if (tr.t[0] != 0.0) reject(Invariant::motion, s, "row 0: t must be 0, found " + num(tr.t[0], 17));
    for (std::size_t r = 1; r < n; ++r)
      if (!(tr.t[r] > tr.t[r - 1]))
        reject(Invariant::motion, s,
               "row " + std::to_string(r) + ": t = " + num(tr.t[r], 17) + " does not follow row " +
                   std::to_string(r - 1) + "'s " + num(tr.t[r - 1], 17) + " strictly");

    // Speed: the average joint speed between consecutive rows.
    const double vmax = arm.max_speed * (1.0 + 1e-6);
    for (std::size_t r = 0; r + 1 < n; ++r) {
      const double dt = tr.t[r + 1] - tr.t[r];
      for (int j = 0; j < 5; ++j) {
        const double v = std::abs(tr.q[r + 1][j] - tr.q[r][j]) / dt;
        if (v > vmax)
          reject(Invariant::motion, s,
                 "rows " + std::to_string(r) + "-" + std::to_string(r + 1) + ": joint " + std::to_string(j + 1) +
                     " moves at " + num(v) + " rad/s on average, above the limit of " + num(arm.max_speed) + " rad/s");
      }
    }

    // Row density: between two consecutive rows no point of a link or of a carried cell
    // moves more than max_row_travel. Each link and each carried cube is a rigid convex
    // body between the two rows, and a point's displacement |T p - p| under a rigid map T
    // is a convex function of p, so its largest value over the body is reached at a
    // vertex of the body's convex hull: checking the 8 corners of every link box and of
    // every carried unit cube is exact, not a sample. (Computed in frame B: B is fixed.)
    const double limit = opt_.max_row_travel + opt_.density_slack;
    ArmPose prev = forward(arm, tr.q[0]);
    for (std::size_t r = 0; r + 1 < n; ++r) {
      const ArmPose cur = forward(arm, tr.q[r + 1]);
      for (int k = 0; k < 4; ++k) {
        const auto a = link_corners(arm, prev, k), b = link_corners(arm, cur, k);
        double worst = 0;
        for (std::size_t c = 0; c < 8; ++c) worst = std::max(worst, (b[c] - a[c]).norm());
        if (worst > limit)
          reject(Invariant::motion, s,
                 "rows " + std::to_string(r) + "-" + std::to_string(r + 1) + ": a point of link " +
                     std::to_string(k + 1) + " moves " + num(worst) + ", more than the " + num(opt_.max_row_travel) +
                     " allowed between rows");
      }
      for (std::size_t m = 0; m < payload_in_end.size(); ++m) {
        // The cell's pose in E's frame, times E's pose in B: the cell's pose in B.
        const Eigen::Isometry3d pa = prev.end * payload_in_end[m], pb = cur.end * payload_in_end[m];
        double worst = 0;
        for (double x : {-0.5, 0.5})
          for (double y : {-0.5, 0.5})
            for (double z : {-0.5, 0.5}) {
              const Eigen::Vector3d corner(x, y, z);
              worst = std::max(worst, (pb * corner - pa * corner).norm());
            }
        if (worst > limit)
          reject(Invariant::motion, s,
                 "rows " + std::to_string(r) + "-" + std::to_string(r + 1) + ": a corner of carried cell " +
                     quoted(moves[m].second->cell) + " moves " + num(worst) + ", more than the " +
                     num(opt_.max_row_travel) + " allowed between rows");
      }
      prev = cur;
    }

    // Collisions (the rest of invariant 4) and the stated clearance: see check_collisions.
    std::vector<bool> moving(before.size(), false);
    std::vector<CarriedCell> load;
    for (std::size_t k = 0; k < moves.size(); ++k) {
      moving[moves[k].first] = true;
      load.push_back(CarriedCell{moves[k].second->cell, payload_in_end[k], before.type_of(moves[k].first).mesh_geometry});
    }
    const CellIndex to_before = st.op == StepOp::crawl ? before.find(st.to.cell) : kNoCell;
    if (auto why = check_collisions(arm, B, tr, before, moving, base_i, from_i,
                                    to_before == kNoCell ? kNoWorldCell : to_before, load, st.clearance))
      reject(Invariant::motion, s, *why);
  }

  static std::string describe_end(const Eigen::Isometry3d& end, Vec3i cell_at, Dir face) {
    const Eigen::Vector3d centre = cell_at.cast() + 0.5 * unit(face).cast();
    return "the end is at " + vec(end.translation()) + " with z_E " + vec(end.linear().col(2)) + " and x_E " +
           vec(end.linear().col(0)) + "; docking there needs the origin at " + vec(centre) + ", z_E " +
           vec(-unit(face).cast()) + " and x_E along an in-face axis";
  }

  // ---- invariant 5 -------------------------------------------------------------------

  void check_goal() const {
    Problem now;
    now.initial = build(cells_, Invariant::body_intact, "after the last step");
    now.expected = problem_.expected;
    now.placement = problem_.placement;
    const Placement& pl = plan_.placement;
    for (CellIndex e = 0; e < problem_.expected.size(); ++e) {
      const Cell& ec = problem_.expected.cell(e);
      const Vec3i p = pl.apply(ec.at);
      const std::string what = "expected " + problem_.expected.type_of(e).name +
                               (ec.id.empty() ? "" : " " + quoted(ec.id)) + " at " + to_string(ec.at) +
                               " (placed at " + to_string(p) + ")";
      const CellIndex i = now.initial.at(p);
      if (i == kNoCell) reject(Invariant::goal, -1, what + ": that position is empty after the last step");
      if (fills(now, i, e, pl.rotation)) continue;
      const Cell& c = now.initial.cell(i);
      if (c.type != ec.type)
        reject(Invariant::goal, -1, what + ": it holds " + now.initial.type_of(i).name + " " + quoted(c.id));
      if (!ec.id.empty() && ec.id != c.id) reject(Invariant::goal, -1, what + ": it holds " + quoted(c.id));
      reject(Invariant::goal, -1,
             what + ": " + quoted(c.id) + " is in orientation " + to_string(c.orientation) +
                 ", not equivalent to the expected " + to_string(pl.rotation * ec.orientation));
    }
  }

  // ---- stats -------------------------------------------------------------------------

  static bool close(double a, double b) {
    return a == b || std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
  }

  void check_stats() const {
    const PlanStats want = recount_stats(plan_, problem_.initial.size());
    const PlanStats& got = plan_.stats;
    auto count = [&](const char* name, std::size_t g, std::size_t w) {
      if (g != w)
        reject(Invariant::stats, -1,
               std::string("stats.") + name + " is " + std::to_string(g) + ", but the plan has " + std::to_string(w));
    };
    count("cells", got.cells, want.cells);
    count("motions", got.motions, want.motions);
    count("carries", got.carries, want.carries);
    count("crawls", got.crawls, want.crawls);
    count("group_carries", got.group_carries, want.group_carries);
    count("cells_moved", got.cells_moved, want.cells_moved);
    if (!close(got.duration_s, want.duration_s))
      reject(Invariant::stats, -1,
             "stats.duration_s is " + num(got.duration_s, 17) + ", but the steps last " + num(want.duration_s, 17) + " s");
    const bool any_clearance = std::any_of(plan_.steps.begin(), plan_.steps.end(),
                                           [](const Step& st) { return st.clearance.has_value(); });
    if (any_clearance && !close(got.min_clearance, want.min_clearance))
      reject(Invariant::stats, -1,
             "stats.min_clearance is " + num(got.min_clearance, 17) + ", but the least step clearance is " +
                 num(want.min_clearance, 17));
    const std::size_t bound = lower_bound_carries(problem_).carries;
    if (got.lower_bound_carries != bound)
      reject(Invariant::stats, -1,
             "stats.lower_bound_carries is " + std::to_string(got.lower_bound_carries) + ", but the problem's is " +
                 std::to_string(bound));
  }
};

}  // namespace

VerifyReport verify(const Problem& problem, const Plan& plan, const VerifyOptions& options) {
  VerifyReport report;
  std::ptrdiff_t step = -1;
  try {
    Verifier v(problem, plan, options);
    try {
      v.run();
    } catch (...) {
      report.steps_checked = v.steps_checked;
      step = v.current_step;
      throw;
    }
    report.steps_checked = v.steps_checked;
  } catch (const Reject& r) {
    report.violation = r.violation;
  } catch (const std::exception& e) {
    report.violation = Violation{Invariant::plan_header, step, std::string("the verifier failed: ") + e.what()};
  } catch (...) {
    report.violation = Violation{Invariant::plan_header, step, "the verifier failed with an unknown error"};
  }
  return report;
}

}  // namespace cellsat
