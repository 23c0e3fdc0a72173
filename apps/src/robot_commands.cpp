// Robot-side subcommands: fk, check, roadmap build, roadmap info, motion.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>

#include "command_support.hpp"
#include "progress.hpp"
#include "sightline/apps/commands.hpp"
#include "sightline/apps/interrupt.hpp"
#include "sightline/apps/robot_files.hpp"
#include "sightline/apps/text_input.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::apps {
namespace {

using internal::configuration;
using internal::load_robot;
using internal::occluder_meshes;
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
    out << nlohmann::json{{"robot", robot.model.name()},
                          {"base_link", robot.model.mount().base_link},
                          {"joints", joints},
                          {"q", std::vector<double>(q.data(), q.data() + q.size())},
                          {"sensor", pose_json(X_WS)},
                          {"links", links}}
               .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
        << '\n';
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

int run_check(const CheckArguments& args, std::ostream& out, std::ostream& diagnostics) {
  const auto robot = load_robot(args.robot, diagnostics);
  const Eigen::VectorXd q = configuration(robot.model, args.q);
  planning::Environment env = read_environment(args.environment);
  if (args.unknown_occupied) treat_unknown_as_occupied(env);
  const planning::CollisionChecker checker(robot.model, std::move(env),
                                           {.allowed_pairs = robot.mount.allowed_collisions});
  const auto contact = checker.check(q);
  const double clearance = contact.collision ? 0.0 : checker.clearance(q);
  if (args.json) {
    nlohmann::json j{{"collision", contact.collision}, {"clearance", clearance}};
    j["pair"] =
        contact.collision ? nlohmann::json{contact.first, contact.second} : nlohmann::json(nullptr);
    out << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  } else if (contact.collision) {
    out << "collision: " << contact.first << " touches " << contact.second << '\n';
  } else {
    out << "free: clearance " << clearance << " m\n";
  }
  return 0;
}

}  // namespace sightline::apps

namespace sightline::apps {
namespace {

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
  return {{"nodes", p.nodes},
          {"k", p.k},
          {"neighbours", std::string(planning::to_string(p.metric))},
          {"orientation_weight", p.orientation_weight},
          {"seed", p.seed},
          {"screen", p.screen}};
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
  auto inputs = internal::robot_inputs(args.robot, robot);
  inputs.insert(inputs.end(), args.environment.begin(), args.environment.end());
  inputs.push_back(args.scene);
  internal::check_file_outputs(inputs, {args.out});
  planning::Environment env = internal::environment_of(args.environment, args.scene);
  if (args.unknown_occupied) treat_unknown_as_occupied(env);
  if (args.nodes == 0) throw InputError("--nodes must be at least 1");
  if (args.k == 0) throw InputError("--k must be at least 1");
  if (args.k >= args.nodes) {
    throw InputError("--k " + std::to_string(args.k) + " must be less than --nodes " +
                     std::to_string(args.nodes));
  }
  planning::RoadmapBuildOptions options;
  options.parameters.nodes = args.nodes;
  options.parameters.k = args.k;
  options.parameters.metric = planning::parse_neighbour_metric(args.neighbours);
  options.parameters.orientation_weight = args.orientation_weight;
  options.parameters.seed = args.seed;
  options.threads = args.threads;
  for (const auto& q : args.required)
    options.required.push_back(configuration(robot.model, q, "--require"));

  planning::NodeScreen screen;
  std::optional<geometry::OcclusionBoundary> boundary;
  if (args.screen != "none") {
    if (args.target.empty()) throw InputError("--screen " + args.screen + " needs --target X,Y,Z");
    const Eigen::Vector3d target = parse_point(args.target, "--target");
    std::ostringstream what;
    what << args.screen << " of target (" << target.x() << ", " << target.y() << ", " << target.z()
         << ")";
    options.parameters.screen = what.str();
    if (args.screen == "fov") {
      screen = planning::target_in_view(robot.model, target);
    } else if (args.screen == "visible") {
      boundary.emplace(env.meshes, std::vector<Eigen::Vector3d>{target},
                       geometry::OcclusionBoundary::Options{.cancelled = interrupted});
      screen = planning::target_seen(robot.model, *boundary, 0);
    } else {
      throw InputError("--screen '" + args.screen + "': expected fov, visible or none");
    }
  }
  options.progress = [show = args.progress, line = internal::ProgressLine(diagnostics)](
                         std::string_view stage, std::size_t done, std::size_t total) mutable {
    throw_if_interrupted();
    if (show) line.update(stage, done, total);
  };
  options.cancelled = interrupted;
  const planning::CollisionChecker checker(robot.model, env,
                                           {.allowed_pairs = robot.mount.allowed_collisions});
  const auto result = planning::build_roadmap(robot.model, checker, env, screen, options);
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
    j["time_s"] = {{"sampling", s.sampling_s},
                   {"neighbours", s.neighbours_s},
                   {"collision", s.collision_s},
                   {"total", s.total_s}};
    out << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
    return 0;
  }
  print_structure(out, s);
  out << "samples: " << s.samples << " (" << s.rejected_collision << " in collision, "
      << s.rejected_screen << " screened out); candidate edges: " << s.candidate_edges << " ("
      << s.rejected_edges << " in collision)\n"
      << "time: sampling " << s.sampling_s << " s, neighbours " << s.neighbours_s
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
    out << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
    return 0;
  }
  out << args.file.string() << ": k " << p.k << ", neighbours " << planning::to_string(p.metric)
      << ", seed " << p.seed << ", screen " << p.screen << '\n';
  print_structure(out, s);
  return 0;
}

