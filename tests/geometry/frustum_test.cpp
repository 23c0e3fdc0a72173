#include "sightline/geometry/frustum.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "../support/expect_throws.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::geometry {
namespace {

constexpr double kPi = std::numbers::pi;

// 90 degree fields of view: the walls are the planes x = +-z and y = +-z.
CameraFrustum square_frustum(double near = 0.0,
                             double far = std::numeric_limits<double>::infinity()) {
  return CameraFrustum(
      {.horizontal_fov = kPi / 2, .vertical_fov = kPi / 2, .near = near, .far = far});
}

TEST(CameraFrustum, InsideDistanceIsNearestWall) {
  const auto f = square_frustum();
  // On the axis at depth 1: every wall at 1/sqrt(2).
  EXPECT_NEAR(f.signed_distance({0, 0, 1}), 1.0 / std::sqrt(2.0), 1e-12);
  // Closer to the x = z wall: distance (z - x)/sqrt(2).
  EXPECT_NEAR(f.signed_distance({0.5, 0, 1}), 0.5 / std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(f.contains({0.5, 0, 1}));
}

TEST(CameraFrustum, OutsideDistanceToAWall) {
  const auto f = square_frustum();
  // (2, 0, 1): outside beyond the x = z wall, closest point on that face.
  EXPECT_NEAR(f.signed_distance({2, 0, 1}), -1.0 / std::sqrt(2.0), 1e-12);
  EXPECT_FALSE(f.contains({2, 0, 1}));
}

TEST(CameraFrustum, OutsideDistanceToAnEdgeAndTheApex) {
  const auto f = square_frustum();
  // (2, 2, 1): beyond both x = z and y = z walls; the closest point lies on their common edge,
  // the ray t(1, 1, 1)/sqrt(3): distance = |p x d| with d the unit edge direction.
  const Eigen::Vector3d p(2, 2, 1), d = Eigen::Vector3d(1, 1, 1).normalized();
  EXPECT_NEAR(f.signed_distance(p), -(p.cross(d)).norm(), 1e-12);
  // Behind the camera on the axis: the apex is closest.
  EXPECT_NEAR(f.signed_distance({0, 0, -2}), -2.0, 1e-12);
}

TEST(CameraFrustum, NearAndFarPlanes) {
  const auto f = square_frustum(0.5, 3.0);
  EXPECT_NEAR(f.signed_distance({0, 0, 0.6}), 0.1, 1e-12);   // near plane is nearest
  EXPECT_NEAR(f.signed_distance({0, 0, 2.9}), 0.1, 1e-12);   // far plane
  EXPECT_NEAR(f.signed_distance({0, 0, 0.2}), -0.3, 1e-12);  // in front of the near face
  EXPECT_NEAR(f.signed_distance({0, 0, 4.0}), -1.0, 1e-12);  // beyond the far face
  // Beyond the far face's corner (3, 3, 3): distance to that vertex.
  EXPECT_NEAR(f.signed_distance({4, 4, 4}), -std::sqrt(3.0), 1e-12);
}

TEST(CameraFrustum, ExactDistanceMatchesDenseSampling) {
  // Oracle: the minimum distance to a dense sampling of the frustum's surface (near/far box).
  const auto f =
      CameraFrustum({.horizontal_fov = 1.0, .vertical_fov = 0.7, .near = 0.2, .far = 2.0});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng) + 1.0);
    const double exact = f.signed_distance(p);
    const double bound = f.signed_distance_bound(p);
    EXPECT_EQ(exact >= 0, bound >= 0);
    EXPECT_LE(std::abs(bound), std::abs(exact) + 1e-12);
    if (exact >= 0) continue;
    // Sample the surface: points of the frustum whose bound is ~0 (on a wall).
    double best = std::numeric_limits<double>::infinity();
    const int n = 120;
    for (int iz = 0; iz <= n; ++iz) {
      const double z = 0.2 + 1.8 * iz / n;
      const double hx = z * std::tan(0.5), hy = z * std::tan(0.35);
      for (int j = 0; j <= n; ++j) {
        const double s = -1.0 + 2.0 * j / n;
        for (const Eigen::Vector3d& q :
             {Eigen::Vector3d(hx, s * hy, z), Eigen::Vector3d(-hx, s * hy, z),
              Eigen::Vector3d(s * hx, hy, z), Eigen::Vector3d(s * hx, -hy, z)}) {
          best = std::min(best, (q - p).norm());
        }
        if (iz == 0 || iz == n) {
          for (int k = 0; k <= n; ++k) {
            const Eigen::Vector3d q(s * hx, (-1.0 + 2.0 * k / n) * hy, z);
            best = std::min(best, (q - p).norm());
          }
        }
      }
    }
    EXPECT_LE(-exact, best + 1e-9);
    EXPECT_NEAR(-exact, best, 0.03);
  }
}

TEST(CameraFrustum, RejectsBadOptions) {
  EXPECT_THROWS_MESSAGE(CameraFrustum({.horizontal_fov = 0.0}), InputError, "horizontal_fov");
  EXPECT_THROWS_MESSAGE(CameraFrustum({.vertical_fov = 4.0}), InputError, "vertical_fov");
  EXPECT_THROWS_MESSAGE(CameraFrustum({.near = 2.0, .far = 1.0}), InputError, "far");
  EXPECT_THROWS_MESSAGE(CameraFrustum({.near = -1.0}), InputError, "near");
}

}  // namespace
}  // namespace sightline::geometry
