#pragma once
/// @file
/// Input sanity before any work: scan units, spans, the memory a build needs and the coordinates
/// OctoMap can address, checked in well under a second before the voxel grid and the octree are
/// built (build_scene calls check_scans); and warnings about targets no scan can have seen.
///
/// Why before: the octree ray-casts every point from its sensor origin, so a scan read in the
/// wrong units (millimetres as metres: a tabletop a kilometre across) or a far sensor origin
/// asks for billions of cells; without the checks the build runs out of memory after minutes,
/// or OctoMap's 16-bit keys wrap and the cells land far from the meshes without a word.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "sightline/geometry/enum_names.hpp"
#include "sightline/geometry/scene.hpp"
#include "sightline/perception/scan.hpp"

namespace sightline::perception {

struct SceneBuildOptions;

/// The length unit of a scan file's coordinates (points and VIEWPOINT).
enum class Units { m, mm };
inline constexpr std::pair<Units, const char*> kUnitsNames[] = {{Units::m, "m"}, {Units::mm, "mm"}};
constexpr const auto& enum_names(Units) { return kUnitsNames; }

/// Metres per unit: 1 or 0.001.
[[nodiscard]] double metres_per(Units units);

/// Rescales a scan read in `units` to metres. The points scale about the sensor (p_W = X_WS *
/// (s p_S)); the sensor position scales too when `pose_from_file` (the VIEWPOINT is in the
/// file's units), not when the pose was given in metres on the command line.
void scale_to_metres(Scan& scan, Units units, bool pose_from_file);

/// What check_scans measured of the points a build would use.
struct ScanFacts {
  /// Robust extent of the scan's points: the 0.5 % to 99.5 % quantiles per axis [m].
  Eigen::Vector3d span = Eigen::Vector3d::Zero();
  /// Median distance from a point to its nearest neighbour, over a deterministic sample [m].
  double median_spacing = 0.0;
  std::size_t points = 0;  ///< points checked (finite, self-filtered, cropped)
};

/// The memory a build is estimated to need [bytes], by its largest consumers.
struct MemoryEstimate {
  double points = 0.0;           ///< the point copies, the voxel grid and the kd-trees
  double octree = 0.0;           ///< the free and occupied cells of ray casting (key sets + nodes)
  std::size_t octree_cells = 0;  ///< the estimated number of distinct cells the rays touch
  [[nodiscard]] double total() const { return points + octree; }
};

/// Measures one scan (`points` are its points that the build keeps).
[[nodiscard]] ScanFacts scan_facts(const std::vector<Eigen::Vector3f>& points);

/// Whether the facts look like a scan in millimetres read as metres: spans of hundreds or
/// thousands of metres with neighbours a metre or more apart, both plausible a thousand times
/// smaller (a scene metres across sampled millimetres apart).
[[nodiscard]] bool looks_like_millimetres(const ScanFacts& facts);

/// The estimate for scans whose kept points are `points_per_scan` (see MemoryEstimate).
[[nodiscard]] MemoryEstimate estimate_memory(
    const std::vector<Scan>& scans,
    const std::vector<std::vector<Eigen::Vector3f>>& points_per_scan,
    const SceneBuildOptions& options);

/// The checks build_scene makes before it allocates the voxel grid or the octree, over the points
/// each scan keeps (finite, self-filtered, cropped; `points_per_scan[s]` for `scans[s]`). Throws
/// InputError naming the scan (its file) and what to do when:
/// - a scan looks as if it were in millimetres (SceneBuildOptions::detect_millimetres; "pass
///   --units mm");
/// - OctoMap cannot address a sensor origin or a point at the octree resolution (its 16-bit keys
///   reach +-32768 cells from the world origin; coordToKeyChecked fails), e.g. a VIEWPOINT 5 km
///   away;
/// - the voxel grid would need more cells than PCL's 32-bit voxel index holds;
/// - the estimated memory exceeds SceneBuildOptions::max_memory_gb.
void check_scans(const std::vector<Scan>& scans,
                 const std::vector<std::vector<Eigen::Vector3f>>& points_per_scan,
                 const SceneBuildOptions& options);

/// Why a target is worth a warning.
enum class TargetProblem {
  behind_every_camera,  ///< behind the image plane of every scan
  outside_every_view,   ///< outside every scan's field of view
  inside_object,        ///< inside an object's closed mesh
};
inline constexpr std::pair<TargetProblem, const char*> kTargetProblemNames[] = {
    {TargetProblem::behind_every_camera, "behind_every_camera"},
    {TargetProblem::outside_every_view, "outside_every_view"},
    {TargetProblem::inside_object, "inside_object"}};
constexpr const auto& enum_names(TargetProblem) { return kTargetProblemNames; }

struct TargetWarning {
  std::size_t target = 0;  ///< index into the targets
  TargetProblem problem = TargetProblem::outside_every_view;
  std::string object;   ///< inside_object: the object's id
  std::string message;  ///< one line for a user, naming the target and its coordinates
};

/// A scan's field of view: a pinhole frustum for an organized scan (its intrinsics fitted to
/// the pixel grid and the points), else the directions its points cover (2-degree cells of
/// azimuth and elevation in the sensor frame, grown by one cell).
class ScanView {
 public:
  explicit ScanView(const Scan& scan);
  /// Whether the world point is in front of the camera (always true without a pinhole model).
  [[nodiscard]] bool in_front(const Eigen::Vector3d& p_W) const;
  /// Whether the world point is in the field of view.
  [[nodiscard]] bool sees(const Eigen::Vector3d& p_W) const;
  /// Whether a pinhole model fitted the scan (organized, residual below two pixels).
  [[nodiscard]] bool pinhole() const { return pinhole_; }

 private:
  Eigen::Isometry3d X_SW_;
  bool pinhole_ = false;
  double forward_ = 1.0;  // +1: the camera looks along +z of its frame, -1: along -z
  double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0, width_ = 0, height_ = 0;
  std::vector<bool> directions_;  // azimuth-major cells, when not pinhole
};

/// Whether `p` is inside the closed mesh (generalized winding number above one half).
[[nodiscard]] bool inside_mesh(const geometry::TriangleMesh& mesh, const Eigen::Vector3d& p);

/// Warnings for targets behind every camera, outside every scan's view, or inside one of the
/// `objects` (closed meshes).
[[nodiscard]] std::vector<TargetWarning> target_warnings(
    const std::vector<Scan>& scans, const std::vector<geometry::Occluder>& objects,
    const std::vector<Eigen::Vector3d>& targets_W);

}  // namespace sightline::perception
