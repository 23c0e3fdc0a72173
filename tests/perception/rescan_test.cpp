// Re-scans of a real, unchanged scene (../shared/data/scans/capture0001-0003.pcd: the camera
// moved about 10 cm between captures, every file carries the same VIEWPOINT) report no change,
// with default options; a real change made in a re-scan (one object's points seen through, or
// moved 20 cm) is found on exactly that object; alignment recovers a transform applied to a scan
// (the oracle: the applied transform). Skips when ../shared/data is absent.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "perception_test_support.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/perception/scan_alignment.hpp"
#include "sightline/perception/scene_update.hpp"

namespace sightline::perception {
namespace {

using Eigen::Vector3d;

std::optional<std::vector<Scan>> captures() {
  const auto dir = test::shared_scans_dir();
  if (!dir) return std::nullopt;
  std::vector<Scan> scans;
  for (const char* name : {"capture0001.pcd", "capture0002.pcd", "capture0003.pcd"}) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(*dir / name, ec)) return std::nullopt;
    scans.push_back(load_pcd(*dir / name));
  }
  return scans;
}

// A scene as a folder holds it between commands: occluders, methods, octree, scan poses and
// reference points.
struct Scene {
  std::vector<geometry::Occluder> occluders;
  std::map<std::string, std::string> methods;
  std::shared_ptr<octomap::OcTree> octree;
  std::vector<Eigen::Isometry3d> poses;
  std::vector<Eigen::Vector3f> reference;

  [[nodiscard]] SceneBefore before() const {
    return {occluders, methods, octree.get(), poses, reference};
  }
};

Scene built_from(const Scan& scan) {
  const BuiltScene b = build_scene({scan}, {});
  Scene s;
  for (const auto& o : b.objects) {
    if (!o.occludes) continue;
    s.occluders.push_back(o.occluder);
    s.methods[o.occluder.id] = o.method;
  }
  s.octree = b.octree;
  s.poses = {scan.X_WS};
  s.reference = alignment_reference({scan}, SceneUpdateOptions{}.reference_voxel);
  return s;
}

// The folder records each scan's pose as aligned and as the file gave it.
Scene after(const UpdatedScene& u, const Scan& scan) {
  Scene s;
  s.occluders = u.occluders;
  s.methods = u.methods;
  s.octree = u.rebuilt.octree;
  s.poses = u.scan_poses_W;
  s.poses.push_back(scan.X_WS);
  s.reference = u.reference_points_W;
  return s;
}

std::string summary(const UpdatedScene& u) {
  std::string s = "added " + std::to_string(u.change.added.size()) + ", moved " +
                  std::to_string(u.change.moved.size()) + ", removed " +
                  std::to_string(u.change.removed.size()) + ", unchanged " +
                  std::to_string(u.change.unchanged.size()) + ", observed " +
                  std::to_string(u.change.observed.size()) + ", regions " +
                  std::to_string(u.change.changed_regions_W.size());
  for (const auto& a : u.alignments) {
    s += "; alignment " + std::string(enum_name(a.status)) + " " + std::to_string(a.translation) +
         " m " + std::to_string(a.rotation * 180.0 / M_PI) + " deg overlap " +
         std::to_string(a.overlap_before) + " -> " + std::to_string(a.overlap);
  }
  return s;
}

TEST(Rescan, AStaticSceneRescannedThreeTimesReportsNoChange) {
  const auto scans = captures();
  if (!scans) GTEST_SKIP() << "../shared/data/scans/capture000*.pcd absent";
  Scene scene = built_from((*scans)[0]);
  ASSERT_GE(scene.occluders.size(), 5u);
  for (std::size_t k = 1; k < scans->size(); ++k) {
    SCOPED_TRACE("capture000" + std::to_string(k + 1));
    const auto start = std::chrono::steady_clock::now();
    const UpdatedScene u = update_scene(scene.before(), {(*scans)[k]}, {});
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "capture000" << k << " -> capture000" << k + 1 << ": " << summary(u) << ", "
              << seconds << " s\n";
    // Every file has the same VIEWPOINT: untrusted, so aligned; the camera moved ~10 cm.
    ASSERT_EQ(u.alignments.size(), 1u);
    EXPECT_EQ(u.alignments[0].status, AlignmentStatus::aligned);
    EXPECT_GT(u.alignments[0].translation, 0.02);
    EXPECT_GT(u.alignments[0].overlap, u.alignments[0].overlap_before);
    EXPECT_TRUE(u.change.added.empty());
    EXPECT_TRUE(u.change.moved.empty());
    EXPECT_TRUE(u.change.removed.empty());
    // Every occluder keeps its id and its mesh exactly.
    ASSERT_GE(u.occluders.size(), scene.occluders.size());
    for (std::size_t i = 0; i < scene.occluders.size(); ++i) {
      bool same = false;
      for (const auto& o : u.occluders) {
        same = same || (o.id == scene.occluders[i].id &&
                        o.mesh.vertices == scene.occluders[i].mesh.vertices &&
                        o.mesh.triangles == scene.occluders[i].mesh.triangles);
      }
      EXPECT_TRUE(same) << scene.occluders[i].id;
    }
    scene = after(u, (*scans)[k]);
  }
}

