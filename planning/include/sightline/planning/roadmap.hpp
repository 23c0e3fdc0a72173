#pragma once
/// @file
/// The probabilistic roadmap the planners search (thesis sections 3.6 and 4.8): nodes are
/// collision-free configurations that pass a screen (e.g. the target inside the camera's field
/// of view), each joined to its k nearest neighbours under a chosen metric by collision-free
/// straight joint-space motions.
///
/// The thesis found that choosing neighbours by the sensor's position in task space, not by
/// joint distance, is what makes good visibility paths exist (experiment 3 against 1-2). Its
/// rule (NeighbourMetric::task_space) joins configurations of different inverse-kinematics
/// branches whose straight joint-space motion swings the arm far to move the camera a little,
/// so NeighbourMetric::local still ranks neighbours by the sensor's position but joins only
/// local motions: of more task-space candidates than k, the k nearest whose joint motion is
/// short and whose sensor arc stays close to the straight line (LocalEdgeOptions). Parts of the
/// roadmap that only longer motions join (another branch, a sparse region) are joined by
/// bridges, the shortest free ones among the other candidates, so a local roadmap is as
/// connected as the candidates make it. It is the default; the thesis's rule is
/// NeighbourMetric::task_space, unchanged (its roadmaps are byte for byte what they were).
/// NeighbourMetric::joint_local is the same filter and bridges over candidates ranked by
/// joint-space distance: the local form of the joint_space rule (experiments 1-2), which stays
/// as the thesis ran it.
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

#include "sightline/geometry/cancellation.hpp"
#include "sightline/geometry/enum_names.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/planning/collision.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::planning {

enum class NeighbourMetric : std::uint32_t {
  task_space = 0,   ///< distance between sensor positions [m] (the thesis's rule)
  sensor_pose = 1,  ///< sensor position distance + orientation_weight * rotation angle
  joint_space = 2,  ///< joint-space distance (continuous joints the short way round)
  /// Ranked by the distance between sensor positions [m] like task_space, but only local
  /// motions joined (LocalEdgeOptions).
  local = 3,
  /// Ranked by joint-space distance like joint_space, but only local motions joined
  /// (LocalEdgeOptions), with bridges as under local: the local rule of roadmaps whose thesis
  /// rule is joint_space (experiments 1-2).
  joint_local = 4,
};

/// Whether the rule joins only local motions (local, joint_local): it has LocalEdgeOptions,
/// bridges, and the statistics rejected_nonlocal and bridge_*.
[[nodiscard]] constexpr bool is_local_rule(NeighbourMetric metric) {
  return metric == NeighbourMetric::local || metric == NeighbourMetric::joint_local;
}

/// Parses "local", "joint-local", "task", "pose" or "joint"; throws InputError.
[[nodiscard]] NeighbourMetric parse_neighbour_metric(std::string_view text);
inline constexpr std::pair<NeighbourMetric, const char*> kNeighbourMetricNames[] = {
    {NeighbourMetric::local, "local"},
    {NeighbourMetric::joint_local, "joint-local"},
    {NeighbourMetric::task_space, "task"},
    {NeighbourMetric::sensor_pose, "pose"},
    {NeighbourMetric::joint_space, "joint"}};
constexpr const auto& enum_names(NeighbourMetric) { return kNeighbourMetricNames; }
[[nodiscard]] inline std::string_view to_string(NeighbourMetric metric) {
  return enum_name(metric);
}

struct RoadmapNode {
  Eigen::VectorXd q;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();  ///< cached sensor pose
};

struct RoadmapEdge {
  std::uint32_t a = 0, b = 0;  ///< node indices, a < b
  double joint_length = 0.0;   ///< joint-space length of the motion
};

