// Input sanity before any work (units, octree keys, voxel cells, memory), the point accounting of
// a build, and the target warnings, each against a simple exact oracle where there is one.
#include "sightline/perception/scan_checks.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <random>

#include "../support/expect_throws.hpp"
#include "perception_test_support.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/geometry/ray_caster.hpp"
#include "sightline/perception/scene_build.hpp"

namespace sightline::perception {
namespace {

// A simulated Kinect-like scan of the S panel, 640 x 480, organized.
Scan panel_scan() {
  const auto truth = test::s_panel_scene();
  return test::simulate_views(test::meshes_of(truth.occluders), {{0.9, 0.1, 0.3}}, {0.0, 0.0, 1.2})
      .at(0);
}

// The scan as a file in millimetres would read as metres: points and sensor origin x 1000.
Scan times_1000(const Scan& scan) {
  Scan mm = scan;
  for (auto& p : mm.points_W) p *= 1000.0f;
  mm.X_WS.translation() *= 1000.0;
  mm.source = "tabletop_mm.pcd";
  return mm;
}

// The scan seen from a sensor `offset` away: points and origin moved.
Scan moved(const Scan& scan, const Eigen::Vector3d& offset) {
  Scan far = scan;
  for (auto& p : far.points_W) p += offset.cast<float>();
  far.X_WS.pretranslate(offset);
  far.source = "far.pcd";
  return far;
}

std::vector<Eigen::Vector3f> finite_points(const Scan& scan) {
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : scan.points_W) {
    if (p.allFinite()) out.push_back(p);
  }
  return out;
}

std::optional<Scan> shared_tabletop() {
  const auto dir = test::shared_scans_dir();
  if (!dir || !std::filesystem::exists(*dir / "mosd_learn" / "learn0.pcd")) return std::nullopt;
  return load_pcd(*dir / "mosd_learn" / "learn0.pcd");
}

TEST(ScanChecks, ScaleToMetresKeepsTheSensorFrameShape) {
  Scan scan = panel_scan();
  const Scan mm = times_1000(scan);
  Scan back = mm;
  scale_to_metres(back, Units::mm, /*pose_from_file=*/true);
  EXPECT_TRUE(back.X_WS.isApprox(scan.X_WS, 1e-9));
  for (std::size_t i = 0; i < scan.points_W.size(); i += 97) {
    if (!scan.points_W[i].allFinite()) {
      EXPECT_FALSE(back.points_W[i].allFinite());
      continue;
    }
    EXPECT_LT((back.points_W[i] - scan.points_W[i]).norm(), 1e-5f) << i;
  }
  // A pose given in metres stays; the points shrink about the sensor.
  Scan given = scan;
  const Eigen::Isometry3d X_SW = scan.X_WS.inverse();
  for (auto& p : given.points_W)
    p = (scan.X_WS * (1000.0 * (X_SW * p.cast<double>()))).cast<float>();
  scale_to_metres(given, Units::mm, /*pose_from_file=*/false);
  EXPECT_TRUE(given.X_WS.isApprox(scan.X_WS, 1e-12));
  for (std::size_t i = 0; i < scan.points_W.size(); i += 97) {
    if (scan.points_W[i].allFinite()) {
      EXPECT_LT((given.points_W[i] - scan.points_W[i]).norm(), 1e-4f) << i;
    }
  }
  Scan same = scan;
  scale_to_metres(same, Units::m, true);
  EXPECT_EQ(finite_points(same), finite_points(scan));
}

TEST(ScanChecks, MillimetresAreDetectedAndMetresAreNot) {
  const Scan scan = panel_scan();
  const ScanFacts metres = scan_facts(finite_points(scan));
  EXPECT_FALSE(looks_like_millimetres(metres));
  EXPECT_LT(metres.span.maxCoeff(), 5.0);
  EXPECT_GT(metres.median_spacing, 0.0);
  const ScanFacts mm = scan_facts(finite_points(times_1000(scan)));
  EXPECT_NEAR(mm.span.maxCoeff(), 1000.0 * metres.span.maxCoeff(), 1.0);
  EXPECT_NEAR(mm.median_spacing, 1000.0 * metres.median_spacing, 1e-3 * mm.median_spacing);
  EXPECT_TRUE(looks_like_millimetres(mm));
}

TEST(ScanChecks, AMillimetreScanIsRefusedBeforeAnyWork) {
  const Scan mm = times_1000(panel_scan());
  EXPECT_THROWS_MESSAGE((void)build_scene({mm}, {}), InputError,
                        "scan tabletop_mm.pcd: the points span");
  EXPECT_THROWS_MESSAGE((void)build_scene({mm}, {}), InputError, "pass --units mm");
  // Told the units are metres, the build still refuses it before allocating (a kilometre across
  // at a 1 cm voxel), and still suggests the units.
  SceneBuildOptions told;
  told.detect_millimetres = false;
  EXPECT_THROWS_MESSAGE((void)build_scene({mm}, told), InputError, "pass --units mm");
  Scan metres = mm;
  scale_to_metres(metres, Units::mm, true);
  EXPECT_NO_THROW(check_scans({metres}, {finite_points(metres)}, {}));
}

TEST(ScanChecks, TheSharedTabletopInMillimetresIsRefused) {
  const auto tabletop = shared_tabletop();
  if (!tabletop) GTEST_SKIP() << "../shared/data/scans/mosd_learn/learn0.pcd is absent";
  EXPECT_NO_THROW(check_scans({*tabletop}, {finite_points(*tabletop)}, {}));
  const Scan mm = times_1000(*tabletop);
  EXPECT_THROWS_MESSAGE((void)build_scene({mm}, {}), InputError, "pass --units mm");
  const Scan far = moved(*tabletop, {5000.0, 0.0, 0.0});
  EXPECT_THROWS_MESSAGE((void)build_scene({far}, {}), InputError,
                        "scan far.pcd: the sensor origin (VIEWPOINT) (5000, 0, 0)");
}

TEST(ScanChecks, OctreeReachMatchesOctoMapsKeys) {
  // Oracle: OctoMap's coordToKeyChecked itself, on points around the reach.
  std::mt19937 rng(7);
  for (const double res : {0.01, 0.05, 0.2}) {
    const octomap::OcTree tree(res);
    const double reach = 32768.0 * res;
    std::uniform_real_distribution<double> along(-1.05 * reach, 1.05 * reach);
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d origin(along(rng), 0.0, 0.0);
      Scan scan;
      scan.X_WS = Eigen::Translation3d(origin) * Eigen::Isometry3d::Identity();
      scan.points_W = {origin.cast<float>()};
      SceneBuildOptions o;
      o.octree_resolution = res;
      o.detect_millimetres = false;
      octomap::OcTreeKey key;
      const bool placeable =
          tree.coordToKeyChecked(octomap::point3d(static_cast<float>(origin.x()), 0.0f, 0.0f), key);
      bool accepted = true;
      try {
        check_scans({scan}, {scan.points_W}, o);
      } catch (const InputError& e) {
        accepted = false;
        EXPECT_NE(std::string(e.what()).find("VIEWPOINT"), std::string::npos) << e.what();
      }
      EXPECT_EQ(accepted, placeable) << origin.x() << " at " << res;
    }
  }
}

