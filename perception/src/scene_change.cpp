#include "sightline/perception/scene_change.hpp"

#include <octomap/OcTree.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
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

// Points in a kd-tree (PCL's FLANN one, in float); distances are recomputed in double from the
// indices it returns, so identical samples are exactly 0 apart.
class SampleTree {
 public:
  explicit SampleTree(const std::vector<Vector3d>& points) : points_(&points) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->reserve(points.size());
    for (const auto& p : points) {
      cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                     static_cast<float>(p.z())));
    }
    if (!cloud->empty()) kd_.setInputCloud(cloud);
  }
  [[nodiscard]] bool empty() const { return points_->empty(); }
  [[nodiscard]] double nearest(const Vector3d& p) const {
    if (points_->empty()) return std::numeric_limits<double>::infinity();
    pcl::Indices index(1);
    std::vector<float> d2(1);
    kd_.nearestKSearch(to_pcl(p), 1, index, d2);
    return (p - (*points_)[static_cast<std::size_t>(index[0])]).norm();
  }
  /// Indices of the points within `radius` of p.
  void within(const Vector3d& p, double radius, pcl::Indices& out) const {
    out.clear();
    if (points_->empty()) return;
    std::vector<float> d2;
    kd_.radiusSearch(to_pcl(p), static_cast<float>(radius), out, d2);
  }

 private:
  static pcl::PointXYZ to_pcl(const Vector3d& p) {
    return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
  }
  const std::vector<Vector3d>* points_;
  pcl::KdTreeFLANN<pcl::PointXYZ> kd_;
};

double mean_nearest(const std::vector<Vector3d>& from, const SampleTree& to) {
  double sum = 0.0;
  for (const auto& p : from) sum += to.nearest(p);
  return from.empty() ? 0.0 : sum / static_cast<double>(from.size());
}

struct Described {
  std::vector<Vector3d> samples;
  std::unique_ptr<SampleTree> tree;
  Vector3d centroid;
  Vector3d extents;  // ascending
  Eigen::AlignedBox3d box;
};

std::vector<Described> describe_all(const std::vector<geometry::Occluder>& objects,
                                    double spacing) {
  std::vector<Described> out(objects.size());
  for (std::size_t i = 0; i < objects.size(); ++i) {
    auto& d = out[i];
    d.samples = surface_samples(objects[i].mesh, spacing);
    d.tree = std::make_unique<SampleTree>(d.samples);
    const auto frame = internal::principal_frame(d.samples);
    d.centroid = frame.mean;
    d.extents = frame.extents;
    d.box = geometry::bounding_box(objects[i].mesh);
  }
  return out;
}

bool similar_shape(const Described& a, const Described& b, double tolerance) {
  for (int k = 0; k < 3; ++k) {
    const double scale = std::max({a.extents[k], b.extents[k], 0.02});
    if (std::abs(a.extents[k] - b.extents[k]) > tolerance * scale) return false;
  }
  return true;
}

void check_options(const SceneChangeOptions& o) {
  if (!(o.same_place > 0.0) || !(o.sample_spacing > 0.0) || !(o.max_move >= 0.0) ||
      !(o.extent_tolerance >= 0.0) || !(o.region_merge_distance >= 0.0) ||
      !(o.touch_distance >= 0.0) || o.occupancy_tolerance_voxels < 0 ||
      o.occupancy_tolerance_voxels > 3 || !(o.observed_fraction >= 0.0) ||
      !(o.observed_fraction <= 1.0) || !(o.min_changed_fraction >= 0.0) ||
      !(o.min_changed_fraction <= 1.0)) {
    throw InputError(
        "scene change options: thresholds must be positive, the occupancy tolerance 0-3 voxels, "
        "the observed and changed fractions in [0, 1]");
  }
}