/// Which motions the local rules (NeighbourMetric::local, joint_local) join. A motion qa -> qb is
/// local when its joint-space length is at most max_joint_distance and the sensor's arc along it
/// (sensor_arc_length) is at most max_arc_ratio times the straight line between its ends (plus
/// arc_slack, so that motions that hardly move the sensor, e.g. a wrist turn, are judged by the
/// joint cap alone).
struct LocalEdgeOptions {
  std::size_t candidates = 8;       ///< candidates per node (by the rule's ranking): candidates * k
  double max_arc_ratio = 2.0;       ///< sensor arc / chord bound
  double max_joint_distance = 2.0;  ///< [rad, m] joint-space length bound
  double arc_slack = 0.005;         ///< [m] added to the arc bound
  friend bool operator==(const LocalEdgeOptions&, const LocalEdgeOptions&) = default;
};

/// What the roadmap was built with, stored in its file.
struct RoadmapParameters {
  std::size_t nodes = 1000;  ///< including the required nodes
  std::size_t k = 20;
  NeighbourMetric metric = NeighbourMetric::local;
  double orientation_weight = 0.1;  ///< [m/rad], for NeighbourMetric::sensor_pose
  std::uint64_t seed = 1;
  std::string screen = "none";  ///< a description of the node screen, for the record
  LocalEdgeOptions local;       ///< for the local rules (is_local_rule; stored only for them)
};

/// The sensor's arc length [m] along the straight joint-space motion qa -> qb (qb already the
/// nearest equivalent of qa), by sampling at steps of at most `max_step` in every joint and
/// summing the sensor's displacements. Throws InputError unless max_step > 0.
[[nodiscard]] double sensor_arc_length(const RobotModel& robot,
                                       const Eigen::Ref<const Eigen::VectorXd>& qa,
                                       const Eigen::Ref<const Eigen::VectorXd>& qb,
                                       double max_step = 0.01);

class Roadmap;

/// How far a roadmap's edges move the arm and its sensor.
struct EdgeQuality {
  std::size_t measured = 0;      ///< edges measured (every one, or an even sample)
  double joint_length = 0.0;     ///< mean joint-space length [rad, m]
  double sensor_arc = 0.0;       ///< mean sensor arc length [m]
  double sensor_chord = 0.0;     ///< mean distance between the sensor's end positions [m]
  double arc_ratio = 0.0;        ///< mean arc / chord over edges whose chord is >= 1 mm
  double max_arc_ratio = 0.0;    ///< largest arc / chord over those edges
  std::size_t short_chords = 0;  ///< edges whose chord is < 1 mm (not in the ratios)
};

/// The edge quality of at most `max_edges` edges, evenly spaced in edge order (all when there
/// are fewer), each arc by sensor_arc_length at 0.01 steps; in parallel over `threads` (0: all
/// cores), the result independent of the count.
[[nodiscard]] EdgeQuality edge_quality(const Roadmap& roadmap, const RobotModel& robot,
                                       std::size_t max_edges, std::size_t threads = 0);

/// Whether the motion qa -> qb (qb the nearest equivalent of qa) is local under `options`
/// (see LocalEdgeOptions).
[[nodiscard]] bool is_local_motion(const RobotModel& robot, const LocalEdgeOptions& options,
                                   const Eigen::Ref<const Eigen::VectorXd>& qa,
                                   const Eigen::Ref<const Eigen::VectorXd>& qb);

/// A predicate every sampled node must satisfy (required nodes are exempt). Thread-safe.
using NodeScreen = std::function<bool(const Eigen::VectorXd& q, const Eigen::Isometry3d& X_WS)>;

/// The screen of experiments 2-4: the target inside the camera frustum of the robot's mount.
[[nodiscard]] NodeScreen target_in_view(const RobotModel& robot, const Eigen::Vector3d& target_W);
/// The target in view and in line of sight (not occluded, by the boundary's exact test);
/// the boundary must outlive the screen.
[[nodiscard]] NodeScreen target_seen(const RobotModel& robot,
                                     const geometry::OcclusionBoundary& boundary,
                                     std::size_t target);

/// The node screens a roadmap can be built with.
enum class ScreenKind {
  none,           ///< every collision-free sample is a node
  field_of_view,  ///< target_in_view
  visible,        ///< target_seen: in view and in line of sight
};

