#pragma once
/// @file
/// The probabilistic roadmap the planners search (thesis sections 3.6 and 4.8): nodes are
/// collision-free configurations that pass a screen (e.g. the target inside the camera's field
/// of view), each joined to its k nearest neighbours under a chosen metric by collision-free
/// straight joint-space motions.
///
/// The thesis found that choosing neighbours by the sensor's position in task space, not by
/// joint distance, is what makes good visibility paths exist (experiment 3 against 1-2); that is
/// the default metric here.
///
/// Construction is a batch PRM (Kavraki et al. 1996) with OMPL's GNAT nearest-neighbour
/// structure under our metrics: all nodes are sampled first (seeded, serially), then each
/// node's k nearest neighbours give the candidate edges, which are collision-checked in
/// parallel into a fixed order. OMPL's incremental PRM is not used because it checks edges
/// serially inside its sampling loop; the batch form makes the result independent of the
/// thread count and the node count exact.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/planning/collision.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::planning {

enum class NeighbourMetric : std::uint32_t {
  task_space = 0,   ///< distance between sensor positions [m]
  sensor_pose = 1,  ///< sensor position distance + orientation_weight * rotation angle
  joint_space = 2,  ///< joint-space distance (continuous joints the short way round)
};

/// Parses "task", "pose" or "joint"; throws InputError.
[[nodiscard]] NeighbourMetric parse_neighbour_metric(std::string_view text);
[[nodiscard]] std::string_view to_string(NeighbourMetric metric);

struct RoadmapNode {
  Eigen::VectorXd q;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();  ///< cached sensor pose
};

struct RoadmapEdge {
  std::uint32_t a = 0, b = 0;  ///< node indices, a < b
  double joint_length = 0.0;   ///< joint-space length of the motion
};

/// What the roadmap was built with, stored in its file.
struct RoadmapParameters {
  std::size_t nodes = 1000;  ///< including the required nodes
  std::size_t k = 20;
  NeighbourMetric metric = NeighbourMetric::task_space;
  double orientation_weight = 0.1;  ///< [m/rad], for NeighbourMetric::sensor_pose
  std::uint64_t seed = 1;
  std::string screen = "none";      ///< a description of the node screen, for the record
};

/// A predicate every sampled node must satisfy (required nodes are exempt). Thread-safe.
using NodeScreen = std::function<bool(const Eigen::VectorXd& q, const Eigen::Isometry3d& X_WS)>;

/// The screen of experiments 2-4: the target inside the camera frustum of the robot's mount.
[[nodiscard]] NodeScreen target_in_view(const RobotModel& robot, const Eigen::Vector3d& target_W);
/// The target in view and in line of sight (not occluded, by the boundary's exact test);
/// the boundary must outlive the screen.
[[nodiscard]] NodeScreen target_seen(const RobotModel& robot, const geometry::OcclusionBoundary& boundary,
                                     std::size_t target);

struct RoadmapBuildOptions {
  RoadmapParameters parameters;
  std::vector<Eigen::VectorXd> required;  ///< nodes added first (home, drop-off), in order
  std::size_t threads = 0;                ///< for edge checks; 0: all cores
  std::size_t max_attempts_per_node = 10000;  ///< samples drawn before giving up on a node
  /// Called now and then with a stage name and progress, from one thread at a time (any
  /// thread); may be empty. May throw to stop the build (the exception reaches the caller).
  std::function<void(std::string_view stage, std::size_t done, std::size_t total)> progress;
};

struct RoadmapStats {
  std::size_t nodes = 0, edges = 0, components = 0, largest_component = 0;
  std::size_t min_degree = 0, max_degree = 0;
  double mean_degree = 0.0;
  std::vector<std::size_t> degree_histogram;  ///< [d] = number of nodes of degree d
  std::size_t samples = 0, rejected_collision = 0, rejected_screen = 0;
  std::size_t candidate_edges = 0, rejected_edges = 0;
  double sampling_s = 0.0, neighbours_s = 0.0, collision_s = 0.0, total_s = 0.0;
};

