cmake_minimum_required(VERSION 3.22)
# C as well as CXX: PCL's config pulls VTK, whose targets need MPI's C target.
project(sightline VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SIGHTLINE_BUILD_TESTS "Build the test suite" ON)
option(SIGHTLINE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SIGHTLINE_FUZZ "Build the libFuzzer targets and their smoke tests (clang only)" OFF)
option(SIGHTLINE_WARNINGS_AS_ERRORS "Treat warnings in sightline's own code as errors" ON)
set(SIGHTLINE_SANITIZE "" CACHE STRING "Sanitizers for our code and tests: '', 'address,undefined' or 'thread'")

include(GNUInstallDirs)
include(cmake/SightlineTargets.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # before CGAL: CGAL ships its own FindEigen3
find_package(CGAL REQUIRED)

add_subdirectory(geometry)
add_subdirectory(planning)
add_subdirectory(perception)
add_subdirectory(apps)

if(SIGHTLINE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SIGHTLINE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SIGHTLINE_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
if(SIGHTLINE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
add_subdirectory(python)  # the Python bindings (SIGHTLINE_BUILD_PYTHON)

# Installed, exported package: find_package(sightline) gives sightline::geometry and friends.
include(CMakePackageConfigHelpers)
install(EXPORT sightlineTargets NAMESPACE sightline:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sightline)
configure_package_config_file(cmake/sightlineConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/sightlineConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sightline)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sightlineConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sightlineConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/sightlineConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sightline)