TEST(ScanChecks, AFarViewpointIsRefusedAndACoarserOctreeTakesIt) {
  const Scan far = moved(panel_scan(), {5000.0, 0.0, 0.0});
  EXPECT_THROWS_MESSAGE(check_scans({far}, {finite_points(far)}, {}), InputError,
                        "keys at resolution 0.05 m reach +-1638.4 m");
  SceneBuildOptions coarse;
  coarse.octree_resolution = 0.2;  // +-6553.6 m
  EXPECT_NO_THROW(check_scans({far}, {finite_points(far)}, coarse));
  // A far point of a near sensor: named by its index.
  Scan stray = panel_scan();
  stray.source = "stray.pcd";
  std::size_t index = 0;
  while (!stray.points_W[index].allFinite()) ++index;
  stray.points_W[index] = Eigen::Vector3f(0.0f, 2000.0f, 0.0f);
  EXPECT_THROWS_MESSAGE(check_scans({stray}, {finite_points(stray)}, {}), InputError,
                        "scan stray.pcd: a point at (0, 2000, 0) m is beyond");
  // Rays truncated at the octree's max range stay inside.
  SceneBuildOptions truncated;
  truncated.octree_max_range = 10.0;
  EXPECT_NO_THROW(check_scans({stray}, {finite_points(stray)}, truncated));
}

TEST(ScanChecks, TooManyVoxelCellsAreRefused) {
  Scan wide;
  wide.source = "wide.pcd";
  wide.points_W = {{-900, -900, -900}, {900, 900, 900}, {0, 0, 0}};
  SceneBuildOptions o;
  o.octree_resolution = 1.0;
  o.octree_max_range = 1.0;
  o.voxel = 0.01;
  o.detect_millimetres = false;
  EXPECT_THROWS_MESSAGE(check_scans({wide}, {wide.points_W}, o), InputError,
                        "cells of the voxel grid at 0.01 m (PCL's limit is 2e9)");
  o.voxel = 2.0;
  EXPECT_NO_THROW(check_scans({wide}, {wide.points_W}, o));
}

