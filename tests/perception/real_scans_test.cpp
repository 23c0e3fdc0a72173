// The issue-23 goals on the shared real scans, with default options: the mOSD tabletops scored
// against the labels in their files, the office room against the planes a room must have.
// Skips when ../shared/data is absent.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cstdint>
#include <iostream>
#include <map>
#include <random>
#include <vector>

#include "perception_test_support.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/perception/scene_build.hpp"

namespace sightline::perception {
namespace {

// The `label` field of every point, in file order (the order load_pcd keeps for an organized
// scan), read with PCL independently of the loader under test.
std::vector<std::uint32_t> labels_of(const std::filesystem::path& file) {
  pcl::PointCloud<pcl::PointXYZL> cloud;
  if (pcl::io::loadPCDFile(file.string(), cloud) != 0) return {};
  std::vector<std::uint32_t> labels;
  labels.reserve(cloud.size());
  for (const auto& p : cloud) labels.push_back(p.label);
  return labels;
}

Eigen::AlignedBox3d box_of(const geometry::TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v);
  return box;
}

struct TabletopScore {
  std::size_t objects = 0;  // labelled objects (label >= 20)
  std::size_t alone = 0;    // each alone in one occluder's box
  std::size_t empty = 0;    // occluders whose box holds no object's centroid
  bool table = false;       // a support plane whose points are mostly the table's
  std::size_t occluders = 0;
  // The labels' own segmentation scored the same way (each object's box = its labelled points'
  // box): what a perfect segmentation reaches with axis-aligned boxes in this frame.
  std::size_t alone_by_labels = 0;
};

// The world frame a robot would give the scan: z up along the table's normal (the labelled
// table points' least-spread axis, pointing to the camera), x along the camera's x projected
// onto the table, the camera at the origin. The files carry no pose (VIEWPOINT identity), so
// without it the world is the camera's optical frame, tilted some 45 degrees to the table,
// where the axis-aligned box of a box standing on the table takes in its neighbours' centroids.
Eigen::Isometry3d table_frame(const Scan& scan, const std::vector<std::uint32_t>& labels) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] != 1 || !scan.points_W[i].allFinite()) continue;
    mean += scan.points_W[i].cast<double>();
    ++n;
  }
  if (n < 3) return Eigen::Isometry3d::Identity();
  mean /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] != 1 || !scan.points_W[i].allFinite()) continue;
    const Eigen::Vector3d d = scan.points_W[i].cast<double>() - mean;
    cov += d * d.transpose();
  }
  Eigen::Vector3d up = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
  if (up.dot(scan.X_WS.translation() - mean) < 0.0) up = -up;
  const Eigen::Vector3d x = (Eigen::Vector3d::UnitX() - up.x() * up).normalized();
  Eigen::Matrix3d R;
  R.row(0) = x.transpose();
  R.row(1) = up.cross(x).transpose();
  R.row(2) = up.transpose();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  return X;
}

TabletopScore score_tabletop(const std::filesystem::path& file, bool in_table_frame) {
  Scan scan = load_pcd(file);
  const auto labels = labels_of(file);
  EXPECT_EQ(labels.size(), scan.points_W.size()) << file;
  if (labels.size() != scan.points_W.size()) return {};
  if (in_table_frame) {
    const Eigen::Isometry3d X = table_frame(scan, labels);
    const Eigen::Matrix3f R = X.linear().cast<float>();
    for (auto& p : scan.points_W) p = R * p;  // NaN stays NaN
    scan.X_WS = X * scan.X_WS;
  }
  std::map<std::uint32_t, std::pair<Eigen::Vector3d, std::size_t>> sums;
  std::map<std::uint32_t, Eigen::AlignedBox3d> label_boxes;
  std::size_t table_points = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (!scan.points_W[i].allFinite()) continue;
    if (labels[i] == 1) ++table_points;
    if (labels[i] < 20) continue;
    auto& [sum, n] = sums.try_emplace(labels[i], Eigen::Vector3d::Zero(), 0).first->second;
    sum += scan.points_W[i].cast<double>();
    ++n;
    label_boxes[labels[i]].extend(scan.points_W[i].cast<double>());
  }
  std::vector<Eigen::Vector3d> centroids;
  for (const auto& [label, s] : sums) centroids.push_back(s.first / static_cast<double>(s.second));
  // Alone in its box, for any set of boxes: a box holding centroid k and no other.
  const auto alone = [&](std::size_t k, const std::vector<Eigen::AlignedBox3d>& boxes) {
    for (const auto& box : boxes) {
      if (!box.contains(centroids[k])) continue;
      bool others = false;
      for (std::size_t j = 0; j < centroids.size(); ++j)
        others = others || (j != k && box.contains(centroids[j]));
      if (!others) return true;
    }
    return false;
  };

  const BuiltScene scene = build_scene({scan}, SceneBuildOptions{});
  TabletopScore score;
  score.objects = centroids.size();
  std::vector<Eigen::AlignedBox3d> boxes;
  for (const auto& object : scene.objects) {
    if (object.occludes) boxes.push_back(box_of(object.occluder.mesh));
    if (!object.plane_W || score.table) continue;
    // The plane's points: the scan's points within 1.5 cm of it and inside its slab's box.
    const Eigen::Vector3d n = object.plane_W->head<3>();
    const double d = object.plane_W->w();
    Eigen::AlignedBox3d slab = box_of(object.occluder.mesh);
    slab.min().array() -= 0.02;
    slab.max().array() += 0.02;
    std::size_t near = 0, near_table = 0;
    for (std::size_t i = 0; i < labels.size(); ++i) {
      const Eigen::Vector3d p = scan.points_W[i].cast<double>();
      if (!p.allFinite() || std::abs(n.dot(p) + d) > 0.015 || !slab.contains(p)) continue;
      ++near;
      near_table += labels[i] == 1 ? 1 : 0;
    }
    score.table = near > 0 && static_cast<double>(near_table) >= 0.7 * static_cast<double>(near) &&
                  static_cast<double>(near_table) >= 0.5 * static_cast<double>(table_points);
  }
  score.occluders = boxes.size();
  std::vector<Eigen::AlignedBox3d> truth;
  for (const auto& [label, box] : label_boxes) truth.push_back(box);
  for (std::size_t k = 0; k < centroids.size(); ++k) {
    score.alone += alone(k, boxes) ? 1 : 0;
    score.alone_by_labels += alone(k, truth) ? 1 : 0;
  }
  for (const auto& box : boxes) {
    bool holds = false;
    for (const auto& c : centroids) holds = holds || box.contains(c);
    score.empty += holds ? 0 : 1;
  }
  return score;
}

