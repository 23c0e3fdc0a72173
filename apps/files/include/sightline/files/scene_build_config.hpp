#pragma once
/// @file
/// The scene build options file (`sightline scene build --config`, README "Scene build
/// options"): perception::SceneBuildOptions plus the scans and targets to build from. The same
/// text, without scans and targets, is stored in a scene folder's provenance so that
/// `scene update` rebuilds with the options the scene was built with.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "sightline/perception/scene_build.hpp"

namespace sightline::apps {

struct BuildConfig {
  perception::SceneBuildOptions options;
  std::vector<std::string> scans;  ///< FILE[@POSE], relative to the config file's folder
  std::vector<Eigen::Vector3d> targets;
};

/// Reads a build options file. Throws InputError naming the file, the field and the line.
[[nodiscard]] BuildConfig read_build_config(const std::filesystem::path& file);

/// Reads build options stored as text in `field` of `file` (a scene folder's provenance).
[[nodiscard]] BuildConfig read_embedded_build_config(const std::string& text,
                                                     const std::filesystem::path& file,
                                                     const std::string& field);

/// The options as the YAML text read_build_config reads back. Callbacks cannot be stored.
[[nodiscard]] std::string build_options_yaml(const perception::SceneBuildOptions& options);

}  // namespace sightline::apps
