// Scene change: a panel moved by 20 cm is "moved" (keeps its id); nothing else changes.
#include "sightline/perception/scene_change.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "perception_test_support.hpp"
#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::perception {
namespace {

using Eigen::Vector3d;

const std::vector<Vector3d> kEyes{
    {0.0, -0.7, 0.7}, {-0.7, -0.5, 0.3}, {0.7, -0.5, 0.5}, {0.1, 1.8, 0.6}, {-0.5, 1.6, 0.2}};

BuiltScene build(const test::TestScene& scene) {
  return build_scene(
      test::simulate_views(test::meshes_of(scene.occluders), kEyes, {0.0, 0.65, 0.4}), {});
}

TEST(SceneChange, AMovedPanelIsMovedAndNothingElseChanges) {
  const auto before_truth = test::three_panels_scene();
  auto after_truth = before_truth;
  // panel_c slides 20 cm along +x.
  after_truth.occluders[2].mesh = geometry::transformed(
      after_truth.occluders[2].mesh, Eigen::Isometry3d(Eigen::Translation3d(0.2, 0.0, 0.0)));
  const BuiltScene before = build(before_truth);
  const BuiltScene after = build(after_truth);
  const auto old_occluders = test::occluders_of(before);
  ASSERT_GE(old_occluders.size(), 3u);  // the three panels (the build may split one in two)
  SceneChange change = compare_objects(old_occluders, test::occluders_of(after));
  EXPECT_TRUE(change.added.empty());
  EXPECT_TRUE(change.removed.empty());
  ASSERT_EQ(change.moved.size(), 1u);
  EXPECT_EQ(change.unchanged.size(), old_occluders.size() - 1);
  // The moved one is the old object nearest to panel_c.
  const BuiltObject* moved = nullptr;
  for (const auto& o : before.objects) {
    if (o.occluder.id == change.moved[0].id) moved = &o;
  }
  ASSERT_NE(moved, nullptr);
  EXPECT_LT((moved->centroid_W - Vector3d(0.3, 0.56, 0.5)).norm(), 0.1);
  EXPECT_NEAR(change.moved[0].displacement_W.x(), 0.2, 0.03);
  EXPECT_NEAR(change.moved[0].displacement_W.y(), 0.0, 0.03);
  EXPECT_NEAR(change.moved[0].displacement_W.z(), 0.0, 0.03);

  compare_octrees(*before.octree, *after.octree, {}, change);
  ASSERT_FALSE(change.changed_regions_W.empty());
  // Every changed region is near panel_c's old or new place.
  const Eigen::AlignedBox3d near_c(Vector3d(0.0, 0.4, 0.1), Vector3d(0.85, 0.9, 0.9));
  for (const auto& r : change.changed_regions_W) {
    EXPECT_TRUE(near_c.contains(r)) << r.min().transpose() << " / " << r.max().transpose();
  }
}

TEST(SceneChange, SameScansChangeNothing) {
  const auto truth = test::three_panels_scene();
  const BuiltScene a = build(truth);
  SceneChange change = compare_objects(test::occluders_of(a), test::occluders_of(a));
  compare_octrees(*a.octree, *a.octree, {}, change);
  EXPECT_TRUE(change.empty());
  EXPECT_EQ(change.unchanged.size(), test::occluders_of(a).size());
}

TEST(SceneChange, AddedAndRemoved) {
  const std::vector<geometry::Occluder> before{
      {"a", geometry::make_box({0, 0, 0}, {0.2, 0.2, 0.2})},
      {"b", geometry::make_box({1, 0, 0}, {1.4, 0.02, 0.4})}};
  const std::vector<geometry::Occluder> after{
      {"x", geometry::make_box({0, 0, 0}, {0.2, 0.2, 0.2})},
      {"y", geometry::make_box({0, 3, 0}, {0.5, 3.5, 0.5})}};
  const auto change = compare_objects(before, after);
  EXPECT_EQ(change.unchanged, std::vector<std::string>{"a"});
  EXPECT_EQ(change.removed, std::vector<std::string>{"b"});
  EXPECT_EQ(change.added, std::vector<std::size_t>{1});
  EXPECT_TRUE(change.moved.empty());
  EXPECT_NEAR(chamfer_distance(before[0].mesh, after[0].mesh, 0.02), 0.0, 1e-12);
}

}  // namespace
}  // namespace sightline::perception
