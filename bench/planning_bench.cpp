// Google Benchmark programs for the planning layer (robot model and collision checking) on the
// CRS A465 of experiments 2-4, each beside its baseline in the same run:
//   - FK: sensor_pose(q) and link_poses(q, X) beside a hand-written chain of Eigen products;
//   - segment bounds: segment_bounds(qa, qb) and camera_frame_bound(qa, qb, target) beside the
//     sensor's actual arc length measured with 100 FK samples per segment (what the bound saves),
//     with the tightness of the pose-aware bound (pose_aware / worst_case) as a counter;
//   - collision per configuration: CollisionChecker::check(q) and clearance(q) in the
//     experiment-3 workcell (the S panel, a pillar, a floor), and the same against one obstacle
//     at a time or none, to show where the time goes;
//   - collision per motion: check_motion(qa, qb) beside naive discrete checking with check(q)
//     at a fixed joint-space step of 0.01 rad along the same segments;
//   - motion visibility: evaluate_motion on the same fixed-seed edges (experiment-3 workcell,
//     occlusion by the S panel plus the field of view) with the adaptive segmentation under the
//     pose-aware and the worst-case bound, beside dense ray-cast sampling over the bounds and the
//     ideal dense sampler (ray casts epsilon / 2 apart along the true arcs, measured with FK);
//     three edge sets, short random motions, roadmap-like task-space neighbours between
//     FOV-screened nodes, and the edges of a local roadmap (build_roadmap's default rule);
//   - roadmap build (opt-in, SIGHTLINE_BENCH_ROADMAP=1): build_roadmap at the thesis's
//     experiment-3 size (5000 FOV-screened nodes, k = 20, all cores, seed 1) in the same
//     workcell, task-space neighbours beside joint-space neighbours, each built once.
//
// Configurations are pre-generated with a fixed seed, uniform within the joint limits; short
// segments are qb = qa + 0.1 * (r - qa) for another such configuration r (inside the limits:
// the joint-limit box is convex).

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <string_view>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "scenes.hpp"
#include "sightline/geometry/frustum.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/geometry/scene.hpp"
#include "sightline/planning/collision.hpp"
#include "sightline/planning/distance_field.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/replanning.hpp"
#include "sightline/planning/roadmap.hpp"
#include "sightline/planning/robot_model.hpp"

namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using Eigen::VectorXd;
using sightline::planning::CollisionChecker;
using sightline::planning::Environment;
using sightline::planning::Link;
using sightline::planning::NeighbourMetric;
using sightline::planning::RobotModel;
using sightline::planning::SegmentBounds;
using sightline::planning::SensorMount;

constexpr std::size_t kConfigs = 4096;  // power of two: index with a mask
constexpr std::size_t kConfigMask = kConfigs - 1;
constexpr std::size_t kSegments = 1024;
constexpr std::size_t kSegmentMask = kSegments - 1;
constexpr std::size_t kMotionSegments = 256;
constexpr std::size_t kMotionMask = kMotionSegments - 1;
constexpr unsigned kSeed = 2009;
constexpr double kShortFraction = 0.1;    // qb = qa + kShortFraction * (r - qa)
constexpr int kDenseSamples = 100;        // FK samples per segment for the measured arc length
constexpr double kNaiveStep = 0.01;       // [rad] joint-space (Euclidean) step of the naive check
const Vector3d kTarget(0.02, 0.01, 1.8);  // experiment 3's target (s_panel_scene)

double as_double(std::size_t n) { return static_cast<double>(n); }

// datasets/robots/crs_a465/mount.yaml, built in code (the YAML reader lives in apps).
SensorMount crs_a465_mount() {
  SensorMount m;
  m.base_link = "base_link";
  m.sensor_link = "tool0";
  m.X_LC = Isometry3d::Identity();
  m.X_LC.translation() = Vector3d(0.0, 0.0, 0.05);  // rpy (0, 0, 0)
  m.field_of_view.horizontal_fov = 1.081;
  m.field_of_view.vertical_fov = 0.846;
  m.field_of_view.near = 0.05;
  m.field_of_view.far = 4.0;
  return m;
}

const RobotModel& robot() {
  static const RobotModel model =
      RobotModel::from_urdf_file(std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets" /
                                     "robots" / "crs_a465" / "crs_a465.urdf",
                                 crs_a465_mount());
  return model;
}

// Uniform configurations within the joint limits, and short segments from them.
class ConfigSampler {
 public:
  ConfigSampler(const RobotModel& model, unsigned seed) : model_(model), rng_(seed) {}
  VectorXd next() {
    VectorXd q(static_cast<Eigen::Index>(model_.dof()));
    for (std::size_t j = 0; j < model_.dof(); ++j) {
      const auto& joint = model_.joints()[j];
      q[static_cast<Eigen::Index>(j)] =
          std::uniform_real_distribution<double>(joint.lower, joint.upper)(rng_);
    }
    return q;
  }
  VectorXd short_step_from(const VectorXd& qa) { return qa + kShortFraction * (next() - qa); }

 private:
  const RobotModel& model_;
  std::mt19937 rng_;
};

struct Segment {
  VectorXd qa, qb;
};

// ---------------------------------------------------------------------------------------------
// Forward kinematics.

// Baseline: the base-to-sensor path walked link by link with plain Eigen products (one
// AngleAxis per joint), as one would write it without precomputation.
class HandChain {
 public:
  explicit HandChain(const RobotModel& model) : X_LC_(model.mount().X_LC) {
    std::vector<const Link*> path;
    for (int k = model.link_index(model.mount().sensor_link); k > 0;
         k = model.links()[static_cast<std::size_t>(k)].parent) {
      path.push_back(&model.links()[static_cast<std::size_t>(k)]);
    }
    std::reverse(path.begin(), path.end());
    for (const Link* l : path) steps_.push_back(*l);
  }
  Isometry3d sensor_pose(const VectorXd& q) const {
    Isometry3d X = Isometry3d::Identity();
    for (const Link& l : steps_) {
      X = X * l.X_PJ;
      const double value = l.dof < 0 ? l.offset : l.multiplier * q[l.dof] + l.offset;
      if (l.motion == Link::Motion::revolute) {
        X = X * Eigen::AngleAxisd(value, l.axis_J);
      } else if (l.motion == Link::Motion::prismatic) {
        X = X * Eigen::Translation3d(value * l.axis_J);
      }
    }
    return X * X_LC_;
  }

 private:
  std::vector<Link> steps_;
  Isometry3d X_LC_;
};

struct FkContext {
  FkContext() : chain(robot()) {
    ConfigSampler sampler(robot(), kSeed);
    for (std::size_t i = 0; i < kConfigs; ++i) configs.push_back(sampler.next());
    const auto sensor = static_cast<std::size_t>(robot().link_index(robot().mount().sensor_link));
    std::vector<Isometry3d> X_WL(robot().links().size());
    // What is timed must be right: the three FK paths agree.
    for (std::size_t i = 0; i < 256; ++i) {
      const Isometry3d X = robot().sensor_pose(configs[i]);
      robot().link_poses(configs[i], X_WL);
      if (!(X.matrix() - (X_WL[sensor] * robot().mount().X_LC).matrix()).isZero(1e-12)) {
        error = "sensor_pose != link_poses * X_LC";
      }
      if (!(X.matrix() - chain.sensor_pose(configs[i]).matrix()).isZero(1e-12)) {
        error = "sensor_pose != hand-written chain";
      }
    }
  }
  void add_counters(benchmark::State& state) const {
    if (!error.empty()) state.SkipWithError(error.c_str());
    state.counters["dof"] = as_double(robot().dof());
    state.counters["links"] = as_double(robot().links().size());
  }
  HandChain chain;
  std::vector<VectorXd> configs;
  std::string error;
};

const FkContext& fk_context() {
  static const FkContext c;
  return c;
}

void BM_SensorPose(benchmark::State& state) {
  const auto& c = fk_context();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(robot().sensor_pose(c.configs[i]));
    i = (i + 1) & kConfigMask;
  }
  c.add_counters(state);
  state.SetItemsProcessed(state.iterations());
}

