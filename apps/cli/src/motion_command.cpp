// `sightline motion`: where one motion loses the target, and its penalties.

#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>

#include "cli_options.hpp"
#include "command_registry.hpp"
#include "command_support.hpp"
#include "option_checks.hpp"
#include "sightline/cli/commands.hpp"
#include "sightline/cli/interrupt.hpp"
#include "sightline/files/scene_inputs.hpp"
#include "sightline/files/text_input.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/planning/motion_visibility.hpp"

namespace sightline::apps {
namespace {

using internal::configuration;
using internal::to_json;

}  // namespace

int run_motion(const MotionArguments& args, std::ostream& out, std::ostream& diagnostics) {
  const auto robot = load_robot(args.robot, diagnostics);
  const Eigen::VectorXd qa = configuration(robot.model, args.from, "--from");
  const Eigen::VectorXd qb =
      robot.model.nearest_equivalent(qa, configuration(robot.model, args.to, "--to"));
  const Eigen::Vector3d target = parse_point(args.target, "--target");
  const std::vector<geometry::Occluder> occluders = occluder_meshes(args.meshes, diagnostics);
  const geometry::OcclusionBoundary boundary(occluders, {target}, {.cancelled = interrupted});
  const geometry::LineOfSightOracle oracle(occluders);
  const auto mv = planning::evaluate_motion(robot.model, {&boundary, &oracle, 0, target}, qa, qb,
                                            args.visibility);
  auto kind = [](planning::VisibilityCrossing::Kind k) {
    return k == planning::VisibilityCrossing::Kind::occlusion ? "occlusion" : "field_of_view";
  };
  if (args.json) {
    nlohmann::json crossings = nlohmann::json::array();
    for (const auto& c : mv.crossings)
      crossings.push_back({{"tau", c.tau}, {"position", to_json(c.p_W)}, {"kind", kind(c.kind)}});
    internal::print_json(out, nlohmann::json{{"crossings", crossings},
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
                                               {"fk", mv.fk_evaluations}}}});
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

namespace internal {

void add_motion_command(CLI::App& app, Commands& commands) {
  auto motion_args = std::make_shared<MotionArguments>();
  auto* command =
      app.add_subcommand("motion", "Where one motion loses sight of the target, and its penalties");
  add_robot_files(*command, motion_args->robot);
  command->add_option("--mesh", motion_args->meshes, "Occluder mesh; repeat for several")
      ->required();
  command->add_option("--target", motion_args->target, "Target X,Y,Z [m]")->required();
  command->add_option("--from", motion_args->from, "Start configuration Q1,Q2,...")->required();
  command->add_option("--to", motion_args->to, "End configuration Q1,Q2,...")->required();
  using Options = planning::MotionVisibilityOptions;
  Options& visibility = motion_args->visibility;
  add_choice<bool>(*command, "--fov", visibility.field_of_view, {{"on", true}, {"off", false}},
                   "Field of view segmentation: on or off");
  add_choice(*command, "--evaluator", visibility.evaluator,
             "adaptive (bisection), dense (ray casts over the bounds) or ideal_dense (ray casts "
             "over the true arcs, measured with FK)");
  add_choice(*command, "--bound", visibility.bound, "Displacement bound: pose or worst");
  command->add_option("--epsilon", visibility.epsilon, "Sampling parameter [m]")
      ->check(kPositive)
      ->capture_default_str();
  command->add_option("--lambda", visibility.lambda, "Penalty mixing, in [0, 1)")
      ->check(kBelowOne)
      ->capture_default_str();
  command->add_flag("--json", motion_args->json, "Print JSON");

  commands.push_back({command, [motion_args](std::ostream& out, std::ostream& diagnostics) {
                        return run_motion(*motion_args, out, diagnostics);
                      }});
}

}  // namespace internal
}  // namespace sightline::apps
