#include "sightline/planning/collision.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cstdlib>
#include <numbers>
#include <random>
#include <thread>

#include "../support/collision_scenes.hpp"
#include "../support/expect_throws.hpp"
#include "../support/robots.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::planning {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::VectorXd;

// A post on the base, and a 0.5 m arm two joints away from the base that sweeps through it:
//
//   top view      post (base_link) at x = 0.3
//        y          |
//        ^          #
//        +--arm-----#---->  x     (arm = link_2, at q = (0, 0) it passes through the post)
const char* kSweepUrdf = R"(<?xml version="1.0"?>
<robot name="sweep">
  <link name="base_link">
    <collision><origin xyz="0.3 0 0.3"/><geometry><box size="0.01 0.01 0.6"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="link_1"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" velocity="1" effort="1"/>
  </joint>
  <link name="link_1"/>
  <joint name="j2" type="revolute">
    <parent link="link_1"/><child link="link_2"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" velocity="1" effort="1"/>
  </joint>
  <link name="link_2">
    <collision><origin xyz="0.27 0 0"/><geometry><box size="0.5 0.02 0.02"/></geometry></collision>
  </link>
  <joint name="tool" type="fixed"><parent link="link_2"/><child link="tool0"/><origin xyz="0.5 0 0"/></joint>
  <link name="tool0"/>
</robot>
)";

RobotModel sweep_robot() {
  return RobotModel::from_urdf_string(kSweepUrdf, "sweep.urdf", ".", test::mount_on("tool0"));
}

VectorXd q2(double a, double b) { return Vector2d(a, b); }

TEST(CollisionChecker, SelfCollisionOfNonAdjacentLinks) {
  const CollisionChecker checker(sweep_robot(), {}, {});
  ASSERT_EQ(checker.self_collision_pairs().size(), 1u);  // base_link and link_2
  const auto hit = checker.check(q2(0, 0));
  EXPECT_TRUE(hit.collision);
  EXPECT_EQ(hit.first, "base_link");
  EXPECT_EQ(hit.second, "link_2");
  EXPECT_FALSE(checker.check(q2(0, std::numbers::pi / 2)).collision);
  // Allowed to touch: not checked.
  const CollisionChecker allowed(sweep_robot(), {}, {.allowed_pairs = {{"link_2", "base_link"}}});
  EXPECT_FALSE(allowed.check(q2(0, 0)).collision);
}

TEST(CollisionChecker, MotionThroughAThinPostIsCaught) {
  const CollisionChecker checker(sweep_robot(), {}, {});
  // Both ends are free; the sweep passes through the 1 cm post (0.03 rad wide at 0.3 m).
  const auto through = checker.check_motion(q2(0, -1.0), q2(0, 1.0));
  EXPECT_TRUE(through.collision);
  EXPECT_NEAR(through.tau, 0.5, 0.05);
  const auto clear = checker.check_motion(q2(0, 0.5), q2(0, 2.5));
  EXPECT_FALSE(clear.collision);
  EXPECT_GT(clear.states_checked, 2u);
  // A discrete check at 0.1 rad steps would miss the post: the bound-based one does not.
  const CollisionChecker coarse(sweep_robot(), {}, {.allowed_pairs = {}, .motion_tolerance = 0.05});
  EXPECT_TRUE(coarse.check_motion(q2(0, -1.0), q2(0, 1.0)).collision);
}

TEST(CollisionChecker, ArmInsideAndClearOfAnObstacleBox) {
  Environment env;
  env.meshes.push_back({"crate", geometry::make_box({0.3, 0.3, 0.2}, {0.5, 0.5, 0.4})});
  const CollisionChecker checker(sweep_robot(), env, {.allowed_pairs = {{"link_2", "base_link"}}});
  const double toward = std::numbers::pi / 4;  // the arm's last 10 cm reach into the crate
  const auto inside = checker.check(q2(toward, 0.0));
  EXPECT_TRUE(inside.collision);
  EXPECT_EQ(inside.second, "env:crate");
  EXPECT_FALSE(checker.check(q2(-toward, 0.0)).collision);
  // With the arm pointing away along -x, the nearest robot part is the base's post (x 0.295 to
  // 0.305, |y| <= 0.005), 0.295 m from the crate's face y = 0.3.
  EXPECT_NEAR(checker.clearance(q2(std::numbers::pi, 0.0)), 0.295, 1e-6);
}

