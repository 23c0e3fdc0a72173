#include "sightline/planning/motion_visibility.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "../support/expect_throws.hpp"
#include "../support/motion_edges.hpp"
#include "../support/robots.hpp"
#include "../support/scenes.hpp"
#include "occluded_target_test.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::planning {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;
using Options = MotionVisibilityOptions;
constexpr double kEpsilon = 0.01;

// A gantry: three prismatic joints move the camera (looking up, +z) in x, y, z.

// A 40 cm square slab at z 0.9..1.1 under a target at (0, 0, 2): its shadow at height z has the
// half-width 0.2 (2 - z) / 0.9, so 0.4 at z = 0.2.
class GantryTest : public test::OccludedTargetTest {
 protected:
  GantryTest()
      : OccludedTargetTest({{"slab", geometry::make_box({-0.2, -0.2, 0.9}, {0.2, 0.2, 1.1})}},
                           {0.0, 0.0, 2.0}),
        robot_(test::gantry_robot()) {}

  static VectorXd at(double x, double z = 0.2) { return Vector3d(x, 0.0, z); }

  RobotModel robot_;
};

TEST_F(GantryTest, StraightPathCrossingOneSeparatingFace) {
  for (const auto evaluator :
       {Options::Evaluator::adaptive, Options::Evaluator::dense, Options::Evaluator::ideal_dense}) {
    const auto mv = evaluate_motion(robot_, target(), at(0.0), at(1.0), {.evaluator = evaluator});
    ASSERT_EQ(mv.crossings.size(), 1u);
    EXPECT_EQ(mv.crossings[0].kind, VisibilityCrossing::Kind::occlusion);
    EXPECT_NEAR(mv.crossings[0].tau, 0.4, kEpsilon / 2);
    ASSERT_EQ(mv.segments.size(), 2u);
    EXPECT_EQ(mv.segments[0].label, SegmentLabel::occluded);
    EXPECT_EQ(mv.segments[1].label, SegmentLabel::visible);
    EXPECT_NEAR(mv.w_occ, 0.4, kEpsilon / 2);
    EXPECT_NEAR(mv.sensor_arc, 1.0, 1e-9);
    EXPECT_NEAR(mv.w_dist, 1.0, 1e-12);
    EXPECT_NEAR(mv.weight, 0.01 * mv.w_dist + 0.99 * mv.w_occ, 1e-12);
    // 1 m at up to 0.5 m/s, accelerating at 1 m/s^2 (the default): 0.125 m ramping up in
    // 0.5 s, then cruising; the first 0.4 m, in the shadow, take 0.5 + 0.275 / 0.5 = 1.05 s.
    EXPECT_NEAR(mv.time_out_of_sight, 1.05, 0.02);
  }
}

TEST_F(GantryTest, PathThatEntersAndLeavesAShadow) {
  const auto mv = evaluate_motion(robot_, target(), at(-1.0), at(1.0), {});
  ASSERT_EQ(mv.crossings.size(), 2u);
  EXPECT_NEAR(mv.crossings[0].tau, 0.3, kEpsilon / 4);
  EXPECT_NEAR(mv.crossings[1].tau, 0.7, kEpsilon / 4);
  ASSERT_EQ(mv.segments.size(), 3u);
  EXPECT_EQ(mv.segments[1].label, SegmentLabel::occluded);
  EXPECT_NEAR(mv.w_occ, 0.8, kEpsilon);
  EXPECT_NEAR(mv.longest_loss, mv.w_occ, 1e-12);
  // Hard mode: any loss is prohibitive; a clear path is not.
  EXPECT_EQ(evaluate_motion(robot_, target(), at(-1.0), at(1.0), {.hard = true}).weight, 1e9);
  EXPECT_LT(evaluate_motion(robot_, target(), at(0.6), at(1.0), {.hard = true}).weight, 1.0);
}

