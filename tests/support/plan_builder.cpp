#include "support/plan_builder.hpp"

#include "cellsat/collision.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace plan_builder {

using namespace cellsat;

namespace {

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

double distance(const Joints& a, const Joints& b) { return (a - b).cwiseAbs().sum(); }

bool same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol) {
  return (a.translation() - b.translation()).cwiseAbs().maxCoeff() <= tol &&
         (a.linear() - b.linear()).cwiseAbs().maxCoeff() <= tol;
}

}  // namespace

Eigen::Isometry3d pose_of(const Cell& c) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = c.orientation.matrix();
  t.translation() = c.at.cast();
  return t;
}

Cell make_cell(const std::string& id, const std::string& type, Vec3i at, Rotation orientation) {
  const auto t = Catalog::default_catalog().find(type);
  if (!t) throw std::runtime_error("no cell type '" + type + "' in the default catalog");
  Cell c;
  c.id = id;
  c.type = *t;
  c.at = at;
  c.orientation = orientation;
  return c;
}

Configuration make_body(const std::vector<Cell>& cells, std::optional<std::array<Site, 2>> arm) {
  Configuration body;
  for (const Cell& c : cells)
    if (auto d = body.add(c)) throw std::runtime_error("make_body: " + d->message);
  body.arm = std::move(arm);
  return body;
}

Configuration expected_from(const Configuration& body, const Placement& placement, bool keep_ids) {
  Configuration out(body.catalog_ptr());
  const Rotation inv = placement.rotation.inverse();
  for (const Cell& c : body.cells()) {
    Cell e = c;
    if (!keep_ids) e.id.clear();
    e.at = inv.apply(c.at - placement.translation);
    e.orientation = inv * c.orientation;
    if (auto d = out.add(e)) throw std::runtime_error("expected_from: " + d->message);
  }
  return out;
}

Problem make_problem(Configuration initial, Configuration expected, PlacementMode mode) {
  Problem p;
  p.name = "hand-made";
  p.initial = std::move(initial);
  p.expected = std::move(expected);
  p.placement = mode;
  return p;
}

Eigen::Isometry3d docked_end(Vec3i cell_at, Dir face, Dir x_axis) {
  Eigen::Isometry3d e = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d z = -unit(face).cast(), x = unit(x_axis).cast();
  e.linear().col(0) = x;
  e.linear().col(1) = z.cross(x);
  e.linear().col(2) = z;
  e.translation() = cell_at.cast() + 0.5 * unit(face).cast();
  return e;
}

std::vector<Joints> planar_ik(const ArmModel& arm, const Eigen::Isometry3d& T) {
  const auto& L = arm.link_lengths;
  const Eigen::Vector3d p = T.translation(), d = T.linear().col(2), xe = T.linear().col(0);
  std::vector<double> theta1s;
  if (std::hypot(p.x(), p.y()) > 1e-9) {
    // Turn the plane so that its in-plane horizontal axis y' = Rz(θ1) y points at p (or away).
    const double t = std::atan2(-p.x(), p.y());
    theta1s = {t, wrap(t + kPi)};
  } else if (std::hypot(d.x(), d.y()) > 1e-9) {
    const double t = std::atan2(-d.x(), d.y());
    theta1s = {t, wrap(t + kPi)};
  } else {
    theta1s = {0.0, kPi / 2, -kPi / 2, kPi};
  }
  std::vector<Joints> out;
  for (double t1 : theta1s) {
    const Eigen::Vector3d xp(std::cos(t1), std::sin(t1), 0.0), yp(-std::sin(t1), std::cos(t1), 0.0);
    if (std::abs(p.dot(xp)) > 1e-9 || std::abs(d.dot(xp)) > 1e-9) continue;  // not in the plane
    // Plane coordinates: u along y', w along z_B. Link directions are (-sin φ, cos φ) at
    // cumulative pitch φ; in (a, b) = (w, -u) they are (cos φ, sin φ).
    const double u = p.dot(yp), w = p.z(), du = d.dot(yp), dw = d.z();
    const double phi4 = std::atan2(-du, dw);
    const double wu = u - L[3] * du, ww = w - L[3] * dw;  // the wrist J4
    const double da = ww - L[0], db = -wu;                // J4 - J2 in (a, b)
    const double c3 = (da * da + db * db - L[1] * L[1] - L[2] * L[2]) / (2 * L[1] * L[2]);
    if (c3 > 1 + 1e-12 || c3 < -1 - 1e-12) continue;
    for (double sign : {1.0, -1.0}) {
      const double t3 = sign * std::acos(std::clamp(c3, -1.0, 1.0));
      const double phi2 = std::atan2(db, da) - std::atan2(L[2] * std::sin(t3), L[1] + L[2] * std::cos(t3));
      Joints q;
      q << t1, wrap(phi2), t3, wrap(phi4 - phi2 - t3), 0.0;
      const Eigen::Isometry3d e0 = forward_end(arm, q);
      q[4] = std::atan2(xe.dot(e0.linear().col(1)), xe.dot(e0.linear().col(0)));
      if (!arm.within_limits(q, 0.0)) continue;
      if (!same_pose(forward_end(arm, q), T, 1e-7)) continue;
      const bool dup = std::any_of(out.begin(), out.end(), [&](const Joints& o) { return distance(o, q) < 1e-9; });
      if (!dup) out.push_back(q);
    }
  }
  return out;
}

