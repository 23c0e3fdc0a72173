#pragma once
/// @file
/// The `sightline` subcommands as functions, so tests and other programs can run them without a
/// shell. They throw InputError / FileError on bad input; main() turns those into messages.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "sightline/eval/evaluation.hpp"
#include "sightline/eval/sweep.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/files/scene_build_config.hpp"
#include "sightline/files/scene_inputs.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/geometry/scene.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/perception/scan_alignment.hpp"
#include "sightline/perception/simulator.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/query.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::apps {

/// Occluder mesh files and the targets among them.
struct SceneArguments {
  std::vector<std::filesystem::path> meshes;
  std::vector<Eigen::Vector3d> targets_W;
  geometry::OcclusionBoundary::Options boundary;
};

struct BoundaryArguments {
  SceneArguments scene;
  std::optional<std::filesystem::path> out;  ///< .ply gets per-face colours
  bool json = false;
};

struct ClassifyArguments {
  SceneArguments scene;
  std::filesystem::path points;
  std::optional<std::filesystem::path> out;  ///< CSV; standard output when absent
  bool json = false;
};

/// The robot as the CLI names it: URDF, mount file, package map entries (NAME=DIR).
using RobotArguments = RobotFiles;

struct FkArguments {
  RobotArguments robot;
  std::string q;  ///< "Q1,Q2,..."
  bool json = false;
};

struct CheckArguments {
  RobotArguments robot;
  std::vector<std::filesystem::path> environment;
  std::string q;
  bool unknown_occupied = false;  ///< the octree's unknown space (inside its bounds) is occupied
  /// Spheres against a distance field first (default), or FCL only (the thesis's check).
  planning::CollisionMethod collision = planning::CollisionMethod::field;
  bool json = false;
};

struct RoadmapBuildArguments {
  RobotArguments robot;
  std::vector<std::filesystem::path> environment;
  std::filesystem::path scene;  ///< a scene folder: its objects and octree join the environment
  bool unknown_occupied = false;
  planning::CollisionMethod collision = planning::CollisionMethod::field;  ///< as for check
  /// Nodes, k, neighbour metric, orientation weight, seed and threads; the screen's record, the
  /// required nodes and the progress and cancel hooks are filled in by run_roadmap_build.
  planning::RoadmapBuildOptions build;
  planning::ScreenKind screen = planning::ScreenKind::none;
  std::string target;                 ///< "X,Y,Z", needed by fov and visible
  std::vector<std::string> required;  ///< "Q1,Q2,..." nodes added first
  std::filesystem::path out;
  bool json = false;
  bool progress = false;  ///< show progress on `diagnostics`
};

struct RoadmapInfoArguments {
  std::filesystem::path file;
  bool json = false;
};

/// `sightline roadmap build`: samples, connects and saves a roadmap.
int run_roadmap_build(const RoadmapBuildArguments& args, std::ostream& out,
                      std::ostream& diagnostics);
/// `sightline roadmap info`: what a roadmap file holds.
int run_roadmap_info(const RoadmapInfoArguments& args, std::ostream& out);

struct MotionArguments {
  RobotArguments robot;
  std::vector<std::filesystem::path> meshes;  ///< occluders
  std::string target;                         ///< "X,Y,Z"
  std::string from, to;                       ///< "Q1,Q2,..."
  /// Evaluator, bound, field of view, epsilon and lambda.
  planning::MotionVisibilityOptions visibility;
  bool json = false;
};

/// `sightline motion`: where one motion loses the target, its labelled segments and penalties.
int run_motion(const MotionArguments& args, std::ostream& out, std::ostream& diagnostics);

struct PlanArguments {
  RobotArguments robot;
  std::filesystem::path roadmap;
  std::vector<std::filesystem::path> meshes;       ///< occluders
  std::vector<std::filesystem::path> environment;  ///< obstacles the roadmap was built with
  /// A scene folder (sightline scene build): its occluders (unless `meshes` are given) and its
  /// objects and octree as part of the environment, as for roadmap build --scene.
  std::filesystem::path scene;
  std::string target;
  std::optional<std::uint32_t> start_node, goal_node;
  std::string start, goal;  ///< configurations, when no node is given
  /// The planner, psi_max and the iteration limit (dynamic), the visibility options (lambda,
  /// epsilon and field of view: part of the weights-cache key) and the weighing's threads; the
  /// progress and cancel hooks are filled in by run_plan.
  planning::PlanQueryOptions query;
  planning::CollisionMethod collision = planning::CollisionMethod::field;  ///< as for check
  /// The static planner's edge weights: reused when they match the roadmap, occluders, target
  /// and options, else computed and written here. Empty: the roadmap's path + ".weights".
  std::filesystem::path weights;
  bool no_cache = false;  ///< neither read nor write the weights file
  std::filesystem::path out;
  /// The timed trajectory also as CSV for a controller (t, positions, velocities, label); empty:
  /// none. Written with the path file, all or nothing.
  std::filesystem::path trajectory_csv;
  /// [s] between trajectory samples (planning::TrajectoryOptions).
  double sample_period = planning::TrajectoryOptions{}.sample_period;
  bool json = false;  ///< print a JSON summary instead of text
  bool progress = false;
  /// plan: also write the roadmap the answer was planned on (with the nodes --densify added and
  /// the configuration endpoints) here, and its edge weights beside it (PATH.weights).
  std::filesystem::path save_roadmap;
};

