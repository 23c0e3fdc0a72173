// The scene-build pipeline with PCL filters and segmentation, and the occupancy octree. PCL is
// included here and in pcd_io.cpp only.
#include "sightline/perception/scene_build.hpp"

#include <octomap/OcTree.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/common/common.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/surface/convex_hull.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <limits>
#include <mutex>
#include <numeric>
#include <string>

#include "pcl_console_internal.hpp"
#include "reconstruction_internal.hpp"
#include "segmentation_internal.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "sightline/perception/scan_checks.hpp"
#include "voxel_grid_internal.hpp"

namespace sightline::perception {

ReconstructionMethod parse_reconstruction_method(std::string_view text, std::string_view what) {
  if (text == "automatic") return ReconstructionMethod::automatic;  // the enum's own spelling
  if (const auto method = enum_value<ReconstructionMethod>(text)) return *method;
  throw InputError(std::string(what) + ": unknown reconstruction method '" + std::string(text) +
                   "' (auto, hull, slab or voxels)");
}

namespace internal {

geometry::TriangleMesh convex_hull(const std::vector<Eigen::Vector3d>& points) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : points)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                   static_cast<float>(p.z())));
  pcl::PointCloud<pcl::PointXYZ> hull_points;
  std::vector<pcl::Vertices> polygons;
  {
    const QuietPcl quiet;
    pcl::ConvexHull<pcl::PointXYZ> hull;
    hull.setDimension(3);
    hull.setInputCloud(cloud);
    hull.reconstruct(hull_points, polygons);
  }
  geometry::TriangleMesh mesh;
  for (const auto& p : hull_points) mesh.vertices.emplace_back(p.x, p.y, p.z);
  for (const auto& poly : polygons) {
    for (std::size_t k = 1; k + 1 < poly.vertices.size(); ++k) {
      mesh.triangles.push_back({static_cast<std::uint32_t>(poly.vertices[0]),
                                static_cast<std::uint32_t>(poly.vertices[k]),
                                static_cast<std::uint32_t>(poly.vertices[k + 1])});
    }
  }
  return mesh;
}

}  // namespace internal

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Clock = std::chrono::steady_clock;

void check_options(const SceneBuildOptions& o) {
  auto bad = [](const std::string& what) { throw InputError("scene build options: " + what); };
  if (!(o.voxel > 0.0) || !std::isfinite(o.voxel)) bad("voxel must be positive");
  if (!(o.octree_resolution >= 1e-3) || !(o.octree_resolution <= 10.0))
    bad("octree resolution " + std::to_string(o.octree_resolution) + " m is outside [0.001, 10] m");
  if (std::isnan(o.octree_max_range)) bad("octree max range is not a number");
  if (!(o.plane_min_area >= 0.0) || !std::isfinite(o.plane_min_area))
    bad("plane min area must be finite and >= 0");
  if (o.outlier_mean_k < 0 || !(o.outlier_stddev > 0.0))
    bad("outlier mean_k must be >= 0 and stddev positive");
  if (!(o.plane_distance > 0.0) || !(o.cluster_tolerance > 0.0))
    bad("plane distance and cluster tolerance must be positive");
  if (o.min_cluster_size < 1 || o.max_cluster_size < o.min_cluster_size)
    bad("need 1 <= min cluster size <= max");
  if (!(o.min_slab_thickness > 0.0) || !(o.thin_ratio > 0.0))
    bad("slab thickness and thin ratio must be positive");
  if (o.crop && !(o.crop->min_W.array() < o.crop->max_W.array()).all())
    bad("crop box needs min < max");
  if (!(o.plane_min_share > 0.0 && o.plane_min_share <= 1.0))
    bad("plane min share must be in (0, 1]");
  if (!(o.plane_angle_deg > 0.0 && o.plane_angle_deg < 90.0) ||
      !(o.concavity_tolerance_deg >= 0.0 && o.concavity_tolerance_deg <= 180.0))
    bad("plane angle must be in (0, 90) degrees and the concavity tolerance in [0, 180]");
  if (!(o.organized_distance > 0.0) || !std::isfinite(o.organized_distance))
    bad("organized distance must be positive");
  if (!(o.sensor_min_range >= 0.0) || !std::isfinite(o.sensor_min_range))
    bad("sensor min range must be finite and >= 0");
  if (!(o.swell_ratio > 1.0) || !(o.swell_cell > 0.0) || !std::isfinite(o.swell_cell))
    bad("swell ratio must be above 1 and the swell cell positive");
}

