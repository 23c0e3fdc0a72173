// `sightline check`: whether a configuration collides, and with what.

#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>

#include "cli_options.hpp"
#include "command_registry.hpp"
#include "command_support.hpp"
#include "option_checks.hpp"
#include "sightline/cli/commands.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/planning/collision.hpp"

namespace sightline::apps {
namespace {

using internal::configuration;
using internal::to_json;

}  // namespace

int run_check(const CheckArguments& args, std::ostream& out, std::ostream& diagnostics) {
  const auto robot = load_robot(args.robot, diagnostics);
  const Eigen::VectorXd q = configuration(robot.model, args.q);
  planning::Environment env = read_environment(args.environment);
  if (args.unknown_occupied) treat_unknown_as_occupied(env);
  const planning::CollisionChecker checker(
      robot.model, std::move(env),
      {.allowed_pairs = robot.mount.allowed_collisions, .method = args.collision});
  const auto contact = checker.check(q);
  const double clearance = contact.collision ? 0.0 : checker.clearance(q);
  if (args.json) {
    nlohmann::json j{{"collision", contact.collision}, {"clearance", clearance}};
    j["pair"] =
        contact.collision ? nlohmann::json{contact.first, contact.second} : nlohmann::json(nullptr);
    internal::print_json(out, j);
  } else if (contact.collision) {
    out << "collision: " << contact.first << " touches " << contact.second << '\n';
  } else {
    out << "free: clearance " << clearance << " m\n";
  }
  return 0;
}

namespace internal {

void add_check_command(CLI::App& app, Commands& commands) {
  auto a = std::make_shared<CheckArguments>();
  auto* command = app.add_subcommand("check", "Collision check of one configuration");
  add_robot_options(*command, a->robot, a->q);
  command->add_option(
      "--env", a->environment,
      "Obstacle mesh (OFF, PLY, OBJ, STL) or OctoMap octree (.bt); repeat for several");
  add_choice<bool>(*command, "--unknown", a->unknown_occupied,
                   {{"free", false}, {"occupied", true}},
                   "The octree's unknown space inside its bounds: free or occupied");
  add_choice(*command, "--collision", a->collision,
             {{"fcl", planning::CollisionMethod::fcl}, {"field", planning::CollisionMethod::field}},
             "Collision checking: field (spheres against a distance field, FCL near contact) "
             "or fcl (FCL only)");
  command->add_flag("--json", a->json, "Print JSON");
  commands.push_back({command, [a](std::ostream& out, std::ostream& diagnostics) {
                        return run_check(*a, out, diagnostics);
                      }});
}

}  // namespace internal
}  // namespace sightline::apps
