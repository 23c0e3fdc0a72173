#include "sightline/planning/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../support/expect_throws.hpp"
#include "../support/robots.hpp"
#include "occluded_target_test.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::planning {
namespace {

using Eigen::VectorXd;

RobotModel inline_robot() {
  return RobotModel::from_urdf_string(test::kInlineUrdf, "inline.urdf", ".",
                                      test::mount_on("tool0"));
}

TrajectoryOptions timed(JointLimits limits,
                        double sample_period = TrajectoryOptions{}.sample_period) {
  TrajectoryOptions options;
  options.limits = std::move(limits);
  options.sample_period = sample_period;
  return options;
}

// A random configuration within the inline robot's limits.
VectorXd random_q(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  VectorXd q(3);
  q << -3.0 + 6.0 * u(rng), -2.0 + 4.0 * u(rng), 0.2 * u(rng);
  return q;
}

// The rest-to-rest minimum time of one joint moving d under v and a, by hand.
double single_joint_minimum(double d, double v, double a) {
  d = std::abs(d);
  return d * a > v * v ? d / v + v / a : 2.0 * std::sqrt(d / a);
}

TEST(Trajectory, SingleJointDurationIsTheAnalyticMinimum) {
  const auto robot = inline_robot();
  for (const double a : {0.3, 1.0, 4.0, 50.0}) {  // triangles and trapezoids
    for (const double d : {0.01, 0.5, 2.0, 5.5}) {
      const TrajectoryOptions options = timed({{2.0, 2.0, 0.5}, {a, a, a}});
      VectorXd qa = VectorXd::Zero(3), qb = qa;
      qa[0] = -2.75;
      qb[0] = qa[0] + d;
      const auto traj = time_path(robot, {qa, qb}, {}, options);
      EXPECT_NEAR(traj.duration, single_joint_minimum(d, 2.0, a), 1e-12) << d << " " << a;
      // The prismatic joint, its own limits.
      qb = qa;
      qb[2] = std::min(d, 0.2);
      EXPECT_NEAR(time_path(robot, {qa, qb}, {}, options).duration,
                  single_joint_minimum(qb[2], 0.5, a), 1e-12);
    }
  }
}

// Every sample within the limits (exactly and by finite differences), on the straight segment
// between its waypoints, times even and waypoints reached at rest.
TEST(Trajectory, RandomPathsKeepTheLimitsAndTheGeometricPath) {
  const auto robot = inline_robot();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    TrajectoryOptions options;
    for (int j = 0; j < 3; ++j) {
      options.limits.max_velocity.push_back(0.2 + 3.0 * u(rng));
      options.limits.max_acceleration.push_back(0.1 + 10.0 * u(rng));
    }
    options.sample_period = 0.002 + 0.02 * u(rng);
    std::vector<VectorXd> waypoints;
    const int count = 2 + trial % 5;
    for (int i = 0; i < count; ++i) waypoints.push_back(random_q(rng));
    if (trial % 7 == 0) waypoints.push_back(waypoints.back());  // a motion of zero length
    const auto traj = time_path(robot, waypoints, {}, options);
    const auto& v = options.limits.max_velocity;
    const auto& a = options.limits.max_acceleration;
    const double dt = options.sample_period;

    // Duration: each motion at least as long as its slowest joint alone, and the sum of them.
    double total = 0.0;
    for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
      const VectorXd delta = waypoints[i + 1] - waypoints[i];
      const double d = time_motion(delta, options.limits).duration;
      for (int j = 0; j < 3; ++j) {
        EXPECT_GE(d, single_joint_minimum(delta[j], v[j], a[j]) - 1e-12);
      }
      total += d;
      EXPECT_NEAR(traj.waypoint_times[i + 1] - traj.waypoint_times[i], d, 1e-12);
    }
    EXPECT_NEAR(traj.duration, total, 1e-9);
    ASSERT_GE(traj.samples.size(), 2u);
    EXPECT_EQ(traj.samples.front().q, waypoints.front());
    EXPECT_EQ(traj.samples.back().q, waypoints.back());
    EXPECT_DOUBLE_EQ(traj.samples.back().t, traj.duration);

