// The sightline command-line tool: registers the subcommands, parses the arguments, runs the
// parsed one, and turns exceptions into one-line messages and exit codes (0 ok, 1 bad input,
// 2 usage, 3 internal error, 130 interrupted). Started by mpirun or srun, every rank runs the
// command; rank 0 alone prints, and a rank's failure is agreed among the ranks so that every
// rank ends with the same code (sightline/distributed/communicator.hpp).

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <streambuf>

#include "command_registry.hpp"
#include "sightline/cli/interrupt.hpp"
#include "sightline/distributed/communicator.hpp"
#include "sightline/geometry/error.hpp"

namespace {

using sightline::distributed::Communicator;
using sightline::distributed::FailureKind;
using sightline::distributed::JobFailed;

// Where the ranks other than 0 print: nowhere (rank 0 prints the one copy).
class NullBuffer : public std::streambuf {
 protected:
  int overflow(int c) override { return c == traits_type::eof() ? 0 : c; }
};

int exit_code(FailureKind kind) {
  switch (kind) {
    case FailureKind::input:
      return 1;
    case FailureKind::usage:
      return 2;
    case FailureKind::interrupted:
      return 130;
    case FailureKind::internal:
      break;
  }
  return 3;
}

// The command on every rank of a job of several: an exception on any rank, or on several, ends
// every rank with the lowest failing rank's message (printed by rank 0) and exit code.
template <typename Run>
int run_job(const Communicator& world, const Run& run) {
  NullBuffer nothing;
  std::ostream quiet(&nothing);
  std::ostream& out = world.is_root() ? std::cout : quiet;
  std::ostream& diagnostics = world.is_root() ? std::cerr : quiet;
  try {
    const int code = run(out, diagnostics);
    world.check();  // the last agreement: a rank that failed after the last collective
    return code;
  } catch (...) {
    try {
      world.fail_with_current_exception();
    } catch (const JobFailed& e) {
      if (world.is_root()) {
        if (e.kind() == FailureKind::interrupted)
          std::cerr << "\nsightline: interrupted (" << e.what()
                    << "); files being written were not replaced\n";
        else
          std::cerr << "sightline: error: " << e.what() << '\n';
      }
      return exit_code(e.kind());
    }
  }
  return 3;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace sightline;
  const distributed::Session mpi(argc, argv);  // MPI_Init when started by mpirun or srun
  const Communicator& world = Communicator::world();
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
    return world.is_root() ? app.exit(e) : 0;
  } catch (const CLI::CallForAllHelp& e) {
    return world.is_root() ? app.exit(e) : 0;
  } catch (const CLI::CallForVersion& e) {
    return world.is_root() ? app.exit(e) : 0;
  } catch (const CLI::ParseError& e) {
    const std::string message = std::string(e.what()) + " (see sightline --help)";
    if (world.size() == 1) {
      std::cerr << "sightline: error: " << message << '\n';
      return 2;
    }
    // The others may have parsed theirs (an MPMD job): they learn of it at their first
    // collective instead of waiting for this rank.
    return run_job(world, [&](std::ostream&, std::ostream&) -> int {
      world.check(message, FailureKind::usage);
      return 2;
    });
  }

  const apps::internal::Command* parsed = nullptr;
  for (const auto& command : commands) {
    if (*command.app && parsed == nullptr) parsed = &command;
  }
  if (parsed == nullptr) return 2;
  const auto run = [parsed](std::ostream& out, std::ostream& diagnostics) {
    return parsed->run(out, diagnostics);
  };
  if (world.size() > 1) {
    if (parsed->shared_among_ranks) return run_job(world, run);
    return run_job(world, [&](std::ostream& out, std::ostream& diagnostics) {
      return world.is_root() ? run(out, diagnostics) : 0;
    });
  }
  try {
    return run(std::cout, std::cerr);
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
