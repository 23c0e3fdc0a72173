#pragma once
/// @file
/// The robot as the planners see it: the kinematic chain from a base link to the link that
/// carries the camera, forward kinematics, and bounds on how far things move along a
/// joint-space segment.
///
/// M. A. Baumann, "Path Planning for Improved Target Visibility", MSc thesis, UBC 2009:
/// sections 3.3 and 3.7, Eq. 4.2 (worst-case displacement bound after Schwarzer et al.), and
/// section 7.2 (the pose-aware bound, listed there as future work).
///
/// The model is read from URDF with urdfdom. Fixed joints are folded into the link transforms;
/// revolute, continuous and prismatic joints on the path from the base link to the sensor link
/// are the degrees of freedom, in path order. Links off that path move with their parents;
/// those behind mimic joints follow their master joint (the IRB 6600's balancer).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "sightline/geometry/frustum.hpp"

namespace sightline::planning {

/// Where the camera sits and what it sees. The camera frame C looks along its +z axis.
struct SensorMount {
  std::string base_link;    ///< planning frame W; empty: the URDF's root link
  std::string sensor_link;  ///< the link carrying the camera
  Eigen::Isometry3d X_LC = Eigen::Isometry3d::Identity();  ///< camera in the sensor link's frame
  geometry::CameraFrustum::Options field_of_view;
};

/// package://NAME/... resolves to DIR/... for NAME=DIR.
using PackageMap = std::map<std::string, std::filesystem::path>;

/// One collision shape of a link, in the link's frame.
struct CollisionShape {
  enum class Kind { box, cylinder, sphere, mesh };
  Kind kind = Kind::box;
  Eigen::Isometry3d X_LG = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box: edge lengths; cylinder: (radius,
                                                   ///< length, 0); sphere: (radius, 0, 0)
  std::filesystem::path mesh_file;                 ///< mesh: resolved path
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();
};

/// A link of the whole tree (not only the chain), with how its pose is computed.
struct Link {
  std::string name;
  int parent = -1;  ///< index into links(); -1 for the base
  Eigen::Isometry3d X_PJ =
      Eigen::Isometry3d::Identity();  ///< parent frame -> joint frame at value 0
  enum class Motion { fixed, revolute, prismatic } motion = Motion::fixed;
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();  ///< unit axis in the joint frame
  int dof = -1;  ///< the joint value is multiplier * q[dof] + offset; -1: constant
  double multiplier = 1.0;
  double offset = 0.0;     ///< also the constant value when dof < 0
  std::string joint_name;  ///< the joint from the parent ("" for the base)
  std::vector<CollisionShape> collision;
};

/// The acceleration limit of a joint the mount file gives none for [rad/s^2] or [m/s^2]:
/// deliberately gentle (industrial arms reach several rad/s^2 on their main axes and more on
/// their wrists), so that a path timed with it is safe to try on an arm whose limits are unknown.
inline constexpr double kDefaultMaxAcceleration = 1.0;

/// A degree of freedom: a movable joint on the base-to-sensor path.
struct Joint {
  std::string name;
  enum class Type { revolute, continuous, prismatic } type = Type::revolute;
  double lower = 0.0;         ///< [rad] or [m]; continuous: -pi
  double upper = 0.0;         ///< continuous: +pi (the joint wraps)
  double max_velocity = 0.0;  ///< [rad/s] or [m/s]; 0 when the URDF gives none
  /// [rad/s^2] or [m/s^2]: URDF has no acceleration limits; set from the mount file
  /// (RobotModel::set_max_acceleration), else kDefaultMaxAcceleration.
  double max_acceleration = kDefaultMaxAcceleration;
};

/// Upper bounds on motion along the linear interpolation from qa to qb.
struct SegmentBounds {
  double worst_case = 0.0;  ///< Eq. 4.2: bound on the sensor's arc length [m]
  double pose_aware = 0.0;  ///< the same bound from the actual pose at qa; <= worst_case
};

class RobotModel {
 public:
  /// Reads a URDF file; relative mesh paths resolve against its folder. Throws InputError
  /// naming the file and the problem (see the file comment for what is refused).
  static RobotModel from_urdf_file(const std::filesystem::path& urdf, const SensorMount& mount,
                                   const PackageMap& packages = {});
  /// Reads URDF text; `source` names it in messages, `base_dir` anchors relative mesh paths.
  static RobotModel from_urdf_string(const std::string& xml, std::string_view source,
                                     const std::filesystem::path& base_dir,
                                     const SensorMount& mount, const PackageMap& packages = {});

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] std::size_t dof() const { return joints_.size(); }
  [[nodiscard]] const std::vector<Joint>& joints() const { return joints_; }
  [[nodiscard]] const std::vector<Link>& links() const { return links_; }
  [[nodiscard]] const SensorMount& mount() const { return mount_; }
  /// Index of a link by name, or -1.
  [[nodiscard]] int link_index(std::string_view name) const;
  /// What loading noticed but accepted (e.g. a missing visual mesh, an off-chain joint held
  /// fixed), one line each.
  [[nodiscard]] const std::vector<std::string>& diagnostics() const { return diagnostics_; }
  /// The mesh files the URDF names (collision and visual), resolved: inputs a command must never
  /// write over.
  [[nodiscard]] const std::vector<std::filesystem::path>& mesh_files() const { return files_; }

