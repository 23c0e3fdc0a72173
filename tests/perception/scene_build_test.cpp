// Scans of the experiments' workcells -> build_scene -> the reconstructed occluders see the
// target like the ground truth does; object counts; the S cut-out stays open; real scans.
#include "sightline/perception/scene_build.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "expect_throws.hpp"
#include "perception_test_support.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline::perception {
namespace {

using Eigen::Vector3d;

void expect_closed_outward(const BuiltScene& built) {
  for (const auto& o : built.objects) {
    EXPECT_TRUE(geometry::is_closed(o.occluder.mesh)) << o.occluder.id;
    EXPECT_GT(geometry::signed_volume(o.occluder.mesh), 0.0) << o.occluder.id;
    // Validation leaves it as it is: nothing to repair.
    const auto v = geometry::validate_mesh(o.occluder.mesh, o.occluder.id);
    EXPECT_TRUE(v.closed) << o.occluder.id;
  }
}

// Experiment 3: the S panel seen from below (the robot's side) and from above.
std::vector<Scan> s_panel_scans(const test::TestScene& scene) {
  return test::simulate_views(
      test::meshes_of(scene.occluders),
      {{0.9, 0.1, 0.3}, {-0.7, 0.6, 0.4}, {0.1, -0.9, 0.5}, {0.5, 0.5, 2.3}}, {0.0, 0.0, 1.2});
}

TEST(SceneBuild, SPanelKeepsItsCutOutAndSeesLikeTheTruth) {
  const auto truth = test::s_panel_scene();
  const auto scans = s_panel_scans(truth);
  SceneBuildOptions options;
  const BuiltScene built = build_scene(scans, options);
  ASSERT_EQ(built.objects.size(), 1u);
  EXPECT_EQ(built.objects[0].method, "slab");
  EXPECT_TRUE(built.objects[0].occludes);
  expect_closed_outward(built);
  const auto rebuilt = test::occluders_of(built);

  // Rays from below through the centre of each channel of the S reach the target.
  const geometry::LineOfSightOracle truth_oracle(truth.occluders), rebuilt_oracle(rebuilt);
  const Vector3d t = truth.targets[0];
  for (const Vector3d& centre :
       {Vector3d(0.0, 0.175, 1.205), Vector3d(0.0, 0.0, 1.205), Vector3d(0.0, -0.175, 1.205),
        Vector3d(-0.2, 0.075, 1.205), Vector3d(0.2, -0.075, 1.205)}) {
    const Vector3d p = centre + 1.5 * (centre - t);
    ASSERT_FALSE(truth_oracle.occluded(p, t)) << centre.transpose();
    EXPECT_FALSE(rebuilt_oracle.occluded(p, t)) << "channel at " << centre.transpose() << " closed";
  }
  // And the panel itself still blocks, beside the cut-out.
  const Vector3d solid(0.3, 0.3, 1.205);
  ASSERT_TRUE(truth_oracle.occluded(solid + 1.5 * (solid - t), t));
  EXPECT_TRUE(rebuilt_oracle.occluded(solid + 1.5 * (solid - t), t));

  const auto agreement = test::visibility_agreement(truth, rebuilt, 3000);
  EXPECT_GE(agreement.fraction(), 0.99) << agreement.agreed << " of " << agreement.compared;

  EXPECT_GT(built.report.octree_occupied_leafs, 0u);
  EXPECT_GT(built.report.octree_leafs, built.report.octree_occupied_leafs);  // free space too
  ASSERT_TRUE(built.octree);
  const auto* hit = built.octree->search(0.3, -0.3, 1.2);
  ASSERT_NE(hit, nullptr);
  EXPECT_TRUE(built.octree->isNodeOccupied(hit));
  const auto* free =
      built.octree->search(0.45, 0.05, 0.75);  // between the first camera and the panel
  ASSERT_NE(free, nullptr);
  EXPECT_FALSE(built.octree->isNodeOccupied(free));
  ASSERT_FALSE(built.report.stages.empty());
}

TEST(SceneBuild, IsDeterministic) {
  const auto truth = test::s_panel_scene();
  const auto scans = s_panel_scans(truth);
  const BuiltScene a = build_scene(scans, {});
  const BuiltScene b = build_scene(scans, {});
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t k = 0; k < a.objects.size(); ++k) {
    EXPECT_EQ(a.objects[k].occluder.mesh.vertices, b.objects[k].occluder.mesh.vertices);
    EXPECT_EQ(a.objects[k].occluder.mesh.triangles, b.objects[k].occluder.mesh.triangles);
  }
  EXPECT_EQ(a.report.octree_nodes, b.report.octree_nodes);
}

