// Trajectory segmentation (Alg. 5 and 6), classification and penalties of one motion.

#include "sightline/planning/motion_visibility.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "sightline/geometry/error.hpp"
#include "sightline/planning/trajectory.hpp"

namespace sightline::planning {
namespace {

using Options = MotionVisibilityOptions;
using Kind = VisibilityCrossing::Kind;

struct Sample {
  double tau = 0.0;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  double occlusion_distance = 0.0;  // to the boundary [m]
  bool visible = true;              // target in line of sight
  double view_distance = 0.0;       // |distance| of the target to the frustum walls, camera frame
  bool in_view = true;
};

class Motion {
 public:
  Motion(const RobotModel& robot, const VisibilityTarget& target, const Eigen::VectorXd& qa,
         const Eigen::VectorXd& qb, const Options& options, MotionVisibility& counts)
      : robot_(robot),
        target_(target),
        qa_(qa),
        qb_(qb),
        options_(options),
        frustum_(robot.mount().field_of_view),
        counts_(counts) {}

  [[nodiscard]] Eigen::VectorXd q(double tau) const { return (1.0 - tau) * qa_ + tau * qb_; }

  Eigen::Isometry3d pose(double tau) const {
    ++counts_.fk_evaluations;
    return robot_.sensor_pose(q(tau));
  }

  bool occluded_exact(const Eigen::Vector3d& p) const {
    ++counts_.visibility_evaluations;
    if (options_.evaluator == Options::Evaluator::dense)
      return target_.oracle->occluded(p, target_.target_W);
    return !target_.boundary->visible(p, target_.index);
  }

  bool in_view(const Eigen::Isometry3d& X_WS) const {
    if (!options_.field_of_view) return true;
    ++counts_.frustum_evaluations;
    return frustum_.contains(X_WS.inverse() * target_.target_W);
  }

  Sample sample(double tau) const {
    Sample s;
    s.tau = tau;
    s.X_WS = pose(tau);
    const Eigen::Vector3d p = s.X_WS.translation();
    if (options_.evaluator == Options::Evaluator::adaptive) {
      ++counts_.distance_evaluations;
      s.occlusion_distance = target_.boundary->distance(p, target_.index);
    }
    s.visible = !occluded_exact(p);
    if (options_.field_of_view) {
      ++counts_.frustum_evaluations;
      const double d = frustum_.signed_distance_bound(s.X_WS.inverse() * target_.target_W);
      s.view_distance = std::abs(d);
      s.in_view = d >= 0.0;
    }
    return s;
  }

  double sensor_bound(double t1, double t2) const {
    const auto b = robot_.segment_bounds(q(t1), q(t2));
    return options_.bound == Options::Bound::worst_case ? b.worst_case : b.pose_aware;
  }

  double camera_bound(double t1, double t2) const {
    return robot_.camera_frame_bound(q(t1), q(t2), target_.target_W);
  }

  // Alg. 5 and 6 in one bisection: an interval is settled for occlusion when d1 + d2 exceeds
  // the sensor's arc-length bound, for the field of view when the frustum distances exceed the
  // camera-frame bound; unsettled intervals are split until the bound falls below epsilon.
  std::vector<VisibilityCrossing> adaptive_crossings() const {
    std::vector<VisibilityCrossing> crossings;
    std::vector<Sample> samples{sample(0.0), sample(1.0)};
    // Each interval carries the kinds still open in it: a kind settled in an interval (no
    // crossing possible, or its crossing recorded) is not looked at again in its halves.
    struct Interval {
      std::size_t a, b;
      int depth;
      bool occlusion, view;
    };
    std::vector<Interval> stack{{0, 1, 0, true, options_.field_of_view}};
    while (!stack.empty()) {
      const Interval iv = stack.back();
      stack.pop_back();
      const Sample& a = samples[iv.a];
      const Sample& b = samples[iv.b];
      const double mid = 0.5 * (a.tau + b.tau);
      const bool last = iv.depth >= options_.max_depth;
      // Returns whether the kind stays open; records its crossing when the interval is final.
      auto settle = [&](double d1, double d2, double delta, bool changes, Kind kind) {
        if (d1 + d2 > delta) return false;
        if (delta > options_.epsilon && !last) return true;
        if (changes) crossings.push_back({mid, pose(mid).translation(), kind});
        return false;
      };
      const bool occlusion = iv.occlusion && settle(a.occlusion_distance, b.occlusion_distance,
                                                    sensor_bound(a.tau, b.tau),
                                                    a.visible != b.visible, Kind::occlusion);
      const bool view =
          iv.view && settle(a.view_distance, b.view_distance, camera_bound(a.tau, b.tau),
                            a.in_view != b.in_view, Kind::field_of_view);
      if (!occlusion && !view) continue;
      samples.push_back(sample(mid));
      const std::size_t m = samples.size() - 1;
      stack.push_back({m, iv.b, iv.depth + 1, occlusion, view});
      stack.push_back({iv.a, m, iv.depth + 1, occlusion, view});
    }
    return crossings;
  }

