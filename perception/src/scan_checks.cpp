// Input sanity before any work (units, spans, memory, octree keys) and the target warnings. PCL's
// kd-tree measures the point spacing; OctoMap's own coordToKeyChecked decides what it can place.
#include "sightline/perception/scan_checks.hpp"

#include <octomap/OcTree.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <unordered_set>

#include "pcl_console_internal.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh.hpp"
#include "sightline/perception/scene_build.hpp"

namespace sightline::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string scan_name(const Scan& scan, std::size_t index) {
  return scan.source.empty() ? "scan " + std::to_string(index + 1) : "scan " + scan.source.string();
}

std::string point_text(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s << std::setprecision(6) << '(' << p.x() << ", " << p.y() << ", " << p.z() << ')';
  return s.str();
}

std::string number_text(double v, int digits = 4) {
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

std::string bytes_text(double bytes) {
  return bytes >= 1e9 ? number_text(bytes / 1e9, 3) + " GB" : number_text(bytes / 1e6, 3) + " MB";
}

// Bytes per point of the build's copies: the merged cloud (16), the per-scan copy (12), the voxel
// grid's index pairs and output (24), the kd-trees of outlier removal and clustering (~48).
constexpr double kBytesPerPoint = 100.0;
// Bytes per distinct octree cell the rays touch: the key sets of the ray casting (~32 each, two)
// and the tree's nodes before pruning (~40 a leaf).
constexpr double kBytesPerCell = 100.0;
// PCL's VoxelGrid indexes voxels with 32-bit integers and returns its input unfiltered beyond.
constexpr double kMaxVoxelCells = 2.0e9;

// The point where the octree's ray from `origin` to `p` ends (OctoMap truncates rays at
// max_range > 0).
Eigen::Vector3d ray_end(const Eigen::Vector3d& origin, const Eigen::Vector3d& p, double max_range) {
  const Eigen::Vector3d d = p - origin;
  const double length = d.norm();
  if (max_range > 0.0 && length > max_range) return origin + d * (max_range / length);
  return p;
}

}  // namespace

double metres_per(Units units) { return units == Units::mm ? 1e-3 : 1.0; }

void scale_to_metres(Scan& scan, Units units, bool pose_from_file) {
  const double s = metres_per(units);
  if (s == 1.0) return;
  const Eigen::Isometry3d X_SW = scan.X_WS.inverse();
  Eigen::Isometry3d X_WS = scan.X_WS;
  if (pose_from_file) X_WS.translation() *= s;
  // World to rescaled world: p_W' = X_WS' (s p_S), p_S = X_SW p_W.
  const Eigen::Affine3d scale =
      Eigen::Affine3d(X_WS.matrix()) * Eigen::Scaling(s) * Eigen::Affine3d(X_SW.matrix());
  for (auto& p : scan.points_W) {
    if (p.allFinite()) p = (scale * p.cast<double>()).cast<float>();
  }
  scan.X_WS = X_WS;
}

