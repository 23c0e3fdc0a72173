#pragma once
/// @file
/// A planned path as a motion a controller can replay: timed under each joint's velocity and
/// acceleration limits, sampled at a fixed period, each sample labelled with what the camera
/// sees there; and the path's quality figures (joint-space length, sensor path length against
/// the straight line, duration, w_occ, psi).
///
/// Timing (stop at every waypoint): each straight joint-space motion qa -> qb is
/// q(t) = qa + s(t) (qb - qa) with s going from 0 to 1 and back to rest at both ends, so the
/// path never leaves the straight segments the planners checked for collision and weighed for
/// visibility. All joints are synchronised: they start, cruise and stop together. Along the
/// motion |qd_j| = |dq_j| sd and |qdd_j| = |dq_j| sdd, so the limits on s are
/// V = min_j v_j / |dq_j| and A = min_j a_j / |dq_j|, and the time-optimal rest-to-rest profile
/// of s is the trapezoid (accelerate at A to V, cruise, decelerate at A) when V^2 / A < 1, else
/// the triangle (accelerate at A to sqrt(A), decelerate). Its duration is the minimum for that
/// straight motion: 1/V + V/A, or 2/sqrt(A). Blending through waypoints would be faster but
/// would leave the checked segments; it is not done.
///
/// Because every motion starts and ends at rest, a motion's timing depends on that motion alone,
/// so a roadmap edge has one duration and one time out of sight, whatever path it is part of:
/// the temporal penalty (thesis section 4.5, "how much time will elapse while the target is
/// occluded") can be precomputed per edge from the same profile (motion_time_fraction).

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <vector>

#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/roadmap.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::planning {

/// Each joint's limits, in the robot's joint order.
struct JointLimits {
  std::vector<double> max_velocity;      ///< [rad/s] or [m/s], each finite and > 0
  std::vector<double> max_acceleration;  ///< [rad/s^2] or [m/s^2], each finite and > 0
};

/// The limits from the robot model (Joint::max_velocity from the URDF, Joint::max_acceleration
/// from the mount file). Throws InputError naming the joint when one has no velocity limit (the
/// URDF gives none: a continuous joint without <limit>) or no acceleration limit: sightline does
/// not guess how fast a real joint may move.
[[nodiscard]] JointLimits joint_limits(const RobotModel& robot);

struct TrajectoryOptions {
  JointLimits limits;           ///< one entry per joint each; checked (InputError)
  double sample_period = 0.01;  ///< [s] time between samples (100 Hz); the last sample is at the
                                ///< end, possibly closer to the one before it
};

/// One sample of a timed trajectory.
struct TimedSample {
  double t = 0.0;          ///< [s] from the start of the path
  std::size_t motion = 0;  ///< which straight motion of the path (step index)
  double tau = 0.0;        ///< along that motion, in [0, 1]
  Eigen::VectorXd q;       ///< positions [rad] or [m]
  Eigen::VectorXd qd;      ///< velocities [rad/s] or [m/s]
  Eigen::VectorXd qdd;     ///< accelerations [rad/s^2] or [m/s^2] (piecewise constant)
  SegmentLabel label = SegmentLabel::visible;  ///< of the motion's segment holding tau
};

/// The timing of one straight rest-to-rest motion, as s(t) in [0, 1].
struct MotionTiming {
  double duration = 0.0;  ///< [s]
  double ramp = 0.0;      ///< [s] acceleration phase (= deceleration phase)
  double peak = 0.0;      ///< [1/s] largest sd (V, or sqrt(A) for a triangle)
  double accel = 0.0;     ///< [1/s^2] |sdd| while ramping (A)
};

/// The time-optimal synchronised rest-to-rest timing of qa -> qa + delta (see the file comment).
/// A zero motion takes no time. Throws InputError when the limits do not have one positive
/// finite entry per joint of delta.
[[nodiscard]] MotionTiming time_motion(const Eigen::Ref<const Eigen::VectorXd>& delta,
                                       const JointLimits& limits);