    for (std::size_t k = 0; k < traj.samples.size(); ++k) {
      const auto& s = traj.samples[k];
      if (k + 1 < traj.samples.size()) {
        EXPECT_NEAR(s.t, static_cast<double>(k) * dt, 1e-9);
      }
      for (int j = 0; j < 3; ++j) {
        EXPECT_LE(std::abs(s.qd[j]), v[j] * (1 + 1e-12));
        EXPECT_LE(std::abs(s.qdd[j]), a[j] * (1 + 1e-12));
      }
      // On the straight segment of its motion: the projection onto it gives back the sample.
      const VectorXd& qa = waypoints[s.motion];
      const VectorXd& qb = waypoints[s.motion + 1];
      const VectorXd d = qb - qa;
      const double t = d.squaredNorm() > 0 ? (s.q - qa).dot(d) / d.squaredNorm() : 0.0;
      EXPECT_GE(t, -1e-12);
      EXPECT_LE(t, 1.0 + 1e-12);
      EXPECT_LT((qa + t * d - s.q).norm(), 1e-9);
      EXPECT_NEAR(t, d.squaredNorm() > 0 ? s.tau : t, 1e-9);
      // The motion holding the sample spans its time.
      EXPECT_GE(s.t, traj.waypoint_times[s.motion] - 1e-12);
      EXPECT_LE(s.t, traj.waypoint_times[s.motion + 1] + 1e-12);
    }
    // Finite differences on the even grid (the last sample may be closer): the mean value
    // theorem bounds both by the limits.
    for (std::size_t k = 1; k + 1 < traj.samples.size(); ++k) {
      const VectorXd vel = (traj.samples[k].q - traj.samples[k - 1].q) / dt;
      for (int j = 0; j < 3; ++j) {
        EXPECT_LE(std::abs(vel[j]), v[j] * (1 + 1e-6) + 1e-9);
      }
      if (k + 2 < traj.samples.size()) {
        const VectorXd acc =
            (traj.samples[k + 1].q - 2.0 * traj.samples[k].q + traj.samples[k - 1].q) / (dt * dt);
        for (int j = 0; j < 3; ++j) {
          EXPECT_LE(std::abs(acc[j]), a[j] * (1 + 1e-6) + 1e-6);
        }
      }
    }
    // The velocity the samples state is the positions' derivative (central differences).
    for (std::size_t k = 1; k + 2 < traj.samples.size(); ++k) {
      const VectorXd central = (traj.samples[k + 1].q - traj.samples[k - 1].q) / (2 * dt);
      const double tol = 0.5 * dt * *std::max_element(a.begin(), a.end()) + 1e-9;
      EXPECT_LT((central - traj.samples[k].qd).cwiseAbs().maxCoeff(), tol);
    }
  }
}

TEST(Trajectory, WaypointsAreReachedAtRest) {
  const auto robot = inline_robot();
  std::mt19937 rng(3);
  const std::vector<VectorXd> waypoints{random_q(rng), random_q(rng), random_q(rng)};
  const JointLimits limits{{1.0, 1.0, 0.5}, {2.0, 2.0, 2.0}};
  const auto traj = time_path(robot, waypoints, {}, timed(limits));
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const auto timing = time_motion(waypoints[i + 1] - waypoints[i], limits);
    EXPECT_EQ(motion_state(timing, 0.0).sd, 0.0);
    EXPECT_NEAR(motion_state(timing, timing.duration).sd, 0.0, 1e-12);
    EXPECT_NEAR(motion_state(timing, timing.duration).s, 1.0, 1e-12);
  }
}

TEST(Trajectory, ContinuousJointsTakeTheShortWayRoundAndStayContinuous) {
  const auto robot = RobotModel::from_urdf_string(
      "<robot name='r'><link name='base'/><link name='arm'/>"
      "<joint name='j' type='continuous'><parent link='base'/><child link='arm'/>"
      "<axis xyz='0 0 1'/><limit effort='1' velocity='1'/></joint></robot>",
      "wrap.urdf", ".", test::mount_on("arm"));
  VectorXd a(1), b(1), c(1);
  a << 3.0;
  b << -3.0;  // 0.28 rad the short way
  c << 3.0;
  const auto traj = time_path(robot, {a, b, c}, {}, timed(joint_limits(robot)));
  EXPECT_NEAR(traj.duration, 2 * single_joint_minimum(2 * std::numbers::pi - 6.0, 1.0, 1.0), 1e-12);
  for (std::size_t k = 1; k < traj.samples.size(); ++k) {
    EXPECT_LT(std::abs(traj.samples[k].q[0] - traj.samples[k - 1].q[0]), 0.02);
  }
}

