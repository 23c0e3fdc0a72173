#include "sightline/files/field_cache.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "robots.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/files/scene_folder.hpp"
#include "sightline/files/scene_inputs.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "temp_dir.hpp"

namespace sightline::apps {
namespace {

using Eigen::Vector3d;
using planning::DistanceField;

// A workcell: a floor and a post that fix the obstacles' bounding box (so that a change inside
// keeps the grid), objects, and octree cells.
struct Cell {
  std::vector<geometry::Occluder> occluders;
  std::vector<geometry::Occluder> obstacles;
  std::vector<Vector3d> voxels;  // occupied octree cells (centres), 5 cm
};

geometry::Occluder box(const std::string& id, const Vector3d& lo, const Vector3d& hi) {
  return {id, geometry::make_box(lo, hi)};
}

Cell workcell(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.6, 0.5);
  Cell c;
  c.obstacles.push_back(box("floor", {-1.2, -1.2, -0.05}, {1.2, 1.2, 0.0}));
  c.obstacles.push_back(box("post", {1.15, 1.15, 0.0}, {1.2, 1.2, 0.8}));
  for (const char* id : {"crate", "panel", "bin"}) {
    const Vector3d lo(u(rng), u(rng), 0.8 * std::abs(u(rng)));
    c.occluders.push_back(box(id, lo, lo + Vector3d(0.12, 0.08, 0.2)));
  }
  for (int i = 0; i < 30; ++i) c.voxels.emplace_back(u(rng), u(rng), 0.3 + 0.3 * std::abs(u(rng)));
  return c;
}

void write(const std::filesystem::path& dir, const Cell& c) {
  SceneFolder f;
  f.occluders = c.occluders;
  f.obstacles = c.obstacles;
  octomap::OcTree tree(0.05);
  for (const auto& v : c.voxels) tree.updateNode(v.x(), v.y(), v.z(), true);
  write_scene_folder(dir, f, c.voxels.empty() ? nullptr : &tree);
}

std::string bytes_of(const DistanceField& f) {
  std::ostringstream s;
  f.write(s);
  return s.str();
}

const DistanceField::Options kOptions = planning::CollisionChecker::Options{}.field;

// The field built anew for the scene folder as a command reads it.
DistanceField built_anew(const std::filesystem::path& scene, bool unknown_occupied = false) {
  auto env = environment_of({}, scene);
  if (unknown_occupied) treat_unknown_as_occupied(env);
  return {field_obstacles(env), kOptions};
}

// Saves the field built anew for `scene` into it, as the first command would.
void save_field(const std::filesystem::path& scene, bool unknown_occupied = false) {
  std::ofstream out(scene_field_file(scene), std::ios::binary);
  built_anew(scene, unknown_occupied).write(out);
}

// `scene update`'s steps: the old folder's field and environment read, the new folder written
// (in place or beside), the field updated into it.
FieldReport scene_update(const std::filesystem::path& old_dir, const std::filesystem::path& new_dir,
                         const Cell& now) {
  const auto old_field = read_scene_field(old_dir);
  auto old_env = old_field ? environment_of({}, old_dir) : planning::Environment{};
  write(new_dir, now);
  return update_scene_field(std::move(old_env), old_field, new_dir);
}

// Moved, removed and added objects and octree cells, in place and into a new folder: the field
// read from the new folder is the one built anew for it, bit for bit, and was made locally.
TEST(FieldCache, SceneUpdateUpdatesTheFieldLocallyBitForBit) {
  std::mt19937 rng(20261222);
  const test::TempDir tmp;
  const std::vector<std::string> changes{"moved", "removed", "added", "octree", "all"};
  for (std::size_t k = 0; k < changes.size(); ++k) {
    SCOPED_TRACE(changes[k]);
    const Cell before = workcell(rng);
    Cell after = before;
    const std::string& change = changes[k];
    if (change == "moved" || change == "all") {
      for (auto& v : after.occluders[0].mesh.vertices) v += Vector3d(0.07, -0.03, 0.02);
    }
    if (change == "removed" || change == "all") after.occluders.erase(after.occluders.begin() + 1);
    if (change == "added" || change == "all")
      after.obstacles.push_back(box("rail", {-0.2, 0.1, 0.4}, {0.2, 0.13, 0.43}));
    if (change == "octree" || change == "all") {
      after.voxels.erase(after.voxels.begin(), after.voxels.begin() + 5);
      after.voxels.emplace_back(0.1, 0.1, 0.6);
    }
    const auto old_dir = tmp.path() / ("old" + std::to_string(k));
    const auto new_dir = tmp.path() / ("new" + std::to_string(k));
    write(old_dir, before);
    save_field(old_dir);
    const bool in_place = k % 2 == 1;
    const FieldReport report = scene_update(old_dir, in_place ? old_dir : new_dir, after);
    const auto& dir = in_place ? old_dir : new_dir;
    EXPECT_EQ(report.how, FieldReport::How::updated);
    EXPECT_GT(report.cells_written, 0u);
    EXPECT_LT(report.cells_written, report.cells);
    EXPECT_NE(to_text(report).find("updated locally, "), std::string::npos);
    const auto field = read_scene_field(dir);
    ASSERT_NE(field, nullptr);
    const DistanceField anew = built_anew(dir);
    EXPECT_EQ(field->fingerprint(), anew.fingerprint());
    EXPECT_TRUE(bytes_of(*field) == bytes_of(anew));
  }
}

// The old field built with unknown space occupied: the new folder's is too.
TEST(FieldCache, SceneUpdateKeepsTheUnknownSpaceMode) {
  std::mt19937 rng(7);
  const test::TempDir tmp;
  const Cell before = workcell(rng);
  Cell after = before;
  after.voxels.pop_back();
  write(tmp.path() / "old", before);
  save_field(tmp.path() / "old", /*unknown_occupied=*/true);
  const auto report = scene_update(tmp.path() / "old", tmp.path() / "new", after);
  ASSERT_NE(report.how, FieldReport::How::none);
  const auto field = read_scene_field(tmp.path() / "new");
  ASSERT_NE(field, nullptr);
  EXPECT_TRUE(bytes_of(*field) == bytes_of(built_anew(tmp.path() / "new", true)));
}

// Changes that move the obstacles' bounding box (an object added beyond it, the outermost one
// removed, one moved outwards): the grid changes, the cells both grids share are kept and the
// others computed; the updated field is the one built anew, bit for bit.
TEST(FieldCache, ChangesOfTheGridAreUpdatedLocallyBitForBit) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int local = 0;
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE(trial);
    std::vector<geometry::TriangleMesh> meshes;
    std::vector<Eigen::AlignedBox3d> boxes;
    for (int i = 0; i < 6; ++i) {
      const Vector3d lo(u(rng), u(rng), 0.5 * (u(rng) + 1));
      meshes.push_back(geometry::make_box(lo, lo + Vector3d(0.1, 0.15, 0.2)));
    }
    for (int i = 0; i < 40; ++i) {
      const Vector3d lo(u(rng), u(rng), 0.5 * (u(rng) + 1));
      boxes.emplace_back(lo, lo + Vector3d::Constant(0.05));
    }
    auto obstacles = [](const std::vector<geometry::TriangleMesh>& m,
                        const std::vector<Eigen::AlignedBox3d>& b) {
      planning::FieldObstacles o;
      for (const auto& x : m) o.meshes.push_back(&x);
      o.boxes = b;
      return o;
    };
    const DistanceField before(obstacles(meshes, boxes), kOptions);
    auto after_meshes = meshes;
    auto after_boxes = boxes;
    if (trial % 3 == 0) {  // added beyond
      after_boxes.emplace_back(Vector3d(1.2, 0.3, 0.2), Vector3d(1.3, 0.35, 0.3));
    } else if (trial % 3 == 1) {  // the outermost mesh (largest x) removed
      std::size_t far = 0;
      for (std::size_t i = 0; i < meshes.size(); ++i) {
        if (geometry::bounding_box(meshes[i]).max().x() >
            geometry::bounding_box(meshes[far]).max().x())
          far = i;
      }
      after_meshes.erase(after_meshes.begin() + static_cast<std::ptrdiff_t>(far));
    } else {  // a mesh moved outwards: 0.3 m below every obstacle in y
      const double shift =
          before.obstacle_box().min().y() - 0.3 - geometry::bounding_box(meshes[0]).min().y();
      for (auto& v : after_meshes[0].vertices) v.y() += shift;
    }
    const auto now = obstacles(after_meshes, after_boxes);
    DistanceField::UpdateStats stats;
    const auto updated = before.updated(now, kOptions, &stats);
    const DistanceField anew(now, kOptions);
    local += stats.local ? 1 : 0;
    EXPECT_NE(before.size(), anew.size());  // the grid changed
    EXPECT_EQ(updated.size(), anew.size());
    EXPECT_TRUE(bytes_of(updated) == bytes_of(anew));
  }
  EXPECT_GE(local, 5);
}

