#pragma once
// The perception subcommands of `sightline`: `scene build`, `scene update`, `scan simulate`.
// Internal to apps (main.cpp and the tests include it); not installed.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace sightline::apps {

/// `sightline scene build` arguments.
struct SceneBuildArguments {
  std::vector<std::string> scans;               ///< FILE or FILE@POSE
  std::optional<std::filesystem::path> config;  ///< YAML build options (and scans, targets)
  std::vector<std::string> targets;             ///< X,Y,Z
  std::filesystem::path out;
  bool json = false;
};

/// `sightline scene update` arguments.
struct SceneUpdateArguments {
  std::filesystem::path scene;
  std::vector<std::string> scans;
  std::optional<std::filesystem::path> config;   ///< default: the options the scene was built with
  std::optional<std::filesystem::path> out;      ///< default: replace `scene`
  std::optional<std::filesystem::path> changes;  ///< change list (YAML)
  bool json = false;
};

/// `sightline scan simulate` arguments.
struct ScanSimulateArguments {
  std::vector<std::filesystem::path> scene;  ///< mesh files or one scene folder
  std::string camera;                        ///< pose
  std::string intrinsics;                    ///< fx,fy,cx,cy,WIDTH,HEIGHT
  std::string range;                         ///< MIN,MAX
  double noise = 0.0;
  double noise_quadratic = 0.0;
  double dropout = 0.0;
  std::uint64_t seed = 1;
  std::string format = "binary";
  std::filesystem::path out;
  bool json = false;
};

int run_scene_build(const SceneBuildArguments& args, std::ostream& out, std::ostream& diagnostics,
                    bool progress);
int run_scene_update(const SceneUpdateArguments& args, std::ostream& out, std::ostream& diagnostics,
                     bool progress);
int run_scan_simulate(const ScanSimulateArguments& args, std::ostream& out,
                      std::ostream& diagnostics);

/// Registers the subcommands on `app`; run() dispatches to the parsed one. Holds the option
/// storage CLI11 writes into, so it must outlive parsing and is neither copied nor moved.
class PerceptionCommands {
 public:
  explicit PerceptionCommands(CLI::App& app);
  PerceptionCommands(const PerceptionCommands&) = delete;
  PerceptionCommands& operator=(const PerceptionCommands&) = delete;

  /// The exit code when one of these subcommands was parsed, nullopt otherwise. Throws
  /// InputError on bad input.
  std::optional<int> run(std::ostream& out, std::ostream& diagnostics, bool progress);

 private:
  CLI::App* build_ = nullptr;
  CLI::App* update_ = nullptr;
  CLI::App* simulate_ = nullptr;
  SceneBuildArguments build_args_;
  SceneUpdateArguments update_args_;
  ScanSimulateArguments simulate_args_;
  std::string build_config_, update_config_, update_out_, update_changes_;
};

}  // namespace sightline::apps