bool dropped(const SceneBuildOptions& o, std::size_t scan, const Eigen::Vector3f& p) {
  const Eigen::Vector3d q = p.cast<double>();
  for (const auto& b : o.drop_boxes) {
    if (b.contains(q)) return true;
  }
  for (const auto& s : o.drop_spheres) {
    if ((q - s.centre_W).norm() <= s.radius) return true;
  }
  return o.drop_point && o.drop_point(scan, p);
}

// The points of one scan that survive the self-filter and the crop; the others counted by fate.
std::vector<Eigen::Vector3f> kept_points(const Scan& scan, std::size_t index,
                                         const SceneBuildOptions& o, std::size_t& finite,
                                         PointAccount& fates, std::vector<bool>* mask = nullptr) {
  std::vector<Eigen::Vector3f> kept;
  kept.reserve(scan.points_W.size());
  if (mask) mask->assign(scan.points_W.size(), false);
  const Eigen::Vector3f origin = scan.X_WS.translation().cast<float>();
  const bool near_check = o.segmentation == Segmentation::automatic && o.sensor_min_range > 0.0;
  const auto min_range2 = static_cast<float>(o.sensor_min_range * o.sensor_min_range);
  for (std::size_t i = 0; i < scan.points_W.size(); ++i) {
    const Eigen::Vector3f& p = scan.points_W[i];
    if (!p.allFinite()) {
      ++fates[PointFate::non_finite];
      continue;
    }
    if (dropped(o, index, p)) {
      ++fates[PointFate::self_filtered];
      continue;
    }
    ++finite;
    if (o.crop && !o.crop->contains(p.cast<double>())) {
      ++fates[PointFate::cropped];
      continue;
    }
    if (near_check && (p - origin).squaredNorm() < min_range2) {
      ++fates[PointFate::near_sensor];
      continue;
    }
    if (mask) (*mask)[i] = true;
    kept.push_back(p);
  }
  return kept;
}

// What tree.insertPointCloud(cloud, origin, max_range, lazy_eval = false, discretize = true)
// does -- the same free and occupied cells, each updated once, so the same tree -- with the
// ray casting in chunks of points and `cancelled` polled between them: in a fine octree one scan
// takes seconds.
void insert_scan(octomap::OcTree& tree, const std::vector<Eigen::Vector3f>& points,
                 const Eigen::Vector3d& origin, double max_range, const CancelHook& cancelled) {
  const octomap::point3d o(static_cast<float>(origin.x()), static_cast<float>(origin.y()),
                           static_cast<float>(origin.z()));
  // One ray per endpoint cell, as computeDiscreteUpdate does over the whole scan.
  octomap::KeySet endpoints;
  std::vector<octomap::point3d> discrete;
  for (const auto& p : points) {
    const octomap::OcTreeKey key = tree.coordToKey(octomap::point3d(p.x(), p.y(), p.z()));
    if (endpoints.insert(key).second) discrete.push_back(tree.keyToCoord(key));
  }
  constexpr std::size_t kChunk = 4096;  // rays
  octomap::KeySet free_cells, occupied_cells;
  for (std::size_t begin = 0; begin < discrete.size(); begin += kChunk) {
    throw_if_cancelled(cancelled);
    octomap::Pointcloud chunk;
    const std::size_t end = std::min(discrete.size(), begin + kChunk);
    chunk.reserve(end - begin);
    for (std::size_t i = begin; i < end; ++i) chunk.push_back(discrete[i]);
    octomap::KeySet free_chunk, occupied_chunk;
    tree.computeUpdate(chunk, o, free_chunk, occupied_chunk, max_range);
    free_cells.insert(free_chunk.begin(), free_chunk.end());
    occupied_cells.insert(occupied_chunk.begin(), occupied_chunk.end());
  }
  for (const auto& key : occupied_cells) free_cells.erase(key);  // occupied wins, as in one call
  std::size_t updates = 0;
  for (const auto* cells : {&free_cells, &occupied_cells}) {
    for (const auto& key : *cells) {
      if (++updates % 65536 == 0) throw_if_cancelled(cancelled);
      tree.updateNode(key, cells == &occupied_cells, /*lazy_eval=*/false);
    }
  }
}