struct TabletopTotals {
  std::size_t objects = 0, alone = 0, empty = 0, tables = 0, scans = 0, alone_by_labels = 0;
};

TabletopTotals score_tabletops(const std::filesystem::path& dir, bool in_table_frame) {
  TabletopTotals t;
  for (const int k : {0, 5, 10, 17, 20, 25, 28, 33, 38, 42}) {
    const auto file = dir / "mosd_learn" / ("learn" + std::to_string(k) + ".pcd");
    if (!std::filesystem::exists(file)) continue;
    const TabletopScore s = score_tabletop(file, in_table_frame);
    std::cout << file.filename().string() << (in_table_frame ? " (table frame)" : " (camera frame)")
              << ": " << s.alone << " of " << s.objects
              << " objects alone (labels' own boxes: " << s.alone_by_labels << "), " << s.occluders
              << " occluders, " << s.empty << " empty, table " << (s.table ? "found" : "missed")
              << "\n";
    t.objects += s.objects;
    t.alone += s.alone;
    t.alone_by_labels += s.alone_by_labels;
    t.empty += s.empty;
    t.tables += s.table ? 1 : 0;
    ++t.scans;
  }
  return t;
}

// The goals, in the frame a robot would hold the scan (table_frame): >= 85% of the
// objects alone, empty occluders <= 20% of the objects, the table on >= 90% of the scans. (At
// 8459fde: 1 of 32 alone, table 0 of 10; with the first organized segmentation: 28 of 32 alone,
// 6 empty.)
TEST(RealScans, MosdTabletopsObjectsAloneAndTableFound) {
  const auto dir = test::shared_scans_dir();
  if (!dir) GTEST_SKIP() << "../shared/data is absent";
  const TabletopTotals t = score_tabletops(*dir, true);
  if (t.scans == 0) GTEST_SKIP() << "no mosd_learn scan";
  EXPECT_GE(static_cast<double>(t.alone), 0.85 * static_cast<double>(t.objects))
      << t.alone << " of " << t.objects;
  EXPECT_LE(static_cast<double>(t.empty), 0.20 * static_cast<double>(t.objects)) << t.empty;
  EXPECT_GE(static_cast<double>(t.tables), 0.90 * static_cast<double>(t.scans)) << t.tables;
}

// The files as they come (world = the camera's optical frame). Axis-aligned boxes tilted 45
// degrees to the table hold their neighbours' centroids: the labels' own boxes leave only 25 of
// the 32 objects alone (78%), so the 85% goal cannot be reached in this frame by any
// segmentation; checked against that ceiling instead (within 2 objects), and the other goals as
// above.
TEST(RealScans, MosdTabletopsInTheCameraFrame) {
  const auto dir = test::shared_scans_dir();
  if (!dir) GTEST_SKIP() << "../shared/data is absent";
  const TabletopTotals t = score_tabletops(*dir, false);
  if (t.scans == 0) GTEST_SKIP() << "no mosd_learn scan";
  EXPECT_GE(t.alone + 2, t.alone_by_labels) << t.alone << " of " << t.objects;
  EXPECT_LE(static_cast<double>(t.empty), 0.20 * static_cast<double>(t.objects)) << t.empty;
  EXPECT_GE(static_cast<double>(t.tables), 0.90 * static_cast<double>(t.scans)) << t.tables;
}