// The same sequence without alignment (the thesis's behaviour, one option away) is what made
// the change list wrong: this test shows that the alignment is what fixes it.
TEST(Rescan, WithoutAlignmentTheRescanSeemsChanged) {
  const auto scans = captures();
  if (!scans) GTEST_SKIP() << "../shared/data/scans/capture000*.pcd absent";
  const Scene scene = built_from((*scans)[0]);
  SceneUpdateOptions options;
  options.alignment.method = AlignmentMethod::off;
  const UpdatedScene u = update_scene(scene.before(), {(*scans)[1]}, options);
  std::cout << "capture0001 -> capture0002 unaligned: " << summary(u) << '\n';
  EXPECT_FALSE(u.change.empty());
}

// An object of the scene that the scan shows well (>= 400 points in its box), the one farthest
// from the others (the scene is cluttered: every object has a neighbour within a few cm).
std::optional<std::size_t> isolated_object(const Scene& scene, const Scan& scan) {
  std::optional<std::size_t> best;
  double best_gap = -1.0;
  for (std::size_t i = 0; i < scene.occluders.size(); ++i) {
    const auto box = geometry::bounding_box(scene.occluders[i].mesh);
    if (box.sizes().norm() > 1.0 || box.sizes().minCoeff() < 0.03) continue;
    double gap = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < scene.occluders.size(); ++j) {
      if (j != i)
        gap = std::min(gap, geometry::bounding_box(scene.occluders[j].mesh).exteriorDistance(box));
    }
    std::size_t inside = 0;
    for (const auto& p : scan.points_W) inside += p.allFinite() && box.contains(p.cast<double>());
    if (inside >= 400 && gap > best_gap) {
      best = i;
      best_gap = gap;
    }
  }
  return best;
}

// Per old occluder, the fraction of the scan's points in its box that lie in `changed`.
double changed_share(const geometry::Occluder& o, const Scan& scan,
                     const Eigen::AlignedBox3d& changed) {
  const auto box = geometry::bounding_box(o.mesh);
  std::size_t in = 0, hit = 0;
  for (const auto& p : scan.points_W) {
    if (!p.allFinite() || !box.contains(p.cast<double>())) continue;
    ++in;
    hit += changed.contains(p.cast<double>()) ? 1 : 0;
  }
  return in == 0 ? 0.0 : static_cast<double>(hit) / static_cast<double>(in);
}

// capture0002 aligned to the scene of capture0001, its pose then given (trusted).
Scan aligned_second(const Scene& scene, const Scan& scan) {
  const ScanAlignment a = align_scan(scene.reference, scan, {});
  EXPECT_EQ(a.status, AlignmentStatus::aligned) << a.problem;
  return corrected(scan, a.correction_W);
}