  /// Sets joint `joint`'s acceleration limit (the URDF has none). Throws InputError unless the
  /// joint exists and the value is finite and positive.
  void set_max_acceleration(std::size_t joint, double value);

  /// Throws InputError unless q has dof() finite values within the limits (continuous joints
  /// excepted); `what` names q in the message.
  void check_configuration(const Eigen::Ref<const Eigen::VectorXd>& q, std::string_view what) const;

  /// qb with every continuous joint moved by a multiple of 2 pi to lie within pi of qa, so
  /// that the linear interpolation qa -> result is the short way round.
  [[nodiscard]] Eigen::VectorXd nearest_equivalent(
      const Eigen::Ref<const Eigen::VectorXd>& qa,
      const Eigen::Ref<const Eigen::VectorXd>& qb) const;
  /// Joint-space distance |qb - qa| with continuous joints taken the short way round.
  [[nodiscard]] double joint_distance(const Eigen::Ref<const Eigen::VectorXd>& qa,
                                      const Eigen::Ref<const Eigen::VectorXd>& qb) const;

  // Forward kinematics: allocation-free, thread-safe. q has dof() entries.

  /// X_WS: the camera frame in the base frame W.
  [[nodiscard]] Eigen::Isometry3d sensor_pose(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// X_WL of every link, in links() order; `X_WL` must have links().size() entries.
  void link_poses(const Eigen::Ref<const Eigen::VectorXd>& q,
                  std::vector<Eigen::Isometry3d>& X_WL) const;

  /// Bounds on the sensor's arc length along the segment qa -> qb.
  [[nodiscard]] SegmentBounds segment_bounds(const Eigen::Ref<const Eigen::VectorXd>& qa,
                                             const Eigen::Ref<const Eigen::VectorXd>& qb) const;
  /// Bound on the arc length of a fixed world point (the target) seen in the camera frame along
  /// the segment: the sensor's arc length plus its rotation times the target's distance.
  [[nodiscard]] double camera_frame_bound(const Eigen::Ref<const Eigen::VectorXd>& qa,
                                          const Eigen::Ref<const Eigen::VectorXd>& qb,
                                          const Eigen::Vector3d& target_W) const;
  /// Bound on how far any point of link `link` (within `link_radius` of its frame origin) moves
  /// along the segment; the worst-case bound, used by the motion collision check.
  [[nodiscard]] double link_displacement_bound(std::size_t link, double link_radius,
                                               const Eigen::Ref<const Eigen::VectorXd>& qa,
                                               const Eigen::Ref<const Eigen::VectorXd>& qb) const;

  /// Bound on how much the distance between two links can shrink along the segment: only the
  /// joints that are not shared by both links' paths from the base move them relative to each
  /// other, so the bound counts those alone (each with its link's reach and radius).
  [[nodiscard]] double relative_displacement_bound(
      std::size_t link_a, double radius_a, std::size_t link_b, double radius_b,
      const Eigen::Ref<const Eigen::VectorXd>& qa,
      const Eigen::Ref<const Eigen::VectorXd>& qb) const;

  /// The largest number of degrees of freedom a model may have.
  static constexpr std::size_t kMaxDof = 16;

 private:
  // One movable joint on the base-to-sensor chain, with the fixed transforms folded in.
  struct ChainJoint {
    Eigen::Isometry3d X_prev_J;  ///< previous chain joint frame (or W) -> this joint frame
    Eigen::Vector3d axis_J;
    bool prismatic = false;
    int dof = -1;
    double multiplier = 1.0, offset = 0.0;
    double reach = 0.0;  ///< worst-case distance from this joint's origin to the sensor
  };

  RobotModel() = default;
  void build_chain();
  double path_bound(std::size_t link, std::size_t skip, double link_radius,
                    const Eigen::Ref<const Eigen::VectorXd>& qa,
                    const Eigen::Ref<const Eigen::VectorXd>& qb) const;
  double joint_value(int dof, double multiplier, double offset,
                     const Eigen::Ref<const Eigen::VectorXd>& q) const;

  std::string name_;
  SensorMount mount_;
  std::vector<Joint> joints_;
  std::vector<Link> links_;  // parents before children; links_[0] is the base link
  std::vector<ChainJoint> chain_;
  Eigen::Isometry3d X_last_C_ = Eigen::Isometry3d::Identity();  // last chain joint -> camera
  // Per link: the chain-or-mimic joints on its path from the base (indices into links_), and
  // the worst-case distance from each of them to the link's frame origin.
  std::vector<std::vector<std::pair<std::size_t, double>>> link_path_reach_;
  std::vector<std::string> diagnostics_;
  std::vector<std::filesystem::path> files_;
};

}  // namespace sightline::planning
