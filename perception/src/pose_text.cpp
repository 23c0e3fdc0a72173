#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"
#include "sightline/perception/scan.hpp"

namespace sightline::perception {
namespace {

std::vector<double> parse_numbers(std::string_view text, std::string_view what) {
  std::vector<double> values;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    std::string_view item = text.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || ec != std::errc() || end != item.data() + item.size() ||
        !std::isfinite(v)) {
      throw InputError(std::string(what) + ": '" + std::string(item) + "' in '" +
                       std::string(text) + "' is not a finite number");
    }
    if (!geometry::within_workspace(v)) {
      throw InputError(std::string(what) + ": " +
                       geometry::workspace_problem("'" + std::string(item) + "'"));
    }
    values.push_back(v);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return values;
}

}  // namespace

Eigen::Isometry3d parse_pose(std::string_view text, std::string_view what) {
  const std::vector<double> v = parse_numbers(text, what);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (v.size() == 7) {
    const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (q.norm() < 1e-9)
      throw InputError(std::string(what) + ": the quaternion in '" + std::string(text) +
                       "' is zero");
    X.linear() = q.normalized().toRotationMatrix();
  } else if (v.size() == 6) {
    X.linear() = (Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
  } else {
    throw InputError(std::string(what) + ": '" + std::string(text) +
                     "' needs 7 numbers x,y,z,qw,qx,qy,qz or 6 numbers x,y,z,roll,pitch,yaw");
  }
  X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return X;
}

ScanArgument parse_scan_argument(std::string_view text) {
  const std::size_t at = text.rfind('@');
  if (at == std::string_view::npos || text.substr(at + 1).find(',') == std::string_view::npos) {
    if (text.empty()) throw InputError("--scan: empty file name");
    return {std::filesystem::path(std::string(text)), std::nullopt};
  }
  const std::string file(text.substr(0, at));
  if (file.empty()) throw InputError("--scan: no file before '@' in '" + std::string(text) + "'");
  return {file, parse_pose(text.substr(at + 1), "--scan " + file)};
}

}  // namespace sightline::perception