Joints nearest_ik(const ArmModel& arm, const Eigen::Isometry3d& T, const Joints& ref) {
  const std::vector<Joints> all = planar_ik(arm, T);
  if (all.empty()) throw std::runtime_error("planar_ik: target out of reach");
  return *std::min_element(all.begin(), all.end(),
                           [&](const Joints& a, const Joints& b) { return distance(a, ref) < distance(b, ref); });
}

double max_travel(const ArmModel& arm, const Joints& a, const Joints& b,
                  const std::vector<Eigen::Isometry3d>& payload_in_end) {
  const ArmPose pa = forward(arm, a), pb = forward(arm, b);
  double worst = 0;
  for (int k = 0; k < 4; ++k) {
    const auto ca = link_corners(arm, pa, k), cb = link_corners(arm, pb, k);
    for (std::size_t c = 0; c < 8; ++c) worst = std::max(worst, (ca[c] - cb[c]).norm());
  }
  for (const Eigen::Isometry3d& rel : payload_in_end)
    for (double x : {-0.5, 0.5})
      for (double y : {-0.5, 0.5})
        for (double z : {-0.5, 0.5}) {
          const Eigen::Vector3d corner(x, y, z);
          worst = std::max(worst, ((pa.end * rel) * corner - (pb.end * rel) * corner).norm());
        }
  return worst;
}

JointTrajectory make_trajectory(const ArmModel& arm, const std::vector<Joints>& waypoints,
                                const std::vector<Eigen::Isometry3d>& payload_in_end, double travel,
                                double speed_fraction) {
  if (waypoints.size() < 2) throw std::runtime_error("make_trajectory: needs two waypoints");
  std::vector<Joints> rows{waypoints.front()};
  for (std::size_t w = 0; w + 1 < waypoints.size(); ++w) {
    const Joints& a = waypoints[w];
    const Joints& b = waypoints[w + 1];
    for (int n = 1;; n *= 2) {
      bool dense = true;
      for (int i = 0; i < n && dense; ++i) {
        const Joints qa = a + (b - a) * (double(i) / n), qb = a + (b - a) * (double(i + 1) / n);
        dense = max_travel(arm, qa, qb, payload_in_end) <= travel;
      }
      if (!dense) continue;
      for (int i = 1; i <= n; ++i) rows.push_back(a + (b - a) * (double(i) / n));
      break;
    }
  }
  JointTrajectory tr;
  tr.t.push_back(0.0);
  tr.q.push_back(rows[0]);
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const double step = (rows[r] - rows[r - 1]).cwiseAbs().maxCoeff();
    if (step == 0.0) continue;  // a repeated waypoint
    tr.t.push_back(tr.t.back() + step / (speed_fraction * arm.max_speed));
    tr.q.push_back(rows[r]);
  }
  if (tr.q.size() < 2) {  // the two ends coincide: a motionless step still needs 2 rows
    tr.t.push_back(0.1);
    tr.q.push_back(rows.back());
  }
  return tr;
}

// ---- PlanBuilder ---------------------------------------------------------------------

PlanBuilder::PlanBuilder(const Configuration& initial, ArmModel arm)
    : arm_(std::move(arm)), catalog_(initial.catalog_ptr()), cells_(initial.cells()) {
  if (!initial.arm) throw std::runtime_error("PlanBuilder: the initial body has no arm");
  docked_ = *initial.arm;
  for (std::size_t e = 0; e < 2; ++e) {
    const Cell& c = initial.cell(initial.find(docked_[e].cell));
    ends_[e] = docked_end(c.at, docked_[e].face, canonical_in_face_axis(docked_[e].face));
  }
}