// The S panel rebuilt by `method` alone is one closed object named `name`; the line of sight
// from beyond `centre` to the target through it is blocked (`occluded`) or not.
void expect_s_panel_by(ReconstructionMethod method, const std::string& name, const Vector3d& centre,
                       bool occluded) {
  const auto truth = test::s_panel_scene();
  SceneBuildOptions options;
  options.method = method;
  const BuiltScene built = build_scene(s_panel_scans(truth), options);
  ASSERT_EQ(built.objects.size(), 1u);
  EXPECT_EQ(built.objects[0].method, name);
  expect_closed_outward(built);
  const geometry::LineOfSightOracle oracle(test::occluders_of(built));
  const Vector3d t = truth.targets[0];
  EXPECT_EQ(oracle.occluded(centre + 1.5 * (centre - t), t), occluded);
}

TEST(SceneBuild, HullFillsTheCutOutSoTheSlabIsNeeded) {
  // The oracle is sharp enough to tell: the convex hull closes the S.
  expect_s_panel_by(ReconstructionMethod::hull, "hull", {0.0, 0.0, 1.205}, true);
}

TEST(SceneBuild, ThreePanelsOnAFloor) {
  auto truth = test::three_panels_scene();
  auto meshes = test::meshes_of(truth.occluders);
  meshes.push_back(
      geometry::make_box({-1.5, -1.0, -0.52}, {1.5, 2.0, -0.5}));  // the floor, not an occluder
  const std::vector<Vector3d> eyes{
      {0.0, -0.7, 0.7}, {-0.7, -0.5, 0.3}, {0.7, -0.5, 0.5}, {0.1, 1.8, 0.6}, {-0.5, 1.6, 0.2}};
  const auto scans = test::simulate_views(meshes, eyes, {0.0, 0.65, 0.2});
  SceneBuildOptions options;
  options.plane_min_area = 1.0;
  const BuiltScene built = build_scene(scans, options);
  expect_closed_outward(built);
  const auto rebuilt = test::occluders_of(built);
  EXPECT_EQ(rebuilt.size(), truth.occluders.size());
  EXPECT_EQ(built.report.planes, 1u);
  ASSERT_EQ(built.objects.size(), truth.occluders.size() + 1);
  EXPECT_FALSE(built.objects.back().occludes);  // the floor is an obstacle
  for (const auto& o : built.objects) EXPECT_EQ(o.method, "slab") << o.occluder.id;
  const auto agreement = test::visibility_agreement(truth, rebuilt, 3000);
  EXPECT_GE(agreement.fraction(), 0.99) << agreement.agreed << " of " << agreement.compared;
}

TEST(SceneBuild, CarBodyShellSplitIntoItsWalls) {
  // Experiment 1: six touching 4 cm walls with window and door openings, the target inside.
  const auto truth = test::car_body_scene();
  const std::vector<Vector3d> eyes{{0.0, -3.0, 2.2}, {0.0, 3.0, 2.2},  {3.2, -1.0, 1.8},
                                   {-3.2, 1.0, 1.8}, {2.0, -2.5, 0.9}, {-2.0, 2.5, 0.9},
                                   {0.3, 0.1, 0.8},  {-1.0, -0.2, 1.2}};
  const auto scans = test::simulate_views(test::meshes_of(truth.occluders), eyes, {0.0, 0.0, 1.0});
  SceneBuildOptions options;
  options.voxel = 0.02;
  options.remove_planes = false;
  options.split_planar_clusters = true;
  options.max_slab_thickness = 0.1;
  // The roof is seen at grazing angles: its far samples are sparse and break off in specks.
  options.min_cluster_size = 100;
  const BuiltScene built = build_scene(scans, options);
  expect_closed_outward(built);
  const auto rebuilt = test::occluders_of(built);
  EXPECT_EQ(rebuilt.size(), truth.occluders.size());
  for (const auto& o : built.objects) EXPECT_EQ(o.method, "slab") << o.occluder.id;
  const auto agreement = test::visibility_agreement(truth, rebuilt, 3000);
  EXPECT_GE(agreement.fraction(), 0.99) << agreement.agreed << " of " << agreement.compared;
}

