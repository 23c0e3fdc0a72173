// `sightline roadmap build`, `roadmap weigh` and `roadmap info`.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>

#include "cli_options.hpp"
#include "command_registry.hpp"
#include "command_support.hpp"
#include "option_checks.hpp"
#include "plan_support.hpp"
#include "progress.hpp"
#include "sightline/cli/commands.hpp"
#include "sightline/cli/interrupt.hpp"
#include "sightline/distributed/shared_weighing.hpp"
#include "sightline/distributed/shared_work.hpp"
#include "sightline/files/field_cache.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/files/scene_inputs.hpp"
#include "sightline/files/text_input.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/planning/edge_weights.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::apps {
namespace {

using internal::configuration;
using internal::to_json;

nlohmann::json stats_json(const planning::RoadmapStats& s) {
  return {{"nodes", s.nodes},
          {"edges", s.edges},
          {"components", s.components},
          {"largest_component", s.largest_component},
          {"degree",
           {{"min", s.min_degree},
            {"mean", s.mean_degree},
            {"max", s.max_degree},
            {"histogram", s.degree_histogram}}}};
}

nlohmann::json parameters_json(const planning::RoadmapParameters& p) {
  nlohmann::json j = {{"nodes", p.nodes},
                      {"k", p.k},
                      {"neighbours", std::string(planning::to_string(p.metric))},
                      {"orientation_weight", p.orientation_weight},
                      {"seed", p.seed},
                      {"screen", p.screen}};
  if (planning::is_local_rule(p.metric)) {
    j["local"] = {{"candidates", p.local.candidates},
                  {"max_arc_ratio", p.local.max_arc_ratio},
                  {"max_joint_distance", p.local.max_joint_distance},
                  {"arc_slack", p.local.arc_slack}};
  }
  return j;
}

void print_structure(std::ostream& out, const planning::RoadmapStats& s) {
  out << "nodes: " << s.nodes << ", edges: " << s.edges << ", components: " << s.components
      << " (largest " << s.largest_component << " nodes)\n"
      << "degree: min " << s.min_degree << ", mean " << std::fixed << std::setprecision(2)
      << s.mean_degree << std::defaultfloat << ", max " << s.max_degree << '\n';
}

}  // namespace