// Labels and time out of sight from the motions' segments, against a dense time sum.
TEST(Trajectory, LabelsAndTimeOutOfSightFollowTheSegments) {
  const auto robot = inline_robot();
  std::mt19937 rng(11);
  const std::vector<VectorXd> waypoints{random_q(rng), random_q(rng), random_q(rng)};
  std::vector<MotionVisibility> motions(2);
  motions[0].segments = {{0.0, 0.3, SegmentLabel::visible, 0.0},
                         {0.3, 0.45, SegmentLabel::occluded, 0.0},
                         {0.45, 1.0, SegmentLabel::visible, 0.0}};
  motions[1].segments = {{0.0, 0.8, SegmentLabel::out_of_view, 0.0},
                         {0.8, 1.0, SegmentLabel::visible, 0.0}};
  const double dt = 1e-4;
  const auto traj =
      time_path(robot, waypoints, motions, timed({{1.0, 1.5, 0.5}, {2.0, 0.7, 2.0}}, dt));
  double dense = 0.0;
  for (std::size_t k = 0; k < traj.samples.size(); ++k) {
    const auto& s = traj.samples[k];
    const auto& segs = motions[s.motion].segments;
    SegmentLabel expected = segs.back().label;
    for (const auto& seg : segs) {
      if (s.tau <= seg.tau_end) {
        expected = seg.label;
        break;
      }
    }
    EXPECT_EQ(s.label, expected) << s.t;
    if (k + 1 < traj.samples.size() && !is_visible(s.label)) {
      dense += traj.samples[k + 1].t - s.t;
    }
  }
  EXPECT_GT(traj.time_out_of_sight, 0.0);
  EXPECT_NEAR(traj.time_out_of_sight, dense, 4 * dt);
  // Unlabelled: nothing out of sight.
  EXPECT_EQ(time_path(robot, waypoints, {}, timed({{1, 1, 1}, {1, 1, 1}})).time_out_of_sight, 0.0);
}

TEST(Trajectory, TimeFractionIsTheInverseOfTheProfile) {
  const JointLimits limits{{1.0}, {3.0}};
  for (const double d : {0.1, 1.0, 4.0}) {
    VectorXd delta(1);
    delta << d;
    const auto m = time_motion(delta, limits);
    for (double t = 0.0; t <= m.duration; t += m.duration / 37) {
      const double s = motion_state(m, t).s;
      EXPECT_NEAR(motion_time_fraction(m, 0.0, s) * m.duration, t, 1e-9);
    }
    EXPECT_NEAR(motion_time_fraction(m, 0.0, 1.0), 1.0, 1e-12);
  }
}

TEST(Trajectory, BadLimitsAndPeriodsAreRefused) {
  const auto robot = inline_robot();
  const std::vector<VectorXd> path{VectorXd::Zero(3), VectorXd::Ones(3) * 0.1};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double bad : {0.0, -1.0, nan, std::numeric_limits<double>::infinity()}) {
    EXPECT_THROWS_MESSAGE(time_path(robot, path, {}, timed({{1, bad, 1}, {1, 1, 1}})), InputError,
                          "velocity limit of joint 1");
    EXPECT_THROWS_MESSAGE(time_path(robot, path, {}, timed({{1, 1, 1}, {1, 1, bad}})), InputError,
                          "acceleration limit of joint 2");
    EXPECT_THROWS_MESSAGE(time_path(robot, path, {}, timed({{1, 1, 1}, {1, 1, 1}}, bad)),
                          InputError, "sample period");
    EXPECT_THROWS_MESSAGE(inline_robot().set_max_acceleration(1, bad), InputError,
                          "joint 'j2': acceleration limit");
  }
  EXPECT_THROWS_MESSAGE(time_path(robot, path, {}, timed({{1, 1}, {1, 1}})), InputError,
                        "for 3 joints");
  EXPECT_THROWS_MESSAGE(time_path(robot, path, {}, timed({{1, 1, 1}, {1, 1, 1}}, 1e-12)),
                        InputError, "choose a longer period");
  EXPECT_THROWS_MESSAGE(
      time_path(robot, path, std::vector<MotionVisibility>(2), timed({{1, 1, 1}, {1, 1, 1}})),
      InputError, "2 motion visibilities for 1 motions");
}

TEST(Trajectory, UrdfVelocityLimitsMustBePositive) {
  const std::string urdf = test::kInlineUrdf;
  const std::string good = "velocity=\"2\"";
  for (const std::string bad : {"0", "-2", "nan", "inf"}) {
    std::string text = urdf;
    text.replace(text.find(good), good.size(), "velocity=\"" + bad + "\"");
    // The file, the joint and the field named (nan and inf by the URDF number check).
    for (const std::string part : {"bad.urdf: ", "joint 'j1'", "velocity"}) {
      EXPECT_THROWS_MESSAGE(
          RobotModel::from_urdf_string(text, "bad.urdf", ".", test::mount_on("tool0")), InputError,
          part);
    }
  }
  // No <limit> at all on a continuous joint: it loads (planning needs no speed), and timing
  // asks for the limit by the joint's name.
  const auto robot = RobotModel::from_urdf_string(
      "<robot name='r'><link name='base'/><link name='arm'/>"
      "<joint name='spin' type='continuous'><parent link='base'/><child link='arm'/>"
      "<axis xyz='0 0 1'/></joint></robot>",
      "spin.urdf", ".", test::mount_on("arm"));
  EXPECT_THROWS_MESSAGE(joint_limits(robot), InputError, "joint 'spin' has no velocity limit");
  // The limits of a model: the URDF's velocities and the default acceleration until set.
  auto model = inline_robot();
  EXPECT_EQ(joint_limits(model).max_velocity, (std::vector<double>{2.0, 2.0, 0.5}));
  EXPECT_EQ(joint_limits(model).max_acceleration[0], kDefaultMaxAcceleration);
  model.set_max_acceleration(0, 7.5);
  EXPECT_EQ(joint_limits(model).max_acceleration[0], 7.5);
}

