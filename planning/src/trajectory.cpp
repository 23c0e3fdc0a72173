// Stop-at-waypoint trapezoidal timing of joint-space paths, and path quality.

#include "sightline/planning/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>

#include "sightline/geometry/error.hpp"

namespace sightline::planning {
namespace {

// More samples than any controller file should hold: refused before allocating.
constexpr double kMaxSamples = 1e7;

void check_limits(const JointLimits& limits, std::size_t dof) {
  if (limits.max_velocity.size() != dof || limits.max_acceleration.size() != dof) {
    throw InputError("trajectory limits: " + std::to_string(limits.max_velocity.size()) +
                     " velocity and " + std::to_string(limits.max_acceleration.size()) +
                     " acceleration limits for " + std::to_string(dof) + " joints");
  }
  for (std::size_t j = 0; j < dof; ++j) {
    for (const auto& [value, what] : {std::pair{limits.max_velocity[j], "velocity"},
                                      std::pair{limits.max_acceleration[j], "acceleration"}}) {
      if (!(value > 0.0) || !std::isfinite(value)) {
        std::ostringstream msg;
        msg << "trajectory limits: " << what << " limit of joint " << j << " is " << value
            << "; it must be a positive number";
        throw InputError(msg.str());
      }
    }
  }
}

// The time at which s reaches `s` (inverse of motion_state's s).
double time_at(const MotionTiming& m, double s) {
  s = std::clamp(s, 0.0, 1.0);
  if (m.duration <= 0.0) return 0.0;
  const double ramp_s = 0.5 * m.accel * m.ramp * m.ramp;  // s at the end of the ramp
  if (s <= ramp_s) return std::sqrt(2.0 * s / m.accel);
  if (s >= 1.0 - ramp_s) return m.duration - std::sqrt(2.0 * std::max(0.0, 1.0 - s) / m.accel);
  return m.ramp + (s - ramp_s) / m.peak;
}

SegmentLabel label_at(const MotionVisibility& motion, double tau) {
  for (const auto& segment : motion.segments) {
    if (tau <= segment.tau_end) return segment.label;
  }
  return motion.segments.empty() ? SegmentLabel::visible : motion.segments.back().label;
}

void check_waypoints(const RobotModel& robot, const std::vector<Eigen::VectorXd>& waypoints) {
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (static_cast<std::size_t>(waypoints[i].size()) != robot.dof() || !waypoints[i].allFinite()) {
      throw InputError("trajectory: waypoint " + std::to_string(i) + " has " +
                       std::to_string(waypoints[i].size()) + " values for " +
                       std::to_string(robot.dof()) + " joints, or one that is not finite");
    }
  }
}

// The waypoints with continuous joints unwrapped: each the nearest equivalent of the one before,
// so every motion is the short way round and positions change continuously.
std::vector<Eigen::VectorXd> unwrapped(const RobotModel& robot,
                                       const std::vector<Eigen::VectorXd>& waypoints) {
  std::vector<Eigen::VectorXd> out;
  out.reserve(waypoints.size());
  for (const auto& q : waypoints) {
    out.push_back(out.empty() ? q : robot.nearest_equivalent(out.back(), q));
  }
  return out;
}

}  // namespace

JointLimits joint_limits(const RobotModel& robot) {
  JointLimits limits;
  for (const Joint& j : robot.joints()) {
    if (!(j.max_velocity > 0.0)) {
      throw InputError("joint '" + j.name +
                       "' has no velocity limit: give it <limit velocity=...> in the URDF (a "
                       "continuous joint may have one too); sightline does not guess how fast a "
                       "real joint may move");
    }
    limits.max_velocity.push_back(j.max_velocity);
    limits.max_acceleration.push_back(j.max_acceleration);
  }
  return limits;
}

