// The depth-camera simulator: exact ranges against an analytic plane, determinism, noise,
// dropout, range limits.
#include "sightline/perception/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "expect_throws.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::perception {
namespace {

// A 20 x 20 m square in the plane z = depth (two triangles), facing the camera at the origin.
std::vector<geometry::TriangleMesh> wall_at(double depth) {
  geometry::TriangleMesh m;
  m.vertices = {{-10, -10, depth}, {10, -10, depth}, {10, 10, depth}, {-10, 10, depth}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return {m};
}

DepthCamera small_camera() {
  DepthCamera c;
  c.width = 64;
  c.height = 48;
  c.fx = c.fy = 50.0;
  c.cx = 31.5;
  c.cy = 23.5;
  return c;
}

TEST(Simulator, HitsAnAnalyticPlaneExactly) {
  const auto scan = simulate_scan(wall_at(2.0), small_camera(), Eigen::Isometry3d::Identity());
  ASSERT_EQ(scan.points_W.size(), 64u * 48u);
  EXPECT_EQ(scan.finite_points(), 64u * 48u);
  const DepthCamera c = small_camera();
  for (std::size_t v = 0; v < c.height; ++v) {
    for (std::size_t u = 0; u < c.width; ++u) {
      const Eigen::Vector3f p = scan.points_W[v * c.width + u];
      EXPECT_NEAR(p.z(), 2.0f, 1e-6f);
      // On the pixel's ray: x = (u - cx) / fx * z.
      EXPECT_NEAR(p.x(), (static_cast<double>(u) - c.cx) / c.fx * 2.0, 1e-5);
      EXPECT_NEAR(p.y(), (static_cast<double>(v) - c.cy) / c.fy * 2.0, 1e-5);
    }
  }
}

TEST(Simulator, PoseMapsTheScanIntoTheWorld) {
  // The camera 1 m above the floor plane z = 0 looking straight down.
  geometry::TriangleMesh floor;
  floor.vertices = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
  floor.triangles = {{0, 1, 2}, {0, 2, 3}};
  const auto X_WC = look_at({0.3, 0.2, 1.0}, {0.3, 0.2, 0.0}, Eigen::Vector3d::UnitY());
  const auto scan = simulate_scan({floor}, small_camera(), X_WC);
  EXPECT_EQ(scan.finite_points(), scan.points_W.size());
  for (const auto& p : scan.points_W) EXPECT_NEAR(p.z(), 0.0f, 1e-6f);
  EXPECT_TRUE(scan.X_WS.isApprox(X_WC));
}

TEST(Simulator, RangeLimitsGiveMissingReturns) {
  DepthCamera c = small_camera();
  c.max_range = 1.5;
  const auto scan = simulate_scan(wall_at(2.0), c, Eigen::Isometry3d::Identity());
  EXPECT_EQ(scan.finite_points(), 0u);
  EXPECT_EQ(scan.points_W.size(), c.width * c.height);  // still organized
  const auto none = simulate_scan({}, small_camera(), Eigen::Isometry3d::Identity());
  EXPECT_EQ(none.finite_points(), 0u);
}

TEST(Simulator, NoiseAndDropoutAreSeeded) {
  DepthCamera c = small_camera();
  c.noise_sigma = 0.01;
  c.dropout = 0.25;
  const auto a = simulate_scan(wall_at(2.0), c, Eigen::Isometry3d::Identity());
  const auto b = simulate_scan(wall_at(2.0), c, Eigen::Isometry3d::Identity());
  c.seed = 2;
  const auto other = simulate_scan(wall_at(2.0), c, Eigen::Isometry3d::Identity());
  std::size_t differ = 0;
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t i = 0; i < a.points_W.size(); ++i) {
    const bool fa = a.points_W[i].allFinite();
    ASSERT_EQ(fa, b.points_W[i].allFinite());
    if (fa) {
      EXPECT_EQ(a.points_W[i], b.points_W[i]);
      sum += a.points_W[i].z() - 2.0;
      sum2 += (a.points_W[i].z() - 2.0) * (a.points_W[i].z() - 2.0);
    }
    differ +=
        (fa != other.points_W[i].allFinite() || (fa && a.points_W[i] != other.points_W[i])) ? 1 : 0;
  }
  EXPECT_GT(differ, a.points_W.size() / 2);
  const double n = static_cast<double>(a.finite_points());
  // 3072 pixels, dropout 0.25: about 2304 returns (binomial sd 24).
  EXPECT_NEAR(n, 0.75 * 3072, 150);
  EXPECT_NEAR(std::sqrt(sum2 / n - (sum / n) * (sum / n)), 0.01, 0.0015);
}

TEST(Simulator, NearestHitWinsAndBothSidesCount) {
  auto scene = wall_at(3.0);
  auto box = geometry::make_box({-0.2, -0.2, 1.0}, {0.2, 0.2, 1.5});
  scene.push_back(box);
  const auto scan = simulate_scan(scene, small_camera(), Eigen::Isometry3d::Identity());
  const DepthCamera c = small_camera();
  // The centre pixel sees the box's near face (z = 1), a corner pixel the wall.
  EXPECT_NEAR(scan.points_W[24 * c.width + 32].z(), 1.0f, 1e-6f);
  EXPECT_NEAR(scan.points_W[0].z(), 3.0f, 1e-6f);
  // From inside the box, its faces are hit from behind.
  const auto inside =
      simulate_scan({box}, small_camera(), Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1.2)));
  EXPECT_NEAR(inside.points_W[24 * c.width + 32].z(), 1.5f, 1e-6f);
}

TEST(Simulator, RefusesBadCameras) {
  DepthCamera c = small_camera();
  c.fx = 0.0;
  EXPECT_THROWS_MESSAGE(simulate_scan(wall_at(1.0), c, Eigen::Isometry3d::Identity()), InputError,
                        "fx and fy");
  c = small_camera();
  c.dropout = 1.5;
  EXPECT_THROWS_MESSAGE(simulate_scan(wall_at(1.0), c, Eigen::Isometry3d::Identity()), InputError,
                        "dropout");
  c = small_camera();
  c.min_range = 2.0;
  c.max_range = 1.0;
  EXPECT_THROWS_MESSAGE(simulate_scan(wall_at(1.0), c, Eigen::Isometry3d::Identity()), InputError,
                        "range");
}

}  // namespace
}  // namespace sightline::perception
