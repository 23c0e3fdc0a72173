#pragma once
/// @file
/// A scene updated from new scans with stable object ids: the rebuild's occluders are matched
/// against the scene before (compare_objects, compare_octrees) and keep the ids they had, so that
/// `sightline replan` can tell, by id, which occluders moved. `sightline scene update` writes the
/// result as a scene folder and a change list.

#include <map>
#include <string>
#include <vector>

#include "sightline/geometry/scene.hpp"
#include "sightline/perception/scan.hpp"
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
  /// The occupancy before (not owned; may be null: then no octree regions are compared).
  const octomap::OcTree* octree = nullptr;
};

struct SceneUpdateOptions {
  /// The rebuild from the new scans; `build.id_prefix` also names the added occluders.
  SceneBuildOptions build;
  SceneChangeOptions change;  ///< what counts as unchanged, moved, a changed octree region
};

/// The scene after the update.
struct UpdatedScene {
  /// Unchanged occluders with their old id and old mesh (in `change.unchanged` order), then
  /// moved ones with their old id and the new mesh (`change.moved` order), then added ones with
  /// fresh ids (`change.added` order).
  std::vector<geometry::Occluder> occluders;
  /// The rebuild's non-occluding objects (support planes, non-occluding regions), as built.
  std::vector<geometry::Occluder> obstacles;
  /// Reconstruction method per id: the old one for unchanged occluders (when the scene before
  /// had one), the rebuild's for every other object.
  std::map<std::string, std::string> methods;
  /// The ids given to the added occluders, parallel to `change.added`: id_prefix + the smallest
  /// numbers from 0 up that no occluder before and no obstacle after holds.
  std::vector<std::string> added_ids;
  /// What changed. Its indices (`added`, `moved[].new_index`) count the rebuild's occluders
  /// only, in the order of `rebuilt.objects`, obstacles skipped.
  SceneChange change;
  /// The rebuild itself: its report, its octree (the scene's occupancy now) and its objects
  /// with the ids the build gave them.
  BuiltScene rebuilt;
};

/// Rebuilds the scene from `scans` (build_scene with `options.build`, `progress` as there) and
/// reconciles it with `before` as the overload below does. Throws as build_scene does.
[[nodiscard]] UpdatedScene update_scene(const SceneBefore& before, const std::vector<Scan>& scans,
                                        const SceneUpdateOptions& options,
                                        const BuildProgress& progress = {});

/// Reconciles a rebuild with the scene before: its occluders are compared with `before`'s
/// (compare_objects), the octrees too when both exist (compare_octrees), and the ids are kept as
/// UpdatedScene describes. Uses `options.build.id_prefix` and `options.change` only. Throws
/// InputError on invalid change options.
[[nodiscard]] UpdatedScene update_scene(const SceneBefore& before, BuiltScene rebuilt,
                                        const SceneUpdateOptions& options);

}  // namespace sightline::perception