int run_roadmap_build(const RoadmapBuildArguments& args, std::ostream& out,
                      std::ostream& diagnostics) {
  const auto robot = load_robot(args.robot, diagnostics);
  auto inputs = robot_inputs(args.robot, robot);
  inputs.insert(inputs.end(), args.environment.begin(), args.environment.end());
  inputs.push_back(args.scene);
  internal::check_file_outputs(inputs, {args.out});
  planning::Environment env = environment_of(args.environment, args.scene);
  if (args.unknown_occupied) treat_unknown_as_occupied(env);
  planning::RoadmapBuildOptions options = args.build;
  const auto& p = options.parameters;
  if (p.nodes == 0) throw InputError("--nodes must be at least 1");
  if (p.k == 0) throw InputError("--k must be at least 1");
  if (p.k >= p.nodes) {
    throw InputError("--k " + std::to_string(p.k) + " must be less than --nodes " +
                     std::to_string(p.nodes));
  }
  for (const auto& q : args.required)
    options.required.push_back(configuration(robot.model, q, "--require"));

  planning::NodeScreen screen;
  if (args.screen != planning::ScreenKind::none) {
    const std::string kind(planning::to_string(args.screen));
    if (args.target.empty()) throw InputError("--screen " + kind + " needs --target X,Y,Z");
    const Eigen::Vector3d target = parse_point(args.target, "--target");
    std::ostringstream what;
    what << kind << " of target (" << target.x() << ", " << target.y() << ", " << target.z() << ")";
    options.parameters.screen = what.str();
    screen = planning::node_screen(args.screen, robot.model, env.meshes, target,
                                   {.cancelled = interrupted});
  }
  options.progress = [show = args.progress, line = internal::ProgressLine(diagnostics)](
                         std::string_view stage, std::size_t done, std::size_t total) mutable {
    throw_if_interrupted();
    if (show) line.update(stage, done, total);
  };
  options.cancelled = interrupted;
  // Under MPI every rank builds the same roadmap and the collision checks of its edges are
  // shared. Rank 0 makes the scene folder's caches (field, spheres) first; the others then
  // read them instead of writing them at the same time.
  const auto& ranks = distributed::Communicator::world();
  const auto make_checker = [&] {
    return scene_checker(robot.model, env, robot.mount.allowed_collisions, args.collision,
                         args.scene);
  };
  std::optional<planning::CollisionChecker> checker;
  if (ranks.is_root()) checker.emplace(make_checker());
  ranks.check();
  if (!ranks.is_root()) checker.emplace(make_checker());
  if (ranks.size() > 1) options.share = distributed::share_among(ranks);
  const auto result = planning::build_roadmap(robot.model, *checker, env, screen, options);
  if (!ranks.is_root()) return 0;
  planning::save_roadmap(args.out, result.roadmap);
  const auto& s = result.stats;
  if (args.json) {
    nlohmann::json j = stats_json(s);
    j["parameters"] = parameters_json(result.roadmap.parameters());
    j["output"] = args.out.string();
    j["samples"] = {{"drawn", s.samples},
                    {"in_collision", s.rejected_collision},
                    {"screened_out", s.rejected_screen}};
    j["candidate_edges"] = s.candidate_edges;
    j["rejected_edges"] = s.rejected_edges;
    if (planning::is_local_rule(result.roadmap.parameters().metric)) {
      j["rejected_nonlocal"] = s.rejected_nonlocal;
      j["bridges"] = {{"checked", s.bridge_checks}, {"kept", s.bridge_edges}};
    }
    j["time_s"] = {{"sampling", s.sampling_s},
                   {"neighbours", s.neighbours_s},
                   {"collision", s.collision_s},
                   {"total", s.total_s}};
    internal::print_json(out, j);
    return 0;
  }
  print_structure(out, s);
  out << "samples: " << s.samples << " (" << s.rejected_collision << " in collision, "
      << s.rejected_screen << " screened out); candidate edges: " << s.candidate_edges << " ("
      << s.rejected_edges << " in collision)\n";
  if (planning::is_local_rule(result.roadmap.parameters().metric)) {
    out << "local rule: " << s.rejected_nonlocal << " candidates not local; " << s.bridge_edges
        << " bridges joining components (" << s.bridge_checks << " checked)\n";
  }
  out << "time: sampling " << s.sampling_s << " s, neighbours " << s.neighbours_s
      << " s, collision " << s.collision_s << " s, total " << s.total_s << " s\nwrote "
      << args.out.string() << '\n';
  return 0;
}

int run_roadmap_info(const RoadmapInfoArguments& args, std::ostream& out) {
  const auto roadmap = planning::load_roadmap(args.file);
  const auto s = roadmap.structure();
  const auto& p = roadmap.parameters();
  if (args.json) {
    nlohmann::json j = stats_json(s);
    j["parameters"] = parameters_json(p);
    char fingerprint[17];
    std::snprintf(fingerprint, sizeof fingerprint, "%016llx",
                  static_cast<unsigned long long>(roadmap.fingerprint()));
    j["fingerprint"] = fingerprint;
    j["dof"] = roadmap.nodes().empty() ? 0 : roadmap.nodes()[0].q.size();
    internal::print_json(out, j);
    return 0;
  }
  out << args.file.string() << ": k " << p.k << ", neighbours " << planning::to_string(p.metric)
      << ", seed " << p.seed << ", screen " << p.screen << '\n';
  print_structure(out, s);
  return 0;
}