Configuration PlanBuilder::body() const {
  Configuration b(catalog_);
  for (const Cell& c : cells_)
    if (auto d = b.add(c)) throw std::runtime_error("PlanBuilder: " + d->message);
  b.arm = docked_;
  return b;
}

namespace {
int end_of(const std::array<Site, 2>& docked, const Site& base) {
  for (int e = 0; e < 2; ++e)
    if (docked[static_cast<std::size_t>(e)] == base) return e;
  throw std::runtime_error("PlanBuilder: base " + to_string(base) + " is not docked");
}

Cell& cell_named(std::vector<Cell>& cells, const std::string& id) {
  for (Cell& c : cells)
    if (c.id == id) return c;
  throw std::runtime_error("PlanBuilder: no cell '" + id + "'");
}
}  // namespace

void PlanBuilder::motion(Step& st, int base_end, const Eigen::Isometry3d& end_to,
                         const std::vector<Eigen::Isometry3d>& payload_in_end) {
  const int moving = 1 - base_end;
  const Cell& base_cell = cell_named(cells_, st.base.cell);
  const Eigen::Isometry3d B = site_frame(base_cell.at, st.base.face), Binv = B.inverse();
  const Eigen::Isometry3d end_from = ends_[static_cast<std::size_t>(moving)];
  const Eigen::Vector3d n_from = unit(st.from.face).cast(), n_to = unit(st.to.face).cast();

  // The docked joint vectors: the pair of IK solutions that are closest in joint space.
  const std::vector<Joints> starts = planar_ik(arm_, Binv * end_from), goals = planar_ik(arm_, Binv * end_to);
  if (starts.empty()) throw std::runtime_error("PlanBuilder: from " + to_string(st.from) + " is out of reach");
  if (goals.empty()) throw std::runtime_error("PlanBuilder: to " + to_string(st.to) + " is out of reach");
  Joints q0 = starts[0], q1 = goals[0];
  for (const Joints& a : starts)
    for (const Joints& b : goals)
      if (distance(a, b) < distance(q0, q1)) {
        q0 = a;
        q1 = b;
      }

  // Separate and dock: straight along the site normals, sampled by IK every 0.05 (and on
  // by the lift, if any).
  auto samples = [&](double extra) { return 4 + static_cast<int>(std::ceil(extra / (arm_.approach / 4) - 1e-9)); };
  std::vector<Joints> way{q0};
  for (int i = 1, n = samples(lift_); i <= n; ++i) {
    Eigen::Isometry3d e = end_from;
    e.pretranslate(n_from * std::min(arm_.approach + lift_, arm_.approach * i / 4));
    way.push_back(nearest_ik(arm_, Binv * e, way.back()));
  }
  std::vector<Joints> dock{q1};
  for (int i = 1, n = samples(dock_lift_); i <= n; ++i) {
    Eigen::Isometry3d e = end_to;
    e.pretranslate(n_to * std::min(arm_.approach + dock_lift_, arm_.approach * i / 4));
    dock.push_back(nearest_ik(arm_, Binv * e, dock.back()));
  }
  way.insert(way.end(), dock.rbegin(), dock.rend());
  st.joints = make_trajectory(arm_, way, payload_in_end);
  lift_ = dock_lift_ = 0.0;  // a lift is for one motion
  ends_[static_cast<std::size_t>(moving)] = end_to;
  docked_[static_cast<std::size_t>(moving)] = st.to;
}

PlanBuilder& PlanBuilder::crawl(const Site& base, const Site& to) {
  const int b = end_of(docked_, base);
  before_.push_back(cells_);
  Step st;
  st.op = StepOp::crawl;
  st.base = base;
  st.from = docked_[static_cast<std::size_t>(1 - b)];
  st.to = to;
  const Cell& target = cell_named(cells_, to.cell);
  // Of the four in-face axes for x_E, the one whose IK lands nearest the start.
  const Cell& base_cell = cell_named(cells_, base.cell);
  const Eigen::Isometry3d Binv = site_frame(base_cell.at, base.face).inverse();
  const std::vector<Joints> starts = planar_ik(arm_, Binv * ends_[static_cast<std::size_t>(1 - b)]);
  if (starts.empty()) throw std::runtime_error("PlanBuilder: from " + to_string(st.from) + " is out of reach");
  Eigen::Isometry3d best_end;
  double best = 1e300;
  for (Dir x : kDirs) {
    if (axis_of(x) == axis_of(to.face)) continue;
    const Eigen::Isometry3d e = docked_end(target.at, to.face, x);
    for (const Joints& g : planar_ik(arm_, Binv * e))
      for (const Joints& s : starts)
        if (distance(g, s) < best) {
          best = distance(g, s);
          best_end = e;
        }
  }
  if (best == 1e300) throw std::runtime_error("PlanBuilder: to " + to_string(to) + " is out of reach");
  motion(st, b, best_end, {});
  steps_.push_back(std::move(st));
  return *this;
}

