# Microbenchmarks of the kinematics (Google Benchmark): cellsat_microbench in build/bin.
# Run a Release build; see docs/benchmarks.md for the command and the measured figures.
add_executable(cellsat_microbench bench_kinematics.cpp)
target_link_libraries(cellsat_microbench PRIVATE cellsat::cellsat benchmark::benchmark)
cellsat_options(cellsat_microbench)