void BM_LinkPoses(benchmark::State& state) {
  const auto& c = fk_context();
  std::vector<Isometry3d> X_WL(robot().links().size());
  std::size_t i = 0;
  for (auto _ : state) {
    robot().link_poses(c.configs[i], X_WL);
    benchmark::DoNotOptimize(X_WL.data());
    benchmark::ClobberMemory();
    i = (i + 1) & kConfigMask;
  }
  c.add_counters(state);
  state.SetItemsProcessed(state.iterations());
}

void BM_HandChain(benchmark::State& state) {
  const auto& c = fk_context();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.chain.sensor_pose(c.configs[i]));
    i = (i + 1) & kConfigMask;
  }
  c.add_counters(state);
  state.SetItemsProcessed(state.iterations());
}

// ---------------------------------------------------------------------------------------------
// Segment bounds.

// The sensor's arc length along qa -> qb, measured with kDenseSamples FK samples (a polyline:
// a lower bound on the true arc length, converging to it).
double dense_arc_length(const RobotModel& model, const Segment& s, VectorXd& q) {
  double length = 0.0;
  Vector3d previous = model.sensor_pose(s.qa).translation();
  for (int k = 1; k < kDenseSamples; ++k) {
    const double tau = static_cast<double>(k) / static_cast<double>(kDenseSamples - 1);
    q = s.qa + tau * (s.qb - s.qa);
    const Vector3d p = model.sensor_pose(q).translation();
    length += (p - previous).norm();
    previous = p;
  }
  return length;
}

// The same for the target as seen in the camera frame (what camera_frame_bound bounds).
double dense_camera_arc_length(const RobotModel& model, const Segment& s, VectorXd& q) {
  double length = 0.0;
  Vector3d previous = model.sensor_pose(s.qa).inverse() * kTarget;
  for (int k = 1; k < kDenseSamples; ++k) {
    const double tau = static_cast<double>(k) / static_cast<double>(kDenseSamples - 1);
    q = s.qa + tau * (s.qb - s.qa);
    const Vector3d p = model.sensor_pose(q).inverse() * kTarget;
    length += (p - previous).norm();
    previous = p;
  }
  return length;
}

struct BoundsContext {
  BoundsContext() {
    ConfigSampler sampler(robot(), kSeed + 1);
    for (std::size_t i = 0; i < kSegments; ++i) {
      VectorXd qa = sampler.next();
      VectorXd qb = sampler.short_step_from(qa);
      segments.push_back({std::move(qa), std::move(qb)});
    }
    VectorXd q(static_cast<Eigen::Index>(robot().dof()));
    for (const auto& s : segments) {
      const SegmentBounds b = robot().segment_bounds(s.qa, s.qb);
      const double measured = dense_arc_length(robot(), s, q);
      if (!(measured <= b.pose_aware * (1 + 1e-9) && b.pose_aware <= b.worst_case * (1 + 1e-12))) {
        error = "measured arc length > pose-aware bound, or pose-aware > worst case";
      }
      pose_over_worst += b.pose_aware / b.worst_case;
      measured_over_pose += measured / b.pose_aware;
      measured_over_worst += measured / b.worst_case;
      mean_joint_step += (s.qb - s.qa).norm();
      mean_measured += measured;
      mean_pose_aware += b.pose_aware;
      mean_worst_case += b.worst_case;
      const double camera_bound = robot().camera_frame_bound(s.qa, s.qb, kTarget);
      const double camera_measured = dense_camera_arc_length(robot(), s, q);
      if (!(camera_measured <= camera_bound * (1 + 1e-9)))
        error = "camera-frame arc length > its bound";
      mean_camera_bound += camera_bound;
      mean_camera_measured += camera_measured;
      camera_measured_over_bound += camera_measured / camera_bound;
    }
    for (double* v : {&pose_over_worst, &measured_over_pose, &measured_over_worst, &mean_joint_step,
                      &mean_measured, &mean_pose_aware, &mean_worst_case, &mean_camera_bound,
                      &mean_camera_measured, &camera_measured_over_bound}) {
      *v /= as_double(kSegments);
    }
  }
  void add_counters(benchmark::State& state) const {
    if (!error.empty()) state.SkipWithError(error.c_str());
    state.counters["pose/worst"] = pose_over_worst;
    state.counters["measured/pose"] = measured_over_pose;
    state.counters["measured/worst"] = measured_over_worst;
    state.counters["dq_rad"] = mean_joint_step;
    state.counters["arc_m"] = mean_measured;
    state.counters["pose_m"] = mean_pose_aware;
    state.counters["worst_m"] = mean_worst_case;
    state.counters["cam_m"] = mean_camera_bound;
    state.counters["cam_arc_m"] = mean_camera_measured;
    state.counters["cam_arc/cam"] = camera_measured_over_bound;
  }
  std::vector<Segment> segments;
  double pose_over_worst = 0.0, measured_over_pose = 0.0, measured_over_worst = 0.0;
  double mean_joint_step = 0.0, mean_measured = 0.0, mean_pose_aware = 0.0, mean_worst_case = 0.0;
  double mean_camera_bound = 0.0, mean_camera_measured = 0.0, camera_measured_over_bound = 0.0;
  std::string error;
};

const BoundsContext& bounds_context() {
  static const BoundsContext c;
  return c;
}

void BM_SegmentBounds(benchmark::State& state) {
  const auto& c = bounds_context();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(robot().segment_bounds(c.segments[i].qa, c.segments[i].qb));
    i = (i + 1) & kSegmentMask;
  }
  c.add_counters(state);
  state.SetItemsProcessed(state.iterations());
}

void BM_CameraFrameBound(benchmark::State& state) {
  const auto& c = bounds_context();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        robot().camera_frame_bound(c.segments[i].qa, c.segments[i].qb, kTarget));
    i = (i + 1) & kSegmentMask;
  }
  c.add_counters(state);
  state.SetItemsProcessed(state.iterations());
}

void BM_DenseArcLength(benchmark::State& state) {
  const auto& c = bounds_context();
  VectorXd q(static_cast<Eigen::Index>(robot().dof()));
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(dense_arc_length(robot(), c.segments[i], q));
    i = (i + 1) & kSegmentMask;
  }
  c.add_counters(state);
  state.counters["fk_samples"] = kDenseSamples;
  state.SetItemsProcessed(state.iterations());
}

// ---------------------------------------------------------------------------------------------
// Collision checking in the experiment-3 workcell.

// The S panel (z = 1.2 m, above the arm's reach: the shoulder is at 0.33 m and every collision
// shape lies within about 0.76 m of it), a pillar on +Y, and a floor slab 1 mm below the base.
Environment workcell() {
  Environment env;
  env.meshes = sightline::test::s_panel_scene().occluders;
  env.meshes.push_back(
      {"pillar", sightline::geometry::make_box({-0.1, 0.45, 0.0}, {0.1, 0.6, 1.5})});
  env.meshes.push_back(
      {"floor", sightline::geometry::make_box({-2.0, -2.0, -0.05}, {2.0, 2.0, -0.001})});
  return env;
}

Environment only(const std::string& id) {
  Environment env;
  for (auto& m : workcell().meshes) {
    if (m.id == id) env.meshes.push_back(m);
  }
  return env;
}

