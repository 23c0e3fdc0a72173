#include "sightline/planning/robot_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "../support/expect_throws.hpp"
#include "../support/robots.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::planning {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

RobotModel inline_robot() {
  return RobotModel::from_urdf_string(test::kInlineUrdf, "inline.urdf", ".",
                                      test::mount_on("tool0"));
}

Isometry3d origin(const Vector3d& xyz, const Vector3d& rpy) {
  Isometry3d X = Isometry3d::Identity();
  X.translation() = xyz;
  X.linear() = (Eigen::AngleAxisd(rpy.z(), Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Vector3d::UnitX()))
                   .toRotationMatrix();
  return X;
}

Isometry3d rotation(const Vector3d& axis, double angle) {
  Isometry3d X = Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  return X;
}

Isometry3d translation(const Vector3d& t) {
  Isometry3d X = Isometry3d::Identity();
  X.translation() = t;
  return X;
}

TEST(RobotModel, InlineUrdfStructure) {
  const auto robot = inline_robot();
  ASSERT_EQ(robot.dof(), 3u);
  EXPECT_EQ(robot.joints()[0].name, "j1");
  EXPECT_EQ(robot.joints()[2].type, Joint::Type::prismatic);
  EXPECT_DOUBLE_EQ(robot.joints()[2].upper, 0.2);
  EXPECT_DOUBLE_EQ(robot.joints()[1].max_velocity, 2.0);
  EXPECT_EQ(robot.links().size(), 5u);
  EXPECT_EQ(robot.links()[robot.link_index("link_2")].collision.size(), 1u);
}

TEST(RobotModel, ForwardKinematicsEqualsTransformsComposedByHand) {
  const auto robot = inline_robot();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Isometry3d> X_WL(robot.links().size());
  for (int i = 0; i < 100; ++i) {
    VectorXd q(3);
    q << 3 * u(rng), 2 * u(rng), 0.1 + 0.1 * u(rng);
    const Isometry3d X_W2 = origin({0, 0, 0.3}, {0, 0, 0}) * rotation(Vector3d::UnitZ(), q[0]) *
                            origin({0, 0.02, 0.2}, {0.1, 0.2, 0.3}) *
                            rotation(Vector3d::UnitY(), q[1]);
    const Isometry3d X_W3 =
        X_W2 * origin({0.4, 0, 0}, {0, 0, 0.5}) * translation(q[2] * Vector3d::UnitX());
    const Isometry3d X_WC =
        X_W3 * origin({0.05, 0, 0}, {0, std::numbers::pi / 2, 0}) * translation({0, 0, 0.05});
    const Isometry3d X_WS = robot.sensor_pose(q);
    EXPECT_TRUE(X_WS.isApprox(X_WC, 1e-12)) << X_WS.matrix() << "\n" << X_WC.matrix();
    robot.link_poses(q, X_WL);
    EXPECT_TRUE(X_WL[robot.link_index("link_3")].isApprox(X_W3, 1e-12));
  }
}

// Universal Robots' published DH parameters for the UR5 (the URDF's base_link is the DH base
// turned by pi about z).
Vector3d ur5_dh_flange(const VectorXd& q) {
  const double d[6] = {0.089159, 0, 0, 0.10915, 0.09465, 0.0823};
  const double a[6] = {0, -0.425, -0.39225, 0, 0, 0};
  const double alpha[6] = {std::numbers::pi / 2,  0, 0, std::numbers::pi / 2,
                           -std::numbers::pi / 2, 0};
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) {
    const double ct = std::cos(q[i]), st = std::sin(q[i]), ca = std::cos(alpha[i]),
                 sa = std::sin(alpha[i]);
    Eigen::Matrix4d A;
    A << ct, -st * ca, st * sa, a[i] * ct, st, ct * ca, -ct * sa, a[i] * st, 0, sa, ca, d[i], 0, 0,
        0, 1;
    T = T * A;
  }
  return Eigen::AngleAxisd(std::numbers::pi, Vector3d::UnitZ()) * Vector3d(T.block<3, 1>(0, 3));
}

