#pragma once
/// @file
/// What changed between a scene and a rebuild from new scans: objects added, moved (same shape,
/// new place; they keep their id), removed or unchanged, and the octree regions whose occupancy
/// changed. `sightline scene update` writes this as the change list `sightline replan` consumes.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "sightline/geometry/scene.hpp"

namespace octomap {
class OcTree;
}

namespace sightline::perception {

struct SceneChangeOptions {
  /// Two meshes are the same object in the same place when the symmetric mean surface distance
  /// (Chamfer distance of surface samples) is below this [m].
  double same_place = 0.03;
  /// A displaced object is "moved" when its principal extents agree within this fraction and
  /// its centroid moved at most max_move; otherwise it is removed + added.
  double extent_tolerance = 0.2;
  double max_move = 1.5;         ///< [m]
  double sample_spacing = 0.02;  ///< surface sampling for the Chamfer distance [m]
  /// Changed octree voxels closer than this are one region [m].
  double region_merge_distance = 0.1;
  /// Changed regions with fewer voxels are dropped as sensor noise.
  std::size_t min_region_voxels = 2;
};

/// An object of the new scene matched to the old one.
struct MovedObject {
  std::string id;                                            ///< the old id, kept
  std::size_t new_index = 0;                                 ///< index into the `after` list
  Eigen::Vector3d displacement_W = Eigen::Vector3d::Zero();  ///< centroid shift [m]
};

struct SceneChange {
  std::vector<std::size_t> added;  ///< indices into `after`
  std::vector<MovedObject> moved;
  std::vector<std::string> removed;    ///< old ids
  std::vector<std::string> unchanged;  ///< old ids
  /// new index -> old id of the unchanged objects, parallel to `unchanged`.
  std::vector<std::size_t> unchanged_new_index;
  std::vector<Eigen::AlignedBox3d> changed_regions_W;  ///< clusters of changed octree voxels
  std::size_t changed_voxels = 0;
  [[nodiscard]] bool empty() const {
    return added.empty() && moved.empty() && removed.empty() && changed_regions_W.empty();
  }
};

/// Matches the objects of `after` against `before` (greedy: closest same-place pairs first, then
/// moved pairs by shift). Ids in `after` are ignored. Throws InputError on invalid options.
[[nodiscard]] SceneChange compare_objects(const std::vector<geometry::Occluder>& before,
                                          const std::vector<geometry::Occluder>& after,
                                          const SceneChangeOptions& options = {});

/// Voxels occupied in one tree and known free (or, for newly occupied ones, unknown) in the
/// other, clustered into boxes; the trees may have different resolutions.
void compare_octrees(const octomap::OcTree& before, const octomap::OcTree& after,
                     const SceneChangeOptions& options, SceneChange& change);

/// Symmetric mean distance between the surfaces of two meshes [m], from deterministic surface
/// samples `spacing` apart (at most a few thousand per mesh).
[[nodiscard]] double chamfer_distance(const geometry::TriangleMesh& a,
                                      const geometry::TriangleMesh& b, double spacing);

}  // namespace sightline::perception