struct CollisionContext {
  CollisionContext() : checker(robot(), workcell(), {}) {
    // The workcell as intended: free at q = 0, the panel out of reach, the base off the floor.
    const VectorXd home = VectorXd::Zero(static_cast<Eigen::Index>(robot().dof()));
    const auto at_home = checker.check(home);
    if (at_home.collision) error = "q = 0 in collision: " + at_home.first + " / " + at_home.second;
    const CollisionChecker panel(robot(), only("panel"), {});
    const CollisionChecker floor(robot(), only("floor"), {});
    const CollisionChecker pillar(robot(), only("pillar"), {});
    home_clearance_panel = panel.clearance(home);
    home_clearance_floor = floor.clearance(home);
    home_clearance_pillar = pillar.clearance(home);
    if (!(home_clearance_floor > 0.0)) error = "base_link touches the floor";

    ConfigSampler sampler(robot(), kSeed + 2);
    std::size_t in_collision = 0, on_panel = 0;
    for (std::size_t i = 0; i < kConfigs; ++i) {
      configs.push_back(sampler.next());
      const auto contact = checker.check(configs.back());
      if (contact.collision) {
        ++in_collision;
        if (contact.second == "env:panel") ++on_panel;
      } else {
        free_configs.push_back(configs.back());
      }
    }
    collision_fraction = as_double(in_collision) / as_double(kConfigs);
    if (on_panel > 0) error = "the robot reaches the panel";
    // The free set is not a power of two: use its largest power-of-two prefix.
    if (free_configs.size() < 256) error = "fewer than 256 collision-free configurations";
    free_mask = 1;
    while (free_mask * 2 <= free_configs.size()) free_mask *= 2;
    free_mask -= 1;
    // Clearances on (up to) 512 free configurations: to the panel alone, and to everything.
    const std::size_t n_clear = std::min<std::size_t>(free_mask + 1, 512);
    min_panel_clearance = home_clearance_panel;
    for (std::size_t i = 0; i < n_clear; ++i) {
      min_panel_clearance = std::min(min_panel_clearance, panel.clearance(free_configs[i]));
      mean_clearance += checker.clearance(free_configs[i]);
    }
    mean_clearance /= as_double(n_clear);

    // Short segments between collision-free configurations.
    std::size_t motion_collisions = 0, naive_collisions = 0, naive_only = 0, exact_only = 0;
    while (motion.size() < kMotionSegments) {
      VectorXd qa = sampler.next();
      if (checker.check(qa).collision) continue;
      VectorXd qb = sampler.short_step_from(qa);
      if (checker.check(qb).collision) continue;
      motion.push_back({std::move(qa), std::move(qb)});
    }
    VectorXd q(static_cast<Eigen::Index>(robot().dof()));
    for (const auto& s : motion) {
      const auto r = checker.check_motion(s.qa, s.qb);
      std::size_t naive_states = 0;
      const bool naive = naive_check(s, q, naive_states);
      mean_states += as_double(r.states_checked);
      mean_naive_states += as_double(naive_states);
      mean_step += (s.qb - s.qa).norm();
      motion_collisions += r.collision ? 1u : 0u;
      naive_collisions += naive ? 1u : 0u;
      naive_only += naive && !r.collision ? 1u : 0u;
      exact_only += r.collision && !naive ? 1u : 0u;
    }
    mean_states /= as_double(kMotionSegments);
    mean_naive_states /= as_double(kMotionSegments);
    mean_step /= as_double(kMotionSegments);
    motion_collision_fraction = as_double(motion_collisions) / as_double(kMotionSegments);
    naive_collision_fraction = as_double(naive_collisions) / as_double(kMotionSegments);
    naive_only_count = as_double(naive_only);
    exact_only_count = as_double(exact_only);
  }

  // check(q) every kNaiveStep rad (Euclidean, in joint space) from qa to qb, endpoints included,
  // stopping at the first collision.
  bool naive_check(const Segment& s, VectorXd& q, std::size_t& states) const {
    const double length = (s.qb - s.qa).norm();
    const auto n = static_cast<int>(std::max(1.0, std::ceil(length / kNaiveStep)));
    states = 0;
    for (int k = 0; k <= n; ++k) {
      q = s.qa + (static_cast<double>(k) / static_cast<double>(n)) * (s.qb - s.qa);
      ++states;
      if (checker.check(q).collision) return true;
    }
    return false;
  }

  void add_counters(benchmark::State& state) const {
    if (!error.empty()) state.SkipWithError(error.c_str());
  }
  void add_config_counters(benchmark::State& state) const {
    add_counters(state);
    state.counters["coll_frac"] = collision_fraction;
    state.counters["free_cfgs"] = as_double(free_configs.size());
    state.counters["clear_m"] = mean_clearance;
    state.counters["home_panel_m"] = home_clearance_panel;
    state.counters["min_panel_m"] = min_panel_clearance;
    state.counters["home_floor_m"] = home_clearance_floor;
    state.counters["home_pillar_m"] = home_clearance_pillar;
  }
  void add_motion_counters(benchmark::State& state) const {
    add_counters(state);
    state.counters["states"] = mean_states;
    state.counters["naive_states"] = mean_naive_states;
    state.counters["dq_rad"] = mean_step;
    state.counters["coll_frac"] = motion_collision_fraction;
    state.counters["naive_coll_frac"] = naive_collision_fraction;
    state.counters["naive_only"] = naive_only_count;
    state.counters["exact_only"] = exact_only_count;
  }

  CollisionChecker checker;
  std::vector<VectorXd> configs, free_configs;
  std::size_t free_mask = 0;
  std::vector<Segment> motion;
  double collision_fraction = 0.0, mean_clearance = 0.0;
  double home_clearance_panel = 0.0, home_clearance_floor = 0.0, home_clearance_pillar = 0.0;
  double min_panel_clearance = 0.0;
  double mean_states = 0.0, mean_naive_states = 0.0, mean_step = 0.0;
  double motion_collision_fraction = 0.0, naive_collision_fraction = 0.0;
  double naive_only_count = 0.0, exact_only_count = 0.0;
  std::string error;
};

const CollisionContext& collision_context() {
  static const CollisionContext c;
  return c;
}

void BM_CheckRandom(benchmark::State& state) {
  const auto& c = collision_context();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.checker.check(c.configs[i]));
    i = (i + 1) & kConfigMask;
  }
  c.add_config_counters(state);
  state.SetItemsProcessed(state.iterations());
}

void BM_CheckFree(benchmark::State& state) {
  const auto& c = collision_context();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.checker.check(c.free_configs[i]));
    i = (i + 1) & c.free_mask;
  }
  c.add_config_counters(state);
  state.SetItemsProcessed(state.iterations());
}

void BM_ClearanceFree(benchmark::State& state) {
  const auto& c = collision_context();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.checker.clearance(c.free_configs[i]));
    i = (i + 1) & c.free_mask;
  }
  c.add_config_counters(state);
  state.SetItemsProcessed(state.iterations());
}

void BM_ClearanceRandom(benchmark::State& state) {
  const auto& c = collision_context();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.checker.clearance(c.configs[i]));
    i = (i + 1) & kConfigMask;
  }
  c.add_config_counters(state);
  state.SetItemsProcessed(state.iterations());
}

// Where the time of check(q) and clearance(q) goes: the same collision-free configurations
// against one obstacle at a time, or none (self-collision pairs only).
const CollisionChecker& checker_with(const std::string& id) {
  static const CollisionChecker none(robot(), Environment{}, {});
  static const CollisionChecker panel(robot(), only("panel"), {});
  static const CollisionChecker pillar(robot(), only("pillar"), {});
  static const CollisionChecker floor(robot(), only("floor"), {});
  if (id == "panel") return panel;
  if (id == "pillar") return pillar;
  if (id == "floor") return floor;
  return none;
}

void BM_CheckOnly(benchmark::State& state, std::string id) {
  const auto& c = collision_context();
  const auto& checker = checker_with(id);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(checker.check(c.free_configs[i]));
    i = (i + 1) & c.free_mask;
  }
  c.add_counters(state);
  state.counters["self_pairs"] = as_double(checker.self_collision_pairs().size());
  state.SetItemsProcessed(state.iterations());
}

void BM_ClearanceOnly(benchmark::State& state, std::string id) {
  const auto& c = collision_context();
  const auto& checker = checker_with(id);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(checker.clearance(c.free_configs[i]));
    i = (i + 1) & c.free_mask;
  }
  c.add_counters(state);
  state.counters["self_pairs"] = as_double(checker.self_collision_pairs().size());
  state.SetItemsProcessed(state.iterations());
}

void BM_CheckMotion(benchmark::State& state) {
  const auto& c = collision_context();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.checker.check_motion(c.motion[i].qa, c.motion[i].qb));
    i = (i + 1) & kMotionMask;
  }
  c.add_motion_counters(state);
  state.SetItemsProcessed(state.iterations());
}

void BM_NaiveMotion(benchmark::State& state) {
  const auto& c = collision_context();
  VectorXd q(static_cast<Eigen::Index>(robot().dof()));
  std::size_t i = 0, states = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.naive_check(c.motion[i], q, states));
    i = (i + 1) & kMotionMask;
  }
  c.add_motion_counters(state);
  state.counters["step_rad"] = kNaiveStep;
  state.SetItemsProcessed(state.iterations());
}