inline constexpr std::pair<ScreenKind, const char*> kScreenKindNames[] = {
    {ScreenKind::field_of_view, "fov"},
    {ScreenKind::visible, "visible"},
    {ScreenKind::none, "none"}};
constexpr const auto& enum_names(ScreenKind) { return kScreenKindNames; }
[[nodiscard]] inline std::string_view to_string(ScreenKind kind) { return enum_name(kind); }
/// Parses "none", "fov" or "visible"; throws InputError.
[[nodiscard]] ScreenKind parse_screen_kind(std::string_view text);

/// The screen of that kind for the target: empty for none, target_in_view for field_of_view,
/// target_seen for visible against a boundary of `occluders` built here with `boundary` (and
/// owned by the screen: copies of the screen share it; `occluders` are used only for visible).
[[nodiscard]] NodeScreen node_screen(ScreenKind kind, const RobotModel& robot,
                                     const std::vector<geometry::Occluder>& occluders,
                                     const Eigen::Vector3d& target_W,
                                     const geometry::OcclusionBoundary::Options& boundary = {});

/// Runs work over [0, count) in contiguous blocks and returns, in block order, the bytes
/// `run(begin, end)` returned for each block (a block may be empty). The roadmap build hands it
/// its independent checks; without one it runs a single block here. sightline::distributed
/// shares the blocks among the ranks of an MPI job, each rank receiving every block's bytes, so
/// that every rank builds the same roadmap: the ranks must be given the same inputs.
using ShareWork = std::function<std::vector<std::string>(
    std::size_t count, const std::function<std::string(std::size_t begin, std::size_t end)>& run)>;

struct RoadmapBuildOptions {
  RoadmapParameters parameters;
  std::vector<Eigen::VectorXd> required;      ///< nodes added first (home, drop-off), in order
  std::size_t threads = 0;                    ///< for edge checks; 0: all cores
  std::size_t max_attempts_per_node = 10000;  ///< samples drawn before giving up on a node
  /// Called now and then with a stage name and progress, from one thread at a time (any
  /// thread); may be empty. May throw to stop the build (the exception reaches the caller).
  std::function<void(std::string_view stage, std::size_t done, std::size_t total)> progress;
  /// Polled for every sample, node and candidate edge (from any thread); when it returns true
  /// the build throws Cancelled. May be empty.
  CancelHook cancelled = {};
  /// Shares the collision checks of the candidate edges and of the bridges' batches (see
  /// ShareWork); progress then counts this process's block. May be empty.
  ShareWork share = {};
};

struct RoadmapStats {
  std::size_t nodes = 0, edges = 0, components = 0, largest_component = 0;
  std::size_t min_degree = 0, max_degree = 0;
  double mean_degree = 0.0;
  std::vector<std::size_t> degree_histogram;  ///< [d] = number of nodes of degree d
  std::size_t samples = 0, rejected_collision = 0, rejected_screen = 0;
  std::size_t candidate_edges = 0, rejected_edges = 0;
  std::size_t rejected_nonlocal = 0;  ///< the local rules: candidates not local
  /// The local rules: non-local candidates checked to join components, and those kept
  std::size_t bridge_checks = 0, bridge_edges = 0;
  double sampling_s = 0.0, neighbours_s = 0.0, collision_s = 0.0, total_s = 0.0;
};

/// One obstacle a roadmap's nodes and edges were checked against.
struct ObstacleDigest {
  std::string id;            ///< the mesh id, or "octree" (for messages)
  std::uint64_t digest = 0;  ///< of the geometry alone, so a renamed copy is the same obstacle
  friend bool operator==(const ObstacleDigest&, const ObstacleDigest&) = default;
};

/// What a roadmap's nodes and edges were checked for, stored in its file: the robot and mount,
/// and every obstacle each of them is free of. A roadmap is valid in a scene only when it was
/// checked against each obstacle of that scene (check_scene).
struct RoadmapProvenance {
  std::uint64_t robot = 0;                ///< robot_fingerprint(); 0: not recorded (old format)
  std::vector<ObstacleDigest> obstacles;  ///< obstacle_digests() of the scene checked against
  friend bool operator==(const RoadmapProvenance&, const RoadmapProvenance&) = default;
};

