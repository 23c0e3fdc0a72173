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
///
/// With CollisionMethod::field (the default) the same test is first made on spheres that cover
/// each link (sphere_model.hpp) against a conservative distance field of the environment
/// (distance_field.hpp): a state is free of the environment when every sphere's field bound
/// exceeds its radius, and an interval is free for a link when, for every sphere, its clearance
/// bounds at the two ends add up to more than the bound on its centre's motion
/// (link_displacement_bound at the centre's distance from the link origin; a ball does not
/// care how it turns). Self-collision pairs are tested the same way on sphere-sphere gaps
/// (relative_displacement_bound). Both are lower bounds of the exact distances, so a test they
/// pass the exact one passes too; only links and pairs they cannot settle go to FCL, whose FCL
/// objects are then made lazily. A link whose spheres are all clear at both ends of an interval
/// that they do not settle has the interval halved instead of asking FCL for distances (cheaper,
/// and the bisection ends: the halves' motion bounds shrink while the clearances stay). States
/// are still checked exactly (FCL for every link whose spheres touch the field's obstacles), so
/// the guarantee is the FCL check's. Links that no joint moves (the base and what is fixed to
/// it) are checked against the environment once, by the constructor: their contact is the same
/// in every state, and a motion whose ends are free keeps them free. CollisionMethod::fcl is the
/// thesis's FCL-only check.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sightline/geometry/scene.hpp"
#include "sightline/planning/distance_field.hpp"
#include "sightline/planning/robot_model.hpp"
#include "sightline/planning/sphere_model.hpp"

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
  /// A distance field built earlier (e.g. read from a scene folder), or null. The checker uses
  /// it only when its fingerprint is that of these obstacles and the field options; otherwise
  /// it builds a new one (a stale field is never used).
  std::shared_ptr<const DistanceField> field;
};

/// How CollisionChecker settles states and motions.
enum class CollisionMethod {
  fcl,    ///< FCL for every link and state (the thesis's check)
  field,  ///< covering spheres against a distance field first, FCL only near contact
};

/// The octree as the checker tests it: the environment's, with every unknown cell of
/// unknown_region marked occupied when unknown space counts as occupied (null without an
/// octree). Throws InputError when it counts as occupied but no region is given.
[[nodiscard]] std::shared_ptr<const octomap::OcTree> checked_octree(const Environment& environment);

/// What the checker's distance field is built from: the environment's meshes (pointers into it)
/// and the occupied leaves of `checked` (checked_octree(environment)) as solid boxes.
[[nodiscard]] FieldObstacles field_obstacles(const Environment& environment,
                                             const std::shared_ptr<const octomap::OcTree>& checked);

class CollisionChecker {
 public:
  struct Options {
    /// Link pairs allowed to touch, besides adjacent links (links joined by one joint, after
    /// folding fixed joints) which are never checked against each other.
    std::vector<std::pair<std::string, std::string>> allowed_pairs = {};
    double motion_tolerance = 1e-3;  ///< [m] the motion check misses no deeper collision
    int max_depth = 40;              ///< bisection depth limit of the motion check
    /// Check the robot against itself. Off for a checker of only the obstacles a scene change
    /// added (the roadmap was already free of self-collision).
    bool self_collision = true;
    CollisionMethod method = CollisionMethod::field;
    DistanceField::Options field = {};  ///< the environment's field (CollisionMethod::field)
    SphereCoverOptions spheres = {};    ///< the robot's spheres (CollisionMethod::field)
    /// Spheres made earlier (e.g. read from a cache), or null; used only when their
    /// fingerprint matches the robot and Options::spheres.
    std::shared_ptr<const SphereModel> sphere_model = nullptr;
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
    /// FCL collide and distance calls made (0: settled by the spheres and the field alone).
    std::size_t fcl_queries = 0;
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

  /// The environment's distance field (null for CollisionMethod::fcl), and whether it was the
  /// one given in Environment::field (fingerprint matched) rather than built.
  [[nodiscard]] std::shared_ptr<const DistanceField> field() const;
  [[nodiscard]] bool field_reused() const;
  /// The robot's spheres (null for CollisionMethod::fcl), and whether they were the ones given
  /// in Options::sphere_model (fingerprint matched) rather than made.
  [[nodiscard]] std::shared_ptr<const SphereModel> sphere_model() const;
  [[nodiscard]] bool sphere_model_reused() const;

  /// The link pairs checked for self-collision.
  [[nodiscard]] std::vector<std::pair<std::string, std::string>> self_collision_pairs() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline::planning