TEST_F(GantryTest, LossesSpanningTwoEdgesJoinIntoOneRun) {
  const auto first = evaluate_motion(robot_, target(), at(-1.0), at(0.0), {});
  const auto second = evaluate_motion(robot_, target(), at(0.0), at(1.0), {});
  EXPECT_NEAR(first.longest_loss, 0.4, kEpsilon);
  EXPECT_NEAR(second.longest_loss, 0.4, kEpsilon);
  EXPECT_NEAR(longest_loss({first, second}), 0.8, kEpsilon);
  // Walking the second edge backwards puts its loss at the wrong end: no join.
  EXPECT_NEAR(longest_loss({first, reversed(second)}), 0.4, kEpsilon);
  const auto back = reversed(second);
  EXPECT_EQ(back.segments.front().label, SegmentLabel::visible);
  EXPECT_NEAR(back.crossings[0].tau, 0.6, kEpsilon / 2);
}

TEST_F(GantryTest, AdaptiveNeedsFewEvaluationsFarFromTheBoundary) {
  // 2 m well outside the shadow: the ends' clearances settle it without bisection.
  const auto adaptive = evaluate_motion(robot_, target(), at(1.0, -1.0), at(1.0, 1.0), {});
  const auto dense = evaluate_motion(robot_, target(), at(1.0, -1.0), at(1.0, 1.0),
                                     {.evaluator = Options::Evaluator::dense});
  EXPECT_TRUE(adaptive.crossings.empty());
  EXPECT_LE(adaptive.distance_evaluations, 8u);
  EXPECT_GE(dense.visibility_evaluations, 400u);
}

// One revolute joint turns a camera 10 cm off the axis; the target 2 m away leaves the
// vertical field of view (camera y is horizontal here) and comes back.
TEST(MotionVisibility, RotationTakesTheTargetOutOfViewAndBack) {
  SensorMount m;
  m.sensor_link = "arm";
  m.X_LC.translation() = Vector3d(0.1, 0.0, 0.0);
  m.X_LC.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Vector3d::UnitY()).toRotationMatrix();
  m.field_of_view = {.horizontal_fov = 1.0, .vertical_fov = 0.8};
  const auto robot = RobotModel::from_urdf_string(
      "<robot name='turn'><link name='base'/><link name='arm'/>"
      "<joint name='j' type='revolute'><parent link='base'/><child link='arm'/><axis xyz='0 0 1'/>"
      "<limit lower='-2' upper='2' effort='1' velocity='1'/></joint></robot>",
      "turn.urdf", ".", m);
  const Vector3d target(2.0, 0.0, 0.0);
  const std::vector<geometry::Occluder> none;
  const geometry::OcclusionBoundary boundary(none, {target}, {});
  const geometry::LineOfSightOracle oracle(none);
  const VisibilityTarget t{&boundary, &oracle, 0, target};
  VectorXd qa(1), qb(1);
  qa << -1.0;
  qb << 1.0;
  // Where the target leaves the view, found independently by a fine scan of the frustum test.
  const geometry::CameraFrustum frustum(m.field_of_view);
  std::vector<double> truth;
  bool previous = false;
  for (int i = 0; i <= 200000; ++i) {
    const double tau = i / 200000.0;
    VectorXd q(1);
    q << -1.0 + 2.0 * tau;
    const bool seen = frustum.contains(robot.sensor_pose(q).inverse() * target);
    if (i > 0 && seen != previous) truth.push_back(tau);
    previous = seen;
  }
  ASSERT_EQ(truth.size(), 2u);
  const auto mv = evaluate_motion(robot, t, qa, qb, {});
  ASSERT_EQ(mv.crossings.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(mv.crossings[k].kind, VisibilityCrossing::Kind::field_of_view);
    EXPECT_NEAR(mv.crossings[k].tau, truth[k], 0.005);
  }
  ASSERT_EQ(mv.segments.size(), 3u);
  EXPECT_EQ(mv.segments[0].label, SegmentLabel::out_of_view);
  EXPECT_EQ(mv.segments[1].label, SegmentLabel::visible);
  EXPECT_EQ(mv.segments[2].label, SegmentLabel::out_of_view);
  // The camera's arc out of view: 0.1 m times the angle.
  EXPECT_NEAR(mv.w_occ, 0.1 * 2.0 * (truth[0] + 1.0 - truth[1]), 1e-3);
  // Without the field of view, nothing is lost.
  EXPECT_TRUE(evaluate_motion(robot, t, qa, qb, {.field_of_view = false}).crossings.empty());
}