TEST(RobotModel, SharedUr5MatchesClosedFormDh) {
  const auto robots = test::shared_robots();
  if (robots.empty()) GTEST_SKIP() << "../shared/data is absent";
  planning::SensorMount mount = test::mount_on("tool0");
  mount.X_LC = Isometry3d::Identity();
  const auto ur5 = RobotModel::from_urdf_file(robots[0].urdf, mount, robots[0].packages);
  ASSERT_EQ(ur5.dof(), 6u);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
  for (int i = 0; i < 200; ++i) {
    VectorXd q(6);
    for (int k = 0; k < 6; ++k) q[k] = u(rng);
    // The URDF writes pi/2 with 10 digits, hence 1e-6.
    EXPECT_LT((ur5.sensor_pose(q).translation() - ur5_dh_flange(q)).norm(), 1e-6);
  }
}

TEST(RobotModel, SharedRobotsMatchTheManifestOracle) {
  const auto robots = test::shared_robots();
  if (robots.empty()) GTEST_SKIP() << "../shared/data is absent";
  struct Oracle {
    Vector3d p, z, x;
  };
  const Oracle expected[2][2] = {
      {{{0.81725, 0.19145, -0.00549}, {0, 1, 0}, {-1, 0, 0}},
       {{0.68948, 0.25146, -0.27307}, {0.20891, 0.90295, -0.37555}, {-0.0474, 0.39292, 0.91835}}},
      {{{1.662, 0, 2.055}, {1, 0, 0}, {0, 0, -1}},
       {{1.73091, 0.2112, 1.29993}, {0.53702, 0.24152, -0.80826}, {-0.63894, 0.74205, -0.20279}}}};
  for (std::size_t r = 0; r < 2; ++r) {
    SCOPED_TRACE(robots[r].name);
    planning::SensorMount mount = test::mount_on("tool0", r == 0 ? "world" : "base_link");
    mount.X_LC = Isometry3d::Identity();
    const auto robot = RobotModel::from_urdf_file(robots[r].urdf, mount, robots[r].packages);
    ASSERT_EQ(robot.dof(), 6u);
    VectorXd q = VectorXd::Zero(6);
    for (int c = 0; c < 2; ++c) {
      if (c == 1) q << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
      const Isometry3d X = robot.sensor_pose(q);
      EXPECT_LT((X.translation() - expected[r][c].p).norm(), 2e-5);
      EXPECT_LT((X.linear().col(2) - expected[r][c].z).norm(), 2e-5);
      EXPECT_LT((X.linear().col(0) - expected[r][c].x).norm(), 2e-5);
    }
  }
}

TEST(RobotModel, MimicLinksFollowTheirMaster) {
  const auto robots = test::shared_robots();
  if (robots.empty()) GTEST_SKIP() << "../shared/data is absent";
  const auto irb =
      RobotModel::from_urdf_file(robots[1].urdf, test::mount_on("tool0"), robots[1].packages);
  const int piston = irb.link_index("link_piston");
  ASSERT_GE(piston, 0);
  EXPECT_EQ(irb.links()[piston].dof, 1);  // joint_2
  EXPECT_DOUBLE_EQ(irb.links()[piston].multiplier, -1.165);
  std::vector<Isometry3d> X0(irb.links().size()), X1(irb.links().size());
  VectorXd q = VectorXd::Zero(6);
  irb.link_poses(q, X0);
  q[1] = 0.5;
  irb.link_poses(q, X1);
  // The piston turns relative to link_2 by -1.165 * 0.5 about y.
  const int link_2 = irb.link_index("link_2");
  const Eigen::AngleAxisd relative((X1[link_2].inverse() * X1[piston]).linear());
  EXPECT_NEAR(relative.angle(), 1.165 * 0.5, 1e-9);
}