std::shared_ptr<octomap::OcTree> voxelize(const Eigen::AlignedBox3d& box, double res) {
  auto tree = std::make_shared<octomap::OcTree>(res);
  for (double x = box.min().x() + res / 2; x < box.max().x(); x += res) {
    for (double y = box.min().y() + res / 2; y < box.max().y(); y += res) {
      for (double z = box.min().z() + res / 2; z < box.max().z(); z += res)
        tree->updateNode(x, y, z, true);
    }
  }
  tree->updateInnerOccupancy();
  return tree;
}

TEST(CollisionChecker, OctreeAgreesWithTheMeshAwayFromTheSurface) {
  const Eigen::AlignedBox3d crate(Vector3d(0.3, 0.25, 0.2), Vector3d(0.5, 0.45, 0.4));
  const double res = 0.02;
  const CollisionChecker::Options options{.allowed_pairs = {{"link_2", "base_link"}}};
  Environment mesh_env, octree_env, shrunk_env;
  mesh_env.meshes.push_back({"crate", geometry::make_box(crate.min(), crate.max())});
  const Vector3d margin = Vector3d::Constant(res);
  shrunk_env.meshes.push_back(
      {"crate", geometry::make_box(crate.min() + margin, crate.max() - margin)});
  octree_env.octree = voxelize(crate, res);
  const CollisionChecker mesh(sweep_robot(), mesh_env, options),
      octree(sweep_robot(), octree_env, options), shrunk(sweep_robot(), shrunk_env, options);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-std::numbers::pi, std::numbers::pi);
  int free = 0, hit = 0;
  for (int i = 0; i < 400; ++i) {
    const VectorXd q = q2(u(rng), u(rng));
    if (mesh.clearance(q) > res) {
      EXPECT_FALSE(octree.check(q).collision);
      ++free;
    }
    if (shrunk.check(q).collision) {
      EXPECT_TRUE(octree.check(q).collision);
      EXPECT_EQ(octree.check(q).second, "env:octree");
      ++hit;
    }
  }
  EXPECT_GT(free, 50);
  EXPECT_GT(hit, 5);
  // Motions: the octree's clearances drive the same conservative check.
  const auto through = octree.check_motion(q2(0.3, 0.0), q2(1.3, 0.0));  // sweeps through the crate
  EXPECT_TRUE(through.collision);
  const auto away = octree.check_motion(q2(-2.0, 0.0), q2(-1.0, 0.0));
  EXPECT_FALSE(away.collision);
  EXPECT_LT(away.states_checked, 200u);
  EXPECT_GT(octree.clearance(q2(-1.5, 0.0)), 0.2);
}

TEST(CollisionChecker, UnknownOctreeSpacePolicy) {
  Environment env;
  env.octree = std::make_shared<octomap::OcTree>(0.05);  // nothing known
  const CollisionChecker::Options options{.allowed_pairs = {{"link_2", "base_link"}}};
  EXPECT_FALSE(CollisionChecker(sweep_robot(), env, options).check(q2(1, 1)).collision);
  env.unknown = Environment::Unknown::occupied;
  EXPECT_THROWS_MESSAGE(CollisionChecker(sweep_robot(), env, options), InputError, "no region");
  env.unknown_region = Eigen::AlignedBox3d(Vector3d(-1, -1, 0.0), Vector3d(1, 1, 1));
  EXPECT_TRUE(CollisionChecker(sweep_robot(), env, options).check(q2(1, 1)).collision);
}