// Adaptive against dense on random short motions of a workcell: labels agree away from
// crossings, every dense change is found, penalties agree.
struct Workcell {
  std::string name;
  RobotModel robot;
  std::vector<geometry::Occluder> occluders;
  Vector3d target;
  bool field_of_view;
};

void compare_evaluators(const Workcell& cell, int motions, unsigned seed,
                        Options::Evaluator evaluator = Options::Evaluator::adaptive) {
  const geometry::OcclusionBoundary boundary(cell.occluders, {cell.target}, {});
  const geometry::LineOfSightOracle oracle(cell.occluders);
  const geometry::CameraFrustum frustum(cell.robot.mount().field_of_view);
  const VisibilityTarget t{&boundary, &oracle, 0, cell.target};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto random_q = [&] {
    VectorXd q(cell.robot.dof());
    for (std::size_t i = 0; i < cell.robot.dof(); ++i) {
      const auto& j = cell.robot.joints()[i];
      q[static_cast<Eigen::Index>(i)] = j.lower + (j.upper - j.lower) * u(rng);
    }
    return q;
  };
  std::size_t adaptive_evaluations = 0, dense_evaluations = 0, changes = 0, checked = 0;
  for (int n = 0; n < motions; ++n) {
    const VectorXd qa = random_q();
    const VectorXd qb = qa + 0.15 * (random_q() - qa);
    const Options options{.evaluator = evaluator, .field_of_view = cell.field_of_view};
    Options dense_options = options;
    dense_options.evaluator = Options::Evaluator::dense;
    const auto adaptive = evaluate_motion(cell.robot, t, qa, qb, options);
    const auto dense = evaluate_motion(cell.robot, t, qa, qb, dense_options);
    adaptive_evaluations += adaptive.distance_evaluations + adaptive.visibility_evaluations;
    dense_evaluations += dense.visibility_evaluations;
    changes += dense.crossings.size();
    // Fine samples with their arc length from the start.
    const int fine = 300;
    std::vector<double> arc(fine + 1, 0.0);
    std::vector<Eigen::Isometry3d> X(fine + 1);
    for (int i = 0; i <= fine; ++i) {
      const double tau = static_cast<double>(i) / fine;
      X[i] = cell.robot.sensor_pose((1 - tau) * qa + tau * qb);
      if (i > 0) arc[i] = arc[i - 1] + (X[i].translation() - X[i - 1].translation()).norm();
    }
    auto arc_at = [&](double tau) {
      const double x = tau * fine;
      const int i = std::min(fine - 1, static_cast<int>(x));
      return arc[i] + (x - i) * (arc[i + 1] - arc[i]);
    };
    auto label_of = [](const MotionVisibility& mv, double tau) {
      for (const auto& s : mv.segments) {
        if (tau <= s.tau_end) return s.label;
      }
      return mv.segments.back().label;
    };
    for (int i = 0; i <= fine; ++i) {
      const double tau = static_cast<double>(i) / fine;
      bool near_crossing = false;
      for (const auto* mv : {&adaptive, &dense}) {
        for (const auto& c : mv->crossings)
          near_crossing |= std::abs(arc_at(c.tau) - arc[i]) < 2 * kEpsilon;
      }
      if (near_crossing) continue;
      const bool occluded = oracle.occluded(X[i].translation(), cell.target);
      const bool out = cell.field_of_view && !frustum.contains(X[i].inverse() * cell.target);
      const SegmentLabel truth = occluded && out ? SegmentLabel::occluded_and_out_of_view
                                 : occluded      ? SegmentLabel::occluded
                                 : out           ? SegmentLabel::out_of_view
                                                 : SegmentLabel::visible;
      ASSERT_EQ(label_of(adaptive, tau), truth) << cell.name << " motion " << n << " tau " << tau;
      ++checked;
    }
    // Every change dense sampling sees is found by the adaptive segmentation.
    for (const auto& c : dense.crossings) {
      bool found = false;
      for (const auto& a : adaptive.crossings)
        found |= a.kind == c.kind && std::abs(arc_at(a.tau) - arc_at(c.tau)) < 2 * kEpsilon;
      ASSERT_TRUE(found) << cell.name << " motion " << n << ": dense crossing at tau " << c.tau
                         << " not found";
    }
    const double tolerance = kEpsilon * static_cast<double>(std::max(adaptive.crossings.size(),
                                                                     dense.crossings.size())) +
                             1e-3;
    ASSERT_NEAR(adaptive.w_occ, dense.w_occ, tolerance) << cell.name << " motion " << n;
    ASSERT_NEAR(adaptive.sensor_arc, dense.sensor_arc, 1e-3);
  }
  EXPECT_GT(changes, static_cast<std::size_t>(motions) / 20)
      << "the motions should see visibility change";
  EXPECT_GT(checked, static_cast<std::size_t>(motions) * 200);
  if (evaluator == Options::Evaluator::adaptive) {
    EXPECT_LT(3 * adaptive_evaluations, dense_evaluations)
        << "adaptive " << adaptive_evaluations << " vs dense " << dense_evaluations;
  } else {  // the ideal dense sampler: fewer ray casts than dense, never more
    EXPECT_LT(adaptive_evaluations, dense_evaluations);
  }
  ::testing::Test::RecordProperty(cell.name + "_adaptive_evaluations",
                                  static_cast<int>(adaptive_evaluations));
  ::testing::Test::RecordProperty(cell.name + "_dense_evaluations",
                                  static_cast<int>(dense_evaluations));
}

