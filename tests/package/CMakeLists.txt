# A consumer of the installed cellsat package (fmt's find-package-test). run.cmake
# configures it with CMAKE_PREFIX_PATH pointing at a fresh install of the build tree.
cmake_minimum_required(VERSION 3.16)
project(cellsat_package_consumer LANGUAGES CXX)

find_package(cellsat 0.1 REQUIRED)
# Make sure it is the fresh install, not one lying around elsewhere.
if(CELLSAT_EXPECTED_PREFIX)
  get_filename_component(_found "${cellsat_DIR}" REALPATH)
  get_filename_component(_prefix "${CELLSAT_EXPECTED_PREFIX}" REALPATH)
  string(FIND "${_found}" "${_prefix}/" _at)
  if(NOT _at EQUAL 0)
    message(FATAL_ERROR "found cellsat in ${cellsat_DIR}, not under ${CELLSAT_EXPECTED_PREFIX}")
  endif()
endif()
foreach(_t cellsat::cellsat cellsat::io)
  if(NOT TARGET ${_t})
    message(FATAL_ERROR "the cellsat package does not define ${_t}")
  endif()
endforeach()
if(TARGET cellsat::cellsat_options OR TARGET cellsat_options)
  message(FATAL_ERROR "the cellsat package exports its private build options target")
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE cellsat::cellsat cellsat::io)
