// Microbenchmarks of the collision layer (Google Benchmark): whole-motion sweep checks on
// a 128-cell lattice (goal: 2,000 a second on one core), the clearance of a motion, and
// single queries. See docs/collision.md for the command and the measured medians.
//
// The lattice is an 8 × 16 plate (z = 0) of the default catalog's types, a fifth of them
// thrusters with their nozzle mesh up. Motions are steps on the plate: the base docked on
// a cell's top face, the moving end from one top face 1 to 3 cells away to another, rows
// as a plan has them (no point moving more than 0.045 between rows), separate and dock
// straight along the normal by IK up to 1.2 above the faces (the joint layer's 1.0 lift
// candidate beyond the 0.2 approach), the transfer linear in joint space between those
// raised poses. 32 are crawls, 32 carries of a cell held by its top face, lifted out of
// its slot in the plate and landed one level up. Only collision-free motions are kept
// (what a verifier sweeps in a valid plan); the RNG is seeded (std::mt19937_64(1)).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "cellsat/collision.hpp"

namespace {

using namespace cellsat;

const ArmModel kArm{};

constexpr std::size_t kPerKind = 32;  // collision-free crawls, and as many carries

struct Scene {
  Configuration body;
  struct Motion {
    bool carry = false;
    JointTrajectory rows;
    ArmMotion motion;
    std::vector<bool> moving;
  };
  std::vector<Motion> motions;            // kPerKind crawls, then kPerKind carries
  std::vector<CollisionWorld> worlds;     // one per motion: the body without its moved cell
  std::vector<CollisionWorld> bare;       // the same cells without their meshes (profiling)
  std::size_t drawn = 0, in_contact = 0;  // motions drawn, and dropped for a contact
};

double travel(const Joints& a, const Joints& b, const std::vector<CarriedCell>& load) {
  const ArmPose pa = forward(kArm, a), pb = forward(kArm, b);
  double worst = 0;
  for (int k = 0; k < 4; ++k) {
    const auto ca = link_corners(kArm, pa, k), cb = link_corners(kArm, pb, k);
    for (std::size_t i = 0; i < 8; ++i) worst = std::max(worst, (ca[i] - cb[i]).norm());
  }
  for (const CarriedCell& c : load)
    for (double x : {-0.5, 0.5})
      for (double y : {-0.5, 0.5})
        for (double z : {-0.5, 0.5}) {
          const Eigen::Vector3d v(x, y, z);
          worst = std::max(worst, ((pa.end * c.in_end) * v - (pb.end * c.in_end) * v).norm());
        }
  return worst;
}

// Dense rows through joint waypoints.
void append(std::vector<Joints>& rows, const Joints& to, const std::vector<CarriedCell>& load) {
  const Joints from = rows.back();
  int n = 1;
  while (travel(from, from + (to - from) / n, load) > 0.045) n *= 2;
  for (int i = 1; i <= n; ++i) rows.push_back(from + (to - from) * (double(i) / n));
}

// The IK solution of T_BE nearest to `near`, if any.
std::optional<Joints> nearest(const Eigen::Isometry3d& T, const Joints& near) {
  const IkSolutions s = inverse(kArm, T, 1e-7);
  if (s.count == 0) return std::nullopt;
  Joints best = s.q[0];
  for (const Joints& q : s)
    if ((q - near).norm() < (best - near).norm()) best = q;
  return best;
}

const Scene& scene() {
  static const Scene s = [] {
    Scene sc;
    const Catalog& cat = Catalog::default_catalog();
    const char* types[] = {"controller", "thruster", "computation", "power", "navigation"};
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 8; ++x) {
        Cell c;
        c.id = "c" + std::to_string(x) + "_" + std::to_string(y);
        c.type = *cat.find(types[(x + 3 * y) % 5]);
        c.at = {x, y, 0};
        sc.body.add(c);
      }
    std::mt19937_64 rng(1);
    std::vector<Scene::Motion> kinds[2];
    while (kinds[0].size() < kPerKind || kinds[1].size() < kPerKind) {
      const Vec3i base{static_cast<int>(rng() % 8), static_cast<int>(rng() % 16), 0};
      const Vec3i from = base + Vec3i{static_cast<int>(rng() % 7) - 3, static_cast<int>(rng() % 7) - 3, 0};
      const Vec3i to = base + Vec3i{static_cast<int>(rng() % 7) - 3, static_cast<int>(rng() % 7) - 3, 0};
      if (from == base || to == base || from == to || !sc.body.occupied(from) || !sc.body.occupied(to)) continue;
      // Dock only on interfaces: a thruster's top face is its nozzle.
      auto interface_top = [&](Vec3i p) { return sc.body.has_interface(sc.body.at(p), Dir::pz); };
      if (!interface_top(base) || !interface_top(from) || !interface_top(to)) continue;
      const bool carry = kinds[0].size() >= kPerKind || (kinds[1].size() < kPerKind && sc.drawn % 2 == 1);
      const Eigen::Isometry3d B = site_frame(base, Dir::pz), Binv = B.inverse();
      auto docked = [&](Vec3i cell, double rise) {
        Eigen::Isometry3d e = Eigen::Isometry3d::Identity();
        e.linear() = Rotation::from_axes(Dir::nz, Dir::px)->matrix();
        e.translation() = cell.cast() + Eigen::Vector3d(0, 0, 0.5 + rise);
        return Binv * e;
      };
      std::vector<CarriedCell> load;
      if (carry) {
        CarriedCell c;
        c.id = sc.body.cell(sc.body.at(from)).id;
        c.in_end = Eigen::Translation3d(0, 0, 0.5) * Eigen::Isometry3d::Identity();
        c.mesh = sc.body.type_of(sc.body.at(from)).mesh_geometry;
        load.push_back(c);
      }
      // A carry lands its cell one level up, on top of `to`.
      const Vec3i land = carry ? to + Vec3i{0, 0, 1} : to;
      auto q0 = nearest(docked(from, 0), Joints::Zero());
      if (!q0) continue;
      std::vector<Joints> rows{*q0};
      bool ok = true;
      // Straight out to 1.2 (a carried cell clears its neighbours), by IK every 0.05.
      for (int i = 1; i <= 24 && ok; ++i) {
        auto q = nearest(docked(from, 0.05 * i), rows.back());
        if (q) rows.push_back(*q); else ok = false;
      }
      auto above = nearest(docked(land, 1.2), rows.back());
      if (!ok || !above) continue;
      append(rows, *above, load);
      for (int i = 23; i >= 0 && ok; --i) {  // straight in from 1.2
        auto q = nearest(docked(land, 0.05 * i), rows.back());
        if (q) rows.push_back(*q); else ok = false;
      }
      if (!ok) continue;
      Scene::Motion m;
      m.carry = carry;
      m.rows.q = rows;
      for (std::size_t i = 0; i < rows.size(); ++i) m.rows.t.push_back(0.1 * static_cast<double>(i));
      m.motion.arm = &kArm;
      m.motion.base_frame = B;
      m.motion.load = load;
      m.motion.base_cell = sc.body.at(base);
      m.moving.assign(sc.body.size(), false);
      if (carry) m.moving[sc.body.at(from)] = true;
      ++sc.drawn;
      // Keep the collision-free ones: what a verifier sweeps in a valid plan.
      m.motion.rows = &m.rows;
      const CollisionWorld w(sc.body, m.moving);
      if (!check_sweep(w, m.motion).free()) {
        ++sc.in_contact;
        continue;
      }
      kinds[carry ? 1 : 0].push_back(std::move(m));
    }
    for (auto& kind : kinds)
      for (Scene::Motion& m : kind) sc.motions.push_back(std::move(m));
    for (Scene::Motion& m : sc.motions) {
      m.motion.rows = &m.rows;
      sc.worlds.emplace_back(sc.body, m.moving);
      CollisionWorld bare;
      for (CellIndex c = 0; c < sc.body.size(); ++c)
        if (!m.moving[c]) bare.add_cell(sc.body.cell(c).id, sc.body.cell(c).at, sc.body.cell(c).orientation);
      sc.bare.push_back(std::move(bare));
    }
    return sc;
  }();
  return s;
}