ScanFacts scan_facts(const std::vector<Eigen::Vector3f>& points) {
  ScanFacts facts;
  facts.points = points.size();
  if (points.size() < 2) return facts;
  std::vector<float> axis(points.size());
  for (int a = 0; a < 3; ++a) {
    for (std::size_t i = 0; i < points.size(); ++i) axis[i] = points[i][a];
    const auto lo = static_cast<std::ptrdiff_t>(0.005 * static_cast<double>(axis.size() - 1));
    const auto hi = static_cast<std::ptrdiff_t>(0.995 * static_cast<double>(axis.size() - 1));
    std::nth_element(axis.begin(), axis.begin() + lo, axis.end());
    const float low = axis[static_cast<std::size_t>(lo)];
    std::nth_element(axis.begin(), axis.begin() + hi, axis.end());
    facts.span[a] = static_cast<double>(axis[static_cast<std::size_t>(hi)]) - low;
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(points.size());
  for (const auto& p : points) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  const internal::QuietPcl quiet;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  constexpr std::size_t kSamples = 1000;
  const std::size_t stride = std::max<std::size_t>(1, points.size() / kSamples);
  std::vector<double> spacing;
  pcl::Indices near(8);
  std::vector<float> d2(8);
  for (std::size_t i = 0; i < points.size(); i += stride) {
    const int found = tree.nearestKSearch(cloud->points[i], 8, near, d2);
    // The nearest point other than copies of this one (organized scans repeat points).
    for (int k = 0; k < found; ++k) {
      if (d2[static_cast<std::size_t>(k)] > 0.0f) {
        spacing.push_back(std::sqrt(static_cast<double>(d2[static_cast<std::size_t>(k)])));
        break;
      }
    }
  }
  if (!spacing.empty()) {
    const auto mid = spacing.begin() + static_cast<std::ptrdiff_t>(spacing.size() / 2);
    std::nth_element(spacing.begin(), mid, spacing.end());
    facts.median_spacing = *mid;
  }
  return facts;
}

bool looks_like_millimetres(const ScanFacts& f) {
  // Read as metres: more than 50 m across with neighbours more than 0.25 m apart (a depth
  // camera or a laser scanner samples millimetres to centimetres apart at working range); read
  // as millimetres: under 100 m across, under 5 cm apart. A pre-downsampled metre-scale map
  // (10 cm cells) stays below the spacing bound.
  const double span = f.span.maxCoeff();
  return span > 50.0 && f.median_spacing > 0.25 && span * 1e-3 <= 100.0 &&
         f.median_spacing * 1e-3 <= 0.05;
}

MemoryEstimate estimate_memory(const std::vector<Scan>& scans,
                               const std::vector<std::vector<Eigen::Vector3f>>& points_per_scan,
                               const SceneBuildOptions& options) {
  MemoryEstimate m;
  const double res = options.octree_resolution;
  std::size_t total_points = 0;
  double cells = 0.0;
  for (std::size_t s = 0; s < scans.size() && s < points_per_scan.size(); ++s) {
    const auto& points = points_per_scan[s];
    total_points += points.size();
    if (points.empty()) continue;
    const Eigen::Vector3d origin = scans[s].X_WS.translation();
    // Distinct endpoint cells (what the rays end in) and the mean ray length in cells: the rays
    // of a surface patch of E cells at L cells from the sensor sweep a cone of about E L / 3
    // cells; never more than the cells of the box around the sensor and the points.
    std::unordered_set<std::uint64_t> endpoints;
    endpoints.reserve(points.size());
    double length = 0.0;
    Eigen::AlignedBox3d box(origin);
    for (const auto& p : points) {
      const Eigen::Vector3d end = ray_end(origin, p.cast<double>(), options.octree_max_range);
      box.extend(end);
      length += (end - origin).norm() / res;
      const Eigen::Array3d k = (end.array() / res).floor();
      const auto key = [](double v) {
        return static_cast<std::uint64_t>(static_cast<std::int64_t>(v) & 0x1fffff);
      };
      endpoints.insert(key(k.x()) | key(k.y()) << 21 | key(k.z()) << 42);
    }
    const double e = static_cast<double>(endpoints.size());
    const double mean_length = length / static_cast<double>(points.size());
    const Eigen::Array3d extent = box.sizes().array() / res + 1.0;
    cells += std::min(e * (mean_length / 3.0 + 1.0), extent.prod());
  }
  m.points = kBytesPerPoint * static_cast<double>(total_points);
  m.octree_cells = static_cast<std::size_t>(std::min(cells, 1e18));
  m.octree = kBytesPerCell * cells;
  return m;
}

void check_scans(const std::vector<Scan>& scans,
                 const std::vector<std::vector<Eigen::Vector3f>>& points_per_scan,
                 const SceneBuildOptions& options) {
  const double res = options.octree_resolution;
  const double reach = 32768.0 * res;  // OctoMap's 16-bit keys: cells -32768 .. 32767 an axis
  const std::string what_to_do_far =
      ": give the scan's pose in a world frame near its points (FILE@x,y,z,qw,qx,qy,qz), crop "
      "it (--crop), or use a coarser --octree-resolution";
  const octomap::OcTree keys(res);  // empty: used only for its coordToKeyChecked
  octomap::OcTreeKey key;
  auto placeable = [&](const Eigen::Vector3d& p) {
    return keys.coordToKeyChecked(
        octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                         static_cast<float>(p.z())),
        key);
  };
  auto reach_text = [&] {
    return "OctoMap's keys at resolution " + number_text(res) + " m reach +-" +
           number_text(reach, 6) + " m from the world origin";
  };

  Eigen::AlignedBox3d all;
  for (std::size_t s = 0; s < scans.size() && s < points_per_scan.size(); ++s) {
    const Scan& scan = scans[s];
    const auto& points = points_per_scan[s];
    const Eigen::Vector3d origin = scan.X_WS.translation();
    if (!placeable(origin)) {
      throw InputError(scan_name(scan, s) + ": the sensor origin (VIEWPOINT) " +
                       point_text(origin) + " is " + number_text(origin.norm(), 6) +
                       " m from the world origin, beyond what the octree can place (" +
                       reach_text() + ")" + what_to_do_far);
    }
    if (options.detect_millimetres && !points.empty()) {
      const ScanFacts f = scan_facts(points);
      if (looks_like_millimetres(f)) {
        throw InputError(scan_name(scan, s) + ": the points span " + number_text(f.span.x()) +
                         " x " + number_text(f.span.y()) + " x " + number_text(f.span.z()) +
                         " m with neighbours " + number_text(f.median_spacing, 3) +
                         " m apart: the scan looks like millimetres read as metres; pass "
                         "--units mm (or --units m if it really is in metres)");
      }
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d end =
          ray_end(origin, points[i].cast<double>(), options.octree_max_range);
      all.extend(points[i].cast<double>());
      if (!placeable(end)) {
        throw InputError(
            scan_name(scan, s) + ": a point at " + point_text(points[i].cast<double>()) +
            " m is beyond what the octree can place (" + reach_text() + ")" + what_to_do_far);
      }
    }
  }
  if (!all.isEmpty()) {
    const Eigen::Array3d cells = (all.sizes().array() / options.voxel).floor() + 1.0;
    if (cells.prod() > kMaxVoxelCells) {
      throw InputError("scene build: the points span " + number_text(all.sizes().x()) + " x " +
                       number_text(all.sizes().y()) + " x " + number_text(all.sizes().z()) +
                       " m, " + number_text(cells.prod(), 3) + " cells of the voxel grid at " +
                       number_text(options.voxel) +
                       " m (PCL's limit is 2e9): crop them (--crop) "
                       "or use a larger --voxel; if the scans are in millimetres, pass --units mm");
    }
  }
  const MemoryEstimate m = estimate_memory(scans, points_per_scan, options);
  if (m.total() > options.max_memory_gb * 1e9) {
    std::string names;
    for (std::size_t s = 0; s < scans.size(); ++s)
      names += (s == 0 ? "" : ", ") + scan_name(scans[s], s);
    throw InputError("scene build (" + names + "): would need about " + bytes_text(m.total()) +
                     " (octree " + bytes_text(m.octree) + " for about " +
                     number_text(static_cast<double>(m.octree_cells), 3) + " cells at " +
                     number_text(res) + " m, points " + bytes_text(m.points) +
                     "), more than the limit of " + bytes_text(options.max_memory_gb * 1e9) +
                     ": crop the scans (--crop), use a coarser --octree-resolution or a shorter "
                     "--octree-max-range, or raise --max-memory; if the scans are in "
                     "millimetres, pass --units mm");
  }
}

