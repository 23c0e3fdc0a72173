// The sightline command-line tool: parses arguments, runs a subcommand, and turns exceptions
// into one-line messages and exit codes (0 ok, 1 bad input, 2 usage, 3 internal error).

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "option_checks.hpp"
#include "perception_cli.hpp"
#include "sightline/apps/commands.hpp"
#include "sightline/apps/interrupt.hpp"
#include "sightline/apps/text_input.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"

namespace {

using namespace sightline;

using apps::internal::kBelowOne;
using apps::internal::kMaxSeed;
using apps::internal::kMaxThreads;
using apps::internal::kNonNegative;
using apps::internal::kPositive;
using apps::internal::whole_number;

constexpr unsigned long long kMaxNode = std::numeric_limits<std::uint32_t>::max();

// Raw option values; converted after parsing so that errors name the option.
struct SceneOptions {
  std::vector<std::string> meshes;
  std::vector<std::string> targets;
  double radius = geometry::OcclusionBoundary::Options{}.radius;
  bool caps = false;
};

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

void add_robot_files(CLI::App& command, apps::RobotArguments& robot) {
  command.add_option("--robot", robot.urdf, "Robot description (URDF)")->required();
  command.add_option("--mount", robot.mount, "Sensor mount (YAML, see the README)")->required();
  command.add_option("--package", robot.packages,
                     "Resolve package://NAME/ to DIR (NAME=DIR); repeat for several");
}

void add_robot_options(CLI::App& command, apps::RobotArguments& robot, std::string& q) {
  add_robot_files(command, robot);
  command.add_option("--q", q, "Joint values Q1,Q2,... [rad or m], in chain order")->required();
}

// Options of plan and replan parsed into other types than PlanArguments holds.
struct PlanExtras {
  CLI::Option* start_option = nullptr;
  CLI::Option* goal_option = nullptr;
  std::uint32_t start_node = 0, goal_node = 0;
  std::string fov = "on";
  void apply(apps::PlanArguments& a) const {
    if (*start_option) a.start_node = start_node;
    if (*goal_option) a.goal_node = goal_node;
    a.field_of_view = fov == "on";
    a.progress = ::isatty(2) != 0;
  }
};

void add_plan_options(CLI::App& command, apps::PlanArguments& a, PlanExtras& x) {
  add_robot_files(command, a.robot);
  command.add_option("--roadmap", a.roadmap, "Roadmap file (sightline roadmap build)")->required();
  command.add_option("--mesh", a.meshes, "Occluder mesh; repeat for several (or --scene)");
  command.add_option("--env", a.environment,
                     "Obstacle mesh or octree (.bt): the roadmap's environment; repeat");
  command.add_option("--scene", a.scene,
                     "Scene folder (sightline scene build): occluders, obstacles, octree");
  command.add_option("--target", a.target, "Target X,Y,Z [m]")->required();
  x.start_option = command.add_option("--start-node", x.start_node, "Start at roadmap node I")
                       ->check(whole_number(0, kMaxNode));
  x.goal_option = command.add_option("--goal-node", x.goal_node, "Goal at roadmap node J")
                      ->check(whole_number(0, kMaxNode));
  command
      .add_option("--start", a.start, "Start configuration Q1,Q2,... (connected into the roadmap)")
      ->excludes(x.start_option);
  command.add_option("--goal", a.goal, "Goal configuration Q1,Q2,...")->excludes(x.goal_option);
  command.add_option("--planner", a.planner, "static, dynamic or shortest")
      ->check(CLI::IsMember({"static", "dynamic", "shortest"}))
      ->capture_default_str();
  command.add_option("--psi-max", a.psi_max, "Dynamic: longest acceptable loss of sight [m]")
      ->check(kNonNegative)
      ->capture_default_str();
  command.add_option("--iterations", a.iterations, "Dynamic: iteration limit")
      ->check(whole_number(1, geometry::kMaxCount))
      ->capture_default_str();
  command.add_option("--lambda", a.lambda, "Penalty mixing, in [0, 1)")
      ->check(kBelowOne)
      ->capture_default_str();
  command.add_option("--epsilon", a.epsilon, "Visibility sampling parameter [m]")
      ->check(kPositive)
      ->capture_default_str();
  command.add_option("--fov", x.fov, "Field of view: on or off")
      ->check(CLI::IsMember({"on", "off"}));
  command.add_option("--threads", a.threads, "Threads for edge weighting (0: all cores)")
      ->check(whole_number(0, kMaxThreads));
  command.add_option("--weights", a.weights, "Edge weights file (default: ROADMAP.weights)");
  command.add_flag("--no-cache", a.no_cache, "Neither read nor write the edge weights file");
  command.add_option("-o,--out", a.out, "Path file to write (JSON)")->required();
  command.add_flag("--json", a.json, "Print a JSON summary");
}

apps::SceneArguments to_scene(const SceneOptions& o) {
  apps::SceneArguments s;
  s.meshes.assign(o.meshes.begin(), o.meshes.end());
  for (const auto& t : o.targets) s.targets_W.push_back(apps::parse_point(t, "--target"));
  s.boundary.radius = o.radius;
  s.boundary.caps = o.caps;
  s.boundary.cancelled = apps::interrupted;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  apps::install_interrupt_handlers();
  CLI::App app{"sightline: visibility-aware motion planning"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "sightline 0.1.0");

  SceneOptions boundary_scene;
  std::string boundary_out;
  bool boundary_json = false;
  auto* boundary = app.add_subcommand(
      "boundary", "Build the occlusion boundary of targets among occluder meshes");
  add_scene_options(*boundary, boundary_scene);
  boundary->add_option("--out", boundary_out,
                       "Write the boundary mesh (.ply with colours, .off, .obj, .stl)");
  boundary->add_flag("--json", boundary_json, "Print the counts as JSON");

  SceneOptions classify_scene;
  std::string classify_points, classify_out;
  bool classify_json = false;
  auto* classify = app.add_subcommand(
      "classify", "Label points visible/occluded and give their distance to the boundary");
  add_scene_options(*classify, classify_scene);
  classify->add_option("--points", classify_points, "CSV file of x,y,z rows")->required();
  classify->add_option("--out", classify_out, "Write x,y,z,visible,distance rows here (CSV)");
  classify->add_flag("--json", classify_json, "Print a JSON summary (and the rows without --out)");

  apps::FkArguments fk_args;
  auto* fk = app.add_subcommand("fk", "Forward kinematics: the sensor pose and every link pose");
  add_robot_options(*fk, fk_args.robot, fk_args.q);
  fk->add_flag("--json", fk_args.json, "Print JSON");

  apps::CheckArguments check_args;
  std::string unknown = "free";
  auto* check = app.add_subcommand("check", "Collision check of one configuration");
  add_robot_options(*check, check_args.robot, check_args.q);
  check->add_option(
      "--env", check_args.environment,
      "Obstacle mesh (OFF, PLY, OBJ, STL) or OctoMap octree (.bt); repeat for several");
  check
      ->add_option("--unknown", unknown,
                   "The octree's unknown space inside its bounds: free or occupied")
      ->check(CLI::IsMember({"free", "occupied"}))
      ->capture_default_str();
  check->add_flag("--json", check_args.json, "Print JSON");

  auto* roadmap = app.add_subcommand("roadmap", "Build or inspect a probabilistic roadmap");
  roadmap->require_subcommand(1);
  apps::RoadmapBuildArguments build_args;
  std::string build_unknown = "free";
  auto* build = roadmap->add_subcommand("build", "Sample, connect and save a roadmap");
  add_robot_files(*build, build_args.robot);
  build->add_option("--env", build_args.environment,
                    "Obstacle mesh or OctoMap octree (.bt); repeat for several");
  build->add_option("--scene", build_args.scene,
                    "Scene folder (sightline scene build): its objects and octree are obstacles");
  build->add_option("--unknown", build_unknown, "The octree's unknown space: free or occupied")
      ->check(CLI::IsMember({"free", "occupied"}));
  build->add_option("--nodes", build_args.nodes, "Number of nodes")
      ->check(whole_number(0, geometry::kMaxCount))
      ->capture_default_str();
  build->add_option("--k", build_args.k, "Neighbours per node")
      ->check(whole_number(0, geometry::kMaxCount))
      ->capture_default_str();
  build->add_option("--neighbours", build_args.neighbours, "Neighbour metric: task, pose or joint")
      ->check(CLI::IsMember({"task", "pose", "joint"}))
      ->capture_default_str();
  build
      ->add_option("--orientation-weight", build_args.orientation_weight,
                   "Pose metric weight [m/rad]")
      ->check(kNonNegative)
      ->capture_default_str();
  build->add_option("--screen", build_args.screen, "Node screen: fov, visible or none")
      ->check(CLI::IsMember({"fov", "visible", "none"}))
      ->capture_default_str();
  build->add_option("--target", build_args.target, "Target X,Y,Z for the screen [m]");
  build->add_option("--require", build_args.required,
                    "A node to add first, Q1,Q2,...; repeat for several");
  build->add_option("--seed", build_args.seed, "Random seed")
      ->check(whole_number(0, kMaxSeed))
      ->capture_default_str();
  build->add_option("--threads", build_args.threads, "Threads for edge checks (0: all cores)")
      ->check(whole_number(0, kMaxThreads))
      ->capture_default_str();
  build->add_option("-o,--out", build_args.out, "Roadmap file to write")->required();
  build->add_flag("--json", build_args.json, "Print JSON");

  apps::RoadmapInfoArguments info_args;
  auto* info = roadmap->add_subcommand("info", "What a roadmap file holds");
  info->add_option("file", info_args.file, "Roadmap file")->required();
  info->add_flag("--json", info_args.json, "Print JSON");

  apps::MotionArguments motion_args;
  std::string fov = "on";
  auto* motion =
      app.add_subcommand("motion", "Where one motion loses sight of the target, and its penalties");
  add_robot_files(*motion, motion_args.robot);
  motion->add_option("--mesh", motion_args.meshes, "Occluder mesh; repeat for several")->required();
  motion->add_option("--target", motion_args.target, "Target X,Y,Z [m]")->required();
  motion->add_option("--from", motion_args.from, "Start configuration Q1,Q2,...")->required();
  motion->add_option("--to", motion_args.to, "End configuration Q1,Q2,...")->required();
  motion->add_option("--fov", fov, "Field of view segmentation: on or off")
      ->check(CLI::IsMember({"on", "off"}));
  motion
      ->add_option("--evaluator", motion_args.evaluator,
                   "adaptive (bisection) or dense (ray casts)")
      ->check(CLI::IsMember({"adaptive", "dense"}))
      ->capture_default_str();
  motion->add_option("--bound", motion_args.bound, "Displacement bound: pose or worst")
      ->check(CLI::IsMember({"pose", "worst"}))
      ->capture_default_str();
  motion->add_option("--epsilon", motion_args.epsilon, "Sampling parameter [m]")
      ->check(kPositive)
      ->capture_default_str();
  motion->add_option("--lambda", motion_args.lambda, "Penalty mixing, in [0, 1)")
      ->check(kBelowOne)
      ->capture_default_str();
  motion->add_flag("--json", motion_args.json, "Print JSON");

  apps::PlanArguments plan_args;
  PlanExtras plan_extras;
  auto* plan =
      app.add_subcommand("plan", "Plan a path that keeps the target in sight (or the shortest)");
  add_plan_options(*plan, plan_args, plan_extras);

  apps::ReplanArguments replan_args;
  PlanExtras replan_extras;
  std::string save_roadmap, save_weights;
  auto* replan = app.add_subcommand(
      "replan", "The same query after the scene changed, re-using what the change did not reach");
  add_plan_options(*replan, replan_args.plan, replan_extras);
  replan->add_option(
      "--changed-obstacle", replan_args.changed_obstacles,
      "An obstacle mesh that is new or moved (changed occluders count too); repeat for several");
  replan->add_option("--save-roadmap", save_roadmap, "Write the updated roadmap here");
  replan->add_option("--save-weights", save_weights, "Write the updated edge weights here");

  apps::EvalArguments eval_args;
  std::size_t eval_queries = 0;
  bool no_pictures = false;
  auto* eval = app.add_subcommand(
      "eval", "Run the thesis's experiments on datasets: tables, t-tests, pictures");
  eval->add_option("dataset", eval_args.datasets,
                   "Dataset folder (with experiment.yaml); several allowed");
  eval->add_flag("--all", eval_args.all, "Every exp* dataset under --datasets");
  eval->add_option("--datasets", eval_args.datasets_root, "Where --all looks")
      ->capture_default_str();
  eval->add_option("-o,--out", eval_args.out,
                   "Report folder (several datasets: their parent; default out/NAME)");
  eval->add_option("--cache", eval_args.cache, "Roadmap and weights cache (default OUT/cache)");
  auto* queries_option =
      eval->add_option("--queries", eval_queries, "Queries per trial (default: the experiment's)")
          ->check(whole_number(1, geometry::kMaxCount));
  eval->add_flag("--quick", eval_args.quick,
                 "Small roadmaps and few queries (the experiments' quick settings)");
  eval->add_flag("--ground-truth", eval_args.ground_truth,
                 "Occluders from the dataset's meshes instead of its scans");
  eval->add_flag("--no-pictures", no_pictures, "Skip the PNG pictures");
  eval->add_option("--threads", eval_args.threads, "Threads (0: all cores)")
      ->check(whole_number(0, kMaxThreads));
  eval->add_flag("--json", eval_args.json, "Print a JSON summary");

  apps::PerceptionCommands perception(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "sightline: error: " << e.what() << " (see sightline --help)\n";
    return 2;
  }

  try {
    if (*boundary) {
      apps::BoundaryArguments a{to_scene(boundary_scene), std::nullopt, boundary_json};
      if (!boundary_out.empty()) a.out = boundary_out;
      return apps::run_boundary(a, std::cout, std::cerr);
    }
    if (auto code = perception.run(std::cout, std::cerr, ::isatty(2) != 0)) return *code;
    if (*eval) {
      if (*queries_option) eval_args.queries = eval_queries;
      eval_args.pictures = !no_pictures;
      eval_args.progress = ::isatty(2) != 0;
      return apps::run_eval(eval_args, std::cout, std::cerr);
    }
    if (*fk) return apps::run_fk(fk_args, std::cout, std::cerr);
    if (*plan) {
      plan_extras.apply(plan_args);
      return apps::run_plan(plan_args, std::cout, std::cerr);
    }
    if (*replan) {
      replan_extras.apply(replan_args.plan);
      if (!save_roadmap.empty()) replan_args.save_roadmap = save_roadmap;
      if (!save_weights.empty()) replan_args.save_weights = save_weights;
      return apps::run_replan(replan_args, std::cout, std::cerr);
    }
    if (*motion) {
      motion_args.field_of_view = fov == "on";
      return apps::run_motion(motion_args, std::cout, std::cerr);
    }
    if (*build) {
      build_args.unknown_occupied = build_unknown == "occupied";
      build_args.progress = ::isatty(2) != 0;
      return apps::run_roadmap_build(build_args, std::cout, std::cerr);
    }
    if (*info) return apps::run_roadmap_info(info_args, std::cout);
    if (*check) {
      check_args.unknown_occupied = unknown == "occupied";
      return apps::run_check(check_args, std::cout, std::cerr);
    }
    if (*classify) {
      apps::ClassifyArguments a{to_scene(classify_scene), classify_points, std::nullopt,
                                classify_json};
      if (!classify_out.empty()) a.out = classify_out;
      return apps::run_classify(a, std::cout, std::cerr);
    }
  } catch (const apps::Interrupted&) {
    std::cerr << "\nsightline: interrupted; files being written were not replaced\n";
    return 130;
  } catch (const InputError& e) {
    std::cerr << "sightline: error: " << e.what() << '\n';
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave that the file system refuses (too long, not a folder, ...).
    std::cerr << "sightline: error: " << e.path1().string() << ": " << e.code().message() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "sightline: internal error: " << e.what() << '\n';
    return 3;
  }
  return 2;
}