// Whole-motion conservative sweep checks (check_sweep), round-robin over the 32 crawls
// (kind 0) or the 32 carries (kind 1). `meshes:0` sweeps the same motions in a world of
// the same cells without their functional meshes: where the time goes, not a figure of
// the model.
void sweep(benchmark::State& state, bool carry) {
  const Scene& s = scene();
  const bool meshes = state.range(0) != 0;
  const std::size_t first = carry ? kPerKind : 0;
  std::size_t i = 0, rows = 0, contacts = 0, checks = 0;
  for (auto _ : state) {
    const std::size_t k = first + i++ % kPerKind;
    const SweepResult r = check_sweep(meshes ? s.worlds[k] : s.bare[k], s.motions[k].motion);
    benchmark::DoNotOptimize(r.contact);
    rows += s.motions[k].rows.q.size();
    contacts += r.contact ? 1 : 0;
    checks += r.checks;
  }
  const double n = static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
  state.counters["rows_per_motion"] = double(rows) / n;
  state.counters["checks_per_motion"] = double(checks) / n;
  state.counters["checks"] = benchmark::Counter(double(checks), benchmark::Counter::kIsRate);
  state.counters["in_contact"] = double(contacts) / n;
}
void BM_SweepCrawl128(benchmark::State& state) { sweep(state, false); }
void BM_SweepCarry128(benchmark::State& state) { sweep(state, true); }
BENCHMARK(BM_SweepCrawl128)->ArgName("meshes")->Arg(1)->Arg(0);
BENCHMARK(BM_SweepCarry128)->ArgName("meshes")->Arg(1)->Arg(0);