// ---------------------------------------------------------------------------------------------
// Motion visibility in the experiment-3 workcell (occlusion by the S panel + field of view).

using sightline::planning::MotionVisibility;
using sightline::planning::MotionVisibilityOptions;
using sightline::planning::VisibilityTarget;

constexpr std::size_t kShortVisibilityEdges = 256;
constexpr double kVisibilityShortFraction = 0.15;  // qb = qa + 0.15 * (r - qa)
constexpr std::size_t kScreenedNodes = 2000;       // FOV-screened, collision-free nodes
constexpr std::size_t kRoadmapLikeEdges = 200;     // the first 200 nodes, each to its nearest
constexpr std::size_t kLocalRoadmapNodes = 1000;   // a local roadmap (k 20) of the workcell
constexpr std::size_t kLocalRoadmapEdges = 200;    // of its edges, evenly spaced

enum class EdgeSet { short_random, roadmap_like, local_roadmap };
enum class Evaluator {
  adaptive_pose_aware = 0,
  adaptive_worst_case = 1,
  dense = 2,
  ideal_dense = 3,
  adaptive_one_sided = 4,  // the default bound before issue 17
  adaptive_grid = 5,       // pose-aware, with a BoundaryDistanceGrid (cold at setup)
  adaptive_field = 6,      // pose-aware, with a BoundaryDistanceField (built once, timed)
  adaptive_tree = 7        // the same field without its grid: exact distances only
};
constexpr std::size_t kEvaluators = 8;

MotionVisibilityOptions options_for(Evaluator e) {
  MotionVisibilityOptions o;  // epsilon 0.01 m, merge 0.01, field of view on
  o.evaluator = e == Evaluator::dense         ? MotionVisibilityOptions::Evaluator::dense
                : e == Evaluator::ideal_dense ? MotionVisibilityOptions::Evaluator::ideal_dense
                                              : MotionVisibilityOptions::Evaluator::adaptive;
  o.bound = e == Evaluator::adaptive_worst_case  ? MotionVisibilityOptions::Bound::worst_case
            : e == Evaluator::adaptive_one_sided ? MotionVisibilityOptions::Bound::one_sided
                                                 : MotionVisibilityOptions::Bound::pose_aware;
  return o;
}

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// The boundary (adaptive) and the ray-cast oracle (dense) of the S panel, target 0.
struct VisibilityScene {
  VisibilityScene()
      : occluders(sightline::test::s_panel_scene().occluders),
        boundary(occluders, {kTarget}, {}),
        oracle(occluders),
        target{&boundary, &oracle, 0, kTarget},
        field(timed_field(boundary, true, field_build_s)),
        tree(timed_field(boundary, false, tree_build_s)) {
    target_with_field = target;
    target_with_field.field = &field;
    target_with_tree = target;
    target_with_tree.field = &tree;
  }
  // The boundary's field over the robot's reach (MotionBounds::reach_box), 2 cm, wall time.
  static sightline::planning::BoundaryDistanceField timed_field(
      const sightline::geometry::OcclusionBoundary& boundary, bool grid, double& seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    sightline::planning::BoundaryDistanceField f(
        boundary, 0,
        {.workspace = sightline::planning::MotionBounds(robot()).reach_box(), .grid = grid});
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return f;
  }
  std::vector<sightline::geometry::Occluder> occluders;
  sightline::geometry::OcclusionBoundary boundary;
  sightline::geometry::LineOfSightOracle oracle;
  VisibilityTarget target;
  double field_build_s = 0.0, tree_build_s = 0.0;
  sightline::planning::BoundaryDistanceField field, tree;
  VisibilityTarget target_with_field, target_with_tree;
};

const VisibilityScene& visibility_scene() {
  static const VisibilityScene s;
  return s;
}

// One edge set with every evaluator's results on every edge, computed once at setup: the
// counters come from there (they do not depend on timing), and so does the time ratio to dense,
// from CPU time measured with the evaluators interleaved edge by edge (so that load changes hit
// all alike), in an order rotated per edge (so that none always runs first, on cold caches).
// Where the sensor can be: the box of the sensor positions of 20,000 random configurations,
// grown by 10 cm (a point outside it gets exact distances).
Eigen::AlignedBox3d sensor_box() {
  ConfigSampler sampler(robot(), kSeed + 6);
  Eigen::AlignedBox3d box;
  for (int i = 0; i < 20000; ++i) box.extend(robot().sensor_pose(sampler.next()).translation());
  return {box.min() - Vector3d::Constant(0.1), box.max() + Vector3d::Constant(0.1)};
}

struct VisibilityContext {
  explicit VisibilityContext(EdgeSet set)
      : grid(visibility_scene().boundary, 0, {.box = sensor_box(), .resolution = 0.02}) {
    target_with_grid = visibility_scene().target;
    target_with_grid.grid = &grid;
    if (set == EdgeSet::short_random) {
      ConfigSampler sampler(robot(), kSeed + 3);
      while (edges.size() < kShortVisibilityEdges) {
        VectorXd qa = sampler.next();
        VectorXd qb = qa + kVisibilityShortFraction * (sampler.next() - qa);
        edges.push_back({std::move(qa), std::move(qb)});
      }
    } else if (set == EdgeSet::roadmap_like) {
      roadmap_like_edges();
    } else {
      local_roadmap_edges();
    }
    std::vector<std::array<MotionVisibility, kEvaluators>> results(edges.size());
    // Edge by edge, the evaluators in an order rotated by one per edge: each runs first on an
    // edge (its caches cold from the previous edge's queries) equally often.
    for (std::size_t i = 0; i < edges.size(); ++i) {
      for (std::size_t k = 0; k < kEvaluators; ++k) {
        const std::size_t e = (k + i) % kEvaluators;
        const auto o = options_for(static_cast<Evaluator>(e));
        const double t0 = thread_cpu_seconds();
        results[i][e] = sightline::planning::evaluate_motion(
            robot(), target_for(static_cast<Evaluator>(e)), edges[i].qa, edges[i].qb, o);
        cpu_s[e] += thread_cpu_seconds() - t0;
      }
    }
    grid_cells_filled = grid.filled();
    {
      // The per-sample floor: one FK and one lookup in a voxel field (the environment field of
      // the S panel, 2 cm), at 64 positions along each edge, best of three passes.
      sightline::planning::FieldObstacles obstacles;
      for (const auto& o : visibility_scene().occluders) obstacles.meshes.push_back(&o.mesh);
      const sightline::planning::DistanceField field(obstacles, {});
      std::vector<VectorXd> qs;
      for (const auto& s : edges) {
        for (int k = 0; k < 64; ++k) qs.push_back(s.qa + (k / 63.0) * (s.qb - s.qa));
      }
      floor_s_per_sample = std::numeric_limits<double>::infinity();
      for (int pass = 0; pass < 3; ++pass) {
        double sink = 0.0;
        const double t0 = thread_cpu_seconds();
        for (const auto& q : qs) sink += field.lower_bound(robot().sensor_pose(q).translation());
        benchmark::DoNotOptimize(sink);
        floor_s_per_sample =
            std::min(floor_s_per_sample, (thread_cpu_seconds() - t0) / as_double(qs.size()));
      }
    }
    const std::size_t d = static_cast<std::size_t>(Evaluator::dense);
    for (std::size_t i = 0; i < edges.size(); ++i) {
      const auto& dense = results[i][d];
      mean_dq += (edges[i].qb - edges[i].qa).norm();
      mean_arc += dense.sensor_arc;
      mean_endpoint_distance += (robot().sensor_pose(edges[i].qa).translation() -
                                 robot().sensor_pose(edges[i].qb).translation())
                                    .norm();
      lossy_edges += dense.w_occ > 0.0 ? 1u : 0u;
      // The session-1 estimate of the ideal dense sampler's sample count (kept beside the
      // measured count): epsilon / 2 steps over the longer of the sensor's arc and the target's
      // arc in the camera frame (the latter measured as a kArcSamples polyline).
      const double cam = camera_frame_arc(edges[i]);
      mean_camera_arc += cam;
      ideal_estimate += std::ceil(std::max(dense.sensor_arc, cam) /
                                  (0.5 * options_for(Evaluator::dense).epsilon)) +
                        1.0;
      dense_samples += as_double(dense.visibility_evaluations);
      for (std::size_t e = 0; e < kEvaluators; ++e) {
        const auto& r = results[i][e];
        auto& m = means[e];
        m.distance += as_double(r.distance_evaluations);
        m.visibility += as_double(r.visibility_evaluations);
        m.frustum += as_double(r.frustum_evaluations);
        m.fk += as_double(r.fk_evaluations);
        m.samples += as_double(r.samples);
        m.crossings += as_double(r.crossings.size());
        m.w_occ += r.w_occ;
        m.w_occ_error += std::abs(r.w_occ - dense.w_occ);
        m.mismatches += r.crossings.size() != dense.crossings.size() ? 1u : 0u;
        // The grid must not change the result: crossings bit for bit those without it.
        const auto& plain = results[i][static_cast<std::size_t>(Evaluator::adaptive_pose_aware)];
        bool same = r.crossings.size() == plain.crossings.size();
        for (std::size_t k = 0; same && k < r.crossings.size(); ++k)
          same = r.crossings[k].tau == plain.crossings[k].tau;
        m.differs_from_pose_aware += same ? 0u : 1u;
      }
    }
    const double n = as_double(edges.size());
    for (auto& m : means) {
      for (double* v : {&m.distance, &m.visibility, &m.frustum, &m.fk, &m.crossings, &m.w_occ,
                        &m.w_occ_error, &m.samples})
        *v /= n;
    }
    mean_dq /= n;
    mean_arc /= n;
    mean_endpoint_distance /= n;
    mean_camera_arc /= n;
    ideal_estimate /= n;
    dense_samples /= n;
    for (std::size_t e = 0; e < kEvaluators; ++e) {
      // A warning, not a failure: crossings closer than epsilon may be placed, merged or missed
      // differently by the two evaluators.
      if (e != static_cast<std::size_t>(Evaluator::dense) &&
          10 * means[e].mismatches > edges.size()) {
        static constexpr const char* kNames[] = {
            "adaptive pose-aware", "adaptive worst-case", "dense",          "ideal dense",
            "adaptive one-sided",  "adaptive grid",       "adaptive field", "adaptive tree"};
        std::fprintf(stderr, "warning: %zu of %zu edges: %s and dense count different crossings\n",
                     means[e].mismatches, edges.size(), kNames[e]);
      }
    }
  }