// A gantry camera under a slab that shadows the target (as in motion_visibility_test): labels
// from evaluate_motion agree with the ray-cast oracle at each sample's sensor position away from
// the crossings, and the path's time out of sight is the sum of its motions' temporal terms.
class TimedGantryTest : public test::OccludedTargetTest {
 protected:
  TimedGantryTest()
      : OccludedTargetTest({{"slab", geometry::make_box({-0.2, -0.2, 0.9}, {0.2, 0.2, 1.1})}},
                           {0.0, 0.0, 2.0}),
        robot_(test::gantry_robot()) {}
  RobotModel robot_;
};

TEST_F(TimedGantryTest, LabelsMatchTheOracleAndTimeOutOfSightMatchesTheEdges) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<VectorXd> waypoints;
    for (int i = 0; i < 4; ++i)
      waypoints.push_back(Eigen::Vector3d(u(rng), u(rng), 0.2 + 0.3 * u(rng)));
    std::vector<MotionVisibility> motions;
    double edges = 0.0;
    for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
      motions.push_back(evaluate_motion(robot_, target(), waypoints[i], waypoints[i + 1], {}));
      edges += motions.back().time_out_of_sight;
    }
    const auto traj = time_path(robot_, waypoints, motions, timed(joint_limits(robot_), 0.005));
    EXPECT_NEAR(traj.time_out_of_sight, edges, 1e-9);
    std::size_t checked = 0;
    for (const auto& s : traj.samples) {
      const Eigen::Vector3d p_W = robot_.sensor_pose(s.q).translation();
      const bool near_crossing =
          std::any_of(motions[s.motion].crossings.begin(), motions[s.motion].crossings.end(),
                      [&](const VisibilityCrossing& c) { return (c.p_W - p_W).norm() < 0.01; });
      if (near_crossing) continue;
      ++checked;
      const bool occluded = oracle_.occluded(p_W, target_);
      EXPECT_EQ(s.label == SegmentLabel::occluded, occluded) << s.t;
    }
    EXPECT_GT(checked, traj.samples.size() / 2);
  }
}

// Path quality against closed forms: a rotation about the base axis moves the sensor on a
// circle; a gantry moves it on straight lines.
TEST(PathQuality, SensorLengthMatchesClosedForms) {
  const auto robot = inline_robot();
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    VectorXd qa = random_q(rng), qb = qa;
    qb[0] = std::uniform_real_distribution<double>(-3.0, 3.0)(rng);
    const Eigen::Vector3d p = robot.sensor_pose(qa).translation();
    const double rho = std::hypot(p.x(), p.y());
    const double theta = std::abs(qb[0] - qa[0]);
    const auto traj = time_path(robot, {qa, qb}, {}, timed(joint_limits(robot)));
    const auto quality = path_quality(robot, {qa, qb}, traj, 0.25, 0.125);
    EXPECT_NEAR(quality.sensor_length, rho * theta, 1e-5 * (1.0 + rho * theta));
    EXPECT_NEAR(quality.sensor_chord, 2.0 * rho * std::sin(theta / 2.0), 1e-12);
    EXPECT_NEAR(quality.joint_length, theta, 1e-12);
    EXPECT_EQ(quality.duration, traj.duration);
    EXPECT_EQ(quality.w_occ, 0.25);
    EXPECT_EQ(quality.psi, 0.125);
    if (theta > 1e-3) {
      ASSERT_TRUE(quality.sensor_ratio.has_value());
      EXPECT_NEAR(*quality.sensor_ratio, theta / (2.0 * std::sin(theta / 2.0)), 1e-4);
    }
  }
  const auto gantry = test::gantry_robot();
  VectorXd a(3), b(3), c(3);
  a << 0, 0, 0;
  b << 1, 2, 2;
  c << 1, 2, 0;
  const auto limits = joint_limits(gantry);
  const auto q =
      path_quality(gantry, {a, b, c}, time_path(gantry, {a, b, c}, {}, timed(limits)), 0, 0);
  EXPECT_NEAR(q.sensor_length, 5.0, 1e-9);
  EXPECT_NEAR(q.joint_length, 5.0, 1e-12);
  EXPECT_NEAR(*q.sensor_ratio, 5.0 / std::sqrt(5.0), 1e-9);
  // Back where it started: no ratio.
  EXPECT_FALSE(path_quality(gantry, {a, b, a}, {}, 0, 0).sensor_ratio.has_value());
}

}  // namespace
}  // namespace sightline::planning