// Where a sweep's checks go: the same motions cut into their separate rows (phase 0),
// transfer rows (1) and dock rows (2), each swept alone as a motion of its own.
void BM_SweepPhase128(benchmark::State& state) {
  const Scene& s = scene();
  const bool carry = state.range(0) != 0;
  const int phase = static_cast<int>(state.range(1));
  struct Cut {
    JointTrajectory rows;
    ArmMotion motion;
  };
  std::vector<Cut> cuts(kPerKind);
  for (std::size_t c = 0; c < kPerKind; ++c) {
    const Scene::Motion& m = s.motions[(carry ? kPerKind : 0) + c];
    const std::size_t n = m.rows.q.size(), sep = 24, dock = n - 25;  // 24 rows out, 24 rows in
    const std::size_t lo = phase == 0 ? 0 : phase == 1 ? sep : dock, hi = phase == 0 ? sep : phase == 1 ? dock : n - 1;
    for (std::size_t r = lo; r <= hi; ++r) {
      cuts[c].rows.q.push_back(m.rows.q[r]);
      cuts[c].rows.t.push_back(m.rows.t[r]);
    }
    cuts[c].motion = m.motion;
    cuts[c].motion.phases = phase == 0 ? MotionPhases{hi - lo, hi - lo} : phase == 1 ? MotionPhases{0, hi - lo} : MotionPhases{0, 0};
  }
  for (Cut& c : cuts) c.motion.rows = &c.rows;
  std::size_t i = 0, checks = 0, rows = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % kPerKind;
    const SweepResult r = check_sweep(s.worlds[(carry ? kPerKind : 0) + k], cuts[k].motion);
    benchmark::DoNotOptimize(r.contact);
    checks += r.checks;
    rows += cuts[k].rows.q.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
  state.counters["rows_per_motion"] = double(rows) / n;
  state.counters["checks_per_motion"] = double(checks) / n;
}
BENCHMARK(BM_SweepPhase128)->ArgNames({"carry", "phase"})->ArgsProduct({{0, 1}, {0, 1, 2}});

// The clearance of a whole motion, over the crawls (carry:0) or the carries (carry:1):
// least:0 measures every body at every transfer row (ClearanceMeasure::every_row), least:1
// only the rows that can hold the least (least_only, what planning and verifying use).
void BM_ClearanceMotion128(benchmark::State& state) {
  const Scene& s = scene();
  const std::size_t first = state.range(0) != 0 ? kPerKind : 0;
  const ClearanceMeasure measure = state.range(1) != 0 ? ClearanceMeasure::least_only : ClearanceMeasure::every_row;
  std::size_t i = 0, queries = 0;
  for (auto _ : state) {
    const std::size_t k = first + i++ % kPerKind;
    const Clearance c = motion_clearance(s.worlds[k], s.motions[k].motion, measure);
    benchmark::DoNotOptimize(c.rows_min);
    queries += c.queries;
  }
  const double n = static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
  state.counters["queries_per_motion"] = double(queries) / n;
  state.counters["queries"] = benchmark::Counter(double(queries), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClearanceMotion128)->ArgNames({"carry", "least"})->ArgsProduct({{0, 1}, {0, 1}});

// One distance query (distance_to_box, GST_INDEP) of a link-sized box (0.4 × 0.4 × 1.5)
// at 256 seeded random poses 0.3 to 2.3 above the plate's top faces, against the
// 128-cell broadphase with its meshes (`meshes:0`: the same cells without them).
void BM_DistanceQuery128(benchmark::State& state) {
  const Scene& s = scene();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Eigen::Isometry3d> poses(256);
  for (auto& p : poses) {
    p = Eigen::Isometry3d(Eigen::AngleAxisd(6.28 * u(rng), Eigen::Vector3d(u(rng), u(rng), 1).normalized()));
    p.translation() = Eigen::Vector3d(8 * u(rng), 16 * u(rng), 0.8 + 2 * u(rng));
  }
  const CollisionWorld& world = state.range(0) != 0 ? s.worlds[0] : s.bare[0];
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(world.distance_to_box(poses[i++ % poses.size()], {0.2, 0.2, 0.75}));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DistanceQuery128)->ArgName("meshes")->Arg(1)->Arg(0);

// One un-inflated pose check (check_pose: links, carried cell, self pairs) at the middle
// row of each of the 64 motions.
void BM_PoseCheck128(benchmark::State& state) {
  const Scene& s = scene();
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % s.motions.size();
    const auto& q = s.motions[k].rows.q;
    benchmark::DoNotOptimize(check_pose(s.worlds[k], s.motions[k].motion, q[q.size() / 2]));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoseCheck128);

// How the scene was drawn, once, as the first benchmark's counters.
void BM_Scene128(benchmark::State& state) {
  const Scene& s = scene();
  for (auto _ : state) benchmark::DoNotOptimize(s.motions.size());
  state.counters["cells"] = double(s.body.size());
  state.counters["motions_drawn"] = double(s.drawn);
  state.counters["dropped_in_contact"] = double(s.in_contact);
}
BENCHMARK(BM_Scene128)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
