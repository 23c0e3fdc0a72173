#pragma once
// PCL's VoxelGrid with its 32-bit cell index guarded, for every source that downsamples a cloud
// (scene_build.cpp, scan_alignment.cpp). Not installed.

#include <pcl/common/common.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <string>

#include "sightline/geometry/error.hpp"

namespace sightline::perception::internal {

/// What downsample does when the points span more cells of the leaf than VoxelGrid can index.
enum class TooManyCells {
  refuse,   ///< throw InputError naming the span and the leaf (the scene's obstacles: the
            ///< caller asked for that resolution)
  coarsen,  ///< double the leaf until the cells fit (alignment clouds: a coarser reference
            ///< still registers, and the spans are already checked on load)
};

/// The cloud reduced to one point per occupied cell of `leaf` metres (the mean of its points),
/// with PCL's VoxelGrid. VoxelGrid indexes cells with 32-bit integers and silently returns its
/// input unfiltered when the extent is too large for the leaf; `too_many` says what to do
/// instead. An empty cloud is returned as it is.
inline pcl::PointCloud<pcl::PointXYZ>::Ptr downsample(
    const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, double leaf,
    TooManyCells too_many = TooManyCells::refuse) {
  if (cloud->empty()) return cloud;
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D(*cloud, lo, hi);
  const Eigen::Array3d span = (hi - lo).head<3>().cast<double>().array();
  constexpr double kMaxCells = 2.0e9;  // below INT32_MAX, VoxelGrid's limit
  const auto cells = [&](double l) { return (span / l + 1.0).prod(); };
  if (cells(leaf) > kMaxCells) {
    if (too_many == TooManyCells::refuse)
      throw InputError("scene build: the points span " + std::to_string(span.maxCoeff()) +
                       " m, too large for a voxel of " + std::to_string(leaf) +
                       " m (crop them or use a larger voxel)");
    while (cells(leaf) > kMaxCells) leaf *= 2.0;
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  const auto l = static_cast<float>(leaf);
  grid.setLeafSize(l, l, l);
  grid.filter(*out);
  return out;
}

}  // namespace sightline::perception::internal
