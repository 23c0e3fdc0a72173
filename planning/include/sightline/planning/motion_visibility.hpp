#pragma once
/// @file
/// Where along one roadmap motion the camera gains or loses its target, and what that costs.
///
/// M. A. Baumann, "Path Planning for Improved Target Visibility", MSc thesis, UBC 2009:
/// sections 4.3-4.5 and 4.7, Algorithms 5 and 6 (with SPEC.md's corrections).
///
/// Occlusion segmentation bisects the interpolation parameter tau of the joint-space segment.
/// An interval holds no visibility change when d1 + d2 > delta (Schwarzer et al.'s condition):
/// d the distance of the sensor to the occlusion boundary at the interval's ends, delta a bound
/// on the sensor's arc length in between (MotionBounds; RobotModel::segment_bounds for
/// Bound::worst_case and Bound::one_sided). Intervals whose bound falls below epsilon stop the
/// recursion, and a crossing is recorded there when the exact visibility of the two ends differs
/// (asked only then), so every visibility change longer than epsilon is found and placed to
/// within epsilon / 2. The exact distances are asked only where bounds on them (the distance is
/// 1-Lipschitz: a sample's parents bound it, a parent's closest boundary point bounds it from
/// above, and so does an optional BoundaryDistanceGrid or BoundaryDistanceField) cannot decide
/// d1 + d2 > delta, which gives the same decisions; on final intervals the ends' exact visibility
/// decides (asked only when their distance bounds do not already cover the chord between them). The
/// field-of-view segmentation is the same bisection on the target's distance to the frustum walls
/// in the camera frame, bounded by MotionBounds::camera_frame_arc (RobotModel::camera_frame_bound
/// for the other bounds). Segments between the merged crossings are labelled at their midpoints
/// with the exact predicates; their arc lengths integrate the sensor's exact speed (adaptive
/// Simpson).
///
/// The dense baseline samples the sensor at arc-length steps of at most epsilon / 2 and asks the
/// ray-cast oracle and the frustum at every sample. Evaluator::dense steps uniformly in tau over
/// the bounds (max of the pose-aware sensor bound and the camera-frame bound, both loose), so it
/// takes more samples than the geometry needs. Evaluator::ideal_dense is the fairest dense
/// sampler: it first measures the true arcs of the edge with FK alone (a chord polyline of the
/// sensor position and of the target in the camera frame, refined until each piece is shorter
/// than epsilon / 2), then places the samples so that between two consecutive ones neither the
/// sensor nor the target in the camera frame moves farther than epsilon / 2 along those
/// polylines (short of the true arcs by a second-order amount): as few ray casts as the true
/// geometry allows.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "sightline/geometry/enum_names.hpp"
#include "sightline/geometry/frustum.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/planning/distance_field.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::planning {

/// Bounds on the distance to one target's occlusion boundary from a grid of exact distances at
/// cell centres, filled lazily (a cell's distance is computed the first time a point in it is
/// asked). The distance to a set is 1-Lipschitz, so for p in the cell of centre c,
/// d(c) - |p - c| <= d(p) <= d(c) + |p - c|. The adaptive evaluator settles an interval by these
/// bounds where they decide d1 + d2 > delta either way, and asks the exact distance only where
/// they cannot: the same decisions as with exact distances everywhere, so the same crossings.
/// Thread-safe: cells are filled with atomic stores (two threads may compute one cell, with the
/// same value). Outside its box the grid gives no bounds. The boundary is referenced.
class BoundaryDistanceGrid {
 public:
  struct Options {
    Eigen::AlignedBox3d box;   ///< [m] where the sensor can be (e.g. the robot's reach)
    double resolution = 0.02;  ///< [m] cell edge
  };
  /// Throws InputError for an empty or non-finite box, a non-positive resolution, or more than
  /// 2^27 cells.
  BoundaryDistanceGrid(const geometry::OcclusionBoundary& boundary, std::size_t target,
                       const Options& options);
  ~BoundaryDistanceGrid();
  BoundaryDistanceGrid(const BoundaryDistanceGrid&) = delete;
  BoundaryDistanceGrid& operator=(const BoundaryDistanceGrid&) = delete;

  struct Bounds {
    double lower = 0.0, upper = 0.0;  ///< [m]
  };
  /// Bounds on the distance from p_W to the boundary; false outside the box.
  bool bounds(const Eigen::Vector3d& p_W, Bounds& out) const;
  [[nodiscard]] std::size_t target() const { return target_; }
  /// Cells whose distance has been computed so far.
  [[nodiscard]] std::size_t filled() const;

