#include "sightline/perception/pose_text.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"

namespace sightline::perception {
namespace {

std::optional<NumberProblem> read_number(std::string_view item, double& value) {
  const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
  const bool whole = !item.empty() && end == item.data() + item.size();
  if (whole && ec == std::errc::result_out_of_range) return NumberProblem::out_of_range;
  if (!whole || ec != std::errc()) return NumberProblem::not_a_number;
  if (!std::isfinite(value)) return NumberProblem::not_finite;
  if (!geometry::within_workspace(value)) return NumberProblem::beyond_workspace;
  return std::nullopt;
}

}  // namespace

std::string_view trim_whitespace(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::string NumberList::message() const {
  if (!problem) return {};
  const std::string shown = "'" + refused + "'";
  switch (*problem) {
    case NumberProblem::not_a_number:
      return shown + " is not a number";
    case NumberProblem::out_of_range:
      return shown + " is out of range";
    case NumberProblem::not_finite:
      return shown + " is not finite";
    case NumberProblem::beyond_workspace:
      return geometry::workspace_problem(shown);
  }
  return {};
}

NumberList parse_number_list(std::string_view text) {
  NumberList list;
  for (;;) {
    const std::size_t comma = text.find(',');
    const std::string_view item = trim_whitespace(text.substr(0, comma));
    double value = 0.0;
    if (const auto problem = read_number(item, value)) {
      list.values.clear();
      list.problem = problem;
      list.refused = std::string(item);
      return list;
    }
    list.values.push_back(value);
    if (comma == std::string_view::npos) return list;
    text.remove_prefix(comma + 1);
  }
}

Eigen::Isometry3d parse_pose(std::string_view text) {
  const NumberList list = parse_number_list(text);
  if (list.problem == NumberProblem::beyond_workspace) throw InputError(list.message());
  if (list.problem) {
    throw InputError("'" + list.refused + "' in '" + std::string(text) +
                     "' is not a finite number");
  }
  const std::vector<double>& v = list.values;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (v.size() == 7) {
    const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (q.norm() < 1e-9) throw InputError("the quaternion in '" + std::string(text) + "' is zero");
    X.linear() = q.normalized().toRotationMatrix();
  } else if (v.size() == 6) {
    X.linear() = (Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
  } else {
    throw InputError("'" + std::string(text) +
                     "' needs 7 numbers x,y,z,qw,qx,qy,qz or 6 numbers x,y,z,roll,pitch,yaw");
  }
  X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return X;
}

ScanArgumentText split_scan_argument(std::string_view text) {
  const std::size_t at = text.rfind('@');
  if (at == std::string_view::npos || text.substr(at + 1).find(',') == std::string_view::npos)
    return {text, std::nullopt};
  return {text.substr(0, at), text.substr(at + 1)};
}

ScanArgument parse_scan_argument(std::string_view text) {
  const ScanArgumentText parts = split_scan_argument(text);
  if (!parts.pose) {
    if (text.empty()) throw InputError("empty file name");
    return {std::filesystem::path(std::string(text)), std::nullopt};
  }
  if (parts.file.empty()) throw InputError("no file before '@' in '" + std::string(text) + "'");
  return {std::string(parts.file), parse_pose(*parts.pose)};
}

}  // namespace sightline::perception
