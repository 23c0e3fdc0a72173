// Planning subcommands: plan, replan.

#include <chrono>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>

#include "cli_options.hpp"
#include "command_registry.hpp"
#include "command_support.hpp"
#include "option_checks.hpp"
#include "progress.hpp"
#include "sightline/cli/commands.hpp"
#include "sightline/cli/interrupt.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/files/text_input.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/planning/edge_weights.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/replanning.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::apps {
namespace {

using internal::configuration;
using internal::to_json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

planning::MotionVisibilityOptions motion_options(const PlanArguments& args) {
  planning::MotionVisibilityOptions motion;
  motion.lambda = args.lambda;
  motion.epsilon = args.epsilon;
  motion.field_of_view = args.field_of_view;
  return motion;
}

planning::WeighOptions weigh_options(const PlanArguments& args, std::ostream& diagnostics) {
  planning::WeighOptions options;
  options.motion = motion_options(args);
  options.threads = args.threads;
  options.progress = [show = args.progress, line = internal::ProgressLine(diagnostics)](
                         std::size_t done, std::size_t total) mutable {
    throw_if_interrupted();
    if (show) line.update("weighting edges", done, total);
  };
  options.cancelled = interrupted;
  return options;
}

std::filesystem::path weights_file(const PlanArguments& args) {
  return args.weights.empty() ? std::filesystem::path(args.roadmap.string() + ".weights")
                              : args.weights;
}

// The files plan and replan read (the weights file aside).
std::vector<std::filesystem::path> plan_inputs(const PlanArguments& args,
                                               const LoadedRobot& robot) {
  auto inputs = robot_inputs(args.robot, robot);
  inputs.push_back(args.roadmap);
  inputs.push_back(args.scene);
  for (const auto* list : {&args.meshes, &args.environment})
    inputs.insert(inputs.end(), list->begin(), list->end());
  return inputs;
}

// Refuses a start or goal that names no node of the roadmap or no valid configuration (before
// any edge is weighed).
void check_endpoint(const planning::Roadmap& roadmap, const LoadedRobot& robot,
                    const std::optional<std::uint32_t>& node, const std::string& q_text,
                    const std::string& what) {
  if (node) {
    if (*node >= roadmap.nodes().size()) {
      throw InputError("--" + what + "-node " + std::to_string(*node) + ": the roadmap has " +
                       std::to_string(roadmap.nodes().size()) + " nodes");
    }
    return;
  }
  if (q_text.empty()) throw InputError("give --" + what + "-node I or --" + what + " Q");
  (void)configuration(robot.model, q_text, "--" + what);
}

void check_query(const PlanArguments& args, const planning::Roadmap& roadmap,
                 const LoadedRobot& robot) {
  check_endpoint(roadmap, robot, args.start_node, args.start, "start");
  check_endpoint(roadmap, robot, args.goal_node, args.goal, "goal");
}

// A node index, or a configuration connected into the roadmap as a new node.
std::uint32_t query_node(planning::Roadmap& roadmap, const LoadedRobot& robot,
                         const planning::CollisionChecker& checker,
                         const std::optional<std::uint32_t>& node, const std::string& q_text,
                         const std::string& what) {
  check_endpoint(roadmap, robot, node, q_text, what);
  // A node too is checked in the scene now: after a change it may collide (an isolated node).
  const Eigen::VectorXd q =
      node ? roadmap.nodes()[*node].q : configuration(robot.model, q_text, "--" + what);
  const auto contact = checker.check(q);
  if (contact.collision) {
    const std::string given = node ? "-node " + std::to_string(*node) : " '" + q_text + "'";
    throw InputError("--" + what + given + " is in collision: " + contact.first + " touches " +
                     contact.second);
  }
  if (node) return *node;
  const auto connections = planning::connect_configuration(
      roadmap, robot.model, checker, q, std::max<std::size_t>(roadmap.parameters().k, 1));
  if (connections.empty())
    throw InputError("--" + what + " '" + q_text + "': no collision-free motion into the roadmap");
  roadmap = planning::with_node(roadmap, robot.model, q, connections);
  return static_cast<std::uint32_t>(roadmap.nodes().size() - 1);
}

const char* label_at(const planning::MotionVisibility& motion, double tau) {
  for (const auto& s : motion.segments) {
    if (tau <= s.tau_end) return planning::to_string(s.label);
  }
  return motion.segments.empty() ? "visible" : planning::to_string(motion.segments.back().label);
}

// What plan and replan share once the scene is known.
struct Query {
  const PlanArguments& args;
  const LoadedRobot& robot;
  const planning::CollisionChecker& checker;  // the obstacles now
  const planning::VisibilityTarget& visibility;
  std::ostream& diagnostics;
};

struct Answer {
  planning::Roadmap roadmap;  // with the start and goal connected
  planning::PlannedPath path;
  double seconds = 0.0;
};

// Connects start and goal, extends the weights (if any) to the new edges, and plans.
Answer answer(const Query& query, planning::Roadmap roadmap,
              std::vector<planning::MotionVisibility>* weights) {
  const auto& args = query.args;
  const auto begin = Clock::now();
  const std::uint32_t start =
      query_node(roadmap, query.robot, query.checker, args.start_node, args.start, "start");
  const std::uint32_t goal =
      query_node(roadmap, query.robot, query.checker, args.goal_node, args.goal, "goal");
  const planning::WeighOptions options = weigh_options(args, query.diagnostics);
  std::size_t evaluated = 0;  // edges whose visibility this call evaluated
  if (weights && weights->size() < roadmap.edges().size()) {
    std::vector<std::uint32_t> added;
    for (auto e = static_cast<std::uint32_t>(weights->size()); e < roadmap.edges().size(); ++e)
      added.push_back(e);
    planning::WeighOptions quiet = options;
    quiet.progress = nullptr;
    for (auto& m :
         planning::weigh_edges(roadmap, query.robot.model, query.visibility, quiet, added)) {
      weights->push_back(std::move(m));
    }
    evaluated = added.size();
  }
  Answer a;
  a.path.evaluated_edges = evaluated;
  if (args.planner == "dynamic") {
    a.path = planning::dynamic_plan(roadmap, query.robot.model, query.visibility, start, goal,
                                    {.motion = options.motion,
                                     .psi_max = args.psi_max,
                                     .iterations = args.iterations,
                                     .cancelled = interrupted});
  } else if (args.planner == "static") {
    a.path = planning::static_plan(roadmap, *weights, start, goal, planning::PathCriterion::weight);
    a.path.evaluated_edges = evaluated;
  } else if (args.planner == "shortest") {
    if (weights) {
      a.path = planning::static_plan(roadmap, *weights, start, goal,
                                     planning::PathCriterion::joint_length);
      a.path.evaluated_edges = evaluated;
    } else {
      a.path = planning::shortest_plan(roadmap, query.robot.model, query.visibility, start, goal,
                                       options);
    }
  } else {
    throw InputError("--planner '" + args.planner + "': expected static, dynamic or shortest");
  }
  a.seconds = seconds_since(begin);
  a.roadmap = std::move(roadmap);
  return a;
}

// Writes the path file with the other staged outputs and prints the summary; returns the exit
// code.
int write_answer(const Query& query, const Answer& a, nlohmann::json extra,
                 OutputTransaction& outputs, std::ostream& out, std::ostream& diagnostics) {
  const auto& args = query.args;
  const auto& robot = query.robot.model;
  const auto& path = a.path;
  nlohmann::json joint_names = nlohmann::json::array();
  for (const auto& j : robot.joints()) joint_names.push_back(j.name);
  nlohmann::json waypoints = nlohmann::json::array(), edges = nlohmann::json::array(),
                 samples = nlohmann::json::array();
  for (std::uint32_t n : path.nodes) {
    const auto& q = a.roadmap.nodes()[n].q;
    waypoints.push_back(std::vector<double>(q.data(), q.data() + q.size()));
  }
  constexpr double kStep = 0.01;  // [rad or m] largest joint change between trajectory samples
  for (std::size_t i = 0; i < path.motions.size(); ++i) {
    const auto& m = path.motions[i];
    edges.push_back({{"from", path.nodes[i]},
                     {"to", path.nodes[i + 1]},
                     {"w_occ", m.w_occ},
                     {"w_dist", m.w_dist},
                     {"longest_loss", m.longest_loss},
                     {"segments", internal::segments_json(m)}});
    const auto& qa = a.roadmap.nodes()[path.nodes[i]].q;
    const Eigen::VectorXd qb = robot.nearest_equivalent(qa, a.roadmap.nodes()[path.nodes[i + 1]].q);
    const auto steps =
        std::max<long>(1, static_cast<long>(std::ceil((qb - qa).cwiseAbs().maxCoeff() / kStep)));
    for (long k = i == 0 ? 0 : 1; k <= steps; ++k) {
      const double tau = static_cast<double>(k) / static_cast<double>(steps);
      const Eigen::VectorXd q = (1 - tau) * qa + tau * qb;
      samples.push_back({{"edge", i},
                         {"tau", tau},
                         {"positions", std::vector<double>(q.data(), q.data() + q.size())},
                         {"label", label_at(m, tau)}});
    }
  }
  nlohmann::json result{
      {"status", std::string(planning::to_string(path.status))},
      {"planner", args.planner},
      {"roadmap", args.roadmap.string()},
      {"target", to_json(query.visibility.target_W)},
      {"nodes", path.nodes},
      {"waypoints", waypoints},
      {"w_occ", path.w_occ},
      {"w_dist", path.w_dist},
      {"weight", path.weight},
      {"psi", path.psi},
      {"iterations", path.iterations},
      {"evaluated_edges", path.evaluated_edges},
      {"query_s", a.seconds},
      {"edges", edges},
      {"trajectory", {{"joint_names", joint_names}, {"max_step", kStep}, {"samples", samples}}}};
  for (auto& [key, value] : extra.items()) result[key] = value;
  outputs.write(args.out, [&](std::ostream& os) {
    os << result.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  });
  outputs.commit();
  if (args.json) {
    result.erase("trajectory");
    result.erase("edges");
    out << result.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  } else {
    out << args.planner << ": " << planning::to_string(path.status) << ", " << path.nodes.size()
        << " nodes, w_occ " << path.w_occ << " m, w_dist " << path.w_dist << ", psi " << path.psi
        << " m, " << path.evaluated_edges << " edges evaluated, " << a.seconds << " s\nwrote "
        << args.out.string() << '\n';
  }
  if (path.status != planning::PlanStatus::no_path) return 0;
  // An answer, not an error: the path file says so too; one line for whoever reads the terminal.
  diagnostics
      << "sightline: no path: start and goal are in different components of the roadmap (wrote "
      << args.out.string() << ")\n";
  return 1;
}

}  // namespace