namespace {

// `roadmap weigh`: the static planner's edge weights, written where plan reads them (the
// roadmap's path + ".weights", or --weights), shared among the ranks of an MPI job (rank 0
// gathers and writes). The options mean what they mean for plan, so plan reuses the file.
int run_roadmap_weigh(const PlanArguments& args, std::ostream& out, std::ostream& diagnostics) {
  const auto& ranks = distributed::Communicator::world();
  const auto begin = internal::Clock::now();
  const auto robot = load_robot(args.robot, diagnostics);
  const planning::Environment env = environment_of(args.environment, args.scene);
  const planning::Roadmap roadmap =
      planning::load_roadmap(args.roadmap, robot.model, env, planning::SceneMatch::same);
  const std::filesystem::path file = internal::weights_file(args);
  internal::check_file_outputs(internal::plan_inputs(args, robot), {file});
  const Eigen::Vector3d target = parse_point(args.target, "--target");
  const std::vector<geometry::Occluder> occluders =
      occluders_of(args.meshes, args.scene, diagnostics);
  const geometry::OcclusionBoundary boundary(occluders, {target}, {.cancelled = interrupted});
  const geometry::LineOfSightOracle oracle(occluders);
  const planning::VisibilityTarget visibility{&boundary, &oracle, 0, target};
  const auto weigh_begin = internal::Clock::now();
  planning::EdgeWeights weights{
      planning::roadmap_digest(roadmap), target, args.query.weigh.motion, occluders,
      distributed::weigh_edges_shared(ranks, roadmap, robot.model, visibility,
                                      internal::query_options(args, diagnostics).weigh,
                                      distributed::Delivery::root_only)};
  const double weigh_s =
      std::chrono::duration<double>(internal::Clock::now() - weigh_begin).count();
  if (!ranks.is_root()) return 0;
  OutputTransaction outputs;
  outputs.write_to(file, [&](const std::filesystem::path& staged) {
    planning::save_edge_weights(staged, weights);
  });
  outputs.commit();
  const double total_s = std::chrono::duration<double>(internal::Clock::now() - begin).count();
  if (args.json) {
    internal::print_json(out, {{"weights", file.string()},
                               {"edges", weights.edges.size()},
                               {"ranks", ranks.size()},
                               {"weigh_seconds", weigh_s},
                               {"seconds", total_s}});
  } else {
    out << file.string() << ": " << weights.edges.size() << " edges weighed in " << weigh_s
        << " s on " << ranks.size() << (ranks.size() == 1 ? " process" : " ranks") << '\n';
  }
  return 0;
}

}  // namespace

