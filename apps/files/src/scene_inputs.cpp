// Occluders and obstacles from mesh files, environment files and scene folders.

#include "sightline/files/scene_inputs.hpp"

#include <octomap/OcTree.h>

#include <map>
#include <ostream>

#include "sightline/files/robot_files.hpp"
#include "sightline/files/scene_folder.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline::apps {

std::vector<LoadedOccluder> load_occluders(const std::vector<std::filesystem::path>& meshes) {
  if (meshes.empty()) throw InputError("no occluder mesh given (--mesh FILE)");
  std::vector<LoadedOccluder> out;
  std::map<std::string, int> seen;
  for (const auto& file : meshes) {
    auto validated = geometry::read_mesh(file);
    std::string id = file.stem().string();
    if (const int n = ++seen[id]; n > 1) id += "#" + std::to_string(n);
    LoadedOccluder l{file, {id, std::move(validated.mesh)}, validated.closed, {}};
    for (const auto& d : validated.diagnostics) l.diagnostics.push_back(d.message);
    out.push_back(std::move(l));
  }
  return out;
}

std::vector<geometry::Occluder> occluder_meshes(const std::vector<std::filesystem::path>& files,
                                                std::ostream& diagnostics) {
  std::vector<geometry::Occluder> occluders;
  for (auto& l : load_occluders(files)) {
    for (const auto& d : l.diagnostics) diagnostics << "warning: " << d << '\n';
    occluders.push_back(std::move(l.occluder));
  }
  return occluders;
}

planning::Environment environment_of(const std::vector<std::filesystem::path>& files,
                                     const std::filesystem::path& scene) {
  planning::Environment env = read_environment(files);
  if (scene.empty()) return env;
  const SceneFolder folder = read_scene_folder(scene);
  for (const auto* list : {&folder.occluders, &folder.obstacles})
    env.meshes.insert(env.meshes.end(), list->begin(), list->end());
  if (!folder.octree.empty()) {
    if (env.octree)
      throw InputError(folder.octree.string() +
                       ": only one octree (.bt) may be given (--env and --scene)");
    env.octree = read_octree(folder.octree);
  }
  return env;
}

std::vector<geometry::Occluder> occluders_of(const std::vector<std::filesystem::path>& meshes,
                                             const std::filesystem::path& scene,
                                             std::ostream& diagnostics) {
  if (!meshes.empty()) return occluder_meshes(meshes, diagnostics);
  if (scene.empty()) throw InputError("give occluders: --mesh FILE or --scene DIR");
  return read_scene_folder(scene).occluders;
}

}  // namespace sightline::apps