std::filesystem::path bundled(const char* name) {
  return std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets" / "robots" / name;
}

TEST(MotionVisibility, AdaptiveAgreesWithDenseInTheExperiment3Workcell) {
  SensorMount mount = test::mount_on("tool0");
  mount.field_of_view = {.horizontal_fov = 1.081, .vertical_fov = 0.846, .near = 0.05, .far = 4.0};
  const auto scene = test::s_panel_scene();
  compare_evaluators({"exp3", RobotModel::from_urdf_file(bundled("crs_a465/crs_a465.urdf"), mount),
                      scene.occluders, scene.targets[0], true},
                     1000, 11);
}

TEST(MotionVisibility, AdaptiveAgreesWithDenseInTheExperiment1Workcell) {
  // The car body 2.2 m along +y from the IRB 6600's base; the target inside it.
  auto scene = test::car_body_scene();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Vector3d(0.0, 2.2, 0.0);
  for (auto& o : scene.occluders) o.mesh = geometry::transformed(o.mesh, X);
  compare_evaluators(
      {"exp1",
       RobotModel::from_urdf_file(bundled("abb_irb6600/irb6600.urdf"), test::mount_on("tool0")),
       scene.occluders, X * scene.targets[0], false},
      1000, 12);
}

TEST(MotionVisibility, AdaptiveAgreesWithDenseOnASharedRobot) {
  const auto robots = test::shared_robots();
  if (robots.empty()) GTEST_SKIP() << "../shared/data is absent";
  SensorMount mount = test::mount_on("tool0");
  mount.field_of_view = {.horizontal_fov = 1.2, .vertical_fov = 0.9};
  const auto scene = test::s_panel_scene();
  compare_evaluators({"ur5", RobotModel::from_urdf_file(robots[0].urdf, mount, robots[0].packages),
                      scene.occluders, scene.targets[0], true},
                     1000, 13);
}

