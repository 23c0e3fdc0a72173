// `sightline scan simulate`: a simulated depth-camera scan of mesh files or a scene folder.
#include <cmath>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>

#include "command_registry.hpp"
#include "command_support.hpp"
#include "option_checks.hpp"
#include "sightline/cli/commands.hpp"
#include "sightline/files/scene_folder.hpp"
#include "sightline/files/text_input.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/perception/simulator.hpp"

namespace sightline::apps {
namespace {

namespace fs = std::filesystem;

constexpr double kMaxScanPixels = 1e8;  // POINTS a PCD file may hold (pcd_io.cpp)

// PCL throws an untyped exception for a file it cannot create; name the problem first.
void check_scan_output(const ScanSimulateArguments& args) {
  if (args.out.empty()) throw InputError("no output file given (-o FILE.pcd)");
  check_outputs_distinct(args.scene, {args.out});
  check_file_output(args.out);
  if (const fs::path folder = args.out.parent_path(); !folder.empty()) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
      throw FileError(args.out.string() + ": cannot open for writing (no folder " +
                      folder.string() + ")");
  }
}

// Mesh files, and the occluders and obstacles of scene folders.
std::vector<geometry::TriangleMesh> read_scene_meshes(const std::vector<fs::path>& paths) {
  std::vector<geometry::TriangleMesh> scene;
  for (const auto& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      const auto folder = read_scene_folder(p);
      for (const auto* list : {&folder.occluders, &folder.obstacles}) {
        for (const auto& o : *list) scene.push_back(o.mesh);
      }
    } else {
      scene.push_back(geometry::read_mesh(p).mesh);
    }
  }
  if (scene.empty()) throw InputError("no scene given (--scene MESH_OR_SCENE_DIR)");
  return scene;
}

// `camera` with the intrinsics and range of the option texts.
perception::DepthCamera camera_of(const ScanSimulateArguments& args) {
  perception::DepthCamera camera = args.camera;
  const Eigen::VectorXd k = parse_vector(args.intrinsics, "--intrinsics");
  if (k.size() != 6)
    throw InputError("--intrinsics: '" + args.intrinsics + "' needs fx,fy,cx,cy,WIDTH,HEIGHT");
  camera.fx = k[0];
  camera.fy = k[1];
  camera.cx = k[2];
  camera.cy = k[3];
  if (k[4] < 1 || k[5] < 1 || k[4] != std::floor(k[4]) || k[5] != std::floor(k[5])) {
    throw InputError("--intrinsics: WIDTH and HEIGHT must be positive integers");
  }
  // The simulator's and the PCD reader's limit, checked here to name the option.
  if (k[4] * k[5] > kMaxScanPixels) {
    throw InputError("--intrinsics: WIDTH * HEIGHT = " + std::to_string(std::llround(k[4])) +
                     " * " + std::to_string(std::llround(k[5])) + " is above the limit of " +
                     "100000000 pixels");
  }
  camera.width = static_cast<std::size_t>(k[4]);
  camera.height = static_cast<std::size_t>(k[5]);
  if (!args.range.empty()) {
    const Eigen::VectorXd r = parse_vector(args.range, "--range");
    if (r.size() != 2) throw InputError("--range: '" + args.range + "' needs MIN,MAX");
    camera.min_range = r[0];
    camera.max_range = r[1];
  }
  return camera;
}

}  // namespace

int run_scan_simulate(const ScanSimulateArguments& args, std::ostream& out,
                      std::ostream& /*diagnostics*/) {
  check_scan_output(args);
  const auto scene = read_scene_meshes(args.scene);
  const auto camera = camera_of(args);
  const auto X_WC = parse_pose(args.pose, "--camera");
  const auto scan = perception::simulate_scan(scene, camera, X_WC);
  // A scan without a return is no use, and load_pcd refuses it.
  if (scan.finite_points() == 0) {
    throw InputError("--camera '" + args.pose +
                     "': no ray of the camera hits the scene; nothing written");
  }
  perception::save_pcd(args.out, scan, args.format);
  if (args.json) {
    internal::print_json(out, nlohmann::json{{"file", args.out.string()},
                                             {"width", scan.width},
                                             {"height", scan.height},
                                             {"returns", scan.finite_points()}});
  } else {
    out << "wrote " << args.out.string() << ": " << scan.width << " x " << scan.height << ", "
        << scan.finite_points() << " returns\n";
  }
  return 0;
}

namespace internal {

void add_scan_command(CLI::App& app, Commands& commands) {
  auto a = std::make_shared<ScanSimulateArguments>();
  auto* scan = app.add_subcommand("scan", "Depth scans");
  scan->require_subcommand(1);
  auto* simulate = scan->add_subcommand(
      "simulate", "Simulate a depth-camera scan of a mesh scene (organized PCD)");
  simulate->add_option("--scene,--mesh", a->scene, "Mesh file or scene folder; repeat for several")
      ->required();
  simulate
      ->add_option("--camera", a->pose,
                   "Camera pose x,y,z,qw,qx,qy,qz or x,y,z,roll,pitch,yaw (optical frame: z "
                   "forward, y down)")
      ->required();
  simulate->add_option("--intrinsics", a->intrinsics, "fx,fy,cx,cy,WIDTH,HEIGHT [pixels]")
      ->required();
  simulate->add_option("--range", a->range, "MIN,MAX depth [m] (default 0.1,6)");
  simulate->add_option("--noise", a->camera.noise_sigma, "Depth noise sigma [m]")
      ->check(internal::kNonNegative);
  simulate
      ->add_option("--noise-quadratic", a->camera.noise_quadratic, "Extra sigma per depth^2 [1/m]")
      ->check(internal::kNonNegative);
  simulate->add_option("--dropout", a->camera.dropout, "Probability of a missing return")
      ->check(internal::kProbability);
  simulate->add_option("--seed", a->camera.seed, "Random seed")
      ->check(internal::whole_number(0, internal::kMaxSeed))
      ->capture_default_str();
  internal::add_choice(*simulate, "--format", a->format, "ascii, binary or binary_compressed");
  simulate->add_option("-o,--out", a->out, "PCD file to write")->required();
  simulate->add_flag("--json", a->json, "Print JSON");
  commands.push_back({simulate, [a](std::ostream& out, std::ostream& diagnostics) {
                        return run_scan_simulate(*a, out, diagnostics);
                      }});
}

}  // namespace internal
}  // namespace sightline::apps