TEST(CollisionChecker, ConcurrentChecksMatchSerialOnes) {
  const CollisionChecker checker(sweep_robot(), {}, {});
  std::vector<VectorXd> qs;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 500; ++i) qs.push_back(q2(u(rng), u(rng)));
  std::vector<char> results[2];
  auto work = [&](int k) {
    for (const auto& q : qs) results[k].push_back(checker.check(q).collision ? 1 : 0);
  };
  std::thread other(work, 1);
  work(0);
  other.join();
  EXPECT_EQ(results[0], results[1]);
}

TEST(CollisionChecker, BundledRobotsAreFreeAtHomeAndFoldWithoutSelfCollision) {
  for (const char* name : {"crs_a465/crs_a465.urdf", "abb_irb6600/irb6600.urdf"}) {
    SCOPED_TRACE(name);
    const auto urdf = std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets" / "robots" / name;
    const CollisionChecker checker(RobotModel::from_urdf_file(urdf, test::mount_on("tool0")), {},
                                   {});
    EXPECT_GT(checker.self_collision_pairs().size(), 10u);
    EXPECT_FALSE(checker.check(VectorXd::Zero(6)).collision);
    VectorXd folded = VectorXd::Zero(6);
    folded << 0.5, 0.8, 0.9, 0.3, 1.0, 0.2;
    const auto motion = checker.check_motion(VectorXd::Zero(6), folded);
    EXPECT_FALSE(motion.collision) << motion.contact.first << " / " << motion.contact.second;
  }
}

TEST(CollisionChecker, SharedRobotsLoadAndCheck) {
  const auto robots = test::shared_robots();
  if (robots.empty()) GTEST_SKIP() << "../shared/data is absent";
  for (const auto& r : robots) {
    SCOPED_TRACE(r.name);
    const auto robot =
        RobotModel::from_urdf_file(r.urdf, test::mount_on(r.sensor_link), r.packages);
    CollisionChecker::Options options;
    // The IRB 6600's balancer: the piston is pinned to link_1 and slides in the cylinder.
    if (r.name == "irb6600") {
      options.allowed_pairs = {{"link_1", "link_piston"}, {"link_cylinder", "link_piston"}};
    }
    // A crate around where the tool is at q_reach; a floor well below.
    VectorXd q_reach(6);
    q_reach << 0.3, 0.4, 0.2, 0.0, 0.3, 0.0;
    const Vector3d tool = robot.sensor_pose(q_reach).translation();
    Environment env;
    env.meshes.push_back({"floor", geometry::make_box({-4, -4, -1.5}, {4, 4, -1.2})});
    env.meshes.push_back({"crate", geometry::make_box(tool - Vector3d::Constant(0.1),
                                                      tool + Vector3d::Constant(0.1))});
    const CollisionChecker checker(robot, env, options);
    const VectorXd home = VectorXd::Zero(6);
    const auto contact = checker.check(home);
    EXPECT_FALSE(contact.collision) << contact.first << " / " << contact.second;
    const auto reach = checker.check(q_reach);
    EXPECT_TRUE(reach.collision);
    EXPECT_EQ(reach.second, "env:crate");
    EXPECT_TRUE(checker.check_motion(home, q_reach).collision);
    EXPECT_GT(checker.clearance(home), 0.0);
  }
}

// Motions per scene of the zero-missed-collisions oracle: `release` in a Release build (about
// 13 s in all on one core), a tenth of it under the sanitizers (CI runs this suite under ASan +
// UBSan and, for CollisionChecker.*, under TSan, several times slower), or
// SIGHTLINE_ORACLE_MOTIONS=N for N per scene (10,000 is the issue's figure; the benchmark's
// BM_MissedCollisions runs that many).
std::size_t oracle_motions(std::size_t release) {
  if (const char* env = std::getenv("SIGHTLINE_ORACLE_MOTIONS"))
    return std::max<std::size_t>(2, std::strtoul(env, nullptr, 10));
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  return std::max<std::size_t>(10, release / 10);
#else
  return release;
#endif
}

