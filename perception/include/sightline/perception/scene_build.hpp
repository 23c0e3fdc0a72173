#pragma once
/// @file
/// From scans to a scene: filtered, merged points segmented into objects, each reconstructed as a
/// closed, outward-oriented mesh (validated by geometry), plus an OctoMap occupancy octree.
///
/// Pipeline (PCL inside, see scene_build.cpp): merge the scans in the world frame, drop
/// non-finite points and self-filtered points, crop, voxel-grid downsampling, statistical
/// outlier removal, RANSAC removal of large support planes (they become non-occluding
/// obstacles), Euclidean clustering; each cluster is reconstructed by the method its shape
/// calls for (see ReconstructionMethod). The octree is built from the cropped, self-filtered
/// points of every scan with that scan's sensor origin, so free space comes from ray casting.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sightline/geometry/cancellation.hpp"
#include "sightline/geometry/enum_names.hpp"
#include "sightline/geometry/scene.hpp"
#include "sightline/perception/scan.hpp"

namespace octomap {
class OcTree;
}

namespace sightline::perception {

/// How an object's points become a closed mesh.
enum class ReconstructionMethod {
  /// hull for compact clusters, slab for thin planar ones (smallest principal extent below
  /// SceneBuildOptions::thin_ratio times the middle one, and below max_slab_thickness).
  automatic,
  /// Convex hull (qhull through PCL): compact, few triangles, fills every opening.
  hull,
  /// The points projected onto their plane, rasterised, closed by one cell, the outer contour
  /// and the holes traced and extruded to a slab (geometry::extrude_polygon): keeps openings.
  slab,
  /// The closed surface of the occupied voxels (cell size SceneBuildOptions::voxel): keeps
  /// openings of any shape, more triangles.
  voxels,
};

/// "auto", "hull", "slab", "voxels"; throws InputError naming `what` otherwise.
[[nodiscard]] ReconstructionMethod parse_reconstruction_method(std::string_view text,
                                                               std::string_view what);
inline constexpr std::pair<ReconstructionMethod, const char*> kReconstructionMethodNames[] = {
    {ReconstructionMethod::automatic, "auto"},
    {ReconstructionMethod::hull, "hull"},
    {ReconstructionMethod::slab, "slab"},
    {ReconstructionMethod::voxels, "voxels"}};
constexpr const auto& enum_names(ReconstructionMethod) { return kReconstructionMethodNames; }
[[nodiscard]] inline std::string to_string(ReconstructionMethod method) {
  return enum_name(method);
}

/// How the points become objects and support planes.
enum class Segmentation {
  /// The thesis's pipeline: merged points, voxel grid, outlier removal, RANSAC planes of at
  /// least plane_min_area (at most max_planes), Euclidean clusters of the rest.
  thesis,
  /// One organized scan (height > 1, e.g. a Kinect's 640 x 480): PCL's organized pipeline
  /// (integral-image normals, OrganizedMultiPlaneSegmentation, OrganizedConnectedComponent-
  /// Segmentation with a distance and convexity comparator), support planes by their share of
  /// the points (plane_min_share) that have (nearly) nothing behind them (plane_max_behind),
  /// each remaining component split into its convex parts (LCCP, split_convex). Several scans
  /// or unorganized ones: the thesis's pipeline (planes by area: by share, the thesis's panels
  /// and walls, most of their scans' points, would become planes). Both: points nearer a sensor
  /// than sensor_min_range (its own returns) are dropped, and a hull that would swell
  /// (swell_ratio) is replaced by a voxel surface.
  automatic,
};
inline constexpr std::pair<Segmentation, const char*> kSegmentationNames[] = {
    {Segmentation::thesis, "thesis"}, {Segmentation::automatic, "auto"}};
constexpr const auto& enum_names(Segmentation) { return kSegmentationNames; }

/// An axis-aligned box in the world frame.
struct Box {
  Eigen::Vector3d min_W, max_W;
  [[nodiscard]] bool contains(const Eigen::Vector3d& p_W) const {
    return (p_W.array() >= min_W.array()).all() && (p_W.array() <= max_W.array()).all();
  }
};

/// A sphere in the world frame.
struct Sphere {
  Eigen::Vector3d centre_W;
  double radius = 0.0;  ///< [m]
};

/// A method override for the objects whose centroid lies in a region.
struct MethodOverride {
  Box region;
  ReconstructionMethod method = ReconstructionMethod::automatic;
};

struct SceneBuildOptions {
  /// Workspace crop box; points outside are dropped (from the objects and the octree).
  std::optional<Box> crop;
  double voxel = 0.01;  ///< voxel-grid leaf size [m]; also the slab/voxel raster cell
  /// Statistical outlier removal: a point whose mean distance to its mean_k neighbours exceeds
  /// the global mean by stddev standard deviations is dropped. mean_k = 0 disables it.
  int outlier_mean_k = 20;
  double outlier_stddev = 2.0;