SceneChange match(const std::vector<geometry::Occluder>& before,
                  const std::vector<geometry::Occluder>& after, const std::vector<Described>& old_d,
                  const std::vector<Described>& new_d, const std::vector<std::size_t>& old_set,
                  const std::vector<std::size_t>& new_set, const SceneChangeOptions& options) {
  struct Pair {
    std::size_t i, j;
    double score;
  };
  std::vector<Pair> same, moved;
  // Candidate pairs from a kd-tree of the new centroids: a pair farther apart than both reaches
  // (the boxes' diagonals for "same place", max_move for "moved") cannot match.
  std::vector<Vector3d> centroids;
  double largest_new = 0.0;
  for (const std::size_t j : new_set) {
    centroids.push_back(new_d[j].centroid);
    largest_new = std::max(largest_new, new_d[j].box.sizes().norm());
  }
  const SampleTree centroid_tree(centroids);
  pcl::Indices near;
  for (const std::size_t i : old_set) {
    const double reach_old = old_d[i].box.sizes().norm();
    centroid_tree.within(old_d[i].centroid, std::max(options.max_move, reach_old + largest_new),
                         near);
    std::sort(near.begin(), near.end());
    for (const pcl::index_t k : near) {
      const std::size_t j = new_set[static_cast<std::size_t>(k)];
      const double shift = (old_d[i].centroid - new_d[j].centroid).norm();
      const bool shapes = similar_shape(old_d[i], new_d[j], options.extent_tolerance);
      const double reach = reach_old + new_d[j].box.sizes().norm();
      if (shift <= reach) {
        const double d = 0.5 * (mean_nearest(old_d[i].samples, *new_d[j].tree) +
                                mean_nearest(new_d[j].samples, *old_d[i].tree));
        if (d < options.same_place) {
          same.push_back({i, j, d});
          continue;
        }
      }
      if (shapes && shift <= options.max_move) moved.push_back({i, j, shift});
    }
  }
  auto by_score = [](const Pair& a, const Pair& b) {
    return a.score < b.score || (a.score == b.score && (a.i < b.i || (a.i == b.i && a.j < b.j)));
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
  for (const std::size_t i : old_set) {
    if (!old_used[i]) change.removed.push_back(before[i].id);
  }
  for (const std::size_t j : new_set) {
    if (!new_used[j]) change.added.push_back(j);
  }
  return change;
}

std::vector<std::size_t> all_indices(std::size_t n) {
  std::vector<std::size_t> v(n);
  std::iota(v.begin(), v.end(), std::size_t{0});
  return v;
}

}  // namespace

double chamfer_distance(const geometry::TriangleMesh& a, const geometry::TriangleMesh& b,
                        double spacing) {
  const auto sa = surface_samples(a, spacing);
  const auto sb = surface_samples(b, spacing);
  const SampleTree ta(sa), tb(sb);
  return 0.5 * (mean_nearest(sa, tb) + mean_nearest(sb, ta));
}

SceneChange compare_objects(const std::vector<geometry::Occluder>& before,
                            const std::vector<geometry::Occluder>& after,
                            const SceneChangeOptions& options) {
  check_options(options);
  const auto old_d = describe_all(before, options.sample_spacing);
  const auto new_d = describe_all(after, options.sample_spacing);
  SceneChange change = match(before, after, old_d, new_d, all_indices(before.size()),
                             all_indices(after.size()), options);
  // In the old order, as documented for `removed`.
  return change;
}

namespace {

// Occupancy of p in a tree: +1 occupied, 0 free, -1 unknown.
int state(const octomap::OcTree& tree, const octomap::point3d& p) {
  const octomap::OcTreeNode* node = tree.search(p);
  if (node == nullptr) return -1;
  return tree.isNodeOccupied(node) ? 1 : 0;
}

// Whether `tree` has an occupied voxel within `k` of its voxels of p.
bool occupied_near(const octomap::OcTree& tree, const octomap::point3d& p, int k) {
  const auto r = static_cast<float>(tree.getResolution());
  for (int dx = -k; dx <= k; ++dx)
    for (int dy = -k; dy <= k; ++dy)
      for (int dz = -k; dz <= k; ++dz) {
        if (state(tree, p + octomap::point3d(static_cast<float>(dx) * r, static_cast<float>(dy) * r,
                                             static_cast<float>(dz) * r)) == 1)
          return true;
      }
  return false;
}

// What the other tree says about an occupied voxel of one tree.
enum class Evidence { agrees, changed, unseen };

Evidence evidence(const octomap::OcTree& other, const octomap::point3d& p, int tolerance) {
  const int s = state(other, p);
  if (s == 1) return Evidence::agrees;
  if (occupied_near(other, p, tolerance)) return Evidence::agrees;
  return s == 0 ? Evidence::changed : Evidence::unseen;
}

struct Leaf {
  Vector3d centre;
  double size;
  Evidence evidence;
};

std::vector<Leaf> occupied_leaves(const octomap::OcTree& from, const octomap::OcTree& other,
                                  int tolerance) {
  std::vector<Leaf> out;
  for (auto it = from.begin_leafs(), end = from.end_leafs(); it != end; ++it) {
    if (!from.isNodeOccupied(*it)) continue;
    out.push_back({Vector3d(it.getX(), it.getY(), it.getZ()), it.getSize(),
                   evidence(other, it.getCoordinate(), tolerance)});
  }
  return out;
}

// Clusters boxes closer than `merge` (union-find over a hash grid); returns per box its cluster
// root and the clusters' boxes and sizes.
struct Clusters {
  std::vector<std::size_t> root;
  std::unordered_map<std::size_t, std::pair<Eigen::AlignedBox3d, std::size_t>> regions;
};

Clusters cluster(const std::vector<Eigen::AlignedBox3d>& boxes, double merge) {
  Clusters c;
  std::vector<std::size_t>& parent = c.root;
  parent.resize(boxes.size());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  const double cell = std::max(merge, 1e-3);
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
  for (std::size_t v = 0; v < boxes.size(); ++v) grid[key_of(boxes[v].center())].push_back(v);
  for (std::size_t v = 0; v < boxes.size(); ++v) {
    const Key k = key_of(boxes[v].center());
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find({k.x + dx, k.y + dy, k.z + dz});
          if (it == grid.end()) continue;
          for (const std::size_t w : it->second) {
            if (w <= v || boxes[v].exteriorDistance(boxes[w]) > merge) continue;
            parent[find(w)] = find(v);
          }
        }
  }
  for (std::size_t v = 0; v < boxes.size(); ++v) {
    parent[v] = find(v);
    auto& r = c.regions[parent[v]];
    r.first.extend(boxes[v]);
    ++r.second;
  }
  return c;
}

