// Problems (DESIGN §3, §5): pairing rules and lower_bound_carries, whose free-placement
// search is compared with a brute force over every rotation and a translation window.
#include <gtest/gtest.h>

#include <random>
#include <tuple>

#include "cellsat/problem.hpp"
#include "support/args.hpp"

using namespace cellsat;

namespace {
TypeIndex type(const char* name) { return *Catalog::default_catalog().find(name); }

Cell cell(std::string id, const char* t, Vec3i at, Rotation r = {}) { return {std::move(id), type(t), at, r}; }

// The lower bound by brute force: every rotation, every translation in a window that
// contains all placements putting any expected cell on any initial cell.
// Ties go as lower_bound_carries documents: lowest rotation index, then smallest
// |translation|1, then the lexicographically smallest translation.
LowerBound brute_force_lower_bound(const Problem& p) {
  LowerBound best{unfilled_positions(p, Placement{}), Placement{}};
  auto key = [](std::size_t carries, const Placement& pl) {
    return std::make_tuple(carries, pl.rotation.index(), l1(pl.translation), pl.translation);
  };
  for (const Rotation& r : Rotation::all())
    for (const Cell& e : p.expected.cells())
      for (const Cell& i : p.initial.cells()) {
        const Placement pl{r, i.at - r.apply(e.at)};
        const std::size_t carries = unfilled_positions(p, pl);
        if (key(carries, pl) < key(best.carries, best.placement)) best = {carries, pl};
      }
  return best;
}
}  // namespace

TEST(Problem, IdenticalShapesNeedNoCarries) {
  Problem p;
  for (int i = 0; i < 4; ++i) {
    p.initial.add(cell("c" + std::to_string(i), "controller", {i, 0, 0}));
    p.expected.add(cell("", "controller", {i, 0, 0}));
  }
  EXPECT_FALSE(validate(p));
  const LowerBound lb = lower_bound_carries(p);
  EXPECT_EQ(lb.carries, 0u);
  EXPECT_EQ(lb.placement, Placement{});
}

// A shifted, rotated copy costs nothing under free placement and everything under fixed.
TEST(Problem, FreePlacementFindsRotationAndTranslation) {
  Problem p;
  const Rotation r = *Rotation::from_axes(Dir::py, Dir::nz);
  const Vec3i t{10, -3, 7};
  const Vec3i shape[] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {2, 1, 1}};
  for (int i = 0; i < 5; ++i) {
    const char* ty = i == 4 ? "thruster" : "navigation";
    const Rotation o = i == 4 ? Rotation::from_z(Dir::px) : Rotation();
    p.expected.add(cell("", ty, shape[i], o));
    p.initial.add(cell("c" + std::to_string(i), ty, r.apply(shape[i]) + t, r * o));
  }
  ASSERT_FALSE(validate(p));
  LowerBound lb = lower_bound_carries(p);
  EXPECT_EQ(lb.carries, 0u);
  EXPECT_EQ(unfilled_positions(p, lb.placement), 0u);
  p.placement = PlacementMode::fixed;
  lb = lower_bound_carries(p);
  EXPECT_EQ(lb.placement, Placement{});
  EXPECT_EQ(lb.carries, 5u);
}

// Orientation counts up to the type's symmetry: a thruster spun about its nozzle fills,
// one pointing elsewhere does not; ids, where given, must match.
TEST(Problem, FillingRespectsSymmetryAndIds) {
  Problem p;
  p.initial.add(cell("a", "controller", {0, 0, 0}));
  p.initial.add(cell("t", "thruster", {1, 0, 0}, *Rotation::from_axes(Dir::pz, Dir::py)));
  p.expected.add(cell("", "controller", {0, 0, 0}));
  p.expected.add(cell("", "thruster", {1, 0, 0}));
  p.placement = PlacementMode::fixed;
  EXPECT_EQ(lower_bound_carries(p).carries, 0u);

  Problem q = p;
  q.expected = Configuration();
  q.expected.add(cell("", "controller", {0, 0, 0}));
  q.expected.add(cell("", "thruster", {1, 0, 0}, Rotation::from_z(Dir::px)));
  EXPECT_EQ(lower_bound_carries(q).carries, 1u);

  Problem r = p;
  r.initial.add(cell("b", "controller", {0, 1, 0}));
  r.expected.add(cell("b", "controller", {0, 0, 1}));
  EXPECT_FALSE(validate(r));
  EXPECT_EQ(lower_bound_carries(r).carries, 1u);
}

