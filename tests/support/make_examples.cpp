// Writes the committed scene files of datasets/ from the thesis's descriptions (chapter 6), so
// they can be regenerated: make_examples DATASETS_DIR. Writes examples/s_panel, and the scene/
// and scans/ folders of exp1_car_body, exp2_wall_gap, exp3_s_channel and exp4_moving_panels;
// the experiment.yaml files beside them are written by hand. The scans are what a user would
// have recorded of the occluders: 320 x 240 depth images from sightline's simulator, 2 mm
// range noise (+ 2 mm/m^2), 1% dropout, binary-compressed PCD with the pose in VIEWPOINT.

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>

#include "scenes.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/perception/simulator.hpp"

namespace {

using Eigen::Vector3d;
using sightline::geometry::make_box;
using sightline::geometry::TriangleMesh;
namespace fs = std::filesystem;

void write(const fs::path& dir, const std::string& name, const TriangleMesh& mesh) {
  fs::create_directories(dir);
  sightline::geometry::write_mesh(dir / (name + ".ply"), mesh);
}

// The floor the robots stand on: its top 1 mm below the base.
TriangleMesh floor_slab(double half) {
  return make_box({-half, -half, -0.05}, {half, half, -0.001});
}

// Experiments 3 and 4: the frame that holds the occluders above the CRS A465 -- four posts out of
// the arm's reach and rails at the occluders' height. Transparent to the sensor (thesis 6.3.3),
// an obstacle only.
TriangleMesh frame(double rail_z) {
  TriangleMesh m;
  const double p = 0.8, w = 0.02, top = rail_z + 0.03;
  for (double x : {-p, p}) {
    for (double y : {-p, p})
      sightline::geometry::append(m, make_box({x - w, y - w, 0.0}, {x + w, y + w, top}));
  }
  for (double x : {-0.37, 0.37})
    sightline::geometry::append(m, make_box({x - w, -p, rail_z}, {x + w, p, top}));
  for (double y : {-p, p})
    sightline::geometry::append(m, make_box({-p, y - w, rail_z}, {p, y + w, top}));
  return m;
}

// Experiments 3 and 4: the camera bracket on +Y, a vertical pillar (thesis 6.3.3).
TriangleMesh pillar() { return make_box({-0.1, 0.45, 0.0}, {0.1, 0.6, 1.5}); }

// Experiment 4: a 1 cm panel at z = 1.30 m, 20 cm beyond the A465's reach.
TriangleMesh panel(double x0, double y0, double x1, double y1) {
  return make_box({x0, y0, 1.30}, {x1, y1, 1.31});
}

// Simulated scans of `occluders`, one per eye, each looking at `at`.
void scans(const fs::path& dir, const std::vector<TriangleMesh>& occluders,
           const std::vector<Vector3d>& eyes, const Vector3d& at) {
  fs::create_directories(dir);
  sightline::perception::DepthCamera camera;
  camera.width = 320;
  camera.height = 240;
  camera.fx = camera.fy = 262.5;
  camera.cx = 159.5;
  camera.cy = 119.5;
  camera.noise_sigma = 0.002;
  camera.noise_quadratic = 0.002;
  camera.dropout = 0.01;
  for (std::size_t i = 0; i < eyes.size(); ++i) {
    camera.seed = 100 + i;
    const Vector3d up =
        std::abs((at - eyes[i]).normalized().z()) > 0.95 ? Vector3d::UnitX() : Vector3d::UnitZ();
    const auto scan = sightline::perception::simulate_scan(
        occluders, camera, sightline::perception::look_at(eyes[i], at, up));
    sightline::perception::save_pcd(dir / ("view_" + std::to_string(i + 1) + ".pcd"), scan,
                                    sightline::perception::PcdFormat::binary_compressed);
  }
}

void example(const fs::path& datasets) {
  const fs::path dir = datasets / "examples" / "s_panel";
  fs::create_directories(dir);
  const auto scene = sightline::test::s_panel_scene();
  sightline::geometry::write_mesh(dir / "panel.ply", scene.occluders.front().mesh);
  // A grid of camera positions 0.6 m below the panel.
  std::ofstream csv(dir / "points.csv");
  csv << "x,y,z\n";
  for (int i = -10; i <= 10; ++i) {
    for (int j = -10; j <= 10; ++j) csv << 0.08 * i << ',' << 0.08 * j << ',' << 0.6 << '\n';
  }
}

// Experiment 1: the car body of the test scenes, its long axis along world y, its near side
// 1.3 m in front of the IRB 6600 (x), so the arm reaches the windows and over the roof.
void exp1(const fs::path& datasets) {
  const fs::path dir = datasets / "exp1_car_body" / "scene";
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Vector3d(2.2, 0.0, 0.0);
  std::vector<TriangleMesh> body;
  for (const auto& o : sightline::test::car_body_scene().occluders) {
    body.push_back(sightline::geometry::transformed(o.mesh, X));
    write(dir, o.id, body.back());
  }
  const Vector3d centre(2.2, 0.0, 1.0);
  scans(datasets / "exp1_car_body" / "scans", body,
        {{-1.3, 0.3, 2.6}, {5.7, -0.3, 2.6}, {2.4, -4.6, 2.6}, {2.0, 4.6, 2.6}}, centre);
  write(dir, "shop_floor", floor_slab(4.0));
  std::cout << "exp1 target: "
            << (X * sightline::test::car_body_scene().targets.front()).transpose() << '\n';
}

// Experiment 2: a 2 cm wall 0.55 m in front of the A465 with a 25 x 20 cm cut-out, the target
// behind it.
void exp2(const fs::path& datasets) {
  const fs::path dir = datasets / "exp2_wall_gap" / "scene";
  const sightline::geometry::Polygon2 outline{{-0.5, 0.0}, {0.5, 0.0}, {0.5, 1.0}, {-0.5, 1.0}};
  const sightline::geometry::Polygon2 gap{{-0.05, 0.45}, {0.20, 0.45}, {0.20, 0.65}, {-0.05, 0.65}};
  // Drawn in (y, z), extruded along x: (u, v, w) -> (y, z, x).
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  const TriangleMesh wall = sightline::geometry::transformed(
      sightline::geometry::extrude_polygon(outline, {gap}, 0.55, 0.57), X);
  write(dir, "wall", wall);
  scans(datasets / "exp2_wall_gap" / "scans", {wall}, {{-0.6, 0.3, 0.8}, {1.7, -0.3, 0.7}},
        {0.56, 0.0, 0.5});
  write(dir, "floor", floor_slab(2.0));
}

void exp3(const fs::path& datasets) {
  const fs::path dir = datasets / "exp3_s_channel" / "scene";
  const TriangleMesh s_panel = sightline::test::s_panel_scene().occluders.front().mesh;
  write(dir, "panel", s_panel);
  scans(datasets / "exp3_s_channel" / "scans", {s_panel},
        {{0.7, -0.7, 0.4}, {-0.7, 0.6, 0.5}, {0.05, 0.02, 0.3}}, {0.0, 0.0, 1.2});
  write(dir, "pillar", pillar());
  write(dir, "floor", floor_slab(2.0));
  write(dir, "frame", frame(1.21));
}

// Experiment 4: three panels of different sizes; between trials 2 and 3 two of them move out
// towards the edges of the workspace (thesis Fig. 6.11).
void exp4(const fs::path& datasets) {
  const fs::path dir = datasets / "exp4_moving_panels" / "scene";
  // At least 5 cm apart, so that a scan sees three objects.
  const std::vector<TriangleMesh> first{panel(-0.35, 0.00, -0.05, 0.30),
                                        panel(0.05, -0.30, 0.35, -0.02),
                                        panel(-0.30, -0.50, 0.00, -0.35)};
  const std::vector<TriangleMesh> third{panel(-0.65, 0.15, -0.35, 0.45),
                                        panel(0.35, -0.55, 0.65, -0.25),
                                        panel(-0.30, -0.50, 0.00, -0.35)};
  for (std::size_t i = 0; i < 3; ++i) {
    write(dir / "trials_1_2", "panel_" + std::to_string(i + 1), first[i]);
    write(dir / "trial_3", "panel_" + std::to_string(i + 1), third[i]);
  }
  const std::vector<Vector3d> eyes{{0.8, -0.8, 0.4}, {-0.8, 0.7, 0.5}};
  scans(datasets / "exp4_moving_panels" / "scans" / "trials_1_2", first, eyes, {0.0, 0.0, 1.3});
  scans(datasets / "exp4_moving_panels" / "scans" / "trial_3", third, eyes, {0.0, 0.0, 1.3});
  write(dir, "pillar", pillar());
  write(dir, "floor", floor_slab(2.0));
  write(dir, "frame", frame(1.32));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_examples DATASETS_DIR\n";
    return 2;
  }
  const fs::path datasets = argv[1];
  example(datasets);
  exp1(datasets);
  exp2(datasets);
  exp3(datasets);
  exp4(datasets);
  std::cout << "wrote the scenes under " << datasets.string() << '\n';
  return 0;
}
