// Collision checking per motion, FCL only (the thesis's check) beside covering spheres against a
// distance field (CollisionMethod::field), on the same fixed-seed motions in one run, in three
// scenes (tests/support/collision_scenes.hpp):
//   - the experiment 3 workcell (CRS A465; S panel, pillar, floor, frame as meshes);
//   - the same with the panel, pillar and frame as a 2 cm OctoMap octree of their surfaces (what
//     the scans give), or, with SIGHTLINE_BENCH_SCENE=DIR, a scene folder built from the scans
//     (`sightline scene build`; its meshes and octree);
//   - the experiment 1 car body (IRB 6600; shop floor and the six body panels).
// Motions have free ends (checked by FCL) and move each joint by up to 1 rad (0.5 rad for the
// IRB 6600). Counters: states per motion, the fraction found in collision.
//
// BM_FieldBuild: building the checker (spheres and field) per scene, beside the FCL-only one.
// BM_MissedCollisions (opt-in, SIGHTLINE_BENCH_ORACLE=1): 10,000 motions per scene checked by
// the field checker and by dense exact sampling (every 1 cm of the worst-case point motion, each
// state checked by FCL); counter `missed` = motions the oracle finds in collision that the field
// checker passed (must be 0).
//
// BM_RoadmapBuild (opt-in, SIGHTLINE_BENCH_ROADMAP=1; one build each, all cores): build_roadmap
// end to end, FCL only beside field + spheres, for
//   case 0, the main job's roadmap (`sightline eval datasets/exp3_s_channel`): 5000 nodes, k 20,
//     task-space neighbours, the fov screen, seed 1; the panel, pillar, floor and frame;
//   case 1, the README example's step 3 (`roadmap build --scene cell --env pillar.ply --nodes 1000
//     --k 15 --screen fov`), reading the scene folder SIGHTLINE_BENCH_SCENE (its meshes and
//     octree; skipped when unset);
//   case 2, experiment 1's roadmap: 1000 nodes, k 100, joint-space neighbours, no screen, the
//     car body and shop floor.
// The mounts are the bundled mount.yaml files' values (camera 5 cm before the flange for the A465,
// field of view 1.081 x 0.846 rad, range 0.05-4 m).

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "collision_scenes.hpp"
#include "sightline/planning/collision.hpp"
#include "sightline/planning/roadmap.hpp"