// office1.pcd, organized 640x480 (VIEWPOINT: 180 degrees about x, so world y is up and the
// camera looks along -z): at most 30 occluders, none under 50 points, and the floor, the back wall
// and the right wall as support planes. (At 8459fde: 256 occluders, 103 under 50 points; with the
// first organized segmentation: 12 occluders, one of 33 points.) The left wall, a strip some 30
// pixels wide at the image's left edge at 4.5 m, is not found yet and not asserted.
TEST(RealScans, Office1RoomInFewOccludersWithItsWallsAndFloor) {
  const auto dir = test::shared_scans_dir();
  if (!dir || !std::filesystem::exists(*dir / "office1.pcd")) GTEST_SKIP() << "no office1.pcd";
  const BuiltScene scene = build_scene({load_pcd(*dir / "office1.pcd")}, SceneBuildOptions{});
  std::size_t occluders = 0, small = 0;
  bool floor = false, back_wall = false, right_wall = false, left_wall = false;
  for (const auto& object : scene.objects) {
    if (object.occludes) {
      ++occluders;
      small += object.points < 50 ? 1 : 0;
    }
    if (!object.plane_W) continue;
    // Normals point to the camera (at the origin, looking along -z).
    const Eigen::Vector3d n = object.plane_W->head<3>();
    const double distance = std::abs(object.plane_W->w());
    floor = floor || (n.y() > 0.9 && distance > 1.0);
    back_wall = back_wall || (n.z() > 0.9 && distance > 4.0);
    right_wall = right_wall || (n.x() < -0.9 && object.centroid_W.x() > 0.5);
    left_wall = left_wall || (n.x() > 0.9 && object.centroid_W.x() < -0.5);
    std::cout << "plane: normal " << n.transpose() << ", centroid " << object.centroid_W.transpose()
              << ", " << object.points << " points\n";
  }
  std::cout << "office1: " << occluders << " occluders, " << small << " under 50 points, "
            << scene.report.planes << " support planes\n";
  EXPECT_LE(occluders, 30u);
  EXPECT_EQ(small, 0u);
  EXPECT_TRUE(floor);
  EXPECT_TRUE(back_wall);
  EXPECT_TRUE(right_wall);
  EXPECT_TRUE(left_wall);
}

// The same scan segments the same whatever the heap looks like. PCL's LCCPSegmentation visited
// the supervoxels in the order of their heap addresses (its boost graph keeps vertices in a
// std::set of pointers), so one tabletop split differently in another binary or directory (CI
// counted 7 empty occluders where the run before had 6). Here the heap is fragmented with blocks
// of seeded random sizes between two builds of the same scans, which must come out identical.
std::vector<std::pair<std::size_t, std::vector<double>>> signature(const BuiltScene& scene) {
  std::vector<std::pair<std::size_t, std::vector<double>>> s;
  for (const auto& object : scene.objects) {
    const Eigen::AlignedBox3d b = box_of(object.occluder.mesh);
    s.emplace_back(object.points, std::vector<double>{b.min().x(), b.min().y(), b.min().z(),
                                                      b.max().x(), b.max().y(), b.max().z()});
  }
  return s;
}

TEST(RealScans, SegmentationDoesNotDependOnTheHeap) {
  const auto dir = test::shared_scans_dir();
  if (!dir) GTEST_SKIP() << "../shared/data is absent";
  std::size_t scans = 0;
  for (const int k : {33, 38, 5}) {
    const auto file = *dir / "mosd_learn" / ("learn" + std::to_string(k) + ".pcd");
    if (!std::filesystem::exists(file)) continue;
    ++scans;
    const Scan scan = load_pcd(file);
    const auto first = signature(build_scene({scan}, SceneBuildOptions{}));
    std::mt19937 rng(static_cast<std::uint32_t>(k));
    std::vector<std::vector<char>> kept;
    for (int round = 0; round < 3; ++round) {
      std::vector<std::vector<char>> blocks;
      for (int b = 0; b < 4000; ++b)
        blocks.emplace_back(std::uniform_int_distribution<std::size_t>(8, 600)(rng), 'x');
      for (std::size_t b = 0; b < blocks.size(); b += 2) kept.push_back(std::move(blocks[b]));
      blocks.clear();  // frees every other block: holes of every size between the kept ones
      EXPECT_EQ(signature(build_scene({scan}, SceneBuildOptions{})), first)
          << file.filename() << ", heap round " << round;
    }
  }
  if (scans == 0) GTEST_SKIP() << "no mosd_learn scan";
}

}  // namespace
}  // namespace sightline::perception