std::vector<Eigen::Vector3d> to_points(const Cloud& cloud, const std::vector<int>& indices) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(indices.size());
  for (const int i : indices) {
    const auto& p = cloud[static_cast<std::size_t>(i)];
    out.emplace_back(p.x, p.y, p.z);
  }
  return out;
}

ReconstructionMethod chosen_method(const SceneBuildOptions& o, std::size_t index,
                                   const Eigen::Vector3d& centroid) {
  ReconstructionMethod m = o.method;
  for (const auto& r : o.method_by_region) {
    if (r.region.contains(centroid)) m = r.method;
  }
  for (const auto& [i, method] : o.method_by_index) {
    if (i == index) m = method;
  }
  return m;
}

// The plane of a planar point set as (n, d) with n . p + d = 0.
Eigen::Vector4d plane_of(const internal::PrincipalFrame& frame) {
  const Eigen::Vector3d n = frame.axes.col(0).normalized();
  Eigen::Vector4d plane;
  plane << n, -n.dot(frame.mean);
  return plane;
}

pcl::PointIndices::Ptr fit_plane(const Cloud::Ptr& cloud, double distance) {
  pcl::Indices all(cloud->size());
  std::iota(all.begin(), all.end(), 0);
  pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
  inliers->indices = internal::ransac_plane(cloud, all, distance, 500);
  return inliers;
}

Cloud::Ptr extract(const Cloud::Ptr& cloud, const pcl::PointIndices::Ptr& indices, bool negative) {
  Cloud::Ptr out(new Cloud);
  pcl::ExtractIndices<pcl::PointXYZ> extract;
  extract.setInputCloud(cloud);
  extract.setIndices(indices);
  extract.setNegative(negative);
  extract.filter(*out);
  return out;
}

std::vector<pcl::PointIndices> euclidean_clusters(const Cloud::Ptr& cloud,
                                                  const SceneBuildOptions& o,
                                                  PointAccount* fates = nullptr) {
  // pcl::EuclideanClusterExtraction's algorithm and result (connected components of the
  // radius graph in order of their first point, indices sorted, largest first), with `cancelled`
  // polled inside: on a fine voxel grid one call takes seconds.
  std::vector<pcl::PointIndices> clusters;
  if (cloud->empty()) return clusters;
  pcl::search::KdTree<pcl::PointXYZ> kd;
  kd.setInputCloud(cloud);
  const auto tolerance = static_cast<float>(o.cluster_tolerance);
  const std::size_t min_size = std::min<std::size_t>(o.min_cluster_size, INT32_MAX);
  const std::size_t max_size = std::min<std::size_t>(o.max_cluster_size, INT32_MAX);
  std::vector<bool> processed(cloud->size(), false);
  pcl::Indices near;
  std::vector<float> distances;
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    if (processed[i]) continue;
    pcl::Indices queue{static_cast<pcl::index_t>(i)};
    processed[i] = true;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      if (q % 1024 == 0) throw_if_cancelled(o.cancelled);
      if (kd.radiusSearch(queue[q], tolerance, near, distances) == 0) continue;
      for (const pcl::index_t j : near) {
        if (processed[static_cast<std::size_t>(j)]) continue;
        processed[static_cast<std::size_t>(j)] = true;
        queue.push_back(j);
      }
    }
    if (queue.size() < min_size || queue.size() > max_size) {
      if (fates)
        (*fates)[queue.size() < min_size ? PointFate::small_cluster : PointFate::large_cluster] +=
            queue.size();
      continue;
    }
    pcl::PointIndices cluster;
    cluster.indices = std::move(queue);
    std::sort(cluster.indices.begin(), cluster.indices.end());
    cluster.header = cloud->header;
    clusters.push_back(std::move(cluster));
  }
  std::sort(clusters.rbegin(), clusters.rend(),
            [](const pcl::PointIndices& a, const pcl::PointIndices& b) {
              return a.indices.size() < b.indices.size();
            });
  return clusters;
}

