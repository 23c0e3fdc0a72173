// What plan and replan share.

#include "plan_support.hpp"

#include <charconv>
#include <ostream>

#include "command_support.hpp"
#include "progress.hpp"
#include "sightline/cli/interrupt.hpp"
#include "sightline/eval/evaluation.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/planning/trajectory.hpp"

namespace sightline::apps::internal {
namespace {

// A start or goal given by node index or configuration.
planning::QueryEndpoint endpoint(const planning::Roadmap& roadmap, const LoadedRobot& robot,
                                 const std::optional<std::uint32_t>& node,
                                 const std::string& q_text, const std::string& what) {
  if (node) {
    if (*node >= roadmap.nodes().size()) {
      throw InputError("--" + what + "-node " + std::to_string(*node) + ": the roadmap has " +
                       std::to_string(roadmap.nodes().size()) + " nodes");
    }
    return *node;
  }
  if (q_text.empty()) throw InputError("give --" + what + "-node I or --" + what + " Q");
  return configuration(robot.model, q_text, "--" + what);
}

}  // namespace

std::filesystem::path weights_file(const PlanArguments& args) {
  return args.weights.empty() ? std::filesystem::path(args.roadmap.string() + ".weights")
                              : args.weights;
}

std::vector<std::filesystem::path> plan_inputs(const PlanArguments& args,
                                               const LoadedRobot& robot) {
  auto inputs = robot_inputs(args.robot, robot);
  inputs.push_back(args.roadmap);
  inputs.push_back(args.scene);
  for (const auto* list : {&args.meshes, &args.environment})
    inputs.insert(inputs.end(), list->begin(), list->end());
  return inputs;
}

planning::PlanQuery plan_query(const PlanArguments& args, const planning::Roadmap& roadmap,
                               const LoadedRobot& robot) {
  // The path will be timed: a joint without a velocity limit is refused before any work.
  (void)trajectory_options(args, robot);
  planning::PlanQuery query;
  query.start = endpoint(roadmap, robot, args.start_node, args.start, "start");
  query.goal = endpoint(roadmap, robot, args.goal_node, args.goal, "goal");
  return query;
}

planning::PlanQueryOptions query_options(const PlanArguments& args, std::ostream& diagnostics) {
  planning::PlanQueryOptions options = args.query;
  options.weigh.progress = [show = args.progress, line = ProgressLine(diagnostics)](
                               std::size_t done, std::size_t total) mutable {
    throw_if_interrupted();
    if (show) line.update("weighting edges", done, total);
  };
  options.weigh.cancelled = interrupted;
  return options;
}

void check_connected(const PlanArguments& args, const planning::ConnectedQuery& connected) {
  if (!connected.problem) return;
  const auto& p = *connected.problem;
  const bool start = p.end == planning::QueryEnd::start;
  const std::string what = start ? "start" : "goal";
  const auto& node = start ? args.start_node : args.goal_node;
  const std::string& q_text = start ? args.start : args.goal;
  if (p.kind == planning::EndpointProblem::Kind::unconnected)
    throw InputError("--" + what + " '" + q_text + "': no collision-free motion into the roadmap");
  const std::string given = node ? "-node " + std::to_string(*node) : " '" + q_text + "'";
  throw InputError("--" + what + given + " is in collision: " + p.contact.first + " touches " +
                   p.contact.second);
}

planning::TrajectoryOptions trajectory_options(const PlanArguments& args,
                                               const LoadedRobot& robot) {
  planning::TrajectoryOptions options;
  options.limits = trajectory_limits(args.robot, robot);
  options.sample_period = args.sample_period;
  return options;
}

void write_trajectory_csv(std::ostream& os, const planning::RobotModel& robot,
                          const planning::TimedTrajectory& trajectory) {
  os << 't';
  for (const auto& j : robot.joints()) os << ',' << j.name;
  for (const auto& j : robot.joints()) os << ',' << j.name << "_velocity";
  os << ",label\n";
  char text[32];
  const auto number = [&](double v) {
    os.write(text, std::to_chars(text, text + sizeof(text), v).ptr - text);
  };
  for (const auto& s : trajectory.samples) {
    number(s.t);
    for (Eigen::Index j = 0; j < s.q.size(); ++j) {
      os << ',';
      number(s.q[j]);
    }
    for (Eigen::Index j = 0; j < s.qd.size(); ++j) {
      os << ',';
      number(s.qd[j]);
    }
    os << ',' << planning::to_string(s.label) << '\n';
  }
}

int write_answer(const PlanArguments& args, const LoadedRobot& robot,
                 const Eigen::Vector3d& target_W, const planning::QueryAnswer& answer,
                 double seconds, const nlohmann::json& extra, OutputTransaction& outputs,
                 std::ostream& out, std::ostream& diagnostics) {
  const auto& roadmap = answer.connected.roadmap;
  const auto& path = answer.path;
  const std::string planner(planning::to_string(args.query.planner));
  nlohmann::json joint_names = nlohmann::json::array();
  for (const auto& j : robot.model.joints()) joint_names.push_back(j.name);
  nlohmann::json waypoints = nlohmann::json::array(), edges = nlohmann::json::array(),
                 samples = nlohmann::json::array();
  for (std::uint32_t n : path.nodes) {
    const auto& q = roadmap.nodes()[n].q;
    waypoints.push_back(std::vector<double>(q.data(), q.data() + q.size()));
  }
  for (std::size_t i = 0; i < path.motions.size(); ++i) {
    const auto& m = path.motions[i];
    edges.push_back({{"from", path.nodes[i]},
                     {"to", path.nodes[i + 1]},
                     {"w_occ", m.w_occ},
                     {"w_dist", m.w_dist},
                     {"longest_loss", m.longest_loss},
                     {"segments", segments_json(m)}});
  }
  const auto options = trajectory_options(args, robot);
  const auto configurations = planning::path_configurations(roadmap, path);
  const auto timed = planning::time_path(robot.model, configurations, path.motions, options);
  const auto quality =
      planning::path_quality(robot.model, configurations, timed, path.w_occ, path.psi);
  const auto vector = [](const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  for (const auto& s : timed.samples) {
    samples.push_back({{"t", s.t},
                       {"edge", s.motion},
                       {"tau", s.tau},
                       {"positions", vector(s.q)},
                       {"velocities", vector(s.qd)},
                       {"accelerations", vector(s.qdd)},
                       {"label", planning::to_string(s.label)}});
  }
  nlohmann::json result{{"format_version", kPathFormatVersion},
                        {"status", std::string(planning::to_string(path.status))},
                        {"planner", planner},
                        {"roadmap", args.roadmap.string()},
                        {"target", to_json(target_W)},
                        {"nodes", path.nodes},
                        {"waypoints", waypoints},
                        {"w_occ", path.w_occ},
                        {"w_dist", path.w_dist},
                        {"weight", path.weight},
                        {"psi", path.psi},
                        {"iterations", path.iterations},
                        {"evaluated_edges", path.evaluated_edges},
                        {"query_s", seconds},
                        {"quality", quality_json(quality)},
                        {"edges", edges},
                        {"trajectory",
                         {{"timing", "stop_at_waypoint"},
                          {"joint_names", joint_names},
                          {"max_velocity", options.limits.max_velocity},
                          {"max_acceleration", options.limits.max_acceleration},
                          {"sample_period", options.sample_period},
                          {"duration", timed.duration},
                          {"waypoint_times", timed.waypoint_times},
                          {"samples", samples}}}};
  for (const auto& [key, value] : extra.items()) result[key] = value;
  outputs.write(args.out, [&](std::ostream& os) { internal::print_json(os, result); });
  if (!args.trajectory_csv.empty()) {
    outputs.write(args.trajectory_csv,
                  [&](std::ostream& os) { write_trajectory_csv(os, robot.model, timed); });
  }
  outputs.commit();
  if (args.json) {
    result.erase("trajectory");
    result.erase("edges");
    internal::print_json(out, result);
  } else {
    out << planner << ": " << planning::to_string(path.status) << ", " << path.nodes.size()
        << " nodes, w_occ " << path.w_occ << " m, w_dist " << path.w_dist << ", psi " << path.psi
        << " m, " << path.evaluated_edges << " edges evaluated, " << seconds << " s\n"
        << "quality: joint length " << quality.joint_length << " rad, sensor path "
        << quality.sensor_length << " m (";
    if (quality.sensor_ratio) {
      out << *quality.sensor_ratio << " x the straight line";
    } else {
      out << "returns to its start";
    }
    out << "), duration " << quality.duration << " s (" << quality.time_out_of_sight
        << " s out of sight)\nwrote " << args.out.string() << '\n';
    if (!args.trajectory_csv.empty()) out << "wrote " << args.trajectory_csv.string() << '\n';
  }
  // An answer, not an error: the path file says so too; one line for whoever reads the terminal.
  if (path.status == planning::PlanStatus::infeasible ||
      (path.status == planning::PlanStatus::search_limit && path.nodes.empty())) {
    diagnostics << "sightline: no path: "
                << (path.status == planning::PlanStatus::infeasible
                        ? "no path of the roadmap keeps every loss of sight within --psi-max"
                        : "the constrained search's label budget ran out before finding a path")
                << " (wrote " << args.out.string() << ")\n";
    return 1;
  }
  if (path.status != planning::PlanStatus::no_path) return 0;
  diagnostics
      << "sightline: no path: start and goal are in different components of the roadmap (wrote "
      << args.out.string() << ")\n";
  return 1;
}

}  // namespace sightline::apps::internal
