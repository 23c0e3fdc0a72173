// Helpers shared by the subcommand sources.

#include "command_support.hpp"

#include <ostream>

#include "sightline/apps/text_input.hpp"

namespace sightline::apps::internal {

LoadedRobot load_robot(const RobotArguments& args, std::ostream& diagnostics) {
  MountFile mount = read_mount_file(args.mount);
  for (const auto& p : args.packages) {
    const auto [name, dir] = parse_package(p);
    mount.packages[name] = dir;
  }
  auto model = planning::RobotModel::from_urdf_file(args.urdf, mount.mount, mount.packages);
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

Eigen::VectorXd configuration(const planning::RobotModel& robot, const std::string& text, const std::string& option) {
  const Eigen::VectorXd q = parse_vector(text, option);
  robot.check_configuration(q, option + " '" + text + "'");
  return q;
}

nlohmann::json segments_json(const planning::MotionVisibility& motion) {
  nlohmann::json segments = nlohmann::json::array();
  for (const auto& s : motion.segments) {
    segments.push_back(
        {{"tau", {s.tau_begin, s.tau_end}}, {"label", planning::to_string(s.label)}, {"arc_length", s.arc_length}});
  }
  return segments;
}

}  // namespace sightline::apps::internal