RobotModel experiment3_robot() {
  SensorMount mount = test::mount_on("tool0");
  mount.field_of_view = {.horizontal_fov = 1.081, .vertical_fov = 0.846, .near = 0.05, .far = 4.0};
  return RobotModel::from_urdf_file(bundled("crs_a465/crs_a465.urdf"), mount);
}

// The ideal dense sampler against the ray-cast oracle and dense, as the adaptive one above.
TEST(MotionVisibility, IdealDenseAgreesWithDenseInTheExperiment3Workcell) {
  const auto scene = test::s_panel_scene();
  compare_evaluators({"exp3_ideal", experiment3_robot(), scene.occluders, scene.targets[0], true},
                     300, 21, Options::Evaluator::ideal_dense);
}

TEST(MotionVisibility, IdealDenseAgreesWithDenseInTheExperiment1Workcell) {
  auto scene = test::car_body_scene();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Vector3d(0.0, 2.2, 0.0);
  for (auto& o : scene.occluders) o.mesh = geometry::transformed(o.mesh, X);
  compare_evaluators(
      {"exp1_ideal",
       RobotModel::from_urdf_file(bundled("abb_irb6600/irb6600.urdf"), test::mount_on("tool0")),
       scene.occluders, X * scene.targets[0], false},
      300, 22, Options::Evaluator::ideal_dense);
}

// The two kinds of edge of bench/planning_bench.cpp's MotionVisibility benchmarks (fewer of
// them): short random motions, and each of the first FOV-screened nodes joined to its nearest
// other node by sensor position (long joint motions that cross the boundary about 3 times).
// On every edge the ideal dense sampler counts the crossings dense counts, each of the same
// kind and within epsilon of dense's along the sensor's arc, with fewer ray casts.
TEST(MotionVisibility, IdealDenseCountsTheCrossingsDenseCounts) {
  const RobotModel robot = experiment3_robot();
  const auto scene = test::s_panel_scene();
  const Vector3d target = scene.targets[0];
  const geometry::OcclusionBoundary boundary(scene.occluders, {target}, {});
  const geometry::LineOfSightOracle oracle(scene.occluders);
  const VisibilityTarget t{&boundary, &oracle, 0, target};
  const auto edges = test::benchmark_like_edges(robot, target);
  std::size_t crossings = 0, ideal_casts = 0, dense_casts = 0;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const auto& [qa, qb] = edges[e];
    const auto dense = evaluate_motion(robot, t, qa, qb, {.evaluator = Options::Evaluator::dense});
    const auto ideal =
        evaluate_motion(robot, t, qa, qb, {.evaluator = Options::Evaluator::ideal_dense});
    ASSERT_EQ(ideal.crossings.size(), dense.crossings.size()) << "edge " << e;
    for (std::size_t k = 0; k < dense.crossings.size(); ++k) {
      EXPECT_EQ(ideal.crossings[k].kind, dense.crossings[k].kind) << "edge " << e;
      if (ideal.crossings[k].kind == VisibilityCrossing::Kind::occlusion) {
        EXPECT_LT((ideal.crossings[k].p_W - dense.crossings[k].p_W).norm(), kEpsilon)
            << "edge " << e << " crossing " << k;
      }
    }
    EXPECT_NEAR(ideal.w_occ, dense.w_occ,
                kEpsilon * static_cast<double>(dense.crossings.size()) + 1e-3)
        << "edge " << e;
    EXPECT_LE(ideal.visibility_evaluations, dense.visibility_evaluations) << "edge " << e;
    crossings += dense.crossings.size();
    ideal_casts += ideal.visibility_evaluations;
    dense_casts += dense.visibility_evaluations;
  }
  EXPECT_GT(crossings, edges.size() / 2) << "the edges should see visibility change";
  ::testing::Test::RecordProperty("ideal_dense_casts", static_cast<int>(ideal_casts));
  ::testing::Test::RecordProperty("dense_casts", static_cast<int>(dense_casts));
}