Eigen::AlignedBox3d box_of(const Leaf& l) {
  const Vector3d h = Vector3d::Constant(0.5 * l.size);
  return {l.centre - h, l.centre + h};
}

// Per object, how many of `leaves` (those flagged in `use`) lie near its samples.
struct Touch {
  std::vector<std::size_t> changed, unseen, all;
};

// All objects' samples in one kd-tree, each labelled with its object.
struct LabelledSamples {
  std::vector<Vector3d> points;
  std::vector<std::size_t> object;
};

LabelledSamples labelled(const std::vector<Described>& d) {
  LabelledSamples s;
  for (std::size_t i = 0; i < d.size(); ++i) {
    s.points.insert(s.points.end(), d[i].samples.begin(), d[i].samples.end());
    s.object.insert(s.object.end(), d[i].samples.size(), i);
  }
  return s;
}

Touch touches(const std::vector<Leaf>& leaves, const std::vector<bool>& kept,
              const std::vector<Described>& objects, const SceneChangeOptions& options) {
  Touch t{std::vector<std::size_t>(objects.size(), 0), std::vector<std::size_t>(objects.size(), 0),
          std::vector<std::size_t>(objects.size(), 0)};
  const LabelledSamples samples = labelled(objects);
  const SampleTree tree(samples.points);
  pcl::Indices near;
  std::vector<std::size_t> hit;
  for (std::size_t l = 0; l < leaves.size(); ++l) {
    const double radius = options.touch_distance + 0.5 * std::sqrt(3.0) * leaves[l].size;
    tree.within(leaves[l].centre, radius, near);
    hit.clear();
    for (const pcl::index_t k : near) hit.push_back(samples.object[static_cast<std::size_t>(k)]);
    std::sort(hit.begin(), hit.end());
    hit.erase(std::unique(hit.begin(), hit.end()), hit.end());
    for (const std::size_t o : hit) {
      ++t.all[o];
      if (leaves[l].evidence == Evidence::changed && kept[l]) ++t.changed[o];
      if (leaves[l].evidence == Evidence::unseen) ++t.unseen[o];
    }
  }
  return t;
}

struct LeafChange {
  std::vector<Leaf> appeared_side, vanished_side;  // occupied leaves of after / before
  std::vector<bool> appeared_kept, vanished_kept;
  OccupancyChange change;
};

LeafChange leaf_change(const octomap::OcTree& before, const octomap::OcTree& after,
                       const SceneChangeOptions& options) {
  check_options(options);
  LeafChange lc;
  lc.appeared_side = occupied_leaves(after, before, options.occupancy_tolerance_voxels);
  lc.vanished_side = occupied_leaves(before, after, options.occupancy_tolerance_voxels);
  std::vector<Eigen::AlignedBox3d> boxes;
  std::vector<std::pair<bool, std::size_t>> source;  // (appeared?, leaf index)
  for (const bool appeared : {true, false}) {
    const auto& leaves = appeared ? lc.appeared_side : lc.vanished_side;
    for (std::size_t l = 0; l < leaves.size(); ++l) {
      if (leaves[l].evidence != Evidence::changed) continue;
      boxes.push_back(box_of(leaves[l]));
      source.emplace_back(appeared, l);
    }
  }
  const Clusters c = cluster(boxes, options.region_merge_distance);
  lc.appeared_kept.assign(lc.appeared_side.size(), false);
  lc.vanished_kept.assign(lc.vanished_side.size(), false);
  auto& out = lc.change;
  out.appeared_voxel = after.getResolution();
  out.vanished_voxel = before.getResolution();
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    if (c.regions.at(c.root[b]).second < options.min_region_voxels) continue;
    const auto [appeared, l] = source[b];
    (appeared ? lc.appeared_kept : lc.vanished_kept)[l] = true;
    (appeared ? out.appeared_W : out.vanished_W)
        .push_back((appeared ? lc.appeared_side : lc.vanished_side)[l].centre);
  }
  // Regions in the order of their first voxel (deterministic).
  std::vector<std::size_t> roots;
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    if (c.root[b] == b && c.regions.at(b).second >= options.min_region_voxels) roots.push_back(b);
  }
  for (const std::size_t r : roots) out.regions_W.push_back(c.regions.at(r).first);
  return lc;
}

}  // namespace

