# The core: lattice, catalog, configuration, problem, arm, plan, verify. It computes;
# it reads no files and prints nothing.
add_library(cellsat STATIC
  lattice/lattice.cpp
  catalog/catalog.cpp
  catalog/meshes.cpp
  configuration/configuration.cpp
  problem/problem.cpp
  arm/arm.cpp
  arm/inverse.cpp
  arm/reach.cpp
  arm/jacobian.cpp
  arm/conditions.cpp
  plan/plan.cpp
  replay/replay.cpp
  render/svg.cpp
  verify/verify.cpp
  collision/world.cpp
  collision/sweep.cpp
  joint/blend.cpp
  joint/checked.cpp
  joint/density.cpp
  joint/dock.cpp
  joint/motion.cpp
  joint/step.cpp
  task/task.cpp
  task/paper.cpp
  task/direct.cpp
  path/oracle.cpp
  path/search.cpp
  planner/planner.cpp
)
add_library(cellsat::cellsat ALIAS cellsat)
target_include_directories(cellsat PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cellsat PUBLIC Eigen3::Eigen)
# FCL stays behind src/collision/ (no FCL type in a public header).
target_link_libraries(cellsat PRIVATE fcl)
target_compile_features(cellsat PUBLIC cxx_std_17)
cellsat_options(cellsat)

# The edge: reading and writing files (YAML inputs, JSON plans) with FILE:LINE:COL errors.
add_library(cellsat_io STATIC
  io/diagnostic.cpp
  io/yaml_reader.cpp
  io/catalog_io.cpp
  io/configuration_io.cpp
  io/problem_io.cpp
  io/plan_io.cpp
  io/arm_io.cpp
  io/mesh_io.cpp
  export/glb.cpp
)
add_library(cellsat::io ALIAS cellsat_io)
set_target_properties(cellsat_io PROPERTIES EXPORT_NAME io)
target_link_libraries(cellsat_io PUBLIC cellsat PRIVATE yaml-cpp nlohmann_json::nlohmann_json assimp::assimp)
cellsat_options(cellsat_io)
