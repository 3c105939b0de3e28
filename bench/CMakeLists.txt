# Microbenchmarks (Google Benchmark), in build/bin. Run a Release build; see
# docs/benchmarks.md for the commands and the measured figures.
# cellsat_microbench: the kinematics (arm.hpp).
add_executable(cellsat_microbench bench_kinematics.cpp)
target_link_libraries(cellsat_microbench PRIVATE cellsat::cellsat benchmark::benchmark)
cellsat_options(cellsat_microbench)
# cellsat_collision_bench: the collision layer (collision.hpp) on a 128-cell lattice.
add_executable(cellsat_collision_bench bench_collision.cpp)
target_link_libraries(cellsat_collision_bench PRIVATE cellsat::cellsat benchmark::benchmark)
cellsat_options(cellsat_collision_bench)
