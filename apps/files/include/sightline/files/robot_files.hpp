#pragma once
/// @file
/// The robot-side files of the CLI: the sensor mount YAML written next to a URDF, and
/// environment files (obstacle meshes and OctoMap .bt octrees).
///
/// Mount file (camera frame looks along its +z; lengths in metres, angles in radians):
///
///     base_link: base_link          # optional, default the URDF's root link
///     sensor_link: tool0
///     camera_origin: {xyz: [0, 0, 0.05], rpy: [0, 0, 0]}   # in sensor_link's frame
///     field_of_view: {horizontal: 0.95, vertical: 0.75}     # full angles
///     range: {near: 0.05, far: 4.0}                          # optional
///     allowed_collisions: [[link_a, link_b]]                 # optional
///     packages: {my_robot_description: ../robot}             # optional, relative to this file
///     max_acceleration: 1.0              # optional [rad/s^2 or m/s^2], every joint; default
///                                        # planning::kDefaultMaxAcceleration (1.0)
///     joint_max_acceleration: {joint_1: 2.5}   # optional, per URDF joint, overrides the above
///
/// Velocity limits come from the URDF's <limit velocity>; URDF has no acceleration limits, so
/// they live here. Every limit must be a positive number.

#include <filesystem>
#include <iosfwd>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "sightline/planning/collision.hpp"
#include "sightline/planning/robot_model.hpp"
#include "sightline/planning/trajectory.hpp"

namespace sightline::apps {

struct MountFile {
  planning::SensorMount mount;
  std::vector<std::pair<std::string, std::string>> allowed_collisions;
  planning::PackageMap packages;
  /// [rad/s^2] or [m/s^2]: the acceleration limit of every joint not in joint_max_acceleration.
  double max_acceleration = planning::kDefaultMaxAcceleration;
  std::map<std::string, double> joint_max_acceleration;  ///< by URDF joint name
};

/// A robot as files: its URDF, its mount file and package map entries (NAME=DIR) that add to
/// or override the mount file's `packages`.
struct RobotFiles {
  std::filesystem::path urdf;
  std::filesystem::path mount;
  std::vector<std::string> packages;
};

/// The robot model with its mount file read.
struct LoadedRobot {
  planning::RobotModel model;
  MountFile mount;
};

/// Reads the URDF and the mount file, package map entries applied, the mount file's acceleration
/// limits set on the model; the model's warnings go to `diagnostics`. Throws InputError naming
/// the file (also for an allowed collision that names a link the URDF does not have, or an
/// acceleration limit for a joint that is not one of the model's degrees of freedom).
[[nodiscard]] LoadedRobot load_robot(const RobotFiles& files, std::ostream& diagnostics);

/// The joint limits a trajectory of the robot is timed with (planning::joint_limits); throws
/// InputError naming the URDF file and the joint when the URDF gives a joint no velocity limit.
[[nodiscard]] planning::JointLimits trajectory_limits(const RobotFiles& files,
                                                      const LoadedRobot& robot);

/// The files a robot was read from: the URDF, the mount file and the URDF's meshes.
[[nodiscard]] std::vector<std::filesystem::path> robot_inputs(const RobotFiles& files,
                                                              const LoadedRobot& robot);

/// Reads a mount file. Throws InputError naming the file, the field and (where known) the
/// line.
[[nodiscard]] MountFile read_mount_file(const std::filesystem::path& path);

/// The mount file as the YAML text read_mount_file reads back; package folders relative to
/// `folder` where that names the same path (the folder the text is written to).
[[nodiscard]] std::string mount_file_yaml(const MountFile& mount,
                                          const std::filesystem::path& folder);

/// Writes mount_file_yaml(mount, file's folder) to `file` (atomically).
void write_mount_file(const std::filesystem::path& file, const MountFile& mount);

/// Parses NAME=DIR (the --package option).
[[nodiscard]] std::pair<std::string, std::filesystem::path> parse_package(const std::string& text);

/// Reads environment files: .bt is an OctoMap octree (at most one), anything else an obstacle
/// mesh (OFF, PLY, OBJ, STL) with the file's stem as id.
[[nodiscard]] planning::Environment read_environment(
    const std::vector<std::filesystem::path>& files);

/// Makes the octree's unknown space inside its bounds count as occupied. Throws InputError
/// when the environment has no octree.
void treat_unknown_as_occupied(planning::Environment& environment);

}  // namespace sightline::apps
