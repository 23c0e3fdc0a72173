#include "sightline/perception/scene_change.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "reconstruction_internal.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::perception {
namespace {

using Eigen::Vector3d;

std::vector<Vector3d> surface_samples(const geometry::TriangleMesh& mesh, double spacing) {
  double area = 0.0;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    area +=
        0.5 *
        (mesh.corner(f, 1) - mesh.corner(f, 0)).cross(mesh.corner(f, 2) - mesh.corner(f, 0)).norm();
  }
  constexpr double kMaxSamples = 3000.0;
  spacing = std::max(spacing, std::sqrt(2.0 * area / kMaxSamples));
  std::vector<Vector3d> out(mesh.vertices.begin(), mesh.vertices.end());
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Vector3d a = mesh.corner(f, 0), b = mesh.corner(f, 1), c = mesh.corner(f, 2);
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; i + j <= n; ++j) {
        if ((i == 0 && j == 0) || (i == n) || (j == n)) continue;  // corners are in already
        const double u = static_cast<double>(i) / n, v = static_cast<double>(j) / n;
        out.push_back(a + u * (b - a) + v * (c - a));
      }
    }
  }
  return out;
}

double mean_nearest(const std::vector<Vector3d>& from, const std::vector<Vector3d>& to) {
  double sum = 0.0;
  for (const auto& p : from) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& q : to) best = std::min(best, (p - q).squaredNorm());
    sum += std::sqrt(best);
  }
  return from.empty() ? 0.0 : sum / static_cast<double>(from.size());
}

struct Descriptor {
  Vector3d centroid;
  Vector3d extents;  // ascending
  Eigen::AlignedBox3d box;
};

Descriptor describe(const geometry::TriangleMesh& mesh, double spacing) {
  const auto samples = surface_samples(mesh, spacing);
  const auto frame = internal::principal_frame(samples);
  return {frame.mean, frame.extents, geometry::bounding_box(mesh)};
}

bool similar_shape(const Descriptor& a, const Descriptor& b, double tolerance) {
  for (int k = 0; k < 3; ++k) {
    const double scale = std::max({a.extents[k], b.extents[k], 0.02});
    if (std::abs(a.extents[k] - b.extents[k]) > tolerance * scale) return false;
  }
  return true;
}

}  // namespace

double chamfer_distance(const geometry::TriangleMesh& a, const geometry::TriangleMesh& b,
                        double spacing) {
  const auto sa = surface_samples(a, spacing);
  const auto sb = surface_samples(b, spacing);
  return 0.5 * (mean_nearest(sa, sb) + mean_nearest(sb, sa));
}

SceneChange compare_objects(const std::vector<geometry::Occluder>& before,
                            const std::vector<geometry::Occluder>& after,
                            const SceneChangeOptions& options) {
  if (!(options.same_place > 0.0) || !(options.sample_spacing > 0.0) ||
      !(options.max_move >= 0.0) || !(options.extent_tolerance >= 0.0)) {
    throw InputError("scene change options: thresholds must be positive");
  }
  std::vector<Descriptor> old_d, new_d;
  for (const auto& o : before) old_d.push_back(describe(o.mesh, options.sample_spacing));
  for (const auto& o : after) new_d.push_back(describe(o.mesh, options.sample_spacing));

  struct Pair {
    std::size_t i, j;
    double score;
  };
  std::vector<Pair> same, moved;
  for (std::size_t i = 0; i < before.size(); ++i) {
    for (std::size_t j = 0; j < after.size(); ++j) {
      const double shift = (old_d[i].centroid - new_d[j].centroid).norm();
      const bool shapes = similar_shape(old_d[i], new_d[j], options.extent_tolerance);
      // Only nearby or equally shaped candidates are worth a Chamfer distance.
      const double reach = old_d[i].box.sizes().norm() + new_d[j].box.sizes().norm();
      if (shift > reach && !(shapes && shift <= options.max_move)) continue;
      if (shift <= reach) {
        const double d = chamfer_distance(before[i].mesh, after[j].mesh, options.sample_spacing);
        if (d < options.same_place) {
          same.push_back({i, j, d});
          continue;
        }
      }
      if (shapes && shift <= options.max_move) moved.push_back({i, j, shift});
    }
  }
  auto by_score = [](const Pair& a, const Pair& b) {
    return a.score < b.score || (a.score == b.score && a.i < b.i);
  };
  std::sort(same.begin(), same.end(), by_score);
  std::sort(moved.begin(), moved.end(), by_score);
  std::vector<bool> old_used(before.size(), false), new_used(after.size(), false);
  SceneChange change;
  for (const auto& p : same) {
    if (old_used[p.i] || new_used[p.j]) continue;
    old_used[p.i] = new_used[p.j] = true;
    change.unchanged.push_back(before[p.i].id);
    change.unchanged_new_index.push_back(p.j);
  }
  for (const auto& p : moved) {
    if (old_used[p.i] || new_used[p.j]) continue;
    old_used[p.i] = new_used[p.j] = true;
    change.moved.push_back({before[p.i].id, p.j, new_d[p.j].centroid - old_d[p.i].centroid});
  }
  for (std::size_t i = 0; i < before.size(); ++i) {
    if (!old_used[i]) change.removed.push_back(before[i].id);
  }
  for (std::size_t j = 0; j < after.size(); ++j) {
    if (!new_used[j]) change.added.push_back(j);
  }
  return change;
}

