// Segmentation of organized scans with PCL's organized pipeline (see segmentation_internal.hpp).
#include <pcl/features/integral_image_normal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_plane.h>
#include <pcl/segmentation/comparator.h>
#include <pcl/segmentation/organized_connected_component_segmentation.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>
#include <pcl/segmentation/supervoxel_clustering.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <tuple>
#include <unordered_map>

#include "pcl_console_internal.hpp"
#include "segmentation_internal.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::perception::internal {

namespace {

// Integral-image normals average over a window of this many pixels a side [pixels].
constexpr std::size_t kNormalSmoothing = 10;

// A support plane needs at least this share of the sampled points in front of it.
constexpr double kMinSupportedShare = 0.002;
// A wall split off a component (split_off_walls) spans at least this much [m^2]: the thesis's
// minimum support-plane area; a box's or a monitor's face is far smaller.
constexpr double kMinWallArea = 2.0;

// Axial depth noise of a structured-light (Kinect-type) sensor at depth z [m], one standard
// deviation: Nguyen, Izadi and Lovell, "Modeling Kinect sensor noise for improved 3D
// reconstruction and tracking" (3DIMPVT 2012), for surfaces seen within 60 degrees of the ray.
// Stereo depth noise grows with z^2 as well (disparity steps). Where a noisier sensor's planes
// are thicker, the rules below use the plane's own measured spread when it is the larger.
float depth_sigma(float z) {
  const float d = std::max(z, 0.4f) - 0.4f;
  return 0.0012f + 0.0019f * d * d;
}

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Normals = pcl::PointCloud<pcl::Normal>;
using Labels = pcl::PointCloud<pcl::Label>;

// Joins neighbouring pixels of one object: both valid and not on a support plane, closer than
// distance * z^2 (Kinect depth noise grows with the square of the depth), and the surface
// between them convex or nearly flat. LCCP's rule on pixels: with normals n1, n2 pointing to
// the sensor, the connection p1-p2 is convex when (n1 - n2) . (p1 - p2) > 0; a concave bend
// sharper than the tolerance (a box standing on another, an object leaning on a wall) separates.
class ObjectComparator : public pcl::Comparator<pcl::PointXYZ> {
 public:
  ObjectComparator(Normals::ConstPtr normals, std::vector<bool> usable, float distance,
                   float concave_cos)
      : normals_(std::move(normals)),
        usable_(std::move(usable)),
        distance_(distance),
        concave_cos_(concave_cos) {}

  bool compare(int a, int b) const override {
    const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
    if (!usable_[ia] || !usable_[ib]) return false;
    const Eigen::Vector3f pa = (*input_)[ia].getVector3fMap();
    const Eigen::Vector3f pb = (*input_)[ib].getVector3fMap();
    const float z = std::max(pa.z(), 0.3f);
    if ((pa - pb).norm() >= distance_ * z * z) return false;
    const Eigen::Vector3f na = (*normals_)[ia].getNormalVector3fMap();
    const Eigen::Vector3f nb = (*normals_)[ib].getNormalVector3fMap();
    if (!na.allFinite() || !nb.allFinite()) return true;  // at depth edges: distance alone
    if (na.dot(nb) >= concave_cos_) return true;          // nearly flat
    return (na - nb).dot(pa - pb) > 0.0f;                 // convex
  }