// The commands' checker with the sphere cache in a temporary folder.
class CheckerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* xdg = std::getenv("XDG_CACHE_HOME");
    had_ = xdg != nullptr;
    if (had_) saved_ = xdg;
    setenv("XDG_CACHE_HOME", (tmp_.path() / "cache").c_str(), 1);
  }
  void TearDown() override {
    if (had_) {
      setenv("XDG_CACHE_HOME", saved_.c_str(), 1);
    } else {
      unsetenv("XDG_CACHE_HOME");
    }
  }
  planning::CollisionChecker checker(const planning::Environment& env,
                                     const std::filesystem::path& dir, FieldReport& report) const {
    return scene_checker(robot_, env, {}, planning::CollisionMethod::field, dir, &report);
  }
  test::TempDir tmp_;
  planning::RobotModel robot_ =
      test::gantry_robot({.xy_range = 0.5, .z_lower = 0.3, .z_upper = 1.0, .camera_ball = 0.05});

 private:
  bool had_ = false;
  std::string saved_;
};

// No old field: nothing made. One built with obstacles besides the folder's (an --env mesh):
// carried into the new folder, where the command with that mesh updates it locally into the
// field built anew.
TEST_F(CheckerTest, SceneUpdateCarriesAFieldOfOtherObstaclesForTheNextCommand) {
  std::mt19937 rng(8);
  const auto& tmp = tmp_;
  const Cell before = workcell(rng);
  Cell after = before;
  for (auto& v : after.occluders[1].mesh.vertices) v += Vector3d(0.0, 0.06, 0.0);
  write(tmp.path() / "old", before);
  EXPECT_EQ(scene_update(tmp.path() / "old", tmp.path() / "new", after).how,
            FieldReport::How::none);
  EXPECT_FALSE(std::filesystem::exists(scene_field_file(tmp.path() / "new")));
  EXPECT_NE(to_text({}).find("none yet"), std::string::npos);

  const auto extra = box("fixture", {0.0, 0.0, 0.5}, {0.1, 0.1, 0.6});
  auto with_extra = [&](const std::filesystem::path& dir) {
    auto env = environment_of({}, dir);
    env.meshes.push_back(extra);
    return env;
  };
  FieldReport report;
  (void)checker(with_extra(tmp.path() / "old"), tmp.path() / "old", report);
  EXPECT_EQ(report.how, FieldReport::How::built);
  report = scene_update(tmp.path() / "old", tmp.path() / "new2", after);
  EXPECT_EQ(report.how, FieldReport::How::carried);
  EXPECT_NE(to_text(report).find("carried over"), std::string::npos);
  ASSERT_TRUE(std::filesystem::exists(scene_field_file(tmp.path() / "new2")));
  const auto env = with_extra(tmp.path() / "new2");
  const auto c = checker(env, tmp.path() / "new2", report);
  EXPECT_EQ(report.how, FieldReport::How::updated);
  EXPECT_TRUE(c.field_reused());
  const DistanceField anew(field_obstacles(env), kOptions);
  ASSERT_NE(c.field(), nullptr);
  EXPECT_TRUE(bytes_of(*c.field()) == bytes_of(anew));
  const auto saved = read_scene_field(tmp.path() / "new2");
  ASSERT_NE(saved, nullptr);
  EXPECT_TRUE(bytes_of(*saved) == bytes_of(anew));
}