class Roadmap {
 public:
  Roadmap() = default;
  Roadmap(RoadmapParameters parameters, RoadmapProvenance provenance,
          std::vector<RoadmapNode> nodes, std::vector<RoadmapEdge> edges);

  [[nodiscard]] const RoadmapParameters& parameters() const { return parameters_; }
  [[nodiscard]] const RoadmapProvenance& provenance() const { return provenance_; }
  /// One number for the provenance (robot and obstacles), for names and messages.
  [[nodiscard]] std::uint64_t fingerprint() const;
  [[nodiscard]] const std::vector<RoadmapNode>& nodes() const { return nodes_; }
  [[nodiscard]] const std::vector<RoadmapEdge>& edges() const { return edges_; }
  /// Edge indices at each node.
  [[nodiscard]] const std::vector<std::vector<std::uint32_t>>& adjacency() const {
    return adjacency_;
  }
  /// Structural statistics (no timings).
  [[nodiscard]] RoadmapStats structure() const;
  /// The connected components: each one's nodes in increasing index order, the components in
  /// order of their smallest node (so the first of the largest is the one holding the smallest
  /// node among them).
  [[nodiscard]] std::vector<std::vector<std::uint32_t>> components() const;

  friend bool operator==(const Roadmap& a, const Roadmap& b);

 private:
  RoadmapParameters parameters_;
  RoadmapProvenance provenance_;
  std::vector<RoadmapNode> nodes_;
  std::vector<RoadmapEdge> edges_;
  std::vector<std::vector<std::uint32_t>> adjacency_;
};

/// The distance between two nodes under a metric.
[[nodiscard]] double node_distance(const RobotModel& robot, NeighbourMetric metric,
                                   double orientation_weight, const RoadmapNode& a,
                                   const RoadmapNode& b);

/// A digest of the robot model (kinematics, limits, collision shapes and meshes) and the mount.
[[nodiscard]] std::uint64_t robot_fingerprint(const RobotModel& robot);
/// A digest per obstacle of an environment: each mesh (by id), and the octree with how its
/// unknown space counts ("octree").
[[nodiscard]] std::vector<ObstacleDigest> obstacle_digests(const Environment& environment);
/// What a roadmap checked for this robot in this environment records.
[[nodiscard]] RoadmapProvenance roadmap_provenance(const RobotModel& robot,
                                                   const Environment& environment);
/// Roadmap::fingerprint() of a roadmap checked for this robot in this environment.
[[nodiscard]] std::uint64_t roadmap_fingerprint(const RobotModel& robot,
                                                const Environment& environment);

/// The obstacles of `environment` that the roadmap was not checked against (meshes, and the
/// octree with its unknown-space setting): what a scene change must check its edges against.
[[nodiscard]] Environment unchecked_obstacles(const Roadmap& roadmap,
                                              const Environment& environment);

/// How a roadmap's scene must relate to the scene it is used in.
enum class SceneMatch {
  same,                   ///< checked against exactly the obstacles now (plan, caches)
  obstacles_may_be_gone,  ///< every obstacle now checked; ones since removed are harmless
};

/// Throws InputError naming `source` unless the roadmap was built for this robot and mount
/// (robot_fingerprint, joint count), its nodes are within the robot's joint limits and its
/// sensor poses and edge lengths agree with the robot's kinematics (check_robot), and, for
/// check_scene, it was checked against every obstacle of `environment` (naming the first that
/// it was not checked against, or under SceneMatch::same the first it was checked against
/// that is gone).
void check_robot(const Roadmap& roadmap, const RobotModel& robot, const std::string& source);
void check_scene(const Roadmap& roadmap, const RobotModel& robot, const Environment& environment,
                 SceneMatch match, const std::string& source);

