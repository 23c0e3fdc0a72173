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
/// on the sensor's arc length in between (RobotModel::segment_bounds). Intervals whose bound
/// falls below epsilon stop the recursion, and a crossing is recorded there when the exact
/// visibility of the two ends differs, so every visibility change longer than epsilon is found
/// and placed to within epsilon / 2. The field-of-view segmentation is the same bisection on the
/// target's distance to the frustum walls in the camera frame, bounded by
/// RobotModel::camera_frame_bound. Segments between the merged crossings are labelled at their
/// midpoints with the exact predicates.
///
/// The dense baseline samples the sensor at arc-length steps of at most epsilon / 2 and asks the
/// ray-cast oracle and the frustum at every sample.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "sightline/geometry/enum_names.hpp"
#include "sightline/geometry/frustum.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::planning {

/// What the camera must see: one target of a boundary (adaptive evaluator) or of an oracle
/// (dense evaluator), both built from the same occluders. Referenced, not owned.
struct VisibilityTarget {
  const geometry::OcclusionBoundary* boundary = nullptr;  ///< needed by the adaptive evaluator
  const geometry::LineOfSightOracle* oracle = nullptr;    ///< needed by the dense evaluator
  std::size_t index = 0;                                  ///< which target of the boundary
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();
};

struct MotionVisibilityOptions {
  enum class Evaluator { adaptive, dense };
  enum class Bound { worst_case, pose_aware };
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
  std::size_t distance_evaluations = 0;    ///< boundary distance queries (adaptive)
  std::size_t visibility_evaluations = 0;  ///< exact visibility or oracle queries
  std::size_t frustum_evaluations = 0;
  std::size_t fk_evaluations = 0;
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
    {MotionVisibilityOptions::Evaluator::dense, "dense"}};
constexpr const auto& enum_names(MotionVisibilityOptions::Evaluator) { return kEvaluatorNames; }
inline constexpr std::pair<MotionVisibilityOptions::Bound, const char*> kBoundNames[] = {
    {MotionVisibilityOptions::Bound::pose_aware, "pose"},
    {MotionVisibilityOptions::Bound::worst_case, "worst"}};
constexpr const auto& enum_names(MotionVisibilityOptions::Bound) { return kBoundNames; }
inline constexpr std::pair<SegmentLabel, const char*> kSegmentLabelNames[] = {
    {SegmentLabel::visible, "visible"},
    {SegmentLabel::occluded, "occluded"},
    {SegmentLabel::out_of_view, "out_of_view"},
    {SegmentLabel::occluded_and_out_of_view, "occluded_and_out_of_view"}};
constexpr const auto& enum_names(SegmentLabel) { return kSegmentLabelNames; }
[[nodiscard]] inline const char* to_string(SegmentLabel label) { return enum_name(label); }

}  // namespace sightline::planning