TEST(Problem, PairingDefects) {
  Problem p;
  p.initial.add(cell("a", "controller", {0, 0, 0}));
  p.expected.add(cell("", "power", {0, 0, 0}));
  auto d = validate(p);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->kind, ProblemDefect::Kind::type_counts_differ);
  EXPECT_NE(d->message.find("controller +1"), std::string::npos) << d->message;
  EXPECT_NE(d->message.find("power -1"), std::string::npos) << d->message;

  Problem q;
  q.initial.add(cell("a", "controller", {0, 0, 0}));
  q.expected.add(cell("zz", "controller", {0, 0, 0}));
  EXPECT_EQ(validate(q)->kind, ProblemDefect::Kind::expected_id_missing);

  Problem r;
  r.initial.add(cell("a", "controller", {0, 0, 0}));
  r.initial.add(cell("b", "power", {1, 0, 0}));
  r.expected.add(cell("a", "power", {0, 0, 0}));
  r.expected.add(cell("", "controller", {1, 0, 0}));
  EXPECT_EQ(validate(r)->kind, ProblemDefect::Kind::expected_id_type);
}

// The voting search equals brute force on seeded random problems of mixed types.
TEST(Problem, LowerBoundMatchesBruteForce) {
  const int cases = test_args::cases(60);
  std::mt19937_64 rng(test_args::seed(11));
  const char* types[] = {"controller", "power", "thruster", "solar_panel"};
  for (int k = 0; k < cases; ++k) {
    Problem p;
    const int n = 2 + static_cast<int>(rng() % 14);
    auto grow = [&](Configuration& c, bool ids, const std::vector<int>& ty) {
      std::vector<Vec3i> at{{0, 0, 0}};
      while (static_cast<int>(at.size()) < n) {
        const Vec3i q = step(at[rng() % at.size()], kDirs[rng() % 6]);
        if (std::find(at.begin(), at.end(), q) == at.end()) at.push_back(q);
      }
      for (int i = 0; i < n; ++i)
        c.add(cell(ids ? "c" + std::to_string(i) : "", types[ty[static_cast<std::size_t>(i)]], at[static_cast<std::size_t>(i)],
                   Rotation::from_index(static_cast<int>(rng() % 24))));
    };
    std::vector<int> ty(static_cast<std::size_t>(n));
    for (int& t : ty) t = static_cast<int>(rng() % 4);
    grow(p.initial, true, ty);
    std::shuffle(ty.begin(), ty.end(), rng);
    grow(p.expected, false, ty);
    // In every other case some expected cells name the initial cell they want (an id of
    // their type): the votes take that cell alone for them.
    if (k % 2) {
      Configuration pinned;
      std::vector<bool> used(static_cast<std::size_t>(n), false);
      for (const Cell& e : p.expected.cells()) {
        Cell c = e;
        if (rng() % 3 == 0)
          for (CellIndex i = 0; i < p.initial.size(); ++i)
            if (!used[i] && p.initial.cell(i).type == e.type) {
              used[i] = true;
              c.id = p.initial.cell(i).id;
              break;
            }
        pinned.add(c);
      }
      p.expected = pinned;
    }
    ASSERT_FALSE(validate(p));
    const LowerBound lb = lower_bound_carries(p);
    const LowerBound brute = brute_force_lower_bound(p);
    EXPECT_EQ(lb.carries, brute.carries) << "case " << k;
    EXPECT_EQ(lb.placement, brute.placement) << "case " << k;
    EXPECT_EQ(unfilled_positions(p, lb.placement), lb.carries) << "case " << k;
  }
}
