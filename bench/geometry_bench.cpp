// Google Benchmark programs for the occlusion boundary and its baselines.
//
// Each measured figure has its baseline registered beside it, so one run gives both:
//   - boundary build (full) beside the rebuild of one moved occluder (set_occluder);
//   - distance(p) beside the brute-force distance over every boundary triangle;
//   - closest(p, hint) along a trajectory beside closest(p) and distance(p) on the same points;
//   - visible(p, 0) beside the ray-cast LineOfSightOracle::occluded(p, target), and the parity
//     crossing count (shadow_depth) the thesis's valence test uses.
//
// Query points are pre-generated with a fixed seed, inside the scene's sample box and within
// 0.9 * radius of every target (the ball the boundary represents).

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "oracles.hpp"
#include "scenes.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/mesh.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/geometry/scene.hpp"

namespace {

using Eigen::Vector3d;
using sightline::geometry::LineOfSightOracle;
using sightline::geometry::Occluder;
using sightline::geometry::OcclusionBoundary;
using sightline::geometry::TriangleMesh;
using sightline::test::TestScene;

constexpr std::size_t kPoints = 4096;  // power of two: index with a mask
constexpr std::size_t kPointMask = kPoints - 1;
constexpr unsigned kSeed = 2009;
constexpr double kTrajectoryStep = 0.005;     // [m] between consecutive trajectory points
constexpr double kTrajectoryMinLength = 1.0;  // [m]

double as_double(std::size_t n) { return static_cast<double>(n); }

std::size_t occluder_triangles(const std::vector<Occluder>& occluders) {
  std::size_t n = 0;
  for (const auto& o : occluders) n += o.mesh.triangles.size();
  return n;
}

using sightline::test::PointSampler;

// Uniform 1-to-4 midpoint subdivision: stays closed and outward-oriented (midpoints are shared
// between the two faces of an edge), the shape does not change, the triangle count quadruples.
TriangleMesh subdivided(const TriangleMesh& mesh) {
  TriangleMesh out;
  out.vertices = mesh.vertices;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
  const auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::minmax(a, b);
    const auto [it, inserted] = midpoints.try_emplace(
        {key.first, key.second}, static_cast<std::uint32_t>(out.vertices.size()));
    if (inserted) out.vertices.push_back(0.5 * (mesh.vertices[a] + mesh.vertices[b]));
    return it->second;
  };
  for (const auto& t : mesh.triangles) {
    const std::uint32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]),
                        ca = midpoint(t[2], t[0]);
    out.triangles.push_back({t[0], ab, ca});
    out.triangles.push_back({ab, t[1], bc});
    out.triangles.push_back({ca, bc, t[2]});
    out.triangles.push_back({ab, bc, ca});
  }
  return out;
}

enum class SceneId { car_body, s_panel, s_panel_r25, s_panel_fine, three_panels };

TestScene make_scene(SceneId id) {
  switch (id) {
    case SceneId::car_body:
      return sightline::test::car_body_scene();
    case SceneId::s_panel:
    case SceneId::s_panel_r25:
      return sightline::test::s_panel_scene();
    case SceneId::s_panel_fine: {
      // The S panel subdivided twice: a boundary of the size of the SPEC's 616-triangle
      // experiment-3-like panel (same shape, 16x the faces).
      TestScene s = sightline::test::s_panel_scene();
      s.name = "s_panel_fine";
      for (auto& o : s.occluders) o.mesh = subdivided(subdivided(o.mesh));
      return s;
    }
    case SceneId::three_panels:
      return sightline::test::three_panels_scene();
  }
  return sightline::test::box_scene();
}

OcclusionBoundary::Options make_options(SceneId id) {
  OcclusionBoundary::Options options;  // library defaults: radius 5 m, no caps
  // The SPEC's "where the time goes" panel had its separating faces clipped at 2.5 m.
  if (id == SceneId::s_panel_r25 || id == SceneId::s_panel_fine) options.radius = 2.5;
  return options;
}

