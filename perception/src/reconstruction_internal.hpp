#pragma once
// Reconstruction pieces shared between sources. Not installed.

#include <Eigen/Core>
#include <vector>

#include "sightline/geometry/mesh.hpp"
#include "sightline/perception/scene_build.hpp"

namespace sightline::perception::internal {

/// Principal axes of a point set: axes.col(0) is the direction of least spread (the normal of
/// a planar set), col(2) of the most; extents are the point ranges along them [m].
struct PrincipalFrame {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // right-handed
  Eigen::Vector3d extents = Eigen::Vector3d::Zero();
};
[[nodiscard]] PrincipalFrame principal_frame(const std::vector<Eigen::Vector3d>& points);

/// Convex hull through PCL/qhull (defined in scene_build.cpp, where PCL is included); the raw
/// triangles, not yet validated.
[[nodiscard]] geometry::TriangleMesh convex_hull(const std::vector<Eigen::Vector3d>& points);

/// The slab and voxel methods (reconstruction.cpp), raw meshes before validation.
[[nodiscard]] geometry::TriangleMesh slab_mesh(
    const std::vector<Eigen::Vector3d>& points, const SceneBuildOptions& options,
    const std::vector<Eigen::Vector3d>& sensor_origins_W);
[[nodiscard]] geometry::TriangleMesh voxel_mesh(const std::vector<Eigen::Vector3d>& points,
                                                double cell);

}  // namespace sightline::perception::internal
