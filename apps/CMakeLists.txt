find_package(Threads REQUIRED)  # batch plans problems in parallel threads
add_executable(cellsat_plan cellsat_plan/main.cpp cellsat_plan/batch.cpp)
target_link_libraries(cellsat_plan PRIVATE cellsat::io CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
cellsat_options(cellsat_plan)
if(CELLSAT_INSTALL)
  install(TARGETS cellsat_plan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# cellsat_bench runs the planners over data/bench/ (docs/benchmarks.md). Run from
# elsewhere than the repository root, a build tree's executable finds its own suite.
add_executable(cellsat_bench cellsat_bench/main.cpp)
target_link_libraries(cellsat_bench PRIVATE cellsat::io CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(cellsat_bench PRIVATE CELLSAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cellsat_options(cellsat_bench)
if(CELLSAT_INSTALL)
  install(TARGETS cellsat_bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
