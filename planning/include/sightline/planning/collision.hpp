#pragma once
/// @file
/// Collision checking of the robot against its environment and itself (FCL). FCL types stay in
/// the source file.
///
/// The motion check is conservative in the manner of Schwarzer, Saha and Latombe (2005), the
/// same adaptive bisection the thesis uses for visibility (section 3.7): an interval of a
/// segment is free when, for every link, the clearances at its two ends add up to more than the
/// bound on how far the link can move in between (RobotModel::link_displacement_bound), and for
/// every self-collision pair, more than the bound on their relative motion (the joints between
/// them; RobotModel::relative_displacement_bound). It misses no collision
/// deeper than Options::motion_tolerance.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sightline/geometry/scene.hpp"
#include "sightline/planning/robot_model.hpp"

namespace octomap {
class OcTree;
}

namespace sightline::planning {

/// What the robot must not touch.
struct Environment {
  /// Obstacle meshes with ids (occluders are obstacles too; a transparent rail is only here).
  std::vector<geometry::Occluder> meshes;
  /// An occupancy octree (e.g. built from scans by perception), or null.
  std::shared_ptr<const octomap::OcTree> octree;
  /// How the octree's unknown space counts.
  enum class Unknown { free, occupied } unknown = Unknown::free;
  /// Where unknown space is marked occupied when unknown == occupied (required then).
  Eigen::AlignedBox3d unknown_region;
};

class CollisionChecker {
 public:
  struct Options {
    /// Link pairs allowed to touch, besides adjacent links (links joined by one joint, after
    /// folding fixed joints) which are never checked against each other.
    std::vector<std::pair<std::string, std::string>> allowed_pairs;
    double motion_tolerance = 1e-3;  ///< [m] the motion check misses no deeper collision
    int max_depth = 40;              ///< bisection depth limit of the motion check
    /// Check the robot against itself. Off for a checker of only the obstacles a scene change
    /// added (the roadmap was already free of self-collision).
    bool self_collision = true;
  };

  /// Who touches whom: link names, or "env:ID" / "env:octree".
  struct Contact {
    bool collision = false;
    std::string first, second;
  };

  struct MotionResult {
    bool collision = false;
    double tau = 0.0;  ///< where along the segment the collision was found
    Contact contact;
    std::size_t states_checked = 0;
  };

  /// Builds the collision geometry (meshes of the URDF read through geometry::read_mesh).
  /// Throws InputError for unreadable link meshes or unknown allowed-pair link names.
  CollisionChecker(const RobotModel& robot, Environment environment, const Options& options);
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;

  /// Configuration validity. Thread-safe.
  [[nodiscard]] Contact check(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// The linear joint-space segment qa -> qb (see the file comment). Thread-safe.
  [[nodiscard]] MotionResult check_motion(const Eigen::Ref<const Eigen::VectorXd>& qa,
                                          const Eigen::Ref<const Eigen::VectorXd>& qb) const;
  /// Smallest distance from the robot to the environment [m]; 0 when in contact.
  [[nodiscard]] double clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const;

  /// The link pairs checked for self-collision.
  [[nodiscard]] std::vector<std::pair<std::string, std::string>> self_collision_pairs() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline::planning