  /// Support-plane removal: RANSAC planes (inlier distance plane_distance) with at least
  /// plane_min_inliers points and a principal-extent area of at least plane_min_area are
  /// removed from the clustering and become non-occluding obstacles; smaller planes are objects.
  bool remove_planes = true;
  double plane_distance = 0.02;  ///< [m]
  std::size_t plane_min_inliers = 500;
  double plane_min_area = 2.0;  ///< [m^2]
  std::size_t max_planes = 3;   ///< thesis segmentation only
  /// Segmentation::automatic, organized scan: a plane is a support plane when it holds at least
  /// this share of the scan's valid points, whatever its area.
  double plane_min_share = 0.03;
  double plane_angle_deg = 5.0;  ///< organized planes: normal tolerance [deg]
  /// Organized planes: a support plane bounds the scene; a plane with more than this share of
  /// the other points behind it (the front of a box with the table behind) is not one.
  double plane_max_behind = 0.1;

  Segmentation segmentation = Segmentation::automatic;
  /// Organized clustering: neighbouring pixels join when closer than this times the squared
  /// depth in metres [m at 1 m], ...
  double organized_distance = 0.01;
  /// ... and the surface between them is convex or bends concavely by less than this [deg].
  double concavity_tolerance_deg = 10.0;
  /// Organized segmentation: split each connected component into its locally convex parts
  /// (supervoxels and PCL's LCCPSegmentation), so that touching objects separate.
  bool split_convex = true;
  /// Segmentation::automatic: points nearer their sensor than this are its own returns (mount,
  /// housing, the vehicle) and dropped [m]; 0 keeps them.
  double sensor_min_range = 0.3;
  /// Warn (SceneBuildReport::warnings) when a mesh's volume exceeds this many times the volume
  /// its points occupy (cells of swell_cell); automatic segmentation also reconstructs such a
  /// hull as a voxel surface instead.
  double swell_ratio = 4.0;
  double swell_cell = 0.05;  ///< [m]

  double cluster_tolerance = 0.03;    ///< Euclidean clustering distance [m]
  std::size_t min_cluster_size = 30;  ///< smaller clusters are dropped as noise [points]
  std::size_t max_cluster_size = 5'000'000;

  /// Split clusters that are not thin into planar parts (RANSAC planes with inlier distance
  /// split_plane_distance, each plane's inliers clustered again), one slab object per part; the
  /// rest of the cluster is clustered and reconstructed as usual. For shells of touching walls
  /// (experiment 1's car body) that clustering alone cannot separate. Off by default: a solid
  /// box seen from three sides would become three slabs.
  bool split_planar_clusters = false;
  double split_plane_distance = 0.03;  ///< [m]; about the wall thickness, so both faces are inliers
  /// A planar part needs at least this fraction of its cluster's points (and min_cluster_size).
  double split_min_fraction = 0.03;

