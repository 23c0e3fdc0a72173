#pragma once
/// @file
/// Parsers for the CLI's small text inputs: points as "X,Y,Z", number lists, poses, scan
/// arguments and CSV files of points. The number lists and poses are read by
/// perception::parse_number_list and perception::parse_pose (pose_text.hpp); these add the name
/// of the input to the message.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "sightline/perception/pose_text.hpp"

namespace sightline::apps {

/// Parses "X,Y,Z" (finite numbers within geometry::kMaxAbsCoordinate, as all numbers here). `what`
/// names the input in the error message, e.g.
/// "--target". Throws InputError.
[[nodiscard]] Eigen::Vector3d parse_point(std::string_view text, std::string_view what);

/// Parses "V1,V2,..." (finite numbers, at least one). Throws InputError naming `what`.
[[nodiscard]] Eigen::VectorXd parse_vector(std::string_view text, std::string_view what);

/// perception::parse_pose; the message of its InputError is prefixed "WHAT: ", e.g.
/// "--camera: the quaternion in '0,0,0,0,0,0,0' is zero".
[[nodiscard]] Eigen::Isometry3d parse_pose(std::string_view text, std::string_view what);

/// perception::parse_scan_argument ("FILE" or "FILE@POSE"); the message of its InputError is
/// prefixed "WHAT: " for a problem of the file name, "WHAT FILE: " for one of the pose.
[[nodiscard]] perception::ScanArgument parse_scan_argument(std::string_view text,
                                                           std::string_view what);

/// Reads rows "x,y,z" from a CSV stream. Blank lines and lines starting with '#' are skipped; a
/// first row "x,y,z" is taken as a header. Throws InputError naming `source` and the line.
[[nodiscard]] std::vector<Eigen::Vector3d> read_points_csv(std::istream& in,
                                                           std::string_view source);
/// As above, from a file (FileError when it cannot be opened, InputError when it is larger than
/// geometry::kMaxDataFileBytes).
[[nodiscard]] std::vector<Eigen::Vector3d> read_points_csv(const std::filesystem::path& path);

}  // namespace sightline::apps
