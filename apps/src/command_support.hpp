#pragma once
// Helpers shared by the subcommand sources. Not installed.

#include <Eigen/Core>
#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sightline/apps/commands.hpp"
#include "sightline/apps/robot_files.hpp"
#include "sightline/geometry/scene.hpp"
#include "sightline/planning/collision.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::apps::internal {

inline nlohmann::json to_json(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

struct LoadedRobot {
  planning::RobotModel model;
  MountFile mount;
};

/// The URDF and mount file, package map entries applied; warnings to `diagnostics`.
LoadedRobot load_robot(const RobotArguments& args, std::ostream& diagnostics);

/// Occluders read and validated; their warnings to `diagnostics`.
std::vector<geometry::Occluder> occluder_meshes(const std::vector<std::filesystem::path>& files,
                                                std::ostream& diagnostics);

/// A configuration from "Q1,Q2,...", checked against the robot (count, limits); errors name
/// the option.
Eigen::VectorXd configuration(const planning::RobotModel& robot, const std::string& text,
                              const std::string& option = "--q");

/// The environment of --env files plus, when `scene` is not empty, a scene folder's occluders,
/// obstacles and octree (one octree in all).
planning::Environment environment_of(const std::vector<std::filesystem::path>& files,
                                     const std::filesystem::path& scene);

/// The occluders: the --mesh files, else the scene folder's; InputError when neither is given.
std::vector<geometry::Occluder> occluders_of(const std::vector<std::filesystem::path>& meshes,
                                             const std::filesystem::path& scene,
                                             std::ostream& diagnostics);

/// Refuses, before any work, file outputs that are an input, lie inside an input folder, are
/// given twice or are not regular files. Empty paths are skipped.
void check_file_outputs(const std::vector<std::filesystem::path>& inputs,
                        const std::vector<std::filesystem::path>& outputs);

/// The files a command reads for the robot: the URDF, the mount file and the URDF's meshes.
[[nodiscard]] std::vector<std::filesystem::path> robot_inputs(const RobotArguments& args,
                                                              const LoadedRobot& robot);

/// A motion's labelled segments as JSON.
nlohmann::json segments_json(const planning::MotionVisibility& motion);

}  // namespace sightline::apps::internal