// ---- target warnings ------------------------------------------------------------------------

namespace {
constexpr int kAzimuthCells = 180;   // 2 degrees
constexpr int kElevationCells = 90;  // 2 degrees

int direction_cell(const Eigen::Vector3d& d) {
  const double r = d.norm();
  const double azimuth = std::atan2(d.y(), d.x());                       // [-pi, pi]
  const double elevation = std::asin(std::clamp(d.z() / r, -1.0, 1.0));  // [-pi/2, pi/2]
  const int a = std::clamp(static_cast<int>((azimuth + kPi) / (2 * kPi) * kAzimuthCells), 0,
                           kAzimuthCells - 1);
  const int e = std::clamp(static_cast<int>((elevation + kPi / 2) / kPi * kElevationCells), 0,
                           kElevationCells - 1);
  return a * kElevationCells + e;
}

// Least squares y = slope x + offset; the RMS residual.
struct LineFit {
  double slope = 0, offset = 0, rms = std::numeric_limits<double>::infinity();
};
LineFit fit_line(const std::vector<std::pair<double, double>>& xy) {
  LineFit f;
  if (xy.size() < 10) return f;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& [x, y] : xy) {
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double n = static_cast<double>(xy.size());
  const double det = n * sxx - sx * sx;
  if (!(std::abs(det) > 1e-12)) return f;
  f.slope = (n * sxy - sx * sy) / det;
  f.offset = (sy - f.slope * sx) / n;
  double ss = 0;
  for (const auto& [x, y] : xy) ss += (y - f.slope * x - f.offset) * (y - f.slope * x - f.offset);
  f.rms = std::sqrt(ss / n);
  return f;
}
}  // namespace

