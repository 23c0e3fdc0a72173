#pragma once
/// @file
/// The small text inputs of scans and sensors: comma-separated number lists, sensor poses
/// "x,y,z,qw,qx,qy,qz" or "x,y,z,roll,pitch,yaw", and scan arguments "FILE[@POSE]". These are
/// the only parsers of these forms in sightline (the CLI and the file readers call them). Their
/// errors name what is wrong, not where it came from: a caller adds the option or field name.

#include <Eigen/Geometry>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sightline::perception {

/// Why an entry of a number list was refused.
enum class NumberProblem {
  not_a_number,      ///< empty, or not entirely a decimal number ("1x", "+1", "0x10")
  out_of_range,      ///< a number that does not fit a double ("1e999")
  not_finite,        ///< "inf", "nan"
  beyond_workspace,  ///< |value| > geometry::kMaxAbsCoordinate
};

/// A parsed number list: the values, or the first refused entry and why.
struct NumberList {
  std::vector<double> values;  ///< every entry, when `problem` is empty
  std::optional<NumberProblem> problem;
  std::string refused;  ///< the refused entry, white space trimmed

  /// What is wrong, e.g. "'x' is not a number", "'1e999' is out of range", "'inf' is not
  /// finite", "'2e6' is beyond the workspace bound (|value| <= 1e+06)"; empty when nothing is.
  [[nodiscard]] std::string message() const;
};

/// Parses "V1,V2,...": entries are split at every comma and trimmed of white space; each must
/// be a whole decimal number (std::from_chars), finite and within geometry::kMaxAbsCoordinate
/// (1e6). An empty text is one empty entry (refused). Never throws: a refusal is a value.
/// `text` without leading and trailing white space.
[[nodiscard]] std::string_view trim_whitespace(std::string_view text);

[[nodiscard]] NumberList parse_number_list(std::string_view text);

/// Parses a sensor pose "x,y,z,qw,qx,qy,qz" (quaternion, normalised; it must not be zero) or
/// "x,y,z,roll,pitch,yaw" (radians, R = Rz(yaw) Ry(pitch) Rx(roll)). Throws InputError whose
/// message names the problem: "'nan' in 'TEXT' is not a finite number", the workspace bound,
/// "the quaternion in 'TEXT' is zero", "'TEXT' needs 7 numbers ... or 6 numbers ...".
[[nodiscard]] Eigen::Isometry3d parse_pose(std::string_view text);

/// A scan argument "FILE" or "FILE@POSE" split, not parsed: the pose is the text after the last
/// '@' when that text contains a comma (so file names may contain '@'), else there is none and
/// the whole text is the file.
struct ScanArgumentText {
  std::string_view file;
  std::optional<std::string_view> pose;
};
[[nodiscard]] ScanArgumentText split_scan_argument(std::string_view text);

/// A scan argument parsed (POSE as for parse_pose).
struct ScanArgument {
  std::filesystem::path file;
  std::optional<Eigen::Isometry3d> X_WS;
};
/// Splits (split_scan_argument) and parses a scan argument. Throws InputError: "empty file
/// name", "no file before '@' in 'TEXT'", or the pose's problem as parse_pose names it.
[[nodiscard]] ScanArgument parse_scan_argument(std::string_view text);

}  // namespace sightline::perception