  // A local roadmap of the workcell as build_roadmap makes it by default (NeighbourMetric::local,
  // FOV-screened, collision-checked edges, one thread), and kLocalRoadmapEdges of its edges,
  // evenly spaced in edge order.
  void local_roadmap_edges() {
    const Environment env = workcell();
    const CollisionChecker checker(robot(), env, {});
    sightline::planning::RoadmapBuildOptions options;
    options.parameters.nodes = kLocalRoadmapNodes;
    options.parameters.k = 20;
    options.parameters.metric = NeighbourMetric::local;
    options.parameters.seed = kSeed + 5;
    options.threads = 1;
    const auto result = sightline::planning::build_roadmap(
        robot(), checker, env, sightline::planning::target_in_view(robot(), kTarget), options);
    const auto& nodes = result.roadmap.nodes();
    const auto& all = result.roadmap.edges();
    for (std::size_t i = 0; i < kLocalRoadmapEdges && i < all.size(); ++i) {
      const auto& e = all[i * all.size() / kLocalRoadmapEdges];
      edges.push_back({nodes[e.a].q, robot().nearest_equivalent(nodes[e.a].q, nodes[e.b].q)});
    }
    samples = result.stats.samples;
  }

  // FOV-screened, collision-free nodes (as build_roadmap accepts them), and each of the first
  // kRoadmapLikeEdges joined to its nearest other node by sensor position (brute force).
  void roadmap_like_edges() {
    const auto screen = sightline::planning::target_in_view(robot(), kTarget);
    const CollisionChecker checker(robot(), workcell(), {});
    ConfigSampler sampler(robot(), kSeed + 4);
    std::vector<VectorXd> nodes;
    std::vector<Vector3d> p;
    while (nodes.size() < kScreenedNodes) {
      VectorXd q = sampler.next();
      const Isometry3d X = robot().sensor_pose(q);
      ++samples;
      if (!screen(q, X) || checker.check(q).collision) continue;
      nodes.push_back(std::move(q));
      p.push_back(X.translation());
    }
    std::vector<std::size_t> nearest(kRoadmapLikeEdges);
    for (std::size_t i = 0; i < kRoadmapLikeEdges; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < nodes.size(); ++j) {
        const double dist = (p[j] - p[i]).squaredNorm();
        if (j != i && dist < best) {
          best = dist;
          nearest[i] = j;
        }
      }
      edges.push_back({nodes[i], nodes[nearest[i]]});
    }
    for (std::size_t i = 0; i < kRoadmapLikeEdges; ++i) {
      const std::size_t j = nearest[i];
      mutual += j < kRoadmapLikeEdges && nearest[j] == i && j > i ? 1u : 0u;
    }
  }

  static double camera_frame_arc(const Segment& s) {
    constexpr int kArcSamples = 2000;
    double length = 0.0;
    Vector3d previous = robot().sensor_pose(s.qa).inverse() * kTarget;
    for (int k = 1; k <= kArcSamples; ++k) {
      const double tau = static_cast<double>(k) / kArcSamples;
      const Vector3d p = robot().sensor_pose(s.qa + tau * (s.qb - s.qa)).inverse() * kTarget;
      length += (p - previous).norm();
      previous = p;
    }
    return length;
  }

  [[nodiscard]] const VisibilityTarget& target_for(Evaluator e) const {
    if (e == Evaluator::adaptive_field) return visibility_scene().target_with_field;
    if (e == Evaluator::adaptive_tree) return visibility_scene().target_with_tree;
    return e == Evaluator::adaptive_grid ? target_with_grid : visibility_scene().target;
  }

  void add_counters(benchmark::State& state, Evaluator e) const {
    const auto& m = means[static_cast<std::size_t>(e)];
    const double dense_s = cpu_s[static_cast<std::size_t>(Evaluator::dense)];
    const double ideal_s = cpu_s[static_cast<std::size_t>(Evaluator::ideal_dense)];
    // Measured against the ideal dense sampler, interleaved at setup like t/dense.
    state.counters["t/ideal_dense"] = cpu_s[static_cast<std::size_t>(e)] / ideal_s;
    // The session-1 estimate of the same ratio: dense's CPU time per sample times the estimated
    // ideal sample count (no FK for the arcs).
    state.counters["t/ideal_est"] =
        cpu_s[static_cast<std::size_t>(e)] / (dense_s * ideal_estimate / dense_samples);
    state.counters["ideal_samples"] =
        means[static_cast<std::size_t>(Evaluator::ideal_dense)].visibility;
    state.counters["ideal_est_samples"] = ideal_estimate;
    state.counters["cam_arc_m"] = mean_camera_arc;
    state.counters["dist_evals"] = m.distance;
    state.counters["vis_evals"] = m.visibility;
    state.counters["frustum_evals"] = m.frustum;
    state.counters["fk_evals"] = m.fk;
    state.counters["samples_per_edge"] = m.samples;
    // Issue 17's floor ratio: setup CPU time per edge over samples x (FK + one field lookup),
    // both of the latter timed at setup on this set's sample positions.
    state.counters["floor_ratio"] = cpu_s[static_cast<std::size_t>(e)] / as_double(edges.size()) /
                                    (m.samples * floor_s_per_sample);
    state.counters["crossings"] = m.crossings;
    state.counters["t/dense"] =
        cpu_s[static_cast<std::size_t>(e)] / cpu_s[static_cast<std::size_t>(Evaluator::dense)];
    state.counters["setup_us"] = 1e6 * cpu_s[static_cast<std::size_t>(e)] / as_double(edges.size());
    state.counters["mismatch"] =
        as_double(m.mismatches);  // edges whose crossing count differs from dense
    state.counters["w_occ_m"] = m.w_occ;
    state.counters["dw_occ_m"] = m.w_occ_error;  // mean |w_occ - dense w_occ|
    state.counters["edges"] = as_double(edges.size());
    if (e == Evaluator::adaptive_field) {
      const auto& f = visibility_scene().field;
      state.counters["field_build_ms"] = 1e3 * visibility_scene().field_build_s;
      state.counters["field_pieces"] = as_double(f.pieces());
      const auto& n = f.field().size();
      state.counters["field_cells"] = as_double(n[0]) * as_double(n[1]) * as_double(n[2]);
      state.counters["differs"] = as_double(m.differs_from_pose_aware);
    }
    if (e == Evaluator::adaptive_tree) {
      state.counters["field_build_ms"] = 1e3 * visibility_scene().tree_build_s;
      state.counters["differs"] = as_double(m.differs_from_pose_aware);
    }
    if (e == Evaluator::adaptive_grid) {
      state.counters["grid_cells"] = as_double(grid_cells_filled);
      state.counters["differs"] = as_double(m.differs_from_pose_aware);
    }
    state.counters["dq_rad"] = mean_dq;
    state.counters["arc_m"] = mean_arc;
    state.counters["ends_m"] = mean_endpoint_distance;
    state.counters["lossy"] = as_double(lossy_edges);
    if (samples > 0) {
      state.counters["samples"] = as_double(samples);
      state.counters["mutual"] = as_double(mutual);
    }
  }

  struct Means {
    double distance = 0.0, visibility = 0.0, frustum = 0.0, fk = 0.0, crossings = 0.0,
           samples = 0.0;
    double w_occ = 0.0, w_occ_error = 0.0;
    std::size_t mismatches = 0;
    std::size_t differs_from_pose_aware = 0;
  };
  sightline::planning::BoundaryDistanceGrid grid;  // this set's own, cold at setup
  VisibilityTarget target_with_grid;
  std::size_t grid_cells_filled = 0;  // after setup
  double floor_s_per_sample = 0.0;    // FK + one field lookup [s]
  std::vector<Segment> edges;
  std::array<Means, kEvaluators> means{};
  std::array<double, kEvaluators> cpu_s{};
  double mean_dq = 0.0, mean_arc = 0.0, mean_endpoint_distance = 0.0, mean_camera_arc = 0.0;
  double ideal_estimate = 0.0, dense_samples = 0.0;
  std::size_t lossy_edges = 0, samples = 0, mutual = 0;
};