namespace {

// Occupancy of p in a tree: +1 occupied, 0 free, -1 unknown.
int state(const octomap::OcTree& tree, const octomap::point3d& p) {
  const octomap::OcTreeNode* node = tree.search(p);
  if (node == nullptr) return -1;
  return tree.isNodeOccupied(node) ? 1 : 0;
}

struct ChangedVoxel {
  Eigen::AlignedBox3d box;
};

void collect(const octomap::OcTree& from, const octomap::OcTree& other, bool unknown_counts,
             std::vector<ChangedVoxel>& out) {
  for (auto it = from.begin_leafs(), end = from.end_leafs(); it != end; ++it) {
    if (!from.isNodeOccupied(*it)) continue;
    const int s = state(other, it.getCoordinate());
    if (s == 1 || (s == -1 && !unknown_counts)) continue;
    const double h = 0.5 * it.getSize();
    const Vector3d c(it.getX(), it.getY(), it.getZ());
    out.push_back({Eigen::AlignedBox3d(c - Vector3d::Constant(h), c + Vector3d::Constant(h))});
  }
}

}  // namespace

void compare_octrees(const octomap::OcTree& before, const octomap::OcTree& after,
                     const SceneChangeOptions& options, SceneChange& change) {
  std::vector<ChangedVoxel> voxels;
  collect(after, before, /*unknown_counts=*/true, voxels);   // newly occupied
  collect(before, after, /*unknown_counts=*/false, voxels);  // seen free now
  change.changed_voxels = voxels.size();
  // Union-find over voxels whose boxes come within the merge distance (grid hashing).
  std::vector<std::size_t> parent(voxels.size());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  const double cell = std::max(options.region_merge_distance, 1e-3);
  struct Key {
    long x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      return static_cast<std::size_t>(k.x * 73856093L ^ k.y * 19349663L ^ k.z * 83492791L);
    }
  };
  std::unordered_map<Key, std::vector<std::size_t>, KeyHash> grid;
  auto key_of = [&](const Vector3d& p) {
    return Key{static_cast<long>(std::floor(p.x() / cell)),
               static_cast<long>(std::floor(p.y() / cell)),
               static_cast<long>(std::floor(p.z() / cell))};
  };
  for (std::size_t v = 0; v < voxels.size(); ++v) grid[key_of(voxels[v].box.center())].push_back(v);
  for (std::size_t v = 0; v < voxels.size(); ++v) {
    const Key k = key_of(voxels[v].box.center());
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find({k.x + dx, k.y + dy, k.z + dz});
          if (it == grid.end()) continue;
          for (const std::size_t w : it->second) {
            if (w <= v ||
                voxels[v].box.exteriorDistance(voxels[w].box) > options.region_merge_distance)
              continue;
            parent[find(w)] = find(v);
          }
        }
  }
  std::unordered_map<std::size_t, std::pair<Eigen::AlignedBox3d, std::size_t>> regions;
  for (std::size_t v = 0; v < voxels.size(); ++v) {
    auto& r = regions[find(v)];
    r.first.extend(voxels[v].box);
    ++r.second;
  }
  std::vector<std::pair<std::size_t, Eigen::AlignedBox3d>> ordered;
  for (const auto& [root, r] : regions) {
    if (r.second >= options.min_region_voxels) ordered.emplace_back(root, r.first);
  }
  std::sort(ordered.begin(), ordered.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [root, box] : ordered) change.changed_regions_W.push_back(box);
}

}  // namespace sightline::perception
