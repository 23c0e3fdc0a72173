#include "sightline/perception/scene_update.hpp"

#include <octomap/OcTree.h>

#include <set>
#include <utility>

namespace sightline::perception {

UpdatedScene update_scene(const SceneBefore& before, const std::vector<Scan>& scans,
                          const SceneUpdateOptions& options, const BuildProgress& progress) {
  return update_scene(before, build_scene(scans, options.build, progress), options);
}

UpdatedScene update_scene(const SceneBefore& before, BuiltScene rebuilt,
                          const SceneUpdateOptions& options) {
  UpdatedScene updated;
  std::vector<geometry::Occluder> fresh;
  std::vector<const BuiltObject*> fresh_object;
  for (const auto& o : rebuilt.objects) {
    if (o.occludes) {
      fresh.push_back(o.occluder);
      fresh_object.push_back(&o);
    } else {
      updated.obstacles.push_back(o.occluder);
    }
  }
  updated.change = compare_objects(before.occluders, fresh, options.change);
  if (before.octree && rebuilt.octree)
    compare_octrees(*before.octree, *rebuilt.octree, options.change, updated.change);
  const SceneChange& change = updated.change;

  for (const auto& id : change.unchanged) {
    for (const auto& o : before.occluders) {
      if (o.id == id) updated.occluders.push_back(o);
    }
    if (const auto m = before.methods.find(id); m != before.methods.end())
      updated.methods[id] = m->second;
  }
  for (const auto& m : change.moved) {
    updated.occluders.push_back({m.id, fresh[m.new_index].mesh});
    updated.methods[m.id] = fresh_object[m.new_index]->method;
  }
  std::set<std::string> used;
  for (const auto& o : before.occluders) used.insert(o.id);
  for (const auto& o : updated.obstacles) used.insert(o.id);
  std::size_t next = 0;
  for (const std::size_t a : change.added) {
    std::string id;
    do id = options.build.id_prefix + std::to_string(next++);
    while (used.contains(id));
    used.insert(id);
    updated.added_ids.push_back(id);
    updated.occluders.push_back({id, fresh[a].mesh});
    updated.methods[id] = fresh_object[a]->method;
  }
  for (const auto& o : rebuilt.objects) {
    if (!o.occludes) updated.methods[o.occluder.id] = o.method;
  }
  updated.rebuilt = std::move(rebuilt);  // fresh_object points into it: last
  return updated;
}

}  // namespace sightline::perception
