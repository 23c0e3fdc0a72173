#pragma once
// Helpers shared by the subcommand sources. Not installed.

#include <Eigen/Core>
#include <chrono>
#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "sightline/cli/commands.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/files/scene_inputs.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/geometry/scene.hpp"
#include "sightline/planning/collision.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::apps::internal {

inline nlohmann::json to_json(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

/// A configuration from "Q1,Q2,...", checked against the robot (count, limits); errors name
/// the option.
Eigen::VectorXd configuration(const planning::RobotModel& robot, const std::string& text,
                              const std::string& option = "--q");

/// Refuses, before any work, file outputs that are an input, lie inside an input folder, are
/// given twice or are not regular files. Empty paths are skipped.
void check_file_outputs(const std::vector<std::filesystem::path>& inputs,
                        const std::vector<std::filesystem::path>& outputs);

using Clock = std::chrono::steady_clock;
[[nodiscard]] double milliseconds_since(Clock::time_point start);

/// The occlusion boundary of a command's occluder meshes and targets, and how long it took.
struct BuiltBoundary {
  std::vector<LoadedOccluder> loaded;
  geometry::OcclusionBoundary boundary;
  double build_ms;
};

/// Reads the meshes (warnings to `diagnostics`) and builds their boundary.
[[nodiscard]] BuiltBoundary build_boundary(const SceneArguments& args, std::ostream& diagnostics);

/// The occluders as JSON: id, file, triangles, closed, diagnostics.
[[nodiscard]] nlohmann::json occluders_json(const std::vector<LoadedOccluder>& loaded);

/// Prints `j` as the commands print JSON: indented by two, invalid UTF-8 (in paths) replaced.
inline void print_json(std::ostream& os, const nlohmann::json& j) {
  os << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
}

/// A motion's labelled segments as JSON.
nlohmann::json segments_json(const planning::MotionVisibility& motion);

}  // namespace sightline::apps::internal