// The distinct cells OctoMap's ray casting touches, as insert_scan updates them.
std::size_t touched_cells(const Scan& scan, double res) {
  octomap::OcTree tree(res);
  octomap::Pointcloud cloud;
  for (const auto& p : scan.points_W) {
    if (p.allFinite()) cloud.push_back(p.x(), p.y(), p.z());
  }
  const auto o = scan.X_WS.translation().cast<float>();
  octomap::KeySet free_cells, occupied;
  tree.computeUpdate(cloud, octomap::point3d(o.x(), o.y(), o.z()), free_cells, occupied, -1.0);
  for (const auto& k : occupied) free_cells.insert(k);
  return free_cells.size();
}

TEST(ScanChecks, TheMemoryEstimateFollowsTheCellsTheRaysTouch) {
  // Oracle: OctoMap's own computeUpdate over the scan. The estimate is a cone's volume; within a
  // factor of three of the true count on scans at several resolutions.
  const auto truth = test::s_panel_scene();
  const auto scans = test::simulate_views(test::meshes_of(truth.occluders),
                                          {{0.9, 0.1, 0.3}, {-0.7, 0.6, 0.4}}, {0.0, 0.0, 1.2});
  for (const auto& scan : scans) {
    for (const double res : {0.02, 0.05, 0.1}) {
      SceneBuildOptions o;
      o.octree_resolution = res;
      const auto m = estimate_memory({scan}, {finite_points(scan)}, o);
      const auto cells = static_cast<double>(touched_cells(scan, res));
      EXPECT_GT(static_cast<double>(m.octree_cells), cells / 3.0) << res;
      EXPECT_LT(static_cast<double>(m.octree_cells), cells * 3.0) << res;
    }
  }
  SceneBuildOptions tight;
  tight.max_memory_gb = 1e-4;  // 100 kB
  EXPECT_THROWS_MESSAGE(check_scans({scans[0]}, {finite_points(scans[0])}, tight), InputError,
                        "more than the limit of 0.1 MB");
}

TEST(ScanChecks, PointsAddUpToTheInput) {
  const auto truth = test::s_panel_scene();
  auto scans = test::simulate_views(test::meshes_of(truth.occluders),
                                    {{0.9, 0.1, 0.3}, {-0.7, 0.6, 0.4}}, {0.0, 0.0, 1.2});
  // The crop cuts the top fifth of the points' box, the self-filter a slab below it.
  Eigen::AlignedBox3d box;
  for (const auto& s : scans) {
    for (const auto& p : finite_points(s)) box.extend(p.cast<double>());
  }
  const double z0 = box.min().z(), h = box.sizes().z();
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(0.1);
  SceneBuildOptions o;
  o.crop = Box{box.min() - margin, {box.max().x() + 0.1, box.max().y() + 0.1, z0 + 0.8 * h}};
  o.drop_boxes.push_back({{box.min().x() - 0.1, box.min().y() - 0.1, z0 + 0.5 * h},
                          {box.max().x() + 0.1, box.max().y() + 0.1, z0 + 0.6 * h}});
  // Oracle: the counts the filters must give, by brute force over the points.
  std::size_t nan = 0, self = 0, cropped = 0, total = 0;
  for (const auto& s : scans) {
    for (const auto& p : s.points_W) {
      ++total;
      if (!p.allFinite()) {
        ++nan;
      } else if (o.drop_boxes[0].contains(p.cast<double>())) {
        ++self;
      } else if (!o.crop->contains(p.cast<double>())) {
        ++cropped;
      }
    }
  }
  for (const auto segmentation : {Segmentation::thesis, Segmentation::automatic}) {
    o.segmentation = segmentation;
    const auto built = build_scene(scans, o);
    const auto& f = built.report.fates;
    EXPECT_EQ(f.total(), total);
    EXPECT_EQ(built.report.points_in, total);
    EXPECT_EQ(f[PointFate::non_finite], nan);
    EXPECT_EQ(f[PointFate::self_filtered], self);
    EXPECT_EQ(f[PointFate::cropped], cropped);
    EXPECT_GT(self, 0u);
    EXPECT_GT(cropped, 0u);
    std::size_t in_objects = 0;
    for (const auto& obj : built.objects) in_objects += obj.occludes ? obj.points : 0;
    EXPECT_EQ(f[PointFate::object], in_objects);
  }
}

TEST(ScanChecks, InsideMeshAgreesWithRayParity) {
  // Oracle: the parity of a ray's crossings (geometry's ray caster), on the S panel and a box.
  const auto truth = test::s_panel_scene();
  std::vector<geometry::TriangleMesh> meshes{truth.occluders[0].mesh,
                                             geometry::make_box({0, 0, 0}, {1, 2, 0.5})};
  std::mt19937 rng(11);
  for (const auto& mesh : meshes) {
    const geometry::RayCaster caster(std::span<const geometry::TriangleMesh>(&mesh, 1));
    const auto box = geometry::bounding_box(mesh);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::size_t inside = 0;
    for (int k = 0; k < 400; ++k) {
      const Eigen::Vector3d p =
          box.min() + (box.sizes() * 1.2).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng))) -
          box.sizes() * 0.1;
      // Count crossings along an irrational direction (no edge hits), one face at a time.
      geometry::Ray ray{p, Eigen::Vector3d(0.5773, 0.6123, 0.5403), 1e-9, 1e9};
      int crossings = 0;
      while (const auto hit = caster.first_hit(ray)) {
        ++crossings;
        ray.t_min = hit->distance + 1e-9;
      }
      const bool expected = crossings % 2 == 1;
      EXPECT_EQ(inside_mesh(mesh, p), expected) << p.transpose();
      inside += expected ? 1 : 0;
    }
    EXPECT_GT(inside, 0u);
  }
}