namespace {

using sightline::planning::CollisionChecker;
using sightline::planning::CollisionMethod;
namespace test = sightline::test;

struct Fixture {
  test::CollisionScene scene;
  std::unique_ptr<CollisionChecker> fcl, field;
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> motions;
};

test::CollisionScene make_scene(int which) {
  if (which == 0) return test::exp3_workcell();
  if (which == 1) return test::exp3_octree();
  return test::exp1_car_body();
}

Fixture& fixture(int which) {
  static std::map<int, std::unique_ptr<Fixture>> cache;
  auto& f = cache[which];
  if (!f) {
    f = std::make_unique<Fixture>(Fixture{make_scene(which), nullptr, nullptr, {}});
    f->fcl = std::make_unique<CollisionChecker>(
        f->scene.robot, f->scene.env, CollisionChecker::Options{.method = CollisionMethod::fcl});
    f->field = std::make_unique<CollisionChecker>(f->scene.robot, f->scene.env,
                                                  CollisionChecker::Options{});
    f->motions = test::free_ended_motions(f->scene, *f->fcl, 500, 2026);
  }
  return *f;
}

const char* kSceneNames[] = {"exp3_workcell", "exp3_octree", "exp1_car_body"};

void BM_Motion(benchmark::State& state) {
  auto& f = fixture(static_cast<int>(state.range(0)));
  const auto& checker = state.range(1) == 0 ? *f.fcl : *f.field;
  std::size_t i = 0, states = 0, hits = 0, motions = 0;
  for (auto _ : state) {
    const auto& [qa, qb] = f.motions[i++ % f.motions.size()];
    const auto r = checker.check_motion(qa, qb);
    benchmark::DoNotOptimize(r);
    states += r.states_checked;
    hits += r.collision ? 1 : 0;
    ++motions;
  }
  state.SetLabel(std::string(kSceneNames[state.range(0)]) +
                 (state.range(1) == 0 ? " fcl" : " field+spheres"));
  state.counters["states/motion"] = static_cast<double>(states) / static_cast<double>(motions);
  state.counters["in_collision"] = static_cast<double>(hits) / static_cast<double>(motions);
}
BENCHMARK(BM_Motion)
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->ArgNames({"scene", "field"})
    ->Unit(benchmark::kMicrosecond);

void BM_FieldBuild(benchmark::State& state) {
  const auto scene = make_scene(static_cast<int>(state.range(0)));
  const CollisionChecker::Options options{.method = state.range(1) == 0 ? CollisionMethod::fcl
                                                                        : CollisionMethod::field};
  for (auto _ : state) {
    CollisionChecker checker(scene.robot, scene.env, options);
    benchmark::DoNotOptimize(checker);
  }
  state.SetLabel(std::string(kSceneNames[state.range(0)]) +
                 (state.range(1) == 0 ? " fcl" : " field+spheres"));
}
BENCHMARK(BM_FieldBuild)
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->ArgNames({"scene", "field"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_MissedCollisions(benchmark::State& state) {
  if (std::getenv("SIGHTLINE_BENCH_ORACLE") == nullptr) {
    state.SkipWithError("opt-in: set SIGHTLINE_BENCH_ORACLE=1");
    return;
  }
  auto& f = fixture(static_cast<int>(state.range(0)));
  const std::size_t count = 10000;
  std::size_t missed = 0, dense_hits = 0, field_hits = 0;
  for (auto _ : state) {
    const auto motions = test::free_ended_motions(f.scene, *f.fcl, count, 7);
    for (const auto& [qa, qb] : motions) {
      const bool dense = test::dense_collides(*f.fcl, f.scene.robot, qa, qb, 0.01);
      const bool field = f.field->check_motion(qa, qb).collision;
      dense_hits += dense ? 1 : 0;
      field_hits += field ? 1 : 0;
      missed += dense && !field ? 1 : 0;
    }
  }
  state.SetLabel(kSceneNames[state.range(0)]);
  state.counters["motions"] = static_cast<double>(count);
  state.counters["dense_hits"] = static_cast<double>(dense_hits);
  state.counters["field_hits"] = static_cast<double>(field_hits);
  state.counters["missed"] = static_cast<double>(missed);
}
BENCHMARK(BM_MissedCollisions)
    ->DenseRange(0, 2)
    ->ArgName("scene")
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

// A scene folder as `sightline scene build` writes it: every meshes/*.ply and octree.bt.
bool read_scene_folder(const std::filesystem::path& dir, sightline::planning::Environment& env) {
  if (!std::filesystem::is_directory(dir / "meshes")) return false;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "meshes")) {
    if (entry.path().extension() == ".ply")
      env.meshes.push_back(
          {entry.path().stem().string(), sightline::geometry::read_mesh(entry.path()).mesh});
  }
  if (std::filesystem::exists(dir / "octree.bt")) {
    auto tree = std::make_shared<octomap::OcTree>(0.1);
    std::ifstream in(dir / "octree.bt", std::ios::binary);
    if (!tree->readBinary(in)) return false;
    env.octree = tree;
  }
  return true;
}

void BM_RoadmapBuild(benchmark::State& state) {
  namespace planning = sightline::planning;
  if (std::getenv("SIGHTLINE_BENCH_ROADMAP") == nullptr) {
    state.SkipWithError("opt-in: set SIGHTLINE_BENCH_ROADMAP=1");
    return;
  }
  const int which = static_cast<int>(state.range(0));
  test::CollisionScene scene = which == 2 ? test::exp1_car_body() : test::exp3_workcell();
  planning::SensorMount mount = test::mount_on("tool0");
  mount.field_of_view = {.horizontal_fov = 1.081, .vertical_fov = 0.846, .near = 0.05, .far = 4.0};
  if (which != 2) {
    scene.robot =
        planning::RobotModel::from_urdf_file(test::dataset("robots/crs_a465/crs_a465.urdf"), mount);
  }
  if (which == 1) {
    const char* dir = std::getenv("SIGHTLINE_BENCH_SCENE");
    scene.env = {};
    if (dir == nullptr || !read_scene_folder(dir, scene.env)) {
      state.SkipWithError("set SIGHTLINE_BENCH_SCENE to a scene folder built from exp3's scans");
      return;
    }
    scene.env.meshes.push_back(test::dataset_meshes("exp3_s_channel", {"pillar"})[0]);
  }
  const Eigen::Vector3d target =
      which == 2 ? Eigen::Vector3d(2.1, 0.3, 0.8) : Eigen::Vector3d(0.02, 0.01, 1.8);
  planning::RoadmapBuildOptions options;
  auto& p = options.parameters;
  p.nodes = which == 0 ? 5000 : 1000;
  p.k = which == 0 ? 20 : which == 1 ? 15 : 100;
  p.metric =
      which == 2 ? planning::NeighbourMetric::joint_space : planning::NeighbourMetric::task_space;
  p.seed = 1;
  const auto screen = which == 2 ? planning::NodeScreen{}
                                 : planning::node_screen(planning::ScreenKind::field_of_view,
                                                         scene.robot, scene.env.meshes, target);
  const CollisionChecker::Options checker_options{
      .method = state.range(1) == 0 ? CollisionMethod::fcl : CollisionMethod::field};
  planning::RoadmapBuildResult result;
  for (auto _ : state) {
    const auto begin = std::chrono::steady_clock::now();
    const std::clock_t cpu_begin = std::clock();  // all threads: robust to a loaded machine
    const CollisionChecker checker(scene.robot, scene.env, checker_options);
    const double setup =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    result = planning::build_roadmap(scene.robot, checker, scene.env, screen, options);
    state.counters["checker_s"] = setup;
    state.counters["cpu_s"] = static_cast<double>(std::clock() - cpu_begin) / CLOCKS_PER_SEC;
  }
  const char* names[] = {"main job exp3", "README scene", "exp1 car body"};
  state.SetLabel(std::string(names[which]) + (state.range(1) == 0 ? " fcl" : " field+spheres"));
  const auto& st = result.stats;
  state.counters["nodes"] = static_cast<double>(st.nodes);
  state.counters["edges"] = static_cast<double>(st.edges);
  state.counters["candidates"] = static_cast<double>(st.candidate_edges);
  state.counters["collision_s"] = st.collision_s;
  state.counters["sampling_s"] = st.sampling_s;
  state.counters["total_s"] = st.total_s;
}
BENCHMARK(BM_RoadmapBuild)
    ->ArgsProduct({{0, 1, 2}, {1, 0}})
    ->ArgNames({"case", "field"})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
