# Packaging tests, run by ctest as `cmake -D... -P run.cmake` (see tests/CMakeLists.txt).
#
# MODE=find_package (fmt's find-package-test): install the build tree CELLSAT_BINARY_DIR
#   into a fresh prefix under WORK_DIR, check what landed there, then configure, build and
#   run the consumer in this folder against it through CMAKE_PREFIX_PATH.
# MODE=add_subdirectory (fmt's add-subdirectory-test): configure a consumer that embeds
#   CELLSAT_SOURCE_DIR with add_subdirectory, build and run it, and check that the embedded
#   cellsat installs nothing.
#
# Other inputs: GENERATOR, CXX_COMPILER, BUILD_TYPE, CONFIG (the tested build's config,
# for multi-config generators), LIBDIR (CMAKE_INSTALL_LIBDIR), SANITIZE (CELLSAT_SANITIZE
# of the tested build: a consumer linking sanitized static libraries needs the flags too).
cmake_minimum_required(VERSION 3.16)

foreach(_v MODE WORK_DIR CELLSAT_SOURCE_DIR GENERATOR)
  if(NOT DEFINED ${_v} OR "${${_v}}" STREQUAL "")
    message(FATAL_ERROR "run.cmake: -D${_v}=... is required")
  endif()
endforeach()
if(NOT BUILD_TYPE)
  set(BUILD_TYPE Release)
endif()
if(NOT LIBDIR)
  set(LIBDIR lib)
endif()
set(_here ${CMAKE_CURRENT_LIST_DIR})

# Runs a command; on failure prints what it said and stops the test.
function(step what)
  execute_process(COMMAND ${ARGN}
                  RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    string(REPLACE ";" " " _cmd "${ARGN}")
    message(FATAL_ERROR "${what}: failed (${_rc})\n$ ${_cmd}\n${_out}${_err}")
  endif()
  message(STATUS "${what}: ok")
  set(step_output "${_out}${_err}" PARENT_SCOPE)
endfunction()

function(run_consumer build_dir)
  foreach(_exe ${build_dir}/bin/consumer ${build_dir}/bin/${BUILD_TYPE}/consumer
               ${build_dir}/bin/consumer.exe ${build_dir}/bin/${BUILD_TYPE}/consumer.exe)
    if(EXISTS ${_exe})
      step("run the consumer" ${_exe})
      message(STATUS "${step_output}")
      return()
    endif()
  endforeach()
  message(FATAL_ERROR "the consumer was built but no executable found under ${build_dir}/bin")
endfunction()

# Fresh every time, so a stale file cannot hide a missing install rule.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(_consumer_build ${WORK_DIR}/build)
set(_common_args
  -G ${GENERATOR}
  -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
  -DCMAKE_RUNTIME_OUTPUT_DIRECTORY=${_consumer_build}/bin
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
if(CXX_COMPILER)
  list(APPEND _common_args -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
endif()

if(MODE STREQUAL "find_package")
  if(NOT CELLSAT_BINARY_DIR)
    message(FATAL_ERROR "run.cmake: -DCELLSAT_BINARY_DIR=... is required")
  endif()
  set(_prefix ${WORK_DIR}/prefix)
  set(_config_args)
  if(CONFIG)
    set(_config_args --config ${CONFIG})
  endif()
  step("install the build tree into ${_prefix}"
       ${CMAKE_COMMAND} --install ${CELLSAT_BINARY_DIR} --prefix ${_prefix} ${_config_args})

  set(_pkg ${_prefix}/${LIBDIR}/cmake/cellsat)
  foreach(_f include/cellsat/lattice.hpp include/cellsat/io.hpp
             ${LIBDIR}/libcellsat.a ${LIBDIR}/libcellsat_io.a
             ${LIBDIR}/cmake/cellsat/cellsatConfig.cmake
             ${LIBDIR}/cmake/cellsat/cellsatConfigVersion.cmake
             ${LIBDIR}/cmake/cellsat/cellsatTargets.cmake)
    if(NOT EXISTS ${_prefix}/${_f})
      message(FATAL_ERROR "the install is missing ${_f}")
    endif()
  endforeach()
  # The package must be relocatable: nothing in it may point back into the source tree.
  file(GLOB _cmake_files ${_pkg}/*.cmake)
  foreach(_f IN LISTS _cmake_files)
    file(READ ${_f} _text)
    foreach(_leak ${CELLSAT_SOURCE_DIR}/include ${CELLSAT_SOURCE_DIR}/src ${CELLSAT_BINARY_DIR}/src)
      string(FIND "${_text}" "${_leak}" _at)
      if(NOT _at EQUAL -1)
        message(FATAL_ERROR "${_f} refers to ${_leak}: the package is not relocatable")
      endif()
    endforeach()
  endforeach()
  if(EXISTS ${_prefix}/${LIBDIR}/libcellsat_options.a OR EXISTS ${_prefix}/include/cellsat/support)
    message(FATAL_ERROR "the install holds build-only parts")
  endif()

  set(_flags)
  if(SANITIZE)
    set(_flags -DCMAKE_CXX_FLAGS=-fsanitize=${SANITIZE}
               -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${SANITIZE})
  endif()
  step("configure the consumer with find_package(cellsat)"
       ${CMAKE_COMMAND} -S ${_here} -B ${_consumer_build} ${_common_args} ${_flags}
       -DCMAKE_PREFIX_PATH=${_prefix} -DCELLSAT_EXPECTED_PREFIX=${_prefix})
  step("build the consumer" ${CMAKE_COMMAND} --build ${_consumer_build} --parallel 1)
  run_consumer(${_consumer_build})

elseif(MODE STREQUAL "add_subdirectory")
  step("configure the consumer with add_subdirectory(cellsat)"
       ${CMAKE_COMMAND} -S ${_here}/add_subdirectory -B ${_consumer_build} ${_common_args}
       -DCELLSAT_SOURCE_DIR=${CELLSAT_SOURCE_DIR})
  step("build the consumer and the embedded library"
       ${CMAKE_COMMAND} --build ${_consumer_build} --parallel 2)
  run_consumer(${_consumer_build})
  set(_prefix ${WORK_DIR}/prefix)
  step("install the consumer" ${CMAKE_COMMAND} --install ${_consumer_build} --prefix ${_prefix})
  file(GLOB_RECURSE _installed ${_prefix}/*)
  if(_installed)
    message(FATAL_ERROR "embedded cellsat installed files: ${_installed}")
  endif()

else()
  message(FATAL_ERROR "run.cmake: unknown MODE '${MODE}'")
endif()