// FNV-1a, as the field file's checksum.
std::uint64_t fnv(const std::string& s) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

// The commands' checker on a scene folder: a fresh field is reused; a stale one (the folder's
// scene changed) is updated locally into the field built anew, which the checker then uses
// (its obstacles are the checker's own) and which replaces the file; a damaged file or one of
// the previous format version (intact, its checksum right) is never used: built anew.
TEST_F(CheckerTest, ReusesUpdatesOrRebuildsNeverUsesAStaleOrDamagedField) {
  const auto& tmp = tmp_;
  std::mt19937 rng(11);
  const auto dir = tmp.path() / "scene";
  Cell cell = workcell(rng);
  write(dir, cell);
  auto checker_of = [&](FieldReport& report) {
    return checker(environment_of({}, dir), dir, report);
  };
  auto file_is_anew = [&] {
    const auto field = read_scene_field(dir);
    return field && bytes_of(*field) == bytes_of(built_anew(dir));
  };
  FieldReport report;
  {
    const auto checker = checker_of(report);
    EXPECT_EQ(report.how, FieldReport::How::built);
    EXPECT_FALSE(checker.field_reused());
    EXPECT_TRUE(file_is_anew());
  }
  {
    const auto checker = checker_of(report);
    EXPECT_EQ(report.how, FieldReport::How::reused);
    EXPECT_TRUE(checker.field_reused());
  }
  // The scene changes under the cached field (the folder rewritten, the file put back).
  const std::string old_file = test::slurp(scene_field_file(dir));
  for (auto& v : cell.occluders[2].mesh.vertices) v += Vector3d(-0.05, 0.04, 0.0);
  cell.voxels.emplace_back(-0.3, 0.25, 0.5);
  write(dir, cell);
  EXPECT_FALSE(std::filesystem::exists(scene_field_file(dir)));  // the folder was replaced
  std::ofstream(scene_field_file(dir), std::ios::binary) << old_file;
  {
    const auto checker = checker_of(report);
    EXPECT_EQ(report.how, FieldReport::How::updated);
    EXPECT_TRUE(checker.field_reused());  // the updated field is of the checker's obstacles
    ASSERT_NE(checker.field(), nullptr);
    EXPECT_TRUE(bytes_of(*checker.field()) == bytes_of(built_anew(dir)));
    EXPECT_TRUE(file_is_anew());
  }
  // A damaged file (a flipped byte among the cells): not read, built anew, replaced.
  std::string bytes = test::slurp(scene_field_file(dir));
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);
  std::ofstream(scene_field_file(dir), std::ios::binary | std::ios::trunc) << bytes;
  EXPECT_EQ(read_scene_field(dir), nullptr);
  {
    const auto checker = checker_of(report);
    EXPECT_EQ(report.how, FieldReport::How::built);
    EXPECT_TRUE(file_is_anew());
  }
  // A truncated one neither.
  std::ofstream(scene_field_file(dir), std::ios::binary | std::ios::trunc)
      << test::slurp(scene_field_file(dir)).substr(0, 40);
  EXPECT_EQ(read_scene_field(dir), nullptr);
  // The previous format version (2), intact: refused, built anew.
  {
    (void)checker_of(report);
    std::string v2 = test::slurp(scene_field_file(dir));
    ASSERT_GT(v2.size(), 20u);
    const std::uint32_t version = 2;
    std::memcpy(v2.data() + 8, &version, sizeof version);
    v2.resize(v2.size() - 8);
    const std::uint64_t sum = fnv(v2);
    v2.append(reinterpret_cast<const char*>(&sum), sizeof sum);
    std::ofstream(scene_field_file(dir), std::ios::binary | std::ios::trunc) << v2;
  }
  EXPECT_EQ(read_scene_field(dir), nullptr);
  {
    const auto checker = checker_of(report);
    EXPECT_EQ(report.how, FieldReport::How::built);
    EXPECT_FALSE(checker.field_reused());
    EXPECT_TRUE(file_is_anew());
  }
}

