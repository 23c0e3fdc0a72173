#include "sightline/geometry/mesh_builders.hpp"

#include <gtest/gtest.h>

#include "../support/expect_throws.hpp"
#include "../support/scenes.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline::geometry {
namespace {

TEST(MeshBuilders, BoxIsClosedOutwardWithItsVolume) {
  const auto box = make_box({0, 0, 0}, {1, 2, 3});
  EXPECT_EQ(box.triangles.size(), 12u);
  EXPECT_TRUE(is_closed(box));
  EXPECT_NEAR(signed_volume(box), 6.0, 1e-12);
}

TEST(MeshBuilders, ExtrudedPolygonWithHoleKeepsTheHole) {
  // 1x1 square minus a 0.5x0.5 hole, either orientation of the rings.
  const Polygon2 outer{{0, 0}, {0, 1}, {1, 1}, {1, 0}};  // clockwise on purpose
  const Polygon2 hole{{0.25, 0.25}, {0.75, 0.25}, {0.75, 0.75}, {0.25, 0.75}};
  const auto slab = extrude_polygon(outer, {hole}, 0.0, 0.1);
  EXPECT_TRUE(is_closed(slab));
  EXPECT_NEAR(signed_volume(slab), 0.75 * 0.1, 1e-12);
  const auto validated = validate_mesh(slab, "slab");
  EXPECT_TRUE(validated.closed);
  EXPECT_TRUE(validated.diagnostics.empty());
}

TEST(MeshBuilders, SceneMeshesAreValidClosedSolids) {
  for (const auto& scene : test::all_scenes()) {
    for (const auto& occluder : scene.occluders) {
      SCOPED_TRACE(scene.name + "/" + occluder.id);
      EXPECT_TRUE(is_closed(occluder.mesh));
      EXPECT_GT(signed_volume(occluder.mesh), 0.0);
      EXPECT_TRUE(validate_mesh(occluder.mesh, occluder.id).diagnostics.empty());
    }
  }
}

TEST(MeshBuilders, RejectsBadPolygons) {
  EXPECT_THROWS_MESSAGE(extrude_polygon({{0, 0}, {1, 0}}, {}, 0, 1), InputError, "three");
  EXPECT_THROWS_MESSAGE(extrude_polygon({{0, 0}, {1, 0}, {0, 1}}, {}, 1, 0), InputError, "z_max");
  EXPECT_THROWS_MESSAGE(make_box({0, 0, 0}, {1, 0, 1}), InputError, "max");
}

}  // namespace
}  // namespace sightline::geometry

namespace sightline::geometry {
namespace {

TEST(ConnectedParts, SplitsAMeshIntoItsPieces) {
  TriangleMesh two = make_box({0, 0, 0}, {1, 1, 1});
  append(two, make_box({2, 0, 0}, {3, 1, 1}));
  append(two, make_box({0, 2, 0}, {0.5, 2.5, 0.5}));
  const auto parts = connected_parts(two);
  ASSERT_EQ(parts.size(), 3u);
  for (const auto& p : parts) {
    EXPECT_EQ(p.vertices.size(), 8u);
    EXPECT_EQ(p.triangles.size(), 12u);
    EXPECT_TRUE(is_closed(p));
  }
  EXPECT_NEAR(signed_volume(parts[1]), 1.0, 1e-12);
  EXPECT_NEAR(bounding_box(parts[2]).min().y(), 2.0, 1e-12);
  EXPECT_TRUE(connected_parts(TriangleMesh{}).empty());
}

}  // namespace
}  // namespace sightline::geometry
