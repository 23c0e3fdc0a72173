// `sightline fk`: the sensor pose and every link pose at a configuration.

#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>

#include "cli_options.hpp"
#include "command_registry.hpp"
#include "command_support.hpp"
#include "sightline/cli/commands.hpp"
#include "sightline/files/robot_files.hpp"

namespace sightline::apps {
namespace {

using internal::configuration;
using internal::to_json;

nlohmann::json pose_json(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond r(X.linear());
  return {{"position", to_json(X.translation())},
          {"quaternion_wxyz", {r.w(), r.x(), r.y(), r.z()}}};
}

}  // namespace

int run_fk(const FkArguments& args, std::ostream& out, std::ostream& diagnostics) {
  const auto robot = load_robot(args.robot, diagnostics);
  const Eigen::VectorXd q = configuration(robot.model, args.q);
  const Eigen::Isometry3d X_WS = robot.model.sensor_pose(q);
  std::vector<Eigen::Isometry3d> X_WL(robot.model.links().size());
  robot.model.link_poses(q, X_WL);
  if (args.json) {
    nlohmann::json links = nlohmann::json::object();
    for (std::size_t k = 0; k < X_WL.size(); ++k)
      links[robot.model.links()[k].name] = pose_json(X_WL[k]);
    nlohmann::json joints = nlohmann::json::array();
    for (const auto& j : robot.model.joints()) joints.push_back(j.name);
    internal::print_json(out,
                         nlohmann::json{{"robot", robot.model.name()},
                                        {"base_link", robot.model.mount().base_link},
                                        {"joints", joints},
                                        {"q", std::vector<double>(q.data(), q.data() + q.size())},
                                        {"sensor", pose_json(X_WS)},
                                        {"links", links}});
    return 0;
  }
  auto line = [&](const std::string& name, const Eigen::Isometry3d& X) {
    const Eigen::Quaterniond r(X.linear());
    out << name << ": position " << X.translation().transpose() << "  quaternion (w x y z) "
        << r.w() << ' ' << r.x() << ' ' << r.y() << ' ' << r.z() << '\n';
  };
  line("sensor", X_WS);
  for (std::size_t k = 0; k < X_WL.size(); ++k)
    line("link " + robot.model.links()[k].name, X_WL[k]);
  return 0;
}

namespace internal {

void add_fk_command(CLI::App& app, Commands& commands) {
  auto a = std::make_shared<FkArguments>();
  auto* command =
      app.add_subcommand("fk", "Forward kinematics: the sensor pose and every link pose");
  add_robot_options(*command, a->robot, a->q);
  command->add_flag("--json", a->json, "Print JSON");
  commands.push_back({command, [a](std::ostream& out, std::ostream& diagnostics) {
                        return run_fk(*a, out, diagnostics);
                      }});
}

}  // namespace internal
}  // namespace sightline::apps