  std::vector<VisibilityCrossing> dense_crossings() const {
    const double occlusion = robot_.segment_bounds(qa_, qb_).pose_aware;
    const double view = options_.field_of_view ? camera_bound(0.0, 1.0) : 0.0;
    const auto steps =
        static_cast<std::size_t>(std::ceil(std::max(occlusion, view) / (0.5 * options_.epsilon)));
    const std::size_t n = std::max<std::size_t>(1, steps);
    std::vector<VisibilityCrossing> crossings;
    bool previous_visible = true, previous_in_view = true;
    for (std::size_t i = 0; i <= n; ++i) {
      const double tau = static_cast<double>(i) / static_cast<double>(n);
      const Eigen::Isometry3d X = pose(tau);
      const bool visible = !occluded_exact(X.translation());
      const bool seen = in_view(X);
      if (i > 0) {
        const double mid = (static_cast<double>(i) - 0.5) / static_cast<double>(n);
        if (visible != previous_visible)
          crossings.push_back({mid, pose(mid).translation(), Kind::occlusion});
        if (seen != previous_in_view)
          crossings.push_back({mid, pose(mid).translation(), Kind::field_of_view});
      }
      previous_visible = visible;
      previous_in_view = seen;
    }
    return crossings;
  }

  // Arc length of the sensor over [t1, t2]: chords, halved where one more halving changes the
  // length by more than arc_accuracy * (t2 - t1). The chord sum converges to the arc from below
  // (quadratically for the smooth FK curve), so the total is within about arc_accuracy.
  double arc_length(double t1, double t2, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                    int depth = 0) const {
    const double mid = 0.5 * (t1 + t2);
    const Eigen::Vector3d pm = pose(mid).translation();
    const double chord = (p2 - p1).norm();
    const double refined = (pm - p1).norm() + (p2 - pm).norm();
    if (refined - chord <= options_.arc_accuracy * (t2 - t1) || depth >= 20) return refined;
    return arc_length(t1, mid, p1, pm, depth + 1) + arc_length(mid, t2, pm, p2, depth + 1);
  }

  SegmentLabel label_at(double tau) const {
    const Eigen::Isometry3d X = pose(tau);
    const bool occluded = occluded_exact(X.translation());
    const bool out = !in_view(X);
    if (occluded && out) return SegmentLabel::occluded_and_out_of_view;
    if (occluded) return SegmentLabel::occluded;
    if (out) return SegmentLabel::out_of_view;
    return SegmentLabel::visible;
  }

 private:
  const RobotModel& robot_;
  const VisibilityTarget& target_;
  const Eigen::VectorXd& qa_;
  const Eigen::VectorXd& qb_;
  const Options& options_;
  geometry::CameraFrustum frustum_;
  MotionVisibility& counts_;
};

// Merges crossings of one kind closer than mu in tau: a cluster with an even number of label
// changes cancels out, an odd one becomes its middle crossing.
std::vector<VisibilityCrossing> merge(std::vector<VisibilityCrossing> crossings, double mu) {
  std::sort(crossings.begin(), crossings.end(),
            [](const auto& l, const auto& r) { return l.tau < r.tau; });
  std::vector<VisibilityCrossing> out;
  for (const Kind kind : {Kind::occlusion, Kind::field_of_view}) {
    std::vector<VisibilityCrossing> mine;
    for (const auto& c : crossings) {
      if (c.kind == kind) mine.push_back(c);
    }
    for (std::size_t i = 0; i < mine.size();) {
      std::size_t j = i + 1;
      while (j < mine.size() && mine[j].tau - mine[j - 1].tau < mu) ++j;
      if ((j - i) % 2 == 1) out.push_back(mine[i + (j - i) / 2]);
      i = j;
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& l, const auto& r) { return l.tau < r.tau; });
  return out;
}

}  // namespace

bool is_visible(SegmentLabel label) { return label == SegmentLabel::visible; }

MotionVisibility evaluate_motion(const RobotModel& robot, const VisibilityTarget& target,
                                 const Eigen::VectorXd& qa, const Eigen::VectorXd& qb,
                                 const MotionVisibilityOptions& options) {
  if (options.evaluator == Options::Evaluator::adaptive && target.boundary == nullptr) {
    throw InputError("motion visibility: the adaptive evaluator needs an occlusion boundary");
  }
  if (options.evaluator == Options::Evaluator::dense && target.oracle == nullptr) {
    throw InputError("motion visibility: the dense evaluator needs a line-of-sight oracle");
  }
  if (!(options.epsilon > 0.0) || !(options.merge >= 0.0) || !(options.arc_accuracy > 0.0)) {
    throw InputError(
        "motion visibility: epsilon and arc accuracy must be positive, merge non-negative");
  }
  if (!(options.lambda >= 0.0 && options.lambda < 1.0)) {
    throw InputError("motion visibility: lambda = " + std::to_string(options.lambda) +
                     " is outside [0, 1)");
  }
  MotionVisibility result;
  const Motion motion(robot, target, qa, qb, options, result);
  result.crossings =
      merge(options.evaluator == Options::Evaluator::adaptive ? motion.adaptive_crossings()
                                                              : motion.dense_crossings(),
            options.merge);

  // Classification: split at the crossings, label each piece at its midpoint, join equal
  // neighbours.
  std::vector<double> cuts{0.0};
  for (const auto& c : result.crossings) cuts.push_back(c.tau);
  cuts.push_back(1.0);
  Eigen::Vector3d p_begin = motion.pose(0.0).translation();
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    if (cuts[i + 1] - cuts[i] <= 1e-15) continue;
    const SegmentLabel label = motion.label_at(0.5 * (cuts[i] + cuts[i + 1]));
    const Eigen::Vector3d p_end = motion.pose(cuts[i + 1]).translation();
    const double arc = motion.arc_length(cuts[i], cuts[i + 1], p_begin, p_end);
    p_begin = p_end;
    if (!result.segments.empty() && result.segments.back().label == label) {
      result.segments.back().tau_end = cuts[i + 1];
      result.segments.back().arc_length += arc;
    } else {
      result.segments.push_back({cuts[i], cuts[i + 1], label, arc});
    }
  }

