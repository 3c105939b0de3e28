// Seeded random problems for the tests: two random connected bodies of one type multiset,
// shared by the task and planner campaigns so that they draw the same problems.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <random>
#include <vector>

#include "cellsat/path.hpp"
#include "cellsat/problem.hpp"

namespace random_problems {

// A connected random shape of n cells grown from the origin by face steps.
std::vector<cellsat::Vec3i> random_shape(std::mt19937_64& rng, std::size_t n);
// Assigns the types to the shape (specialized first, each where its functional faces face
// out of it, and no two functional faces face one position, so that no functional parts
// meet at rest); false when some specialized type finds no place.
bool dress(std::mt19937_64& rng, const std::vector<cellsat::Vec3i>& shape, std::vector<cellsat::TypeIndex> types,
           std::vector<cellsat::Cell>& out);
// A random problem of n cells: two random connected bodies of one type multiset (with
// specialized types unless basic_only), some expected cells naming their id; or nullopt.
// No arm sites (the task planners need none).
std::optional<cellsat::Problem> random_problem(std::mt19937_64& rng, std::size_t n, bool basic_only);
// The first pair of free sites of the initial body that reach each other, in a posture from
// which an end can back out of its site (MotionOracle::leavable_posture), that `accept`
// takes; sites in body order, shuffled by `rng` when one is given.
std::optional<std::array<cellsat::Site, 2>> find_docking(
    const cellsat::Problem& p, std::mt19937_64* rng,
    const std::function<bool(cellsat::MotionOracle&, const cellsat::DockedState&)>& accept);
// Docks the arm on two free sites of the initial body that reach each other, in a posture
// from which an end can back out of its site and then crawl, collision-free, to another
// site (the first such pair in a seeded random order): an arm that reached its sites by
// moving can move again. False when there is none.
bool dock_arm(std::mt19937_64& rng, cellsat::Problem& p);

}  // namespace random_problems
