// Writes the generated seeds of corpus/ so they can be regenerated: fuzz_make_seeds SOURCE_DIR
// (the repository). Small files in sightline's own formats, made with the library's writers:
//   fuzz_pcd      crops of datasets/exp2_wall_gap and exp1_car_body scans, as ASCII, binary and
//                 binary_compressed PCD, and ASCII variants with F8 coordinates, extra fields
//                 and no VIEWPOINT;
//   fuzz_scene    scene.yaml files as write_scene_folder writes them, over the meshes of
//                 datasets/exp2_wall_gap/scene (fuzz_scene.cpp provides meshes of the same ids);
//   fuzz_roadmap  a roadmap of a three-axis gantry (6 nodes);
//   fuzz_weights  that roadmap's edge weights around one occluder, whole and truncated.
// The experiment seeds are copies of datasets/*/experiment.yaml; the others are written by hand.
// Every file stays under the smoke run's -max_len=4096.

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "sightline/files/scene_folder.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/planning/collision.hpp"
#include "sightline/planning/edge_weights.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/roadmap.hpp"
#include "sightline/planning/robot_model.hpp"

namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;
using namespace sightline;

std::string read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  std::cout << file.string() << " (" << bytes.size() << " bytes)\n";
}

// Every `step`-th row and column of an organized scan, starting at (row0, col0).
perception::Scan crop(const perception::Scan& scan, std::size_t row0, std::size_t col0,
                      std::size_t rows, std::size_t cols, std::size_t step) {
  perception::Scan out;
  out.X_WS = scan.X_WS;
  out.width = cols;
  out.height = rows;
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c)
      out.points_W.push_back(scan.points_W[(row0 + r * step) * scan.width + col0 + c * step]);
  }
  return out;
}

// ASCII PCD of the first `n` points of `text` (an ASCII PCD of x y z) with other field types.
std::string ascii_variant(const std::string& text, bool doubles, bool with_intensity,
                          bool with_viewpoint) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  bool data = false;
  int i = 0;
  while (std::getline(in, line)) {
    if (data) {
      out << line << (with_intensity ? " " + std::to_string(i++ % 7) : "") << "\n";
      continue;
    }
    const std::string key = line.substr(0, line.find(' '));
    if (key == "FIELDS") line = with_intensity ? "FIELDS x y z intensity" : "FIELDS x y z";
    if (key == "SIZE")
      line = std::string(doubles ? "SIZE 8 8 8" : "SIZE 4 4 4") + (with_intensity ? " 4" : "");
    if (key == "TYPE") line = with_intensity ? "TYPE F F F U" : "TYPE F F F";
    if (key == "COUNT") line = with_intensity ? "COUNT 1 1 1 1" : "COUNT 1 1 1";
    if (key == "VIEWPOINT" && !with_viewpoint) continue;
    data = key == "DATA";
    out << line << "\n";
  }
  return out.str();
}

void pcd_seeds(const fs::path& source, const fs::path& corpus) {
  const auto wall = perception::load_pcd(source / "datasets/exp2_wall_gap/scans/view_1.pcd");
  const auto car = perception::load_pcd(source / "datasets/exp1_car_body/scans/view_1.pcd");
  const fs::path tmp = fs::temp_directory_path() / "sightline-fuzz-seed.pcd";
  const auto save = [&](const perception::Scan& scan, perception::PcdFormat format) {
    perception::save_pcd(tmp, scan, format);
    return read(tmp);
  };
  const auto organized = crop(wall, 60, 80, 6, 8, 20);  // 8 x 6, some points missing
  perception::Scan unorganized = crop(car, 100, 100, 1, 40, 4);
  unorganized.height = 0;  // written as WIDTH 40 HEIGHT 1
  const std::string small = save(crop(wall, 80, 100, 2, 3, 20), perception::PcdFormat::ascii);
  const std::pair<const char*, std::string> seeds[] = {
      {"wall-8x6.ascii.pcd", save(organized, perception::PcdFormat::ascii)},
      {"wall-8x6.binary.pcd", save(organized, perception::PcdFormat::binary)},
      {"wall-8x6.compressed.pcd", save(organized, perception::PcdFormat::binary_compressed)},
      {"car-40.compressed.pcd", save(unorganized, perception::PcdFormat::binary_compressed)},
      {"wall-3x2-f8-intensity.ascii.pcd", ascii_variant(small, true, true, true)},
      {"wall-3x2-no-viewpoint.ascii.pcd", ascii_variant(small, false, false, false)},
  };
  for (const auto& [name, bytes] : seeds) {
    write(corpus / name, bytes);
    // A valid scan with finite points (the one without VIEWPOINT with a pose given).
    const bool posed = std::string(name).find("no-viewpoint") != std::string::npos;
    const auto scan = perception::load_pcd(
        corpus / name, posed ? std::optional(Eigen::Isometry3d::Identity()) : std::nullopt);
    if (scan.finite_points() == 0)
      throw std::runtime_error(std::string(name) + ": no finite point");
  }
  fs::remove(tmp);
}

