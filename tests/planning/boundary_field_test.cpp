// BoundaryDistanceField (motion_visibility.hpp) against exact distances, and the adaptive
// evaluator with it against itself without it and against the dense evaluator.

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "../support/expect_throws.hpp"
#include "../support/motion_edges.hpp"
#include "../support/robots.hpp"
#include "../support/scenes.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::planning {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;

RobotModel experiment3_robot() {
  SensorMount mount = test::mount_on("tool0");
  mount.field_of_view = {.horizontal_fov = 1.081, .vertical_fov = 0.846, .near = 0.05, .far = 4.0};
  return RobotModel::from_urdf_file(
      std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets/robots/crs_a465/crs_a465.urdf",
      mount);
}

struct World {
  World()
      : robot(experiment3_robot()),
        scene(test::s_panel_scene()),
        boundary(scene.occluders, {scene.targets[0]}, {}),
        oracle(scene.occluders),
        workspace(MotionBounds(robot).reach_box()) {}
  RobotModel robot;
  test::TestScene scene;
  geometry::OcclusionBoundary boundary;
  geometry::LineOfSightOracle oracle;
  Eigen::AlignedBox3d workspace;
};

const World& world() {
  static const World w;
  return w;
}

// The oracle: the field's bounds hold the exact (CGAL) distance at random points of the
// workspace and around it, at the sensor positions of random configurations, and at points
// within a few cells of the boundary (where the bound is tightest), for two resolutions; and its
// hierarchy's exact distances equal the boundary's wherever it gives one (within max_distance).
TEST(BoundaryDistanceField, BoundsHoldTheExactDistanceEverywhere) {
  const World& w = world();
  for (const double resolution : {0.02, 0.035}) {
    const BoundaryDistanceField field(w.boundary, 0,
                                      {.workspace = w.workspace, .resolution = resolution});
    EXPECT_GT(field.pieces(), 0u);
    const double h = 0.5 * std::sqrt(3.0) * resolution;
    std::mt19937 rng(4117);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Vector3d> points;
    const Vector3d lo = w.workspace.min() - Vector3d::Constant(0.3);
    const Vector3d span = w.workspace.sizes() + Vector3d::Constant(0.6);
    for (int n = 0; n < 20000; ++n)
      points.push_back(lo + span.cwiseProduct(Vector3d(u(rng), u(rng), u(rng))));
    for (int n = 0; n < 5000; ++n)
      points.push_back(w.robot.sensor_pose(test::random_configuration(w.robot, rng)).translation());
    for (int n = 0; n < 5000; ++n) {  // near the boundary: its closest points, moved a little
      const Vector3d p = points[static_cast<std::size_t>(n)];
      const Vector3d x = w.boundary.closest(p).point_W;
      points.push_back(x + 3.0 * resolution *
                               (2.0 * Vector3d(u(rng), u(rng), u(rng)) - Vector3d::Ones()));
    }
    std::size_t inside = 0, with_upper = 0, exact_answers = 0;
    double gap = 0.0;
    for (std::size_t n = 0; n < points.size(); ++n) {
      BoundaryDistanceField::Bounds b;
      if (!field.bounds(points[n], b)) {
        ASSERT_FALSE(w.workspace.contains(points[n])) << "point " << n;
        continue;
      }
      ++inside;
      const double d = w.boundary.distance(points[n], 0);
      // The hierarchy's exact distance, where it gives one: the boundary's, up to rounding.
      double exact = 0.0;
      if (field.exact_distance(points[n], std::numeric_limits<double>::infinity(), exact)) {
        ++exact_answers;
        ASSERT_NEAR(exact, d, 1e-9) << "point " << n;
        ASSERT_LE(d, 0.5 + 1e-9) << "point " << n;  // only within max_distance
      } else {
        ASSERT_GE(d, 0.5 - 1e-9) << "point " << n;
      }
      // Below a known upper bound it answers only when the distance is below it.
      if (field.exact_distance(points[n], 0.5 * d, exact)) {
        ASSERT_LT(exact, 0.5 * d + 1e-12);
      }
      ASSERT_LE(b.lower, d) << "point " << n << " resolution " << resolution;
      ASSERT_GE(b.upper, d) << "point " << n << " resolution " << resolution;
      ASSERT_GE(b.lower, 0.0);
      if (std::isfinite(b.upper)) {
        ++with_upper;
        gap += b.upper - b.lower;
        // Both bounds are within about 4 h of the distance (2 h from the marking, |p - c| <= h
        // on either side).
        ASSERT_LE(b.upper - b.lower, 6.0 * h + 1e-4) << "point " << n;
      }
    }
    EXPECT_GT(inside, points.size() / 2);
    EXPECT_GT(with_upper, inside / 4);
    EXPECT_GT(exact_answers, inside / 4);
    ::testing::Test::RecordProperty(
        "mean_gap_mm_" + std::to_string(int(resolution * 1000)),
        static_cast<int>(1000.0 * gap / static_cast<double>(with_upper)));
  }
}

// Edges like the benchmark's two sets (as IdealDenseCountsTheCrossingsDenseCounts).
std::vector<std::pair<VectorXd, VectorXd>> benchmark_like_edges(const World& w) {
  return test::benchmark_like_edges(w.robot, w.scene.targets[0]);
}

