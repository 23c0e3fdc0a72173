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
// BM_MissedCollisions (opt-in, SIGHTLINE_BENCH_ORACLE=1, or =N for N motions): 10,000 motions per
// scene checked by the field checker and by dense exact sampling (no point of any link moves more
// than 1 cm between two states, each state checked by FCL); counter `missed` = motions the oracle
// finds in collision that the field checker passed (must be 0). Half the motions are those of
// BM_Motion, half graze a contact (test::grazing_motions; `grazing_hits` of them collide). `no_fcl`
// = the fraction the field checker settled without any FCL call (`no_fcl_of_free`: of the motions
// it found free; `no_fcl_env_only`: the same for a checker without self-collision pairs), and
// `fcl_calls/motion` its FCL calls per motion.
//
// BM_SphereCache: checker construction with the spheres made or read from a cached file.
// BM_FieldUpdate: the field after a scene change, rebuilt or updated locally
// (DistanceField::updated).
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
#include <sstream>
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
  std::size_t i = 0, states = 0, hits = 0, motions = 0, fcl_calls = 0;
  for (auto _ : state) {
    const auto& [qa, qb] = f.motions[i++ % f.motions.size()];
    const auto r = checker.check_motion(qa, qb);
    benchmark::DoNotOptimize(r);
    states += r.states_checked;
    fcl_calls += r.fcl_queries;
    hits += r.collision ? 1 : 0;
    ++motions;
  }
  state.SetLabel(std::string(kSceneNames[state.range(0)]) +
                 (state.range(1) == 0 ? " fcl" : " field+spheres"));
  state.counters["states/motion"] = static_cast<double>(states) / static_cast<double>(motions);
  state.counters["in_collision"] = static_cast<double>(hits) / static_cast<double>(motions);
  state.counters["fcl_calls/motion"] =
      static_cast<double>(fcl_calls) / static_cast<double>(motions);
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
  const char* opt_in = std::getenv("SIGHTLINE_BENCH_ORACLE");
  if (opt_in == nullptr) {
    state.SkipWithError("opt-in: set SIGHTLINE_BENCH_ORACLE=1 (or =N for N motions per scene)");
    return;
  }
  auto& f = fixture(static_cast<int>(state.range(0)));
  const auto asked = std::strtoul(opt_in, nullptr, 10);
  const std::size_t count = asked > 1 ? asked : 10000;
  const auto radii = test::link_radii(f.scene.robot);
  // The same without self-collision pairs: how much of the FCL work is the environment's.
  const CollisionChecker env_only(f.scene.robot, f.scene.env, {.self_collision = false});
  std::size_t missed = 0, dense_hits = 0, field_hits = 0, no_fcl = 0, no_fcl_free = 0;
  std::size_t fcl_queries = 0, env_no_fcl = 0;
  double field_s = 0.0;
  std::size_t grazing_hits = 0;
  for (auto _ : state) {
    // Half random and through collisions, half grazing a contact (collision_scenes.hpp).
    auto motions = test::free_ended_motions(f.scene, *f.fcl, count - count / 2, 7);
    const auto grazing = test::grazing_motions(f.scene, *f.fcl, count / 2, 8);
    motions.insert(motions.end(), grazing.begin(), grazing.end());
    for (std::size_t m = 0; m < motions.size(); ++m) {
      const auto& [qa, qb] = motions[m];
      const bool dense = test::dense_collides(*f.fcl, f.scene.robot, radii, qa, qb, 0.01);
      const auto begin = std::chrono::steady_clock::now();
      const auto r = f.field->check_motion(qa, qb);
      field_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
      dense_hits += dense ? 1 : 0;
      grazing_hits += dense && m >= count - count / 2 ? 1 : 0;
      field_hits += r.collision ? 1 : 0;
      missed += dense && !r.collision ? 1 : 0;
      no_fcl += r.fcl_queries == 0 ? 1 : 0;
      no_fcl_free += r.fcl_queries == 0 && !r.collision ? 1 : 0;
      fcl_queries += r.fcl_queries;
      env_no_fcl += env_only.check_motion(qa, qb).fcl_queries == 0 ? 1 : 0;
    }
  }
  state.SetLabel(kSceneNames[state.range(0)]);
  const auto n = static_cast<double>(count);
  state.counters["motions"] = n;
  state.counters["dense_hits"] = static_cast<double>(dense_hits);
  state.counters["grazing_hits"] = static_cast<double>(grazing_hits);
  state.counters["field_hits"] = static_cast<double>(field_hits);
  state.counters["missed"] = static_cast<double>(missed);
  // Motions the field checker settled without one FCL call, of all and of the free ones.
  state.counters["no_fcl"] = static_cast<double>(no_fcl) / n;
  state.counters["no_fcl_of_free"] =
      static_cast<double>(no_fcl_free) / static_cast<double>(count - field_hits);
  state.counters["field_us/motion"] = 1e6 * field_s / n;
  state.counters["fcl_calls/motion"] = static_cast<double>(fcl_queries) / n;
  state.counters["no_fcl_env_only"] = static_cast<double>(env_no_fcl) / n;
}
BENCHMARK(BM_MissedCollisions)
    ->DenseRange(0, 2)
    ->ArgName("scene")
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

