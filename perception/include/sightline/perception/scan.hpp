#pragma once
/// @file
/// Point-cloud scans: one sensor's points in the world frame with the sensor pose, loaded from
/// and saved to PCD files (read and written with PCL inside perception; PCL types stay out of
/// this header).
///
/// Frames: a PCD file stores its points in the sensor frame S and the sensor pose X_WS in its
/// VIEWPOINT line ("tx ty tz qw qx qy qz"). load_pcd() maps the points into the world frame W,
/// save_pcd() maps them back.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string_view>
#include <vector>

#include "sightline/geometry/enum_names.hpp"
#include "sightline/perception/pose_text.hpp"  // parse_pose, parse_scan_argument (they lived here)

namespace sightline::perception {

/// Coordinates whose magnitude exceeds this are refused as corrupt (a workcell is metres, not
/// kilometres, across) [m].
inline constexpr double kMaxAbsCoordinate = 1.0e4;

/// One scan in the world frame.
struct Scan {
  /// Points in the world frame [m]. An organized scan (height > 1) keeps width * height entries
  /// in row-major order, missing returns as NaN; an unorganized one may hold NaNs too.
  std::vector<Eigen::Vector3f> points_W;
  /// The sensor pose in the world (its origin is where free-space rays start).
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  /// The file the scan was read from (empty for a simulated scan not yet saved).
  std::filesystem::path source;
  std::size_t width = 0;      ///< points per row
  std::size_t height = 0;     ///< rows; organized when > 1
  std::size_t points_in = 0;  ///< points in the file (finite or not)

  /// Points with finite coordinates.
  [[nodiscard]] std::size_t finite_points() const;
};

/// Reads a PCD file (ASCII, binary or binary_compressed; fields x, y, z of type F4 or F8 plus
/// any others, e.g. rgb, intensity, normals, which are ignored). The sensor pose is `X_WS` when
/// given, else the file's VIEWPOINT. Throws FileError (missing, unreadable) or InputError naming
/// the file and the problem: malformed header, truncated data, no x/y/z fields, zero points, no
/// finite point, a coordinate beyond kMaxAbsCoordinate, or neither a VIEWPOINT line nor `X_WS`.
/// PCL's own console messages are silenced while reading.
[[nodiscard]] Scan load_pcd(const std::filesystem::path& path,
                            const std::optional<Eigen::Isometry3d>& X_WS = std::nullopt);

enum class PcdFormat { ascii, binary, binary_compressed };
inline constexpr std::pair<PcdFormat, const char*> kPcdFormatNames[] = {
    {PcdFormat::ascii, "ascii"},
    {PcdFormat::binary, "binary"},
    {PcdFormat::binary_compressed, "binary_compressed"}};
constexpr const auto& enum_names(PcdFormat) { return kPcdFormatNames; }

/// Writes the scan as PCD (fields x y z, F4, in the sensor frame; WIDTH x HEIGHT as in the scan
/// when width * height matches the point count, else unorganized; VIEWPOINT = X_WS),
/// atomically: a temporary file in the destination folder renamed into place. Throws FileError.
void save_pcd(const std::filesystem::path& path, const Scan& scan,
              PcdFormat format = PcdFormat::binary);

}  // namespace sightline::perception