 private:
  struct Cells;
  const geometry::OcclusionBoundary& boundary_;
  std::size_t target_ = 0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double resolution_ = 0.02;
  std::array<std::int64_t, 3> size_{};
  std::unique_ptr<Cells> cells_;
};

/// A precomputed conservative distance field of one target's occlusion boundary (issue 17): per
/// voxel a lower bound of the distance to the boundary, and an upper bound where the clamp allows
/// one, with which the adaptive evaluator settles intervals without exact distances; and the
/// exact distances it still asks, three times faster than the boundary's (exact_distance). On
/// the benchmark's edges the grid spares few exact distances (at 2 cm it is 4-7 cm loose, and the
/// decisions left are closer than that) while the exact distances pay: build it with
/// `grid = false` to weigh many edges of one target (bench/planning_bench.cpp, adaptive_tree).
///
/// Built on DistanceField (the collision field's grid, marking and exact distance transform)
/// over the boundary's triangles of this target clipped to the workspace box W grown by
/// M = Options::max_distance on every side (B'): the separating faces reach Options::radius
/// (5 m) from the target, far outside where the sensor can be, and only their part in B' can be
/// nearer than M to a point of W. Clipping is exact (Sutherland-Hodgman against B''s six
/// planes; each clipped polygon is the triangle's part in B'); for the grid the pieces are split
/// further into triangles with edges of at most 3 cells, so that marking visits few cells per
/// piece. The clipped triangles also make a bounding-volume hierarchy for exact distances
/// (exact_distance), faster than the boundary's own search, whose separating faces reach metres.
///
/// Bounds, for p in W, T the target's boundary and C its part in B':
/// - lower: d(p, T) = min(d(p, C), d(p, T \ C)) and every point of T \ C lies outside B', more
///   than M from p, so d(p, T) >= min(d(p, C), M) >= DistanceField's lower bound of d(p, C)
///   (which never exceeds M: it is clamped there).
/// - upper: C is a subset of T, so d(p, T) <= d(c, C) + |p - c| for the centre c of p's cell,
///   and d(c, C) <= D(c) + h (D the transform's distance to the nearest marked centre, which
///   lies within h, half the cell diagonal, of C); the stored value recovers D to within 1e-5 m
///   when it is below the clamp (else no upper bound).
/// Outside W bounds() gives none. Tested against exact distances at random points
/// (tests/planning/boundary_field_test.cpp). Thread-safe, allocation-free queries. The build
/// takes about 1 s at 2 cm for the S panel over the CRS A465's reach (bench/planning_bench.cpp,
/// field_build_ms).
class BoundaryDistanceField {
 public:
  struct Options {
    Eigen::AlignedBox3d workspace;  ///< [m] where the sensor can be (see MotionBounds::reach_box)
    double resolution = 0.02;       ///< [m] cell edge
    double max_distance = 0.5;      ///< [m] clamp M, and the clip margin around the workspace
    /// Refuse fields needing more memory than this [bytes]: the grid (4 bytes per cell) and the
    /// clipped pieces (checked before anything is allocated).
    std::uint64_t max_bytes = std::uint64_t{1} << 30;
    /// Build the grid (bounds()); without it only exact_distance() answers, and the build takes
    /// well under a millisecond for the S panel instead of about a second (the grid's marking).
    bool grid = true;
  };
  /// Throws InputError for an empty or non-finite workspace, a resolution or max_distance that
  /// DistanceField refuses, a target the boundary does not have, or more than max_bytes.
  BoundaryDistanceField(const geometry::OcclusionBoundary& boundary, std::size_t target,
                        const Options& options);