Eigen::Vector3d mean_of(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points) c += p;
  return c / static_cast<double>(std::max<std::size_t>(points.size(), 1));
}

// RANSAC finds each face of a thick wall as its own plane; parts whose planes are parallel,
// closer than max_slab_thickness and overlapping in the plane are one wall.
void merge_parallel_parts(std::vector<std::vector<Eigen::Vector3d>>& parts,
                          const SceneBuildOptions& o) {
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t a = 0; a < parts.size() && !merged; ++a) {
      const auto fa = internal::principal_frame(parts[a]);
      for (std::size_t b = a + 1; b < parts.size() && !merged; ++b) {
        const auto fb = internal::principal_frame(parts[b]);
        const Eigen::Vector3d n = fa.axes.col(0);
        if (std::abs(n.dot(fb.axes.col(0))) < std::cos(10.0 * 3.14159265358979 / 180.0)) continue;
        if (std::abs(n.dot(fb.mean - fa.mean)) > o.max_slab_thickness) continue;
        Eigen::AlignedBox2d ba, bb;
        for (const auto& p : parts[a])
          ba.extend(Eigen::Vector2d(fa.axes.col(1).dot(p), fa.axes.col(2).dot(p)));
        for (const auto& p : parts[b])
          bb.extend(Eigen::Vector2d(fa.axes.col(1).dot(p), fa.axes.col(2).dot(p)));
        const Eigen::Vector2d margin = Eigen::Vector2d::Constant(2.0 * o.cluster_tolerance);
        if (!Eigen::AlignedBox2d(ba.min() - margin, ba.max() + margin).intersects(bb)) continue;
        parts[a].insert(parts[a].end(), parts[b].begin(), parts[b].end());
        parts.erase(parts.begin() + static_cast<std::ptrdiff_t>(b));
        merged = true;
      }
    }
  }
}

// Planar parts of a cluster (see SceneBuildOptions::split_planar_clusters) and what is left.
struct Split {
  std::vector<std::vector<Eigen::Vector3d>> planar;
  std::vector<std::vector<Eigen::Vector3d>> rest;
};

Split split_planar(const std::vector<Eigen::Vector3d>& points, const SceneBuildOptions& o,
                   PointAccount& fates) {
  Cloud::Ptr cloud(new Cloud);
  for (const auto& p : points) {
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                   static_cast<float>(p.z())));
  }
  const auto min_part = std::max<std::size_t>(
      o.min_cluster_size,
      static_cast<std::size_t>(o.split_min_fraction * static_cast<double>(points.size())));
  Split split;
  constexpr std::size_t kMaxParts = 32;
  while (cloud->size() >= min_part && split.planar.size() < kMaxParts) {
    const auto inliers = fit_plane(cloud, o.split_plane_distance);
    if (inliers->indices.size() < min_part) break;
    // The whole plane is one part: the cluster is connected, and a wall's pieces between its
    // openings or occlusion shadows belong together.
    split.planar.push_back(to_points(*cloud, inliers->indices));
    cloud = extract(cloud, inliers, true);
  }
  merge_parallel_parts(split.planar, o);
  for (const auto& piece : euclidean_clusters(cloud, o, &fates)) {
    auto rest = to_points(*cloud, piece.indices);
    if (rest.size() >= min_part || split.planar.empty()) {
      split.rest.push_back(std::move(rest));
      continue;
    }
    // A small remainder (a wall's edge strip, a corner) joins the nearest planar part.
    const Eigen::Vector3d c = mean_of(rest);
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < split.planar.size(); ++k) {
      Eigen::AlignedBox3d box;
      for (const auto& p : split.planar[k]) box.extend(p);
      const double d = box.exteriorDistance(c);
      if (d < best_d) {
        best_d = d;
        best = k;
      }
    }
    split.planar[best].insert(split.planar[best].end(), rest.begin(), rest.end());
  }
  return split;
}

}  // namespace