class Roadmap {
 public:
  Roadmap() = default;
  Roadmap(RoadmapParameters parameters, std::uint64_t fingerprint, std::vector<RoadmapNode> nodes,
          std::vector<RoadmapEdge> edges);

  [[nodiscard]] const RoadmapParameters& parameters() const { return parameters_; }
  [[nodiscard]] std::uint64_t fingerprint() const { return fingerprint_; }
  [[nodiscard]] const std::vector<RoadmapNode>& nodes() const { return nodes_; }
  [[nodiscard]] const std::vector<RoadmapEdge>& edges() const { return edges_; }
  /// Edge indices at each node.
  [[nodiscard]] const std::vector<std::vector<std::uint32_t>>& adjacency() const { return adjacency_; }
  /// Structural statistics (no timings).
  [[nodiscard]] RoadmapStats structure() const;

  friend bool operator==(const Roadmap& a, const Roadmap& b);

 private:
  RoadmapParameters parameters_;
  std::uint64_t fingerprint_ = 0;
  std::vector<RoadmapNode> nodes_;
  std::vector<RoadmapEdge> edges_;
  std::vector<std::vector<std::uint32_t>> adjacency_;
};

/// The distance between two nodes under a metric.
[[nodiscard]] double node_distance(const RobotModel& robot, NeighbourMetric metric, double orientation_weight,
                                   const RoadmapNode& a, const RoadmapNode& b);

/// A fingerprint of what a roadmap depends on: the robot model (kinematics, limits, collision
/// shapes and meshes), the mount and the environment.
[[nodiscard]] std::uint64_t roadmap_fingerprint(const RobotModel& robot, const Environment& environment);

struct RoadmapBuildResult {
  Roadmap roadmap;
  RoadmapStats stats;
};

/// Builds a roadmap (see the file comment). Throws InputError for a required node that is
/// invalid or in collision, k = 0, or when no valid node is found within the attempt limit.
[[nodiscard]] RoadmapBuildResult build_roadmap(const RobotModel& robot, const CollisionChecker& checker,
                                               const Environment& environment, const NodeScreen& screen,
                                               const RoadmapBuildOptions& options);

/// A collision-free edge from an arbitrary configuration into a roadmap.
struct Connection {
  std::uint32_t node = 0;
  double joint_length = 0.0;
};

/// Connects q to its k nearest roadmap nodes (under the roadmap's metric) whose straight
/// motion from q is collision-free; nearest first.
[[nodiscard]] std::vector<Connection> connect_configuration(const Roadmap& roadmap, const RobotModel& robot,
                                                            const CollisionChecker& checker,
                                                            const Eigen::VectorXd& q, std::size_t k);

/// The roadmap with one more node (q) joined by the given connections (connect_configuration);
/// the new node's index is the old node count.
[[nodiscard]] Roadmap with_node(const Roadmap& roadmap, const RobotModel& robot, const Eigen::VectorXd& q,
                                const std::vector<Connection>& connections);

/// A digest of a roadmap's content (parameters, fingerprint, nodes, edges): what its file
/// holds, so weights and caches can name the roadmap they belong to.
[[nodiscard]] std::uint64_t roadmap_digest(const Roadmap& roadmap);

/// The roadmap without the edges marked in `remove` (one flag per edge), nodes unchanged so
/// their indices stay valid; `kept` (if given) receives the old index of each remaining edge.
[[nodiscard]] Roadmap without_edges(const Roadmap& roadmap, const std::vector<bool>& remove,
                                    std::vector<std::uint32_t>* kept = nullptr);

/// Writes a roadmap atomically in sightline's versioned format.
void save_roadmap(const std::filesystem::path& path, const Roadmap& roadmap);
/// Reads a roadmap. Throws InputError for a file that is not a roadmap, truncated or corrupted
/// (checksum), of a newer version, or, when expected_fingerprint is not 0, built for another
/// robot or scene.
[[nodiscard]] Roadmap load_roadmap(const std::filesystem::path& path, std::uint64_t expected_fingerprint = 0);

}  // namespace sightline::planning