// Everything a query benchmark needs, built once per scene (outside the timed loops).
struct SceneContext {
  explicit SceneContext(SceneId id)
      : scene(make_scene(id)),
        boundary(scene.occluders, scene.targets, make_options(id)),
        surface(boundary.surface().mesh),
        oracle(scene.occluders) {
    PointSampler sampler(scene, boundary.options().radius, kSeed);
    points.reserve(kPoints);
    for (std::size_t i = 0; i < kPoints; ++i) points.push_back(sampler.next());
    std::size_t n_visible = 0;
    for (const auto& p : points) n_visible += boundary.visible(p, 0) ? 1u : 0u;
    visible_fraction = as_double(n_visible) / as_double(kPoints);

    // A straight line between two sample points at least 1 m apart (box and ball are convex,
    // so the whole segment is valid), walked forward and back so that every point's
    // predecessor -- including at the wrap-around -- is a neighbour one step away.
    Vector3d a = sampler.next(), b = sampler.next();
    while ((b - a).norm() < kTrajectoryMinLength) b = sampler.next();
    const auto steps = static_cast<std::size_t>((b - a).norm() / kTrajectoryStep);
    trajectory_length = (b - a).norm();
    for (std::size_t i = 0; i <= steps; ++i) {
      trajectory.push_back(a + (b - a) * (as_double(i) / as_double(steps)));
    }
    for (std::size_t i = steps; i-- > 1;) trajectory.push_back(trajectory[i]);

    // What is timed must be right: the fast answers agree with their baselines.
    for (std::size_t i = 0; i < 256; ++i) {
      const Vector3d& p = points[i];
      const double expected = sightline::test::brute_force_distance(surface, p);
      if (std::abs(boundary.distance(p) - expected) > 1e-9) error = "distance != brute force";
      if (expected > 0.01 && boundary.visible(p, 0) == oracle.occluded(p, scene.targets[0])) {
        error = "visible != !oracle.occluded";
      }
    }
  }

  void add_counters(benchmark::State& state) const {
    if (!error.empty()) state.SkipWithError(error.c_str());
    const auto s = boundary.stats();
    state.counters["boundary_tris"] = as_double(s.triangles);
    state.counters["components"] = as_double(s.components);
    state.counters["radius_m"] = boundary.options().radius;
  }

  TestScene scene;
  OcclusionBoundary boundary;
  TriangleMesh surface;
  LineOfSightOracle oracle;
  std::vector<Vector3d> points;
  std::vector<Vector3d> trajectory;
  double trajectory_length = 0.0;
  double visible_fraction = 0.0;
  std::string error;  // non-empty if a fast answer disagreed with its baseline
};

const SceneContext& context(SceneId id) {
  static const SceneContext car_body(SceneId::car_body);
  static const SceneContext s_panel(SceneId::s_panel);
  static const SceneContext s_panel_r25(SceneId::s_panel_r25);
  static const SceneContext s_panel_fine(SceneId::s_panel_fine);
  static const SceneContext three_panels(SceneId::three_panels);
  switch (id) {
    case SceneId::car_body:
      return car_body;
    case SceneId::s_panel:
      return s_panel;
    case SceneId::s_panel_r25:
      return s_panel_r25;
    case SceneId::s_panel_fine:
      return s_panel_fine;
    case SceneId::three_panels:
      return three_panels;
  }
  return s_panel;
}

// ---------------------------------------------------------------------------------------------
// Boundary construction.

void BM_BoundaryBuild(benchmark::State& state, SceneId id) {
  const TestScene scene = make_scene(id);
  const auto options = make_options(id);
  OcclusionBoundary::Stats stats;
  for (auto _ : state) {
    // The constructor takes the occluders by value: the copy (a few hundred vertices) is in.
    OcclusionBoundary b(scene.occluders, scene.targets, options);
    stats = b.stats();
    benchmark::DoNotOptimize(stats);
  }
  state.counters["occluders"] = as_double(scene.occluders.size());
  state.counters["occluder_tris"] = as_double(occluder_triangles(scene.occluders));
  state.counters["boundary_tris"] = as_double(stats.triangles);
  state.counters["boundary_polys"] = as_double(stats.polygons());
  state.counters["components"] = as_double(stats.components);
  state.SetItemsProcessed(state.iterations());
}

