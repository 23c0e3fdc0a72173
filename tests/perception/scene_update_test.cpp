// update_scene on constructed scenes (no scans): boxes on a coarse grid, each kept, nudged
// (unchanged), moved or removed, new ones added, the rebuild shuffled; the ids, meshes and
// methods of the result against a brute-force expectation from the construction.
#include "sightline/perception/scene_update.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::perception {
namespace {

using Eigen::Vector3d;

constexpr double kSpacing = 3.0;  // grid cells, far beyond SceneChangeOptions::max_move

geometry::TriangleMesh shifted(const geometry::TriangleMesh& mesh, const Vector3d& by) {
  return geometry::transformed(mesh, Eigen::Isometry3d(Eigen::Translation3d(by)));
}

bool same_mesh(const geometry::TriangleMesh& a, const geometry::TriangleMesh& b) {
  return a.vertices == b.vertices && a.triangles == b.triangles;
}

enum class Fate { unchanged, moved, removed };

// One constructed update and what it must give.
struct Case {
  SceneBefore before;
  BuiltScene rebuilt;
  // Per occluder of the rebuild (in order, obstacles skipped): the old index it is, or none.
  std::vector<std::optional<std::size_t>> old_index;
  std::vector<Fate> fate;  // per old occluder
};

Case make_case(std::uint32_t seed, const std::string& prefix) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> size(0.1, 0.4), shift(0.25, 0.6), unit(-1.0, 1.0);
  std::uniform_int_distribution<int> count(0, 6), fate(0, 2);
  Case c;
  std::size_t cell = 0;
  auto box_at = [&](std::size_t k) {
    const Vector3d lo(kSpacing * static_cast<double>(k), 0.0, 0.0);
    return geometry::make_box(lo, lo + Vector3d(size(rng), size(rng), size(rng)));
  };
  const char* methods[] = {"hull", "slab", "voxels"};
  struct Fresh {
    BuiltObject object;
    std::optional<std::size_t> old_index;
  };
  std::vector<Fresh> fresh;
  const int n_old = count(rng);
  for (int i = 0; i < n_old; ++i) {
    // Ids as a build gives them, with gaps, so that fresh ids must skip the ones still used.
    const std::string id = prefix + std::to_string(2 * i);
    const auto mesh = box_at(cell++);
    c.before.occluders.push_back({id, mesh});
    if (i % 3 != 1) c.before.methods[id] = methods[i % 3];  // some ids have no method
    const auto f = static_cast<Fate>(fate(rng));
    c.fate.push_back(f);
    BuiltObject o;
    o.method = methods[(i + 1) % 3];
    o.occluder.id = "rebuilt_" + std::to_string(i);  // a build's id, to be replaced
    if (f == Fate::unchanged) {
      o.occluder.mesh = shifted(mesh, Vector3d(0.002, -0.001, 0.0));  // sensor noise
    } else if (f == Fate::moved) {
      const Vector3d d = Vector3d(unit(rng), unit(rng), 0.0).normalized() * shift(rng);
      o.occluder.mesh = shifted(mesh, d);
    } else {
      continue;
    }
    fresh.push_back({o, static_cast<std::size_t>(i)});
  }
  for (int a = 0, n = count(rng); a < n; ++a) {
    BuiltObject o;
    o.method = methods[a % 3];
    o.occluder = {"rebuilt_new_" + std::to_string(a), box_at(cell++)};
    fresh.push_back({o, std::nullopt});
  }
  std::shuffle(fresh.begin(), fresh.end(), rng);
  // Obstacles interleaved; one holds an id a fresh occluder would otherwise get.
  std::vector<BuiltObject> obstacles(2);
  obstacles[0].occluder = {"plane_0", geometry::make_box({-5, -5, -1}, {5, 5, -0.9})};
  obstacles[0].method = "plane";
  obstacles[1].occluder = {prefix + "1", box_at(cell++)};
  obstacles[1].method = "hull";
  for (auto& o : obstacles) o.occludes = false;
  for (std::size_t k = 0; k < fresh.size(); ++k) {
    if (k == 1) c.rebuilt.objects.push_back(obstacles[0]);
    c.rebuilt.objects.push_back(fresh[k].object);
    c.old_index.push_back(fresh[k].old_index);
  }
  if (fresh.size() <= 1) c.rebuilt.objects.push_back(obstacles[0]);
  c.rebuilt.objects.push_back(obstacles[1]);
  return c;
}