TEST(ScanChecks, AnOrganizedScanGetsItsCamerasFrustum) {
  // Oracle: the simulator's camera (fx = fy = 525, 640 x 480), projected by hand.
  const Scan scan = panel_scan();
  const ScanView view(scan);
  ASSERT_TRUE(view.pinhole());
  const Eigen::Isometry3d X_CW = scan.X_WS.inverse();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  int seen = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const Eigen::Vector3d c = X_CW * p;
    EXPECT_EQ(view.in_front(p), c.z() > 0.0);
    if (c.z() <= 0.0) {
      EXPECT_FALSE(view.sees(p));
      continue;
    }
    const double px = 525.0 * c.x() / c.z() + 319.5, py = 525.0 * c.y() / c.z() + 239.5;
    const bool inside = px >= -0.5 && px <= 639.5 && py >= -0.5 && py <= 479.5;
    const bool near_edge = std::abs(px + 0.5) < 3 || std::abs(px - 639.5) < 3 ||
                           std::abs(py + 0.5) < 3 || std::abs(py - 479.5) < 3;
    if (!near_edge) {
      EXPECT_EQ(view.sees(p), inside) << px << ' ' << py;
    }
    seen += inside ? 1 : 0;
  }
  EXPECT_GT(seen, 50);
}

TEST(ScanChecks, AnUnorganizedScanSeesTheDirectionsItsPointsCover) {
  // A half sphere of points around the sensor (x > 0): directions with x > 0 are seen.
  Scan scan;
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 100000; ++k) {
    Eigen::Vector3d d(std::abs(n(rng)), n(rng), n(rng));
    scan.points_W.push_back((3.0 * d.normalized()).cast<float>());
  }
  scan.width = scan.points_W.size();
  scan.height = 1;
  const ScanView view(scan);
  EXPECT_FALSE(view.pinhole());
  EXPECT_TRUE(view.sees({1.0, 0.2, -0.3}));
  EXPECT_TRUE(view.sees({10.0, 0.0, 0.0}));
  EXPECT_FALSE(view.sees({-1.0, 0.2, -0.3}));
  EXPECT_TRUE(view.in_front({-1.0, 0.0, 0.0}));  // no camera: nothing is "behind"
}

TEST(ScanChecks, TargetWarnings) {
  const Scan scan = panel_scan();
  const Eigen::Isometry3d& X = scan.X_WS;
  const Eigen::Vector3d ahead = X * Eigen::Vector3d(0.0, 0.0, 1.0);
  const Eigen::Vector3d behind = X * Eigen::Vector3d(0.0, 0.0, -1.0);
  const Eigen::Vector3d aside = X * Eigen::Vector3d(3.0, 0.0, 1.0);  // 72 degrees off axis
  const std::vector<geometry::Occluder> objects{
      {"block", geometry::make_box(ahead - Eigen::Vector3d::Constant(0.1),
                                   ahead + Eigen::Vector3d::Constant(0.1))}};
  const auto w = target_warnings({scan}, objects, {ahead, behind, aside});
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[0].target, 0u);
  EXPECT_EQ(w[0].problem, TargetProblem::inside_object);
  EXPECT_EQ(w[0].object, "block");
  EXPECT_NE(w[0].message.find("target 0"), std::string::npos) << w[0].message;
  EXPECT_EQ(w[1].target, 1u);
  EXPECT_EQ(w[1].problem, TargetProblem::behind_every_camera);
  EXPECT_NE(w[1].message.find("behind every camera"), std::string::npos) << w[1].message;
  EXPECT_EQ(w[2].target, 2u);
  EXPECT_EQ(w[2].problem, TargetProblem::outside_every_view);
  // A second camera looking the other way sees the first one's back.
  Scan turned = scan;
  turned.X_WS = X * Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitY());
  for (auto& p : turned.points_W) {
    if (p.allFinite()) p = (turned.X_WS * (X.inverse() * p.cast<double>())).cast<float>();
  }
  const auto both = target_warnings({scan, turned}, {}, {behind});
  EXPECT_TRUE(both.empty()) << both.front().message;
}

}  // namespace
}  // namespace sightline::perception
