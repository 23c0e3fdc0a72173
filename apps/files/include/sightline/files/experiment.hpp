#pragma once
/// @file
/// A dataset's experiment.yaml: the workcell, the thesis's parameters and its published
/// numbers, for `sightline eval` (see datasets/README.md for the format).

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sightline/perception/scene_build.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::apps {

/// A mesh file with the id the scene knows it by.
struct SceneMesh {
  std::string id;
  std::filesystem::path mesh;  ///< absolute, or relative to the working directory
};

/// The thesis's published figures for one table, each optional (the thesis does not give all).
struct ThesisFigures {
  std::string table;
  std::map<std::string, double>
      values;  ///< flattened: "n", "t", "aware.penalty_mean", "outcomes.success", ...
  [[nodiscard]] std::optional<double> get(const std::string& key) const;
};

struct ExperimentTrial {
  std::string name;
  std::vector<SceneMesh> occluders;          ///< ground truth
  std::vector<std::filesystem::path> scans;  ///< recorded (simulated) scans of the same scene
  std::size_t queries = 100;
  std::size_t iterations = 25;  ///< dynamic planner iteration limit
  std::uint64_t seed = 1;
  enum class Endpoints { any, visible } endpoints = Endpoints::any;
  ThesisFigures thesis;
};

struct Experiment {
  std::filesystem::path file;  ///< the experiment.yaml read
  std::string name, title;
  std::filesystem::path urdf, mount;
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();
  std::vector<SceneMesh> obstacles;  ///< collision only

  struct Roadmap {
    std::size_t nodes = 1000, k = 20;
    std::string neighbours = "task", screen = "none";
    std::uint64_t seed = 1;
    /// What the local rules join (`roadmap.local`); eval builds the local form of the thesis's
    /// rule (task -> local, joint -> joint-local) with these unless --thesis.
    planning::LocalEdgeOptions local;
  } roadmap;

  struct Visibility {
    bool field_of_view = true;
    double epsilon = planning::MotionVisibilityOptions{}.epsilon;  ///< [m]
    double merge = planning::MotionVisibilityOptions{}.merge;
    double lambda = planning::MotionVisibilityOptions{}.lambda;
  } visibility;

  enum class Planner { static_planner, dynamic_planner } planner = Planner::static_planner;
  double psi_max = 0.05;  ///< dynamic planner [m]

  std::vector<ExperimentTrial> trials;

  /// How the occluders are built from the scans: every build option, in the build options
  /// file's keys (plus the older flat keys voxel, cluster_tolerance, min_cluster_size,
  /// remove_planes and split_planar_clusters).
  using Perception = sightline::perception::SceneBuildOptions;
  Perception perception;

  struct Quick {
    std::size_t nodes = 200, k = 8, queries = 3;
  } quick;
};

/// Reads an experiment file (or the experiment.yaml inside a dataset folder). Throws
/// InputError / FileError naming the file, the field and the line.
[[nodiscard]] Experiment read_experiment(const std::filesystem::path& path);

/// The experiment as the YAML text read_experiment reads back, paths relative to `folder`
/// where that names the same path (the folder the text is written to).
[[nodiscard]] std::string experiment_yaml(const Experiment& experiment,
                                          const std::filesystem::path& folder);

/// Writes experiment_yaml(experiment, file's folder) to `file` (atomically).
void write_experiment(const std::filesystem::path& file, const Experiment& experiment);

/// Checks that every file the experiment names (robot, meshes, scans) exists, so that a run
/// stops before any work. Throws FileError naming the experiment file and the field.
void check_experiment_files(const Experiment& experiment);

}  // namespace sightline::apps