  // Penalties (section 4.5).
  // Time (thesis 4.5's temporal penalty): the motion as a controller runs it, the rest-to-rest
  // profile of trajectory.hpp under the joints' velocity and acceleration limits, so that an
  // edge's time out of sight is the time a timed path spends on it. A joint without a velocity
  // limit: the synchronous constant-velocity motion under the limits that are given (the
  // behaviour before; a very large mount-file acceleration limit gives it too).
  double duration = 0.0;  // [s]
  std::optional<MotionTiming> timing;
  if (std::all_of(robot.joints().begin(), robot.joints().end(),
                  [](const Joint& j) { return j.max_velocity > 0.0; })) {
    timing = time_motion(qb - qa, joint_limits(robot));
    duration = timing->duration;
  } else {
    for (std::size_t i = 0; i < robot.dof(); ++i) {
      const double v = robot.joints()[i].max_velocity;
      if (v > 0.0)
        duration = std::max(
            duration,
            std::abs(qb[static_cast<Eigen::Index>(i)] - qa[static_cast<Eigen::Index>(i)]) / v);
    }
  }
  double run = 0.0, lost_arc = 0.0;
  for (const auto& s : result.segments) {
    result.sensor_arc += s.arc_length;
    if (is_visible(s.label)) {
      run = 0.0;
      continue;
    }
    lost_arc += s.arc_length;
    result.time_out_of_sight +=
        duration *
        (timing ? motion_time_fraction(*timing, s.tau_begin, s.tau_end) : s.tau_end - s.tau_begin);
    run += s.arc_length;
    result.longest_loss = std::max(result.longest_loss, run);
  }
  result.w_occ = options.temporal ? result.time_out_of_sight : lost_arc;
  result.w_dist = options.length == Options::LengthMetric::joint_space
                      ? robot.joint_distance(qa, qb)
                      : result.sensor_arc;
  const bool lossy = std::any_of(result.segments.begin(), result.segments.end(),
                                 [](const auto& s) { return !is_visible(s.label); });
  result.weight = options.hard && lossy
                      ? options.prohibitive
                      : (1.0 - options.lambda) * result.w_dist + options.lambda * result.w_occ;
  return result;
}

MotionVisibility reversed(const MotionVisibility& motion) {
  MotionVisibility out = motion;
  std::reverse(out.crossings.begin(), out.crossings.end());
  for (auto& c : out.crossings) c.tau = 1.0 - c.tau;
  std::reverse(out.segments.begin(), out.segments.end());
  for (auto& s : out.segments) {
    const double begin = 1.0 - s.tau_end;
    s.tau_end = 1.0 - s.tau_begin;
    s.tau_begin = begin;
  }
  return out;
}

LossRun continue_loss(LossRun run, const MotionVisibility& motion, Traversal traversal) {
  const auto step = [&run](const LabelledSegment& s) {
    run.current = is_visible(s.label) ? 0.0 : run.current + s.arc_length;
    run.longest = std::max(run.longest, run.current);
  };
  if (traversal == Traversal::forward) {
    std::for_each(motion.segments.begin(), motion.segments.end(), step);
  } else {
    std::for_each(motion.segments.rbegin(), motion.segments.rend(), step);
  }
  return run;
}

double longest_loss(const std::vector<MotionVisibility>& path) {
  LossRun run;
  for (const auto& motion : path) run = continue_loss(run, motion);
  return run.longest;
}

}  // namespace sightline::planning