  struct Bounds {
    double lower = 0.0;                                      ///< [m]
    double upper = std::numeric_limits<double>::infinity();  ///< [m]
  };
  /// Bounds on the distance from p_W to the target's boundary; false outside the workspace or
  /// without the grid.
  bool bounds(const Eigen::Vector3d& p_W, Bounds& out) const {
    if (!grid_ || !workspace_.contains(p_W)) return false;
    if (field_.empty()) {  // no boundary within M of the workspace
      out.lower = max_distance_;
      out.upper = std::numeric_limits<double>::infinity();
      return true;
    }
    const Eigen::Vector3d u = (p_W - origin_) / resolution_;
    const Eigen::Vector3d f(std::floor(u.x()), std::floor(u.y()), std::floor(u.z()));
    if ((f.array() < 0.0).any() || (f.array() >= cells_.array()).any()) {
      out.lower = std::min(field_.lower_bound(p_W), max_distance_);
      out.upper = std::numeric_limits<double>::infinity();
      return true;
    }
    const Eigen::Vector3d c = origin_ + resolution_ * (f + Eigen::Vector3d::Constant(0.5));
    const double at_c = field_.lower_bound(c);
    const double r = (p_W - c).norm();
    out.lower = std::max(0.0, at_c - r);
    out.upper = at_c < unclamped_below_ ? at_c + upper_slack_ + r + 1e-9
                                        : std::numeric_limits<double>::infinity();
    return true;
  }
  /// The exact distance from p_W to the target's boundary, when p_W lies in the workspace and the
  /// boundary is nearer than min(below, max_distance) (false otherwise: ask the boundary). Then
  /// only its part in the clip box matters (the rest is farther than max_distance), and that part
  /// is searched in a bounding-volume hierarchy of the clipped pieces, which stay small where
  /// the boundary's own triangles (its separating faces) reach metres. Equal to the boundary's
  /// distance up to rounding. `below` [m]: an upper bound already known (infinity if none).
  bool exact_distance(const Eigen::Vector3d& p_W, double below, double& out) const;
  [[nodiscard]] std::size_t target() const { return target_; }
  /// The field of the clipped boundary (its grid, resolution, cells).
  [[nodiscard]] const DistanceField& field() const { return field_; }
  /// Triangles of the clipped boundary the grid was built from (0 without the grid).
  [[nodiscard]] std::size_t pieces() const { return pieces_; }
  [[nodiscard]] const Eigen::AlignedBox3d& workspace() const { return workspace_; }

 private:
  std::size_t target_ = 0;
  Eigen::AlignedBox3d workspace_;
  double max_distance_ = 0.5;
  double resolution_ = 0.02;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();  // the field's grid
  Eigen::Vector3d cells_ = Eigen::Vector3d::Zero();   // its size, as doubles
  double unclamped_below_ = 0.0;  // a centre's lower bound below this: D was not clamped
  double upper_slack_ = 0.0;      // 2 h + rounding
  std::size_t pieces_ = 0;
  bool grid_ = false;
  DistanceField field_;
  // The hierarchy: a node's pieces are [first, first + count) of pieces_ (a leaf) or its
  // children are the next node and `right`.
  struct Node {
    Eigen::AlignedBox3d box;
    std::uint32_t first = 0, count = 0, right = 0;
  };
  std::vector<Node> nodes_;
  std::vector<std::array<Eigen::Vector3d, 3>> corners_;  // of the pieces, in hierarchy order
  static constexpr std::uint32_t kLeafPieces = 4;
  void build_hierarchy(const geometry::TriangleMesh& pieces);
};

/// What the camera must see: one target of a boundary (adaptive evaluator) or of an oracle
/// (dense evaluator), both built from the same occluders. Referenced, not owned.
struct VisibilityTarget {
  const geometry::OcclusionBoundary* boundary = nullptr;  ///< needed by the adaptive evaluator
  const geometry::LineOfSightOracle* oracle = nullptr;    ///< needed by the dense evaluators
  std::size_t index = 0;                                  ///< which target of the boundary
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();
  /// Optional, for the adaptive evaluator: distance bounds of `boundary`'s target `index` that
  /// spare exact distances (the results are the same with and without it).
  const BoundaryDistanceGrid* grid = nullptr;
  /// Optional, for the adaptive evaluator: the precomputed field of the same target. Its grid's
  /// bounds spare exact distances, and its hierarchy answers the exact distances asked (3x
  /// faster than the boundary's search). The crossings are the same with and without it (the
  /// exact distances differ only by rounding; bit-identical crossings in the tests and on the
  /// benchmark's 656 edges). Build it once per target and reuse it for every edge.
  const BoundaryDistanceField* field = nullptr;
};

struct MotionVisibilityOptions {
  enum class Evaluator { adaptive, dense, ideal_dense };
  /// pose_aware: MotionBounds (both ends' poses); one_sided: RobotModel::segment_bounds's
  /// pose-aware bound and camera_frame_bound (from qa's pose alone; the default before issue
  /// 17); worst_case: Eq. 4.2 and camera_frame_bound.
  enum class Bound { worst_case, pose_aware, one_sided };
  enum class LengthMetric { joint_space, task_space };

