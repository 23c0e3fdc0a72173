// `sightline plan`: a path that keeps the target in sight (or the shortest), on a roadmap.

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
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
#include "sightline/planning/edge_weights.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/query.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::apps {
namespace {

using internal::Clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The static planner's weights: from the cache file when they match, else (static planner)
// computed and staged for the cache.
struct CachedWeights {
  std::optional<planning::EdgeWeights> weights;
  std::size_t weighed = 0;  // edges weighed for them by this run
  nlohmann::json cache{{"file", nullptr}, {"reused", false}, {"seconds", 0.0}};
};

CachedWeights cached_weights(const PlanArguments& args, const planning::Roadmap& roadmap,
                             const LoadedRobot& robot,
                             const std::vector<geometry::Occluder>& occluders,
                             const planning::VisibilityTarget& visibility,
                             OutputTransaction& outputs, std::ostream& diagnostics) {
  CachedWeights w;
  const auto& motion = args.query.weigh.motion;
  const auto file = internal::weights_file(args);
  const auto planner = args.query.planner;
  if (planner != planning::Planner::dynamic_visibility && !args.no_cache &&
      std::filesystem::exists(file)) {
    auto cached = planning::load_edge_weights(file);
    if (planning::weights_match(cached, roadmap, occluders, visibility.target_W, motion)) {
      w.weights = std::move(cached);
      w.cache = {{"file", file.string()}, {"reused", true}, {"seconds", 0.0}};
      return w;
    }
    diagnostics << "note: " << file.string()
                << " is for another scene, target or options; weighing again\n";
  }
  if (planner != planning::Planner::static_visibility) return w;
  const auto begin = Clock::now();
  w.weights = planning::EdgeWeights{
      planning::roadmap_digest(roadmap), visibility.target_W, motion, occluders,
      planning::weigh_edges(roadmap, robot.model, visibility,
                            internal::query_options(args, diagnostics).weigh)};
  if (!args.no_cache) {
    outputs.write_to(file, [&](const std::filesystem::path& staged) {
      planning::save_edge_weights(staged, *w.weights);
    });
  }
  w.weighed = w.weights->edges.size();
  w.cache = {{"file", args.no_cache ? nlohmann::json(nullptr) : nlohmann::json(file.string())},
             {"reused", false},
             {"seconds", seconds_since(begin)}};
  return w;
}

// The weights saved with --save-roadmap: where plan looks for a roadmap's weights by default.
std::filesystem::path saved_weights_file(const PlanArguments& args) {
  return args.save_roadmap.string() + ".weights";
}

}  // namespace

int run_plan(const PlanArguments& args, std::ostream& out, std::ostream& diagnostics) {
  const auto robot = load_robot(args.robot, diagnostics);
  planning::Environment env = environment_of(args.environment, args.scene);
  const planning::Roadmap roadmap =
      planning::load_roadmap(args.roadmap, robot.model, env, planning::SceneMatch::same);
  internal::check_file_outputs(
      internal::plan_inputs(args, robot),
      {args.out, args.no_cache ? std::filesystem::path() : internal::weights_file(args),
       args.trajectory_csv, args.save_roadmap,
       args.save_roadmap.empty() ? std::filesystem::path() : saved_weights_file(args)});
  const Eigen::Vector3d target = parse_point(args.target, "--target");
  const planning::PlanQuery query = internal::plan_query(args, roadmap, robot);
  const std::vector<geometry::Occluder> occluders =
      occluders_of(args.meshes, args.scene, diagnostics);
  const planning::CollisionChecker checker =
      scene_checker(robot.model, env, robot.mount.allowed_collisions, args.collision, args.scene);
  const geometry::OcclusionBoundary boundary(occluders, {target}, {.cancelled = interrupted});
  const geometry::LineOfSightOracle oracle(occluders);
  const planning::VisibilityTarget visibility{&boundary, &oracle, 0, target};

  OutputTransaction outputs;
  const CachedWeights w =
      cached_weights(args, roadmap, robot, occluders, visibility, outputs, diagnostics);
  planning::PlanQueryOptions options = internal::query_options(args, diagnostics);
  options.all_weights = !args.save_roadmap.empty();
  const auto begin = Clock::now();
  planning::QueryAnswer a =
      planning::answer_query(roadmap, robot.model, checker, visibility, query,
                             w.weights ? &w.weights->edges : nullptr, options);
  const double seconds = seconds_since(begin);
  internal::check_connected(args, a.connected);
  a.path.evaluated_edges += w.weighed;
  nlohmann::json extra{{"weights", w.cache},
                       {"densify",
                        {{"added_nodes", a.densify.added_nodes},
                         {"added_edges", a.densify.added_edges},
                         {"rounds", a.densify.rounds},
                         {"samples", a.densify.samples}}}};
  if (!args.save_roadmap.empty()) {
    outputs.write_to(args.save_roadmap, [&](const std::filesystem::path& staged) {
      planning::save_roadmap(staged, a.connected.roadmap);
    });
    outputs.write_to(saved_weights_file(args), [&](const std::filesystem::path& staged) {
      planning::save_edge_weights(
          staged, {planning::roadmap_digest(a.connected.roadmap), target, args.query.weigh.motion,
                   occluders, std::move(a.weights)});
    });
    extra["saved"] = {{"roadmap", args.save_roadmap.string()},
                      {"weights", saved_weights_file(args).string()},
                      {"nodes", a.connected.roadmap.nodes().size()},
                      {"edges", a.connected.roadmap.edges().size()}};
  }
  return internal::write_answer(args, robot, target, a, seconds, extra, outputs, out, diagnostics);
}

namespace internal {

void add_plan_command(CLI::App& app, Commands& commands) {
  auto a = std::make_shared<PlanArguments>();
  auto extras = std::make_shared<PlanExtras>();
  auto* command =
      app.add_subcommand("plan", "Plan a path that keeps the target in sight (or the shortest)");
  add_plan_options(*command, *a, *extras);
  command->add_option("--save-roadmap", a->save_roadmap,
                      "Also write the roadmap planned on (with the nodes --densify added and the "
                      "configuration endpoints) and its edge weights (FILE.weights, every edge)");
  commands.push_back({command, [a, extras](std::ostream& out, std::ostream& diagnostics) {
                        extras->apply(*a);
                        return run_plan(*a, out, diagnostics);
                      }});
}

}  // namespace internal
}  // namespace sightline::apps