struct OracleCount {
  std::size_t motions = 0, dense_hits = 0, field_hits = 0, missed = 0, no_fcl = 0;
};

// The zero-missed-collisions oracle on motions: dense exact sampling (no point of any link moves
// more than 1 cm between two states, each checked by FCL) against `field`'s motion check.
OracleCount run_oracle(const test::CollisionScene& scene, const CollisionChecker& fcl,
                       const CollisionChecker& field, std::size_t motions, unsigned seed) {
  const auto radii = test::link_radii(scene.robot);
  OracleCount c;
  // Half random and through collisions, half grazing a contact.
  auto all = test::free_ended_motions(scene, fcl, motions - motions / 2, seed);
  const auto grazing = test::grazing_motions(scene, fcl, motions / 2, seed + 1000);
  all.insert(all.end(), grazing.begin(), grazing.end());
  for (const auto& [qa, qb] : all) {
    const bool dense = test::dense_collides(fcl, scene.robot, radii, qa, qb, 0.01);
    const auto r = field.check_motion(qa, qb);
    ++c.motions;
    c.dense_hits += dense ? 1 : 0;
    c.field_hits += r.collision ? 1 : 0;
    c.missed += dense && !r.collision ? 1 : 0;
    c.no_fcl += r.fcl_queries == 0 ? 1 : 0;
  }
  return c;
}

// The field + spheres checker against the FCL-only one: the same verdict on every state (the
// spheres and the field only ever skip FCL when it would find nothing), and the zero-missed-
// collisions oracle on motions (the benchmark's BM_MissedCollisions runs 10,000 per scene).
void expect_field_matches_exact(const test::CollisionScene& scene, std::size_t motions, int states,
                                unsigned seed) {
  SCOPED_TRACE(scene.name);
  const CollisionChecker fcl(scene.robot, scene.env, {.method = CollisionMethod::fcl});
  const CollisionChecker field(scene.robot, scene.env, {});
  ASSERT_NE(field.field(), nullptr);
  ASSERT_EQ(fcl.field(), nullptr);
  std::mt19937 rng(seed);
  int colliding_states = 0;
  for (int i = 0; i < states; ++i) {
    const VectorXd q = test::random_configuration(scene.robot, rng);
    const bool hit = fcl.check(q).collision;
    colliding_states += hit ? 1 : 0;
    ASSERT_EQ(field.check(q).collision, hit) << q.transpose();
  }
  EXPECT_GT(colliding_states, states / 20);
  EXPECT_LT(colliding_states, states - states / 20);
  const auto c = run_oracle(scene, fcl, field, motions, seed + 1);
  EXPECT_EQ(c.missed, 0u);
  EXPECT_GT(c.dense_hits, motions / 5);  // the oracle has collisions to find
  // Conservative, not paranoid: the field checker reports few collisions the oracle did not see.
  EXPECT_LE(c.field_hits, c.dense_hits + motions / 20);
}

TEST(CollisionChecker, FieldCheckerMatchesExactCheckingInTheWorkcell) {
  expect_field_matches_exact(test::exp3_workcell(), oracle_motions(2000), 1000, 31);
}

TEST(CollisionChecker, FieldCheckerMatchesExactCheckingInAnOctree) {
  expect_field_matches_exact(test::exp3_octree(), oracle_motions(50), 200, 41);
}

TEST(CollisionChecker, FieldCheckerMatchesExactCheckingAroundTheCarBody) {
  expect_field_matches_exact(test::exp1_car_body(), oracle_motions(250), 1000, 51);
}

