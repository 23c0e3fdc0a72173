#pragma once
/// @file
/// What changed between a scene and a rebuild from new scans: objects added, moved (same shape,
/// new place; they keep their id), removed or unchanged, and the octree regions whose occupancy
/// changed. `sightline scene update` writes this as the change list `sightline replan` consumes.
///
/// Two ways to decide. compare_objects matches the two object lists by shape alone (every object
/// is a candidate). compare_scenes first asks the occupancy octrees where space really changed
/// (occupancy_change: occupied now where the old scans saw free space, occupied before where the
/// new scans now see free space), and only objects that such a change touches are matched;
/// every other old object keeps its id and mesh whatever the new segmentation made of it. That
/// makes a re-scan of an unchanged scene report no change even though segmenting the new scan
/// gives other segments.

#include <Eigen/Geometry>
#include <cstddef>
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
  /// Changed regions with fewer voxels are dropped as sensor noise: veiling points at depth
  /// edges that a camera 10 cm away puts into free space come in strips of up to ~9 voxels (5 cm
  /// voxels, the capture0001-0003 re-scans). A change must span about 15 x 15 cm to count.
  std::size_t min_region_voxels = 10;
  /// A voxel counts as changed only when the other tree has no occupied voxel within this many
  /// of its voxels (a 3x3x3 neighbourhood for 1): tolerates the residual alignment error and
  /// surfaces that fall into a neighbouring cell from another viewpoint.
  int occupancy_tolerance_voxels = 1;
  /// A changed voxel touches an object when its centre lies within this distance (plus half the
  /// voxel's diagonal) of the object's surface samples [m].
  double touch_distance = 0.03;
  /// An object is a candidate for a change only when at least this fraction of the occupied
  /// voxels near it changed: a few veiling points at a depth edge, or surfaces a new viewpoint
  /// sees at a grazing angle, do not make a wall "moved".
  double min_changed_fraction = 0.2;
  /// A new object no change touches is "observed" (new to the scene, not a change in the world)
  /// when more than this fraction of its occupied voxels lay in space the old scans never saw;
  /// otherwise it is the old scene's geometry segmented anew and is dropped.
  double observed_fraction = 0.5;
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
  /// Parallel to `unchanged`: the index into `after` of the object matched to it, or kNone
  /// when compare_scenes kept it without a match (no change touched it).
  std::vector<std::size_t> unchanged_new_index;
  /// Indices into `after` of objects in space the old scans never saw, that no change touched
  /// (compare_scenes only): new to the scene, not a change of the world.
  std::vector<std::size_t> observed;
  std::vector<Eigen::AlignedBox3d> changed_regions_W;  ///< clusters of changed octree voxels
  std::size_t changed_voxels = 0;                      ///< voxels in those clusters
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  /// No object added, moved or removed and no changed region (`observed` is not a change).
  [[nodiscard]] bool empty() const {
    return added.empty() && moved.empty() && removed.empty() && changed_regions_W.empty();
  }
};

/// Matches the objects of `after` against `before` (greedy: closest same-place pairs first, then
/// moved pairs by shift; candidate pairs from a kd-tree of centroids, Chamfer distances through
/// kd-trees of surface samples). Ids in `after` are ignored. Throws InputError on invalid
/// options.
[[nodiscard]] SceneChange compare_objects(const std::vector<geometry::Occluder>& before,
                                          const std::vector<geometry::Occluder>& after,
                                          const SceneChangeOptions& options = {});

/// Where occupancy changed between two octrees (they may have different resolutions).
struct OccupancyChange {
  /// Centres of voxels occupied in `after` whose place `before` saw free (appeared), and of
  /// voxels occupied in `before` whose place `after` sees free (vanished), each with no occupied
  /// voxel of the other tree within options.occupancy_tolerance_voxels; only voxels of regions
  /// with at least options.min_region_voxels are kept.
  std::vector<Eigen::Vector3d> appeared_W, vanished_W;
  double appeared_voxel = 0.0, vanished_voxel = 0.0;  ///< the trees' resolutions [m]
  std::vector<Eigen::AlignedBox3d> regions_W;         ///< the kept regions' boxes
};

/// See OccupancyChange. Throws InputError on invalid options.
[[nodiscard]] OccupancyChange occupancy_change(const octomap::OcTree& before,
                                               const octomap::OcTree& after,
                                               const SceneChangeOptions& options);

/// Sets `change.changed_regions_W` and `changed_voxels` from occupancy_change.
void compare_octrees(const octomap::OcTree& before, const octomap::OcTree& after,
                     const SceneChangeOptions& options, SceneChange& change);

/// Change detection on geometry (see the file comment): an old object is a candidate for
/// removed or moved only when vanished voxels touch it, a new object a candidate for added or
/// moved when appeared voxels touch it or it overlaps an old candidate (touch: at least
/// min_changed_fraction of the occupied voxels near it changed); candidates are matched
/// with compare_objects. Old objects that are no candidate are unchanged (kNone match); new ones
/// are observed or dropped (SceneChangeOptions::observed_fraction). Also sets the changed
/// regions. Throws InputError on invalid options.
[[nodiscard]] SceneChange compare_scenes(const std::vector<geometry::Occluder>& before,
                                         const std::vector<geometry::Occluder>& after,
                                         const octomap::OcTree& before_tree,
                                         const octomap::OcTree& after_tree,
                                         const SceneChangeOptions& options = {});

/// Symmetric mean distance between the surfaces of two meshes [m], from deterministic surface
/// samples `spacing` apart (at most a few thousand per mesh).
[[nodiscard]] double chamfer_distance(const geometry::TriangleMesh& a,
                                      const geometry::TriangleMesh& b, double spacing);

}  // namespace sightline::perception