PlanBuilder& PlanBuilder::carry(const Site& base, const std::vector<std::string>& cells, Vec3i at,
                                Rotation orientation) {
  const int b = end_of(docked_, base);
  before_.push_back(cells_);
  Step st;
  st.op = cells.size() == 1 ? StepOp::carry : StepOp::carry_group;
  st.base = base;
  st.from = docked_[static_cast<std::size_t>(1 - b)];
  if (cells.empty() || st.from.cell != cells[0])
    throw std::runtime_error("PlanBuilder: the moving end must hold the first carried cell");
  const Cell grip = cell_named(cells_, cells[0]);
  Cell grip_new = grip;
  grip_new.at = at;
  grip_new.orientation = orientation;
  const Eigen::Isometry3d rigid = pose_of(grip_new) * pose_of(grip).inverse();
  const Eigen::Isometry3d end_from = ends_[static_cast<std::size_t>(1 - b)];
  const Eigen::Isometry3d end_to = rigid * end_from;
  // The grip face after the move, in world directions.
  const Dir grip_local = grip.orientation.inverse().apply(st.from.face);
  st.to = Site{cells[0], orientation.apply(grip_local)};

  std::vector<Eigen::Isometry3d> payload_in_end;
  std::vector<Cell> next = cells_;
  for (const std::string& id : cells) {
    Cell& c = cell_named(next, id);
    payload_in_end.push_back(end_from.inverse() * pose_of(c));
    const Eigen::Isometry3d lands = rigid * pose_of(c);
    const Eigen::Vector3d p = lands.translation().array().round().matrix();
    c.at = Vec3i{static_cast<std::int64_t>(p.x()), static_cast<std::int64_t>(p.y()), static_cast<std::int64_t>(p.z())};
    c.orientation = *Rotation::nearest(lands.linear());
    st.moved.push_back(MovedCell{id, c.at, c.orientation});
  }
  motion(st, b, end_to, payload_in_end);
  cells_ = std::move(next);
  steps_.push_back(std::move(st));
  return *this;
}

PlanBuilder& PlanBuilder::clearance(double c) {
  if (steps_.empty()) throw std::runtime_error("PlanBuilder: no step yet");
  steps_.back().clearance = c;
  return *this;
}

PlanBuilder& PlanBuilder::lift(double separate_extra, double dock_extra) {
  lift_ = separate_extra;
  dock_lift_ = dock_extra;
  return *this;
}

PlanBuilder& PlanBuilder::measured_clearance() {
  if (steps_.empty()) throw std::runtime_error("PlanBuilder: no step yet");
  Step& st = steps_.back();
  Configuration before(catalog_);
  for (const Cell& c : before_.back()) before.add(c);
  std::vector<bool> moving(before.size(), false);
  const CellIndex base_i = before.find(st.base.cell);
  const Eigen::Isometry3d B = site_frame(before.cell(base_i).at, st.base.face);
  const Eigen::Isometry3d end_first = B * forward_end(arm_, st.joints.q.front());
  ArmMotion m;
  m.arm = &arm_;
  m.base_frame = B;
  m.rows = &st.joints;
  m.base_cell = base_i;
  for (const MovedCell& mc : st.moved) {
    const CellIndex i = before.find(mc.cell);
    moving[i] = true;
    m.load.push_back(CarriedCell{mc.cell, end_first.inverse() * pose_of(before.cell(i)), before.type_of(i).mesh_geometry});
  }
  const CollisionWorld world(before, moving);
  st.clearance = motion_clearance(world, m).rows_min;
  return *this;
}

Plan PlanBuilder::plan(const Problem& problem, const Placement& placement, const std::string& planner) const {
  Plan p;
  p.planner = planner;
  p.seed = 7;
  p.placement = placement;
  p.arm = *problem.initial.arm;
  p.steps = steps_;
  p.stats = recount_stats(p, problem.initial.size());
  p.stats.lower_bound_carries = lower_bound_carries(problem).carries;
  return p;
}

}  // namespace plan_builder