// The oracle can fail: spheres of half their radius and moved 5 cm along their link's x axis,
// passed off as the robot's own (same fingerprint), leave parts of the links uncovered, and the
// checker then passes motions that collide: observed 12 of these 200 missed (25 with zero radii,
// 43 moved by 10 cm). Zero radii without the shift are not caught (0 missed): the field's bound,
// up to 4 h = 7 cm loose near obstacles, still sends those contacts to FCL.
TEST(CollisionChecker, TheOracleCatchesSpheresThatDoNotCover) {
  const auto scene = test::exp3_workcell();
  const CollisionChecker fcl(scene.robot, scene.env, {.method = CollisionMethod::fcl});
  const CollisionChecker honest(scene.robot, scene.env, {});
  auto wrong_spheres = std::make_shared<SphereModel>(*honest.sphere_model());
  for (auto& link : wrong_spheres->links) {
    for (auto& sphere : link.spheres) {
      sphere.radius *= 0.5;
      sphere.p_LC.x() += 0.05;
    }
  }
  const CollisionChecker wrong(scene.robot, scene.env, {.sphere_model = wrong_spheres});
  ASSERT_EQ(wrong.sphere_model().get(), wrong_spheres.get());  // used: the fingerprint matches
  EXPECT_GT(run_oracle(scene, fcl, wrong, 200, 61).missed, 0u);
  EXPECT_EQ(run_oracle(scene, fcl, honest, 200, 61).missed, 0u);
}

TEST(CollisionChecker, FieldCheckerCatchesTheThinPostAndSelfCollisions) {
  // The 1 cm post is a self-collision pair: sphere-sphere gaps first, FCL near contact.
  const CollisionChecker checker(sweep_robot(), {}, {.method = CollisionMethod::field});
  EXPECT_TRUE(checker.check_motion(q2(0, -1.0), q2(0, 1.0)).collision);
  EXPECT_FALSE(checker.check_motion(q2(0, 0.5), q2(0, 2.5)).collision);
  // A post as an environment obstacle at x = -0.3 (the arm's angle j1 + j2 = pi): the field
  // finds it.
  Environment env;
  env.meshes.push_back({"post", geometry::make_box({-0.305, -0.005, 0.0}, {-0.295, 0.005, 0.6})});
  const double half = std::numbers::pi / 2;
  for (const auto method : {CollisionMethod::fcl, CollisionMethod::field}) {
    const CollisionChecker post(sweep_robot(), env,
                                {.allowed_pairs = {{"link_2", "base_link"}}, .method = method});
    const auto through = post.check_motion(q2(half, half - 1.0), q2(half, half + 1.0));
    EXPECT_TRUE(through.collision);
    EXPECT_EQ(through.contact.second, "env:post");
    EXPECT_FALSE(post.check_motion(q2(half, 0.5 - half), q2(half, 2.5 - half)).collision);
  }
}

TEST(CollisionChecker, AGivenFieldIsUsedOnlyWhenItsFingerprintMatches) {
  auto scene = test::exp3_workcell();
  const CollisionChecker first(scene.robot, scene.env, {});
  EXPECT_FALSE(first.field_reused());
  scene.env.field = first.field();
  const CollisionChecker again(scene.robot, scene.env, {});
  EXPECT_TRUE(again.field_reused());
  EXPECT_EQ(again.field().get(), first.field().get());
  // Other options or a moved obstacle: the given field is stale and a new one is built.
  const CollisionChecker coarser(scene.robot, scene.env, {.field = {.resolution = 0.04}});
  EXPECT_FALSE(coarser.field_reused());
  scene.env.meshes[0].mesh.vertices[0].x() += 0.01;
  const CollisionChecker moved(scene.robot, scene.env, {});
  EXPECT_FALSE(moved.field_reused());
  EXPECT_NE(moved.field()->fingerprint(), first.field()->fingerprint());
  // Bad field options are refused with the option named.
  EXPECT_THROWS_MESSAGE(CollisionChecker(scene.robot, scene.env, {.field = {.resolution = 0}}),
                        InputError, "resolution");
}

}  // namespace
}  // namespace sightline::planning
