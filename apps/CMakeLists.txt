find_package(Threads REQUIRED)  # batch plans problems in parallel threads
add_executable(cellsat_plan cellsat_plan/main.cpp cellsat_plan/batch.cpp cellsat_plan/export.cpp cellsat_plan/render.cpp)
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

# The browser viewer (apps/viewer, docs/viewer.md): built only on request (`--target viewer`,
# not part of `all`) and only where npm is found, so the C++ build never needs npm.
find_program(CELLSAT_NPM npm)
if(CELLSAT_NPM)
  add_custom_target(viewer
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer/build.sh ${PROJECT_BINARY_DIR}
    COMMENT "Building the browser viewer into ${PROJECT_BINARY_DIR}/viewer (npm ci)"
    USES_TERMINAL VERBATIM)
endif()
