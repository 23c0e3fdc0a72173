#pragma once
/// @file
/// A scene updated from new scans with stable object ids, so that `sightline replan` can tell,
/// by id, which occluders moved. `sightline scene update` writes the result as a scene folder
/// and a change list.
///
/// Steps: (1) each new scan whose pose cannot be trusted is aligned to the scene
/// (scan_alignment.hpp); (2) the scene is rebuilt from the aligned scans (build_scene);
/// (3) the rebuild is reconciled with the scene before on geometry (compare_scenes: only objects
/// that a real occupancy change touches are matched, moved, added or removed; the others keep
/// their id and mesh), or, without octrees, on shape alone (compare_objects).

#include <map>
#include <string>
#include <vector>

#include "sightline/geometry/scene.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/perception/scan_alignment.hpp"
#include "sightline/perception/scene_build.hpp"
#include "sightline/perception/scene_change.hpp"

namespace octomap {
class OcTree;
}

namespace sightline::perception {

/// The scene an update starts from.
struct SceneBefore {
  std::vector<geometry::Occluder> occluders;
  /// Reconstruction method per occluder id ("hull", "slab", "voxels"); an id may have none.
  std::map<std::string, std::string> methods;
  /// The occupancy before (not owned; may be null: then the update compares shapes only and
  /// aligns to `reference_points_W`).
  const octomap::OcTree* octree = nullptr;
  /// The poses of the scans the scene was built from (a new scan carrying one of them did not
  /// get a pose of its own; see pose_trusted).
  std::vector<Eigen::Isometry3d> scan_poses_W;
  /// Points to align new scans to (alignment_reference of the scans before); when empty, the
  /// centres of the octree's occupied voxels.
  std::vector<Eigen::Vector3f> reference_points_W;
};

/// Which scans an update aligns.
enum class AlignScans {
  untrusted,  ///< those whose pose cannot be trusted (pose_trusted), the default
  all,        ///< every scan whose pose was not given explicitly
};

struct SceneUpdateOptions {
  /// The rebuild from the new scans; `build.id_prefix` also names the added occluders.
  SceneBuildOptions build;
  SceneChangeOptions change;  ///< what counts as unchanged, moved, a changed octree region
  /// Registration of the new scans; method `off` uses every pose as given (the thesis's
  /// behaviour).
  ScanAlignmentOptions alignment;
  AlignScans align = AlignScans::untrusted;
  /// Per new scan (missing entries: false), whether its pose was given explicitly (e.g. on the
  /// command line as FILE@POSE): such a pose is trusted and never aligned.
  std::vector<bool> pose_given;
  /// The voxel of the reference points kept for the next update [m].
  double reference_voxel = 0.02;
};

/// The scene after the update.
struct UpdatedScene {
  /// Unchanged occluders with their old id and old mesh (in `change.unchanged` order), then
  /// moved ones with their old id and the new mesh (`change.moved` order), then added ones with
  /// fresh ids (`change.added` order), then observed ones with fresh ids (`change.observed`).
  std::vector<geometry::Occluder> occluders;
  /// The rebuild's non-occluding objects (support planes, non-occluding regions), as built.
  std::vector<geometry::Occluder> obstacles;
  /// Reconstruction method per id: the old one for unchanged occluders (when the scene before
  /// had one), the rebuild's for every other object.
  std::map<std::string, std::string> methods;
  /// The ids given to the added occluders, parallel to `change.added`: id_prefix + the smallest
  /// numbers from 0 up that no occluder before and no obstacle after holds.
  std::vector<std::string> added_ids;
  /// The same for `change.observed` (numbered after the added ones).
  std::vector<std::string> observed_ids;
  /// What changed. Its indices (`added`, `observed`, `moved[].new_index`) count the rebuild's
  /// occluders only, in the order of `rebuilt.objects`, obstacles skipped.
  SceneChange change;
  /// Per new scan: how it was aligned, and its pose in the scene afterwards.
  std::vector<ScanAlignment> alignments;
  std::vector<Eigen::Isometry3d> scan_poses_W;
  /// alignment_reference of the aligned scans (SceneUpdateOptions::reference_voxel): what the
  /// next update aligns to.
  std::vector<Eigen::Vector3f> reference_points_W;
  /// The rebuild itself: its report, its octree (the scene's occupancy now) and its objects
  /// with the ids the build gave them.
  BuiltScene rebuilt;
};

/// Whether scan `index` of `scans` keeps its pose: given explicitly (`options.pose_given`), or
/// neither the identity, nor equal to a pose of `before.scan_poses_W`, nor to the pose of
/// another new scan (drivers that write one fixed VIEWPOINT into every capture).
[[nodiscard]] bool pose_trusted(const SceneBefore& before, const std::vector<Scan>& scans,
                                std::size_t index, const SceneUpdateOptions& options);

/// Aligns the scans (see the file comment), rebuilds the scene from them (build_scene with
/// `options.build`, `progress` as there) and reconciles it with `before` as the overload below
/// does. Throws as build_scene does, and InputError naming the scan when its alignment fails
/// (with the fit figures and what to do) or when a scan needs aligning and `before` holds
/// nothing to align to.
[[nodiscard]] UpdatedScene update_scene(const SceneBefore& before, const std::vector<Scan>& scans,
                                        const SceneUpdateOptions& options,
                                        const BuildProgress& progress = {});

/// Reconciles a rebuild with the scene before: compare_scenes when both octrees exist, else
/// compare_objects; the ids are kept as UpdatedScene describes. Uses `options.build.id_prefix`
/// and `options.change` only. Throws InputError on invalid change options.
[[nodiscard]] UpdatedScene update_scene(const SceneBefore& before, BuiltScene rebuilt,
                                        const SceneUpdateOptions& options);

}  // namespace sightline::perception
