#pragma once
/// @file
/// The scene build options file (`sightline scene build --config`, README "Scene build
/// options"): perception::SceneBuildOptions plus the scans and targets to build from. The same
/// text, without scans and targets, is stored in a scene folder's provenance so that
/// `scene update` rebuilds with the options the scene was built with.

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sightline/files/scene_folder.hpp"
#include "sightline/perception/scan_checks.hpp"
#include "sightline/perception/scene_build.hpp"

namespace sightline::apps {

struct BuildConfig {
  perception::SceneBuildOptions options;
  std::vector<std::string> scans;  ///< FILE[@POSE], relative to the config file's folder
  std::vector<Eigen::Vector3d> targets;
  /// The scans' units (`units: m` or `mm`); unset: metres, with millimetres detected.
  std::optional<perception::Units> units;
};

/// Reads a build options file. Throws InputError naming the file, the field and the line.
[[nodiscard]] BuildConfig read_build_config(const std::filesystem::path& file);

/// Reads build options stored as text in `field` of `file` (a scene folder's provenance).
[[nodiscard]] BuildConfig read_embedded_build_config(const std::string& text,
                                                     const std::filesystem::path& file,
                                                     const std::string& field);

/// The options as the YAML text read_build_config reads back. Callbacks cannot be stored.
[[nodiscard]] std::string build_options_yaml(const perception::SceneBuildOptions& options);

/// The scene folder of a build, as `sightline scene build` writes it: the occluding objects as
/// occluders, the others (support planes) as obstacles, each object's method, the targets, the
/// scans with their poses, the build options and the points a later `scene update` aligns to.
[[nodiscard]] SceneFolder built_scene_folder(const perception::BuiltScene& built,
                                             const std::vector<perception::Scan>& scans,
                                             const perception::SceneBuildOptions& options,
                                             const std::vector<Eigen::Vector3d>& targets);

/// One build option as the command line offers it (`scene build --help`), generated from the
/// same field list as the YAML file (build_options_yaml.hpp), so a field added once appears in
/// both.
struct BuildOptionField {
  std::string key;          ///< the dotted YAML key, "outliers.mean_k"
  std::string flag;         ///< "--outliers-mean-k"
  std::string description;  ///< one line, with the default
  bool repeatable = false;  ///< a list: each occurrence is one entry
};

/// Every field of perception::SceneBuildOptions the YAML file holds, in file order.
[[nodiscard]] std::vector<BuildOptionField> build_option_fields();

/// Command-line values of one option: its dotted key and each occurrence's text (YAML).
struct BuildOptionValue {
  std::string key;
  std::vector<std::string> texts;
};

/// Applies command-line values over `options` (read from a file, or the defaults), each text read
/// as the YAML value of its key with the file's checks; a list option's texts replace the file's
/// list. Throws InputError naming the flag and the problem.
void apply_build_options(perception::SceneBuildOptions& options,
                         const std::vector<BuildOptionValue>& values);

}  // namespace sightline::apps