int run_plan(const PlanArguments& args, std::ostream& out, std::ostream& diagnostics) {
  const auto robot = load_robot(args.robot, diagnostics);
  const planning::Environment env = environment_of(args.environment, args.scene);
  const planning::Roadmap roadmap =
      planning::load_roadmap(args.roadmap, robot.model, env, planning::SceneMatch::same);
  internal::check_file_outputs(
      plan_inputs(args, robot),
      {args.out, args.no_cache ? std::filesystem::path() : weights_file(args)});
  const Eigen::Vector3d target = parse_point(args.target, "--target");
  check_query(args, roadmap, robot);
  const std::vector<geometry::Occluder> occluders =
      occluders_of(args.meshes, args.scene, diagnostics);
  const planning::CollisionChecker checker(robot.model, env,
                                           {.allowed_pairs = robot.mount.allowed_collisions});
  const geometry::OcclusionBoundary boundary(occluders, {target}, {.cancelled = interrupted});
  const geometry::LineOfSightOracle oracle(occluders);
  const planning::VisibilityTarget visibility{&boundary, &oracle, 0, target};
  const Query query{args, robot, checker, visibility, diagnostics};

  // The static planner's weights: from the cache when they match, else computed (and cached).
  OutputTransaction outputs;
  std::optional<planning::EdgeWeights> weights;
  nlohmann::json cache{{"file", nullptr}, {"reused", false}, {"seconds", 0.0}};
  const auto file = weights_file(args);
  if (args.planner != "dynamic" && !args.no_cache && std::filesystem::exists(file)) {
    auto cached = planning::load_edge_weights(file);
    if (planning::weights_match(cached, roadmap, occluders, target, motion_options(args))) {
      weights = std::move(cached);
      cache = {{"file", file.string()}, {"reused", true}, {"seconds", 0.0}};
    } else {
      diagnostics << "note: " << file.string()
                  << " is for another scene, target or options; weighing again\n";
    }
  }
  if (args.planner == "static" && !weights) {
    const auto begin = Clock::now();
    weights = planning::EdgeWeights{
        planning::roadmap_digest(roadmap), target, motion_options(args), occluders,
        planning::weigh_edges(roadmap, robot.model, visibility, weigh_options(args, diagnostics))};
    if (!args.no_cache) {
      outputs.write_to(file, [&](const std::filesystem::path& staged) {
        planning::save_edge_weights(staged, *weights);
      });
    }
    cache = {{"file", args.no_cache ? nlohmann::json(nullptr) : nlohmann::json(file.string())},
             {"reused", false},
             {"seconds", seconds_since(begin)}};
  }
  const std::size_t weighed_now =
      weights && !cache["reused"].get<bool>() ? weights->edges.size() : 0;
  Answer a = answer(query, roadmap, weights ? &weights->edges : nullptr);
  a.path.evaluated_edges += weighed_now;
  return write_answer(query, a, {{"weights", cache}}, outputs, out, diagnostics);
}