MotionTiming time_motion(const Eigen::Ref<const Eigen::VectorXd>& delta,
                         const JointLimits& limits) {
  check_limits(limits, static_cast<std::size_t>(delta.size()));
  double V = std::numeric_limits<double>::infinity(), A = V;
  for (Eigen::Index j = 0; j < delta.size(); ++j) {
    const double d = std::abs(delta[j]);
    if (!std::isfinite(d)) throw InputError("trajectory: a motion that is not finite");
    if (d == 0.0) continue;
    V = std::min(V, limits.max_velocity[static_cast<std::size_t>(j)] / d);
    A = std::min(A, limits.max_acceleration[static_cast<std::size_t>(j)] / d);
  }
  MotionTiming m;
  if (!std::isfinite(V)) return m;  // no joint moves
  m.accel = A;
  if (V * V < A) {  // trapezoid: cruise at V between the ramps
    m.peak = V;
    m.ramp = V / A;
    m.duration = 1.0 / V + V / A;
  } else {  // triangle: V is never reached
    m.peak = std::sqrt(A);
    m.ramp = 1.0 / m.peak;
    m.duration = 2.0 * m.ramp;
  }
  return m;
}

MotionState motion_state(const MotionTiming& m, double t) {
  if (m.duration <= 0.0) return {1.0, 0.0, 0.0};
  t = std::clamp(t, 0.0, m.duration);
  if (t < m.ramp) return {0.5 * m.accel * t * t, m.accel * t, m.accel};
  const double left = m.duration - t;
  if (left < m.ramp) return {1.0 - 0.5 * m.accel * left * left, m.accel * left, -m.accel};
  return {0.5 * m.accel * m.ramp * m.ramp + m.peak * (t - m.ramp), m.peak, 0.0};
}

double motion_time_fraction(const MotionTiming& timing, double tau_begin, double tau_end) {
  if (timing.duration <= 0.0) return std::max(0.0, tau_end - tau_begin);
  return std::max(0.0, time_at(timing, tau_end) - time_at(timing, tau_begin)) / timing.duration;
}

TimedTrajectory time_path(const RobotModel& robot, const std::vector<Eigen::VectorXd>& waypoints,
                          const std::vector<MotionVisibility>& motions,
                          const TrajectoryOptions& options) {
  check_limits(options.limits, robot.dof());
  if (!(options.sample_period > 0.0) || !std::isfinite(options.sample_period)) {
    std::ostringstream msg;
    msg << "trajectory: sample period " << options.sample_period << " s must be a positive number";
    throw InputError(msg.str());
  }
  check_waypoints(robot, waypoints);
  const std::size_t steps = waypoints.empty() ? 0 : waypoints.size() - 1;
  if (!motions.empty() && motions.size() != steps) {
    throw InputError("trajectory: " + std::to_string(motions.size()) + " motion visibilities for " +
                     std::to_string(steps) + " motions");
  }
  TimedTrajectory out;
  if (waypoints.empty()) return out;
  const auto q = unwrapped(robot, waypoints);
  std::vector<MotionTiming> timing;
  out.waypoint_times.push_back(0.0);
  for (std::size_t i = 0; i < steps; ++i) {
    timing.push_back(time_motion(q[i + 1] - q[i], options.limits));
    out.waypoint_times.push_back(out.waypoint_times.back() + timing.back().duration);
    if (motions.empty()) continue;
    for (const auto& segment : motions[i].segments) {
      if (is_visible(segment.label)) continue;
      out.time_out_of_sight +=
          timing.back().duration *
          motion_time_fraction(timing.back(), segment.tau_begin, segment.tau_end);
    }
  }
  out.duration = out.waypoint_times.back();
  const double count = std::floor(out.duration / options.sample_period) + 2.0;
  if (count > kMaxSamples) {
    std::ostringstream msg;
    msg << "trajectory: " << out.duration << " s at a sample period of " << options.sample_period
        << " s would be more than " << kMaxSamples << " samples; choose a longer period";
    throw InputError(msg.str());
  }
  out.samples.reserve(static_cast<std::size_t>(count));
  const auto n = static_cast<Eigen::Index>(robot.dof());
  std::size_t motion = 0;
  const auto sample_at = [&](double t) {
    // The motion holding t: waypoint_times[motion] <= t < waypoint_times[motion + 1]; the end
    // of the path belongs to the last motion.
    while (motion + 1 < steps && t >= out.waypoint_times[motion + 1]) ++motion;
    TimedSample s;
    s.t = t;
    s.motion = motion;
    if (steps == 0) {
      s.q = q[0];
      s.qd = s.qdd = Eigen::VectorXd::Zero(n);
      return s;
    }
    const Eigen::VectorXd delta = q[motion + 1] - q[motion];
    const MotionState state = motion_state(timing[motion], t - out.waypoint_times[motion]);
    s.tau = state.s;
    s.q = q[motion] + state.s * delta;
    s.qd = state.sd * delta;
    s.qdd = state.sdd * delta;
    if (!motions.empty()) s.label = label_at(motions[motion], state.s);
    return s;
  };
  for (std::size_t k = 0;; ++k) {
    const double t = static_cast<double>(k) * options.sample_period;
    if (t >= out.duration) break;
    out.samples.push_back(sample_at(t));
  }
  out.samples.push_back(sample_at(out.duration));
  if (steps > 0) out.samples.back().q = q.back();  // exactly the goal, without rounding
  return out;
}