OccupancyChange occupancy_change(const octomap::OcTree& before, const octomap::OcTree& after,
                                 const SceneChangeOptions& options) {
  return leaf_change(before, after, options).change;
}

void compare_octrees(const octomap::OcTree& before, const octomap::OcTree& after,
                     const SceneChangeOptions& options, SceneChange& change) {
  const OccupancyChange o = occupancy_change(before, after, options);
  change.changed_regions_W = o.regions_W;
  change.changed_voxels = o.appeared_W.size() + o.vanished_W.size();
}

SceneChange compare_scenes(const std::vector<geometry::Occluder>& before,
                           const std::vector<geometry::Occluder>& after,
                           const octomap::OcTree& before_tree, const octomap::OcTree& after_tree,
                           const SceneChangeOptions& options) {
  // The two scenes' sides are independent until they are matched: each on a core of its own.
  LeafChange lc;
  std::vector<Described> old_d, new_d;
  tbb::parallel_invoke([&] { lc = leaf_change(before_tree, after_tree, options); },
                       [&] { old_d = describe_all(before, options.sample_spacing); },
                       [&] { new_d = describe_all(after, options.sample_spacing); });
  Touch old_touch, new_touch;
  tbb::parallel_invoke(
      [&] { old_touch = touches(lc.vanished_side, lc.vanished_kept, old_d, options); },
      [&] { new_touch = touches(lc.appeared_side, lc.appeared_kept, new_d, options); });

  auto changed = [&](const Touch& t, std::size_t i) {
    return t.changed[i] > 0 && static_cast<double>(t.changed[i]) >=
                                   options.min_changed_fraction * static_cast<double>(t.all[i]);
  };
  std::vector<std::size_t> old_set, new_set;
  for (std::size_t i = 0; i < before.size(); ++i) {
    if (changed(old_touch, i)) old_set.push_back(i);
  }
  // A new object that overlaps an old candidate is its likely counterpart (a shelf that lost a
  // box is segmented anew) and is matched too.
  std::vector<bool> overlaps_candidate(after.size(), false);
  const double overlap = options.touch_distance + options.sample_spacing;
  for (std::size_t j = 0; j < after.size(); ++j) {
    for (const std::size_t i : old_set) {
      if (old_d[i].box.exteriorDistance(new_d[j].box) > overlap) continue;
      std::size_t close = 0;
      for (const auto& p : new_d[j].samples) close += old_d[i].tree->nearest(p) <= overlap ? 1 : 0;
      if (2 * close >= new_d[j].samples.size()) overlaps_candidate[j] = true;
    }
  }
  std::vector<std::size_t> observed;
  for (std::size_t j = 0; j < after.size(); ++j) {
    if (changed(new_touch, j) || overlaps_candidate[j]) {
      new_set.push_back(j);
    } else if (new_touch.all[j] > 0 &&
               static_cast<double>(new_touch.unseen[j]) >
                   options.observed_fraction * static_cast<double>(new_touch.all[j])) {
      observed.push_back(j);
    }
  }
  SceneChange change = match(before, after, old_d, new_d, old_set, new_set, options);
  change.observed = std::move(observed);
  // The old objects no change touched keep their id; listed in the old order after the matched.
  for (std::size_t i = 0; i < before.size(); ++i) {
    if (changed(old_touch, i)) continue;
    change.unchanged.push_back(before[i].id);
    change.unchanged_new_index.push_back(SceneChange::kNone);
  }
  change.changed_regions_W = lc.change.regions_W;
  change.changed_voxels = lc.change.appeared_W.size() + lc.change.vanished_W.size();
  return change;
}

}  // namespace sightline::perception
