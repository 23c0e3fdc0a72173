# Google Benchmark programs (built when SIGHTLINE_BUILD_BENCHMARKS is ON).
find_package(benchmark REQUIRED)

# A benchmark program using the test scenes (the library when the tests are built, else the
# source) and the given sightline libraries.
function(sightline_add_benchmark name)
  add_executable(${name} ${name}.cpp)
  if(TARGET sightline_test_scenes)
    target_link_libraries(${name} PRIVATE sightline_test_scenes)
  else()
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/scenes.cpp)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  endif()
  target_link_libraries(${name} PRIVATE ${ARGN} benchmark::benchmark)
  # Bundled robots are read from the source tree.
  target_compile_definitions(${name} PRIVATE SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  sightline_configure_target(${name})
endfunction()

sightline_add_benchmark(geometry_bench sightline::geometry)
sightline_add_benchmark(planning_bench sightline::planning)
# The collision benchmark's scenes read octomap (tests/support/collision_scenes.hpp).
sightline_add_benchmark(collision_bench sightline::planning)
find_package(octomap REQUIRED)
target_include_directories(collision_bench SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(collision_bench PRIVATE ${OCTOMAP_LIBRARIES})
sightline_add_benchmark(perception_bench sightline::perception)
