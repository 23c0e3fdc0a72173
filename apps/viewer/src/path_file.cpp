// Path files (sightline plan -o) read back as viewer paths.

#include "sightline/viewer/path_file.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"

namespace sightline::viewer {
namespace {

[[noreturn]] void refuse(const std::filesystem::path& file, const std::string& problem) {
  throw InputError(file.string() + ": " + problem);
}

Eigen::VectorXd configuration(const std::filesystem::path& file, const nlohmann::json& values,
                              const planning::RobotModel& robot, const std::string& what) {
  if (!values.is_array()) refuse(file, what + " is not a list of joint positions");
  if (values.size() != robot.dof()) {
    refuse(file, what + " has " + std::to_string(values.size()) + " joint positions, the robot (" +
                     robot.name() + ") has " + std::to_string(robot.dof()) +
                     " degrees of freedom: the path is for another robot");
  }
  Eigen::VectorXd q(static_cast<Eigen::Index>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!values[i].is_number()) refuse(file, what + " has a joint position that is not a number");
    q[static_cast<Eigen::Index>(i)] = values[i].get<double>();
  }
  robot.check_configuration(q, file.string() + ": " + what);
  return q;
}

}  // namespace

ViewerPath read_path_file(const std::filesystem::path& file, const planning::RobotModel& robot) {
  std::ifstream in(file, std::ios::binary);
  if (!in || std::filesystem::is_directory(file)) {
    throw FileError(file.string() + ": cannot read the path file (missing or unreadable)");
  }
  geometry::check_file_size(file, geometry::kMaxDataFileBytes, "path file");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    refuse(file, std::string("not a path file (sightline plan -o): not JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("waypoints")) {
    refuse(file, "not a path file (sightline plan -o): no \"waypoints\"");
  }
  ViewerPath path;
  path.name = file.filename().string();
  const auto trajectory = j.find("trajectory");
  if (trajectory != j.end() && trajectory->is_object() && trajectory->contains("samples")) {
    if (const auto names = trajectory->find("joint_names"); names != trajectory->end()) {
      const auto& joints = robot.joints();
      bool same = names->is_array() && names->size() == joints.size();
      for (std::size_t i = 0; same && i < joints.size(); ++i)
        same = (*names)[i].is_string() && (*names)[i].get<std::string>() == joints[i].name;
      if (!same) {
        refuse(file, "its joint names " + names->dump() + " are not the robot's (" + robot.name() +
                         ") degrees of freedom in order: the path is for another robot");
      }
    }
    const auto& samples = (*trajectory)["samples"];
    if (!samples.is_array()) refuse(file, "trajectory.samples is not a list");
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const auto& s = samples[i];
      const std::string what = "trajectory sample " + std::to_string(i + 1);
      if (!s.is_object() || !s.contains("t") || !s["t"].is_number() || !s.contains("positions")) {
        refuse(file, what + " has no time \"t\" or no \"positions\"");
      }
      const double t = s["t"].get<double>();
      if (!std::isfinite(t) || (!path.times.empty() && t < path.times.back())) {
        refuse(file, what + " has a time that is not finite or earlier than the one before");
      }
      path.times.push_back(t);
      path.configurations.push_back(configuration(file, s["positions"], robot, what));
    }
  } else {
    const auto& waypoints = j["waypoints"];
    if (!waypoints.is_array()) refuse(file, "\"waypoints\" is not a list");
    for (std::size_t i = 0; i < waypoints.size(); ++i) {
      path.times.push_back(static_cast<double>(i));
      path.configurations.push_back(
          configuration(file, waypoints[i], robot, "waypoint " + std::to_string(i + 1)));
    }
  }
  if (path.configurations.empty()) {
    refuse(file, "the path is empty (status " +
                     (j.contains("status") ? j["status"].dump() : std::string("unknown")) +
                     "): nothing to show");
  }
  return path;
}

}  // namespace sightline::viewer