/// The roadmap after every node and edge was checked against the obstacles `checked` (those
/// that collide removed, e.g. by update_for_scene_change), for use in `now`: it records the
/// obstacles of `now` that it was checked against, before or in `checked`, and forgets those no
/// longer in `now`. An obstacle of `now` checked in neither stays unrecorded, so check_scene
/// keeps refusing the roadmap in `now`: a roadmap cannot be re-stamped without the check.
[[nodiscard]] Roadmap rechecked(const Roadmap& roadmap, const Environment& now,
                                const Environment& checked);

struct RoadmapBuildResult {
  Roadmap roadmap;
  RoadmapStats stats;
};

/// Builds a roadmap (see the file comment). Throws InputError for a required node that is
/// invalid or in collision, k = 0, or when no valid node is found within the attempt limit.
[[nodiscard]] RoadmapBuildResult build_roadmap(const RobotModel& robot,
                                               const CollisionChecker& checker,
                                               const Environment& environment,
                                               const NodeScreen& screen,
                                               const RoadmapBuildOptions& options);

/// A collision-free edge from an arbitrary configuration into a roadmap.
struct Connection {
  std::uint32_t node = 0;
  double joint_length = 0.0;
};

/// Connects q to its k nearest roadmap nodes (under the roadmap's metric) whose straight
/// motion from q is collision-free; nearest first. Under the local rules (is_local_rule), the k
/// nearest of the candidates whose motion is local, or, when none of those is free, the k
/// nearest candidates as under task_space or joint_space (so that a configuration far from
/// every node still connects).
[[nodiscard]] std::vector<Connection> connect_configuration(const Roadmap& roadmap,
                                                            const RobotModel& robot,
                                                            const CollisionChecker& checker,
                                                            const Eigen::VectorXd& q,
                                                            std::size_t k);

/// The roadmap with one more node (q) joined by the given connections (connect_configuration);
/// the new node's index is the old node count.
[[nodiscard]] Roadmap with_node(const Roadmap& roadmap, const RobotModel& robot,
                                const Eigen::VectorXd& q,
                                const std::vector<Connection>& connections);

/// A digest of a roadmap's content (parameters, provenance, nodes, edges): what its file
/// holds, so weights and caches can name the roadmap they belong to.
[[nodiscard]] std::uint64_t roadmap_digest(const Roadmap& roadmap);

/// The roadmap without the edges marked in `remove` (one flag per edge), nodes unchanged so
/// their indices stay valid; `kept` (if given) receives the old index of each remaining edge.
[[nodiscard]] Roadmap without_edges(const Roadmap& roadmap, const std::vector<bool>& remove,
                                    std::vector<std::uint32_t>* kept = nullptr);

/// The largest magnitude of a stored joint value [rad or m] or sensor position [m]: nothing
/// downstream overflows below it.
inline constexpr double kRoadmapCoordinateBound = 1e6;

/// Writes a roadmap atomically in sightline's versioned format: version 3 (with the
/// LocalEdgeOptions) for NeighbourMetric::local, version 4 (the same layout) for joint_local,
/// otherwise version 2, byte for byte what it was before the local rules existed, so older
/// readers still read those (and refuse a joint_local file as of a newer version).
void save_roadmap(const std::filesystem::path& path, const Roadmap& roadmap);
/// Reads a roadmap. Throws InputError for a file that is not a roadmap, truncated or corrupted
/// (checksum), of a newer version, or holding values no roadmap has: joint values and sensor
/// poses not finite or beyond kRoadmapCoordinateBound, rotations that are not rotations, edge
/// lengths negative or not finite, edges to no node or to their own node. Version-1 files
/// (one fingerprint, no per-obstacle record) are read with an empty provenance, which
/// check_robot refuses ("rebuild").
[[nodiscard]] Roadmap load_roadmap(const std::filesystem::path& path);
/// Reads a roadmap and checks it for the robot (check_robot).
[[nodiscard]] Roadmap load_roadmap(const std::filesystem::path& path, const RobotModel& robot);
/// Reads a roadmap and checks it for the robot and the scene (check_scene).
[[nodiscard]] Roadmap load_roadmap(const std::filesystem::path& path, const RobotModel& robot,
                                   const Environment& environment, SceneMatch match);

}  // namespace sightline::planning