void check(const Case& c, const SceneUpdateOptions& options) {
  const UpdatedScene u = update_scene(c.before, c.rebuilt, options);
  const std::string& prefix = options.build.id_prefix;

  // The expectation, by brute force from the construction.
  std::map<std::string, geometry::TriangleMesh> mesh_of;
  std::map<std::string, std::string> method_of;
  std::vector<std::string> unchanged, moved, removed, added;
  std::set<std::string> used;
  for (const auto& o : c.before.occluders) used.insert(o.id);
  for (const auto& o : c.rebuilt.objects) {
    if (!o.occludes) used.insert(o.occluder.id);
  }
  std::size_t fresh_k = 0;
  for (const auto& o : c.rebuilt.objects) {
    if (!o.occludes) {
      method_of[o.occluder.id] = o.method;
      continue;
    }
    const auto old = c.old_index[fresh_k++];
    if (old && c.fate[*old] == Fate::unchanged) {
      const auto& before = c.before.occluders[*old];
      mesh_of[before.id] = before.mesh;  // the old mesh, not the noisy new one
      if (c.before.methods.contains(before.id))
        method_of[before.id] = c.before.methods.at(before.id);
      unchanged.push_back(before.id);
    } else if (old) {
      const auto& id = c.before.occluders[*old].id;
      mesh_of[id] = o.occluder.mesh;
      method_of[id] = o.method;
      moved.push_back(id);
    } else {
      std::string id;
      for (std::size_t n = 0; id.empty() || used.contains(id); ++n) id = prefix + std::to_string(n);
      used.insert(id);
      mesh_of[id] = o.occluder.mesh;
      method_of[id] = o.method;
      added.push_back(id);
    }
  }
  for (std::size_t i = 0; i < c.before.occluders.size(); ++i) {
    if (c.fate[i] == Fate::removed) removed.push_back(c.before.occluders[i].id);
  }

  auto sorted = [](std::vector<std::string> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  EXPECT_EQ(u.added_ids, added);  // in the rebuild's order
  ASSERT_EQ(u.change.added.size(), added.size());
  EXPECT_EQ(sorted(u.change.unchanged), sorted(unchanged));
  std::vector<std::string> moved_ids;
  for (const auto& m : u.change.moved) moved_ids.push_back(m.id);
  EXPECT_EQ(sorted(moved_ids), sorted(moved));
  EXPECT_EQ(u.change.removed, removed);  // in the old order

  // Occluders: unchanged, then moved, then added, each with the expected mesh.
  std::vector<std::string> order = u.change.unchanged;
  order.insert(order.end(), moved_ids.begin(), moved_ids.end());
  order.insert(order.end(), added.begin(), added.end());
  ASSERT_EQ(u.occluders.size(), order.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    EXPECT_EQ(u.occluders[k].id, order[k]);
    EXPECT_TRUE(same_mesh(u.occluders[k].mesh, mesh_of.at(order[k]))) << order[k];
  }
  ASSERT_EQ(u.obstacles.size(), 2u);
  EXPECT_EQ(u.obstacles[0].id, "plane_0");
  EXPECT_EQ(u.obstacles[1].id, prefix + "1");
  EXPECT_EQ(u.methods, method_of);
  EXPECT_EQ(u.rebuilt.objects.size(), c.rebuilt.objects.size());
  EXPECT_EQ(u.change.changed_regions_W.size(), 0u);  // no octree before
}

TEST(UpdateScene, IdsKeptMovedAddedRemovedAsBruteForceSays) {
  SceneUpdateOptions options;
  options.change.sample_spacing = 0.05;  // boxes of 10-40 cm
  for (std::uint32_t seed = 1; seed <= 25; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    check(make_case(seed, options.build.id_prefix), options);
  }
  options.build.id_prefix = "panel-";
  for (std::uint32_t seed = 100; seed <= 105; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    check(make_case(seed, options.build.id_prefix), options);
  }
}

TEST(UpdateScene, EveryFateAtOnce) {
  // Three old boxes: object_0 stays, object_2 moves 30 cm, object_4 goes; one box is new. The
  // obstacle holds object_1, so the new box is object_3.
  Case c;
  for (int i = 0; i < 3; ++i) {
    const Vector3d lo(kSpacing * i, 0, 0);
    c.before.occluders.push_back(
        {"object_" + std::to_string(2 * i), geometry::make_box(lo, lo + Vector3d(0.2, 0.3, 0.4))});
  }
  c.before.methods = {{"object_0", "slab"}, {"object_4", "hull"}};
  c.fate = {Fate::unchanged, Fate::moved, Fate::removed};
  const auto new_box = geometry::make_box({9, 0, 0}, {9.1, 0.1, 0.1});
  auto object = [](std::string id, geometry::TriangleMesh mesh, std::string method, bool occludes) {
    BuiltObject o;
    o.occluder = {std::move(id), std::move(mesh)};
    o.method = std::move(method);
    o.occludes = occludes;
    return o;
  };
  c.rebuilt.objects = {
      object("object_0", new_box, "voxels", true),
      object("object_1", shifted(c.before.occluders[1].mesh, {0.3, 0, 0}), "hull", true),
      object("object_1", geometry::make_box({-5, -5, -1}, {5, 5, -0.9}), "plane", false),
      object("object_2", c.before.occluders[0].mesh, "hull", true),
  };
  SceneUpdateOptions options;
  options.change.sample_spacing = 0.05;
  const UpdatedScene u = update_scene(c.before, std::move(c.rebuilt), options);
  EXPECT_EQ(u.change.unchanged, std::vector<std::string>{"object_0"});
  ASSERT_EQ(u.change.moved.size(), 1u);
  EXPECT_EQ(u.change.moved[0].id, "object_2");
  EXPECT_TRUE(u.change.moved[0].displacement_W.isApprox(Vector3d(0.3, 0, 0), 1e-9));
  EXPECT_EQ(u.change.removed, std::vector<std::string>{"object_4"});
  EXPECT_EQ(u.added_ids, std::vector<std::string>{"object_3"});
  ASSERT_EQ(u.occluders.size(), 3u);
  EXPECT_EQ(u.occluders[0].id, "object_0");
  EXPECT_EQ(u.occluders[1].id, "object_2");
  EXPECT_EQ(u.occluders[2].id, "object_3");
  EXPECT_TRUE(same_mesh(u.occluders[2].mesh, new_box));
  const std::map<std::string, std::string> methods{
      {"object_0", "slab"}, {"object_1", "plane"}, {"object_2", "hull"}, {"object_3", "voxels"}};
  EXPECT_EQ(u.methods, methods);
}

}  // namespace
}  // namespace sightline::perception
