# Install rules and the CMake package (fmt's pattern): headers, the two static libraries
# exported as cellsat::cellsat and cellsat::io, cellsatTargets.cmake, cellsatConfig.cmake
# and its version file. A consumer writes find_package(cellsat 0.1 REQUIRED).
# Included from the top-level CMakeLists.txt only when CELLSAT_INSTALL is on (the default
# for a top-level build, off when cellsat is embedded with add_subdirectory).
include(CMakePackageConfigHelpers)

set(CELLSAT_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/cellsat
    CACHE STRING "Where to install cellsatConfig.cmake, relative to the prefix")

install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/cellsat
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.hpp")

# cellsat_options (warnings, sanitizers) is linked as $<BUILD_INTERFACE:...> only, so it
# is not part of the export and is not installed. The include directory comes from the
# targets' own $<INSTALL_INTERFACE:include>.
install(TARGETS cellsat cellsat_io
        EXPORT cellsatTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

install(EXPORT cellsatTargets
        NAMESPACE cellsat::
        FILE cellsatTargets.cmake
        DESTINATION ${CELLSAT_INSTALL_CMAKEDIR})

configure_package_config_file(
  ${CMAKE_CURRENT_LIST_DIR}/cellsatConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cellsatConfig.cmake
  INSTALL_DESTINATION ${CELLSAT_INSTALL_CMAKEDIR})
# SameMajorVersion: while the version is 0.y, any 0.y at or above the request satisfies it.
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/cellsatConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMajorVersion)

install(FILES ${PROJECT_BINARY_DIR}/cellsatConfig.cmake
              ${PROJECT_BINARY_DIR}/cellsatConfigVersion.cmake
        DESTINATION ${CELLSAT_INSTALL_CMAKEDIR})