// Random segments sampled densely: the sensor never travels farther than either bound, the
// target in the camera frame never farther than its bound, and pose-aware <= worst case.
void check_bounds(const RobotModel& robot, unsigned seed, int segments) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto random_q = [&] {
    VectorXd q(robot.dof());
    for (std::size_t i = 0; i < robot.dof(); ++i) {
      const auto& j = robot.joints()[i];
      q[static_cast<Eigen::Index>(i)] = j.lower + (j.upper - j.lower) * u(rng);
    }
    return q;
  };
  const Vector3d target(0.4, -0.3, 0.9);
  int tighter = 0;
  for (int s = 0; s < segments; ++s) {
    const VectorXd qa = random_q();
    VectorXd qb = random_q();
    if (s % 2 == 0) qb = qa + 0.05 * (qb - qa);  // short segments too, as in a roadmap
    const auto bounds = robot.segment_bounds(qa, qb);
    const double camera_bound = robot.camera_frame_bound(qa, qb, target);
    EXPECT_LE(bounds.pose_aware, bounds.worst_case + 1e-12);
    tighter += bounds.pose_aware < bounds.worst_case ? 1 : 0;
    double sensor_arc = 0.0, camera_arc = 0.0;
    Isometry3d previous = robot.sensor_pose(qa);
    const int n = 200;
    for (int k = 1; k <= n; ++k) {
      const double tau = static_cast<double>(k) / n;
      const Isometry3d X = robot.sensor_pose((1 - tau) * qa + tau * qb);
      sensor_arc += (X.translation() - previous.translation()).norm();
      camera_arc += (X.inverse() * target - previous.inverse() * target).norm();
      previous = X;
    }
    ASSERT_LE(sensor_arc, bounds.pose_aware * (1 + 1e-9) + 1e-12) << "segment " << s;
    ASSERT_LE(camera_arc, camera_bound * (1 + 1e-9) + 1e-12) << "segment " << s;
  }
  EXPECT_GT(tighter, segments / 2) << "the pose-aware bound should usually be tighter";
}

TEST(RobotModel, DisplacementBoundsHoldOnTheInlineRobot) { check_bounds(inline_robot(), 3, 3000); }

TEST(RobotModel, DisplacementBoundsHoldOnSharedRobots) {
  const auto robots = test::shared_robots();
  if (robots.empty()) GTEST_SKIP() << "../shared/data is absent";
  for (const auto& r : robots) {
    SCOPED_TRACE(r.name);
    check_bounds(RobotModel::from_urdf_file(r.urdf, test::mount_on(r.sensor_link), r.packages), 4,
                 2000);
  }
}

TEST(RobotModel, DisplacementBoundsHoldOnBundledRobots) {
  for (const char* name : {"crs_a465/crs_a465.urdf", "abb_irb6600/irb6600.urdf"}) {
    SCOPED_TRACE(name);
    const auto urdf = std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets" / "robots" / name;
    const auto robot = RobotModel::from_urdf_file(urdf, test::mount_on("tool0"));
    EXPECT_EQ(robot.dof(), 6u);
    EXPECT_TRUE(robot.diagnostics().empty());
    check_bounds(robot, 6, 2000);
  }
}

TEST(RobotModel, RefusesALoopOfLinks) {
  // Found by tests/fuzz/fuzz_urdf: this input made the chain walk allocate without end.
  const auto file = std::filesystem::path(SIGHTLINE_SOURCE_DIR) /
                    "tests/fuzz/corpus/fuzz_urdf/regression-loop.urdf";
  std::ifstream in(file);
  const std::string xml((std::istreambuf_iterator<char>(in)), {});
  ASSERT_FALSE(xml.empty());
  SensorMount mount;
  mount.sensor_link = "tool0";
  EXPECT_THROW((void)RobotModel::from_urdf_string(xml, "loop.urdf", ".", mount), InputError);
}