  Evaluator evaluator = Evaluator::adaptive;
  Bound bound = Bound::pose_aware;
  bool field_of_view = true;   ///< also segment by the camera frustum (Alg. 6)
  double epsilon = 0.01;       ///< sampling parameter [m]
  double merge = 0.01;         ///< merge threshold mu, in tau
  int max_depth = 40;          ///< bisection depth limit
  double arc_accuracy = 1e-4;  ///< accuracy of each arc length [m] (adaptive chord refinement)
  double lambda = 0.99;        ///< w = (1 - lambda) w_dist + lambda w_occ, lambda in [0, 1)
  LengthMetric length = LengthMetric::joint_space;  ///< what w_dist measures
  bool temporal = false;     ///< w_occ is the time out of sight [s] (time_out_of_sight)
  bool hard = false;         ///< any loss makes the weight prohibitive
  double prohibitive = 1e9;  ///< the weight of a lossy edge in hard mode
};

enum class SegmentLabel { visible, occluded, out_of_view, occluded_and_out_of_view };

struct VisibilityCrossing {
  enum class Kind { occlusion, field_of_view };
  double tau = 0.0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< sensor position there
  Kind kind = Kind::occlusion;
};

struct LabelledSegment {
  double tau_begin = 0.0, tau_end = 1.0;
  SegmentLabel label = SegmentLabel::visible;
  double arc_length = 0.0;  ///< sensor arc length over the segment [m]
};

/// The visibility of one motion qa -> qb.
struct MotionVisibility {
  std::vector<VisibilityCrossing> crossings;  ///< merged, sorted by tau
  std::vector<LabelledSegment> segments;      ///< cover [0, 1] in order
  double w_occ = 0.0;   ///< sensor arc length out of sight [m]; temporal: time out of sight [s]
  double w_dist = 0.0;  ///< joint-space [rad] or task-space [m] length
  double weight = 0.0;  ///< (1 - lambda) w_dist + lambda w_occ, or prohibitive
  /// [s] of the motion timed rest-to-rest under the joints' velocity and acceleration limits
  /// (trajectory.hpp's time_motion, as a timed path runs it); when a joint has no velocity
  /// limit, of the constant-velocity motion under the limits given (0 if none).
  double time_out_of_sight = 0.0;
  double longest_loss = 0.0;  ///< longest contiguous out-of-sight arc within the motion [m]
  double sensor_arc = 0.0;    ///< the sensor's whole arc length [m]
  std::size_t samples = 0;    ///< positions the segmentation sampled (bisection or dense samples)
  std::size_t distance_evaluations = 0;    ///< exact boundary distance queries (adaptive)
  std::size_t visibility_evaluations = 0;  ///< exact visibility or oracle queries
  std::size_t frustum_evaluations = 0;
  std::size_t fk_evaluations = 0;
};

/// The adaptive evaluator's bounds under Bound::pose_aware: on one interval of a motion, bounds
/// on the sensor's arc length and on the arc length of the target seen in the camera frame, from
/// the base-to-sensor chain's joint frames at both ends (no FK in between). Both are proven in
/// motion_visibility_bounds.cpp and checked against densely sampled arcs in the tests:
/// - sensor: the sum over the chain, last joint first, of |dq_i| times a bound on the sensor's
///   distance to axis i along the interval, min(reach_i, (rho_a + rho_b + D_i) / 2,
///   min(rho_a, rho_b) + D_i), rho the distance at the two ends and D_i the bound of the joints
///   after i; RobotModel::segment_bounds's pose-aware bound is rho_a + D_i (one end only);
/// - camera frame: the target's velocity in the camera frame is that of the point of the sensor's
///   frame at the target, so the same sum with the target's distance to each axis, first joint
///   first (the joints before i move axis i relative to the target);
///   RobotModel::camera_frame_bound bounds it by the sensor's arc plus the L1 rotation times the
///   target's distance, which counts a turn about an axis through the target in full.
class MotionBounds {
 public:
  /// The chain at one configuration.
  struct Frames {
    std::array<Eigen::Vector3d, RobotModel::kMaxDof> origin{}, axis{};  ///< joint i, world
    std::array<double, RobotModel::kMaxDof> value{};  ///< joint i's value (multiplier q + offset)
    Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();  ///< the camera
  };

  explicit MotionBounds(const RobotModel& robot);

  /// A box holding every position of the sensor: the ball of the chain's worst-case reach
  /// around its first joint's origin (fixed in the base frame W).
  [[nodiscard]] Eigen::AlignedBox3d reach_box() const;