/// s, sd and sdd at time t of a motion timing (t clamped to [0, duration]).
struct MotionState {
  double s = 0.0, sd = 0.0, sdd = 0.0;
};
[[nodiscard]] MotionState motion_state(const MotionTiming& timing, double t);

/// The fraction of the motion's duration spent while s is in [tau_begin, tau_end]: the time
/// spent on that part of the motion is duration * motion_time_fraction(...).
[[nodiscard]] double motion_time_fraction(const MotionTiming& timing, double tau_begin,
                                          double tau_end);

struct TimedTrajectory {
  std::vector<double> waypoint_times;  ///< [s] arrival at each waypoint (the first at 0)
  double duration = 0.0;               ///< [s]
  std::vector<TimedSample> samples;    ///< at k * sample_period, then the end; empty for no path
  double time_out_of_sight = 0.0;      ///< [s] spent on segments that are not visible
};

/// Times the path through `waypoints` (one motion between each pair; continuous joints take
/// the short way round, and the samples are unwrapped so positions change continuously) and
/// samples it. `motions` are the visibility of each motion in the direction travelled (a
/// planner's PlannedPath::motions), giving each sample its label; empty: every sample is
/// labelled visible and time_out_of_sight is 0. Throws InputError for bad limits or sample
/// period, waypoints of the wrong size or non-finite, or `motions` of the wrong count.
[[nodiscard]] TimedTrajectory time_path(const RobotModel& robot,
                                        const std::vector<Eigen::VectorXd>& waypoints,
                                        const std::vector<MotionVisibility>& motions,
                                        const TrajectoryOptions& options);

/// The configurations of a path of `roadmap` (its nodes' q, in order): the waypoints time_path
/// takes. Throws InputError when a node is not in `roadmap`.
[[nodiscard]] std::vector<Eigen::VectorXd> path_configurations(const Roadmap& roadmap,
                                                               const PlannedPath& path);

/// How good a path is for a user running it on a robot.
struct PathQuality {
  double joint_length = 0.0;   ///< [rad or m] sum of the joint-space motion lengths
  double sensor_length = 0.0;  ///< [m] length of the sensor's path (dense polyline)
  double sensor_chord = 0.0;   ///< [m] straight line between the sensor's first and last points
  /// sensor_length / sensor_chord; empty when the chord is zero (the camera returns to where it
  /// started, or does not move).
  std::optional<double> sensor_ratio;
  double duration = 0.0;           ///< [s] of the timed trajectory
  double time_out_of_sight = 0.0;  ///< [s] of the timed trajectory off visible segments
  double w_occ = 0.0;              ///< [m] the planner's occlusion penalty of the path
  double psi = 0.0;                ///< [m] the longest contiguous loss of sight

  /// Calls visit(name, value) for every field: the one field list every writer uses.
  template <class Visitor>
  void visit_fields(Visitor&& visit) const {
    visit("joint_length", joint_length);
    visit("sensor_length", sensor_length);
    visit("sensor_chord", sensor_chord);
    visit("sensor_ratio", sensor_ratio);
    visit("duration", duration);
    visit("time_out_of_sight", time_out_of_sight);
    visit("w_occ", w_occ);
    visit("psi", psi);
  }
};

struct PathQualityOptions {
  /// [m] the sensor moves at most this far between the samples of the sensor path length
  /// (by RobotModel::segment_bounds), so the polyline is within a small fraction of the arc.
  double sensor_step = 0.002;
};

/// The quality of the path through `waypoints` (as time_path takes them) timed as `trajectory`,
/// with the planner's w_occ and psi. Throws InputError for waypoints of the wrong size or a bad
/// sensor_step.
[[nodiscard]] PathQuality path_quality(const RobotModel& robot,
                                       const std::vector<Eigen::VectorXd>& waypoints,
                                       const TimedTrajectory& trajectory, double w_occ, double psi,
                                       const PathQualityOptions& options = {});

}  // namespace sightline::planning