TEST(RobotModel, RefusesBadUrdfsAndMounts) {
  const std::string good = test::kInlineUrdf;
  auto load = [](const std::string& xml, const SensorMount& mount) {
    return RobotModel::from_urdf_string(xml, "arm.urdf", ".", mount);
  };
  const auto mount = test::mount_on("tool0");
  EXPECT_THROWS_MESSAGE(load("", mount), InputError, "arm.urdf: empty URDF");
  EXPECT_THROWS_MESSAGE(load("<robot name='x'><link name='a'>", mount), InputError,
                        "arm.urdf: not a valid URDF");
  EXPECT_THROWS_MESSAGE(load(good, test::mount_on("camera")), InputError,
                        "sensor link 'camera' is not in the URDF");
  EXPECT_THROWS_MESSAGE(load(good, test::mount_on("tool0", "nowhere")), InputError,
                        "base link 'nowhere'");
  EXPECT_THROWS_MESSAGE(load(good, test::mount_on("link_1", "link_2")), InputError,
                        "no kinematic path");
  EXPECT_THROWS_MESSAGE(load(good, test::mount_on("tool0", "link_3")), InputError,
                        "has no movable joint");
  std::string inverted = good;
  inverted.replace(inverted.find("lower=\"-2\" upper=\"2\""), 20, "lower=\"2\" upper=\"-2\"");
  EXPECT_THROWS_MESSAGE(load(inverted, mount), InputError,
                        "joint 'j2': lower limit 2 > upper limit -2");
  std::string floating = good;
  floating.replace(floating.find("type=\"prismatic\""), 16, "type=\"floating\"");
  EXPECT_THROWS_MESSAGE(load(floating, mount), InputError,
                        "floating and planar joints are not supported");
  std::string mesh = good;
  mesh.replace(mesh.find("<sphere radius=\"0.04\"/>"), 23,
               "<mesh filename=\"package://nope/m.stl\"/>");
  EXPECT_THROWS_MESSAGE(load(mesh, mount), InputError, "package 'nope'");
  std::string missing = good;
  missing.replace(missing.find("<sphere radius=\"0.04\"/>"), 23,
                  "<mesh filename=\"missing.stl\"/>");
  EXPECT_THROWS_MESSAGE(load(missing, mount), InputError, "mesh 'missing.stl' not found");
  EXPECT_THROWS_MESSAGE(RobotModel::from_urdf_file("/nonexistent/arm.urdf", mount), FileError,
                        "/nonexistent/arm.urdf: no such file");
  const auto robot = inline_robot();
  EXPECT_THROWS_MESSAGE(robot.check_configuration(VectorXd::Zero(2), "--q"), InputError,
                        "--q: 2 values for 3 joints");
  EXPECT_THROWS_MESSAGE(robot.check_configuration(Eigen::Vector3d(0, 0, 1), "--q"), InputError,
                        "joint 'j3' = 1 is outside [0, 0.2]");
}