/// `sightline plan`: a visibility-aware (or shortest) path, written as JSON a controller can
/// consume.
int run_plan(const PlanArguments& args, std::ostream& out, std::ostream& diagnostics);

struct ReplanArguments {
  /// The query in the changed scene: `meshes` are the occluders now, `environment` the
  /// obstacles now; `weights` (required to exist) holds the scene before.
  PlanArguments plan;
  /// Obstacles that are new or moved (the changed occluders count as well): roadmap nodes and
  /// edges that collide with them are removed.
  std::vector<std::filesystem::path> changed_obstacles;
  std::optional<std::filesystem::path> save_roadmap,
      save_weights;  ///< the updated roadmap and weights
};

/// `sightline replan`: the same query after a scene change, re-using what the change did not
/// reach; reports what was rebuilt.
int run_replan(const ReplanArguments& args, std::ostream& out, std::ostream& diagnostics);

struct EvalArguments {
  std::vector<std::filesystem::path> datasets;  ///< dataset folders (or experiment.yaml files)
  bool all = false;                             ///< every exp* folder under datasets_root
  std::filesystem::path datasets_root = "datasets";
  std::filesystem::path out;  ///< one dataset: its report folder; several: their parent
  /// The run's options (cache_dir empty: OUT/cache), defaults from the library; run_eval sets
  /// out_dir per dataset from `out`, the progress callback from `progress`, and the
  /// cancellation hook to the CLI's interrupt flag.
  EvaluationOptions evaluation;
  /// --sweep: every combination of these values, each an evaluation in OUT/[NAME/]POINT, and
  /// one table OUT/sweep.md (sightline/eval/sweep.hpp); the cache defaults to OUT/cache.
  std::vector<SweepAxis> sweep;
  bool json = false;
  bool progress = false;
};

/// `sightline eval`: the thesis's experiments on datasets, with reports and pictures.
int run_eval(const EvalArguments& args, std::ostream& out, std::ostream& diagnostics);

/// `sightline fk`: the sensor pose and every link pose at q.
int run_fk(const FkArguments& args, std::ostream& out, std::ostream& diagnostics);

/// `sightline check`: whether q collides (with the environment or itself) and which pair.
int run_check(const CheckArguments& args, std::ostream& out, std::ostream& diagnostics);

/// `sightline boundary`: builds the boundary, writes it, prints counts and build time.
/// Mesh diagnostics go to `diagnostics`. Returns the exit code.
int run_boundary(const BoundaryArguments& args, std::ostream& out, std::ostream& diagnostics);

/// `sightline classify`: x,y,z,visible,distance for every point of a CSV file.
int run_classify(const ClassifyArguments& args, std::ostream& out, std::ostream& diagnostics);

/// `sightline scene build` arguments.
struct SceneBuildArguments {
  std::vector<std::string> scans;               ///< FILE or FILE@POSE
  std::optional<std::filesystem::path> config;  ///< YAML build options (and scans, targets)
  std::vector<std::string> targets;             ///< X,Y,Z
  std::filesystem::path out;
  bool json = false;
  bool progress = false;  ///< show progress on `diagnostics`
  /// The scans' units; unset: --config's, else metres with millimetres detected.
  std::optional<perception::Units> units;
  std::vector<BuildOptionValue> build_options;  ///< over --config's (build_option_fields)
};

/// `sightline scene update` arguments.
struct SceneUpdateArguments {
  std::filesystem::path scene;
  std::vector<std::string> scans;
  std::optional<std::filesystem::path> config;   ///< default: the options the scene was built with
  std::optional<std::filesystem::path> out;      ///< default: replace `scene`
  std::optional<std::filesystem::path> changes;  ///< change list (YAML)
  bool json = false;
  bool progress = false;
  std::optional<perception::Units> units;       ///< the new scans' units, as in scene build
  std::vector<BuildOptionValue> build_options;  ///< over the options the update uses
  /// --align METHOD: every scan without a FILE@POSE pose is aligned with METHOD (off: none);
  /// unset: GICP for the scans whose pose cannot be trusted (perception::pose_trusted).
  std::optional<perception::AlignmentMethod> align;
};

/// `sightline scan simulate` arguments.
struct ScanSimulateArguments {
  std::vector<std::filesystem::path> scene;  ///< mesh files or one scene folder
  std::string pose;                          ///< the camera pose X_WC (perception::parse_pose)
  std::string intrinsics;                    ///< fx,fy,cx,cy,WIDTH,HEIGHT, into `camera`
  std::string range;                         ///< MIN,MAX into `camera`; empty: its default
  /// The camera: noise, dropout and seed as given; intrinsics and range from the texts above.
  perception::DepthCamera camera;
  perception::PcdFormat format = perception::PcdFormat::binary;
  std::filesystem::path out;
  bool json = false;
};

/// `sightline scene build`: scans to a scene folder (occluder meshes, obstacles, an octree).
int run_scene_build(const SceneBuildArguments& args, std::ostream& out, std::ostream& diagnostics);
/// `sightline scene update`: new scans compared with a scene; the updated scene and a change list.
int run_scene_update(const SceneUpdateArguments& args, std::ostream& out,
                     std::ostream& diagnostics);
/// `sightline scan simulate`: a simulated depth-camera scan (organized PCD).
int run_scan_simulate(const ScanSimulateArguments& args, std::ostream& out,
                      std::ostream& diagnostics);

}  // namespace sightline::apps