  /// The frames at q; X_WS equals RobotModel::sensor_pose(q) up to rounding.
  void frames(const Eigen::Ref<const Eigen::VectorXd>& q, Frames& out) const;
  /// Bound on the sensor's arc length along the straight joint-space motion between a and b [m].
  [[nodiscard]] double sensor_arc(const Frames& a, const Frames& b) const;
  /// Bound on the arc length of target_W in the camera frame along the same motion [m].
  [[nodiscard]] double camera_frame_arc(const Frames& a, const Frames& b,
                                        const Eigen::Vector3d& target_W) const;
  /// The same, given sensor_arc(a, b).
  [[nodiscard]] double camera_frame_arc(const Frames& a, const Frames& b,
                                        const Eigen::Vector3d& target_W, double sensor) const;
  /// The sensor's velocity d p / d tau at `at` along the straight joint-space motion from a to b
  /// (tau in [0, 1] over the whole motion) [m].
  [[nodiscard]] Eigen::Vector3d sensor_velocity(const Frames& at, const Frames& a,
                                                const Frames& b) const;

 private:
  struct ChainJoint {
    Eigen::Isometry3d X_prev_J = Eigen::Isometry3d::Identity();
    Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();
    bool prismatic = false;
    int dof = 0;
    double multiplier = 1.0, offset = 0.0;
    double reach = 0.0;  ///< worst-case distance from the joint's origin to the camera
  };
  std::vector<ChainJoint> chain_;
  Eigen::Isometry3d X_last_C_ = Eigen::Isometry3d::Identity();
};

/// Evaluates the motion qa -> qb (qb already the nearest equivalent of qa for continuous
/// joints). Thread-safe on const inputs. Throws InputError when the evaluator's structure is
/// missing from `target` or options are out of range.
[[nodiscard]] MotionVisibility evaluate_motion(const RobotModel& robot,
                                               const VisibilityTarget& target,
                                               const Eigen::VectorXd& qa, const Eigen::VectorXd& qb,
                                               const MotionVisibilityOptions& options);

/// The same motion traversed from qb to qa.
[[nodiscard]] MotionVisibility reversed(const MotionVisibility& motion);

/// psi of a path: the longest contiguous out-of-sight arc length, runs that span several
/// consecutive motions joined. Motions in traversal order (reverse those walked backwards).
[[nodiscard]] double longest_loss(const std::vector<MotionVisibility>& path);

/// The loss of sight along a path so far: psi, and the run still going on at its end.
struct LossRun {
  double longest = 0.0;  ///< [m]
  double current = 0.0;  ///< [m]; 0 when the path ends in sight
};
/// Which way a motion qa -> qb is travelled.
enum class Traversal { forward, backward };
/// `run` extended by one motion (backward: as reversed(motion) would be): the step longest_loss
/// folds over a path, so a search that grows paths motion by motion bounds bit for bit the psi
/// that every planner reports.
[[nodiscard]] LossRun continue_loss(LossRun run, const MotionVisibility& motion,
                                    Traversal traversal = Traversal::forward);

[[nodiscard]] bool is_visible(SegmentLabel label);
inline constexpr std::pair<MotionVisibilityOptions::Evaluator, const char*> kEvaluatorNames[] = {
    {MotionVisibilityOptions::Evaluator::adaptive, "adaptive"},
    {MotionVisibilityOptions::Evaluator::dense, "dense"},
    {MotionVisibilityOptions::Evaluator::ideal_dense, "ideal_dense"}};
constexpr const auto& enum_names(MotionVisibilityOptions::Evaluator) { return kEvaluatorNames; }
inline constexpr std::pair<MotionVisibilityOptions::Bound, const char*> kBoundNames[] = {
    {MotionVisibilityOptions::Bound::pose_aware, "pose"},
    {MotionVisibilityOptions::Bound::worst_case, "worst"},
    {MotionVisibilityOptions::Bound::one_sided, "one_sided"}};
constexpr const auto& enum_names(MotionVisibilityOptions::Bound) { return kBoundNames; }
inline constexpr std::pair<SegmentLabel, const char*> kSegmentLabelNames[] = {
    {SegmentLabel::visible, "visible"},
    {SegmentLabel::occluded, "occluded"},
    {SegmentLabel::out_of_view, "out_of_view"},
    {SegmentLabel::occluded_and_out_of_view, "occluded_and_out_of_view"}};
constexpr const auto& enum_names(SegmentLabel) { return kSegmentLabelNames; }
[[nodiscard]] inline const char* to_string(SegmentLabel label) { return enum_name(label); }

}  // namespace sightline::planning