void scene_seeds(const fs::path& source, const fs::path& corpus) {
  const fs::path meshes = source / "datasets/exp2_wall_gap/scene";
  apps::SceneFolder scene;
  scene.occluders.push_back({"wall", geometry::read_mesh(meshes / "wall.ply").mesh});
  scene.obstacles.push_back({"floor", geometry::read_mesh(meshes / "floor.ply").mesh});
  scene.targets_W = {Vector3d(0.9, 0.05, 0.5)};
  const fs::path dir = fs::temp_directory_path() / "sightline-fuzz-seed-scene";
  apps::write_scene_folder(dir, scene);
  write(corpus / "minimal.yaml", read(dir / "scene.yaml"));

  scene.occluders.push_back(
      {"panel", geometry::make_box(Vector3d(0, 0, 0), Vector3d(0.3, 0.02, 0.2))});
  scene.targets_W.push_back(Vector3d(0.8, -0.1, 0.4));
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  X_WS.translation() = Vector3d(-0.6, 0.3, 0.8);
  X_WS.linear() =
      Eigen::Quaterniond(0.376678, -0.48262, 0.623314, -0.486488).normalized().toRotationMatrix();
  scene.provenance.scans = {{"../scans/view_1.pcd", X_WS},
                            {"../scans/view_2.pcd", Eigen::Isometry3d::Identity()}};
  scene.provenance.parameters = {
      {"voxel", "0.01"}, {"cluster_tolerance", "0.03"}, {"remove_planes", "true"}};
  scene.provenance.methods = {{"wall", "slab"}, {"panel", "hull"}, {"floor", "slab"}};
  const fs::path octree = fs::temp_directory_path() / "sightline-fuzz-seed-octree.bt";
  std::ofstream(octree) << "placeholder\n";
  scene.octree = octree;
  apps::write_scene_folder(dir, scene);
  write(corpus / "provenance-octree.yaml", read(dir / "scene.yaml"));
  fs::remove_all(dir);
  fs::remove(octree);
}

// The three-axis gantry of tests/planning/replanning_test.cpp, with a ball around the camera.
constexpr const char* kGantryUrdf = R"(<?xml version="1.0"?>
<robot name="ball_gantry">
  <link name="base"/><link name="x"/><link name="y"/>
  <link name="camera"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="jx" type="prismatic"><parent link="base"/><child link="x"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" velocity="0.5" effort="1"/></joint>
  <joint name="jy" type="prismatic"><parent link="x"/><child link="y"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="0.5" effort="1"/></joint>
  <joint name="jz" type="prismatic"><parent link="y"/><child link="camera"/><axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.8" velocity="0.5" effort="1"/></joint>
</robot>
)";

void planning_seeds(const fs::path& roadmap_corpus, const fs::path& weights_corpus) {
  planning::SensorMount mount;
  mount.sensor_link = "camera";
  mount.field_of_view = {.horizontal_fov = 2.5, .vertical_fov = 2.5};
  const auto robot =
      planning::RobotModel::from_urdf_string(kGantryUrdf, "ball_gantry.urdf", ".", mount);
  const planning::CollisionChecker free(robot, {}, {});
  planning::RoadmapBuildOptions options;
  options.parameters.nodes = 6;
  options.parameters.k = 3;
  options.parameters.metric = planning::NeighbourMetric::joint_space;
  options.parameters.seed = 7;
  options.threads = 1;
  const auto roadmap = planning::build_roadmap(robot, free, {}, {}, options).roadmap;
  const fs::path tmp = fs::temp_directory_path() / "sightline-fuzz-seed.bin";
  planning::save_roadmap(tmp, roadmap);
  write(roadmap_corpus / "gantry-6.slr", read(tmp));
  (void)planning::load_roadmap(roadmap_corpus / "gantry-6.slr");

  const Vector3d target(0.0, 0.0, 2.2);
  const std::vector<geometry::Occluder> occluders{
      {"a", geometry::make_box(Vector3d(-0.3, -0.3, 1.15), Vector3d(0.3, 0.3, 1.25))}};
  const geometry::OcclusionBoundary boundary(occluders, {target}, {});
  planning::WeighOptions weigh;
  weigh.threads = 1;
  const planning::EdgeWeights weights{
      planning::roadmap_digest(roadmap), target, weigh.motion, occluders,
      planning::weigh_edges(roadmap, robot, {&boundary, nullptr, 0, target}, weigh)};
  planning::save_edge_weights(tmp, weights);
  const std::string bytes = read(tmp);
  write(weights_corpus / "gantry-6.slw", bytes);
  (void)planning::load_edge_weights(weights_corpus / "gantry-6.slw");
  // Cut inside the occluder and inside the edges; the fuzz target rewrites the last 8 bytes as
  // the checksum, so each cut keeps 8 placeholder bytes for it.
  for (const std::size_t cut : {std::size_t{150}, bytes.size() / 2}) {
    write(weights_corpus / ("gantry-6-cut-" + std::to_string(cut) + ".slw"),
          bytes.substr(0, cut) + std::string(8, '\0'));
  }
  planning::EdgeWeights empty{planning::roadmap_digest(roadmap), target, {}, {}, {}};
  planning::save_edge_weights(tmp, empty);
  write(weights_corpus / "no-edges.slw", read(tmp));
  (void)planning::load_edge_weights(weights_corpus / "no-edges.slw");
  fs::remove(tmp);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_make_seeds SOURCE_DIR\n";
    return 2;
  }
  const fs::path source = argv[1];
  const fs::path corpus = source / "tests/fuzz/corpus";
  for (const char* name :
       {"fuzz_pcd", "fuzz_scene", "fuzz_roadmap", "fuzz_weights", "fuzz_experiment"}) {
    fs::create_directories(corpus / name);
  }
  pcd_seeds(source, corpus / "fuzz_pcd");
  scene_seeds(source, corpus / "fuzz_scene");
  planning_seeds(corpus / "fuzz_roadmap", corpus / "fuzz_weights");
  for (const char* dataset :
       {"exp1_car_body", "exp2_wall_gap", "exp3_s_channel", "exp4_moving_panels"}) {
    write(corpus / "fuzz_experiment" / (std::string(dataset) + ".yaml"),
          read(source / "datasets" / dataset / "experiment.yaml"));
  }
  return 0;
}
