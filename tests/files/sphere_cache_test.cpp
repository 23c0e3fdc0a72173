#include "sightline/files/sphere_cache.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "robots.hpp"
#include "temp_dir.hpp"

namespace sightline::apps {
namespace {

planning::RobotModel a465() {
  return planning::RobotModel::from_urdf_file(
      std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets/robots/crs_a465/crs_a465.urdf",
      test::mount_on("tool0"));
}

std::size_t entries(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

TEST(SphereCache, WrittenOnceReusedAndNeverUsedStaleOrDamaged) {
  test::TempDir tmp;
  const auto dir = tmp.path() / "cache" / "spheres";
  const auto robot = a465();
  EXPECT_EQ(read_sphere_cache(robot, {}, dir), nullptr);  // none yet
  const planning::CollisionChecker first(robot, {}, {});
  EXPECT_FALSE(first.sphere_model_reused());
  ASSERT_TRUE(save_sphere_cache(first, dir));
  const auto file = sphere_cache_file(dir, first.sphere_model()->fingerprint);
  ASSERT_TRUE(std::filesystem::is_regular_file(file));
  EXPECT_EQ(entries(dir), 1u);  // no temporary file left

  const auto cached = read_sphere_cache(robot, {}, dir);
  ASSERT_NE(cached, nullptr);
  ASSERT_EQ(cached->links.size(), first.sphere_model()->links.size());
  for (std::size_t l = 0; l < cached->links.size(); ++l) {
    const auto &a = cached->links[l], &b = first.sphere_model()->links[l];
    ASSERT_EQ(a.spheres.size(), b.spheres.size());
    EXPECT_EQ(a.inflation, b.inflation);
    for (std::size_t i = 0; i < a.spheres.size(); ++i) {
      EXPECT_EQ(a.spheres[i].p_LC, b.spheres[i].p_LC);
      EXPECT_EQ(a.spheres[i].radius, b.spheres[i].radius);
    }
  }
  const planning::CollisionChecker again(robot, {}, {.sphere_model = cached});
  EXPECT_TRUE(again.sphere_model_reused());
  EXPECT_FALSE(save_sphere_cache(again, dir));  // nothing new to write

  // Other cover options: another fingerprint, so another file; this one is not used for them.
  EXPECT_EQ(read_sphere_cache(robot, {.cell = 0.05}, dir), nullptr);
  // Given to a checker with other options, the cached spheres are stale and made anew.
  const planning::CollisionChecker other(robot, {},
                                         {.spheres = {.cell = 0.05}, .sphere_model = cached});
  EXPECT_FALSE(other.sphere_model_reused());

  // A damaged file (one flipped byte in the spheres) is not used; the next save replaces it.
  std::string bytes = test::slurp(file);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x04);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  EXPECT_EQ(read_sphere_cache(robot, {}, dir), nullptr);
  const planning::CollisionChecker rebuilt(robot, {}, {});
  EXPECT_TRUE(save_sphere_cache(rebuilt, dir));
  EXPECT_NE(read_sphere_cache(robot, {}, dir), nullptr);
  // A truncated one neither.
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes.substr(0, 30);
  EXPECT_EQ(read_sphere_cache(robot, {}, dir), nullptr);
}

TEST(SphereCache, AFailedWriteIsSkippedAndLeavesNoFile) {
  test::TempDir tmp;
  const auto robot = a465();
  const planning::CollisionChecker checker(robot, {}, {});
  // The cache folder cannot be made (a file is in the way).
  std::ofstream(tmp.path() / "blocker") << "x";
  EXPECT_FALSE(save_sphere_cache(checker, tmp.path() / "blocker" / "spheres"));
  // The cache file's name is taken by a folder: refused, and nothing else is left behind.
  const auto dir = tmp.path() / "spheres";
  std::filesystem::create_directories(sphere_cache_file(dir, checker.sphere_model()->fingerprint));
  EXPECT_FALSE(save_sphere_cache(checker, dir));
  EXPECT_EQ(entries(dir), 1u);
  EXPECT_FALSE(save_sphere_cache(checker, {}));  // no cache folder at all
  // The default folder follows XDG_CACHE_HOME, else HOME.
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const std::string saved = xdg ? xdg : "";
  setenv("XDG_CACHE_HOME", "/somewhere/cache", 1);
  EXPECT_EQ(sphere_cache_dir(), std::filesystem::path("/somewhere/cache/sightline/spheres"));
  if (xdg) {
    setenv("XDG_CACHE_HOME", saved.c_str(), 1);
  } else {
    unsetenv("XDG_CACHE_HOME");
  }
}

}  // namespace
}  // namespace sightline::apps
