#pragma once
// Internal: options that several subcommands share (occluder scenes, robot files, the plan
// query), registered once.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "sightline/cli/commands.hpp"

namespace sightline::apps::internal {

// Raw option values; converted after parsing so that errors name the option.
struct SceneOptions {
  std::vector<std::string> meshes;
  std::vector<std::string> targets;
  double radius = geometry::OcclusionBoundary::Options{}.radius;
  bool caps = false;
};

void add_scene_options(CLI::App& command, SceneOptions& o);
[[nodiscard]] SceneArguments to_scene(const SceneOptions& o);

void add_robot_files(CLI::App& command, RobotArguments& robot);
void add_robot_options(CLI::App& command, RobotArguments& robot, std::string& q);

// Options of plan and replan parsed into other types than PlanArguments holds.
struct PlanExtras {
  CLI::Option* start_option = nullptr;
  CLI::Option* goal_option = nullptr;
  std::uint32_t start_node = 0, goal_node = 0;
  void apply(PlanArguments& a) const;
};

void add_plan_options(CLI::App& command, PlanArguments& a, PlanExtras& x);

}  // namespace sightline::apps::internal