Reconstruction reconstruct_object(const std::vector<Eigen::Vector3d>& points_W,
                                  ReconstructionMethod method, const SceneBuildOptions& options,
                                  const std::vector<Eigen::Vector3d>& sensor_origins_W) {
  if (points_W.size() < 4) throw InputError("reconstruction: fewer than 4 points");
  if (method == ReconstructionMethod::automatic) {
    const auto frame = internal::principal_frame(points_W);
    const bool thin = frame.extents[0] < options.thin_ratio * frame.extents[1] &&
                      frame.extents[0] < options.max_slab_thickness;
    method = thin ? ReconstructionMethod::slab : ReconstructionMethod::hull;
  }
  geometry::TriangleMesh raw;
  switch (method) {
    case ReconstructionMethod::slab:
      raw = internal::slab_mesh(points_W, options, sensor_origins_W);
      break;
    case ReconstructionMethod::voxels:
      raw = internal::voxel_mesh(points_W, options.voxel);
      break;
    default:
      raw = internal::convex_hull(points_W);
      break;
  }
  if (raw.triangles.empty())
    throw InputError("reconstruction (" + to_string(method) +
                     "): no triangles (degenerate points)");
  auto validated = geometry::validate_mesh(raw, "reconstructed " + to_string(method) + " mesh");
  if (!validated.closed || geometry::signed_volume(validated.mesh) <= 0.0) {
    throw InputError("reconstruction (" + to_string(method) +
                     "): the mesh is not closed and outward-oriented");
  }
  return {std::move(validated.mesh), method};
}

std::shared_ptr<octomap::OcTree> build_octree(const std::vector<Scan>& scans,
                                              const SceneBuildOptions& options) {
  check_options(options);
  auto tree = std::make_shared<octomap::OcTree>(options.octree_resolution);
  for (std::size_t s = 0; s < scans.size(); ++s) {
    throw_if_cancelled(options.cancelled);
    std::size_t finite = 0;
    PointAccount fates;
    insert_scan(*tree, kept_points(scans[s], s, options, finite, fates),
                scans[s].X_WS.translation(), options.octree_max_range, options.cancelled);
  }
  tree->updateInnerOccupancy();
  return tree;
}

