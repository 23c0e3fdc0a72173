#pragma once
/// @file
/// Parsers for the CLI's small text inputs: points as "X,Y,Z" and CSV files of points.

#include <Eigen/Core>
#include <filesystem>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

namespace sightline::apps {

/// Parses "X,Y,Z" (finite numbers within geometry::kMaxAbsCoordinate, as all numbers here). `what`
/// names the input in the error message, e.g.
/// "--target". Throws InputError.
[[nodiscard]] Eigen::Vector3d parse_point(std::string_view text, std::string_view what);

/// Parses "V1,V2,..." (finite numbers, at least one). Throws InputError naming `what`.
[[nodiscard]] Eigen::VectorXd parse_vector(std::string_view text, std::string_view what);

/// Reads rows "x,y,z" from a CSV stream. Blank lines and lines starting with '#' are skipped; a
/// first row "x,y,z" is taken as a header. Throws InputError naming `source` and the line.
[[nodiscard]] std::vector<Eigen::Vector3d> read_points_csv(std::istream& in,
                                                           std::string_view source);
/// As above, from a file (FileError when it cannot be opened, InputError when it is larger than
/// geometry::kMaxDataFileBytes).
[[nodiscard]] std::vector<Eigen::Vector3d> read_points_csv(const std::filesystem::path& path);

}  // namespace sightline::apps
