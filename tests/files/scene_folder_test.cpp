// A scene folder's scene.yaml: what write_scene_folder writes reads back field by field.

#include "sightline/files/scene_folder.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "expect_throws.hpp"
#include "scenes.hpp"
#include "sightline/geometry/error.hpp"
#include "temp_dir.hpp"

namespace sightline::apps {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void expect_same(const std::vector<geometry::Occluder>& a,
                 const std::vector<geometry::Occluder>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].mesh.triangles, b[i].mesh.triangles);
    ASSERT_EQ(a[i].mesh.vertices.size(), b[i].mesh.vertices.size());
    for (std::size_t v = 0; v < a[i].mesh.vertices.size(); ++v)
      EXPECT_EQ(a[i].mesh.vertices[v], b[i].mesh.vertices[v]);
  }
}

SceneFolder every_field_set() {
  SceneFolder s;
  auto box = sightline::test::box_scene().occluders.at(0).mesh;
  s.occluders = {{"panel", box}, {"object_1", box}};
  s.obstacles = {{"plane_0", box}};
  s.targets_W = {{0.1 + 0.2, -1.0 / 3.0, 1.8}, {0, 0, 1}};
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << 0.7, -0.7, 0.4;
  X.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  s.provenance.scans = {{"/data/view_1.pcd", X}, {"view_2.pcd", Eigen::Isometry3d::Identity()}};
  s.provenance.parameters = {{"build_options", "{voxel: 0.01}"}, {"created_by", "a test"}};
  s.provenance.methods = {{"panel", "slab"}, {"object_1", "hull"}, {"plane_0", "hull"}};
  return s;
}

TEST(SceneFolderFile, ReadOfWriteIsIdentityWithEveryFieldSet) {
  sightline::test::TempDir dir;
  const SceneFolder s = every_field_set();
  write_scene_folder(dir.file("scene"), s);
  const SceneFolder back = read_scene_folder(dir.file("scene"));
  expect_same(back.occluders, s.occluders);
  expect_same(back.obstacles, s.obstacles);
  EXPECT_TRUE(back.octree.empty());
  EXPECT_EQ(back.targets_W, s.targets_W);
  ASSERT_EQ(back.provenance.scans.size(), s.provenance.scans.size());
  for (std::size_t i = 0; i < s.provenance.scans.size(); ++i) {
    EXPECT_EQ(back.provenance.scans[i].file, s.provenance.scans[i].file);
    EXPECT_TRUE(back.provenance.scans[i].X_WS.isApprox(s.provenance.scans[i].X_WS, 1e-15));
  }
  EXPECT_EQ(back.provenance.parameters, s.provenance.parameters);
  EXPECT_EQ(back.provenance.methods, s.provenance.methods);
  // Written again, the same bytes.
  write_scene_folder(dir.file("again"), back);
  EXPECT_EQ(slurp(dir.file("again") / "scene.yaml"), slurp(dir.file("scene") / "scene.yaml"));
}

TEST(SceneFolderFile, AMissingKeyKeepsTheDefault) {
  sightline::test::TempDir dir;
  fs::create_directories(dir.file("s"));
  std::ofstream(dir.file("s") / "scene.yaml") << "format: sightline-scene 1\n";
  const SceneFolder s = read_scene_folder(dir.file("s"));
  EXPECT_TRUE(s.occluders.empty());
  EXPECT_TRUE(s.obstacles.empty());
  EXPECT_TRUE(s.octree.empty());
  EXPECT_TRUE(s.targets_W.empty());
  EXPECT_TRUE(s.provenance.scans.empty());
  EXPECT_TRUE(s.provenance.parameters.empty());
}

TEST(SceneFolderFile, AnUnknownKeyNamesTheLine) {
  sightline::test::TempDir dir;
  fs::create_directories(dir.file("s"));
  std::ofstream(dir.file("s") / "scene.yaml")
      << "format: sightline-scene 1\ntargets: []\nprovenance:\n  scanz: []\n";
  EXPECT_THROWS_MESSAGE((void)read_scene_folder(dir.file("s")), InputError,
                        "scene.yaml:4: field 'provenance.scanz': unknown key");
}

}  // namespace
}  // namespace sightline::apps
