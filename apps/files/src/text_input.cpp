#include "sightline/files/text_input.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>

#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"
#include "sightline/perception/pose_text.hpp"

namespace sightline::apps {
namespace {

// Returns an empty string on success, else what is wrong.
std::string parse_xyz(std::string_view text, Eigen::Vector3d& out) {
  const auto fields = static_cast<std::size_t>(std::ranges::count(text, ',')) + 1;
  if (fields != 3) {
    return "expected three comma-separated numbers x,y,z, found " + std::to_string(fields) +
           " field" + (fields == 1 ? "" : "s");
  }
  const perception::NumberList list = perception::parse_number_list(text);
  if (list.problem) return list.message();
  out = Eigen::Vector3d(list.values[0], list.values[1], list.values[2]);
  return {};
}

}  // namespace

Eigen::Vector3d parse_point(std::string_view text, std::string_view what) {
  Eigen::Vector3d p;
  if (const std::string problem = parse_xyz(text, p); !problem.empty()) {
    throw InputError(std::string(what) + " '" + std::string(text) + "': " + problem);
  }
  return p;
}

Eigen::VectorXd parse_vector(std::string_view text, std::string_view what) {
  const perception::NumberList list = perception::parse_number_list(text);
  if (list.problem) {
    throw InputError(std::string(what) + " '" + std::string(text) + "': " + list.message());
  }
  return Eigen::Map<const Eigen::VectorXd>(list.values.data(),
                                           static_cast<Eigen::Index>(list.values.size()));
}

Eigen::Isometry3d parse_pose(std::string_view text, std::string_view what) {
  try {
    return perception::parse_pose(text);
  } catch (const InputError& e) {
    throw InputError(std::string(what) + ": " + e.what());
  }
}

perception::ScanArgument parse_scan_argument(std::string_view text, std::string_view what) {
  try {
    return perception::parse_scan_argument(text);
  } catch (const InputError& e) {
    // A problem of the pose names the file too: "--scan view.pcd: 'x' in ... is not a number".
    const auto parts = perception::split_scan_argument(text);
    const std::string file =
        parts.pose && !parts.file.empty() ? " " + std::string(parts.file) : std::string();
    throw InputError(std::string(what) + file + ": " + e.what());
  }
}

std::vector<Eigen::Vector3d> read_points_csv(std::istream& in, std::string_view source) {
  std::vector<Eigen::Vector3d> points;
  std::string line;
  std::size_t number = 0;
  bool first_row = true;
  while (std::getline(in, line)) {
    ++number;
    const std::string_view row = perception::trim_whitespace(line);
    if (row.empty() || row.front() == '#') continue;
    if (first_row) {
      first_row = false;
      std::string lower(row);
      std::erase_if(lower, [](unsigned char c) { return std::isspace(c); });
      std::transform(lower.begin(), lower.end(), lower.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (lower == "x,y,z") continue;
    }
    Eigen::Vector3d p;
    if (const std::string problem = parse_xyz(row, p); !problem.empty()) {
      throw InputError(std::string(source) + ":" + std::to_string(number) + ": " + problem);
    }
    points.push_back(p);
  }
  if (in.bad()) throw FileError(std::string(source) + ": read error");
  if (points.empty()) throw InputError(std::string(source) + ": no points (expected rows x,y,z)");
  return points;
}

std::vector<Eigen::Vector3d> read_points_csv(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw FileError(path.string() + ": no such file");
  geometry::check_file_size(path, geometry::kMaxDataFileBytes, "points file");
  std::ifstream in(path);
  if (!in) throw FileError(path.string() + ": cannot open for reading");
  return read_points_csv(in, path.string());
}

}  // namespace sightline::apps
