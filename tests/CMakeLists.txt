find_package(GTest REQUIRED)
include(GoogleTest)

add_library(sightline_test_scenes STATIC support/scenes.cpp)
target_include_directories(sightline_test_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(sightline_test_scenes PUBLIC sightline::geometry)
sightline_configure_target(sightline_test_scenes)

# One test program per module; one *_test.cpp per unit.
function(sightline_add_test_program name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE sightline_test_scenes GTest::gtest GTest::gtest_main)
  sightline_configure_target(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

sightline_add_test_program(geometry_tests
  geometry/frustum_test.cpp
  geometry/line_of_sight_test.cpp
  geometry/mesh_builders_test.cpp
  geometry/mesh_io_test.cpp
  geometry/occlusion_boundary_test.cpp geometry/ray_caster_test.cpp
  geometry/output_files_test.cpp
)

add_executable(make_examples support/make_examples.cpp)
target_link_libraries(make_examples PRIVATE sightline_test_scenes sightline::perception)
sightline_configure_target(make_examples)

find_package(nlohmann_json 3 REQUIRED)
sightline_add_test_program(apps_tests apps/bad_input_test.cpp apps/cli_test.cpp apps/determinism_test.cpp
  apps/evaluation_test.cpp apps/pictures_test.cpp
  apps/hostile_outputs_test.cpp apps/hostile_values_test.cpp apps/interrupt_test.cpp apps/robot_safety_test.cpp)
target_link_libraries(apps_tests PRIVATE sightline::eval nlohmann_json::nlohmann_json)
target_compile_definitions(apps_tests PRIVATE SIGHTLINE_CLI="$<TARGET_FILE:sightline>"
  SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(apps_tests sightline)

# The installed package works for a consumer project (after OMPL's test of the same kind).
add_test(NAME cmake_export
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/cmake_export
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cmake_export -DGENERATOR=${CMAKE_GENERATOR}
    -DSANITIZE=${SIGHTLINE_SANITIZE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake_export/run.cmake)
set_tests_properties(cmake_export PROPERTIES TIMEOUT 600)

sightline_add_test_program(planning_tests
  planning/collision_test.cpp
  planning/motion_visibility_test.cpp
  planning/planners_test.cpp
  planning/replanning_test.cpp
  planning/roadmap_test.cpp
  planning/robot_model_test.cpp
)
target_link_libraries(planning_tests PRIVATE sightline::planning)
target_compile_definitions(planning_tests PRIVATE SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

find_package(CLI11 REQUIRED)
find_package(octomap REQUIRED)
find_package(yaml-cpp REQUIRED)
sightline_add_test_program(perception_tests
  perception/pcd_io_test.cpp
  perception/perception_cli_test.cpp
  perception/scene_build_test.cpp
  perception/scene_change_test.cpp
  perception/simulator_test.cpp
)
target_link_libraries(perception_tests PRIVATE sightline::eval sightline::perception CLI11::CLI11
  nlohmann_json::nlohmann_json yaml-cpp)
target_include_directories(perception_tests PRIVATE ${PROJECT_SOURCE_DIR}/apps/src ${PROJECT_SOURCE_DIR}/apps/include)
target_compile_definitions(perception_tests PRIVATE SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
