# One GoogleTest executable per tests/test_*.cpp; each case is its own ctest entry.
include(GoogleTest)

# Shared test helpers (hand-made plans, temporary files).
file(GLOB CELLSAT_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(cellsat_test_support STATIC ${CELLSAT_TEST_SUPPORT})
target_include_directories(cellsat_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cellsat_test_support PUBLIC cellsat::io GTest::gtest)
target_compile_definitions(cellsat_test_support PUBLIC
  CELLSAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CELLSAT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  CELLSAT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
if(CELLSAT_SANITIZE)
  # End-to-end plans of the larger examples take minutes in Release and would take an
  # hour under the sanitizers: those tests skip there (they say so).
  target_compile_definitions(cellsat_test_support PUBLIC CELLSAT_SANITIZED=1)
endif()
cellsat_options(cellsat_test_support)

file(GLOB CELLSAT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS CELLSAT_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE cellsat_test_support)
  cellsat_options(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
  if(CELLSAT_BUILD_APPS)
    add_dependencies(${name} cellsat_plan)  # CLI tests run the real executable
  endif()
endforeach()

# Packaging tests (fmt's find-package-test and add-subdirectory-test), driven by
# package/run.cmake: build a small consumer against an install of this build tree, and
# against the source tree embedded with add_subdirectory.
if(CELLSAT_INSTALL)
  set(_cellsat_package_args
    -DCELLSAT_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER})
  add_test(NAME package.find_package
    COMMAND ${CMAKE_COMMAND} -DMODE=find_package ${_cellsat_package_args}
      -DCELLSAT_BINARY_DIR=${PROJECT_BINARY_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package/find_package
      -DCONFIG=$<CONFIG> -DBUILD_TYPE=$<CONFIG>
      -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
      -DSANITIZE=${CELLSAT_SANITIZE}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run.cmake)
  set_tests_properties(package.find_package PROPERTIES LABELS package TIMEOUT 900)
  # It compiles the library once more (Debug, the quickest, on two cores) without this
  # build's flags, so a sanitizer build would only repeat it.
  if(NOT CELLSAT_SANITIZE)
    add_test(NAME package.add_subdirectory
      COMMAND ${CMAKE_COMMAND} -DMODE=add_subdirectory ${_cellsat_package_args}
        -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package/add_subdirectory
        -DBUILD_TYPE=Debug
        -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run.cmake)
    set_tests_properties(package.add_subdirectory PROPERTIES
      LABELS package TIMEOUT 900 PROCESSORS 2)
  endif()
endif()

# test_batch reads the batch summary's JSON.
if(TARGET test_batch)
  target_link_libraries(test_batch PRIVATE nlohmann_json::nlohmann_json)
endif()

# test_bench runs the real cellsat_bench and reads its JSON.
if(TARGET test_bench)
  target_link_libraries(test_bench PRIVATE nlohmann_json::nlohmann_json)
  if(CELLSAT_BUILD_APPS)
    add_dependencies(test_bench cellsat_bench)
  endif()
endif()

# test_export re-imports the exported .glb with assimp.
if(TARGET test_export)
  target_link_libraries(test_export PRIVATE assimp::assimp)
endif()