namespace internal {

void add_roadmap_command(CLI::App& app, Commands& commands) {
  auto* roadmap = app.add_subcommand("roadmap", "Build or inspect a probabilistic roadmap");
  roadmap->require_subcommand(1);
  auto build_args = std::make_shared<RoadmapBuildArguments>();
  auto* build = roadmap->add_subcommand("build", "Sample, connect and save a roadmap");
  add_robot_files(*build, build_args->robot);
  build->add_option("--env", build_args->environment,
                    "Obstacle mesh or OctoMap octree (.bt); repeat for several");
  build->add_option("--scene", build_args->scene,
                    "Scene folder (sightline scene build): its objects and octree are obstacles");
  add_choice<bool>(*build, "--unknown", build_args->unknown_occupied,
                   {{"free", false}, {"occupied", true}},
                   "The octree's unknown space: free or occupied");
  add_choice(*build, "--collision", build_args->collision,
             {{"fcl", planning::CollisionMethod::fcl}, {"field", planning::CollisionMethod::field}},
             "Collision checking: field (spheres against a distance field, FCL near contact) "
             "or fcl (FCL only)");
  auto& parameters = build_args->build.parameters;
  build->add_option("--nodes", parameters.nodes, "Number of nodes")
      ->check(whole_number(0, geometry::kMaxCount))
      ->capture_default_str();
  build->add_option("--k", parameters.k, "Neighbours per node")
      ->check(whole_number(0, geometry::kMaxCount))
      ->capture_default_str();
  add_choice(*build, "--neighbours", parameters.metric,
             "Neighbour metric: local (the default: task-space neighbours, local motions, "
             "bridges between components), joint-local (joint-space neighbours, local "
             "motions, bridges), task (the thesis's), pose or joint");
  build
      ->add_option("--local-candidates", parameters.local.candidates,
                   "local, joint-local: candidates per node, as a multiple of k")
      ->check(whole_number(1, 1000))
      ->capture_default_str();
  build
      ->add_option("--max-arc-ratio", parameters.local.max_arc_ratio,
                   "local, joint-local: bound on an edge's sensor arc over its chord")
      ->check(CLI::Range(1.0, 1e6))
      ->capture_default_str();
  build
      ->add_option("--max-joint-distance", parameters.local.max_joint_distance,
                   "local, joint-local: bound on an edge's joint-space length [rad]")
      ->check(CLI::Range(1e-9, 1e6))
      ->capture_default_str();
  build
      ->add_option("--orientation-weight", parameters.orientation_weight,
                   "Pose metric weight [m/rad]")
      ->check(kNonNegative)
      ->capture_default_str();
  add_choice(*build, "--screen", build_args->screen, "Node screen: fov, visible or none");
  build->add_option("--target", build_args->target, "Target X,Y,Z for the screen [m]");
  build->add_option("--require", build_args->required,
                    "A node to add first, Q1,Q2,...; repeat for several");
  build->add_option("--seed", parameters.seed, "Random seed")
      ->check(whole_number(0, kMaxSeed))
      ->capture_default_str();
  build
      ->add_option("--threads", build_args->build.threads, "Threads for edge checks (0: all cores)")
      ->check(whole_number(0, kMaxThreads))
      ->capture_default_str();
  build->add_option("-o,--out", build_args->out, "Roadmap file to write")->required();
  build->add_flag("--json", build_args->json, "Print JSON");

  auto weigh_args = std::make_shared<PlanArguments>();
  auto* weigh = roadmap->add_subcommand(
      "weigh", "Weigh every edge for the static planner (shared among MPI ranks under mpirun)");
  add_robot_files(*weigh, weigh_args->robot);
  weigh->add_option("--roadmap", weigh_args->roadmap, "Roadmap file (sightline roadmap build)")
      ->required();
  weigh->add_option("--mesh", weigh_args->meshes, "Occluder mesh; repeat for several (or --scene)");
  weigh->add_option("--env", weigh_args->environment,
                    "Obstacle mesh or octree (.bt): the roadmap's environment; repeat");
  weigh->add_option("--scene", weigh_args->scene,
                    "Scene folder (sightline scene build): occluders, obstacles, octree");
  weigh->add_option("--target", weigh_args->target, "Target X,Y,Z [m]")->required();
  auto& motion = weigh_args->query.weigh.motion;
  weigh->add_option("--lambda", motion.lambda, "Penalty mixing, in [0, 1)")
      ->check(kBelowOne)
      ->capture_default_str();
  weigh->add_option("--epsilon", motion.epsilon, "Visibility sampling parameter [m]")
      ->check(kPositive)
      ->capture_default_str();
  add_choice<bool>(*weigh, "--fov", motion.field_of_view, {{"on", true}, {"off", false}},
                   "Field of view: on or off");
  weigh
      ->add_option("--threads", weigh_args->query.weigh.threads,
                   "Threads per process (0: all cores)")
      ->check(whole_number(0, kMaxThreads));
  weigh->add_option("-o,--weights", weigh_args->weights,
                    "Edge weights file to write (default: ROADMAP.weights, where plan looks)");
  weigh->add_flag("--json", weigh_args->json, "Print JSON");

  auto info_args = std::make_shared<RoadmapInfoArguments>();
  auto* info = roadmap->add_subcommand("info", "What a roadmap file holds");
  info->add_option("file", info_args->file, "Roadmap file")->required();
  info->add_flag("--json", info_args->json, "Print JSON");

  commands.push_back({build,
                      [build_args](std::ostream& out, std::ostream& diagnostics) {
                        build_args->progress = progress_wanted();
                        return run_roadmap_build(*build_args, out, diagnostics);
                      },
                      /*shared_among_ranks=*/true});
  commands.push_back({weigh,
                      [weigh_args](std::ostream& out, std::ostream& diagnostics) {
                        weigh_args->progress = progress_wanted();
                        return run_roadmap_weigh(*weigh_args, out, diagnostics);
                      },
                      /*shared_among_ranks=*/true});
  commands.push_back({info, [info_args](std::ostream& out, std::ostream&) {
                        return run_roadmap_info(*info_args, out);
                      }});
}

}  // namespace internal
}  // namespace sightline::apps
