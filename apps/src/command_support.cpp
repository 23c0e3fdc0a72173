// Helpers shared by the subcommand sources.

#include "command_support.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <ostream>

#include "sightline/apps/scene_folder.hpp"
#include "sightline/apps/text_input.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::apps::internal {

LoadedRobot load_robot(const RobotArguments& args, std::ostream& diagnostics) {
  MountFile mount = read_mount_file(args.mount);
  for (const auto& p : args.packages) {
    const auto [name, dir] = parse_package(p);
    mount.packages[name] = dir;
  }
  auto model = planning::RobotModel::from_urdf_file(args.urdf, mount.mount, mount.packages);
  // A misspelt link would otherwise allow nothing, silently.
  for (std::size_t i = 0; i < mount.allowed_collisions.size(); ++i) {
    for (const auto& link :
         {mount.allowed_collisions[i].first, mount.allowed_collisions[i].second}) {
      const auto& links = model.links();
      if (std::none_of(links.begin(), links.end(), [&](const auto& l) { return l.name == link; })) {
        throw InputError(args.mount.string() + ": field 'allowed_collisions[" + std::to_string(i) +
                         "]': link '" + link + "' is not in " + args.urdf.string());
      }
    }
  }
  for (const auto& d : model.diagnostics()) diagnostics << "warning: " << d << '\n';
  return {std::move(model), std::move(mount)};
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

Eigen::VectorXd configuration(const planning::RobotModel& robot, const std::string& text,
                              const std::string& option) {
  const Eigen::VectorXd q = parse_vector(text, option);
  robot.check_configuration(q, option + " '" + text + "'");
  return q;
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

void check_file_outputs(const std::vector<std::filesystem::path>& inputs,
                        const std::vector<std::filesystem::path>& outputs) {
  check_outputs_distinct(inputs, outputs);
  for (const auto& o : outputs) check_file_output(o);
}

std::vector<std::filesystem::path> robot_inputs(const RobotArguments& args,
                                                const LoadedRobot& robot) {
  std::vector<std::filesystem::path> inputs{args.urdf, args.mount};
  const auto& meshes = robot.model.mesh_files();
  inputs.insert(inputs.end(), meshes.begin(), meshes.end());
  return inputs;
}

nlohmann::json segments_json(const planning::MotionVisibility& motion) {
  nlohmann::json segments = nlohmann::json::array();
  for (const auto& s : motion.segments) {
    segments.push_back({{"tau", {s.tau_begin, s.tau_end}},
                        {"label", planning::to_string(s.label)},
                        {"arc_length", s.arc_length}});
  }
  return segments;
}

}  // namespace sightline::apps::internal
