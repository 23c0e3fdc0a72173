#pragma once
/// @file
/// Occluders and obstacles as the commands name them: mesh files, environment files (meshes and
/// one OctoMap .bt octree) and scene folders (sightline scene build).

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "sightline/geometry/scene.hpp"
#include "sightline/planning/collision.hpp"

namespace sightline::apps {

/// An occluder read from a file, with what validation said about it.
struct LoadedOccluder {
  std::filesystem::path file;
  geometry::Occluder occluder;
  bool closed = false;
  std::vector<std::string> diagnostics;
};

/// Reads and validates every mesh; ids are the file stems (made unique with "#2", "#3", ...).
[[nodiscard]] std::vector<LoadedOccluder> load_occluders(
    const std::vector<std::filesystem::path>& meshes);

/// Occluders read and validated; their warnings to `diagnostics`.
[[nodiscard]] std::vector<geometry::Occluder> occluder_meshes(
    const std::vector<std::filesystem::path>& files, std::ostream& diagnostics);

/// The environment of --env files plus, when `scene` is not empty, a scene folder's occluders,
/// obstacles and octree (one octree in all).
[[nodiscard]] planning::Environment environment_of(const std::vector<std::filesystem::path>& files,
                                                   const std::filesystem::path& scene);

/// The occluders: the mesh files, else the scene folder's; InputError when neither is given.
[[nodiscard]] std::vector<geometry::Occluder> occluders_of(
    const std::vector<std::filesystem::path>& meshes, const std::filesystem::path& scene,
    std::ostream& diagnostics);

}  // namespace sightline::apps