const VisibilityContext& visibility_context(EdgeSet set) {
  if (set == EdgeSet::short_random) {
    static const VisibilityContext short_random(EdgeSet::short_random);
    return short_random;
  }
  if (set == EdgeSet::roadmap_like) {
    static const VisibilityContext roadmap_like(EdgeSet::roadmap_like);
    return roadmap_like;
  }
  static const VisibilityContext local_roadmap(EdgeSet::local_roadmap);
  return local_roadmap;
}

// Where a sample's time goes: the per-sample queries of both evaluators on sensor poses along
// the short edges (16 per edge, 4096 in all).
struct VisibilityPartsContext {
  VisibilityPartsContext() : frustum(robot().mount().field_of_view), field(panel_field()) {
    for (const auto& s : visibility_context(EdgeSet::short_random).edges) {
      for (int k = 0; k < 16; ++k) {
        qs.push_back(s.qa + (k / 15.0) * (s.qb - s.qa));
        poses.push_back(robot().sensor_pose(qs.back()));
      }
    }
    // The two occlusion tests must agree on what they time.
    const auto& scene = visibility_scene();
    for (const auto& X : poses) {
      const Vector3d p = X.translation();
      disagreements += scene.boundary.visible(p, 0) == scene.oracle.occluded(p, kTarget) ? 1u : 0u;
      visible += scene.boundary.visible(p, 0) ? 1u : 0u;
    }
  }
  void add_counters(benchmark::State& state) const {
    state.counters["disagree"] = as_double(disagreements);
    state.counters["visible_frac"] = as_double(visible) / as_double(poses.size());
    state.SetItemsProcessed(state.iterations());
  }
  // The floor of a bisection sample (issue 17): FK and one lookup in a voxel field. The field
  // here is the environment field of the S panel's meshes (2 cm cells), a stand-in for a field
  // of the occlusion boundary: the lookup costs the same.
  static sightline::planning::DistanceField panel_field() {
    sightline::planning::FieldObstacles obstacles;
    for (const auto& o : visibility_scene().occluders) obstacles.meshes.push_back(&o.mesh);
    return {obstacles, {}};
  }
  sightline::geometry::CameraFrustum frustum;
  sightline::planning::DistanceField field;
  std::vector<VectorXd> qs;       // 4096: index with kConfigMask
  std::vector<Isometry3d> poses;  // of qs
  std::size_t disagreements = 0, visible = 0;
};

const VisibilityPartsContext& visibility_parts() {
  static const VisibilityPartsContext c;
  return c;
}

void BM_VisibilityPart(benchmark::State& state, std::string part) {
  const auto& c = visibility_parts();
  const auto& scene = visibility_scene();
  std::size_t i = 0;
  if (part == "boundary_distance") {
    for (auto _ : state) {
      benchmark::DoNotOptimize(scene.boundary.distance(c.poses[i].translation(), 0));
      i = (i + 1) & kConfigMask;
    }
  } else if (part == "tree_distance") {  // BoundaryDistanceField::exact_distance (no grid)
    for (auto _ : state) {
      double d = 0.0;
      if (!scene.tree.exact_distance(c.poses[i].translation(), 1e9, d))
        d = scene.boundary.distance(c.poses[i].translation(), 0);
      benchmark::DoNotOptimize(d);
      i = (i + 1) & kConfigMask;
    }
  } else if (part == "boundary_visible") {
    for (auto _ : state) {
      benchmark::DoNotOptimize(scene.boundary.visible(c.poses[i].translation(), 0));
      i = (i + 1) & kConfigMask;
    }
  } else if (part == "oracle_occluded") {
    for (auto _ : state) {
      benchmark::DoNotOptimize(scene.oracle.occluded(c.poses[i].translation(), kTarget));
      i = (i + 1) & kConfigMask;
    }
  } else if (part == "field_lookup") {
    for (auto _ : state) {
      benchmark::DoNotOptimize(c.field.lower_bound(c.poses[i].translation()));
      i = (i + 1) & kConfigMask;
    }
  } else if (part == "fk") {
    for (auto _ : state) {
      benchmark::DoNotOptimize(robot().sensor_pose(c.qs[i]));
      i = (i + 1) & kConfigMask;
    }
  } else {  // frustum: the target in the camera frame, and its distance bound to the walls
    for (auto _ : state) {
      benchmark::DoNotOptimize(c.frustum.signed_distance_bound(c.poses[i].inverse() * kTarget));
      i = (i + 1) & kConfigMask;
    }
  }
  c.add_counters(state);
}

// Every edge of the set exactly once (Iterations = edge count): time per edge.
void BM_MotionVisibility(benchmark::State& state, EdgeSet set, Evaluator e) {
  const auto& c = visibility_context(set);
  const auto options = options_for(e);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& s = c.edges[i];
    benchmark::DoNotOptimize(
        sightline::planning::evaluate_motion(robot(), c.target_for(e), s.qa, s.qb, options));
    i = i + 1 == c.edges.size() ? 0 : i + 1;
  }
  c.add_counters(state, e);
  state.SetItemsProcessed(state.iterations());
}

// ---------------------------------------------------------------------------------------------
// Roadmap build at the thesis's experiment-3 size (opt-in: see register_all).

constexpr std::size_t kRoadmapNodes = 5000;
constexpr std::size_t kRoadmapK = 20;
constexpr std::uint64_t kRoadmapSeed = 1;