 private:
  Normals::ConstPtr normals_;
  std::vector<bool> usable_;
  float distance_;
  float concave_cos_;
};

// The angle between two vectors [degrees] (0 when either is zero).
double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double na = a.norm(), nb = b.norm();
  if (na == 0.0 || nb == 0.0) return 0.0;
  return std::acos(std::clamp(a.dot(b) / (na * nb), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

// LCCP's rule for one adjacency of two supervoxels (centroids c, unit normals n): S. C. Stein,
// M. Schoeler, J. Papon and F. Woergoetter, "Object partitioning using local convexity" (CVPR
// 2014), with PCL's constants: the smoothness check (no step between the patches beyond what
// their bend and a tenth of a voxel explain), the sanity check (convexity is undefined where the
// connection runs nearly along the bend's axis), and convex, or concave by less than the
// tolerance.
bool convex_connection(const Eigen::Vector3d& c_s, const Eigen::Vector3d& n_s,
                       const Eigen::Vector3d& c_t, const Eigen::Vector3d& n_t, double tolerance_deg,
                       double voxel, double seed) {
  const double normal_angle = angle_deg(n_s, n_t);
  const Eigen::Vector3d t_to_s = c_s - c_t;
  const Eigen::Vector3d cross = n_s.cross(n_t);
  const double step = std::min(std::abs(t_to_s.dot(n_s)), std::abs(t_to_s.dot(n_t)));
  if (step > cross.norm() * seed + 0.1 * voxel) return false;
  const double intersection = angle_deg(cross, t_to_s);
  const double min_intersection = std::min(intersection, 180.0 - intersection);
  if (min_intersection < 60.0 / (1.0 + std::exp(-0.25 * (normal_angle - 25.0)))) return false;
  return angle_deg(t_to_s, n_s) - angle_deg(t_to_s, n_t) <= 0.0 || normal_angle < tolerance_deg;
}

// Splits one connected component into its convex parts: PCL's supervoxels, then LCCP's grouping
// (parameters of PCL's LCCP example): supervoxels joined across convex connections, segments of
// at most 3 supervoxels merged into their largest neighbour. The grouping is written here rather
// than taken from pcl::LCCPSegmentation because that class keeps its graph in a boost
// adjacency_list<setS, setS>, whose vertices it visits in the order of their heap addresses:
// its small-segment merge depends on that order, so one scan split differently from one binary
// or working directory to the next (CI counted 7 empty occluders on the tabletops where the run
// before had 6). Here every step visits supervoxels and segments in label order. Returns the
// part of each point (parts numbered from 0, largest first); one part when LCCP cannot run.
std::vector<std::size_t> convex_parts(const Cloud& points, const SceneBuildOptions& o) {
  std::vector<std::size_t> part(points.size(), 0);
  if (points.size() < 50) return part;
  Cloud::Ptr cloud(new Cloud(points));
  cloud->width = static_cast<std::uint32_t>(cloud->size());
  cloud->height = 1;
  // PCL's LCCP example uses 7.5 mm voxels and 3 cm seeds for Kinect clouds at about 1 m. The
  // depth noise grows with z^2, so at 4-5 m (a room's far wall, 3-4 cm of noise) normals over
  // 7.5 mm voxels are noise, and there are ~20x more voxels than the surface has shape: the
  // supervoxel scale grows with the noise at the component's median depth (never below the
  // example's).
  std::vector<float> depths;
  depths.reserve(points.size());
  for (const auto& p : points) depths.push_back(p.z);
  std::nth_element(depths.begin(), depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2),
                   depths.end());
  const float scale = std::max(1.0f, depth_sigma(depths[depths.size() / 2]) / depth_sigma(1.0f));
  const float voxel = 0.0075f * scale, seed = 0.03f * scale;
  pcl::SupervoxelClustering<pcl::PointXYZ> super(voxel, seed);
  super.setUseSingleCameraTransform(false);
  super.setInputCloud(cloud);
  super.setColorImportance(0.0f);
  super.setSpatialImportance(1.0f);
  super.setNormalImportance(4.0f);
  std::map<std::uint32_t, pcl::Supervoxel<pcl::PointXYZ>::Ptr> supervoxels;
  super.extract(supervoxels);
  if (supervoxels.size() < 2) return part;
  std::multimap<std::uint32_t, std::uint32_t> adjacency;
  super.getSupervoxelAdjacency(adjacency);
  // Union-find over the supervoxels' labels (std::map: label order), joined across convex
  // connections; each segment is named by its smallest label.
  std::map<std::uint32_t, std::uint32_t> parent;
  for (const auto& [label, sv] : supervoxels) parent[label] = label;
  const auto find = [&parent](std::uint32_t x) {
    while (parent.at(x) != x) x = parent[x] = parent.at(parent.at(x));
    return x;
  };
  const auto join = [&](std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  const auto centroid = [&](std::uint32_t l) {
    return supervoxels.at(l)->centroid_.getVector3fMap().cast<double>().eval();
  };
  const auto normal = [&](std::uint32_t l) {
    return supervoxels.at(l)->normal_.getNormalVector3fMap().cast<double>().normalized().eval();
  };
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;  // each adjacency once, a < b
  for (const auto& [a, b] : adjacency) {
    if (a != b && supervoxels.count(a) != 0 && supervoxels.count(b) != 0)
      edges.emplace(std::min(a, b), std::max(a, b));
  }
  for (const auto& [a, b] : edges) {
    if (convex_connection(centroid(a), normal(a), centroid(b), normal(b), o.concavity_tolerance_deg,
                          voxel, seed))
      join(a, b);
  }
  // Small segments (at most 3 supervoxels) into their largest neighbour (ties: the smaller name),
  // in name order, one merge per target a round, until none is left that can merge.
  constexpr std::size_t kMinSegment = 3;
  for (bool merged = true; merged;) {
    merged = false;
    std::map<std::uint32_t, std::size_t> size;
    for (const auto& [label, p] : parent) ++size[find(label)];
    std::map<std::uint32_t, std::set<std::uint32_t>> neighbours;
    for (const auto& [a, b] : edges) {
      const std::uint32_t sa = find(a), sb = find(b);
      if (sa == sb) continue;
      neighbours[sa].insert(sb);
      neighbours[sb].insert(sa);
    }
    std::set<std::uint32_t> absorbed;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> merges;  // (small, into)
    for (const auto& [seg, n] : size) {
      if (n > kMinSegment || neighbours[seg].empty() || absorbed.count(seg) != 0) continue;
      std::uint32_t into = seg;
      std::size_t into_size = n;
      for (const std::uint32_t nb : neighbours[seg]) {
        if (size[nb] > into_size || (size[nb] == into_size && into == seg)) {
          into = nb;
          into_size = size[nb];
        }
      }
      if (into == seg || absorbed.count(into) != 0) continue;
      absorbed.insert(seg);
      merges.emplace_back(seg, into);
    }
    for (const auto& [small, into] : merges) {
      parent[find(small)] = find(into);
      merged = true;
    }
  }
  auto labeled = super.getLabeledCloud();  // each point's supervoxel label, 0 for none
  if (labeled->size() != points.size()) return part;
  for (auto& p : *labeled) p.label = parent.count(p.label) != 0 ? find(p.label) : 0;
  std::map<std::uint32_t, std::size_t> sizes;
  for (const auto& p : *labeled) ++sizes[p.label];
  std::vector<std::pair<std::size_t, std::uint32_t>> by_size;
  for (const auto& [label, size] : sizes) by_size.emplace_back(size, label);
  std::stable_sort(by_size.begin(), by_size.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::map<std::uint32_t, std::size_t> rank;
  for (std::size_t k = 0; k < by_size.size(); ++k) rank[by_size[k].second] = k;
  for (std::size_t i = 0; i < part.size(); ++i) part[i] = rank[(*labeled)[i].label];
  return part;
}

// PCL's plane model with its inlier count (RANSAC's inner loop, 200 hypotheses over up to
// 10^5 points per wall search) over a contiguous copy of the indexed points. Debian's PCL is
// built for baseline x86-64, where countWithinDistance takes its scalar path through the index
// array, about 9 ns a point; Eigen's packet arithmetic over the copy is a fraction of that. The
// count is the same: the signed distance is summed in the order Eigen's 4-float dot takes in
// PCL's (x a + z c) + (y b + d), no fused multiply-add, and a float below the double threshold
// is exactly a float below the threshold rounded up to a float. Sampling, hypotheses, the
// refinement and the final inlier selection stay PCL's.
class ContiguousPlaneModel : public pcl::SampleConsensusModelPlane<pcl::PointXYZ> {
 public:
  ContiguousPlaneModel(const Cloud::ConstPtr& cloud, const pcl::Indices& indices)
      : pcl::SampleConsensusModelPlane<pcl::PointXYZ>(cloud, indices),
        x_(static_cast<Eigen::Index>(indices.size())),
        y_(x_.size()),
        z_(x_.size()) {
    for (std::size_t i = 0; i < indices.size(); ++i) {
      const auto& q = (*cloud)[static_cast<std::size_t>(indices[i])];
      const auto k = static_cast<Eigen::Index>(i);
      x_(k) = q.x;
      y_(k) = q.y;
      z_(k) = q.z;
    }
  }

  std::size_t countWithinDistance(const Eigen::VectorXf& c, const double threshold) const override {
    if (!isModelValid(c)) return 0;
    float below = static_cast<float>(threshold);
    if (static_cast<double>(below) < threshold) below = std::nextafter(below, HUGE_VALF);
    return static_cast<std::size_t>(
        (((x_ * c[0] + z_ * c[2]) + (y_ * c[1] + c[3])).abs() < below).count());
  }

 private:
  Eigen::ArrayXf x_, y_, z_;
};

}  // namespace

pcl::Indices ransac_plane(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud,
                          const pcl::Indices& pixels, double threshold, int iterations) {
  const auto model = std::make_shared<ContiguousPlaneModel>(cloud, pixels);
  pcl::RandomSampleConsensus<pcl::PointXYZ> sac(model, threshold);
  sac.setMaxIterations(iterations);
  pcl::Indices inliers;
  if (!sac.computeModel(0)) return inliers;
  sac.getInliers(inliers);
  Eigen::VectorXf coefficients, refined;
  sac.getModelCoefficients(coefficients);
  model->optimizeModelCoefficients(inliers, coefficients, refined);
  model->selectWithinDistance(refined, threshold, inliers);
  return inliers;
}

std::vector<Eigen::Vector3d> voxel_downsample(const std::vector<Eigen::Vector3d>& points,
                                              double cell) {
  struct Sum {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::size_t n = 0;
    std::size_t order = 0;
  };
  auto key = [cell](const Eigen::Vector3d& p) {
    const auto k = [cell](double v) { return static_cast<std::int64_t>(std::floor(v / cell)); };
    // 21 bits an axis: cells within +-10^6 of the origin (10 km at 1 cm), checked by the caller's
    // span limits (kMaxAbsCoordinate).
    return ((k(p.x()) & 0x1FFFFF) << 42) | ((k(p.y()) & 0x1FFFFF) << 21) | (k(p.z()) & 0x1FFFFF);
  };
  std::unordered_map<std::int64_t, Sum> cells;
  cells.reserve(points.size() / 4 + 1);
  for (const auto& p : points) {
    auto [it, added] = cells.try_emplace(key(p));
    if (added) it->second.order = cells.size();
    it->second.sum += p;
    ++it->second.n;
  }
  std::vector<std::pair<std::size_t, Eigen::Vector3d>> ordered;  // first-seen order: deterministic
  ordered.reserve(cells.size());
  for (const auto& [k, s] : cells) ordered.emplace_back(s.order, s.sum / static_cast<double>(s.n));
  std::sort(ordered.begin(), ordered.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Eigen::Vector3d> out;
  out.reserve(ordered.size());
  for (const auto& [o, p] : ordered) out.push_back(p);
  return out;
}

double occupied_volume(const std::vector<Eigen::Vector3d>& points, double cell) {
  return static_cast<double>(voxel_downsample(points, cell).size()) * cell * cell * cell;
}

OrganizedSegments segment_organized(const Scan& scan, const std::vector<bool>& valid,
                                    const SceneBuildOptions& o) {
  const std::size_t n = scan.width * scan.height;
  if (scan.height <= 1 || n != scan.points_W.size() || valid.size() != n)
    throw InputError("scene build: segment_organized needs an organized scan");
  // In the sensor frame: the integral images and the depth-dependent distances use the depth.
  const Eigen::Isometry3f X_SW = scan.X_WS.inverse().cast<float>();
  Cloud::Ptr cloud(
      new Cloud(static_cast<std::uint32_t>(scan.width), static_cast<std::uint32_t>(scan.height)));
  cloud->is_dense = false;
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  std::size_t valid_count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    auto& q = (*cloud)[i];
    if (valid[i]) {
      q.getVector3fMap() = X_SW * scan.points_W[i];
      ++valid_count;
    } else {
      q.x = q.y = q.z = kNaN;
    }
  }
  OrganizedSegments out;
  if (valid_count == 0) return out;

  const QuietPcl quiet;
  Normals::Ptr normals(new Normals);
  {
    pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
    ne.setMaxDepthChangeFactor(0.02f);
    ne.setNormalSmoothingSize(static_cast<float>(kNormalSmoothing));
    ne.setInputCloud(cloud);
    ne.compute(*normals);
  }

  // Planes: PCL's defaults for the demo (3 degrees, 2 cm), planes of at least a share of the
  // valid points are support planes.
  const auto min_plane = static_cast<unsigned>(
      std::max(1.0, std::ceil(o.plane_min_share * static_cast<double>(valid_count))));
  std::vector<pcl::PlanarRegion<pcl::PointXYZ>,
              Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>>
      regions;
  std::vector<pcl::ModelCoefficients> coefficients;
  std::vector<pcl::PointIndices> inliers, label_indices, boundaries;
  Labels::Ptr plane_labels(new Labels);
  std::vector<bool> usable(n, false);
  for (std::size_t i = 0; i < n; ++i) usable[i] = valid[i];
  if (o.remove_planes) {
    pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
    // Small regions too: a wall behind furniture comes in pieces, merged below.
    mps.setMinInliers(std::max(200u, static_cast<unsigned>(valid_count / 200)));
    // PCL's default (0.001) refuses the noisy walls of a room at 4-5 m.
    mps.setMaximumCurvature(0.01);
    mps.setAngularThreshold(o.plane_angle_deg * std::numbers::pi / 180.0);
    mps.setDistanceThreshold(o.plane_distance);
    mps.setInputNormals(normals);
    mps.setInputCloud(cloud);
    mps.segmentAndRefine(regions, coefficients, inliers, plane_labels, label_indices, boundaries);
  }
  const Eigen::Isometry3d X_WS = scan.X_WS;
  // Kinect-like depth noise: about 2 sigma of the depth at z metres, on top of plane_distance.
  const auto tolerance = [&](float z) {
    return static_cast<float>(o.plane_distance) + 0.004f * z * z;
  };
  // The plane through a set of pixels (PCA), normal towards the sensor (the origin of S).
  const auto fit = [&](const std::vector<int>& idx) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const int i : idx)
      mean += (*cloud)[static_cast<std::size_t>(i)].getVector3fMap().cast<double>();
    mean /= static_cast<double>(idx.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const int i : idx) {
      const Eigen::Vector3d d =
          (*cloud)[static_cast<std::size_t>(i)].getVector3fMap().cast<double>() - mean;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3d normal = eig.eigenvectors().col(0).normalized();
    double d = -normal.dot(mean);
    if (d < 0.0) {
      normal = -normal;
      d = -d;
    }
    Eigen::Vector4f c;
    c << normal.cast<float>(), static_cast<float>(d);
    return std::pair<Eigen::Vector4f, Eigen::Vector3f>(c, mean.cast<float>());
  };
  // The RMS distance of the pixels to their plane [m]: its thickness as the sensor saw it (noise,
  // a warped board, the depth camera's own distortion).
  const auto spread = [&](const std::vector<int>& idx, const Eigen::Vector4f& plane) {
    double sum = 0.0;
    for (const int i : idx) {
      const double e =
          plane.head<3>().dot((*cloud)[static_cast<std::size_t>(i)].getVector3fMap()) + plane.w();
      sum += e * e;
    }
    return static_cast<float>(
        std::sqrt(sum / static_cast<double>(std::max<std::size_t>(idx.size(), 1))));
  };
  // A wall behind furniture, a floor between chairs come as several regions: merge the regions
  // of one plane (normals within 10 degrees, each centroid on the other's plane).
  struct Merged {
    std::vector<int> indices;
    Eigen::Vector4f plane;
    Eigen::Vector3f centroid;
  };
  std::vector<Merged> merged;
  std::vector<std::size_t> order(inliers.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return inliers[a].indices.size() > inliers[b].indices.size();
  });
  const float cos_merge = std::cos(10.0f * std::numbers::pi_v<float> / 180.0f);
  for (const std::size_t k : order) {
    if (inliers[k].indices.size() < 3) continue;
    const auto [plane, centroid] = fit(inliers[k].indices);
    Merged* into = nullptr;
    for (auto& m : merged) {
      if (m.plane.head<3>().dot(plane.head<3>()) < cos_merge) continue;
      if (std::abs(m.plane.head<3>().dot(centroid) + m.plane.w()) > tolerance(centroid.z()))
        continue;
      if (std::abs(plane.head<3>().dot(m.centroid) + plane.w()) > tolerance(m.centroid.z()))
        continue;
      into = &m;
      break;
    }
    if (into == nullptr) {
      merged.push_back({inliers[k].indices, plane, centroid});
      continue;
    }
    into->indices.insert(into->indices.end(), inliers[k].indices.begin(), inliers[k].indices.end());
    std::tie(into->plane, into->centroid) = fit(into->indices);
  }
  std::stable_sort(merged.begin(), merged.end(), [](const Merged& a, const Merged& b) {
    return a.indices.size() > b.indices.size();
  });
  // A support plane bounds the scene: a table, a floor, a wall has (nearly) nothing behind it,
  // while the top of a box on a table has the table behind it. "Behind" is measured against the
  // plane's own thickness (3 times the larger of its RMS spread and the sensor's depth noise at
  // the point), not the inlier distance: a flat box's top 2-3 cm above the table is within the
  // inlier distance of the table's plane but far beyond the thickness of either surface. And it
  // supports something: a lone panel with nothing in front of it is the object, not its support.
  // Checked on every 4th pixel.
  std::vector<Eigen::Vector4f> planes_S;  // kept planes in the sensor frame
  std::vector<float> thickness_S;         // and their RMS spread [m]
  const auto add_plane = [&](FoundPlane plane, const Eigen::Vector4f& plane_S, float thickness) {
    planes_S.push_back(plane_S);
    thickness_S.push_back(thickness);
    const Eigen::Vector3d n_W = X_WS.linear() * plane_S.head<3>().cast<double>();
    const double d_W = static_cast<double>(plane_S.w()) - n_W.dot(X_WS.translation());
    plane.coefficients_W << n_W, d_W;
    out.planes.push_back(std::move(plane));
  };
  const auto bounds_the_scene = [&](const Eigen::Vector4f& plane, float thickness) {
    std::size_t sampled = 0, behind = 0, in_front = 0;
    for (std::size_t i = 0; i < n; i += 4) {
      if (!usable[i]) continue;
      const Eigen::Vector3f q = (*cloud)[i].getVector3fMap();
      ++sampled;
      const float side = plane.head<3>().dot(q) + plane.w();
      if (side < -3.0f * std::max(thickness, depth_sigma(q.z()))) ++behind;
      if (side > tolerance(q.z())) ++in_front;
    }
    const double all = static_cast<double>(std::max<std::size_t>(sampled, 1));
    return static_cast<double>(behind) <= o.plane_max_behind * all &&
           static_cast<double>(in_front) >= kMinSupportedShare * all;
  };
  for (const auto& m : merged) {
    if (m.indices.size() < min_plane) continue;
    const float thickness = spread(m.indices, m.plane);
    if (!bounds_the_scene(m.plane, thickness)) continue;
    FoundPlane plane;
    std::vector<std::size_t> front;  // the plane's pixels, then those it grows into
    for (const int i : m.indices) {
      const auto idx = static_cast<std::size_t>(i);
      if (!usable[idx]) continue;
      usable[idx] = false;
      front.push_back(idx);
    }
    // The plane's surface goes on into the strip where the smoothed normals bend towards an
    // object standing on it (which the plane segmentation's normal test leaves out): at most
    // the normals' smoothing window wide, and only while the pixels stay within the sensor's
    // noise of the plane (3 sigma), where depth cannot tell them from it. Left alone the strip
    // joins the object and widens its box across the table. The bottom millimetres of the
    // object go with it, as they would to any geometric rule.
    std::vector<std::uint8_t> steps(front.size(), 0);  // pixels from the plane's own
    for (std::size_t f = 0; f < front.size(); ++f) {
      if (steps[f] >= kNormalSmoothing) continue;
      const std::size_t i = front[f];
      const std::size_t r = i / scan.width, c = i % scan.width;
      const std::size_t neighbours[4] = {c > 0 ? i - 1 : i, c + 1 < scan.width ? i + 1 : i,
                                         r > 0 ? i - scan.width : i,
                                         r + 1 < scan.height ? i + scan.width : i};
      for (const std::size_t j : neighbours) {
        if (!usable[j]) continue;
        const Eigen::Vector3f q = (*cloud)[j].getVector3fMap();
        if (std::abs(m.plane.head<3>().dot(q) + m.plane.w()) > 3.0f * depth_sigma(q.z())) continue;
        usable[j] = false;
        front.push_back(j);
        steps.push_back(static_cast<std::uint8_t>(steps[f] + 1));
      }
    }
    for (const std::size_t idx : front) plane.points_W.push_back(scan.points_W[idx].cast<double>());
    if (plane.points_W.empty()) continue;
    add_plane(std::move(plane), m.plane, thickness);
  }

  // Objects: connected components of what the planes left.
  Labels labels;
  label_indices.clear();
  {
    auto comparator = std::make_shared<ObjectComparator>(
        normals, usable, static_cast<float>(o.organized_distance),
        static_cast<float>(std::cos(o.concavity_tolerance_deg * std::numbers::pi / 180.0)));
    comparator->setInputCloud(cloud);
    pcl::OrganizedConnectedComponentSegmentation<pcl::PointXYZ, pcl::Label> occ(comparator);
    occ.setInputCloud(cloud);
    occ.segment(labels, label_indices);
  }
  // Fragments of a support plane that the plane segmentation left (its edges, strips between
  // occlusion shadows, a far wall's pieces between the furniture in front of it): most of their
  // points lie within the plane's thickness (as in the "behind" test), where depth cannot tell
  // them from it; a flat object (a lid, a book) 1-2 cm high stands out of it. The plane a set of
  // points (sensor frame) lies on, or none.
  const auto on_plane = [&](std::size_t p, const pcl::PointXYZ& q) {
    return std::abs(planes_S[p].head<3>().dot(q.getVector3fMap()) + planes_S[p].w()) <
           3.0f * std::max(thickness_S[p], depth_sigma(q.z));
  };
  // The kept plane holding most of the points, and how many it holds.
  const auto best_plane_of = [&](const Cloud& sensor_points) {
    std::size_t best_plane = planes_S.size(), best_on = 0;
    for (std::size_t p = 0; p < planes_S.size(); ++p) {
      std::size_t on = 0;
      for (const auto& q : sensor_points) on += on_plane(p, q) ? 1 : 0;
      if (on > best_on) {
        best_on = on;
        best_plane = p;
      }
    }
    return std::pair(best_plane, best_on);
  };
  const auto plane_of_fragment = [&](const Cloud& sensor_points) -> std::optional<std::size_t> {
    const auto [best_plane, best_on] = best_plane_of(sensor_points);
    if (best_plane < planes_S.size() &&
        static_cast<double>(best_on) >= 0.8 * static_cast<double>(sensor_points.size()))
      return best_plane;
    return std::nullopt;
  };
  const auto to_plane = [&](std::size_t p, const std::vector<Eigen::Vector3d>& points) {
    auto& target = out.planes[p].points_W;
    target.insert(target.end(), points.begin(), points.end());
  };
  // A room's walls at 4-5 m, where the depth noise (4 cm) hides the corner between two of them:
  // the far wall's remainder and a side wall seen at a grazing angle come as one component,
  // neither on one plane nor an object (office1's left wall and the left half of its back wall,
  // 40,000 pixels). A component of at least a support plane's share of the points gives its
  // points on a kept plane to that plane when they are a quarter of it or more; the rest, while
  // it holds a support plane's share, is searched for a plane of its own (RANSAC at 3 sigma of
  // the depth noise at its median depth), kept when it is one: that share of inliers, 1 m^2 or
  // more (a box's face is not a wall), bounding the scene as a support plane does. `pixels`
  // keeps what is left.
  const auto split_off_walls = [&](std::vector<int>& pixels) {
    Cloud fragment;
    for (const int i : pixels) fragment.push_back((*cloud)[static_cast<std::size_t>(i)]);
    const auto [best, best_on] = best_plane_of(fragment);
    if (best < planes_S.size() && 4 * best_on >= pixels.size()) {
      std::vector<int> rest;
      std::vector<Eigen::Vector3d> onto;
      for (const int i : pixels) {
        const auto j = static_cast<std::size_t>(i);
        if (on_plane(best, (*cloud)[j])) {
          onto.push_back(scan.points_W[j].cast<double>());
          usable[j] = false;
        } else {
          rest.push_back(i);
        }
      }
      to_plane(best, onto);
      pixels = std::move(rest);
    }
    for (int found = 0; found < 4 && 2 * pixels.size() >= min_plane; ++found) {
      std::vector<float> depths;
      for (const int i : pixels) depths.push_back((*cloud)[static_cast<std::size_t>(i)].z);
      std::nth_element(depths.begin(),
                       depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2),
                       depths.end());
      // Deterministic: PCL seeds RANSAC with a constant.
      const pcl::Indices wall =
          ransac_plane(cloud, pixels, 3.0 * depth_sigma(depths[depths.size() / 2]), 200);
      if (2 * wall.size() < min_plane) return;
      const auto [plane_S, centroid] = fit(wall);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (const int i : wall) {
        const Eigen::Vector3d d =
            ((*cloud)[static_cast<std::size_t>(i)].getVector3fMap() - centroid).cast<double>();
        cov += d * d.transpose();
      }
      cov /= static_cast<double>(wall.size());
      const Eigen::Vector3d extent =
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues();
      // A uniform rectangle of sides a, b has variances a^2/12 and b^2/12.
      if (12.0 * std::sqrt(extent(1) * extent(2)) < kMinWallArea) return;
      const float thickness = spread(wall, plane_S);
      if (!bounds_the_scene(plane_S, thickness)) return;
      FoundPlane plane;
      std::vector<bool> in_wall(n, false);
      for (const int i : wall) {
        const auto j = static_cast<std::size_t>(i);
        in_wall[j] = true;
        usable[j] = false;
        plane.points_W.push_back(scan.points_W[j].cast<double>());
      }
      add_plane(std::move(plane), plane_S, thickness);
      std::erase_if(pixels, [&](int i) { return in_wall[static_cast<std::size_t>(i)]; });
    }
  };
  for (std::size_t k = 0; k < label_indices.size(); ++k) {
    std::vector<int> pixels;
    for (const int i : label_indices[k].indices) {
      if (usable[static_cast<std::size_t>(i)]) pixels.push_back(i);
    }
    if (pixels.empty()) continue;
    if (o.remove_planes && pixels.size() >= min_plane) split_off_walls(pixels);
    std::vector<Eigen::Vector3d> points;
    Cloud sensor_points;
    points.reserve(pixels.size());
    for (const int i : pixels) {
      const auto j = static_cast<std::size_t>(i);
      points.push_back(scan.points_W[j].cast<double>());
      sensor_points.push_back((*cloud)[j]);
    }
    if (points.empty()) continue;
    if (const auto p = plane_of_fragment(sensor_points)) {
      to_plane(*p, points);
      continue;
    }
    // A segment needs min_cluster_size cells, and at least the pixels of one normal window: a
    // smaller one has no normal of its own (its pixels' normals are its surroundings'), so
    // neither the plane nor the convexity test could place it -- at a room's far wall, patches
    // of a few dozen pixels are the depth noise's own relief (4 cm at 5 m), not objects.
    if (points.size() < kNormalSmoothing * kNormalSmoothing ||
        voxel_downsample(points, o.voxel).size() < o.min_cluster_size) {
      out.points_in_small_segments += points.size();
      continue;
    }
    if (!o.split_convex) {
      out.objects.push_back(std::move(points));
      continue;
    }
    // Touching objects: the convex parts of the component, each an object when large enough;
    // a small part (a handle, a strip of an edge) joins the part nearest its centroid. A part
    // lying on a support plane is a piece of it (a wall's remainder that LCCP cuts from the
    // furniture in front of it).
    const auto part = convex_parts(sensor_points, o);
    const std::size_t parts = part.empty() ? 0 : *std::max_element(part.begin(), part.end()) + 1;
    std::vector<std::vector<Eigen::Vector3d>> pieces(parts);
    std::vector<Cloud> sensor_pieces(parts);
    for (std::size_t i = 0; i < points.size(); ++i) {
      pieces[part[i]].push_back(points[i]);
      sensor_pieces[part[i]].push_back(sensor_points[i]);
    }
    std::vector<std::size_t> big;
    for (std::size_t q = 0; q < parts; ++q) {
      // A part of its own needs min_cluster_size cells and a tenth of the component: LCCP also
      // cuts a box's bevelled edge or a cup's rim off, which must not become objects.
      if (pieces[q].size() >= kNormalSmoothing * kNormalSmoothing &&
          voxel_downsample(pieces[q], o.voxel).size() >= o.min_cluster_size &&
          10 * pieces[q].size() >= points.size())
        big.push_back(q);
    }
    if (big.size() <= 1) {
      out.objects.push_back(std::move(points));
      continue;
    }
    std::vector<std::size_t> kept;  // big parts not on a plane
    for (const std::size_t q : big) {
      if (const auto p = plane_of_fragment(sensor_pieces[q])) {
        to_plane(*p, pieces[q]);
        pieces[q].clear();
      } else {
        kept.push_back(q);
      }
    }
    if (kept.empty()) continue;
    std::vector<Eigen::Vector3d> centres;
    for (const std::size_t q : kept) {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const auto& pt : pieces[q]) c += pt;
      centres.push_back(c / static_cast<double>(pieces[q].size()));
    }
    for (std::size_t q = 0; q < parts; ++q) {
      if (std::find(big.begin(), big.end(), q) != big.end() || pieces[q].empty()) continue;
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const auto& pt : pieces[q]) c += pt;
      c /= static_cast<double>(pieces[q].size());
      std::size_t best = 0;
      for (std::size_t b = 1; b < kept.size(); ++b) {
        if ((centres[b] - c).squaredNorm() < (centres[best] - c).squaredNorm()) best = b;
      }
      auto& target = pieces[kept[best]];
      target.insert(target.end(), pieces[q].begin(), pieces[q].end());
    }
    for (const std::size_t q : kept) out.objects.push_back(std::move(pieces[q]));
  }
  std::stable_sort(out.objects.begin(), out.objects.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  std::size_t assigned = out.points_in_small_segments;
  for (const auto& p : out.planes) assigned += p.points_W.size();
  for (const auto& obj : out.objects) assigned += obj.size();
  out.points_unsegmented = valid_count - std::min(valid_count, assigned);
  return out;
}

}  // namespace sightline::perception::internal
