# A consumer that embeds the cellsat source tree (fmt's add-subdirectory-test): it must
# get cellsat::cellsat and cellsat::io, and none of cellsat's apps, tests or install rules.
cmake_minimum_required(VERSION 3.16)
project(cellsat_subdirectory_consumer LANGUAGES CXX)

if(NOT CELLSAT_SOURCE_DIR)
  message(FATAL_ERROR "pass -DCELLSAT_SOURCE_DIR=<the cellsat source tree>")
endif()
add_subdirectory(${CELLSAT_SOURCE_DIR} cellsat)

foreach(_t cellsat::cellsat cellsat::io)
  if(NOT TARGET ${_t})
    message(FATAL_ERROR "add_subdirectory(cellsat) does not define ${_t}")
  endif()
endforeach()
foreach(_t cellsat_plan cellsat_bench cellsat_test_support test_lattice)
  if(TARGET ${_t})
    message(FATAL_ERROR "add_subdirectory(cellsat) added ${_t}: apps and tests must stay out")
  endif()
endforeach()
foreach(_v CELLSAT_BUILD_APPS CELLSAT_BUILD_TESTS CELLSAT_INSTALL CELLSAT_WARNINGS)
  if(${_v})
    message(FATAL_ERROR "embedded cellsat has ${_v} on; it must default to off")
  endif()
endforeach()

add_executable(consumer ${CMAKE_CURRENT_LIST_DIR}/../main.cpp)
target_link_libraries(consumer PRIVATE cellsat::cellsat cellsat::io)