// The field changes no decision (its bounds hold the exact distance): the same crossings bit for
// bit as without it, with no more exact distances; and the same crossing count as dense on the
// benchmark-like edges but for merge artefacts (one of the 240 today, edge 203: dense keeps an
// occluded blip 0.0107 in tau long, the adaptive evaluator places its ends under mu apart).
TEST(BoundaryDistanceField, ChangesNoCrossingAndMatchesDense) {
  const World& w = world();
  const BoundaryDistanceField field(w.boundary, 0, {.workspace = w.workspace});
  const VisibilityTarget plain{&w.boundary, &w.oracle, 0, w.scene.targets[0]};
  VisibilityTarget with_field = plain;
  with_field.field = &field;
  std::mt19937 rng(43);
  auto edges = benchmark_like_edges(w);
  for (int n = 0; n < 300; ++n) {
    const VectorXd qa = test::random_configuration(w.robot, rng);
    edges.emplace_back(
        qa, qa + (n % 2 == 0 ? 0.15 : 1.0) * (test::random_configuration(w.robot, rng) - qa));
  }
  std::size_t exact_plain = 0, exact_field = 0, crossings = 0, mismatches = 0;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const auto& [qa, qb] = edges[e];
    const auto a = evaluate_motion(w.robot, plain, qa, qb, {});
    const auto b = evaluate_motion(w.robot, with_field, qa, qb, {});
    ASSERT_EQ(a.crossings.size(), b.crossings.size()) << "edge " << e;
    for (std::size_t k = 0; k < a.crossings.size(); ++k) {
      ASSERT_EQ(a.crossings[k].tau, b.crossings[k].tau) << "edge " << e;
      ASSERT_EQ(a.crossings[k].kind, b.crossings[k].kind) << "edge " << e;
    }
    ASSERT_EQ(a.w_occ, b.w_occ) << "edge " << e;
    ASSERT_EQ(a.samples, b.samples) << "edge " << e;
    exact_plain += a.distance_evaluations;
    exact_field += b.distance_evaluations;
    crossings += a.crossings.size();
    if (e < 240) {  // the benchmark-like edges
      const auto dense = evaluate_motion(w.robot, plain, qa, qb,
                                         {.evaluator = MotionVisibilityOptions::Evaluator::dense});
      if (b.crossings.size() != dense.crossings.size()) {
        // Allowed only as a merge artefact: two crossings of one kind that dense places just
        // over the merge threshold apart (mu in tau) and the adaptive evaluator just under it
        // (each is placed within epsilon / 2), so that it cancels them.
        ++mismatches;
        bool close_pair = false;
        for (std::size_t k = 0; k + 1 < dense.crossings.size(); ++k) {
          close_pair |= dense.crossings[k].kind == dense.crossings[k + 1].kind &&
                        dense.crossings[k + 1].tau - dense.crossings[k].tau < 2.0 * 0.01;
        }
        EXPECT_TRUE(close_pair) << "edge " << e;
        EXPECT_EQ(b.crossings.size() % 2, dense.crossings.size() % 2) << "edge " << e;
      }
    }
  }
  EXPECT_GT(crossings, 200u);
  EXPECT_LE(exact_field, exact_plain);
  EXPECT_LE(mismatches, 2u);
  ::testing::Test::RecordProperty("exact_plain", static_cast<int>(exact_plain));
  ::testing::Test::RecordProperty("exact_field", static_cast<int>(exact_field));
  ::testing::Test::RecordProperty("count_mismatches_with_dense", static_cast<int>(mismatches));
}

TEST(BoundaryDistanceField, BadInputIsRefusedBeforeAllocating) {
  const World& w = world();
  EXPECT_THROWS_MESSAGE(BoundaryDistanceField(w.boundary, 0, {}), InputError, "workspace");
  EXPECT_THROWS_MESSAGE(
      BoundaryDistanceField(w.boundary, 0, {.workspace = w.workspace, .resolution = 0.0}),
      InputError, "resolution");
  EXPECT_THROWS_MESSAGE(BoundaryDistanceField(w.boundary, 1, {.workspace = w.workspace}),
                        InputError, "target 1");
  EXPECT_THROWS_MESSAGE(
      BoundaryDistanceField(
          w.boundary, 0,
          {.workspace = w.workspace, .max_distance = std::numeric_limits<double>::infinity()}),
      InputError, "max_distance");
  // A 1 mm field of a 2 m workspace: some 10^10 cells, refused by its size.
  EXPECT_THROWS_MESSAGE(
      BoundaryDistanceField(w.boundary, 0, {.workspace = w.workspace, .resolution = 0.001}),
      InputError, "MiB");
  // Pieces count too: a grid that fits, but not with the pieces, at a tight limit.
  EXPECT_THROWS_MESSAGE(
      BoundaryDistanceField(
          w.boundary, 0,
          {.workspace = w.workspace, .resolution = 0.05, .max_bytes = std::uint64_t{1} << 20}),
      InputError, "MiB");
}

}  // namespace
}  // namespace sightline::planning