ScanView::ScanView(const Scan& scan) : X_SW_(scan.X_WS.inverse()) {
  const std::size_t n = scan.points_W.size();
  const bool organized = scan.height > 1 && scan.width * scan.height == n;
  if (organized) {
    // Which way the camera looks: the side of z = 0 most points are on.
    std::size_t positive = 0, negative = 0;
    for (const auto& p : scan.points_W) {
      if (!p.allFinite()) continue;
      const double z = (X_SW_ * p.cast<double>()).z();
      positive += z > 0 ? 1 : 0;
      negative += z < 0 ? 1 : 0;
    }
    forward_ = positive >= negative ? 1.0 : -1.0;
    // The pixel grid against x/z and y/z: u = fx x/z + cx, v = fy y/z + cy.
    std::vector<std::pair<double, double>> us, vs;
    const std::size_t stride = std::max<std::size_t>(1, n / 20000);
    for (std::size_t i = 0; i < n; i += stride) {
      const auto& p = scan.points_W[i];
      if (!p.allFinite()) continue;
      const Eigen::Vector3d q = X_SW_ * p.cast<double>();
      const double z = forward_ * q.z();
      if (!(z > 1e-6)) continue;
      us.emplace_back(q.x() / z, static_cast<double>(i % scan.width));
      vs.emplace_back(q.y() / z, static_cast<double>(i / scan.width));
    }
    const LineFit u = fit_line(us), v = fit_line(vs);
    if (u.rms < 2.0 && v.rms < 2.0 && u.slope != 0.0 && v.slope != 0.0) {
      pinhole_ = true;
      fx_ = u.slope;
      cx_ = u.offset;
      fy_ = v.slope;
      cy_ = v.offset;
      width_ = static_cast<double>(scan.width);
      height_ = static_cast<double>(scan.height);
      return;
    }
  }
  std::vector<bool> hit(kAzimuthCells * kElevationCells, false);
  for (const auto& p : scan.points_W) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3d d = X_SW_ * p.cast<double>();
    if (d.norm() > 0.0) hit[static_cast<std::size_t>(direction_cell(d))] = true;
  }
  directions_.assign(hit.size(), false);
  for (int a = 0; a < kAzimuthCells; ++a) {
    for (int e = 0; e < kElevationCells; ++e) {
      if (!hit[static_cast<std::size_t>(a * kElevationCells + e)]) continue;
      for (int da = -1; da <= 1; ++da) {
        for (int de = -1; de <= 1; ++de) {
          const int aa = (a + da + kAzimuthCells) % kAzimuthCells;  // azimuth wraps
          const int ee = std::clamp(e + de, 0, kElevationCells - 1);
          directions_[static_cast<std::size_t>(aa * kElevationCells + ee)] = true;
        }
      }
    }
  }
}