// MotionBounds against the arcs it bounds, sampled densely: on random motions and on random
// sub-intervals of them (the bisection's intervals), the sensor's arc and the arc of a target in
// the camera frame (2000-piece FK polylines, which can only fall short of the true arcs) never
// exceed the bounds; and the bounds are tighter on average than the one-sided ones they replace.
void check_motion_bounds(const RobotModel& robot, double fraction, unsigned seed) {
  const MotionBounds bounds(robot);
  const std::string name = robot.name() + "_" + std::to_string(static_cast<int>(100 * fraction));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto random_q = [&] {
    VectorXd q(robot.dof());
    for (std::size_t i = 0; i < robot.dof(); ++i) {
      const auto& j = robot.joints()[i];
      q[static_cast<Eigen::Index>(i)] = j.lower + (j.upper - j.lower) * u(rng);
    }
    return q;
  };
  double sensor_new = 0.0, sensor_old = 0.0, camera_new = 0.0, camera_old = 0.0, sensor_true = 0.0,
         camera_true = 0.0;
  constexpr int kMotions = 300, kPieces = 2000;
  for (int n = 0; n < kMotions; ++n) {
    const VectorXd q0 = random_q();
    const VectorXd q1 = q0 + fraction * (random_q() - q0);
    double t1 = 0.0, t2 = 1.0;
    if (n % 2 == 1) {  // a sub-interval
      t1 = u(rng);
      t2 = t1 + (1.0 - t1) * u(rng);
    }
    const VectorXd qa = (1 - t1) * q0 + t1 * q1, qb = (1 - t2) * q0 + t2 * q1;
    const Vector3d target(-2.0 + 4.0 * u(rng), -2.0 + 4.0 * u(rng), 3.0 * u(rng));
    MotionBounds::Frames fa, fb;
    bounds.frames(qa, fa);
    bounds.frames(qb, fb);
    ASSERT_LT((fa.X_WS.matrix() - robot.sensor_pose(qa).matrix()).norm(), 1e-12);
    double sensor = 0.0, camera = 0.0;
    Eigen::Isometry3d previous = fa.X_WS;
    for (int k = 1; k <= kPieces; ++k) {
      const double tau = static_cast<double>(k) / kPieces;
      const Eigen::Isometry3d X = robot.sensor_pose((1 - tau) * qa + tau * qb);
      sensor += (X.translation() - previous.translation()).norm();
      camera += (X.inverse() * target - previous.inverse() * target).norm();
      previous = X;
    }
    const double sensor_bound = bounds.sensor_arc(fa, fb);
    const double camera_bound = bounds.camera_frame_arc(fa, fb, target);
    ASSERT_GE(sensor_bound, sensor) << name << " motion " << n;
    ASSERT_GE(camera_bound, camera) << name << " motion " << n;
    // Either end may come first.
    ASSERT_NEAR(bounds.sensor_arc(fb, fa), sensor_bound, 1e-12);
    ASSERT_LE(sensor_bound, robot.segment_bounds(qa, qb).pose_aware + 1e-12);
    ASSERT_LE(camera_bound, robot.camera_frame_bound(qa, qb, target) + 1e-12);
    sensor_new += sensor_bound;
    sensor_old += robot.segment_bounds(qa, qb).pose_aware;
    camera_new += camera_bound;
    camera_old += robot.camera_frame_bound(qa, qb, target);
    sensor_true += sensor;
    camera_true += camera;
  }
  ::testing::Test::RecordProperty(name + "_sensor_bound_over_arc",
                                  std::to_string(sensor_new / sensor_true));
  ::testing::Test::RecordProperty(name + "_one_sided_over_arc",
                                  std::to_string(sensor_old / sensor_true));
  ::testing::Test::RecordProperty(name + "_camera_bound_over_arc",
                                  std::to_string(camera_new / camera_true));
  ::testing::Test::RecordProperty(name + "_camera_frame_bound_over_arc",
                                  std::to_string(camera_old / camera_true));
}

