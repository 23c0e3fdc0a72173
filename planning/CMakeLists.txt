find_package(urdfdom REQUIRED)
find_package(fcl 0.7 REQUIRED)
find_package(octomap REQUIRED)
find_package(ompl REQUIRED)
find_package(TBB REQUIRED)
# tinyxml2 checks URDF text before urdfdom's own XML parser (tinyxml 2.6.2) sees it
# (robot_model.cpp).
find_package(tinyxml2 REQUIRED)

sightline_add_library(planning
  src/binary_io.cpp
  src/collision.cpp
  src/constrained.cpp
  src/densify.cpp
  src/distance_field.cpp
  src/edge_weights.cpp
  src/motion_visibility.cpp
  src/motion_visibility_bounds.cpp
  src/motion_visibility_grid.cpp
  src/boundary_field.cpp
  src/planners.cpp
  src/query.cpp
  src/replanning.cpp
  src/roadmap.cpp
  src/robot_model.cpp
  src/shortcut.cpp
  src/sphere_model.cpp
  src/trajectory.cpp
)
# urdfdom's and OMPL's configs give variables, not targets.
target_include_directories(sightline_planning SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS}
  ${OMPL_INCLUDE_DIRS})
target_link_libraries(sightline_planning
  PUBLIC sightline::geometry
  PRIVATE ${urdfdom_LIBRARIES} tinyxml2::tinyxml2 fcl ${OCTOMAP_LIBRARIES} ${OMPL_LIBRARIES} TBB::tbb)
