#pragma once
// The fixture of the end-to-end tests: runs the sightline executable and checks what a user sees.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "../support/temp_dir.hpp"

namespace sightline::test {

inline const std::filesystem::path kDatasets =
    std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets";
inline const std::filesystem::path kExample = kDatasets / "examples" / "s_panel";
inline const std::filesystem::path kExp3 = kDatasets / "exp3_s_channel";

/// `p` in single quotes, for a shell command line.
inline std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

/// `text` with the first `from` replaced by `to` (a failure if there is none).
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

struct RunResult {
  int exit_code;
  std::string out, err;
};

class Cli : public ::testing::Test {
 protected:
  RunResult run(const std::string& args) {
    const std::string command = std::string("'") + SIGHTLINE_CLI + "' " + args + " > '" +
                                (dir_.path() / ".stdout").string() + "' 2> '" +
                                (dir_.path() / ".stderr").string() + "'";
    const int status = std::system(command.c_str());
    RunResult r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir_.path() / ".stdout"),
                slurp(dir_.path() / ".stderr")};
    std::filesystem::remove(dir_.path() / ".stdout");
    std::filesystem::remove(dir_.path() / ".stderr");
    return r;
  }
  std::string panel() const { return quoted(kExample / "panel.ply"); }
  std::string points() const { return quoted(kExample / "points.csv"); }
  std::string out(const std::string& name) const { return quoted(dir_.file(name)); }

  // Exit non-zero, one line on stderr containing `message`, and nothing written: no file, no
  // folder, no temporary file in the output folder.
  void expect_refused(const std::string& args, const std::string& message) {
    SCOPED_TRACE(args);
    const RunResult r = run(args);
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    std::string left;
    for (const auto& e : std::filesystem::directory_iterator(dir_.path()))
      left += " " + e.path().filename().string();
    EXPECT_TRUE(left.empty()) << "partial output left behind:" << left;
  }

  TempDir dir_;     // outputs (and nothing else, so leftovers are seen)
  TempDir inputs_;  // inputs a test writes
};

inline const std::filesystem::path kCrs = kDatasets / "robots" / "crs_a465";

class RobotCli : public Cli {
 protected:
  std::string robot() const {
    return "--robot " + quoted(kCrs / "crs_a465.urdf") + " --mount " + quoted(kCrs / "mount.yaml") +
           " ";
  }
  /// The example's panel as the robot's environment.
  std::string panel_env() const { return "--env " + panel() + " "; }
  /// Builds cell.slr in the output folder, `nodes` nodes each joined to its `k` nearest, past
  /// the panel and screened by the field of view on the target 0.02,0.01,1.8 (run it under
  /// ASSERT_NO_FATAL_FAILURE).
  void build_cell_roadmap(int nodes, int k) {
    const RunResult r = run("roadmap build " + robot() + panel_env() + "--nodes " +
                            std::to_string(nodes) + " --k " + std::to_string(k) +
                            " --screen fov --target 0.02,0.01,1.8 -o " + out("cell.slr"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  /// The start of a plan command on cell.slr, with the panel as occluder and environment.
  std::string plan_on_cell() const {
    return "plan " + robot() + "--roadmap " + out("cell.slr") + " --mesh " + panel() + " " +
           panel_env();
  }
};

}  // namespace sightline::test

// The names the end-to-end tests share, for their code in namespace sightline.
namespace sightline {
namespace fs = std::filesystem;
using test::Cli;
using test::kCrs;
using test::kDatasets;
using test::kExample;
using test::kExp3;
using test::quoted;
using test::replaced;
using test::RobotCli;
using test::RunResult;
using test::slurp;
}  // namespace sightline
