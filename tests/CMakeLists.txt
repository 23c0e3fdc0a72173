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

# A test program of one library that reads datasets/ through SIGHTLINE_SOURCE_DIR.
function(sightline_add_library_tests name library)
  sightline_add_test_program(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ${library})
  target_compile_definitions(${name} PRIVATE SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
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
# The commands, run as functions and as the executable.
sightline_add_library_tests(cli_tests sightline_cli cli/bad_input_test.cpp cli/cli_test.cpp
  cli/determinism_test.cpp cli/hostile_outputs_test.cpp cli/hostile_values_test.cpp
  cli/interrupt_test.cpp cli/robot_safety_test.cpp cli/scene_command_test.cpp
  cli/trajectory_test.cpp)
target_link_libraries(cli_tests PRIVATE nlohmann_json::nlohmann_json yaml-cpp)
target_include_directories(cli_tests PRIVATE ${PROJECT_SOURCE_DIR}/apps/cli/src)
target_compile_definitions(cli_tests PRIVATE SIGHTLINE_CLI="$<TARGET_FILE:sightline>")
add_dependencies(cli_tests sightline)

sightline_add_library_tests(eval_tests sightline::eval eval/evaluation_test.cpp
  eval/experiment_test.cpp eval/statistics_test.cpp eval/sweep_test.cpp)
target_link_libraries(eval_tests PRIVATE nlohmann_json::nlohmann_json sightline::viewer)

# The communicator as one process, the ranks' blocks, the bytes between ranks.
sightline_add_library_tests(distributed_tests sightline::distributed
  distributed/communicator_test.cpp)

sightline_add_test_program(pictures_tests pictures/contact_sheet_test.cpp pictures/image_test.cpp
  pictures/top_down_test.cpp pictures/view_test.cpp)
target_link_libraries(pictures_tests PRIVATE sightline::pictures)

# The installed package works for a consumer project (after OMPL's test of the same kind).
add_test(NAME cmake_export
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/cmake_export
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cmake_export -DGENERATOR=${CMAKE_GENERATOR}
    -DSANITIZE=${SIGHTLINE_SANITIZE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake_export/run.cmake)
set_tests_properties(cmake_export PROPERTIES TIMEOUT 600)

sightline_add_library_tests(planning_tests sightline::planning
  planning/boundary_field_test.cpp
  planning/collision_test.cpp
  planning/constrained_test.cpp
  planning/densify_test.cpp
  planning/distance_field_test.cpp
  planning/motion_visibility_test.cpp
  planning/planners_test.cpp
  planning/query_test.cpp
  planning/replanning_test.cpp
  planning/roadmap_share_test.cpp
  planning/roadmap_test.cpp
  planning/robot_model_test.cpp
  planning/sphere_model_test.cpp
  planning/shortcut_test.cpp
  planning/trajectory_test.cpp
)

find_package(CLI11 REQUIRED)
find_package(octomap REQUIRED)
find_package(yaml-cpp REQUIRED)
sightline_add_library_tests(perception_tests sightline::perception
  perception/pcd_io_test.cpp
  perception/plane_ransac_test.cpp
  perception/pose_text_test.cpp
  perception/scan_checks_test.cpp
  perception/real_scans_test.cpp
  perception/rescan_test.cpp
  perception/scene_build_test.cpp
  perception/scene_change_test.cpp
  perception/scene_update_test.cpp
  perception/simulator_test.cpp
)
# real_scans_test reads the scans' point labels with PCL, independently of the loader it checks.
# plane_ransac_test checks an internal function against PCL's SACSegmentation.
find_package(PCL 1.10 REQUIRED COMPONENTS common io sample_consensus segmentation)
target_link_libraries(perception_tests PRIVATE pcl_common pcl_io pcl_sample_consensus
                                               pcl_segmentation)
target_include_directories(perception_tests PRIVATE ${PROJECT_SOURCE_DIR}/perception/src)

# The file formats of sightline::files: read and write, every field.
sightline_add_library_tests(files_tests sightline::files files/build_options_test.cpp
  files/experiment_test.cpp files/field_cache_test.cpp files/mount_file_test.cpp
  files/points_csv_test.cpp files/scene_folder_test.cpp files/sphere_cache_test.cpp)
target_link_libraries(files_tests PRIVATE yaml-cpp ${OCTOMAP_LIBRARIES})
target_include_directories(files_tests SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})

# The 3D viewer: the page's data, `sightline view`, and the page in a real browser.
add_subdirectory(viewer)

# `mpirun -np 1/2/3 sightline eval` against the single process, and failing ranks
# (tests/distributed/mpi_eval_test.sh). Release only: under the sanitizers Open MPI itself is
# uninstrumented and mpirun's environment untested, and the code it covers is the same.
find_program(SIGHTLINE_MPIRUN mpirun)
find_program(SIGHTLINE_PYTHON3 python3)  # compare_outputs.py (not find_package: python/ picks its own)
if(SIGHTLINE_WITH_MPI AND SIGHTLINE_MPIRUN AND SIGHTLINE_PYTHON3 AND NOT SIGHTLINE_SANITIZE)
  add_test(NAME mpi_eval
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/distributed/mpi_eval_test.sh $<TARGET_FILE:sightline>
      ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/mpi_eval)
  set_tests_properties(mpi_eval PROPERTIES TIMEOUT 600 PROCESSORS 2)
endif()