  ReconstructionMethod method = ReconstructionMethod::automatic;
  /// Per-object overrides by object index (order of BuiltScene::objects before planes, i.e. the
  /// cluster order, largest first), applied after region overrides.
  std::vector<std::pair<std::size_t, ReconstructionMethod>> method_by_index;
  std::vector<MethodOverride> method_by_region;
  double thin_ratio = 0.15;          ///< automatic: thin when smallest < ratio * middle extent
  double max_slab_thickness = 0.08;  ///< automatic: thicker clusters are not slabs [m]
  double min_slab_thickness = 0.01;  ///< slabs are at least this thick [m]
  /// Raster cell of the slab method as a multiple of `voxel` (>= 1; the projected points are
  /// about `voxel` apart after downsampling, so a cell of 1.5 voxels has no sampling gaps).
  double slab_cell_factor = 1.5;

  double octree_resolution = 0.05;  ///< [m]
  double octree_max_range = -1.0;   ///< rays longer than this are truncated [m]; < 0: unlimited

  /// Objects whose centroid is inside one of these boxes are obstacles that do not occlude
  /// (e.g. the thesis's transparent frame rails).
  std::vector<Box> non_occluding;
  /// Self-filter: points inside these volumes are dropped before anything else (e.g. the
  /// robot's links at the joint state of the scan; apps fills them from the robot model, which
  /// perception does not know).
  std::vector<Box> drop_boxes;
  std::vector<Sphere> drop_spheres;
  /// Self-filter as a callback, per scan index and world point: true drops the point.
  std::function<bool(std::size_t scan, const Eigen::Vector3f& p_W)> drop_point;

  std::string id_prefix = "object_";  ///< occluder ids are prefix + index ("object_0", ...)

  /// Input checks before any work (scan_checks.hpp, check_scans): refuse a scan that looks as if
  /// it were in millimetres; false when the units are known (the CLI's `--units`).
  bool detect_millimetres = true;
  /// Refuse a build whose estimated memory (points, voxel grid, octree) exceeds this [GB].
  double max_memory_gb = 4.0;