TEST(SceneBuild, NonOccludingRegionsAndSelfFilter) {
  const auto truth = test::three_panels_scene();
  const auto scans = test::simulate_views(test::meshes_of(truth.occluders),
                                          {{0.0, -0.7, 0.7}, {0.1, 1.8, 0.6}}, {0.0, 0.65, 0.4});
  SceneBuildOptions options;
  options.non_occluding.push_back({{-0.5, 0.5, 0.1}, {0.0, 0.7, 0.7}});  // around panel_a
  options.drop_boxes.push_back({{0.05, 0.5, 0.25}, {0.55, 0.6, 0.75}});  // panel_c is "the robot"
  const BuiltScene built = build_scene(scans, options);
  ASSERT_EQ(built.objects.size(), 2u);
  std::size_t occluding = 0;
  for (const auto& o : built.objects) {
    occluding += o.occludes ? 1 : 0;
    EXPECT_FALSE(options.drop_boxes[0].contains(o.centroid_W));
  }
  EXPECT_EQ(occluding, 1u);
}

TEST(SceneBuild, VoxelMethodIsClosedAndKeepsOpenings) {
  expect_s_panel_by(ReconstructionMethod::voxels, "voxels", {0.0, -0.175, 1.205}, false);
}

TEST(SceneBuild, BadInput) {
  EXPECT_THROWS_MESSAGE(build_scene({}, {}), InputError, "no scan given");
  Scan empty;
  empty.points_W = {Eigen::Vector3f(1, 2, 3)};
  SceneBuildOptions options;
  options.crop = Box{{10, 10, 10}, {11, 11, 11}};
  EXPECT_THROWS_MESSAGE(build_scene({empty}, options), InputError, "no finite point left");
  options = {};
  options.voxel = 0.0;
  EXPECT_THROWS_MESSAGE(build_scene({empty}, options), InputError, "voxel must be positive");
  EXPECT_THROWS_MESSAGE(
      reconstruct_object({{0, 0, 0}, {1, 0, 0}}, ReconstructionMethod::hull, {}, {}), InputError,
      "fewer than 4 points");
}

TEST(SceneBuild, RealScansGiveClosedMeshesAndAnOctree) {
  const auto dir = test::shared_scans_dir();
  if (!dir) GTEST_SKIP() << "shared scans absent";
  {
    // The tabletop: a stereo cloud 0.7-2.6 m from the camera; its VIEWPOINT turns it upside down.
    const Scan scan = load_pcd(*dir / "table_scene_mug_stereo_textured.pcd");
    SceneBuildOptions options;
    options.voxel = 0.02;
    options.octree_resolution = 0.05;
    options.min_cluster_size = 50;
    options.plane_min_area = 0.5;
    const BuiltScene built = build_scene({scan}, options);
    EXPECT_GE(built.objects.size(), 1u);
    expect_closed_outward(built);
    EXPECT_GT(built.report.octree_occupied_leafs, 100u);
  }
  {
    // The room: 360 degree laser scan with self-returns within 0.3 m of the sensor (MANIFEST).
    const Scan scan = load_pcd(*dir / "room_scan1.pcd");
    SceneBuildOptions options;
    options.voxel = 0.03;
    options.octree_resolution = 0.1;
    options.drop_spheres.push_back({{0, 0, 0}, 0.3});
    options.min_cluster_size = 50;
    const BuiltScene built = build_scene({scan}, options);
    EXPECT_LT(built.report.points_finite, 112586u - 20000u);  // the self-returns are gone
    EXPECT_GE(built.objects.size(), 2u);
    expect_closed_outward(built);
    EXPECT_GT(built.report.octree_occupied_leafs, 1000u);
  }
}

}  // namespace
}  // namespace sightline::perception
