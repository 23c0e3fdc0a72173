#pragma once
/// @file
/// Reading the path files `sightline plan` and `sightline replan` write, as viewer paths.

#include <filesystem>

#include "sightline/planning/robot_model.hpp"
#include "sightline/viewer/viewer.hpp"

namespace sightline::viewer {

/// A path file (JSON): format 2's timed trajectory (trajectory.samples[].t and .positions), or
/// for format 1 its waypoints one second apart. Its joint names, when given, must be the robot's
/// degrees of freedom in order; every configuration must have robot.dof() finite values within
/// the joint limits. The path is named by the file's name. Throws FileError when the file cannot
/// be read, InputError naming the file and the problem otherwise (not JSON, not a path file,
/// no samples, wrong joint count or names, decreasing times).
[[nodiscard]] ViewerPath read_path_file(const std::filesystem::path& file,
                                        const planning::RobotModel& robot);

}  // namespace sightline::viewer
