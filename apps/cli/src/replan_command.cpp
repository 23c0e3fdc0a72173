// `sightline replan`: the same query after the scene changed, re-using what the change did not
// reach.

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>

#include "cli_options.hpp"
#include "command_registry.hpp"
#include "command_support.hpp"
#include "plan_support.hpp"
#include "sightline/cli/commands.hpp"
#include "sightline/cli/interrupt.hpp"
#include "sightline/files/field_cache.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/files/scene_inputs.hpp"
#include "sightline/files/text_input.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/planning/edge_weights.hpp"
#include "sightline/planning/query.hpp"
#include "sightline/planning/replanning.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::apps {
namespace {

using internal::Clock;

nlohmann::json report_json(const planning::ReplanResult& r) {
  const auto& s = r.update.stats;
  const std::size_t components = r.boundary.components().size();
  return {{"occluders",
           {{"added", r.changes.added},
            {"moved", r.changes.moved},
            {"removed", r.changes.removed},
            {"unchanged", r.changes.unchanged}}},
          {"boundary",
           {{"components_rebuilt", r.components_rebuilt},
            {"components_reused", components - r.components_rebuilt},
            {"seconds", r.boundary_s}}},
          {"roadmap",
           {{"edges_before", s.edges_before},
            {"edges_invalidated", s.edges_invalidated},
            {"nodes_isolated", s.nodes_isolated},
            {"seconds", s.collision_s}}},
          {"weights",
           {{"reweighed", s.edges_reweighed},
            {"reused", s.edges_reused},
            {"screen_seconds", s.screen_s},
            {"weigh_seconds", s.weigh_s}}}};
}

void print_report(std::ostream& out, const planning::ReplanResult& r) {
  const auto& s = r.update.stats;
  const auto& c = r.changes;
  const std::size_t reused = r.boundary.components().size() - r.components_rebuilt;
  out << "scene change: " << c.added.size() << " occluders added, " << c.moved.size() << " moved, "
      << c.removed.size() << " removed, " << c.unchanged.size() << " unchanged\n"
      << "boundary: " << r.components_rebuilt << " components rebuilt, " << reused << " reused ("
      << r.boundary_s << " s)\nroadmap: " << s.edges_invalidated << " of " << s.edges_before
      << " edges now collide (" << s.nodes_isolated
      << " nodes isolated)\nweights: " << s.edges_reweighed << " edges re-weighed, "
      << s.edges_reused << " reused (screen " << s.screen_s << " s, weighing " << s.weigh_s
      << " s)\n";
}

}  // namespace

int run_replan(const ReplanArguments& args, std::ostream& out, std::ostream& diagnostics) {
  const PlanArguments& plan = args.plan;
  const auto robot = load_robot(plan.robot, diagnostics);
  const auto file = internal::weights_file(plan);
  auto inputs = internal::plan_inputs(plan, robot);
  inputs.push_back(file);
  inputs.insert(inputs.end(), args.changed_obstacles.begin(), args.changed_obstacles.end());
  internal::check_file_outputs(
      inputs, {plan.out, args.save_roadmap.value_or(std::filesystem::path()),
               args.save_weights.value_or(std::filesystem::path()), plan.trajectory_csv});
  planning::Environment env = environment_of(plan.environment, plan.scene);
  // For this robot; the obstacles of the scene now that it was not checked against are checked
  // by replan_after_change.
  const planning::Roadmap before = planning::load_roadmap(plan.roadmap, robot.model);
  if (!std::filesystem::exists(file)) {
    throw InputError(file.string() +
                     ": no such file; replan needs the edge weights of the scene before the change "
                     "(run sightline plan --planner static first)");
  }
  const planning::EdgeWeights weights = planning::load_edge_weights(file);
  if (weights.version != planning::kEdgeWeightsVersion) {
    throw InputError(file.string() + ": edge weights of an older sightline (format version " +
                     std::to_string(weights.version) +
                     "), computed by an older evaluator; weigh them again with sightline plan "
                     "--planner static");
  }
  const Eigen::Vector3d target = parse_point(plan.target, "--target");
  const planning::PlanQuery query = internal::plan_query(plan, before, robot);
  if (target != weights.target_W) {
    throw InputError("--target differs from the target of " + file.string() +
                     "; plan from scratch for a new target");
  }
  const std::vector<geometry::Occluder> after = occluders_of(plan.meshes, plan.scene, diagnostics);
  const std::vector<geometry::Occluder> changed_obstacles =
      args.changed_obstacles.empty() ? std::vector<geometry::Occluder>{}
                                     : occluder_meshes(args.changed_obstacles, diagnostics);

  const planning::ReplanResult r =
      planning::replan_after_change(before, weights, robot.model, env, after, changed_obstacles,
                                    {.weigh = internal::query_options(plan, diagnostics).weigh,
                                     .boundary = {.cancelled = interrupted},
                                     .collision = {.allowed_pairs = robot.mount.allowed_collisions},
                                     .source = plan.roadmap.string()});
  OutputTransaction outputs;
  if (args.save_roadmap) {
    outputs.write_to(*args.save_roadmap, [&](const std::filesystem::path& staged) {
      planning::save_roadmap(staged, r.update.roadmap);
    });
  }
  if (args.save_weights) {
    outputs.write_to(*args.save_weights, [&](const std::filesystem::path& staged) {
      planning::save_edge_weights(staged, r.update.weights);
    });
  }
  if (!plan.json) print_report(out, r);

  const planning::CollisionChecker checker =
      scene_checker(robot.model, env, robot.mount.allowed_collisions, plan.collision, plan.scene);
  const geometry::LineOfSightOracle oracle(after);
  const planning::VisibilityTarget visibility{&r.boundary, &oracle, 0, target};
  const auto begin = Clock::now();
  planning::QueryAnswer a =
      planning::answer_query(r.update.roadmap, robot.model, checker, visibility, query,
                             &r.update.weights.edges, internal::query_options(plan, diagnostics));
  const double seconds = std::chrono::duration<double>(Clock::now() - begin).count();
  internal::check_connected(plan, a.connected);
  if (plan.query.planner != planning::Planner::dynamic_visibility)
    a.path.evaluated_edges += r.update.stats.edges_reweighed;
  return internal::write_answer(plan, robot, target, a, seconds, {{"replan", report_json(r)}},
                                outputs, out, diagnostics);
}

namespace internal {

void add_replan_command(CLI::App& app, Commands& commands) {
  struct Options {
    ReplanArguments args;
    PlanExtras extras;
    std::string save_roadmap, save_weights;
  };
  auto o = std::make_shared<Options>();
  auto* command = app.add_subcommand(
      "replan", "The same query after the scene changed, re-using what the change did not reach");
  add_plan_options(*command, o->args.plan, o->extras);
  command->add_option(
      "--changed-obstacle", o->args.changed_obstacles,
      "An obstacle mesh that is new or moved (changed occluders count too); repeat for several");
  command->add_option("--save-roadmap", o->save_roadmap, "Write the updated roadmap here");
  command->add_option("--save-weights", o->save_weights, "Write the updated edge weights here");
  commands.push_back({command, [o](std::ostream& out, std::ostream& diagnostics) {
                        o->extras.apply(o->args.plan);
                        if (!o->save_roadmap.empty()) o->args.save_roadmap = o->save_roadmap;
                        if (!o->save_weights.empty()) o->args.save_weights = o->save_weights;
                        return run_replan(o->args, out, diagnostics);
                      }});
}

}  // namespace internal
}  // namespace sightline::apps
