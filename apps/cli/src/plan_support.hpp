#pragma once
// Internal: what plan and replan share (the query from the options, the run-time options, the
// path file and summary).

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "option_checks.hpp"
#include "sightline/cli/commands.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/planning/query.hpp"
#include "sightline/planning/roadmap.hpp"
#include "sightline/planning/trajectory.hpp"

namespace sightline::apps::internal {

/// The edge weights file of a query: --weights, else the roadmap's path + ".weights".
[[nodiscard]] std::filesystem::path weights_file(const PlanArguments& args);

/// The files plan and replan read (the weights file aside).
[[nodiscard]] std::vector<std::filesystem::path> plan_inputs(const PlanArguments& args,
                                                             const LoadedRobot& robot);

/// The start and goal of the options, refused (naming the option) when they name no node of
/// the roadmap or no valid configuration, before any edge is weighed; so is a robot whose
/// trajectory cannot be timed (trajectory_options).
[[nodiscard]] planning::PlanQuery plan_query(const PlanArguments& args,
                                             const planning::Roadmap& roadmap,
                                             const LoadedRobot& robot);

/// The query options with the command's progress line (on `diagnostics` when args.progress)
/// and interrupt hook.
[[nodiscard]] planning::PlanQueryOptions query_options(const PlanArguments& args,
                                                       std::ostream& diagnostics);

/// Throws InputError naming the option when an endpoint could not be used.
void check_connected(const PlanArguments& args, const planning::ConnectedQuery& connected);

/// The path file's format: 2 adds the timed trajectory (t, velocities, accelerations per
/// sample), "quality" and this field; 1 (no field) had untimed samples at max_step.
inline constexpr int kPathFormatVersion = 2;

/// The trajectory timing of a query: the robot's limits (InputError naming the URDF and the
/// joint without a velocity limit) and --sample-period.
[[nodiscard]] planning::TrajectoryOptions trajectory_options(const PlanArguments& args,
                                                             const LoadedRobot& robot);

/// Writes the path file (and --trajectory-csv) with the other staged outputs, prints the
/// summary (`extra` joins the JSON) and returns the exit code.
int write_answer(const PlanArguments& args, const LoadedRobot& robot,
                 const Eigen::Vector3d& target_W, const planning::QueryAnswer& answer,
                 double seconds, const nlohmann::json& extra, OutputTransaction& outputs,
                 std::ostream& out, std::ostream& diagnostics);

}  // namespace sightline::apps::internal