// Checker construction with the spheres made (arg 0) or read from a cached sphere model (arg 1:
// the fingerprint from the meshes, the file parsed and checked, as apps::read_sphere_cache
// does), the field given in both (as from the scene folder's cache), so that the difference is
// the spheres'.
void BM_SphereCache(benchmark::State& state) {
  namespace planning = sightline::planning;
  auto scene = make_scene(static_cast<int>(state.range(0)));
  const CollisionChecker first(scene.robot, scene.env, {});
  scene.env.field = first.field();
  std::ostringstream file;
  planning::write_sphere_model(file, *first.sphere_model());
  const std::string bytes = file.str();
  for (auto _ : state) {
    CollisionChecker::Options options;
    if (state.range(1) == 1) {
      std::istringstream in(bytes);
      const auto expected = planning::sphere_model_fingerprint(scene.robot, options.spheres);
      options.sphere_model = std::make_shared<const planning::SphereModel>(
          planning::read_sphere_model(in, "cache", expected));
    }
    CollisionChecker checker(scene.robot, scene.env, options);
    if (state.range(1) == 1 && !checker.sphere_model_reused()) state.SkipWithError("not reused");
    benchmark::DoNotOptimize(checker);
  }
  state.SetLabel(std::string(kSceneNames[state.range(0)]) +
                 (state.range(1) == 0 ? " spheres made" : " spheres cached"));
}
BENCHMARK(BM_SphereCache)
    ->ArgsProduct({{0, 2}, {0, 1}})
    ->ArgNames({"scene", "cached"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The field after a scene change, rebuilt (arg 0) or updated locally (arg 1,
// DistanceField::updated), with distances clamped at 0.3 m in both: the octree scene's occupied
// leaves within a 20 cm cube around the pillar's top are moved by 10 cm along x (leaves
// removed and added, as a re-scan of a moved object would give).
void BM_FieldUpdate(benchmark::State& state) {
  namespace planning = sightline::planning;
  const auto scene = test::exp3_octree();
  planning::FieldObstacles before;
  for (const auto& m : scene.env.meshes) before.meshes.push_back(&m.mesh);
  for (auto it = scene.env.octree->begin_leafs(), end = scene.env.octree->end_leafs(); it != end;
       ++it) {
    if (!scene.env.octree->isNodeOccupied(*it)) continue;
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * it.getSize());
    before.boxes.emplace_back(c - half, c + half);
  }
  // The cube: around the occupied leaf nearest the middle of the obstacles' box's top half.
  Eigen::AlignedBox3d all;
  for (const auto& b : before.boxes) all.extend(b);
  const Eigen::Vector3d aim = all.center() + Eigen::Vector3d(0, 0, 0.25 * all.sizes().z());
  Eigen::Vector3d centre = before.boxes[0].center();
  for (const auto& b : before.boxes) {
    if ((b.center() - aim).norm() < (centre - aim).norm()) centre = b.center();
  }
  const Eigen::AlignedBox3d cube(centre - Eigen::Vector3d::Constant(0.1),
                                 centre + Eigen::Vector3d::Constant(0.1));
  const Eigen::Vector3d shift(0.1, 0, 0);
  planning::FieldObstacles after = before;
  after.boxes.clear();
  std::vector<Eigen::AlignedBox3d> changed;
  std::size_t moved = 0;
  for (const auto& b : before.boxes) {
    if (cube.contains(b.center())) {
      changed.push_back(b);
      changed.push_back(b.translated(shift));
      after.boxes.push_back(b.translated(shift));
      ++moved;
    } else {
      after.boxes.push_back(b);
    }
  }
  // One box around each side of the change suffices (they hold every moved leaf).
  Eigen::AlignedBox3d removed, added;
  for (std::size_t i = 0; i < changed.size(); i += 2) {
    removed.extend(changed[i]);
    added.extend(changed[i + 1]);
  }
  const planning::DistanceField::Options options{.max_distance = 0.3};
  const planning::DistanceField old_field(before, options);
  planning::DistanceField::UpdateStats stats;
  bool equal = true;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      planning::DistanceField field(after, options);
      benchmark::DoNotOptimize(field);
    } else {
      const auto field = old_field.updated(after, {removed, added}, options, &stats);
      state.PauseTiming();
      std::ostringstream a, b;
      field.write(a);
      planning::DistanceField(after, options).write(b);
      equal = equal && a.str() == b.str();
      state.ResumeTiming();
    }
  }
  if (!equal) state.SkipWithError("the updated field differs from the rebuilt one");
  state.SetLabel(state.range(0) == 0 ? "rebuilt" : "updated locally");
  const auto& size = old_field.size();
  state.counters["grid_cells"] = static_cast<double>(size[0] * size[1] * size[2]);
  state.counters["leaves_moved"] = static_cast<double>(moved);
  state.counters["cells_computed"] = static_cast<double>(stats.cells_computed);
  state.counters["local"] = stats.local ? 1 : 0;
}
BENCHMARK(BM_FieldUpdate)
    ->DenseRange(0, 1)
    ->ArgName("local")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();  // the transforms run on all cores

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
