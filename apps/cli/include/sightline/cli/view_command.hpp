#pragma once
/// @file
/// `sightline view` as a function: the 3D viewer page of a scene, a robot and its paths.

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "sightline/cli/commands.hpp"
#include "sightline/viewer/viewer.hpp"

namespace sightline::apps {

struct ViewArguments {
  RobotArguments robot;
  /// A scene folder (sightline scene build): its occluders (unless `meshes` are given),
  /// obstacles and first target (unless `target` is given).
  std::filesystem::path scene;
  std::vector<std::filesystem::path> meshes;       ///< occluders
  std::vector<std::filesystem::path> environment;  ///< obstacle meshes (octrees are not shown)
  std::string target;                              ///< "X,Y,Z"; empty: the scene's first
  std::filesystem::path roadmap;                   ///< optional: its sensor positions
  std::vector<std::filesystem::path> paths;        ///< path files (sightline plan -o)
  std::filesystem::path out;                       ///< the HTML page
  /// The boundary's radius and caps (geometry::OcclusionBoundary::Options).
  geometry::OcclusionBoundary::Options boundary;
  /// Title, field of view, frames per path; three_module empty: the one CMake configured.
  viewer::ViewerOptions page;
  bool json = false;
};

/// `sightline view`: writes the page (atomically; nothing on error) and prints what it holds.
int run_view(const ViewArguments& args, std::ostream& out, std::ostream& diagnostics);

}  // namespace sightline::apps