bool ScanView::in_front(const Eigen::Vector3d& p_W) const {
  return !pinhole_ || forward_ * (X_SW_ * p_W).z() > 0.0;
}

bool ScanView::sees(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d q = X_SW_ * p_W;
  if (pinhole_) {
    const double z = forward_ * q.z();
    if (!(z > 0.0)) return false;
    const double u = fx_ * q.x() / z + cx_, v = fy_ * q.y() / z + cy_;
    return u >= -0.5 && u <= width_ - 0.5 && v >= -0.5 && v <= height_ - 0.5;
  }
  if (!(q.norm() > 0.0)) return true;  // at the sensor
  return directions_[static_cast<std::size_t>(direction_cell(q))];
}

bool inside_mesh(const geometry::TriangleMesh& mesh, const Eigen::Vector3d& p) {
  // Generalized winding number: the solid angles of the faces seen from p (A. Van Oosterom,
  // J. Strackee, IEEE Trans. Biomed. Eng. 30(2), 1983), 4 pi inside a closed outward mesh.
  double omega = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]] - p, b = mesh.vertices[t[1]] - p,
                          c = mesh.vertices[t[2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    omega += 2.0 * std::atan2(num, den);
  }
  return omega / (4.0 * kPi) > 0.5;
}

std::vector<TargetWarning> target_warnings(const std::vector<Scan>& scans,
                                           const std::vector<geometry::Occluder>& objects,
                                           const std::vector<Eigen::Vector3d>& targets_W) {
  std::vector<TargetWarning> warnings;
  if (targets_W.empty()) return warnings;
  std::vector<ScanView> views;
  bool all_cameras = !scans.empty();
  for (const auto& s : scans) {
    views.emplace_back(s);
    all_cameras = all_cameras && views.back().pinhole();
  }
  std::vector<Eigen::AlignedBox3d> boxes;
  for (const auto& o : objects) boxes.push_back(geometry::bounding_box(o.mesh));
  for (std::size_t t = 0; t < targets_W.size(); ++t) {
    const Eigen::Vector3d& p = targets_W[t];
    const std::string name = "target " + std::to_string(t) + " " + point_text(p);
    if (!views.empty()) {
      bool seen = false, in_front = false;
      for (const auto& v : views) {
        seen = seen || v.sees(p);
        in_front = in_front || v.in_front(p);
      }
      if (!seen && all_cameras && !in_front) {
        warnings.push_back({t, TargetProblem::behind_every_camera, "",
                            name + " is behind every camera (" + std::to_string(scans.size()) +
                                " scan" + (scans.size() == 1 ? "" : "s") +
                                "): no scan can have seen it"});
      } else if (!seen) {
        warnings.push_back({t, TargetProblem::outside_every_view, "",
                            name + " is outside every scan's field of view (" +
                                std::to_string(scans.size()) + " scan" +
                                (scans.size() == 1 ? "" : "s") + "): no scan can have seen it"});
      }
    }
    for (std::size_t o = 0; o < objects.size(); ++o) {
      if (!boxes[o].contains(p) || !inside_mesh(objects[o].mesh, p)) continue;
      warnings.push_back({t, TargetProblem::inside_object, objects[o].id,
                          name + " is inside " + objects[o].id + ": no sensor can see it"});
    }
  }
  return warnings;
}

}  // namespace sightline::perception
