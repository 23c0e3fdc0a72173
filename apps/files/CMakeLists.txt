find_package(yaml-cpp REQUIRED)
find_package(octomap REQUIRED)

sightline_add_library(files
  src/experiment.cpp
  src/field_cache.cpp
  src/robot_files.cpp
  src/scene_build_config.cpp
  src/scene_folder.cpp
  src/scene_inputs.cpp
  src/sphere_cache.cpp
  src/text_input.cpp
  src/yaml_reader.cpp
)
target_link_libraries(sightline_files PUBLIC sightline::geometry sightline::planning
  sightline::perception PRIVATE yaml-cpp ${OCTOMAP_LIBRARIES})
target_include_directories(sightline_files SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
