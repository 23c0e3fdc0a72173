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

inline const std::filesystem::path kExample =
    std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets" / "examples" / "s_panel";

struct RunResult {
  int exit_code;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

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
  std::string panel() const { return "'" + (kExample / "panel.ply").string() + "'"; }
  std::string points() const { return "'" + (kExample / "points.csv").string() + "'"; }
  std::string out(const std::string& name) const { return "'" + dir_.file(name).string() + "'"; }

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

inline const std::filesystem::path kCrs =
    std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets" / "robots" / "crs_a465";

class RobotCli : public Cli {
 protected:
  std::string robot() const {
    return "--robot '" + (kCrs / "crs_a465.urdf").string() + "' --mount '" +
           (kCrs / "mount.yaml").string() + "' ";
  }
};

}  // namespace sightline::test
