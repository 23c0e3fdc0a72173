#pragma once
/// @file
/// A scene folder: what `sightline scene build` writes and `scene update`, `plan` and friends
/// read.
///
///     SCENE/scene.yaml        format, occluders and obstacles (id + mesh file), octree, targets,
///                             provenance (scan files and poses, build parameters)
///     SCENE/meshes/<id>.ply   closed, outward-oriented meshes
///     SCENE/octree.bt         OctoMap occupancy octree (optional)
///     SCENE/points.pcd        the scans' points downsampled, in the world frame (optional; format
///                             2): what `scene update` aligns new scans to
///
/// The folder is written into a temporary sibling and renamed into place, so a failure leaves
/// the previous folder (or none), never a partial one. Only a scene folder (or an empty one) is
/// replaced: a folder holding anything else is refused.

#include <Eigen/Geometry>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/scene.hpp"

namespace octomap {
class OcTree;
}

namespace sightline::apps {

/// Where a scene came from.
struct SceneProvenance {
  struct ScanSource {
    std::filesystem::path file;
    Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
    /// The pose the scan carried (its VIEWPOINT) when `scene update` aligned it to another;
    /// unset when X_WS is that pose.
    std::optional<Eigen::Isometry3d> X_WS_recorded = std::nullopt;
  };
  std::vector<ScanSource> scans;
  /// Build parameters and other facts as key -> scalar text (e.g. "voxel" -> "0.01").
  std::map<std::string, std::string> parameters;
  /// Reconstruction method per object id ("hull", "slab", "voxels").
  std::map<std::string, std::string> methods;
};

struct SceneFolder {
  std::vector<geometry::Occluder> occluders;
  std::vector<geometry::Occluder> obstacles;  ///< non-occluding objects (support planes, rails)
  std::filesystem::path octree;               ///< absolute path of the .bt file, or empty
  std::vector<Eigen::Vector3d> targets_W;
  SceneProvenance provenance;
  /// points.pcd: the scans' points downsampled (perception::alignment_reference), world frame;
  /// empty: none (a folder of format 1). Written with format "sightline-scene 2".
  std::vector<Eigen::Vector3f> reference_points_W;
};

/// Reads SCENE/scene.yaml and its meshes (validated; they must be closed). Throws FileError or
/// InputError naming the file and the line or field.
[[nodiscard]] SceneFolder read_scene_folder(const std::filesystem::path& dir);

/// Writes the folder atomically (see the file comment), replacing an existing scene folder. The
/// octree is `octree` when given, else a copy of `scene.octree` when that is set, else none. Ids
/// must be unique, non-empty and usable as file names. Throws InputError / FileError.
void write_scene_folder(const std::filesystem::path& dir, const SceneFolder& scene,
                        const octomap::OcTree* octree = nullptr);
/// The same, staged in `outputs` to be committed with the command's other outputs.
void stage_scene_folder(OutputTransaction& outputs, const std::filesystem::path& dir,
                        const SceneFolder& scene, const octomap::OcTree* octree = nullptr);
/// Whether a path inside the scene folder `dir` (relative to it) is one that sightline wrote there:
/// scene.yaml of sightline's format and what it lists (meshes/<id>.ply, octree.bt).
[[nodiscard]] std::function<bool(const std::filesystem::path& relative, bool folder)>
scene_folder_entries(const std::filesystem::path& dir);

/// Reads an OctoMap binary octree (.bt) without OctoMap's console output. Throws FileError or
/// InputError naming the file.
[[nodiscard]] std::unique_ptr<octomap::OcTree> read_octree(const std::filesystem::path& file);

}  // namespace sightline::apps
