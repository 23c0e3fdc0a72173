// Frames seen from the sensor, against the ray-cast line-of-sight oracle.

#include "sightline/pictures/view.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "sightline/geometry/error.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::apps {
namespace {

using Eigen::Vector3d;

bool near(Rgb a, Rgb b, int tolerance) {
  return std::abs(a.r - b.r) <= tolerance && std::abs(a.g - b.g) <= tolerance &&
         std::abs(a.b - b.b) <= tolerance;
}

std::string str(Rgb c) {
  return "(" + std::to_string(c.r) + ", " + std::to_string(c.g) + ", " + std::to_string(c.b) + ")";
}

ViewCamera identity_camera() { return ViewCamera{}; }  // at the origin looking along world +z

Rgb centre_pixel(const View& view) {
  return view.image.at(view.image.width / 2, view.image.height / 2);
}

// A target 2 m ahead of the identity camera, and nothing else yet.
ViewScene target_ahead() {
  ViewScene scene;
  scene.target_W = {0, 0, 2};
  return scene;
}

// The view of that target past a 60 cm square slab halfway to it, the slab one of `list`
// (ViewScene::occluders or ViewScene::obstacles).
View view_past_slab(std::vector<geometry::TriangleMesh> ViewScene::*list) {
  ViewScene scene = target_ahead();
  (scene.*list).push_back(geometry::make_box({-0.3, -0.3, 0.9}, {0.3, 0.3, 1.1}));
  return render_view(scene, identity_camera());
}

TEST(RenderView, TargetInFrontWithNothingBetweenIsSeen) {
  const View view = render_view(target_ahead(), identity_camera());
  EXPECT_TRUE(view.target_seen);
  EXPECT_EQ(view.image.width, 160);
  EXPECT_EQ(view.image.height, 120);
  EXPECT_EQ(centre_pixel(view), kTargetColour);
  EXPECT_EQ(view.image.at(0, 0), kSeenBorderColour);
  EXPECT_EQ(view.image.at(159, 119), kSeenBorderColour);
  // Far from the target: sky.
  EXPECT_NE(view.image.at(20, 20), kTargetColour);
}

TEST(RenderView, BoxBetweenHidesTheTarget) {
  const View view = view_past_slab(&ViewScene::occluders);
  EXPECT_FALSE(view.target_seen);
  EXPECT_TRUE(near(centre_pixel(view), kOccluderColour, 1)) << str(centre_pixel(view));
  EXPECT_EQ(view.image.at(0, 0), kHiddenBorderColour);
}

TEST(RenderView, ObstaclesAreDrawnButDoNotCountAsOcclusion) {
  const View view = view_past_slab(&ViewScene::obstacles);
  EXPECT_TRUE(view.target_seen);
  EXPECT_TRUE(near(centre_pixel(view), kObstacleColour, 1)) << str(centre_pixel(view));
}

TEST(RenderView, TargetBehindOrOutsideTheFieldOfViewIsNotSeen) {
  ViewScene scene;
  for (const Vector3d& target : {Vector3d(0, 0, -2), Vector3d(2, 0, 1), Vector3d(0, -1.5, 1)}) {
    scene.target_W = target;
    const View view = render_view(scene, identity_camera());
    EXPECT_FALSE(view.target_seen) << target.transpose();
    EXPECT_EQ(view.image.at(0, 0), kHiddenBorderColour);
  }
}

TEST(RenderView, OpenOccluderHidesOnlyFromItsFrontSide) {
  // A single square in the plane z = 1 between camera (origin) and target (0, 0, 2).
  geometry::TriangleMesh square;
  square.vertices = {{-0.3, -0.3, 1}, {0.3, -0.3, 1}, {0.3, 0.3, 1}, {-0.3, 0.3, 1}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};  // normal +z: its front faces the target
  ViewScene scene = target_ahead();
  scene.occluders = {square};
  EXPECT_FALSE(render_view(scene, identity_camera()).target_seen);
  scene.occluders[0].triangles = {{0, 2, 1}, {0, 3, 2}};  // normal -z: its back faces the target
  const View view = render_view(scene, identity_camera());
  EXPECT_TRUE(view.target_seen);
  EXPECT_TRUE(near(centre_pixel(view), kOccluderColour, 1));  // still drawn
}

TEST(RenderView, RejectsBadCameras) {
  ViewCamera camera;
  camera.width = 0;
  EXPECT_THROW(static_cast<void>(render_view(ViewScene{}, camera)), InputError);
  camera = ViewCamera{};
  camera.horizontal_fov = 4.0;
  EXPECT_THROW(static_cast<void>(render_view(ViewScene{}, camera)), InputError);
}

// A rotation taking the camera's +z onto `forward`.
Eigen::Matrix3d looking_along(const Vector3d& forward) {
  const Vector3d z = forward.normalized();
  const Vector3d helper = std::abs(z.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX();
  const Vector3d x = helper.cross(z).normalized();
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  return R;
}

TEST(RenderView, TargetSeenAgreesWithTheLineOfSightOracle) {
  std::mt19937 rng(20240613);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), fraction(0.0, 1.0);
  auto random_vector = [&] { return Vector3d(unit(rng), unit(rng), unit(rng)); };
  ViewCamera camera;
  camera.width = 40;
  camera.height = 30;
  int seen = 0, hidden = 0;
  for (int trial = 0; trial < 200; ++trial) {
    ViewScene scene;
    scene.target_W = random_vector();
    const Vector3d eye =
        scene.target_W + (1.5 + 2.5 * fraction(rng)) * random_vector().normalized();
    // Boxes (closed) and one open triangle pair (a tilted square) around the line of sight.
    std::vector<geometry::Occluder> occluders;
    const int boxes = 1 + trial % 3;
    for (int b = 0; b < boxes; ++b) {
      const Vector3d at =
          eye + (0.2 + 0.6 * fraction(rng)) * (scene.target_W - eye) + 0.3 * random_vector();
      const Vector3d half = Vector3d::Constant(0.05) + 0.15 * (random_vector().cwiseAbs());
      occluders.push_back({"box", geometry::make_box(at - half, at + half)});
    }
    {
      const Vector3d at =
          eye + (0.2 + 0.6 * fraction(rng)) * (scene.target_W - eye) + 0.2 * random_vector();
      const Vector3d u = 0.3 * random_vector(), v = 0.3 * random_vector();
      geometry::TriangleMesh square;
      square.vertices = {at - u - v, at + u - v, at + u + v, at - u + v};
      square.triangles = {{0, 1, 2}, {0, 2, 3}};
      occluders.push_back({"square", square});
    }
    for (const auto& o : occluders) scene.occluders.push_back(o.mesh);

    // Looking roughly at the target, with the target's centre inside the field of view.
    const Eigen::Matrix3d look = looking_along(scene.target_W - eye);
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    X_WC.translation() = eye;
    for (;;) {
      const Eigen::AngleAxisd tilt(0.35 * fraction(rng), random_vector().normalized());
      X_WC.linear() = look * tilt.toRotationMatrix();
      const Vector3d p_C = X_WC.inverse() * scene.target_W;
      if (std::abs(p_C.x()) < 0.9 * p_C.z() * std::tan(camera.horizontal_fov / 2) &&
          std::abs(p_C.y()) < 0.9 * p_C.z() * std::tan(camera.vertical_fov / 2)) {
        break;
      }
    }
    camera.X_WC = X_WC;

    const geometry::LineOfSightOracle oracle(occluders);
    const bool expected = !oracle.occluded(eye, scene.target_W);
    const View view = render_view(scene, camera);
    ASSERT_EQ(view.target_seen, expected) << "trial " << trial;
    (expected ? seen : hidden) += 1;
  }
  // Both outcomes are exercised.
  EXPECT_GT(seen, 30);
  EXPECT_GT(hidden, 30);
}

}  // namespace
}  // namespace sightline::apps
