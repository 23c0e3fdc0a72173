#include "sightline/files/text_input.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>

#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"

namespace sightline::apps {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view s, char separator) {
  std::vector<std::string_view> fields;
  for (;;) {
    const auto at = s.find(separator);
    fields.push_back(trim(s.substr(0, at)));
    if (at == std::string_view::npos) return fields;
    s.remove_prefix(at + 1);
  }
}

// Parses comma-separated finite numbers within the workspace bound into `out`; returns an empty
// string on success, else what is wrong.
std::string parse_numbers(std::string_view text, std::vector<double>& out) {
  out.clear();
  for (const std::string_view f : split(text, ',')) {
    double value = 0.0;
    const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), value);
    if (!f.empty() && ec == std::errc::result_out_of_range && end == f.data() + f.size()) {
      return "'" + std::string(f) + "' is out of range";
    }
    if (f.empty() || ec != std::errc() || end != f.data() + f.size()) {
      return "'" + std::string(f) + "' is not a number";
    }
    if (!std::isfinite(value)) return "'" + std::string(f) + "' is not finite";
    if (!geometry::within_workspace(value)) {
      return geometry::workspace_problem("'" + std::string(f) + "'");
    }
    out.push_back(value);
  }
  return {};
}

std::string parse_xyz(std::string_view text, Eigen::Vector3d& out) {
  const auto fields = split(text, ',');
  if (fields.size() != 3) {
    return "expected three comma-separated numbers x,y,z, found " + std::to_string(fields.size()) +
           " field" + (fields.size() == 1 ? "" : "s");
  }
  std::vector<double> values;
  if (std::string problem = parse_numbers(text, values); !problem.empty()) return problem;
  out = Eigen::Vector3d(values[0], values[1], values[2]);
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
  std::vector<double> values;
  if (const std::string problem = parse_numbers(text, values); !problem.empty()) {
    throw InputError(std::string(what) + " '" + std::string(text) + "': " + problem);
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

std::vector<Eigen::Vector3d> read_points_csv(std::istream& in, std::string_view source) {
  std::vector<Eigen::Vector3d> points;
  std::string line;
  std::size_t number = 0;
  bool first_row = true;
  while (std::getline(in, line)) {
    ++number;
    const std::string_view row = trim(line);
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