// Replaces one occluder by a copy moved by +-1 cm (alternating), as a scene update would.
void BM_SetOccluder(benchmark::State& state, SceneId id, std::string moved_id, Vector3d shift) {
  const TestScene scene = make_scene(id);
  OcclusionBoundary b(scene.occluders, scene.targets, make_options(id));
  const auto it = std::find_if(scene.occluders.begin(), scene.occluders.end(),
                               [&](const Occluder& o) { return o.id == moved_id; });
  if (it == scene.occluders.end()) {
    state.SkipWithError("no such occluder");
    return;
  }
  const Occluder there{it->id, sightline::geometry::transformed(
                                   it->mesh, Eigen::Isometry3d(Eigen::Translation3d(shift)))};
  const Occluder back = *it;
  std::size_t built = 0;
  bool flip = false;
  for (auto _ : state) {
    built = b.set_occluder(flip ? back : there);  // the by-value copy is in
    flip = !flip;
    benchmark::DoNotOptimize(built);
  }
  state.counters["moved_occluder_tris"] = as_double(it->mesh.triangles.size());
  state.counters["components_rebuilt"] = as_double(built);
  state.counters["boundary_tris"] = as_double(b.stats().triangles);
  state.SetItemsProcessed(state.iterations());
}

// ---------------------------------------------------------------------------------------------
// Distance.

void BM_Distance(benchmark::State& state, SceneId id) {
  const auto& c = context(id);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.boundary.distance(c.points[i]));
    i = (i + 1) & kPointMask;
  }
  c.add_counters(state);
  state.SetItemsProcessed(state.iterations());
}

void BM_DistanceBruteForce(benchmark::State& state, SceneId id) {
  const auto& c = context(id);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sightline::test::brute_force_distance(c.surface, c.points[i]));
    i = (i + 1) & kPointMask;
  }
  c.add_counters(state);
  state.SetItemsProcessed(state.iterations());
}

void add_trajectory_counters(benchmark::State& state, const SceneContext& c) {
  c.add_counters(state);
  state.counters["traj_points"] = as_double(c.trajectory.size());
  state.counters["traj_step_m"] = kTrajectoryStep;
}

void BM_ClosestTrajectoryHint(benchmark::State& state, SceneId id) {
  const auto& c = context(id);
  const std::size_t n = c.trajectory.size();
  OcclusionBoundary::Closest previous = c.boundary.closest(c.trajectory[n - 1]);
  std::size_t i = 0;
  for (auto _ : state) {
    previous = c.boundary.closest(c.trajectory[i], previous);
    benchmark::DoNotOptimize(previous);
    if (++i == n) i = 0;
  }
  add_trajectory_counters(state, c);
  state.SetItemsProcessed(state.iterations());
}

void BM_ClosestTrajectory(benchmark::State& state, SceneId id) {
  const auto& c = context(id);
  const std::size_t n = c.trajectory.size();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.boundary.closest(c.trajectory[i]));
    if (++i == n) i = 0;
  }
  add_trajectory_counters(state, c);
  state.SetItemsProcessed(state.iterations());
}

void BM_DistanceTrajectory(benchmark::State& state, SceneId id) {
  const auto& c = context(id);
  const std::size_t n = c.trajectory.size();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.boundary.distance(c.trajectory[i]));
    if (++i == n) i = 0;
  }
  add_trajectory_counters(state, c);
  state.SetItemsProcessed(state.iterations());
}

void BM_ClosestRandom(benchmark::State& state, SceneId id) {
  const auto& c = context(id);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.boundary.closest(c.points[i]));
    i = (i + 1) & kPointMask;
  }
  c.add_counters(state);
  state.SetItemsProcessed(state.iterations());
}

// ---------------------------------------------------------------------------------------------
// Visibility.

void add_visibility_counters(benchmark::State& state, const SceneContext& c) {
  c.add_counters(state);
  state.counters["occluder_tris"] = as_double(occluder_triangles(c.scene.occluders));
  state.counters["front_faces"] = as_double(c.boundary.stats().front_faces);
  state.counters["visible_frac"] = c.visible_fraction;
}

