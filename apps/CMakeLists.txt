find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(octomap REQUIRED)

# The CLI's commands as a library (tests and users can call them from C++), and a thin
# executable around it.
sightline_add_library(eval
  src/command_support.cpp
  src/plan_commands.cpp
  src/robot_commands.cpp
  src/robot_files.cpp
  src/scene_commands.cpp
  src/text_input.cpp
)
target_link_libraries(sightline_eval PUBLIC sightline::geometry sightline::planning
  PRIVATE nlohmann_json::nlohmann_json yaml-cpp ${OCTOMAP_LIBRARIES})
target_include_directories(sightline_eval SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})

add_executable(sightline src/main.cpp)
target_link_libraries(sightline PRIVATE sightline::eval CLI11::CLI11)
sightline_configure_target(sightline)
install(TARGETS sightline EXPORT sightlineTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
