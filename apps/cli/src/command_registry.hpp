#pragma once
// Internal: every subcommand's <verb>_command.cpp registers its options on the CLI11 app and
// leaves a handler that runs the command with what was parsed; main() runs the parsed one.

#include <CLI/CLI.hpp>
#include <functional>
#include <iosfwd>
#include <vector>

namespace sightline::apps::internal {

struct Command {
  CLI::App* app = nullptr;  ///< the subcommand (for nested ones the innermost, e.g. roadmap build)
  /// Runs the command with the parsed options; returns the exit code, throws InputError.
  std::function<int(std::ostream& out, std::ostream& diagnostics)> run;
  /// Run by every rank of an MPI job, sharing its work (sightline/distributed); otherwise
  /// rank 0 runs it alone and the other ranks wait.
  bool shared_among_ranks = false;
};
using Commands = std::vector<Command>;

/// Whether progress lines go to standard error (it is a terminal).
[[nodiscard]] bool progress_wanted();

void add_boundary_command(CLI::App& app, Commands& commands);
void add_classify_command(CLI::App& app, Commands& commands);
void add_fk_command(CLI::App& app, Commands& commands);
void add_check_command(CLI::App& app, Commands& commands);
void add_roadmap_command(CLI::App& app, Commands& commands);  // roadmap build, roadmap info
void add_motion_command(CLI::App& app, Commands& commands);
void add_plan_command(CLI::App& app, Commands& commands);
void add_replan_command(CLI::App& app, Commands& commands);
void add_eval_command(CLI::App& app, Commands& commands);
void add_scene_command(CLI::App& app, Commands& commands);  // scene build, scene update
void add_scan_command(CLI::App& app, Commands& commands);   // scan simulate
void add_view_command(CLI::App& app, Commands& commands);

}  // namespace sightline::apps::internal
