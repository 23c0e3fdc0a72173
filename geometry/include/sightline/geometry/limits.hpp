#pragma once
/// @file
/// The bounds every value and file a user gives is checked against where it is read (CLI
/// options, YAML files, meshes, point files, scans), so that nothing downstream can overflow:
/// a coordinate of 1e308 is finite, but its square is not, and CGAL's exact predicates then
/// divide by zero (SIGFPE).

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>

#include "sightline/geometry/error.hpp"

namespace sightline::geometry {

/// The workspace bound [m]: every coordinate, length and other real number sightline reads
/// must be finite with |value| <= this (1000 km: far beyond any workcell, far below where
/// squares of coordinates overflow). Joint values are checked against the robot's limits and
/// this bound (continuous joints have no other).
inline constexpr double kMaxAbsCoordinate = 1.0e6;

/// The largest count a user may ask for (roadmap nodes and neighbours, queries, planner
/// iterations), on the command line or in a file.
inline constexpr std::uint64_t kMaxCount = 10'000'000;

/// The largest data file sightline reads (mesh, points CSV, roadmap, edge weights, octree,
/// PCD scan) [bytes]: 1 GiB. Files are judged by their size before they are read.
inline constexpr std::uintmax_t kMaxDataFileBytes = std::uintmax_t{1} << 30;

/// The largest text description sightline reads (YAML: mount, experiment, scene, build options,
/// change list; URDF) [bytes]: 16 MiB.
inline constexpr std::uintmax_t kMaxTextFileBytes = std::uintmax_t{1} << 24;

/// Whether `value` is finite and within kMaxAbsCoordinate.
[[nodiscard]] inline bool within_workspace(double value) {
  return std::isfinite(value) && std::abs(value) <= kMaxAbsCoordinate;
}

/// "`shown` is beyond the workspace bound (|value| <= 1e+06)", for messages about a value
/// as the user wrote it (e.g. "'1e308'").
[[nodiscard]] inline std::string workspace_problem(std::string_view shown) {
  std::ostringstream s;
  s << shown << " is beyond the workspace bound (|value| <= " << kMaxAbsCoordinate << ")";
  return s.str();
}
/// As above, for a value read in binary (or converted by a library): shown as printed.
[[nodiscard]] inline std::string workspace_problem(double value) {
  std::ostringstream s;
  s.precision(10);  // 1000001 stays 1000001
  s << value;
  return workspace_problem(s.str());
}

/// Throws InputError naming `path` when it is larger than `limit` bytes (a missing file is left
/// for the reader to report). `what` names the kind of file in the singular ("mesh file").
inline void check_file_size(const std::filesystem::path& path, std::uintmax_t limit,
                            std::string_view what) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec || size <= limit) return;
  throw InputError(path.string() + ": too large (" + std::to_string(size) +
                   " bytes; the limit for " + std::string(what) + "s is " + std::to_string(limit) +
                   ")");
}

}  // namespace sightline::geometry
