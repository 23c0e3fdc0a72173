# PCL is used only inside the sources (PCL types never appear in the public headers); OctoMap's
# OcTree is part of the public API (BuiltScene holds one), Eigen and geometry too.
find_package(PCL 1.10 REQUIRED COMPONENTS common io filters search kdtree sample_consensus segmentation surface
  registration features)
find_package(octomap REQUIRED)
find_package(TBB REQUIRED)

sightline_add_library(perception
  src/pcd_io.cpp
  src/pose_text.cpp
  src/reconstruction.cpp
  src/scan_checks.cpp
  src/scan_alignment.cpp
  src/scene_build.cpp
  src/segmentation.cpp
  src/scene_change.cpp
  src/scene_update.cpp
  src/simulator.cpp
)
target_link_libraries(sightline_perception
  PUBLIC sightline::geometry Eigen3::Eigen ${OCTOMAP_LIBRARIES}
  PRIVATE pcl_common pcl_io pcl_filters pcl_search pcl_kdtree pcl_sample_consensus pcl_segmentation
    pcl_surface pcl_registration pcl_features TBB::tbb)
target_include_directories(sightline_perception SYSTEM PUBLIC
  $<BUILD_INTERFACE:${OCTOMAP_INCLUDE_DIRS}>)
