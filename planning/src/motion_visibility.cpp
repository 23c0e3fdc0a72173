// Trajectory segmentation (Alg. 5 and 6), classification and penalties of one motion.

#include "sightline/planning/motion_visibility.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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
  // Bounds on the distance to the boundary [m], from the grid and the neighbouring samples until
  // the exact distance is asked (then both equal it); exact < 0 until then.
  double lower = 0.0, upper = std::numeric_limits<double>::infinity(), exact = -1.0;
  // A point of the boundary (the closest one found for this sample or for a parent), which
  // bounds the distance from above by |p - near|; valid when has_near.
  Eigen::Vector3d near = Eigen::Vector3d::Zero();
  std::size_t near_triangle = 0;  // the boundary triangle `near` lies on
  bool has_near = false;
  int visible = -1;            // target in line of sight (1, 0); -1: not asked yet
  double view_distance = 0.0;  // |distance| of the target to the frustum walls, camera frame
  bool in_view = true;
  MotionBounds::Frames frames;  // Bound::pose_aware: the chain's joint frames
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
        bounds_(robot),
        counts_(counts),
        q_(qa.size()),
        closest_points_(target.boundary != nullptr && target.boundary->targets().size() == 1 &&
                        !target.boundary->components().empty()) {
    bounds_.frames(qa, ends_[0]);
    bounds_.frames(qb, ends_[1]);
    counts_.fk_evaluations += 2;
  }

  [[nodiscard]] Eigen::VectorXd q(double tau) const { return (1.0 - tau) * qa_ + tau * qb_; }
  // q(tau) without allocating: valid until the next call.
  const Eigen::VectorXd& q_scratch(double tau) const {
    q_ = (1.0 - tau) * qa_ + tau * qb_;
    return q_;
  }

  Eigen::Isometry3d pose(double tau) const {
    ++counts_.fk_evaluations;
    return robot_.sensor_pose(q_scratch(tau));
  }

  bool occluded_exact(const Eigen::Vector3d& p) const {
    ++counts_.visibility_evaluations;
    if (options_.evaluator != Options::Evaluator::adaptive)
      return target_.oracle->occluded(p, target_.target_W);
    return !target_.boundary->visible(p, target_.index);
  }

  // The exact visibility of a bisection sample, asked only when an interval that ends there is
  // final (its bound below epsilon): the other samples need only their distance.
  bool visible(Sample& s) const {
    if (s.visible < 0) s.visible = occluded_exact(s.X_WS.translation()) ? 0 : 1;
    return s.visible == 1;
  }

  bool in_view(const Eigen::Isometry3d& X_WS) const {
    if (!options_.field_of_view) return true;
    ++counts_.frustum_evaluations;
    return frustum_.contains(X_WS.inverse() * target_.target_W);
  }

  // Fills s, built in place (a Sample holds the chain's frames, ~1 KB); `frames`: the chain's
  // frames at tau when already known (the motion's ends).
  void sample(double tau, Sample& s, const MotionBounds::Frames* frames = nullptr) const {
    ++counts_.samples;
    s.tau = tau;
    if (options_.bound == Options::Bound::pose_aware) {
      if (frames != nullptr) {
        s.frames = *frames;
      } else {
        ++counts_.fk_evaluations;
        bounds_.frames(q_scratch(tau), s.frames);
      }
      s.X_WS = s.frames.X_WS;
    } else {
      s.X_WS = pose(tau);
    }
    BoundaryDistanceGrid::Bounds bounds;
    if (target_.grid != nullptr && target_.grid->bounds(s.X_WS.translation(), bounds)) {
      s.lower = bounds.lower;
      s.upper = bounds.upper;
    }
    BoundaryDistanceField::Bounds field;
    if (target_.field != nullptr && target_.field->bounds(s.X_WS.translation(), field)) {
      s.lower = std::max(s.lower, field.lower);
      s.upper = std::min(s.upper, field.upper);
    }
    if (options_.field_of_view) {
      ++counts_.frustum_evaluations;
      const double d = frustum_.signed_distance_bound(s.X_WS.inverse() * target_.target_W);
      s.view_distance = std::abs(d);
      s.in_view = d >= 0.0;
    }
  }

  // With one target the boundary's closest point comes at the price of its distance: it is kept
  // as the sample's `near` point, an upper bound for the samples around it.
  double exact_distance(Sample& s) const {
    if (s.exact < 0.0) {
      ++counts_.distance_evaluations;
      double d = 0.0;
      if (target_.field != nullptr &&
          target_.field->exact_distance(s.X_WS.translation(), s.upper + 1e-9, d)) {
        s.exact = d;
      } else if (closest_points_) {
        // The search starts from the nearest boundary point known (a parent's): same distance.
        geometry::OcclusionBoundary::Closest hint;
        hint.point_W = s.near;
        hint.triangle = s.near_triangle;
        const auto c = s.has_near ? target_.boundary->closest(s.X_WS.translation(), hint)
                                  : target_.boundary->closest(s.X_WS.translation());
        s.exact = c.distance;
        s.near = c.point_W;
        s.near_triangle = c.triangle;
        s.has_near = true;
      } else {
        s.exact = target_.boundary->distance(s.X_WS.translation(), target_.index);
      }
      s.lower = s.upper = s.exact;
    }
    return s.exact;
  }

  // Whether the occlusion kind stays open on an interval with sensor bound delta; records the
  // crossing of a final one. Schwarzer et al.'s condition d(a) + d(b) > delta closes it, decided
  // by the distance bounds where they can, else by exact distances: the same answer as with exact
  // distances. On a final interval the exact distances are not asked: d(a) + d(b) > delta >= the
  // chord |p_a - p_b| means that the two boundary-free balls around the ends cover the chord, so
  // the ends' visibility is equal and no crossing is recorded either way; a crossing is recorded
  // exactly when the ends' exact visibility differs, which is also asked only when the bounds do
  // not already cover the chord.
  bool occlusion_open(Sample& a, Sample& b, double delta, bool last, double mid,
                      std::vector<VisibilityCrossing>& crossings) const {
    if (a.lower + b.lower > delta) return false;
    if (delta > options_.epsilon && !last) {
      if (a.upper + b.upper <= delta) return true;
      // One exact distance at a time, the less certain end first: the other's bounds may then
      // decide.
      Sample& first = a.upper - a.lower >= b.upper - b.lower ? a : b;
      Sample& second = &first == &a ? b : a;
      const double d = exact_distance(first);
      if (d + second.lower > delta) return false;
      if (d + second.upper <= delta) return true;
      return !(d + exact_distance(second) > delta);
    }
    const double chord = (a.X_WS.translation() - b.X_WS.translation()).norm();
    if (a.lower + b.lower > chord) return false;
    if (visible(a) != visible(b))
      crossings.push_back({mid, pose(mid).translation(), Kind::occlusion});
    return false;
  }

  double sensor_bound(const Sample& a, const Sample& b) const {
    if (options_.bound == Options::Bound::pose_aware) return bounds_.sensor_arc(a.frames, b.frames);
    const auto bounds = robot_.segment_bounds(q(a.tau), q(b.tau));
    return options_.bound == Options::Bound::worst_case ? bounds.worst_case : bounds.pose_aware;
  }

  // `sensor`: sensor_bound(a, b) when known (< 0: not computed).
  double camera_bound(const Sample& a, const Sample& b, double sensor = -1.0) const {
    if (options_.bound == Options::Bound::pose_aware) {
      return sensor >= 0.0 ? bounds_.camera_frame_arc(a.frames, b.frames, target_.target_W, sensor)
                           : bounds_.camera_frame_arc(a.frames, b.frames, target_.target_W);
    }
    return robot_.camera_frame_bound(q(a.tau), q(b.tau), target_.target_W);
  }

  // Alg. 5 and 6 in one bisection: an interval is settled for occlusion when d1 + d2 exceeds
  // the sensor's arc-length bound, for the field of view when the frustum distances exceed the
  // camera-frame bound; unsettled intervals are split until the bound falls below epsilon.
  std::vector<VisibilityCrossing> adaptive_crossings() const {
    std::vector<VisibilityCrossing> crossings;
    std::vector<Sample>& samples = samples_;
    samples.resize(2);
    samples.reserve(64);
    sample(0.0, samples[0], &ends_[0]);
    sample(1.0, samples[1], &ends_[1]);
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
      Sample& a = samples[iv.a];
      Sample& b = samples[iv.b];
      const double mid = 0.5 * (a.tau + b.tau);
      const bool last = iv.depth >= options_.max_depth;
      // Returns whether the kind stays open; records its crossing when the interval is final.
      auto settle = [&](auto is_clear, double delta, auto changes, Kind kind) {
        if (is_clear(delta)) return false;
        if (delta > options_.epsilon && !last) return true;
        if (changes()) crossings.push_back({mid, pose(mid).translation(), kind});
        return false;
      };
      const double sensor = iv.occlusion ? sensor_bound(a, b) : -1.0;
      const bool occlusion = iv.occlusion && occlusion_open(a, b, sensor, last, mid, crossings);
      const bool view =
          iv.view && settle([&](double delta) { return a.view_distance + b.view_distance > delta; },
                            camera_bound(a, b, sensor), [&] { return a.in_view != b.in_view; },
                            Kind::field_of_view);
      if (!occlusion && !view) continue;
      samples.emplace_back();  // invalidates a and b
      const std::size_t m = samples.size() - 1;
      Sample& m_sample = samples[m];
      sample(mid, m_sample);
      // The distance is 1-Lipschitz: the ends' bounds bound it at the midpoint too.
      // A boundary point known near an end bounds it from above as well, more tightly.
      for (const std::size_t end : {iv.a, iv.b}) {
        const Sample& e = samples[end];
        const Eigen::Vector3d& p = m_sample.X_WS.translation();
        const double chord = (p - e.X_WS.translation()).norm();
        m_sample.lower = std::max(m_sample.lower, e.lower - chord - 1e-12);
        m_sample.upper = std::min(m_sample.upper, e.upper + chord + 1e-12);
        if (e.has_near) {
          const double to_near = (p - e.near).norm() + 1e-12;
          if (to_near < m_sample.upper || !m_sample.has_near) {
            m_sample.upper = std::min(m_sample.upper, to_near);
            m_sample.near = e.near;
            m_sample.near_triangle = e.near_triangle;
            m_sample.has_near = true;
          }
        }
      }
      stack.push_back({m, iv.b, iv.depth + 1, occlusion, view});
      stack.push_back({iv.a, m, iv.depth + 1, occlusion, view});
    }
    return crossings;
  }

  // Ray casts and the frustum at the samples tau_of(0..n); a change between samples i - 1 and i
  // is recorded at mid_of(i).
  template <typename Tau, typename Mid>
  std::vector<VisibilityCrossing> sampled_crossings(std::size_t n, Tau tau_of, Mid mid_of) const {
    std::vector<VisibilityCrossing> crossings;
    bool previous_visible = true, previous_in_view = true;
    counts_.samples += n + 1;
    for (std::size_t i = 0; i <= n; ++i) {
      const Eigen::Isometry3d X = pose(tau_of(i));
      const bool visible = !occluded_exact(X.translation());
      const bool seen = in_view(X);
      if (i > 0) {
        const double mid = mid_of(i);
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

  std::vector<VisibilityCrossing> dense_crossings() const {
    const double occlusion = robot_.segment_bounds(qa_, qb_).pose_aware;
    const double view =
        options_.field_of_view ? robot_.camera_frame_bound(qa_, qb_, target_.target_W) : 0.0;
    const auto steps =
        static_cast<std::size_t>(std::ceil(std::max(occlusion, view) / (0.5 * options_.epsilon)));
    const std::size_t n = std::max<std::size_t>(1, steps);
    const auto size = static_cast<double>(n);
    return sampled_crossings(
        n, [size](std::size_t i) { return static_cast<double>(i) / size; },
        [size](std::size_t i) { return (static_cast<double>(i) - 0.5) / size; });
  }

  // The ideal dense sampler. First the true arcs, with FK alone: the sensor position p and the
  // target in the camera frame c at fine nodes, each of kFineStart intervals halved until both
  // halves are shorter than epsilon / 2 in p and in c (chords). Then samples along those
  // polylines, each where p or c has gone epsilon / 2 beyond the previous one (the first to
  // get there; linear in tau within a piece): the fewest samples with no step longer than
  // epsilon / 2 in either arc.
  std::vector<VisibilityCrossing> ideal_dense_crossings() const {
    struct Node {
      double tau;
      Eigen::Vector3d p, c;
    };
    const bool fov = options_.field_of_view;
    auto node = [&](double tau) {
      const Eigen::Isometry3d X = pose(tau);
      return Node{tau, X.translation(),
                  fov ? Eigen::Vector3d(X.inverse() * target_.target_W) : Eigen::Vector3d::Zero()};
    };
    const double h = 0.5 * options_.epsilon;
    auto piece = [](const Node& a, const Node& b) {
      return std::max((b.p - a.p).norm(), (b.c - a.c).norm());
    };
    constexpr int kFineStart = 8, kFineDepth = 30;
    std::vector<Node> fine{node(0.0)};
    auto refine = [&](auto&& self, const Node& a, const Node& b, int depth) -> void {
      const Node m = node(0.5 * (a.tau + b.tau));
      if (depth >= kFineDepth || std::max(piece(a, m), piece(m, b)) <= h) {
        fine.push_back(m);
        fine.push_back(b);
        return;
      }
      self(self, a, m, depth + 1);
      self(self, m, b, depth + 1);
    };
    for (int k = 1; k <= kFineStart; ++k) {
      const Node a = fine.back();
      refine(refine, a, node(static_cast<double>(k) / kFineStart), 0);
    }
    std::vector<double> s(fine.size(), 0.0), c(fine.size(), 0.0);  // arcs from tau = 0
    for (std::size_t k = 1; k < fine.size(); ++k) {
      s[k] = s[k - 1] + (fine[k].p - fine[k - 1].p).norm();
      c[k] = c[k - 1] + (fine[k].c - fine[k - 1].c).norm();
    }
    std::vector<double> taus{0.0};
    double s0 = 0.0, c0 = 0.0;  // the arcs at the last sample
    for (std::size_t k = 0; k + 1 < fine.size();) {
      // Where in piece k (fraction of it) p or c is h beyond the last sample; > 1: not in it.
      const double ds = s[k + 1] - s[k], dc = c[k + 1] - c[k];
      const double fs = s[k + 1] - s0 >= h ? (s0 + h - s[k]) / ds : 2.0;
      const double fc = c[k + 1] - c0 >= h ? (c0 + h - c[k]) / dc : 2.0;
      const double f = std::clamp(std::min(fs, fc), 0.0, 2.0);
      if (f > 1.0) {
        ++k;
        continue;
      }
      taus.push_back(fine[k].tau + f * (fine[k + 1].tau - fine[k].tau));
      s0 = s[k] + f * ds;
      c0 = c[k] + f * dc;
    }
    if (taus.back() < 1.0) taus.push_back(1.0);
    return sampled_crossings(
        taus.size() - 1, [&](std::size_t i) { return taus[i]; },
        [&](std::size_t i) { return 0.5 * (taus[i - 1] + taus[i]); });
  }

  // The sensor's speed |dp/dtau| at tau, exact from the chain's frames (J(q) (qb - qa)).
  double speed(double tau) const {
    ++counts_.fk_evaluations;
    MotionBounds::Frames f;
    bounds_.frames(q_scratch(tau), f);
    return bounds_.sensor_velocity(f, ends_[0], ends_[1]).norm();
  }

  // Adaptive Simpson quadrature of the sensor's exact speed over [t1, t2] (f1, fm, f2 the speeds
  // at t1, the midpoint and t2; whole their Simpson estimate): a piece is halved while its two
  // halves' estimate differs from its own by more than 15 arc_accuracy (t2 - t1) (then
  // Richardson's correction), so the total is within about arc_accuracy. The speed is smooth
  // except where the sensor stops, where the halving goes deeper.
  double simpson(double t1, double t2, double f1, double fm, double f2, double whole,
                 int depth) const {
    const double mid = 0.5 * (t1 + t2);
    const double fl = speed(0.5 * (t1 + mid)), fr = speed(0.5 * (mid + t2));
    const double left = (mid - t1) / 6.0 * (f1 + 4.0 * fl + fm);
    const double right = (t2 - mid) / 6.0 * (fm + 4.0 * fr + f2);
    const double error = left + right - whole;
    if (std::abs(error) <= 15.0 * options_.arc_accuracy * (t2 - t1) || depth >= 20)
      return left + right + error / 15.0;
    return simpson(t1, mid, f1, fl, fm, left, depth + 1) +
           simpson(mid, t2, fm, fr, f2, right, depth + 1);
  }

  // The speed at tau, the motion's ends from their frames and the last cut's remembered: the
  // same values speed(tau) computes.
  double cut_speed(double tau) const {
    if (tau == 0.0 || tau == 1.0) {
      return bounds_.sensor_velocity(ends_[tau == 0.0 ? 0 : 1], ends_[0], ends_[1]).norm();
    }
    if (tau != cut_tau_) {
      cut_tau_ = tau;
      cut_speed_ = speed(tau);
    }
    return cut_speed_;
  }

  // One piece [t1, t2] between crossings: its label at the midpoint and its arc length (adaptive
  // Simpson, as arc_length), the midpoint's frames serving both.
  std::pair<SegmentLabel, double> piece(double t1, double t2) const {
    const double mid = 0.5 * (t1 + t2);
    ++counts_.fk_evaluations;
    MotionBounds::Frames f;
    bounds_.frames(q_scratch(mid), f);
    const double f1 = cut_speed(t1), f2 = cut_speed(t2);
    const double fm = bounds_.sensor_velocity(f, ends_[0], ends_[1]).norm();
    const double arc = simpson(t1, t2, f1, fm, f2, (t2 - t1) / 6.0 * (f1 + 4.0 * fm + f2), 0);
    return {label_at(f.X_WS), arc};
  }

  // The exact visibility at p, from a bisection sample where one is known whose boundary-free
  // ball (its distance's lower bound) holds p: then no boundary lies between them.
  bool occluded_at(const Eigen::Vector3d& p) const {
    for (const Sample& s : samples_) {
      if (s.visible >= 0 && (p - s.X_WS.translation()).norm() < s.lower) return s.visible == 0;
    }
    return occluded_exact(p);
  }

  SegmentLabel label_at(const Eigen::Isometry3d& X) const {
    const bool occluded = occluded_at(X.translation());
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
  MotionBounds bounds_;
  std::array<MotionBounds::Frames, 2> ends_;  // at qa and qb: the joints' total motion
  MotionVisibility& counts_;
  mutable Eigen::VectorXd q_;                        // q_scratch's
  mutable std::vector<Sample> samples_;              // the bisection's (adaptive)
  mutable double cut_tau_ = -1.0, cut_speed_ = 0.0;  // cut_speed's last
  bool closest_points_ = false;  // exact distances by closest() (one target, not empty)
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
  if (options.evaluator != Options::Evaluator::adaptive && target.oracle == nullptr) {
    throw InputError("motion visibility: a dense evaluator needs a line-of-sight oracle");
  }
  if (target.grid != nullptr && target.grid->target() != target.index) {
    throw InputError("motion visibility: the distance grid is of another target");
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
  std::vector<VisibilityCrossing> crossings;
  switch (options.evaluator) {
    case Options::Evaluator::adaptive:
      crossings = motion.adaptive_crossings();
      break;
    case Options::Evaluator::dense:
      crossings = motion.dense_crossings();
      break;
    case Options::Evaluator::ideal_dense:
      crossings = motion.ideal_dense_crossings();
      break;
  }
  result.crossings = merge(std::move(crossings), options.merge);

  // Classification: split at the crossings, label each piece at its midpoint, join equal
  // neighbours.
  std::vector<double> cuts{0.0};
  for (const auto& c : result.crossings) cuts.push_back(c.tau);
  cuts.push_back(1.0);
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    if (cuts[i + 1] - cuts[i] <= 1e-15) continue;
    const auto [label, arc] = motion.piece(cuts[i], cuts[i + 1]);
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