int run_replan(const ReplanArguments& args, std::ostream& out, std::ostream& diagnostics) {
  const PlanArguments& plan = args.plan;
  const auto robot = load_robot(plan.robot, diagnostics);
  auto inputs = plan_inputs(plan, robot);
  inputs.push_back(weights_file(plan));
  inputs.insert(inputs.end(), args.changed_obstacles.begin(), args.changed_obstacles.end());
  internal::check_file_outputs(inputs,
                               {plan.out, args.save_roadmap.value_or(std::filesystem::path()),
                                args.save_weights.value_or(std::filesystem::path())});
  const planning::Environment env = environment_of(plan.environment, plan.scene);
  // For this robot; the obstacles of the scene now that it was not checked against are checked
  // below.
  const planning::Roadmap before = planning::load_roadmap(plan.roadmap, robot.model);
  const auto file = weights_file(plan);
  if (!std::filesystem::exists(file)) {
    throw InputError(file.string() +
                     ": no such file; replan needs the edge weights of the scene before the change "
                     "(run sightline plan --planner static first)");
  }
  const planning::EdgeWeights weights = planning::load_edge_weights(file);
  const Eigen::Vector3d target = parse_point(plan.target, "--target");
  check_query(plan, before, robot);
  if (target != weights.target_W) {
    throw InputError("--target differs from the target of " + file.string() +
                     "; plan from scratch for a new target");
  }
  const std::vector<geometry::Occluder> after = occluders_of(plan.meshes, plan.scene, diagnostics);

  // The boundary of the scene before, updated in place: only changed occluders are rebuilt.
  auto begin = Clock::now();
  geometry::OcclusionBoundary boundary(weights.occluders, {target}, {.cancelled = interrupted});
  const planning::OccluderChanges changes = planning::compare_occluders(weights.occluders, after);
  const std::size_t rebuilt = planning::apply_changes(boundary, changes, after);
  const double boundary_s = seconds_since(begin);

  // Obstacles that appeared or moved: the obstacles now that the roadmap was not checked against
  // (whether or not they are named), the changed occluders and the --changed-obstacle meshes.
  planning::Environment changed_env = planning::unchecked_obstacles(before, env);
  for (const auto& o : planning::changed_occluders(weights.occluders, after, changes)) {
    if (o.id.rfind("after:", 0) == 0) changed_env.meshes.push_back(o);
  }
  if (!args.changed_obstacles.empty()) {
    for (auto& o : occluder_meshes(args.changed_obstacles, diagnostics))
      changed_env.meshes.push_back(std::move(o));
  }
  std::unique_ptr<planning::CollisionChecker> obstacles;
  if (!changed_env.meshes.empty() || changed_env.octree) {
    planning::CollisionChecker::Options options;
    options.allowed_pairs = robot.mount.allowed_collisions;
    options.self_collision = false;
    obstacles = std::make_unique<planning::CollisionChecker>(robot.model, changed_env, options);
  }
  planning::SceneUpdate update =
      planning::update_for_scene_change(before, weights, robot.model, after, boundary,
                                        obstacles.get(), weigh_options(plan, diagnostics));
  // The updated roadmap records what it is now checked against: every obstacle of the scene now.
  update.roadmap = planning::rechecked(update.roadmap, env, changed_env);
  planning::check_scene(update.roadmap, robot.model, env, planning::SceneMatch::same,
                        plan.roadmap.string());
  update.weights.roadmap_digest = planning::roadmap_digest(update.roadmap);
  OutputTransaction outputs;
  if (args.save_roadmap) {
    outputs.write_to(*args.save_roadmap, [&](const std::filesystem::path& staged) {
      planning::save_roadmap(staged, update.roadmap);
    });
  }
  if (args.save_weights) {
    outputs.write_to(*args.save_weights, [&](const std::filesystem::path& staged) {
      planning::save_edge_weights(staged, update.weights);
    });
  }

  const auto& s = update.stats;
  const std::size_t components = boundary.components().size();
  const nlohmann::json report{{"occluders",
                               {{"added", changes.added},
                                {"moved", changes.moved},
                                {"removed", changes.removed},
                                {"unchanged", changes.unchanged}}},
                              {"boundary",
                               {{"components_rebuilt", rebuilt},
                                {"components_reused", components - rebuilt},
                                {"seconds", boundary_s}}},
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
  if (!plan.json) {
    out << "scene change: " << changes.added.size() << " occluders added, " << changes.moved.size()
        << " moved, " << changes.removed.size() << " removed, " << changes.unchanged.size()
        << " unchanged\n"
        << "boundary: " << rebuilt << " components rebuilt, " << components - rebuilt << " reused ("
        << boundary_s << " s)\nroadmap: " << s.edges_invalidated << " of " << s.edges_before
        << " edges now collide (" << s.nodes_isolated
        << " nodes isolated)\nweights: " << s.edges_reweighed << " edges re-weighed, "
        << s.edges_reused << " reused (screen " << s.screen_s << " s, weighing " << s.weigh_s
        << " s)\n";
  }

  const planning::CollisionChecker checker(robot.model, env,
                                           {.allowed_pairs = robot.mount.allowed_collisions});
  const geometry::LineOfSightOracle oracle(after);
  const planning::VisibilityTarget visibility{&boundary, &oracle, 0, target};
  const Query query{plan, robot, checker, visibility, diagnostics};
  Answer a = answer(query, update.roadmap, &update.weights.edges);
  if (plan.planner != "dynamic") a.path.evaluated_edges += s.edges_reweighed;
  return write_answer(query, a, {{"replan", report}}, outputs, out, diagnostics);
}

namespace internal {

void add_plan_command(CLI::App& app, Commands& commands) {
  auto a = std::make_shared<PlanArguments>();
  auto extras = std::make_shared<PlanExtras>();
  auto* command =
      app.add_subcommand("plan", "Plan a path that keeps the target in sight (or the shortest)");
  add_plan_options(*command, *a, *extras);
  commands.push_back({command, [a, extras](std::ostream& out, std::ostream& diagnostics) {
                        extras->apply(*a);
                        return run_plan(*a, out, diagnostics);
                      }});
}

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
