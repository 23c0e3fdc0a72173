#include "sightline/planning/distance_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "../support/collision_scenes.hpp"
#include "../support/expect_throws.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::planning {
namespace {

using Eigen::Vector3d;

double exact_distance(const Vector3d& p, const std::vector<geometry::TriangleMesh>& meshes,
                      const std::vector<Eigen::AlignedBox3d>& boxes) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& m : meshes) {
    for (std::size_t f = 0; f < m.triangles.size(); ++f)
      d = std::min(d, test::triangle_distance(p, m.corner(f, 0), m.corner(f, 1), m.corner(f, 2)));
  }
  for (const auto& b : boxes) d = std::min(d, std::sqrt(b.squaredExteriorDistance(p)));
  return d;
}

FieldObstacles obstacles_of(const std::vector<geometry::TriangleMesh>& meshes,
                            const std::vector<Eigen::AlignedBox3d>& boxes) {
  FieldObstacles o;
  for (const auto& m : meshes) o.meshes.push_back(&m);
  o.boxes = boxes;
  return o;
}

// A random scene: boxes as meshes, a slanted triangle fan, and solid boxes (octree leaves).
struct RandomScene {
  std::vector<geometry::TriangleMesh> meshes;
  std::vector<Eigen::AlignedBox3d> boxes;
};

RandomScene random_scene(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.5, 0.5), s(0.02, 0.3);
  RandomScene scene;
  for (int i = 0; i < 3; ++i) {
    const Vector3d lo(u(rng), u(rng), u(rng));
    scene.meshes.push_back(geometry::make_box(lo, lo + Vector3d(s(rng), s(rng), s(rng))));
  }
  geometry::TriangleMesh fan;
  fan.vertices = {Vector3d(u(rng), u(rng), u(rng)), Vector3d(u(rng), u(rng), u(rng)),
                  Vector3d(u(rng), u(rng), u(rng)), Vector3d(u(rng), u(rng), u(rng))};
  fan.triangles = {{0, 1, 2}, {0, 2, 3}};
  scene.meshes.push_back(fan);
  for (int i = 0; i < 20; ++i) {
    const Vector3d lo(u(rng), u(rng), u(rng));
    scene.boxes.emplace_back(lo, lo + Vector3d::Constant(0.04));
  }
  return scene;
}

TEST(DistanceField, LowerBoundNeverExceedsTheExactDistanceAndIsNearIt) {
  std::mt19937 rng(20261215);
  for (const double resolution : {0.05, 0.02}) {
    SCOPED_TRACE(resolution);
    const RandomScene scene = random_scene(rng);
    // Unclamped and clamped (the default): the bound is then within 4 h of min(exact, M).
    const double clamp =
        resolution == 0.05 ? DistanceField::kInfinity : DistanceField::kDefaultMaxDistance;
    const DistanceField field(obstacles_of(scene.meshes, scene.boxes),
                              {.resolution = resolution, .padding = 0.2, .max_distance = clamp});
    const double h = 0.5 * std::sqrt(3.0) * resolution;
    std::uniform_real_distribution<double> u(-1.2, 1.2);  // inside and outside the grid
    int outside = 0;
    for (int i = 0; i < 3000; ++i) {
      const Vector3d p(u(rng), u(rng), u(rng));
      const double exact = exact_distance(p, scene.meshes, scene.boxes);
      const double lb = field.lower_bound(p);
      ASSERT_LE(lb, exact + 1e-12) << p.transpose();
      outside += field.grid_box().contains(p) ? 0 : 1;
      // Inside the grid the bound is within 4 h of the truth (header comment).
      if (field.grid_box().contains(p)) {
        EXPECT_GE(lb, std::min(exact, clamp) - 4 * h - 1e-6) << p.transpose();
      }
    }
    EXPECT_GT(outside, 100);
  }
}

TEST(DistanceField, PointsOnTheObstaclesHaveZeroBound) {
  const auto box = geometry::make_box({0, 0, 0}, {0.3, 0.2, 0.1});
  const DistanceField field(obstacles_of({box}, {}), {});
  EXPECT_EQ(field.lower_bound({0.15, 0.1, 0.1}), 0.0);
  EXPECT_EQ(field.lower_bound({0.0, 0.0, 0.0}), 0.0);
  // Far outside the grid: the distance to the obstacles' bounding box.
  EXPECT_DOUBLE_EQ(field.lower_bound({3.3, 0.1, 0.05}), 3.0);
  EXPECT_TRUE(std::isinf(DistanceField(obstacles_of({}, {}), {}).lower_bound({0, 0, 0})));
}

