find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(octomap REQUIRED)
find_package(PNG REQUIRED)

# The CLI's commands as a library (tests and users can call them from C++), and a thin
# executable around it.
sightline_add_library(eval
  src/command_support.cpp
  src/eval_command.cpp
  src/evaluation.cpp
  src/evaluation_scans.cpp
  src/evaluation_pictures.cpp
  src/evaluation_report.cpp
  src/experiment.cpp
  src/interrupt.cpp
  src/perception_commands.cpp
  src/pictures.cpp
  src/plan_commands.cpp
  src/progress.cpp
  src/robot_commands.cpp
  src/robot_files.cpp
  src/scene_commands.cpp
  src/statistics.cpp
  src/scene_folder.cpp
  src/text_input.cpp
  src/yaml_reader.cpp
)
# libpng for pictures.cpp only.
target_link_libraries(sightline_eval PRIVATE PNG::PNG)
target_link_libraries(sightline_eval PUBLIC sightline::geometry sightline::planning sightline::perception
  PRIVATE nlohmann_json::nlohmann_json yaml-cpp ${OCTOMAP_LIBRARIES})
target_include_directories(sightline_eval SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
# CLI11 (header-only) for perception_commands.cpp, by its include path only, so that the exported
# static library does not name CLI11's target.
target_include_directories(sightline_eval SYSTEM PRIVATE $<TARGET_PROPERTY:CLI11::CLI11,INTERFACE_INCLUDE_DIRECTORIES>)

add_executable(sightline src/main.cpp)
target_link_libraries(sightline PRIVATE sightline::eval CLI11::CLI11)
sightline_configure_target(sightline)
install(TARGETS sightline EXPORT sightlineTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
