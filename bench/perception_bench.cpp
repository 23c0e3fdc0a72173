// Google Benchmark programs for perception:
//   - scene build of one simulated 640x480 scan of the experiment-3 panel workcell, with the
//     time of every pipeline stage as counters (seconds per build);
//   - the same for each real scan in ../shared/data/scans (skipped when absent);
//   - octree insertion of one 640x480 scan (points per second);
//   - the depth-camera simulator itself (one 640x480 scan).

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "scenes.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/perception/scene_build.hpp"
#include "sightline/perception/simulator.hpp"

namespace {

using namespace sightline;
using Eigen::Vector3d;

std::vector<geometry::TriangleMesh> panel_workcell() {
  std::vector<geometry::TriangleMesh> meshes;
  for (const auto& o : test::s_panel_scene().occluders) meshes.push_back(o.mesh);
  return meshes;
}

perception::Scan panel_scan() {
  perception::DepthCamera camera;  // 640 x 480
  camera.noise_sigma = 0.002;
  camera.dropout = 0.02;
  return perception::simulate_scan(panel_workcell(), camera,
                                   perception::look_at({0.6, 0.2, 0.2}, {0, 0, 1.2}));
}

void run_build(benchmark::State& state, const std::vector<perception::Scan>& scans,
               const perception::SceneBuildOptions& options) {
  std::map<std::string, double> stage_seconds;
  perception::SceneBuildReport report;
  for (auto _ : state) {
    auto built = perception::build_scene(scans, options);
    for (const auto& s : built.report.stages) stage_seconds[s.name] += s.seconds;
    report = built.report;
    benchmark::DoNotOptimize(built);
  }
  for (const auto& [name, seconds] : stage_seconds) {
    state.counters["s_" + name] = seconds / static_cast<double>(state.iterations());
  }
  state.counters["points_in"] = static_cast<double>(report.points_in);
  state.counters["points_kept"] = static_cast<double>(report.points_after_filter);
  state.counters["objects"] = static_cast<double>(report.objects);
  state.counters["triangles"] = static_cast<double>(report.triangles);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(report.points_in));
}

void BM_SceneBuild_PanelScan640x480(benchmark::State& state) {
  const std::vector<perception::Scan> scans{panel_scan()};
  run_build(state, scans, {});
}
BENCHMARK(BM_SceneBuild_PanelScan640x480)->Unit(benchmark::kMillisecond);

std::filesystem::path scans_dir() {
  return std::filesystem::path(SIGHTLINE_SOURCE_DIR) / ".." / "shared" / "data" / "scans";
}

void BM_SceneBuild_RealScan(benchmark::State& state, const std::string& file) {
  const auto path = scans_dir() / file;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    state.SkipWithError(("absent: " + path.string()).c_str());
    return;
  }
  const std::vector<perception::Scan> scans{perception::load_pcd(path)};
  perception::SceneBuildOptions options;
  options.voxel = file.starts_with("room") ? 0.03 : 0.02;
  options.octree_resolution = file.starts_with("room") ? 0.1 : 0.05;
  options.min_cluster_size = 50;
  if (file.starts_with("room")) options.drop_spheres.push_back({{0, 0, 0}, 0.3});  // self-returns
  if (file.starts_with("table")) options.plane_min_area = 0.5;
  run_build(state, scans, options);
}
BENCHMARK_CAPTURE(BM_SceneBuild_RealScan, table_scene_mug,
                  std::string("table_scene_mug_stereo_textured.pcd"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SceneBuild_RealScan, room_scan1, std::string("room_scan1.pcd"))
    ->Unit(benchmark::kMillisecond);

void BM_LoadPcd_Real(benchmark::State& state, const std::string& file) {
  const auto path = scans_dir() / file;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    state.SkipWithError(("absent: " + path.string()).c_str());
    return;
  }
  std::size_t n = 0;
  for (auto _ : state) {
    auto scan = perception::load_pcd(path);
    n = scan.points_in;
    benchmark::DoNotOptimize(scan);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}
BENCHMARK_CAPTURE(BM_LoadPcd_Real, table_scene_mug,
                  std::string("table_scene_mug_stereo_textured.pcd"))
    ->Unit(benchmark::kMillisecond);

// Octree insertion with ray casting of one 640x480 scan at the given resolution [mm].
void BM_OctreeInsertion(benchmark::State& state) {
  const std::vector<perception::Scan> scans{panel_scan()};
  perception::SceneBuildOptions options;
  options.octree_resolution = static_cast<double>(state.range(0)) / 1000.0;
  for (auto _ : state) {
    auto tree = perception::build_octree(scans, options);
    benchmark::DoNotOptimize(tree);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(scans[0].finite_points()));
}
BENCHMARK(BM_OctreeInsertion)->Arg(20)->Arg(50)->Unit(benchmark::kMillisecond);

void BM_SimulateScan640x480(benchmark::State& state) {
  const auto meshes = panel_workcell();
  perception::DepthCamera camera;
  camera.noise_sigma = 0.002;
  const auto X_WC = perception::look_at({0.6, 0.2, 0.2}, {0, 0, 1.2});
  for (auto _ : state) {
    auto scan = perception::simulate_scan(meshes, camera, X_WC);
    benchmark::DoNotOptimize(scan);
  }
  state.SetItemsProcessed(state.iterations() * 640 * 480);
}
BENCHMARK(BM_SimulateScan640x480)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