// One build_roadmap call (the whole build is the measured operation): counters are the
// build's RoadmapStats. Progress goes to stderr, since one build takes minutes.
void BM_RoadmapBuild(benchmark::State& state, NeighbourMetric metric) {
  const Environment env = workcell();
  const CollisionChecker checker(robot(), env, {});
  const auto screen = sightline::planning::target_in_view(robot(), kTarget);
  sightline::planning::RoadmapBuildOptions options;
  options.parameters.nodes = kRoadmapNodes;
  options.parameters.k = kRoadmapK;
  options.parameters.metric = metric;
  options.parameters.seed = kRoadmapSeed;
  options.parameters.screen = "target_in_view (0.02, 0.01, 1.8)";
  options.threads = 0;  // all cores
  const std::string name(sightline::planning::to_string(metric));
  // Edge checks report from worker threads: print each tenth once, from whichever thread
  // crosses it first. Sampling reports come from this thread only.
  std::atomic<std::size_t> printed_tenths{0};
  bool sampling_reported = false;
  options.progress = [&](std::string_view stage, std::size_t done, std::size_t total) {
    if (stage == "sampling") {
      if (done == total && !sampling_reported) {
        sampling_reported = true;
        std::fprintf(stderr, "[roadmap %s] %zu nodes sampled\n", name.c_str(), done);
      }
      return;
    }
    if (total == 0) return;
    const std::size_t tenths = 10 * done / total;
    std::size_t seen = printed_tenths.load();
    while (tenths > seen) {
      if (printed_tenths.compare_exchange_weak(seen, tenths)) {
        std::fprintf(stderr, "[roadmap %s] %.*s %zu0%% of %zu\n", name.c_str(),
                     static_cast<int>(stage.size()), stage.data(), tenths, total);
        break;
      }
    }
  };
  sightline::planning::RoadmapStats stats;
  double mean_edge_rad = 0.0;
  for (auto _ : state) {
    auto result = sightline::planning::build_roadmap(robot(), checker, env, screen, options);
    stats = result.stats;
    benchmark::DoNotOptimize(result.roadmap.edges().data());
    double sum = 0.0;
    for (const auto& e : result.roadmap.edges()) sum += e.joint_length;
    mean_edge_rad =
        result.roadmap.edges().empty() ? 0.0 : sum / as_double(result.roadmap.edges().size());
  }
  state.counters["nodes"] = as_double(stats.nodes);
  state.counters["edges"] = as_double(stats.edges);
  state.counters["components"] = as_double(stats.components);
  state.counters["largest_comp"] = as_double(stats.largest_component);
  state.counters["mean_degree"] = stats.mean_degree;
  // Mean joint-space length of the accepted edges: what makes a motion check expensive.
  state.counters["edge_rad"] = mean_edge_rad;
  state.counters["min_degree"] = as_double(stats.min_degree);
  state.counters["max_degree"] = as_double(stats.max_degree);
  state.counters["candidate_edges"] = as_double(stats.candidate_edges);
  state.counters["rejected_edges"] = as_double(stats.rejected_edges);
  state.counters["samples"] = as_double(stats.samples);
  state.counters["rejected_screen"] = as_double(stats.rejected_screen);
  state.counters["rejected_collision"] = as_double(stats.rejected_collision);
  state.counters["sampling_s"] = stats.sampling_s;
  state.counters["neighbours_s"] = stats.neighbours_s;
  state.counters["collision_s"] = stats.collision_s;
  state.counters["total_s"] = stats.total_s;
  // Candidate edges collision-checked per second of the (parallel) collision stage.
  state.counters["edges_per_s"] =
      stats.collision_s > 0.0 ? as_double(stats.candidate_edges) / stats.collision_s : 0.0;
  state.counters["threads"] = as_double(std::thread::hardware_concurrency());
}

// ---------------------------------------------------------------------------------------------
// Planners: static queries (per-query Dijkstra vs precomputed trees), the incremental update
// after the panel moves vs weighing everything again, dynamic queries under the experiment-4
// panels. One FOV-screened task-space roadmap of the experiment-3 workcell.

constexpr std::size_t kPlannerNodes = 400;
constexpr std::size_t kPlannerK = 10;
constexpr std::size_t kPlannerQueries = 64;

struct PlannerContext {
  sightline::planning::Roadmap roadmap;
  std::vector<sightline::geometry::Occluder> occluders = sightline::test::s_panel_scene().occluders;
  std::vector<sightline::geometry::Occluder> moved;  // the panel 5 cm along +x
  sightline::geometry::OcclusionBoundary boundary{occluders, {kTarget}, {}};
  sightline::planning::EdgeWeights weights;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> queries;
  std::vector<sightline::planning::PathTree> trees;  // one per query start
  // Experiment 4's panels, 20 cm beyond reach, and their boundary.
  std::vector<sightline::geometry::Occluder> panels{
      {"panel_1", sightline::geometry::make_box({-0.35, 0.00, 1.30}, {-0.05, 0.30, 1.31})},
      {"panel_2", sightline::geometry::make_box({0.05, -0.30, 1.30}, {0.35, -0.02, 1.31})},
      {"panel_3", sightline::geometry::make_box({-0.30, -0.50, 1.30}, {0.00, -0.35, 1.31})}};
  sightline::geometry::OcclusionBoundary panel_boundary{panels, {kTarget}, {}};
  std::vector<std::pair<std::uint32_t, std::uint32_t>> visible_queries;

  PlannerContext() {
    const Environment env = workcell();
    const CollisionChecker checker(robot(), env, {});
    sightline::planning::RoadmapBuildOptions options;
    options.parameters.nodes = kPlannerNodes;
    options.parameters.k = kPlannerK;
    options.parameters.seed = kSeed;
    roadmap =
        sightline::planning::build_roadmap(
            robot(), checker, env, sightline::planning::target_in_view(robot(), kTarget), options)
            .roadmap;
    weights = {
        sightline::planning::roadmap_digest(roadmap),
        kTarget,
        {},
        occluders,
        sightline::planning::weigh_edges(roadmap, robot(), {&boundary, nullptr, 0, kTarget}, {})};
    moved = occluders;
    for (auto& v : moved.front().mesh.vertices) v.x() += 0.05;
    std::mt19937_64 rng(kSeed);
    const auto n = static_cast<std::uint32_t>(roadmap.nodes().size());
    const sightline::geometry::CameraFrustum frustum(robot().mount().field_of_view);
    std::vector<std::uint32_t> seeing;
    for (std::uint32_t v = 0; v < n; ++v) {
      const auto& X = roadmap.nodes()[v].X_WS;
      if (panel_boundary.visible(X.translation(), 0) && frustum.contains(X.inverse() * kTarget))
        seeing.push_back(v);
    }
    while (queries.size() < kPlannerQueries) {
      const auto a = static_cast<std::uint32_t>(rng() % n),
                 b = static_cast<std::uint32_t>(rng() % n);
      if (a != b) queries.emplace_back(a, b);
    }
    while (visible_queries.size() < kPlannerQueries && seeing.size() > 1) {
      const auto a = seeing[rng() % seeing.size()], b = seeing[rng() % seeing.size()];
      if (a != b) visible_queries.emplace_back(a, b);
    }
    for (const auto& [a, b] : queries) {
      trees.push_back(sightline::planning::path_tree(roadmap, weights.edges, a,
                                                     sightline::planning::PathCriterion::weight));
    }
  }
};

const PlannerContext& planner_context() {
  static const PlannerContext c;
  return c;
}

void BM_StaticQuery(benchmark::State& state, bool trees) {
  const auto& c = planner_context();
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& [a, b] = c.queries[i % c.queries.size()];
    auto path = trees
                    ? sightline::planning::static_plan(c.roadmap, c.weights.edges,
                                                       c.trees[i % c.queries.size()], b)
                    : sightline::planning::static_plan(c.roadmap, c.weights.edges, a, b,
                                                       sightline::planning::PathCriterion::weight);
    benchmark::DoNotOptimize(path.weight);
    ++i;
  }
  state.counters["nodes"] = as_double(c.roadmap.nodes().size());
  state.counters["edges"] = as_double(c.roadmap.edges().size());
}

