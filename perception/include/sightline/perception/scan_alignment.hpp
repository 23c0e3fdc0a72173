#pragma once
/// @file
/// Aligning a re-scan to the scene it updates before the two are compared. A camera whose
/// driver writes the same (or no) VIEWPOINT into every capture puts a scan taken 10 cm away on
/// top of the old one; compared as they are, every surface seems to have moved. align_scan
/// registers the scan's points to the scene's (PCL's ICP, generalized ICP or NDT on voxel-grid
/// downsampled clouds, the scan's given pose as the initial guess) and says how well they fit.
///
/// Methods: ICP (Besl & McKay, "A method for registration of 3-D shapes", PAMI 1992),
/// generalized ICP (Segal, Haehnel & Thrun, "Generalized-ICP", RSS 2009: plane-to-plane through
/// per-point covariances, the default), NDT (Magnusson, "The three-dimensional normal-distributions
/// transform", PhD thesis, Orebro 2009).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "sightline/geometry/enum_names.hpp"
#include "sightline/perception/scan.hpp"

namespace sightline::perception {

/// How a scan is registered to the scene (or not at all).
enum class AlignmentMethod { off, icp, gicp, ndt };
inline constexpr std::pair<AlignmentMethod, const char*> kAlignmentMethodNames[] = {
    {AlignmentMethod::off, "off"},
    {AlignmentMethod::icp, "icp"},
    {AlignmentMethod::gicp, "gicp"},
    {AlignmentMethod::ndt, "ndt"}};
constexpr const auto& enum_names(AlignmentMethod) { return kAlignmentMethodNames; }

struct ScanAlignmentOptions {
  AlignmentMethod method = AlignmentMethod::gicp;
  /// Both clouds are downsampled with a voxel grid of this leaf before registering [m].
  double voxel = 0.03;
  /// Pairs farther apart than this are no correspondence (how far off the given pose may be) [m].
  double max_correspondence_distance = 0.25;
  int max_iterations = 60;
  /// NDT's cell size [m].
  double ndt_resolution = 0.25;
  /// Fit measures: a scan point is an inlier when the reference has a point this close [m].
  double inlier_distance = 0.03;
  /// An alignment is refused as poor when fewer than this fraction of the scan's points are
  /// inliers afterwards, or their RMS distance exceeds max_rmse (a scene that really changed
  /// still has most of its surfaces where they were).
  double min_overlap = 0.4;
  double max_rmse = 0.02;  ///< [m]
  /// Corrections beyond these are refused as a wrong minimum: the given pose is an initial
  /// guess, not a random one [m], [rad].
  double max_translation = 0.5;
  double max_rotation = 0.35;
  /// A correction is applied only when it raises the overlap by at least this much and does not
  /// raise the RMS distance; otherwise the recorded pose is kept (AlignmentStatus::kept). A
  /// fixed camera re-scanning a cell whose main object moved would otherwise be "aligned" onto
  /// the moved object, hiding the change.
  double min_overlap_gain = 0.02;
};

enum class AlignmentStatus {
  trusted,  ///< not aligned: the scan's pose was trusted (given explicitly)
  off,      ///< not aligned: alignment switched off
  aligned,  ///< registered; `correction_W` applied
  kept,     ///< registered, but the fit did not improve: the recorded pose kept
  failed,   ///< registration did not converge or fits poorly (`problem` says how)
};
inline constexpr std::pair<AlignmentStatus, const char*> kAlignmentStatusNames[] = {
    {AlignmentStatus::trusted, "trusted"},
    {AlignmentStatus::off, "off"},
    {AlignmentStatus::aligned, "aligned"},
    {AlignmentStatus::kept, "kept"},
    {AlignmentStatus::failed, "failed"}};
constexpr const auto& enum_names(AlignmentStatus) { return kAlignmentStatusNames; }

/// How one scan was registered to the reference.
struct ScanAlignment {
  AlignmentStatus status = AlignmentStatus::trusted;
  AlignmentMethod method = AlignmentMethod::off;
  /// X_W'W: maps the scan's world points as loaded into the scene's frame (identity unless
  /// aligned). The scan's corrected pose is correction_W * X_WS.
  Eigen::Isometry3d correction_W = Eigen::Isometry3d::Identity();
  double translation = 0.0;  ///< |correction translation| [m]
  double rotation = 0.0;     ///< correction rotation angle [rad]
  /// Fraction of the downsampled scan points within inlier_distance of the reference, and
  /// their RMS distance [m], before and after the correction.
  double overlap_before = 0.0, overlap = 0.0;
  double rmse_before = 0.0, rmse = 0.0;
  bool converged = false;  ///< the registration's own convergence flag
  std::size_t points = 0;  ///< downsampled scan points registered
  std::size_t reference_points = 0;
  double seconds = 0.0;
  std::string problem;  ///< for `failed`: what was wrong, in words
};

/// Points for aligning later scans to: the finite points of `scans` downsampled with a voxel
/// grid of `voxel` [m] (the centroid of each occupied cell). Throws InputError for voxel <= 0.
[[nodiscard]] std::vector<Eigen::Vector3f> alignment_reference(const std::vector<Scan>& scans,
                                                               double voxel);

/// Registers the scan's finite points (world frame, as loaded) to `reference_W` with
/// `options.method` (not `off`), starting from the identity correction (the scan's own pose).
/// Never throws for a poor fit: that is status `failed` with `problem` set; the correction is
/// then the identity. Throws InputError for invalid options or an empty reference.
[[nodiscard]] ScanAlignment align_scan(const std::vector<Eigen::Vector3f>& reference_W,
                                       const Scan& scan, const ScanAlignmentOptions& options);

/// The scan moved by `correction_W`: points and pose (correction_W * X_WS).
[[nodiscard]] Scan corrected(const Scan& scan, const Eigen::Isometry3d& correction_W);

}  // namespace sightline::perception