// A typo or NaN in any number urdfdom reads is refused, naming the file, the link or joint, the
// element and the attribute; in a link urdfdom would only stop reading the link and drop its
// collision geometry (which a collision check then misses).
TEST(RobotModel, RefusesEveryMalformedNumberAndNeverDropsCollisionGeometry) {
  const std::string good = test::kInlineUrdf;
  auto with = [&](const std::string& from, const std::string& to) {
    std::string xml = good;
    const auto at = xml.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) xml.replace(at, from.size(), to);
    return xml;
  };
  auto load = [](const std::string& xml) {
    return RobotModel::from_urdf_string(xml, "arm.urdf", ".", test::mount_on("tool0"));
  };
  const std::string cylinder = R"(<cylinder radius="0.05" length="0.2"/>)";
  const std::string link_1 = R"(<collision><origin xyz="0 0 0.1"/>)";
  struct Case {
    std::string xml, message;
  };
  const std::vector<Case> cases = {
      {with(R"(<origin xyz="0 0 0.1"/>)", R"(<origin xyz="0 0 O.1"/>)"),
       "arm.urdf: not a valid URDF: line 12: link 'link_1' <collision> <origin> attribute xyz=\"0 "
       "0 O.1\": 'O.1' is "
       "not a number"},
      {with(cylinder, R"(<cylinder radius="0.l2" length="0.2"/>)"),
       "link 'link_1' <collision> <geometry> <cylinder> attribute radius=\"0.l2\": '0.l2' is not a "
       "number"},
      {with(R"(<origin xyz="0 0 0.1"/>)", "<origin xyz=\"0 0\t0.1\"/>"),
       "'0\t0.1' is not a number"},
      {with(R"(<origin xyz="0 0 0.1"/>)", R"(<origin xyz="nan 0 0.1"/>)"),
       "link 'link_1' <collision> <origin> attribute xyz=\"nan 0 0.1\": 'nan' is not a finite "
       "number"},
      {with(cylinder, R"(<cylinder radius="0.05" length="1e999"/>)"),
       "attribute length=\"1e999\": '1e999' is not a finite"},
      {with(cylinder, R"(<cylinder radius="0x1p-4" length="0.2"/>)"), "'0x1p-4' is not a number"},
      {with(R"(<box size="0.4 0.06 0.06"/>)", R"(<box size="0.4 0.06"/>)"),
       "link 'link_2' <collision> <geometry> <box> attribute size=\"0.4 0.06\": 3 numbers "
       "expected, 2 given"},
      {with(R"(<origin xyz="0.2 0 0"/>)", R"(<origin xyz="0.2 0 0" rpy="0 0 a"/>)"),
       "link 'link_2' <collision> <origin> attribute rpy=\"0 0 a\": 'a' is not a number"},
      {with(R"(<sphere radius="0.04"/>)", R"(<sphere radius="inf"/>)"),
       "link 'link_3' <collision> <geometry> <sphere>"},
      {with(R"(<sphere radius="0.04"/>)", R"(<mesh filename="m.stl" scale="1 1 q"/>)"),
       "<mesh> attribute scale=\"1 1 q\": 'q' is not a number"},
      {with(link_1,
            R"(<visual><origin xyz="0 0 O.1"/><geometry><box size="1 1 1"/></geometry></visual>)" +
                link_1),
       "link 'link_1' <visual> <origin> attribute xyz"},
      {with(
           link_1,
           R"(<visual><geometry><box size="1 1 1"/></geometry><material name="m"><color rgba="1 0 0"/></material></visual>)" +
               link_1),
       "link 'link_1' <visual> <material> <color> attribute rgba=\"1 0 0\": 4 numbers expected, 3 "
       "given"},
      {with(
           link_1,
           R"(<inertial><mass value="1,5"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>)" +
               link_1),
       "link 'link_1' <inertial> <mass> attribute value=\"1,5\": '1,5' is not a number"},
      {with(R"(<limit lower="-3" upper="3" velocity="2")",
            R"(<limit lower="-3" upper="3" velocity="2x")"),
       "joint 'j1' <limit> attribute velocity=\"2x\": '2x' is not a number"},
      {with(R"(<origin xyz="0 0.02 0.2" rpy="0.1 0.2 0.3"/>)",
            R"(<origin xyz="0 0.02 0.2" rpy="0.1 0.2 -nan"/>)"),
       "joint 'j2' <origin> attribute rpy=\"0.1 0.2 -nan\": '-nan' is not a finite number"},
      // Finite but beyond the workspace bound: lengths and positions only (an effort may be large).
      {with(R"(<sphere radius="0.04"/>)", R"(<sphere radius="1e308"/>)"),
       "<sphere> attribute radius=\"1e308\": '1e308' is beyond the workspace bound"},
      {with(R"(<origin xyz="0.2 0 0"/>)", R"(<origin xyz="0.2 -2e6 0"/>)"),
       "'-2e6' is beyond the workspace bound"},
      // What the number check cannot see urdfdom reports, and any report refuses the file.
      {with(cylinder, R"(<capsule radius="0.05" length="0.2"/>)"), "arm.urdf: not a valid URDF: "},
      {with(cylinder, R"(<capsule radius="0.05" length="0.2"/>)"),
       "Could not parse collision element for Link [link_1]"},
      {with(R"(<geometry><cylinder radius="0.05" length="0.2"/></geometry>)", ""), "Link [link_1]"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.message);
    EXPECT_THROWS_MESSAGE(load(c.xml), InputError, c.message);
  }
  // Numbers as URDFs write them still read: a sign, an exponent, blanks between components.
  const auto robot = load(
      with(R"(<origin xyz="0 0 0.1"/><geometry><cylinder radius="0.05" length="0.2"/>)",
           R"(<origin xyz=" +0  0 1e-1 "/><geometry><cylinder radius=" 5E-2" length="+.2"/>)"));
  const auto reference = inline_robot();
  ASSERT_EQ(robot.links().size(), reference.links().size());
  for (std::size_t i = 0; i < robot.links().size(); ++i) {
    ASSERT_EQ(robot.links()[i].collision.size(), reference.links()[i].collision.size());
    for (std::size_t k = 0; k < robot.links()[i].collision.size(); ++k) {
      EXPECT_TRUE(
          robot.links()[i].collision[k].X_LG.isApprox(reference.links()[i].collision[k].X_LG));
      EXPECT_TRUE(
          robot.links()[i].collision[k].size.isApprox(reference.links()[i].collision[k].size));
    }
  }
}

}  // namespace
}  // namespace sightline::planning

