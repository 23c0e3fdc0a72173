#pragma once
/// @file
/// The 3D viewer page: one self-contained HTML file (three.js inlined, no network, no server)
/// showing a scene, its occlusion boundary, a roadmap's sensor positions and the robot moving
/// along one or more paths, with the camera frustum, the line of sight coloured by visibility
/// and an inset of what the camera sees.
///
/// The robot's link poses are computed here with planning::RobotModel's forward kinematics at
/// the paths' frames and written into the page as JSON (each link's collision geometry once, a
/// pose per link per frame), so the page only sets transforms: it parses no URDF, and the arm
/// is exactly where the planner thinks it is (same kinematics, mimic joints, fixed joints, mount).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/geometry/scene.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::viewer {

/// A robot motion: configurations at increasing times.
struct ViewerPath {
  std::string name;                             ///< shown in the page's path list
  std::vector<double> times;                    ///< [s], non-decreasing, one per configuration
  std::vector<Eigen::VectorXd> configurations;  ///< robot.dof() values each
};

/// What the page shows. Pointers are not owned; they must outlive the call.
struct ViewerInputs {
  const planning::RobotModel* robot = nullptr;  ///< required
  std::vector<geometry::Occluder> occluders;    ///< drawn in reds; they hide the target
  std::vector<geometry::Occluder> obstacles;    ///< drawn in blue-greys; collision only
  /// The occlusion boundary of `occluders` (front, separating and cap faces, each switchable in
  /// the page), and the visibility predicate of the line of sight. May be null: then no boundary
  /// is drawn and the line of sight is coloured by the field of view alone.
  const geometry::OcclusionBoundary* boundary = nullptr;
  std::size_t target = 0;  ///< which of the boundary's targets (when boundary is set)
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> roadmap_W;  ///< sensor positions of a roadmap's nodes
  std::vector<ViewerPath> paths;           ///< may be empty: the robot stands at `home`
  /// The configuration shown without a path; empty: zero (clamped to the joint limits).
  Eigen::VectorXd home;
};

struct ViewerOptions {
  std::string title = "sightline";
  /// three.js's ES module build (three.module.min.js), read and inlined into the page. Default:
  /// the file installed by scripts/install-deps (npm ci in apps/viewer/web), as configured by
  /// CMake (default_three_module()).
  std::filesystem::path three_module;
  /// Whether being outside the camera's field of view counts as not seeing the target (the
  /// line of sight's colour); the occlusion test always counts.
  bool field_of_view = true;
  /// Frames of a path are evenly spaced in time, at most this far apart [s] (the path's
  /// configurations interpolated linearly in joint space, as the planner's motions are)...
  double frame_period = 0.04;
  /// ... and at most this many per path (longer paths get longer frame periods).
  std::size_t max_frames = 400;
  /// Meshes with more triangles are simplified (vertex clustering) to about this many.
  std::size_t max_mesh_triangles = 20000;
  /// Segments around the circumference of cylinders and spheres of the robot's collision shapes.
  int round_segments = 20;
};

/// The three.js module file configured at build time (CMake cache variable
/// SIGHTLINE_THREE_MODULE): apps/viewer/web/node_modules/three/build/three.module.min.js.
[[nodiscard]] std::filesystem::path default_three_module();

/// The data the page shows, as the JSON text embedded in it (format "sightline-viewer" 1):
/// meshes, boundary, roadmap, robot links (geometry in link frames), camera, and per path its
/// frames: times, link poses (x, y, z, qx, qy, qz, qw per link), sensor poses, visibility.
/// Throws InputError for inconsistent inputs (no robot, a configuration with the wrong joint
/// count or outside the limits, times that decrease or are not finite, a path without
/// configurations, a target index out of range), naming the path.
[[nodiscard]] std::string viewer_data(const ViewerInputs& inputs, const ViewerOptions& options);

/// The whole page: viewer_data() with the viewer's script and three.js inlined. Throws FileError
/// naming the file when three.js cannot be read (with how to install it).
[[nodiscard]] std::string viewer_page(const ViewerInputs& inputs, const ViewerOptions& options);

/// Writes viewer_page() to `file` atomically (a temporary file renamed into place): on any error
/// nothing is written.
void write_viewer_page(const std::filesystem::path& file, const ViewerInputs& inputs,
                       const ViewerOptions& options);

}  // namespace sightline::viewer