  /// Polled between scans, stages, planes and objects; when it returns true build_scene throws
  /// Cancelled. May be empty. Not a build parameter: it changes no result.
  CancelHook cancelled = {};
};

/// One reconstructed object.
struct BuiltObject {
  geometry::Occluder occluder;  ///< closed, outward-oriented mesh with its id
  std::string method;           ///< "hull", "slab", "voxels" (how it was reconstructed)
  bool occludes = true;         ///< false for support planes and non-occluding regions
  std::size_t points = 0;       ///< points of the cluster (after filtering)
  Eigen::Vector3d centroid_W = Eigen::Vector3d::Zero();
  /// Support planes: the plane n . p + d = 0 (n of unit length) as (n, d); empty for objects.
  std::optional<Eigen::Vector4d> plane_W;
};

/// Where an input point went. Every input point has exactly one fate; a stage that drops
/// points adds its reason here (and to the names), and the counts add up to the input.
enum class PointFate {
  non_finite,     ///< NaN or infinite coordinates (missing returns)
  self_filtered,  ///< in a self-filter volume or dropped by SceneBuildOptions::drop_point
  cropped,        ///< outside the crop box
  near_sensor,    ///< nearer the sensor than SceneBuildOptions::sensor_min_range (own returns)
  voxel_merged,   ///< merged into another point of its voxel (downsampling)
  outlier,        ///< statistical outlier removal
  support_plane,  ///< in a support plane (kept, as a non-occluding obstacle)
  small_cluster,  ///< in a cluster smaller than min_cluster_size (noise)
  large_cluster,  ///< in a cluster larger than max_cluster_size
  object,         ///< in an object (after downsampling)
};
inline constexpr std::pair<PointFate, const char*> kPointFateNames[] = {
    {PointFate::non_finite, "non_finite"},
    {PointFate::self_filtered, "self_filtered"},
    {PointFate::cropped, "cropped"},
    {PointFate::near_sensor, "near_sensor"},
    {PointFate::voxel_merged, "voxel_merged"},
    {PointFate::outlier, "outlier"},
    {PointFate::support_plane, "support_plane"},
    {PointFate::small_cluster, "small_cluster"},
    {PointFate::large_cluster, "large_cluster"},
    {PointFate::object, "object"}};
constexpr const auto& enum_names(PointFate) { return kPointFateNames; }

/// The input points counted by fate; build_scene checks that the counts add up to points_in.
struct PointAccount {
  std::size_t counts[std::size(kPointFateNames)] = {};
  std::size_t& operator[](PointFate fate) { return counts[static_cast<std::size_t>(fate)]; }
  std::size_t operator[](PointFate fate) const { return counts[static_cast<std::size_t>(fate)]; }
  [[nodiscard]] std::size_t total() const {
    std::size_t sum = 0;
    for (const std::size_t c : counts) sum += c;
    return sum;
  }
};

/// Counts and timings of a build.
struct SceneBuildReport {
  std::size_t scans = 0;
  std::size_t points_in = 0;      ///< every point of every scan
  std::size_t points_finite = 0;  ///< finite and not self-filtered
  std::size_t points_after_crop = 0;
  std::size_t points_after_filter = 0;  ///< after downsampling and outlier removal
  std::size_t planes = 0;               ///< support planes removed
  std::size_t objects = 0;              ///< occluders + obstacles
  std::size_t triangles = 0;            ///< over all objects
  std::size_t octree_nodes = 0;
  std::size_t octree_leafs = 0;
  std::size_t octree_occupied_leafs = 0;
  /// Meshes whose volume is far above their points' occupied volume, and similar doubts.
  std::vector<std::string> warnings;
  PointAccount fates;  ///< every input point by what became of it; adds up to points_in
  struct Stage {
    std::string name;
    double seconds = 0.0;
  };
  std::vector<Stage> stages;  ///< in pipeline order
};

/// A built scene. The octree is shared because it is large and read by several consumers (the
/// scene folder writer, collision checking).
struct BuiltScene {
  std::vector<BuiltObject> objects;
  std::shared_ptr<octomap::OcTree> octree;
  SceneBuildReport report;
};

/// Progress: a stage name and the fraction of the whole build done, in [0, 1].
using BuildProgress = std::function<void(std::string_view stage, double fraction)>;

/// Builds a scene from scans (see the file comment). Deterministic (PCL's RANSAC is seeded
/// with a constant). Throws InputError for no scans, invalid options, or when filtering leaves
/// no point. Objects come in cluster order (largest cluster first; the planar parts of a split
/// cluster one after another), support planes last as "plane_<k>".
[[nodiscard]] BuiltScene build_scene(const std::vector<Scan>& scans,
                                     const SceneBuildOptions& options,
                                     const BuildProgress& progress = {});

/// Builds only the occupancy octree of the scans (after the crop and self-filter of
/// `options`), each scan's points inserted with its sensor origin.
[[nodiscard]] std::shared_ptr<octomap::OcTree> build_octree(const std::vector<Scan>& scans,
                                                            const SceneBuildOptions& options);

/// A reconstructed mesh and the method that made it.
struct Reconstruction {
  geometry::TriangleMesh mesh;
  ReconstructionMethod method = ReconstructionMethod::hull;
};

/// Reconstructs one object from its points with one method (automatic chooses hull or slab);
/// the mesh is validated, closed and outward-oriented. `sensor_origins_W` tell the slab method
/// on which side of a one-sided surface the material lies. Throws InputError when the method
/// cannot make a closed mesh (fewer than 4 points, degenerate points).
[[nodiscard]] Reconstruction reconstruct_object(
    const std::vector<Eigen::Vector3d>& points_W, ReconstructionMethod method,
    const SceneBuildOptions& options, const std::vector<Eigen::Vector3d>& sensor_origins_W);

}  // namespace sightline::perception