TEST(Rescan, AnObjectSeenThroughIsRemovedAndNothingElse) {
  const auto scans = captures();
  if (!scans) GTEST_SKIP() << "../shared/data/scans/capture000*.pcd absent";
  const Scene scene = built_from((*scans)[0]);
  Scan scan = aligned_second(scene, (*scans)[1]);
  const auto target = isolated_object(scene, scan);
  ASSERT_TRUE(target.has_value());
  const auto box = geometry::bounding_box(scene.occluders[*target].mesh);
  const Eigen::AlignedBox3d grown(box.min() - Vector3d::Constant(0.01),
                                  box.max() + Vector3d::Constant(0.01));
  // The object is gone: its rays now run on to a surface 1.5 m farther.
  const Eigen::Vector3f eye = scan.X_WS.translation().cast<float>();
  const Scan original = scan;
  for (auto& p : scan.points_W) {
    if (p.allFinite() && grown.contains(p.cast<double>())) p = p + 1.5f * (p - eye).normalized();
  }
  SceneUpdateOptions options;
  options.pose_given = {true};
  const UpdatedScene u = update_scene(scene.before(), {scan}, options);
  std::cout << "removed " << scene.occluders[*target].id << ": " << summary(u) << '\n';
  // The target is removed; so may be segments of the same physical object that the box cut
  // (the segmentation splits objects), but only those whose space the change really emptied.
  EXPECT_NE(
      std::find(u.change.removed.begin(), u.change.removed.end(), scene.occluders[*target].id),
      u.change.removed.end());
  for (const auto& id : u.change.removed) {
    for (const auto& o : scene.occluders) {
      if (o.id == id) {
        EXPECT_GT(changed_share(o, original, grown), 0.3) << id;
      }
    }
  }
  EXPECT_TRUE(u.change.moved.empty());
  EXPECT_TRUE(u.change.added.empty());
}

TEST(Rescan, AnObjectMoved20cmIsMovedAndNothingElse) {
  const auto scans = captures();
  if (!scans) GTEST_SKIP() << "../shared/data/scans/capture000*.pcd absent";
  const Scene scene = built_from((*scans)[0]);
  Scan scan = aligned_second(scene, (*scans)[1]);
  const auto target = isolated_object(scene, scan);
  ASSERT_TRUE(target.has_value());
  const auto box = geometry::bounding_box(scene.occluders[*target].mesh);
  const Eigen::AlignedBox3d grown(box.min() - Vector3d::Constant(0.01),
                                  box.max() + Vector3d::Constant(0.01));
  // The object comes 20 cm towards the camera (through space the first scan saw free); where
  // it stood, the rays now reach a surface 1.5 m behind.
  const Eigen::Vector3f eye = scan.X_WS.translation().cast<float>();
  const Eigen::Vector3f towards = (eye - box.center().cast<float>()).normalized();
  // Two organized scans from the same pose: the scene with the object seen through, and the
  // object alone at its new place.
  const Scan original = scan;
  Scan object = scan;
  for (std::size_t k = 0; k < scan.points_W.size(); ++k) {
    auto& p = scan.points_W[k];
    if (!p.allFinite() || !grown.contains(p.cast<double>())) {
      object.points_W[k] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
      continue;
    }
    object.points_W[k] = p + 0.2f * towards;
    p = p + 1.5f * (p - eye).normalized();
  }
  SceneUpdateOptions options;
  options.pose_given = {true, true};
  const UpdatedScene u = update_scene(scene.before(), {scan, object}, options);
  std::cout << "moved " << scene.occluders[*target].id << ": " << summary(u) << '\n';
  // The target no longer stands where it stood: moved, or removed + its pieces added (the
  // segmentation may split the moved copy, and then no piece has the target's shape).
  const std::string& id = scene.occluders[*target].id;
  bool gone =
      std::find(u.change.removed.begin(), u.change.removed.end(), id) != u.change.removed.end();
  for (const auto& m : u.change.moved) {
    if (m.id != id) continue;
    gone = true;
    EXPECT_NEAR(m.displacement_W.norm(), 0.2, 0.05);
  }
  EXPECT_TRUE(gone);
  // Every change lies at the target's old or new place.
  const Vector3d shift = 0.2 * towards.cast<double>();
  const Vector3d moved_min = grown.min() + shift, moved_max = grown.max() + shift;
  const Eigen::AlignedBox3d moved_box(moved_min, moved_max);
  std::vector<const BuiltObject*> fresh;
  for (const auto& o : u.rebuilt.objects) {
    if (o.occludes) fresh.push_back(&o);
  }
  for (const std::size_t a : u.change.added) {
    const Vector3d c = geometry::bounding_box(fresh[a]->occluder.mesh).center();
    EXPECT_LT(moved_box.exteriorDistance(c), 0.05) << c.transpose();
  }
  for (const auto& r : u.change.removed) {
    for (const auto& o : scene.occluders) {
      if (o.id == r) {
        EXPECT_GT(changed_share(o, original, grown), 0.3) << r;
      }
    }
  }
}