// The parts diff finds exactly what changed: none for the same obstacles in another order, the
// moved mesh's two boxes, and a changed octree chunk.
TEST(FieldCache, PartsDiffFindsTheChanges) {
  const auto a = geometry::make_box({0, 0, 0}, {0.1, 0.1, 0.1});
  const auto b = geometry::make_box({0.5, 0, 0}, {0.6, 0.1, 0.1});
  auto moved = a;
  for (auto& v : moved.vertices) v += Vector3d(0.02, 0, 0);
  const std::vector<Eigen::AlignedBox3d> boxes{{Vector3d(1, 1, 1), Vector3d(1.05, 1.05, 1.05)},
                                               {Vector3d(2, 2, 2), Vector3d(2.05, 2.05, 2.05)}};
  const planning::FieldObstacles before{{&a, &b}, boxes};
  const planning::FieldObstacles reordered{{&b, &a}, {boxes[1], boxes[0]}};
  EXPECT_TRUE(
      DistanceField::changed_boxes(DistanceField::parts(before), DistanceField::parts(reordered))
          .empty());
  const planning::FieldObstacles after{{&moved, &b}, {boxes[0]}};
  const auto changed =
      DistanceField::changed_boxes(DistanceField::parts(before), DistanceField::parts(after));
  ASSERT_EQ(changed.size(), 3u);  // a's old and new boxes, the removed octree chunk
}

}  // namespace
}  // namespace sightline::apps