int run_motion(const MotionArguments& args, std::ostream& out, std::ostream& diagnostics) {
  const auto robot = load_robot(args.robot, diagnostics);
  const Eigen::VectorXd qa = configuration(robot.model, args.from, "--from");
  const Eigen::VectorXd qb =
      robot.model.nearest_equivalent(qa, configuration(robot.model, args.to, "--to"));
  const Eigen::Vector3d target = parse_point(args.target, "--target");
  const std::vector<geometry::Occluder> occluders = occluder_meshes(args.meshes, diagnostics);
  const geometry::OcclusionBoundary boundary(occluders, {target}, {.cancelled = interrupted});
  const geometry::LineOfSightOracle oracle(occluders);
  planning::MotionVisibilityOptions options;
  options.evaluator = args.evaluator == "dense"
                          ? planning::MotionVisibilityOptions::Evaluator::dense
                          : planning::MotionVisibilityOptions::Evaluator::adaptive;
  options.bound = args.bound == "worst" ? planning::MotionVisibilityOptions::Bound::worst_case
                                        : planning::MotionVisibilityOptions::Bound::pose_aware;
  options.field_of_view = args.field_of_view;
  options.epsilon = args.epsilon;
  options.lambda = args.lambda;
  const auto mv =
      planning::evaluate_motion(robot.model, {&boundary, &oracle, 0, target}, qa, qb, options);
  auto kind = [](planning::VisibilityCrossing::Kind k) {
    return k == planning::VisibilityCrossing::Kind::occlusion ? "occlusion" : "field_of_view";
  };
  if (args.json) {
    nlohmann::json crossings = nlohmann::json::array();
    for (const auto& c : mv.crossings)
      crossings.push_back({{"tau", c.tau}, {"position", to_json(c.p_W)}, {"kind", kind(c.kind)}});
    out << nlohmann::json{{"crossings", crossings},
                          {"segments", internal::segments_json(mv)},
                          {"w_occ", mv.w_occ},
                          {"w_dist", mv.w_dist},
                          {"weight", mv.weight},
                          {"longest_loss", mv.longest_loss},
                          {"time_out_of_sight", mv.time_out_of_sight},
                          {"sensor_arc", mv.sensor_arc},
                          {"evaluations",
                           {{"distance", mv.distance_evaluations},
                            {"visibility", mv.visibility_evaluations},
                            {"frustum", mv.frustum_evaluations},
                            {"fk", mv.fk_evaluations}}}}
               .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
        << '\n';
    return 0;
  }
  out << "crossings: " << mv.crossings.size() << '\n';
  for (const auto& c : mv.crossings) {
    out << "  tau " << c.tau << "  " << kind(c.kind) << "  at " << c.p_W.transpose() << '\n';
  }
  out << "segments:\n";
  for (const auto& seg : mv.segments) {
    out << "  [" << seg.tau_begin << ", " << seg.tau_end << "]  " << planning::to_string(seg.label)
        << "  " << seg.arc_length << " m\n";
  }
  out << "w_occ " << mv.w_occ << " m, w_dist " << mv.w_dist << ", weight " << mv.weight
      << ", longest loss " << mv.longest_loss << " m, time out of sight " << mv.time_out_of_sight
      << " s\n"
      << "evaluations: " << mv.distance_evaluations << " distance, " << mv.visibility_evaluations
      << " visibility, " << mv.frustum_evaluations << " frustum, " << mv.fk_evaluations << " FK\n";
  return 0;
}

}  // namespace sightline::apps