TEST(DistanceField, BadOptionsAreRefusedBeforeAnyWork) {
  const std::vector<geometry::TriangleMesh> box{geometry::make_box({0, 0, 0}, {1, 1, 1})};
  const auto o = obstacles_of(box, {});  // points into `box`
  for (const double r : {0.0, -0.01, std::numeric_limits<double>::quiet_NaN(),
                         std::numeric_limits<double>::infinity()}) {
    EXPECT_THROWS_MESSAGE(DistanceField(o, {.resolution = r}), InputError, "resolution");
  }
  EXPECT_THROWS_MESSAGE(
      DistanceField(o, {.resolution = 0.02, .padding = std::numeric_limits<double>::quiet_NaN()}),
      InputError, "padding");
  // 1e-6 m cells over a 1 m box: about 1e18 cells, refused with the size before allocating.
  EXPECT_THROWS_MESSAGE(DistanceField(o, {.resolution = 1e-6}), InputError, "MiB");
  EXPECT_THROWS_MESSAGE(DistanceField(o, {.resolution = 0.01, .padding = 0, .max_bytes = 1 << 20}),
                        InputError, "more than the limit of 1 MiB");
  EXPECT_NO_THROW(DistanceField(o, {.resolution = 0.05, .padding = 0, .max_bytes = 1 << 20}));
}

TEST(DistanceField, RoundTripAndStaleOrDamagedFilesAreRefused) {
  std::mt19937 rng(7);
  const RandomScene scene = random_scene(rng);
  const auto obstacles = obstacles_of(scene.meshes, scene.boxes);
  const DistanceField::Options options{.resolution = 0.04};
  const DistanceField field(obstacles, options);
  EXPECT_EQ(field.fingerprint(), DistanceField::fingerprint(obstacles, options));
  std::stringstream file;
  field.write(file);
  const std::string bytes = file.str();
  {
    std::istringstream in(bytes);
    const auto back = DistanceField::read(in, "f.sldf", field.fingerprint());
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < 200; ++i) {
      const Vector3d p(u(rng), u(rng), u(rng));
      EXPECT_EQ(back.lower_bound(p), field.lower_bound(p));
    }
  }
  // A moved obstacle or other options: another fingerprint, and the old file is stale.
  auto moved = scene;
  moved.boxes[0].translate(Vector3d(0.01, 0, 0));
  const auto stale = DistanceField::fingerprint(obstacles_of(moved.meshes, moved.boxes), options);
  EXPECT_NE(stale, field.fingerprint());
  EXPECT_NE(DistanceField::fingerprint(obstacles, {.resolution = 0.05}), field.fingerprint());
  {
    std::istringstream in(bytes);
    EXPECT_THROWS_MESSAGE((void)DistanceField::read(in, "f.sldf", stale), InputError, "stale");
  }
  {
    std::string damaged = bytes;
    damaged[damaged.size() / 2] = static_cast<char>(damaged[damaged.size() / 2] ^ 0x10);
    std::istringstream in(damaged);
    EXPECT_THROWS_MESSAGE((void)DistanceField::read(in, "f.sldf", field.fingerprint()), InputError,
                          "checksum");
  }
  {
    std::istringstream in(bytes.substr(0, bytes.size() - 9));
    EXPECT_THROWS_MESSAGE((void)DistanceField::read(in, "f.sldf", field.fingerprint()), InputError,
                          "f.sldf");
  }
}

}  // namespace
}  // namespace sightline::planning

