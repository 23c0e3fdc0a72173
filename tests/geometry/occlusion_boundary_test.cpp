#include "sightline/geometry/occlusion_boundary.hpp"

#include <gtest/gtest.h>

#include <random>
#include <thread>

#include "../support/expect_throws.hpp"
#include "../support/oracles.hpp"
#include "../support/scenes.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::geometry {
namespace {

using Eigen::Vector3d;
using Options = OcclusionBoundary::Options;

constexpr double kEpsilon = 0.01;  // [m], the thesis's sampling parameter

OcclusionBoundary build(const test::TestScene& scene, const Options& options = {}) {
  return OcclusionBoundary(scene.occluders, scene.targets, options);
}

using test::PointSampler;

TEST(OcclusionBoundary, CubeSeenOffEveryFacePlaneCountsByHand) {
  // Target (2, 3, 4) sees the +x, +y and +z faces of the unit cube: 3 squares = 6 triangles in
  // one component, whose outline is the 6-edge silhouette hexagon -> 6 separating quads.
  const std::vector<Occluder> cube{{"cube", make_box({0, 0, 0}, {1, 1, 1})}};
  const OcclusionBoundary b(cube, {Vector3d(2, 3, 4)}, {.radius = 10.0, .caps = true});
  const auto s = b.stats();
  EXPECT_EQ(s.components, 1u);
  EXPECT_EQ(s.front_faces, 6u);
  EXPECT_EQ(s.separating_faces, 6u);
  EXPECT_EQ(s.cap_faces, 6u);
  EXPECT_EQ(s.triangles, 6u + 12u + 6u);
  EXPECT_EQ(s.polygons(), 18u);
  // Straight above the +z face only: 2 triangles, 4 exterior edges.
  const OcclusionBoundary top(cube, {Vector3d(0.5, 0.5, 3)}, {});
  EXPECT_EQ(top.stats().front_faces, 2u);
  EXPECT_EQ(top.stats().separating_faces, 4u);
}

TEST(OcclusionBoundary, CappedComponentsAreClosedOutwardShadowVolumes) {
  for (const auto& scene : {test::box_scene(), test::s_panel_scene(), test::u_shape_scene()}) {
    SCOPED_TRACE(scene.name);
    const auto b = build(scene, {.radius = 4.0, .caps = true});
    const auto surface = b.surface();
    for (std::size_t c = 0; c < b.components().size(); ++c) {
      TriangleMesh soup;
      soup.vertices = surface.mesh.vertices;
      for (std::size_t f = 0; f < surface.mesh.triangles.size(); ++f) {
        if (surface.components[f] == c) soup.triangles.push_back(surface.mesh.triangles[f]);
      }
      const auto welded = test::weld(soup);
      EXPECT_TRUE(is_closed(welded)) << "component " << c;
      EXPECT_GT(signed_volume(welded), 0.0) << "component " << c;
    }
  }
}

TEST(OcclusionBoundary, DistanceEqualsBruteForce) {
  for (const auto& scene : test::all_scenes()) {
    SCOPED_TRACE(scene.name);
    const auto b = build(scene);
    const auto surface = b.surface().mesh;
    PointSampler sampler(scene, b.options().radius, 11);
    OcclusionBoundary::Closest previous = b.closest(sampler.next());
    for (int i = 0; i < 2000; ++i) {
      const Vector3d p = sampler.next();
      const double expected = test::brute_force_distance(surface, p);
      EXPECT_NEAR(b.distance(p), expected, 1e-9);
      const auto closest = b.closest(p);
      EXPECT_NEAR(closest.distance, expected, 1e-9);
      EXPECT_NEAR((closest.point_W - p).norm(), expected, 1e-9);
      EXPECT_NEAR(b.closest(p, previous).distance, expected, 1e-9);
      previous = closest;
    }
  }
}

// The acceptance test of SPEC.md: v(p) agrees with the ray-cast oracle at every point farther
// than epsilon from the boundary.
TEST(OcclusionBoundary, VisibilityAgreesWithRayCastOracleOnEveryScene) {
  for (const auto& scene : test::all_scenes()) {
    SCOPED_TRACE(scene.name);
    const auto b = build(scene);
    const LineOfSightOracle oracle(scene.occluders);
    PointSampler sampler(scene, b.options().radius, 2009);
    std::size_t checked = 0, disagreements = 0, occluded = 0, even_depth = 0;
    while (checked < 100000) {
      const Vector3d p = sampler.next();
      if (b.distance(p) < kEpsilon) continue;
      ++checked;
      for (std::size_t t = 0; t < scene.targets.size(); ++t) {
        const bool expected = !oracle.occluded(p, scene.targets[t]);
        if (b.visible(p, t) != expected) ++disagreements;
        if (!expected) ++occluded;
        const std::size_t depth = b.shadow_depth(p, t);
        if (depth >= 2 && depth % 2 == 0) ++even_depth;
      }
    }
    EXPECT_EQ(disagreements, 0u);
    // Both classes are well represented, so the agreement means something.
    const std::size_t total = checked * scene.targets.size();
    EXPECT_GT(occluded, total / 100);
    EXPECT_LT(occluded, total - total / 100);
    RecordProperty(scene.name + "_even_depth_points", static_cast<int>(even_depth));
  }
}

TEST(OcclusionBoundary, SelfCoveringShadowDefeatsParityButNotTheCount) {
  // In the U scene one front-face component (top, right outer wall and left inner wall, joined
  // along the top edges) is entered twice by rays from the target: the thesis's parity test
  // would call those points visible.
  const auto scene = test::u_shape_scene();
  const auto b = build(scene);
  ASSERT_EQ(b.stats().components, 1u);
  const LineOfSightOracle oracle(scene.occluders);
  // Behind both arms, on a ray from the target through the right arm and the left arm.
  const Vector3d t = scene.targets[0];
  const Vector3d through_right_arm(0.3, 0.1, 0.15);
  const Vector3d p = t + (1.5 / 0.7) * (through_right_arm - t);  // at x = -0.5
  EXPECT_EQ(b.shadow_depth(p, 0), 2u);
  EXPECT_FALSE(b.visible(p, 0));
  EXPECT_TRUE(oracle.occluded(p, t));
  // Overlapping shadows of separate panels do the same.
  const auto panels = test::three_panels_scene();
  const auto pb = build(panels);
  const Vector3d q(0.3, -0.5, 0.4);  // behind panels b and c
  EXPECT_GE(pb.shadow_depth(q, 0), 2u);
  EXPECT_FALSE(pb.visible(q, 0));
}

TEST(OcclusionBoundary, CrossingsOfTheTargetSegmentAreItsFrontFaces) {
  const auto scene = test::car_body_scene();
  const auto b = build(scene);
  PointSampler sampler(scene, b.options().radius, 5);
  for (int i = 0; i < 500; ++i) {
    const Vector3d p = sampler.next();
    if (b.distance(p) < kEpsilon) continue;
    const auto crossings = b.crossings(p, scene.targets[0]);
    std::size_t front = 0;
    for (const auto& c : crossings) {
      front += c.kind == OcclusionBoundary::FaceKind::front ? 1 : 0;
      EXPECT_LT(b.distance(c.point_W), 1e-9);
    }
    EXPECT_EQ(front, b.shadow_depth(p, 0));
    EXPECT_TRUE(std::is_sorted(crossings.begin(), crossings.end(),
                               [](const auto& l, const auto& r) { return l.s < r.s; }));
  }
  // A segment across the boundary in free space crosses separating faces.
  const auto box = build(test::box_scene());
  const auto across = box.crossings({-2.0, -0.75, -0.5}, {1.0, -0.75, -0.5});
  ASSERT_EQ(across.size(), 2u);
  EXPECT_EQ(across[0].kind, OcclusionBoundary::FaceKind::separating);
  EXPECT_LT(across[0].s, across[1].s);
}

TEST(OcclusionBoundary, RebuildingOneOccluderEqualsAFreshBuild) {
  auto scene = test::three_panels_scene();
  auto b = build(scene);
  const std::size_t before = b.stats().components;
  // Move panel_b by 10 cm in x, rebuild only it.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Vector3d(0.1, 0.0, 0.05);
  scene.occluders[1].mesh = transformed(scene.occluders[1].mesh, X);
  const std::size_t rebuilt = b.set_occluder(scene.occluders[1]);
  EXPECT_EQ(rebuilt, 1u);
  EXPECT_EQ(b.stats().components, before);
  const auto fresh = build(scene);
  EXPECT_EQ(b.stats().triangles, fresh.stats().triangles);
  PointSampler sampler(scene, b.options().radius, 3);
  for (int i = 0; i < 3000; ++i) {
    const Vector3d p = sampler.next();
    EXPECT_EQ(b.distance(p), fresh.distance(p));
    EXPECT_EQ(b.visible(p, 0), fresh.visible(p, 0));
  }
  // Removing and adding.
  EXPECT_TRUE(b.remove_occluder("panel_a"));
  EXPECT_FALSE(b.remove_occluder("panel_a"));
  EXPECT_EQ(b.stats().occluders, 2u);
  EXPECT_EQ(b.set_occluder(scene.occluders[0]), 1u);
  EXPECT_EQ(b.stats().triangles, fresh.stats().triangles);
}

TEST(OcclusionBoundary, OneComponentPerOccluderComponentAndTarget) {
  const auto scene = test::two_targets_scene();
  const auto b = build(scene);
  std::size_t per_target[2] = {0, 0};
  for (const auto& c : b.components()) ++per_target[c.target];
  EXPECT_GT(per_target[0], 0u);
  EXPECT_GT(per_target[1], 0u);
  EXPECT_EQ(per_target[0] + per_target[1], b.stats().components);
  // Distance to one target's boundary is at least the distance to the union.
  const Vector3d p(0.3, -0.2, 0.5);
  EXPECT_LE(b.distance(p), b.distance(p, 0));
  EXPECT_LE(b.distance(p), b.distance(p, 1));
  EXPECT_EQ(b.distance(p), std::min(b.distance(p, 0), b.distance(p, 1)));
}

TEST(OcclusionBoundary, OpenMeshBackFacesDoNotOcclude) {
  // A single square sheet facing +z: seen from above it occludes, from below it does not.
  TriangleMesh sheet;
  sheet.vertices = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  sheet.triangles = {{0, 1, 2}, {0, 2, 3}};
  const std::vector<Occluder> occluders{{"sheet", sheet}};
  const LineOfSightOracle oracle(occluders);
  const OcclusionBoundary above(occluders, {Vector3d(0, 0, 1)}, {});
  EXPECT_FALSE(above.visible({0, 0, -1}, 0));
  EXPECT_TRUE(oracle.occluded({0, 0, -1}, {0, 0, 1}));
  const OcclusionBoundary below(occluders, {Vector3d(0, 0, -1)}, {});
  EXPECT_EQ(below.stats().front_faces, 0u);
  EXPECT_TRUE(below.visible({0, 0, 1}, 0));
  EXPECT_FALSE(oracle.occluded({0, 0, 1}, {0, 0, -1}));
}

TEST(OcclusionBoundary, ConcurrentQueriesMatchSerialOnes) {
  // Const queries from several threads on a fresh boundary (no query has warmed any lazy
  // structure) give the serial answers; run under TSan to see races.
  const auto scene = test::car_body_scene();
  const auto b = build(scene);
  PointSampler sampler(scene, b.options().radius, 17);
  std::vector<Vector3d> points(4000);
  for (auto& p : points) p = sampler.next();
  std::vector<double> distances[2];
  std::vector<char> visible[2];
  auto work = [&](int k) {
    for (const auto& p : points) {
      distances[k].push_back(b.distance(p));
      visible[k].push_back(b.visible(p, 0) ? 1 : 0);
    }
  };
  std::thread other(work, 1);
  work(0);
  other.join();
  EXPECT_EQ(distances[0], distances[1]);
  EXPECT_EQ(visible[0], visible[1]);
}

TEST(OcclusionBoundary, RefusesBadTargetsAndOptions) {
  const std::vector<Occluder> cube{{"cube", make_box({0, 0, 0}, {1, 1, 1})}};
  EXPECT_THROWS_MESSAGE(OcclusionBoundary(cube, {Vector3d(0.5, 0.5, 0.5)}, {}), InputError,
                        "target 0 (0.5, 0.5, 0.5) lies inside occluder 'cube'");
  EXPECT_THROWS_MESSAGE(OcclusionBoundary(cube, {Vector3d(0.5, 0.5, 1.0)}, {}), InputError,
                        "lies on occluder 'cube'");
  EXPECT_THROWS_MESSAGE(OcclusionBoundary(cube, {Vector3d(NAN, 0, 0)}, {}), InputError,
                        "not finite");
  EXPECT_THROWS_MESSAGE(OcclusionBoundary(cube, {Vector3d(3, 3, 3)}, {.radius = 0.0}), InputError,
                        "radius");
  EXPECT_THROWS_MESSAGE(OcclusionBoundary({cube[0], cube[0]}, {Vector3d(3, 3, 3)}, {}), InputError,
                        "duplicate occluder id 'cube'");
  OcclusionBoundary b(cube, {Vector3d(3, 3, 3)}, {});
  EXPECT_THROWS_MESSAGE(b.visible({0, 0, 0}, 1), InputError, "target 1 of 1");
  // A failed set_occluder leaves the boundary as it was.
  EXPECT_THROW(b.set_occluder({"big", make_box({2, 2, 2}, {4, 4, 4})}), InputError);
  EXPECT_EQ(b.stats().occluders, 1u);
}

}  // namespace
}  // namespace sightline::geometry