// After a scene change: the incremental update (screen + re-weigh what it flags), or weighing
// every edge again. Two changes: the experiment-3 panel (the whole scene) moves 5 cm, or one
// of the three experiment-4 panels moves 20 cm. All cores, wall-clock time.
void BM_SceneUpdate(benchmark::State& state, bool incremental, bool one_of_three) {
  const auto& c = planner_context();
  auto before = one_of_three ? c.panels : c.occluders;
  auto after = before;
  for (auto& v : after.front().mesh.vertices) v.x() += one_of_three ? 0.20 : 0.05;
  const sightline::geometry::OcclusionBoundary old_boundary(before, {kTarget}, {});
  const sightline::planning::EdgeWeights weights =
      one_of_three ? sightline::planning::EdgeWeights{c.weights.roadmap_digest,
                                                      kTarget,
                                                      {},
                                                      before,
                                                      sightline::planning::weigh_edges(
                                                          c.roadmap, robot(),
                                                          {&old_boundary, nullptr, 0, kTarget}, {})}
                   : c.weights;
  const sightline::geometry::OcclusionBoundary moved(after, {kTarget}, {});
  std::size_t reweighed = 0;
  for (auto _ : state) {
    if (incremental) {
      const auto update = sightline::planning::update_for_scene_change(c.roadmap, weights, robot(),
                                                                       after, moved, nullptr, {});
      reweighed = update.stats.edges_reweighed;
      benchmark::DoNotOptimize(update.weights.edges.data());
    } else {
      const auto all =
          sightline::planning::weigh_edges(c.roadmap, robot(), {&moved, nullptr, 0, kTarget}, {});
      reweighed = all.size();
      benchmark::DoNotOptimize(all.data());
    }
  }
  state.counters["edges"] = as_double(c.roadmap.edges().size());
  state.counters["reweighed"] = as_double(reweighed);
}

// Algorithm 7 on queries between nodes that see the target under the experiment-4 panels,
// psi_max 5 cm, 50 iterations; one core.
void BM_DynamicQuery(benchmark::State& state) {
  const auto& c = planner_context();
  std::size_t i = 0, success = 0, iterations = 0, evaluated = 0;
  for (auto _ : state) {
    const auto& [a, b] = c.visible_queries[i % c.visible_queries.size()];
    sightline::planning::DynamicOptions options;
    options.psi_max = 0.05;
    options.iterations = 50;
    const auto path = sightline::planning::dynamic_plan(
        c.roadmap, robot(), {&c.panel_boundary, nullptr, 0, kTarget}, a, b, options);
    success += path.status == sightline::planning::PlanStatus::success ? 1 : 0;
    iterations += path.iterations;
    evaluated += path.evaluated_edges;
    ++i;
  }
  state.counters["success_rate"] = as_double(success) / as_double(i);
  state.counters["iterations"] = as_double(iterations) / as_double(i);
  state.counters["evaluated_edges"] = as_double(evaluated) / as_double(i);
}

// ---------------------------------------------------------------------------------------------
// Registration: each figure with its baseline right after it.

void register_all() {
  using benchmark::kMicrosecond;
  using benchmark::kNanosecond;
  // SPEC: 6-joint FK 0.14 us.
  benchmark::RegisterBenchmark("FK/sensor_pose", BM_SensorPose)->Unit(kNanosecond);
  benchmark::RegisterBenchmark("FK/link_poses", BM_LinkPoses)->Unit(kNanosecond);
  benchmark::RegisterBenchmark("FK/hand_chain (baseline)", BM_HandChain)->Unit(kNanosecond);

  benchmark::RegisterBenchmark("Bounds/segment_bounds", BM_SegmentBounds)->Unit(kNanosecond);
  benchmark::RegisterBenchmark("Bounds/camera_frame_bound", BM_CameraFrameBound)->Unit(kNanosecond);
  benchmark::RegisterBenchmark("Bounds/dense_arc_length_100fk (baseline)", BM_DenseArcLength)
      ->Unit(kMicrosecond);

  benchmark::RegisterBenchmark("Collision/check/random", BM_CheckRandom)->Unit(kMicrosecond);
  benchmark::RegisterBenchmark("Collision/check/free", BM_CheckFree)->Unit(kMicrosecond);
  benchmark::RegisterBenchmark("Collision/clearance/free", BM_ClearanceFree)->Unit(kMicrosecond);
  benchmark::RegisterBenchmark("Collision/clearance/random", BM_ClearanceRandom)
      ->Unit(kMicrosecond);
  for (const char* id : {"self_only", "panel", "pillar", "floor"}) {
    const std::string n(id);
    benchmark::RegisterBenchmark(("Collision/check/free/" + n).c_str(), BM_CheckOnly, n)
        ->Unit(kMicrosecond);
    benchmark::RegisterBenchmark(("Collision/clearance/free/" + n).c_str(), BM_ClearanceOnly, n)
        ->Unit(kMicrosecond);
  }

  // Each segment exactly once, so that the time and the counters cover the same segments.
  benchmark::RegisterBenchmark("Motion/check_motion", BM_CheckMotion)
      ->Unit(kMicrosecond)
      ->Iterations(kMotionSegments);
  benchmark::RegisterBenchmark("Motion/naive_0.01rad (baseline)", BM_NaiveMotion)
      ->Unit(kMicrosecond)
      ->Iterations(kMotionSegments);

  // Motion visibility: each edge set with its dense baseline right after the adaptive runs,
  // every edge exactly once so that times and counters cover the same edges.
  for (const auto& [set, set_name, edges] :
       {std::tuple{EdgeSet::short_random, "short", kShortVisibilityEdges},
        std::tuple{EdgeSet::roadmap_like, "roadmap_like", kRoadmapLikeEdges},
        std::tuple{EdgeSet::local_roadmap, "local_roadmap", kLocalRoadmapEdges}}) {
    for (const auto& [e, e_name] :
         {std::pair{Evaluator::adaptive_pose_aware, "adaptive_pose_aware"},
          std::pair{Evaluator::adaptive_field, "adaptive_field"},
          std::pair{Evaluator::adaptive_tree, "adaptive_tree"},
          std::pair{Evaluator::adaptive_grid, "adaptive_grid"},
          std::pair{Evaluator::adaptive_one_sided, "adaptive_one_sided"},
          std::pair{Evaluator::adaptive_worst_case, "adaptive_worst_case"},
          std::pair{Evaluator::dense, "dense (baseline)"},
          std::pair{Evaluator::ideal_dense, "ideal_dense (baseline)"}}) {
      const std::string name = std::string("MotionVisibility/") + set_name + "/" + e_name;
      benchmark::RegisterBenchmark(name.c_str(), BM_MotionVisibility, set, e)
          ->Unit(kMicrosecond)
          ->Iterations(static_cast<benchmark::IterationCount>(edges));
    }
  }

  for (const char* part : {"boundary_distance", "tree_distance", "boundary_visible",
                           "oracle_occluded", "frustum_bound", "field_lookup", "fk"}) {
    const std::string n(part);
    benchmark::RegisterBenchmark(("MotionVisibility/parts/" + n).c_str(), BM_VisibilityPart, n)
        ->Unit(kNanosecond);
  }

  benchmark::RegisterBenchmark("Planner/static_query/dijkstra", BM_StaticQuery, false)
      ->Unit(kMicrosecond);
  benchmark::RegisterBenchmark("Planner/static_query/path_tree", BM_StaticQuery, true)
      ->Unit(kMicrosecond);
  for (const auto& [scene, one_of_three] :
       {std::pair{"exp3_panel_5cm", false}, std::pair{"exp4_one_panel_20cm", true}}) {
    for (const auto& [kind, incremental] :
         {std::pair{"incremental", true}, std::pair{"full (baseline)", false}}) {
      benchmark::RegisterBenchmark(
          (std::string("Planner/scene_update/") + scene + "/" + kind).c_str(), BM_SceneUpdate,
          incremental, one_of_three)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1)
          ->UseRealTime();
    }
  }
  benchmark::RegisterBenchmark("Planner/dynamic_query/exp4_panels", BM_DynamicQuery)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(static_cast<benchmark::IterationCount>(kPlannerQueries));

  // Minutes each, so only on request: SIGHTLINE_BENCH_ROADMAP=1 (and select them with
  // --benchmark_filter=RoadmapBuild). Built once each; wall-clock time, as the edge checks run
  // on all cores.
  const char* roadmap = std::getenv("SIGHTLINE_BENCH_ROADMAP");
  if (roadmap != nullptr && std::string(roadmap) == "1") {
    for (const NeighbourMetric metric :
         {NeighbourMetric::task_space, NeighbourMetric::joint_space}) {
      const std::string name =
          "RoadmapBuild/exp3_5000_k20/" + std::string(sightline::planning::to_string(metric));
      benchmark::RegisterBenchmark(name.c_str(), BM_RoadmapBuild, metric)
          ->Unit(benchmark::kSecond)
          ->Iterations(1)
          ->UseRealTime();
    }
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
