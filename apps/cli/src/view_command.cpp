// `sightline view`: one self-contained HTML page showing a scene, its occlusion boundary, a
// roadmap and the robot moving along path files.

#include "sightline/cli/view_command.hpp"

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>

#include "cli_options.hpp"
#include "command_registry.hpp"
#include "command_support.hpp"
#include "option_checks.hpp"
#include "sightline/cli/interrupt.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/files/scene_folder.hpp"
#include "sightline/files/scene_inputs.hpp"
#include "sightline/files/text_input.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"
#include "sightline/planning/roadmap.hpp"
#include "sightline/viewer/path_file.hpp"

namespace sightline::apps {

int run_view(const ViewArguments& args, std::ostream& out, std::ostream& diagnostics) {
  const auto robot = load_robot(args.robot, diagnostics);
  std::vector<std::filesystem::path> inputs = robot_inputs(args.robot, robot);
  for (const auto* list : {&args.meshes, &args.environment, &args.paths})
    inputs.insert(inputs.end(), list->begin(), list->end());
  inputs.push_back(args.scene);
  inputs.push_back(args.roadmap);
  internal::check_file_outputs(inputs, {args.out});

  viewer::ViewerInputs in;
  in.robot = &robot.model;
  for (const auto& file : args.paths) in.paths.push_back(viewer::read_path_file(file, robot.model));

  SceneFolder folder;
  if (!args.scene.empty()) folder = read_scene_folder(args.scene);
  in.occluders = args.meshes.empty() ? folder.occluders : occluder_meshes(args.meshes, diagnostics);
  in.obstacles = folder.obstacles;
  planning::Environment environment = read_environment(args.environment);
  for (auto& o : environment.meshes) in.obstacles.push_back(std::move(o));
  if (!args.target.empty()) {
    in.target_W = parse_point(args.target, "--target");
  } else if (!folder.targets_W.empty()) {
    in.target_W = folder.targets_W.front();
  } else {
    throw InputError("no target: give --target X,Y,Z (or a --scene folder that has targets)");
  }
  if (!args.roadmap.empty()) {
    const planning::Roadmap roadmap = planning::load_roadmap(args.roadmap, robot.model);
    for (const auto& n : roadmap.nodes()) in.roadmap_W.push_back(n.X_WS.translation());
  }
  std::optional<geometry::OcclusionBoundary> boundary;
  if (!in.occluders.empty()) {
    auto options = args.boundary;
    options.cancelled = interrupted;
    boundary.emplace(in.occluders, std::vector<Eigen::Vector3d>{in.target_W}, options);
    in.boundary = &*boundary;
  }

  viewer::write_viewer_page(args.out, in, args.page);
  const auto bytes = std::filesystem::file_size(args.out);
  if (args.json) {
    nlohmann::json paths = nlohmann::json::array();
    for (const auto& p : in.paths) paths.push_back(p.name);
    internal::print_json(out, {{"out", args.out.string()},
                               {"bytes", bytes},
                               {"occluders", in.occluders.size()},
                               {"obstacles", in.obstacles.size()},
                               {"roadmap_nodes", in.roadmap_W.size()},
                               {"paths", paths}});
  } else {
    out << "wrote " << args.out.string() << " (" << (bytes + 512) / 1024
        << " KiB: " << in.occluders.size() << " occluders, " << in.obstacles.size()
        << " obstacles, " << in.roadmap_W.size() << " roadmap nodes, " << in.paths.size()
        << " paths)\n";
  }
  return 0;
}

namespace internal {

void add_view_command(CLI::App& app, Commands& commands) {
  auto a = std::make_shared<ViewArguments>();
  auto* command = app.add_subcommand(
      "view",
      "Write a 3D viewer page (one self-contained HTML file): scene, boundary, roadmap, "
      "the robot along path files");
  add_robot_files(*command, a->robot);
  command->add_option("--scene", a->scene,
                      "Scene folder (sightline scene build): occluders, obstacles, target");
  command->add_option("--mesh", a->meshes, "Occluder mesh; repeat for several (or --scene)");
  command->add_option("--env", a->environment, "Obstacle mesh (shown, collision only); repeat");
  command->add_option("--target", a->target, "Target X,Y,Z [m] (default: the scene's first)");
  command->add_option("--roadmap", a->roadmap, "Roadmap file: show its sensor positions");
  command->add_option("--path", a->paths, "Path file (sightline plan -o); repeat for several");
  command
      ->add_option("--radius", a->boundary.radius,
                   "Separating faces reach this far beyond the occluders [m]")
      ->check(kPositive)
      ->capture_default_str();
  command->add_flag("--caps", a->boundary.caps, "Close each shadow volume with a cap");
  add_choice<bool>(*command, "--fov", a->page.field_of_view, {{"on", true}, {"off", false}},
                   "Whether out of the field of view counts as not seeing the target: on or off");
  command->add_option("--frame-period", a->page.frame_period, "Frames at most this far apart [s]")
      ->check(kPositive)
      ->capture_default_str();
  command->add_option("--max-frames", a->page.max_frames, "At most this many frames per path")
      ->check(whole_number(2, geometry::kMaxCount))
      ->capture_default_str();
  command->add_option("--title", a->page.title, "The page's title")->capture_default_str();
  command->add_option("-o,--out", a->out, "The page to write (HTML)")->required();
  command->add_flag("--json", a->json, "Print a JSON summary");
  commands.push_back({command, [a](std::ostream& out, std::ostream& diagnostics) {
                        return run_view(*a, out, diagnostics);
                      }});
}

}  // namespace internal
}  // namespace sightline::apps
