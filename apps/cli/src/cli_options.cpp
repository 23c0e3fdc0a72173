// Options that several subcommands share.

#include "cli_options.hpp"

#include <unistd.h>

#include <charconv>
#include <limits>
#include <string>

#include "command_registry.hpp"
#include "option_checks.hpp"
#include "plan_support.hpp"
#include "sightline/cli/interrupt.hpp"
#include "sightline/files/text_input.hpp"
#include "sightline/geometry/limits.hpp"

namespace sightline::apps::internal {

namespace {
constexpr unsigned long long kMaxNode = std::numeric_limits<std::uint32_t>::max();
// The shortest text that reads back as v (for defaults in help text).
std::string shortest(double v) {
  char text[32];
  return {text, std::to_chars(text, text + sizeof(text), v).ptr};
}
}  // namespace

bool progress_wanted() { return ::isatty(2) != 0; }

void add_scene_options(CLI::App& command, SceneOptions& o) {
  command
      .add_option("--mesh", o.meshes, "Occluder mesh (OFF, PLY, OBJ or STL); repeat for several")
      ->required();
  command.add_option("--target", o.targets, "Target point X,Y,Z [m]; repeat for several")
      ->required();
  command
      .add_option("--radius", o.radius, "Separating faces reach this far beyond the occluders [m]")
      ->check(kPositive)
      ->capture_default_str();
  command.add_flag("--caps", o.caps, "Close each shadow volume with a cap");
}

void add_robot_files(CLI::App& command, RobotArguments& robot) {
  command.add_option("--robot", robot.urdf, "Robot description (URDF)")->required();
  command.add_option("--mount", robot.mount, "Sensor mount (YAML, see the README)")->required();
  command.add_option("--package", robot.packages,
                     "Resolve package://NAME/ to DIR (NAME=DIR); repeat for several");
}

void add_robot_options(CLI::App& command, RobotArguments& robot, std::string& q) {
  add_robot_files(command, robot);
  command.add_option("--q", q, "Joint values Q1,Q2,... [rad or m], in chain order")->required();
}

void PlanExtras::apply(PlanArguments& a) const {
  if (*start_option) a.start_node = start_node;
  if (*goal_option) a.goal_node = goal_node;
  a.progress = progress_wanted();
}

void add_plan_options(CLI::App& command, PlanArguments& a, PlanExtras& x) {
  add_robot_files(command, a.robot);
  command.add_option("--roadmap", a.roadmap, "Roadmap file (sightline roadmap build)")->required();
  command.add_option("--mesh", a.meshes, "Occluder mesh; repeat for several (or --scene)");
  command.add_option("--env", a.environment,
                     "Obstacle mesh or octree (.bt): the roadmap's environment; repeat");
  command.add_option("--scene", a.scene,
                     "Scene folder (sightline scene build): occluders, obstacles, octree");
  command.add_option("--target", a.target, "Target X,Y,Z [m]")->required();
  add_choice(command, "--collision", a.collision,
             {{"fcl", planning::CollisionMethod::fcl}, {"field", planning::CollisionMethod::field}},
             "Collision checking: field (spheres against a distance field, FCL near contact) "
             "or fcl (FCL only)");
  x.start_option = command.add_option("--start-node", x.start_node, "Start at roadmap node I")
                       ->check(whole_number(0, kMaxNode));
  x.goal_option = command.add_option("--goal-node", x.goal_node, "Goal at roadmap node J")
                      ->check(whole_number(0, kMaxNode));
  command
      .add_option("--start", a.start, "Start configuration Q1,Q2,... (connected into the roadmap)")
      ->excludes(x.start_option);
  command.add_option("--goal", a.goal, "Goal configuration Q1,Q2,...")->excludes(x.goal_option);
  add_choice(command, "--planner", a.query.planner,
             "static, dynamic, shortest or constrained (exact: least cost with psi <= --psi-max)");
  command
      .add_option("--psi-max", a.query.psi_max,
                  "Dynamic and constrained: longest acceptable loss of sight [m]")
      ->check(kNonNegative)
      ->capture_default_str();
  add_choice(command, "--constrained-cost", a.query.constrained_cost,
             {{"weight", planning::PathCriterion::weight},
              {"length", planning::PathCriterion::joint_length}},
             "Constrained: minimise weight (the static planner's) or length");
  command
      .add_option("--max-labels", a.query.max_labels,
                  "Constrained: label budget (then status search_limit)")
      ->check(whole_number(1, geometry::kMaxCount))
      ->capture_default_str();
  command
      .add_option("--densify", a.query.densify.budget,
                  "Dynamic and constrained: when no path keeps psi <= --psi-max, add up to N "
                  "nodes that see the target near where sight is lost, and retry (0: off)")
      ->check(whole_number(0, geometry::kMaxCount))
      ->capture_default_str();
  command.add_option("--iterations", a.query.iterations, "Dynamic: iteration limit")
      ->check(whole_number(1, geometry::kMaxCount))
      ->capture_default_str();
  command.add_option("--lambda", a.query.weigh.motion.lambda, "Penalty mixing, in [0, 1)")
      ->check(kBelowOne)
      ->capture_default_str();
  command
      .add_option("--epsilon", a.query.weigh.motion.epsilon, "Visibility sampling parameter [m]")
      ->check(kPositive)
      ->capture_default_str();
  add_choice<bool>(command, "--fov", a.query.weigh.motion.field_of_view,
                   {{"on", true}, {"off", false}}, "Field of view: on or off");
  command.add_flag_callback(
      "--no-shortcut", [&a] { a.query.shortcut.enabled = false; },
      "Keep the planner's path as it is (no shortcuts; the thesis's behaviour)");
  command
      .add_option("--threads", a.query.weigh.threads, "Threads for edge weighting (0: all cores)")
      ->check(whole_number(0, kMaxThreads));
  command.add_option("--weights", a.weights, "Edge weights file (default: ROADMAP.weights)");
  command.add_flag("--no-cache", a.no_cache, "Neither read nor write the edge weights file");
  command.add_option("-o,--out", a.out, "Path file to write (JSON, with the timed trajectory)")
      ->required();
  command.add_option("--trajectory-csv", a.trajectory_csv,
                     "Also write the timed trajectory as CSV: t, joint positions, velocities, "
                     "label. Timed stop-at-waypoint under the URDF's velocity limits (a joint "
                     "without one is refused) and the mount file's max_acceleration (default " +
                         shortest(planning::kDefaultMaxAcceleration) + " rad/s^2)");
  command.add_option("--sample-period", a.sample_period, "Trajectory sample period [s]")
      ->check(kPositive)
      ->capture_default_str();
  command.add_flag("--json", a.json, "Print a JSON summary");
}

SceneArguments to_scene(const SceneOptions& o) {
  SceneArguments s;
  s.meshes.assign(o.meshes.begin(), o.meshes.end());
  for (const auto& t : o.targets) s.targets_W.push_back(parse_point(t, "--target"));
  s.boundary.radius = o.radius;
  s.boundary.caps = o.caps;
  s.boundary.cancelled = interrupted;
  return s;
}

}  // namespace sightline::apps::internal