void BM_Visible(benchmark::State& state, SceneId id) {
  const auto& c = context(id);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.boundary.visible(c.points[i], 0));
    i = (i + 1) & kPointMask;
  }
  add_visibility_counters(state, c);
  state.SetItemsProcessed(state.iterations());
}

void BM_OracleOccluded(benchmark::State& state, SceneId id) {
  const auto& c = context(id);
  const Vector3d target = c.scene.targets[0];
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.oracle.occluded(c.points[i], target));
    i = (i + 1) & kPointMask;
  }
  add_visibility_counters(state, c);
  state.SetItemsProcessed(state.iterations());
}

void BM_ShadowDepth(benchmark::State& state, SceneId id) {
  const auto& c = context(id);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.boundary.shadow_depth(c.points[i], 0));
    i = (i + 1) & kPointMask;
  }
  add_visibility_counters(state, c);
  state.SetItemsProcessed(state.iterations());
}

// `sightline classify` of one point with k targets (visible from each, then the distance to the
// boundary of all), against a box subdivided to 196,608 triangles, each target seeing the same
// two sides of it; beside it, the baseline of linear cost: the same point classified against
// k one-target boundaries, one per target (issue #21: k targets <= 1.2 x that).
struct ClassifyContext {
  explicit ClassifyContext(std::size_t targets) {
    TriangleMesh box = sightline::geometry::make_box({-0.3, -0.3, 0.5}, {0.3, 0.3, 1.1});
    for (int i = 0; i < 7; ++i) box = subdivided(box);
    triangles = box.triangles.size();
    const std::vector<Occluder> occluders{{"box", box}};
    std::vector<Vector3d> at;
    for (std::size_t t = 0; t < targets; ++t)
      at.emplace_back(0.85, 0.85, 0.6 + 0.4 * as_double(t) / as_double(targets));
    all = std::make_unique<OcclusionBoundary>(occluders, at, OcclusionBoundary::Options{});
    for (const auto& t : at) {
      singles.push_back(std::make_unique<OcclusionBoundary>(occluders, std::vector<Vector3d>{t},
                                                            OcclusionBoundary::Options{}));
    }
    std::mt19937 rng(kSeed);
    std::uniform_real_distribution<double> xy(-2.0, 2.0), z(0.0, 2.0);
    while (points.size() < kPoints) {
      const Vector3d p(xy(rng), xy(rng), z(rng));
      const bool inside =
          std::abs(p.x()) < 0.3 && std::abs(p.y()) < 0.3 && p.z() > 0.5 && p.z() < 1.1;
      if (!inside) points.push_back(p);
    }
  }
  std::size_t triangles = 0;
  std::unique_ptr<OcclusionBoundary> all;                   // the k targets in one boundary
  std::vector<std::unique_ptr<OcclusionBoundary>> singles;  // one boundary per target
  std::vector<Vector3d> points;
};

const ClassifyContext& classify_context(std::size_t targets) {
  static std::map<std::size_t, std::unique_ptr<ClassifyContext>> contexts;
  auto& c = contexts[targets];
  if (!c) c = std::make_unique<ClassifyContext>(targets);
  return *c;
}

void BM_Classify(benchmark::State& state, std::size_t targets, bool singles) {
  const auto& c = classify_context(targets);
  std::size_t i = 0, visible = 0;
  for (auto _ : state) {
    const Vector3d& p = c.points[i];
    if (singles) {
      double d = std::numeric_limits<double>::infinity();
      for (const auto& b : c.singles) {
        visible += b->visible(p, 0);
        d = std::min(d, b->distance(p));
      }
      benchmark::DoNotOptimize(d);
    } else {
      for (std::size_t t = 0; t < targets; ++t) visible += c.all->visible(p, t);
      benchmark::DoNotOptimize(c.all->distance(p));
    }
    i = (i + 1) & kPointMask;
  }
  state.counters["targets"] = as_double(targets);
  state.counters["occluder_tris"] = as_double(c.triangles);
  state.counters["boundary_tris"] = as_double(c.all->stats().triangles);
  state.counters["visible_frac"] =
      as_double(visible) / as_double(std::max<std::size_t>(state.iterations() * targets, 1));
  state.SetItemsProcessed(state.iterations());
}

