// The sightline command-line tool: registers the subcommands, parses the arguments, runs the
// parsed one, and turns exceptions into one-line messages and exit codes (0 ok, 1 bad input,
// 2 usage, 3 internal error, 130 interrupted).

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>

#include "command_registry.hpp"
#include "sightline/cli/interrupt.hpp"
#include "sightline/geometry/error.hpp"

int main(int argc, char** argv) {
  using namespace sightline;
  apps::install_interrupt_handlers();
  CLI::App app{"sightline: visibility-aware motion planning"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "sightline 0.1.0");

  apps::internal::Commands commands;
  for (auto* add : {apps::internal::add_boundary_command, apps::internal::add_classify_command,
                    apps::internal::add_fk_command, apps::internal::add_check_command,
                    apps::internal::add_roadmap_command, apps::internal::add_motion_command,
                    apps::internal::add_plan_command, apps::internal::add_replan_command,
                    apps::internal::add_eval_command, apps::internal::add_scene_command,
                    apps::internal::add_scan_command, apps::internal::add_view_command}) {
    add(app, commands);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "sightline: error: " << e.what() << " (see sightline --help)\n";
    return 2;
  }

  try {
    for (const auto& command : commands) {
      if (*command.app) return command.run(std::cout, std::cerr);
    }
  } catch (const apps::Interrupted&) {
    std::cerr << "\nsightline: interrupted; files being written were not replaced\n";
    return 130;
  } catch (const InputError& e) {
    std::cerr << "sightline: error: " << e.what() << '\n';
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave that the file system refuses (too long, not a folder, ...).
    std::cerr << "sightline: error: " << e.path1().string() << ": " << e.code().message() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "sightline: internal error: " << e.what() << '\n';
    return 3;
  }
  return 2;
}