BuiltScene build_scene(const std::vector<Scan>& scans, const SceneBuildOptions& options,
                       const BuildProgress& progress) {
  check_options(options);
  if (scans.empty()) throw InputError("scene build: no scan given");
  BuiltScene scene;
  SceneBuildReport& report = scene.report;
  report.scans = scans.size();
  auto stage_start = Clock::now();
  auto finish_stage = [&](const std::string& name, double fraction) {
    throw_if_cancelled(options.cancelled);
    const auto now = Clock::now();
    report.stages.push_back({name, std::chrono::duration<double>(now - stage_start).count()});
    stage_start = now;
    if (progress) progress(name, fraction);
  };

  // Merge, self-filter, crop; the octree from each scan with its own origin.
  Cloud::Ptr merged(new Cloud);
  std::vector<std::vector<Eigen::Vector3f>> per_scan;
  // One organized scan goes through PCL's organized pipeline; it needs each pixel's validity.
  const bool organized = options.segmentation == Segmentation::automatic && scans.size() == 1 &&
                         scans[0].height > 1 &&
                         scans[0].width * scans[0].height == scans[0].points_W.size();
  std::vector<bool> valid;
  std::vector<Eigen::Vector3d> origins;
  for (std::size_t s = 0; s < scans.size(); ++s) {
    throw_if_cancelled(options.cancelled);
    report.points_in += scans[s].points_W.size();
    per_scan.push_back(kept_points(scans[s], s, options, report.points_finite, report.fates,
                                   organized ? &valid : nullptr));
    for (const auto& p : per_scan.back()) merged->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    origins.push_back(scans[s].X_WS.translation());
  }
  report.points_after_crop = merged->size();
  if (merged->empty())
    throw InputError("scene build: no finite point left after the self-filter and the crop");
  check_scans(scans, per_scan, options);  // units, spans, memory, octree keys: before allocating
  finish_stage("merge+crop", 0.05);

  // The octree is built on a second core while the points are segmented: the two read the same
  // kept points and share nothing else. Its stage ("octree") is timed on its own thread, so the
  // stages sum to more than the build takes.
  std::atomic<bool> abandoned = false;  // the segmentation failed: stop the octree early
  const CancelHook octree_cancelled = [&] {
    return abandoned.load(std::memory_order_relaxed) || (options.cancelled && options.cancelled());
  };
  auto octree_job = std::async(std::launch::async, [&] {
    const auto octree_start = Clock::now();
    auto tree = std::make_shared<octomap::OcTree>(options.octree_resolution);
    for (std::size_t s = 0; s < scans.size(); ++s) {
      throw_if_cancelled(octree_cancelled);
      insert_scan(*tree, per_scan[s], origins[s], options.octree_max_range, octree_cancelled);
    }
    tree->updateInnerOccupancy();
    return std::pair(std::move(tree),
                     std::chrono::duration<double>(Clock::now() - octree_start).count());
  });
  // Joins the octree's thread on every way out of the segmentation below.
  struct Join {
    std::future<std::pair<std::shared_ptr<octomap::OcTree>, double>>& job;
    std::atomic<bool>& abandoned;
    ~Join() {
      if (job.valid()) {
        abandoned = true;
        job.wait();
      }
    }
  } join{octree_job, abandoned};

  const internal::QuietPcl quiet;
  std::vector<std::vector<Eigen::Vector3d>> planes, clusters;  // points of each
  std::vector<Eigen::Vector4d> plane_normals;                  // (n, d) of each plane
  if (organized) {
    merged.reset();
    auto segments = internal::segment_organized(scans[0], valid, options);
    valid.clear();
    // Downsampled as the thesis's pipeline does before clustering: meshes and slabs from one
    // point a cell.
    auto thin_out = [&](std::vector<Eigen::Vector3d>& points) {
      const std::size_t before = points.size();
      points = internal::voxel_downsample(points, options.voxel);
      report.fates[PointFate::voxel_merged] += before - points.size();
    };
    for (auto& plane : segments.planes) {
      thin_out(plane.points_W);
      report.fates[PointFate::support_plane] += plane.points_W.size();
      planes.push_back(std::move(plane.points_W));
      plane_normals.push_back(plane.coefficients_W);
    }
    report.fates[PointFate::small_cluster] +=
        segments.points_in_small_segments + segments.points_unsegmented;
    for (auto& object : segments.objects) {
      thin_out(object);
      clusters.push_back(std::move(object));
    }
    report.points_after_filter = report.points_after_crop;
    finish_stage("organized segmentation", 0.7);
  } else {
    Cloud::Ptr cloud = internal::downsample(merged, options.voxel);
    report.fates[PointFate::voxel_merged] += merged->size() - cloud->size();
    merged.reset();
    finish_stage("voxel grid", 0.45);
    if (options.outlier_mean_k > 0 &&
        cloud->size() > static_cast<std::size_t>(options.outlier_mean_k)) {
      Cloud::Ptr out(new Cloud);
      pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
      sor.setInputCloud(cloud);
      sor.setMeanK(options.outlier_mean_k);
      sor.setStddevMulThresh(options.outlier_stddev);
      sor.filter(*out);
      cloud = out;
    }
    report.fates[PointFate::outlier] +=
        report.points_after_crop - report.fates[PointFate::voxel_merged] - cloud->size();
    report.points_after_filter = cloud->size();
    finish_stage("outliers", 0.55);

    // Support planes by area, as in the thesis, also in automatic segmentation: with several
    // scans or no pixel grid, the share of the points cannot tell a support plane from a large
    // occluder (the thesis's panels and walls are most of their scans' points).
    const std::size_t plane_limit = options.max_planes;
    while (options.remove_planes && planes.size() < plane_limit &&
           cloud->size() >= options.plane_min_inliers) {
      throw_if_cancelled(options.cancelled);
      const auto inliers = fit_plane(cloud, options.plane_distance);
      if (inliers->indices.size() < options.plane_min_inliers) break;
      auto points = to_points(*cloud, inliers->indices);
      const auto frame = internal::principal_frame(points);
      if (frame.extents[1] * frame.extents[2] < options.plane_min_area) break;
      report.fates[PointFate::support_plane] += points.size();
      plane_normals.push_back(plane_of(frame));
      planes.push_back(std::move(points));
      cloud = extract(cloud, inliers, true);
    }
    finish_stage("planes", 0.65);

    for (const auto& c : euclidean_clusters(cloud, options, &report.fates))
      clusters.push_back(to_points(*cloud, c.indices));
    finish_stage("clusters", 0.75);
  }
  report.planes = planes.size();
  {
    auto [tree, seconds] = octree_job.get();
    per_scan.clear();
    report.octree_nodes = tree->size();
    report.octree_leafs = tree->getNumLeafNodes();
    for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it)
      report.octree_occupied_leafs += tree->isNodeOccupied(*it) ? 1 : 0;
    scene.octree = std::move(tree);
    report.stages.insert(report.stages.begin() + 1, {"octree", seconds});
  }

  // Reconstruct; a method that cannot make a closed mesh falls back to the next.
  auto reconstruct = [&](const std::vector<Eigen::Vector3d>& points, ReconstructionMethod method) {
    std::vector<ReconstructionMethod> order{method};
    for (const auto m :
         {ReconstructionMethod::slab, ReconstructionMethod::voxels, ReconstructionMethod::hull}) {
      if (m != method &&
          !(method == ReconstructionMethod::automatic && m == ReconstructionMethod::slab))
        order.push_back(m);
    }
    std::string problems;
    for (const auto m : order) {
      try {
        return reconstruct_object(points, m, options, origins);
      } catch (const InputError& e) {
        problems += std::string(problems.empty() ? "" : "; ") + e.what();
      }
    }
    throw InputError("scene build: no method gives a closed mesh: " + problems);
  };
  // One object's mesh, and the doubt about its volume (a warning without the object's id).
  struct Made {
    std::vector<Eigen::Vector3d> points;
    Reconstruction r;
    bool occludes = true;
    std::string doubt;
  };
  auto make_object = [&](std::vector<Eigen::Vector3d> points, ReconstructionMethod method,
                         bool occludes) {
    throw_if_cancelled(options.cancelled);
    Reconstruction r = reconstruct(points, method);  // before the points move into `made`
    Made made{std::move(points), std::move(r), occludes, {}};
    // A hull over a concave set (a room's walls and furniture, cars side by side) invents
    // volume: compare it with the volume the points occupy.
    const double occupied = internal::occupied_volume(made.points, options.swell_cell);
    double volume = geometry::signed_volume(made.r.mesh);
    if (options.segmentation == Segmentation::automatic && occludes &&
        method == ReconstructionMethod::automatic && made.r.method == ReconstructionMethod::hull &&
        volume > options.swell_ratio * occupied) {
      SceneBuildOptions fine = options;
      // The cell of the occupied volume: no gaps between the points (one a voxel), and a room's
      // walls and furniture in tens of thousands of triangles, not hundreds.
      fine.voxel = std::max(2.0 * options.voxel, options.swell_cell);
      try {
        made.r = reconstruct_object(made.points, ReconstructionMethod::voxels, fine, origins);
        volume = geometry::signed_volume(made.r.mesh);
      } catch (const InputError&) {
        // keep the hull; the warning below says so
      }
    }
    if (volume > options.swell_ratio * occupied) {
      made.doubt = "the " + to_string(made.r.method) + " mesh holds " + std::to_string(volume) +
                   " m^3, " + std::to_string(volume / occupied) +
                   " times the volume its points occupy (" + std::to_string(occupied) + " m^3 in " +
                   std::to_string(options.swell_cell) +
                   " m cells); it may fill free space (try method voxels)";
    }
    return made;
  };
  // The clusters are reconstructed on every core (each its own objects, and the points its
  // planar split drops), then the objects are numbered and added in cluster order.
  struct Cluster {
    std::vector<Made> objects;
    PointAccount fates;
  };
  // The support planes' slabs too, after the clusters (indices from clusters.size() on).
  std::vector<Cluster> made(clusters.size() + planes.size());
  std::mutex progress_mutex;
  std::size_t done = 0;
  tbb::parallel_for(std::size_t{0}, made.size(), [&](std::size_t c) {
    if (c >= clusters.size()) {
      made[c].objects.push_back(
          make_object(std::move(planes[c - clusters.size()]), ReconstructionMethod::slab, false));
      return;
    }
    auto& points = clusters[c];
    Cluster& out = made[c];
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& p : points) centroid += p;
    centroid /= static_cast<double>(points.size());
    const ReconstructionMethod method = chosen_method(options, c, centroid);
    bool thin = false;
    if (options.split_planar_clusters && method == ReconstructionMethod::automatic) {
      const auto frame = internal::principal_frame(points);
      thin = frame.extents[0] < options.thin_ratio * frame.extents[1] &&
             frame.extents[0] < options.max_slab_thickness;
    }
    if (options.split_planar_clusters && method == ReconstructionMethod::automatic && !thin) {
      Split split = split_planar(points, options, out.fates);
      for (auto& part : split.planar)
        out.objects.push_back(make_object(std::move(part), ReconstructionMethod::slab, true));
      for (auto& part : split.rest)
        out.objects.push_back(make_object(std::move(part), ReconstructionMethod::automatic, true));
    } else {
      out.objects.push_back(make_object(std::move(points), method, true));
    }
    if (progress) {
      const std::lock_guard lock(progress_mutex);
      progress("reconstruction",
               0.75 + 0.25 * static_cast<double>(++done) / static_cast<double>(clusters.size()));
    }
  });
  auto add_object = [&](std::string id, Made object) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& p : object.points) centroid += p;
    centroid /= static_cast<double>(object.points.size());
    if (!object.doubt.empty()) report.warnings.push_back(id + ": " + object.doubt);
    bool occludes = object.occludes;
    if (occludes) report.fates[PointFate::object] += object.points.size();  // planes: support
    for (const auto& box : options.non_occluding) occludes = occludes && !box.contains(centroid);
    report.triangles += object.r.mesh.triangles.size();
    scene.objects.push_back({{std::move(id), std::move(object.r.mesh)},
                             to_string(object.r.method),
                             occludes,
                             object.points.size(),
                             centroid,
                             std::nullopt});
  };
  std::size_t next_id = 0;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    for (std::size_t f = 0; f < std::size(made[c].fates.counts); ++f)
      report.fates.counts[f] += made[c].fates.counts[f];
    for (auto& object : made[c].objects)
      add_object(options.id_prefix + std::to_string(next_id++), std::move(object));
  }
  for (std::size_t p = 0; p < planes.size(); ++p) {
    add_object("plane_" + std::to_string(p), std::move(made[clusters.size() + p].objects[0]));
    scene.objects.back().plane_W = plane_normals[p];
  }
  report.objects = scene.objects.size();
  if (report.fates.total() != report.points_in) {
    throw std::logic_error("scene build: the point accounting counts " +
                           std::to_string(report.fates.total()) + " of " +
                           std::to_string(report.points_in) + " points");
  }
  finish_stage("reconstruction", 1.0);
  return scene;
}

}  // namespace sightline::perception