std::vector<Eigen::VectorXd> path_configurations(const Roadmap& roadmap, const PlannedPath& path) {
  std::vector<Eigen::VectorXd> out;
  out.reserve(path.nodes.size());
  for (const std::uint32_t n : path.nodes) {
    if (n >= roadmap.nodes().size()) {
      throw InputError("path node " + std::to_string(n) + " is not in the roadmap of " +
                       std::to_string(roadmap.nodes().size()) + " nodes");
    }
    out.push_back(roadmap.nodes()[n].q);
  }
  return out;
}

PathQuality path_quality(const RobotModel& robot, const std::vector<Eigen::VectorXd>& waypoints,
                         const TimedTrajectory& trajectory, double w_occ, double psi,
                         const PathQualityOptions& options) {
  if (!(options.sensor_step > 0.0) || !std::isfinite(options.sensor_step)) {
    throw InputError("path quality: sensor_step must be a positive number [m]");
  }
  check_waypoints(robot, waypoints);
  PathQuality quality;
  quality.duration = trajectory.duration;
  quality.time_out_of_sight = trajectory.time_out_of_sight;
  quality.w_occ = w_occ;
  quality.psi = psi;
  if (waypoints.empty()) return quality;
  const auto q = unwrapped(robot, waypoints);
  Eigen::Vector3d p = robot.sensor_pose(q[0]).translation();
  const Eigen::Vector3d first = p;
  for (std::size_t i = 0; i + 1 < q.size(); ++i) {
    quality.joint_length += robot.joint_distance(q[i], q[i + 1]);
    // Samples close enough that the sensor moves at most sensor_step between them (the bound is
    // a true upper bound on the arc), capped so that a huge bound cannot stall the report.
    const double bound = robot.segment_bounds(q[i], q[i + 1]).pose_aware;
    const double pieces = std::clamp(std::ceil(bound / options.sensor_step), 1.0, 1e6);
    const auto count = static_cast<long>(pieces);
    for (long k = 1; k <= count; ++k) {
      const double tau = static_cast<double>(k) / pieces;
      const Eigen::Vector3d next =
          robot.sensor_pose((1.0 - tau) * q[i] + tau * q[i + 1]).translation();
      quality.sensor_length += (next - p).norm();
      p = next;
    }
  }
  quality.sensor_chord = (p - first).norm();
  if (quality.sensor_chord > 1e-9)
    quality.sensor_ratio = quality.sensor_length / quality.sensor_chord;
  return quality;
}

}  // namespace sightline::planning