TEST(MotionVisibility, MotionBoundsNeverFallBelowTheSampledArcs) {
  check_motion_bounds(experiment3_robot(), 0.15, 31);
  check_motion_bounds(experiment3_robot(), 1.0, 32);
  // The bisection's last intervals are short: there the second-order bounds decide.
  check_motion_bounds(experiment3_robot(), 0.02, 36);
  check_motion_bounds(experiment3_robot(), 0.002, 37);
  check_motion_bounds(
      RobotModel::from_urdf_file(bundled("abb_irb6600/irb6600.urdf"), test::mount_on("tool0")), 0.3,
      33);
  check_motion_bounds(test::gantry_robot(), 1.0, 34);
  const auto robots = test::shared_robots();
  if (!robots.empty()) {
    check_motion_bounds(
        RobotModel::from_urdf_file(robots[0].urdf, test::mount_on("tool0"), robots[0].packages),
        0.5, 35);
  }
}

// The distance grid: its bounds hold at random points (against the exact distance), and the
// adaptive evaluator finds the same crossings with it as without it, bit for bit.
TEST(MotionVisibility, DistanceGridBoundsTheDistanceAndChangesNoResult) {
  const RobotModel robot = experiment3_robot();
  const auto scene = test::s_panel_scene();
  const Vector3d target = scene.targets[0];
  const geometry::OcclusionBoundary boundary(scene.occluders, {target}, {});
  const Eigen::AlignedBox3d box(Vector3d(-1.0, -1.0, -0.2), Vector3d(1.0, 1.0, 1.4));
  const BoundaryDistanceGrid grid(boundary, 0, {.box = box, .resolution = 0.03});
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int n = 0; n < 2000; ++n) {
    const Vector3d p(-1.1 + 2.2 * u(rng), -1.1 + 2.2 * u(rng), -0.3 + 1.8 * u(rng));
    BoundaryDistanceGrid::Bounds b;
    if (!grid.bounds(p, b)) {
      EXPECT_FALSE(box.contains(p));
      continue;
    }
    const double d = boundary.distance(p, 0);
    ASSERT_LE(b.lower, d) << "point " << n;
    ASSERT_GE(b.upper, d) << "point " << n;
    ASSERT_LE(b.upper - b.lower, 0.03 * std::sqrt(3.0) + 1e-6);
  }
  const VisibilityTarget plain{&boundary, nullptr, 0, target};
  VisibilityTarget with_grid = plain;
  with_grid.grid = &grid;
  auto random_q = [&] {
    VectorXd q(robot.dof());
    for (std::size_t i = 0; i < robot.dof(); ++i) {
      const auto& j = robot.joints()[i];
      q[static_cast<Eigen::Index>(i)] = j.lower + (j.upper - j.lower) * u(rng);
    }
    return q;
  };
  std::size_t exact_plain = 0, exact_grid = 0, crossings = 0;
  for (int n = 0; n < 300; ++n) {
    const VectorXd qa = random_q();
    const VectorXd qb = qa + (n % 2 == 0 ? 0.15 : 1.0) * (random_q() - qa);
    const auto a = evaluate_motion(robot, plain, qa, qb, {});
    const auto b = evaluate_motion(robot, with_grid, qa, qb, {});
    ASSERT_EQ(a.crossings.size(), b.crossings.size()) << "motion " << n;
    for (std::size_t k = 0; k < a.crossings.size(); ++k) {
      ASSERT_EQ(a.crossings[k].tau, b.crossings[k].tau) << "motion " << n;
      ASSERT_EQ(a.crossings[k].kind, b.crossings[k].kind) << "motion " << n;
    }
    ASSERT_EQ(a.w_occ, b.w_occ);
    exact_plain += a.distance_evaluations;
    exact_grid += b.distance_evaluations;
    crossings += a.crossings.size();
  }
  EXPECT_GT(crossings, 100u);
  EXPECT_LE(exact_grid, exact_plain);
  EXPECT_GT(grid.filled(), 0u);
  // A grid of another target, and bad grids, are refused.
  const VisibilityTarget other{&boundary, nullptr, 1, target, &grid};
  EXPECT_THROWS_MESSAGE((void)evaluate_motion(robot, other, random_q(), random_q(), {}), InputError,
                        "another target");
  EXPECT_THROWS_MESSAGE(BoundaryDistanceGrid(boundary, 0, {.box = box, .resolution = 0.0}),
                        InputError, "resolution");
  EXPECT_THROWS_MESSAGE(BoundaryDistanceGrid(boundary, 0, {}), InputError, "box");
}