// ---------------------------------------------------------------------------------------------
// Registration: each figure with its baseline right after it.

void register_all() {
  using benchmark::kMicrosecond;
  // Experiment 4 (three panels); the thesis: 0.7 ms for a 72-triangle occluder mesh.
  benchmark::RegisterBenchmark("BoundaryBuild/three_panels", BM_BoundaryBuild,
                               SceneId::three_panels)
      ->Unit(kMicrosecond);
  benchmark::RegisterBenchmark("SetOccluder/three_panels/panel_b", BM_SetOccluder,
                               SceneId::three_panels, std::string("panel_b"), Vector3d(0.01, 0, 0))
      ->Unit(kMicrosecond);
  // The other two scenes, for scale.
  benchmark::RegisterBenchmark("BoundaryBuild/s_panel", BM_BoundaryBuild, SceneId::s_panel)
      ->Unit(kMicrosecond);
  benchmark::RegisterBenchmark("BoundaryBuild/s_panel_fine", BM_BoundaryBuild,
                               SceneId::s_panel_fine)
      ->Unit(kMicrosecond);
  benchmark::RegisterBenchmark("BoundaryBuild/car_body", BM_BoundaryBuild, SceneId::car_body)
      ->Unit(kMicrosecond);
  benchmark::RegisterBenchmark("SetOccluder/car_body/front", BM_SetOccluder, SceneId::car_body,
                               std::string("front"), Vector3d(0.01, 0, 0))
      ->Unit(kMicrosecond);

  const std::pair<const char*, SceneId> query_scenes[] = {
      {"car_body", SceneId::car_body},
      {"s_panel", SceneId::s_panel},
      {"s_panel_r2.5", SceneId::s_panel_r25},
      {"s_panel_fine", SceneId::s_panel_fine},
  };
  for (const auto& [name, id] : query_scenes) {
    const std::string n(name);
    benchmark::RegisterBenchmark(("Distance/random/" + n).c_str(), BM_Distance, id)
        ->Unit(kMicrosecond);
    benchmark::RegisterBenchmark(("DistanceBruteForce/random/" + n).c_str(), BM_DistanceBruteForce,
                                 id)
        ->Unit(kMicrosecond);
    benchmark::RegisterBenchmark(("Closest/random/" + n).c_str(), BM_ClosestRandom, id)
        ->Unit(kMicrosecond);
    benchmark::RegisterBenchmark(("ClosestHint/trajectory/" + n).c_str(), BM_ClosestTrajectoryHint,
                                 id)
        ->Unit(kMicrosecond);
    benchmark::RegisterBenchmark(("Closest/trajectory/" + n).c_str(), BM_ClosestTrajectory, id)
        ->Unit(kMicrosecond);
    benchmark::RegisterBenchmark(("Distance/trajectory/" + n).c_str(), BM_DistanceTrajectory, id)
        ->Unit(kMicrosecond);
  }
  for (const auto& [name, id] : query_scenes) {
    if (id == SceneId::s_panel_r25) continue;  // visibility uses front faces only: radius-free
    const std::string n(name);
    benchmark::RegisterBenchmark(("Visible/" + n).c_str(), BM_Visible, id)->Unit(kMicrosecond);
    benchmark::RegisterBenchmark(("OracleOccluded/" + n).c_str(), BM_OracleOccluded, id)
        ->Unit(kMicrosecond);
    benchmark::RegisterBenchmark(("ShadowDepth/" + n).c_str(), BM_ShadowDepth, id)
        ->Unit(kMicrosecond);
  }
  // Classify with 1, 3 and 10 targets, each beside k one-target boundaries.
  for (const std::size_t targets : {1u, 3u, 10u}) {
    const std::string n = "box196k/targets:" + std::to_string(targets);
    benchmark::RegisterBenchmark(("Classify/" + n).c_str(), BM_Classify, targets, false)
        ->Unit(kMicrosecond);
    benchmark::RegisterBenchmark(("ClassifyOneTargetEach/" + n).c_str(), BM_Classify, targets, true)
        ->Unit(kMicrosecond);
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