Eigen::Isometry3d random_transform(std::mt19937& rng, double translation, double degrees) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.5, 1.0);
  const Vector3d axis = Vector3d(n(rng), n(rng), n(rng)).normalized();
  const Vector3d shift = Vector3d(n(rng), n(rng), n(rng)).normalized() * translation * u(rng);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(degrees * u(rng) * M_PI / 180.0, axis).toRotationMatrix();
  X.translation() = shift;
  return X;
}

// The oracle: a scan moved by a known transform X is aligned back by X^-1.
TEST(Rescan, AlignmentRecoversAnAppliedTransform) {
  const auto scans = captures();
  if (!scans) GTEST_SKIP() << "../shared/data/scans/capture000*.pcd absent";
  const Scan& scan = (*scans)[0];
  const auto reference = alignment_reference({scan}, SceneUpdateOptions{}.reference_voxel);
  std::mt19937 rng(7);
  for (const auto method : {AlignmentMethod::gicp, AlignmentMethod::icp, AlignmentMethod::ndt}) {
    ScanAlignmentOptions options;
    options.method = method;
    for (int trial = 0; trial < 1; ++trial) {
      SCOPED_TRACE(std::string(enum_name(method)) + " trial " + std::to_string(trial));
      // NDT's basin is narrower (a cell of 25 cm, a rough score): a smaller offset.
      const bool ndt = method == AlignmentMethod::ndt;
      const Eigen::Isometry3d X = random_transform(rng, ndt ? 0.05 : 0.12, ndt ? 1.0 : 3.0);
      const ScanAlignment a = align_scan(reference, corrected(scan, X), options);
      ASSERT_EQ(a.status, AlignmentStatus::aligned) << a.problem;
      const Eigen::Isometry3d error = a.correction_W * X;  // identity when recovered
      const double tolerance = ndt ? 0.02 : 0.01;
      EXPECT_LT(error.translation().norm(), tolerance) << X.translation().transpose();
      EXPECT_LT(Eigen::AngleAxisd(error.rotation()).angle() * 180.0 / M_PI, 0.5);
      EXPECT_GT(a.overlap, 0.9);
    }
  }
}

TEST(Rescan, APoorAlignmentIsRefusedNotUsed) {
  const auto scans = captures();
  if (!scans) GTEST_SKIP() << "../shared/data/scans/capture000*.pcd absent";
  const Scene scene = built_from((*scans)[0]);
  // A scan 2 m off (beyond the correspondence distance): nothing to register to.
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Vector3d(2.0, 0.0, 0.0);
  const Scan scan = corrected((*scans)[1], far);
  const ScanAlignment a = align_scan(scene.reference, scan, {});
  EXPECT_EQ(a.status, AlignmentStatus::failed);
  EXPECT_FALSE(a.problem.empty());
  EXPECT_TRUE(a.correction_W.isApprox(Eigen::Isometry3d::Identity()));
  SceneUpdateOptions options;
  options.align = AlignScans::all;  // its pose is no other scan's: force the alignment
  try {
    static_cast<void>(update_scene(scene.before(), {scan}, options));
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("capture0002.pcd: aligning it to the scene (gicp) failed"),
              std::string::npos)
        << e.what();
  }
}

// A voxel far too fine for the span (PCL's VoxelGrid would index 10^18 cells in 32 bits and
// return its input unfiltered): the alignment's reference is coarsened, not refused and not left
// at full size. Two 1 cm clusters of 1000 points, 173 m apart diagonally, at a 0.1 mm voxel: the
// leaf grows to about 10 cm, each cluster one to eight cells.
TEST(Rescan, AlignmentReferenceCoarsensAVoxelTooFineForTheSpan) {
  std::mt19937 random(7);
  std::uniform_real_distribution<float> u(0.0f, 0.01f);
  const auto cluster = [&](Scan& scan, float at) {
    for (int i = 0; i < 1000; ++i)
      scan.points_W.emplace_back(at + u(random), at + u(random), at + u(random));
    scan.width = scan.points_W.size();
    scan.height = 1;
  };
  Scan two, one;
  cluster(two, 0.0f);
  cluster(two, 100.0f);
  cluster(one, 0.0f);
  const auto reference = alignment_reference({two}, 1e-4);
  EXPECT_GE(reference.size(), 2u);
  EXPECT_LE(reference.size(), 16u);
  // A voxel the span allows is used as given: 1 mm cells in one 1 cm cluster keep hundreds.
  EXPECT_GT(alignment_reference({one}, 1e-3).size(), 200u);
}

}  // namespace
}  // namespace sightline::perception