// The segments' arc lengths (adaptive Simpson on the exact speed) against a 20,000-piece FK
// polyline, on whole random motions and short ones: within arc_accuracy (1e-4 m) per segment.
TEST(MotionVisibility, ArcLengthsMatchAFinePolyline) {
  const RobotModel robot = experiment3_robot();
  const auto scene = test::s_panel_scene();
  const geometry::OcclusionBoundary boundary(scene.occluders, {scene.targets[0]}, {});
  const VisibilityTarget t{&boundary, nullptr, 0, scene.targets[0]};
  std::mt19937 rng(51);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto random_q = [&] {
    VectorXd q(robot.dof());
    for (std::size_t i = 0; i < robot.dof(); ++i) {
      const auto& j = robot.joints()[i];
      q[static_cast<Eigen::Index>(i)] = j.lower + (j.upper - j.lower) * u(rng);
    }
    return q;
  };
  for (int n = 0; n < 100; ++n) {
    const VectorXd qa = random_q();
    const VectorXd qb = qa + (n % 2 == 0 ? 1.0 : 0.15) * (random_q() - qa);
    const auto mv = evaluate_motion(robot, t, qa, qb, {});
    for (const auto& segment : mv.segments) {
      constexpr int kPieces = 20000;
      double polyline = 0.0;
      Vector3d previous =
          robot.sensor_pose((1 - segment.tau_begin) * qa + segment.tau_begin * qb).translation();
      for (int k = 1; k <= kPieces; ++k) {
        const double tau = segment.tau_begin + (segment.tau_end - segment.tau_begin) * k / kPieces;
        const Vector3d p = robot.sensor_pose((1 - tau) * qa + tau * qb).translation();
        polyline += (p - previous).norm();
        previous = p;
      }
      ASSERT_NEAR(segment.arc_length, polyline, 1e-4) << "motion " << n;
    }
  }
}

TEST(MotionVisibility, RefusesMissingStructuresAndBadOptions) {
  const auto robot = test::gantry_robot();
  const VisibilityTarget none{nullptr, nullptr, 0, Vector3d::Zero()};
  const VectorXd q = Vector3d::Zero();
  EXPECT_THROWS_MESSAGE((void)evaluate_motion(robot, none, q, q, {}), InputError,
                        "needs an occlusion boundary");
  EXPECT_THROWS_MESSAGE(
      (void)evaluate_motion(robot, none, q, q, {.evaluator = Options::Evaluator::dense}),
      InputError, "needs a line-of-sight oracle");
  const std::vector<geometry::Occluder> empty;
  const geometry::OcclusionBoundary b(empty, {Vector3d(0, 0, 1)}, {});
  const VisibilityTarget t{&b, nullptr, 0, Vector3d(0, 0, 1)};
  EXPECT_THROWS_MESSAGE((void)evaluate_motion(robot, t, q, q, {.lambda = 1.0}), InputError,
                        "lambda");
}

}  // namespace
}  // namespace sightline::planning
