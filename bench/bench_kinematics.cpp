// Microbenchmarks of the assembling cell's kinematics (arm.hpp): forward kinematics,
// inverse kinematics (calls and solutions per second), inverse_dock, the reach table
// (construction, queries) and the Jacobian. Inputs are seeded and precomputed so that
// each loop measures only the call under test. Figures: docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "cellsat/arm.hpp"

namespace {

using namespace cellsat;

constexpr std::size_t kInputs = 1 << 14;  // a power of two: the loops index with a mask
constexpr std::size_t kMask = kInputs - 1;

std::vector<Joints> random_joints(std::uint64_t seed) {
  const ArmModel arm;
  std::mt19937_64 rng(seed);
  std::vector<Joints> out(kInputs);
  for (Joints& q : out)
    for (int j = 0; j < 5; ++j) q[j] = std::uniform_real_distribution<double>(arm.lower[j], arm.upper[j])(rng);
  return out;
}

// Reachable poses: the end poses of random joint vectors within the limits.
const std::vector<Eigen::Isometry3d>& reachable_poses() {
  static const std::vector<Eigen::Isometry3d> poses = [] {
    const ArmModel arm;
    std::vector<Eigen::Isometry3d> out;
    for (const Joints& q : random_joints(2019)) out.push_back(forward_end(arm, q));
    return out;
  }();
  return poses;
}

const ReachTable& default_table() {
  static const ReachTable table{ArmModel{}};
  return table;
}

void BM_ForwardEnd(benchmark::State& state) {
  const ArmModel arm;
  const std::vector<Joints> qs = random_joints(1);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(forward_end(arm, qs[i++ & kMask]));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ForwardEnd);

// The whole ArmPose (points and link frames), as the collision layer uses it.
void BM_Forward(benchmark::State& state) {
  const ArmModel arm;
  const std::vector<Joints> qs = random_joints(1);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(forward(arm, qs[i++ & kMask]));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Forward);

// items_per_second: IK calls; solutions: IK solutions returned per second.
void BM_Inverse(benchmark::State& state) {
  const ArmModel arm;
  const std::vector<Eigen::Isometry3d>& poses = reachable_poses();
  std::size_t i = 0;
  std::int64_t solutions = 0;
  for (auto _ : state) {
    const IkSolutions s = inverse(arm, poses[i++ & kMask]);
    solutions += s.count;
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["solutions"] = benchmark::Counter(static_cast<double>(solutions), benchmark::Counter::kIsRate);
  state.counters["per_call"] =
      benchmark::Counter(static_cast<double>(solutions) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_Inverse);

// Every reachable relative site of the default table, shuffled: four IK calls each.
void BM_InverseDock(benchmark::State& state) {
  const ArmModel arm;
  std::vector<RelativeSite> sites = default_table().sites();
  std::shuffle(sites.begin(), sites.end(), std::mt19937_64(7));
  std::size_t i = 0;
  std::int64_t solutions = 0;
  for (auto _ : state) {
    const DockSolutions s = inverse_dock(arm, sites[i++ % sites.size()]);
    solutions += s.count;
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["solutions"] = benchmark::Counter(static_cast<double>(solutions), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_InverseDock);

void BM_ReachTableConstruction(benchmark::State& state) {
  const ArmModel arm;
  for (auto _ : state) {
    const ReachTable table(arm);
    benchmark::DoNotOptimize(table.sites().data());
  }
}
BENCHMARK(BM_ReachTableConstruction)->Unit(benchmark::kMillisecond);

// Random base sites anywhere in the world (all six faces), random targets within the
// table's cube around the base cell: relative_site + the table lookup.
void BM_ReachQuery(benchmark::State& state) {
  const ReachTable& table = default_table();
  struct Query {
    Vec3i base;
    Dir base_face;
    Vec3i target;
    Dir target_face;
  };
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<std::int64_t> world(-1000000, 1000000), near(-table.radius(), table.radius());
  std::uniform_int_distribution<int> face(0, 5);
  std::vector<Query> queries(kInputs);
  for (Query& q : queries) {
    q.base = {world(rng), world(rng), world(rng)};
    q.base_face = kDirs[static_cast<std::size_t>(face(rng))];
    q.target = q.base + Vec3i{near(rng), near(rng), near(rng)};
    q.target_face = kDirs[static_cast<std::size_t>(face(rng))];
  }
  std::size_t i = 0;
  std::int64_t hits = 0;
  for (auto _ : state) {
    const Query& q = queries[i++ & kMask];
    hits += table.reachable(q.base, q.base_face, q.target, q.target_face);
  }
  benchmark::DoNotOptimize(hits);
  state.SetItemsProcessed(state.iterations());
  state.counters["reachable_fraction"] =
      benchmark::Counter(static_cast<double>(hits) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_ReachQuery);

void BM_Jacobian(benchmark::State& state) {
  const ArmModel arm;
  const std::vector<Joints> qs = random_joints(1);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(jacobian(arm, qs[i++ & kMask]));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Jacobian);

}  // namespace

BENCHMARK_MAIN();