namespace sightline::planning {
namespace {

std::string bytes_of(const DistanceField& field) {
  std::ostringstream out;
  field.write(out);
  return out.str();
}

// Local updates against full rebuilds: random scenes inside a fixed frame (two corner boxes
// that keep the grid), random changes (boxes removed, added, moved; a mesh moved), the changed
// primitives' boxes given; the updated field is the rebuilt one bit for bit. A change whose box
// is left out is caught (the fields differ), and a change that grows the obstacles' bounding box
// falls back to a full build.
TEST(DistanceField, LocalUpdatesEqualFullRebuildsBitForBit) {
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> u(-0.5, 0.45), s(0.02, 0.15);
  const DistanceField::Options options{.resolution = 0.04, .padding = 0.1, .max_distance = 0.2};
  int local = 0, missed_change_caught = 0;
  for (int trial = 0; trial < 12; ++trial) {
    SCOPED_TRACE(trial);
    RandomScene scene = random_scene(rng);
    scene.boxes.emplace_back(Vector3d::Constant(-0.7), Vector3d::Constant(-0.68));
    scene.boxes.emplace_back(Vector3d::Constant(0.68), Vector3d::Constant(0.7));
    const DistanceField before(obstacles_of(scene.meshes, scene.boxes), options);
    std::vector<Eigen::AlignedBox3d> changed;
    RandomScene after = scene;
    // Remove one box, move another, add one; every third trial also move a mesh.
    changed.push_back(after.boxes[0]);
    after.boxes.erase(after.boxes.begin());
    changed.push_back(after.boxes[1]);
    after.boxes[1].translate(Vector3d(s(rng), -s(rng), s(rng)) * 0.5);
    changed.push_back(after.boxes[1]);
    const Vector3d lo(u(rng), u(rng), u(rng));
    after.boxes.emplace_back(lo, lo + Vector3d(s(rng), s(rng), s(rng)));
    changed.push_back(after.boxes.back());
    if (trial % 3 == 0) {
      auto& mesh = after.meshes[1];
      Eigen::AlignedBox3d was;
      for (const auto& v : mesh.vertices) was.extend(v);
      changed.push_back(was);
      for (auto& v : mesh.vertices) v += Vector3d(0.03, 0.02, -0.01);
      Eigen::AlignedBox3d now;
      for (const auto& v : mesh.vertices) now.extend(v);
      changed.push_back(now);
    }
    const auto now = obstacles_of(after.meshes, after.boxes);
    DistanceField::UpdateStats stats;
    const DistanceField updated = before.updated(now, changed, options, &stats);
    const DistanceField rebuilt(now, options);
    local += stats.local ? 1 : 0;
    EXPECT_EQ(updated.fingerprint(), rebuilt.fingerprint());
    EXPECT_TRUE(bytes_of(updated) == bytes_of(rebuilt));
    // Leaving out the added box: the update cannot know, and the fields differ.
    std::vector<Eigen::AlignedBox3d> partial(changed.begin(), changed.begin() + 3);
    missed_change_caught +=
        bytes_of(before.updated(now, partial, options)) != bytes_of(rebuilt) ? 1 : 0;
  }
  // The others: the changes' windows cover more cells than the grid (a 1.6 m grid, 0.2 m clamp),
  // so a full build is the cheaper, and is made instead.
  EXPECT_GE(local, 10);
  EXPECT_GE(missed_change_caught, 11);
  // A box beyond the frame grows the grid (updated into the larger grid, or built anew when
  // that is the less work): still the rebuilt field.
  RandomScene scene = random_scene(rng);
  const DistanceField before(obstacles_of(scene.meshes, scene.boxes), options);
  scene.boxes.emplace_back(Vector3d::Constant(0.9), Vector3d::Constant(0.95));
  DistanceField::UpdateStats stats;
  const auto grown = before.updated(obstacles_of(scene.meshes, scene.boxes), {scene.boxes.back()},
                                    options, &stats);
  EXPECT_TRUE(bytes_of(grown) ==
              bytes_of(DistanceField(obstacles_of(scene.meshes, scene.boxes), options)));
  // An unclamped field cannot be updated locally either.
  const DistanceField::Options unclamped_options{.resolution = 0.04,
                                                 .max_distance = DistanceField::kInfinity};
  const DistanceField unclamped(obstacles_of(scene.meshes, scene.boxes), unclamped_options);
  (void)unclamped.updated(obstacles_of(scene.meshes, scene.boxes), {}, unclamped_options, &stats);
  EXPECT_FALSE(stats.local);
}

TEST(DistanceField, ClampedFieldStaysALowerBoundAndBadMaxDistanceIsRefused) {
  std::mt19937 rng(99);
  const RandomScene scene = random_scene(rng);
  const auto o = obstacles_of(scene.meshes, scene.boxes);
  const DistanceField field(o, {.resolution = 0.04, .max_distance = 0.1});
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 1000; ++i) {
    const Vector3d p(u(rng), u(rng), u(rng));
    ASSERT_LE(field.lower_bound(p), exact_distance(p, scene.meshes, scene.boxes) + 1e-12);
    if (field.grid_box().contains(p)) {
      ASSERT_LE(field.lower_bound(p), 0.1);
    }
  }
  for (const double m : {0.0, 0.01, -1.0, std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_THROWS_MESSAGE(DistanceField(o, {.resolution = 0.04, .max_distance = m}), InputError,
                          "max_distance");
  }
}

}  // namespace
}  // namespace sightline::planning
