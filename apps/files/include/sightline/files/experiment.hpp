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

#include "sightline/planning/motion_visibility.hpp"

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
  } roadmap;

  struct Visibility {
    bool field_of_view = true;
    double epsilon = planning::MotionVisibilityOptions{}.epsilon;  ///< [m]
    double merge = 0.01, lambda = 0.99;
  } visibility;

  enum class Planner { static_planner, dynamic_planner } planner = Planner::static_planner;
  double psi_max = 0.05;  ///< dynamic planner [m]

  std::vector<ExperimentTrial> trials;

  /// How the occluders are built from the scans (perception's SceneBuildOptions).
  struct Perception {
    double voxel = 0.01;              ///< [m]
    double cluster_tolerance = 0.03;  ///< [m]
    std::size_t min_cluster_size = 30;
    bool remove_planes = true;           ///< large support planes are obstacles, not occluders
    bool split_planar_clusters = false;  ///< split connected walls (a car body) into planar parts
  } perception;

  struct Quick {
    std::size_t nodes = 200, k = 8, queries = 3;
  } quick;
};

/// Reads an experiment file (or the experiment.yaml inside a dataset folder). Throws
/// InputError / FileError naming the file, the field and the line.
[[nodiscard]] Experiment read_experiment(const std::filesystem::path& path);

/// Checks that every file the experiment names (robot, meshes, scans) exists, so that a run
/// stops before any work. Throws FileError naming the experiment file and the field.
void check_experiment_files(const Experiment& experiment);

}  // namespace sightline::apps
