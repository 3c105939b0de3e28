# Every dependency comes from Debian 12's packages (scripts/debian-packages.txt); see
# ../shared/FINDINGS.md for the package and target names.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp 0.7 REQUIRED)
if(NOT TARGET yaml-cpp::yaml-cpp)
  add_library(yaml-cpp::yaml-cpp ALIAS yaml-cpp)  # the namespaced name exists only from 0.8
endif()
find_package(nlohmann_json 3.10 REQUIRED)
# The collision layer (src/collision/, private to cellsat): target `fcl`, no namespace.
# It finds ccd itself; never ask for ccd 2.1 (libccd 2.1 reports 2.0).
find_package(fcl 0.7 REQUIRED)
# Functional meshes (src/io/mesh_io.cpp, private to cellsat_io); its config says 5.2.4.
find_package(assimp 5.2 REQUIRED)
if(CELLSAT_BUILD_APPS)
  find_package(CLI11 2.1 REQUIRED)
endif()
if(CELLSAT_BUILD_TESTS)
  find_package(GTest 1.12 REQUIRED CONFIG)
endif()
if(CELLSAT_BUILD_BENCH)
  find_package(benchmark 1.7 REQUIRED)
endif()
