#pragma once
// Segmentation of one organized scan with PCL's organized pipeline (segmentation.cpp) and the
// occupied-volume measure that tells a swollen mesh. Not installed.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/types.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sightline/perception/scan.hpp"
#include "sightline/perception/scene_build.hpp"

namespace sightline::perception::internal {

/// A support plane found in a scan: its points and its equation n . p + d = 0 (world frame,
/// n of unit length, pointing to the sensor).
struct FoundPlane {
  std::vector<Eigen::Vector3d> points_W;
  Eigen::Vector4d coefficients_W = Eigen::Vector4d::Zero();
};

/// What segment_organized found; points in the world frame.
struct OrganizedSegments {
  std::vector<std::vector<Eigen::Vector3d>> objects;  ///< largest first
  std::vector<FoundPlane> planes;                     ///< largest first
  std::size_t points_in_small_segments = 0;           ///< in components under the minimum size
  std::size_t points_unsegmented = 0;                 ///< valid points no component or plane took
};

/// Segments an organized scan (scan.height > 1, width * height points) the way PCL's organized
/// segmentation demo does: integral-image normals, OrganizedMultiPlaneSegmentation for the
/// planes (a plane is a support plane when it holds at least options.plane_min_share of the
/// valid points and nearly nothing lies behind it by more than its own thickness -- 3 times the
/// larger of its RMS spread and the depth noise, so an object's top face is not one -- and it
/// grows into the strip its normals' smoothing left out, within the depth noise),
/// OrganizedConnectedComponentSegmentation for the rest with a comparator that joins
/// neighbouring pixels closer than a depth-dependent distance unless the surface between them
/// bends concavely (the LCCP rule: convex or nearly flat connections join), then LCCP on each
/// component with supervoxels scaled to its depth noise, so that objects touching each other or
/// the support split. Components and convex parts lying within a plane's thickness join the
/// plane; segments smaller than a normal window are noise. `valid[i]` false marks points already
/// dropped (self-filter, crop, range); they take part in nothing.
[[nodiscard]] OrganizedSegments segment_organized(const Scan& scan, const std::vector<bool>& valid,
                                                  const SceneBuildOptions& options);

/// The inliers of the best plane through the cloud's points `pixels`, as PCL's SACSegmentation
/// finds them (RANSAC with its constant seed, `iterations` hypotheses, inliers within
/// `threshold` [m] of the least-squares refit of the best), with the inlier count run over a
/// contiguous copy of the points: the same inliers in a fraction of the time.
[[nodiscard]] pcl::Indices ransac_plane(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
                                        const pcl::Indices& pixels, double threshold,
                                        int iterations);

/// The points reduced to one per occupied cell of the given size (the cell's mean).
[[nodiscard]] std::vector<Eigen::Vector3d> voxel_downsample(
    const std::vector<Eigen::Vector3d>& points, double cell);

/// The volume the points occupy: the number of occupied cells of the given size times the
/// cell's volume [m^3]. A surface seen from one side occupies about its area times the cell.
[[nodiscard]] double occupied_volume(const std::vector<Eigen::Vector3d>& points, double cell);

}  // namespace sightline::perception::internal
