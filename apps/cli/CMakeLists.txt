find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(octomap REQUIRED)

# The commands as a library: main.cpp and the tests run them. Not installed (the installed
# libraries are the API; this is the CLI's own).
add_library(sightline_cli STATIC
  src/boundary_command.cpp
  src/check_command.cpp
  src/classify_command.cpp
  src/cli_options.cpp
  src/command_support.cpp
  src/eval_command.cpp
  src/fk_command.cpp
  src/interrupt.cpp
  src/motion_command.cpp
  src/plan_command.cpp
  src/plan_support.cpp
  src/progress.cpp
  src/replan_command.cpp
  src/roadmap_command.cpp
  src/scan_command.cpp
  src/scene_command.cpp
  src/view_command.cpp
)
target_include_directories(sightline_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sightline_cli PUBLIC sightline::eval sightline::distributed sightline::files sightline::viewer CLI11::CLI11
  PRIVATE sightline::pictures nlohmann_json::nlohmann_json ${OCTOMAP_LIBRARIES})
target_include_directories(sightline_cli SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
sightline_configure_target(sightline_cli)

add_executable(sightline src/main.cpp)
target_link_libraries(sightline PRIVATE sightline_cli sightline::distributed)
sightline_configure_target(sightline)
# Where it always was: build/<dir>/apps/sightline (scripts/run, the README, the benchmarks).
set_target_properties(sightline PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/apps)
install(TARGETS sightline RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
