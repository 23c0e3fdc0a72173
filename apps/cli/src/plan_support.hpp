#pragma once
// Internal: what plan and replan share (the query from the options, the run-time options, the
// path file and summary), and choice options (text to enum at the edge) for the robot commands.

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "sightline/cli/commands.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/planning/query.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::apps::internal {

/// An option whose text is one of `choices` (listed in this order in the help and in the
/// message that refuses other text), stored as the mapped value; the help shows the text of
/// the value `value` holds now (the default). A callback sets `value`, not add_option on the
/// variable: CLI11's default-string code would find our to_string(enum) by ADL.
template <typename T>
CLI::Option* add_choice(CLI::App& command, const std::string& name, T& value,
                        const std::vector<std::pair<std::string, T>>& choices,
                        const std::string& description) {
  std::vector<std::string> texts;
  for (const auto& [text, choice] : choices) texts.push_back(text);
  auto* option =
      command
          .add_option_function<T>(
              name, [&value](const T& chosen) { value = chosen; }, description)
          // Transforms run in the reverse order of adding: IsMember refuses other text (with
          // CLI11's usual "X not in {...}"), then the transformer maps the text to the value.
          ->transform(
              CLI::CheckedTransformer(std::map<std::string, T>(choices.begin(), choices.end()))
                  .description(""))
          ->transform(CLI::IsMember(texts))
          ->type_name("TEXT");
  for (const auto& [text, choice] : choices) {
    if (choice == value) option->default_str(text);
  }
  return option;
}

/// The edge weights file of a query: --weights, else the roadmap's path + ".weights".
[[nodiscard]] std::filesystem::path weights_file(const PlanArguments& args);

/// The files plan and replan read (the weights file aside).
[[nodiscard]] std::vector<std::filesystem::path> plan_inputs(const PlanArguments& args,
                                                             const LoadedRobot& robot);

/// The start and goal of the options, refused (naming the option) when they name no node of
/// the roadmap or no valid configuration, before any edge is weighed.
[[nodiscard]] planning::PlanQuery plan_query(const PlanArguments& args,
                                             const planning::Roadmap& roadmap,
                                             const LoadedRobot& robot);

/// The query options with the command's progress line (on `diagnostics` when args.progress)
/// and interrupt hook.
[[nodiscard]] planning::PlanQueryOptions query_options(const PlanArguments& args,
                                                       std::ostream& diagnostics);

/// Throws InputError naming the option when an endpoint could not be used.
void check_connected(const PlanArguments& args, const planning::ConnectedQuery& connected);

/// Writes the path file with the other staged outputs, prints the summary (`extra` joins the
/// JSON) and returns the exit code.
int write_answer(const PlanArguments& args, const LoadedRobot& robot,
                 const Eigen::Vector3d& target_W, const planning::QueryAnswer& answer,
                 double seconds, const nlohmann::json& extra, OutputTransaction& outputs,
                 std::ostream& out, std::ostream& diagnostics);

}  // namespace sightline::apps::internal