namespace sightline::planning {
namespace {

// A joint off the chain that mimics one on it (a gripper finger): its own limits narrow the joint
// it follows, so nothing sightline samples or plans drives it past them.
TEST(RobotModel, AMimicJointsLimitsNarrowTheJointItFollows) {
  const auto with_finger = [](const std::string& mimic,
                              const std::string& limits = R"(lower="-1" upper="1")") {
    std::string xml = test::kInlineUrdf;
    xml.insert(
        xml.find("</robot>"),
        R"(<joint name="finger" type="revolute"><parent link="link_2"/><child link="finger_link"/>
  <axis xyz="0 0 1"/><limit )" +
            limits + R"( velocity="1" effort="1"/>)" + mimic + R"(</joint>
  <link name="finger_link"/>
)");
    return RobotModel::from_urdf_string(xml, "arm.urdf", ".", test::mount_on("tool0"));
  };
  const auto robot = with_finger(R"(<mimic joint="j2" multiplier="2" offset="0.2"/>)");
  EXPECT_DOUBLE_EQ(robot.joints()[1].lower, -0.6);
  EXPECT_DOUBLE_EQ(robot.joints()[1].upper, 0.4);
  std::string said;
  for (const auto& d : robot.diagnostics()) said += d + "\n";
  EXPECT_NE(said.find("joint 'j2' limited to [-0.6, 0.4] so that 'finger'"), std::string::npos)
      << said;
  VectorXd q(3);
  q << 0.0, 0.5, 0.1;  // within j2's own limits, the finger at 1.2
  EXPECT_THROWS_MESSAGE(robot.check_configuration(q, "--q"), InputError,
                        "joint 'j2' = 0.5 is outside [-0.6, 0.4]");
  EXPECT_THROWS_MESSAGE((void)with_finger(R"(<mimic joint="j2" multiplier="1e300"/>)"), InputError,
                        "'1e300' is beyond the workspace bound");
  EXPECT_THROWS_MESSAGE((void)with_finger(R"(<mimic joint="j2"/>)", R"(lower="5" upper="6")"),
                        InputError,
                        "joint 'finger': mimics 'j2', which no value within its limits keeps "
                        "within this joint's limits");
}

}  // namespace
}  // namespace sightline::planning
