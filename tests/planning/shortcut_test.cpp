#include "sightline/planning/shortcut.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "../support/expect_throws.hpp"
#include "../support/robots.hpp"
#include "occluded_target_test.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/planning/query.hpp"

namespace sightline::planning {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;

// A gantry camera (a 5 cm ball) on a 150-node roadmap under two slabs that shadow parts of its
// workspace from the target at (0, 0, 2.2), with a post and a crate in the way: many queries
// have shortcuts that lose sight or collide, and many that do not.
class ShortcutTest : public test::OccludedTargetTest {
 protected:
  ShortcutTest()
      : OccludedTargetTest({{"a", geometry::make_box({-1.0, -0.2, 1.15}, {-0.6, 0.2, 1.25})},
                            {"b", geometry::make_box({0.6, 0.3, 1.15}, {1.0, 0.7, 1.25})}},
                           {0.0, 0.0, 2.2}),
        robot_(test::gantry_robot(
            {.xy_range = 2.0, .z_lower = -0.5, .z_upper = 0.8, .camera_ball = 0.05})) {
    environment_.meshes = {{"post", geometry::make_box({-0.1, -1.1, -0.5}, {0.1, -0.9, 0.8})},
                           {"crate", geometry::make_box({0.4, -0.3, -0.5}, {0.9, 0.3, 0.3})}};
    checker_.emplace(robot_, environment_, CollisionChecker::Options{});
    RoadmapBuildOptions options;
    options.parameters.nodes = 150;
    options.parameters.k = 6;
    options.parameters.metric = NeighbourMetric::joint_space;
    options.parameters.seed = 3;
    roadmap_ = build_roadmap(robot_, *checker_, environment_, {}, options).roadmap;
    weights_ = weigh_edges(roadmap_, robot_, target(), {});
  }

  // Dense exact sampling of the straight motion: every configuration at joint steps of 2 mm
  // (the ball is 5 cm) checked exactly.
  bool densely_free(const VectorXd& qa, const VectorXd& qb) const {
    const VectorXd b = robot_.nearest_equivalent(qa, qb);
    const auto steps = static_cast<int>(std::ceil((b - qa).cwiseAbs().maxCoeff() / 0.002)) + 1;
    for (int i = 0; i <= steps; ++i) {
      const double tau = static_cast<double>(i) / steps;
      if (checker_->check((1 - tau) * qa + tau * b).collision) return false;
    }
    return true;
  }

  // Everything a shortened path must satisfy against the path it came from.
  void expect_valid_shortcut(const PlannedPath& before, const ShortcutResult& r,
                             double psi_bound) const {
    const PlannedPath& after = r.path;
    ASSERT_EQ(after.nodes.size(), after.motions.size() + 1);
    EXPECT_EQ(after.status, before.status);
    EXPECT_EQ(after.nodes.front(), before.nodes.front());
    EXPECT_EQ(after.nodes.back(), before.nodes.back());
    // A subsequence of the nodes, in order.
    std::size_t k = 0;
    for (std::uint32_t n : before.nodes) {
      if (k < after.nodes.size() && after.nodes[k] == n) ++k;
    }
    EXPECT_EQ(k, after.nodes.size()) << "the shortened path's nodes are not a subsequence";
    EXPECT_LE(after.w_occ, before.w_occ);
    EXPECT_LE(after.psi, psi_bound);
    EXPECT_LE(r.stats.joint_length_after, r.stats.joint_length_before + 1e-12);
    EXPECT_EQ(r.stats.joint_length_after, path_joint_length(roadmap_, robot_, after));
    double w_occ = 0.0;
    for (const auto& m : after.motions) w_occ += m.w_occ;
    EXPECT_EQ(after.w_occ, w_occ);
    EXPECT_EQ(after.psi, longest_loss(after.motions));
    // Every motion is what evaluate_motion says of it, and every new one is free.
    for (std::size_t i = 0; i + 1 < after.nodes.size(); ++i) {
      const VectorXd& qa = roadmap_.nodes()[after.nodes[i]].q;
      const VectorXd qb = robot_.nearest_equivalent(qa, roadmap_.nodes()[after.nodes[i + 1]].q);
      const auto at = std::find(before.nodes.begin(), before.nodes.end(), after.nodes[i]);
      const bool old_step = at + 1 < before.nodes.end() && *(at + 1) == after.nodes[i + 1];
      if (old_step) continue;
      EXPECT_TRUE(densely_free(qa, qb))
          << "shortcut " << after.nodes[i] << " -> " << after.nodes[i + 1] << " collides";
      EXPECT_EQ(after.motions[i].w_occ, evaluate_motion(robot_, target(), qa, qb, {}).w_occ);
    }
  }

  RobotModel robot_;
  Environment environment_;
  std::optional<CollisionChecker> checker_;
  Roadmap roadmap_;
  std::vector<MotionVisibility> weights_;
};

// Every query of a run of 40 random node pairs, answered by each planner: w_occ never grows,
// psi stays within its bound, no new motion collides, and the paths get shorter.
TEST_F(ShortcutTest, NeverLosesMoreSightNeverCollidesOverEveryQuery) {
  std::mt19937 rng(9);
  std::uniform_int_distribution<std::uint32_t> node(
      0, static_cast<std::uint32_t>(roadmap_.nodes().size() - 1));
  ShortcutStats total;
  std::size_t paths = 0, shortened = 0;
  for (int q = 0; q < 40; ++q) {
    const std::uint32_t s = node(rng), g = node(rng);
    SCOPED_TRACE(std::to_string(s) + " -> " + std::to_string(g));
    for (const Planner planner :
         {Planner::static_visibility, Planner::shortest_path, Planner::dynamic_visibility}) {
      SCOPED_TRACE(std::string(to_string(planner)));
      PlanQueryOptions options;
      options.planner = planner;
      options.psi_max = 0.05;
      options.iterations = 8;
      options.shortcut.enabled = false;
      const auto plain =
          answer_query(roadmap_, robot_, *checker_, target(), {s, g}, &weights_, options);
      if (plain.path.status == PlanStatus::no_path) continue;
      ++paths;
      options.shortcut.enabled = true;
      const auto with =
          answer_query(roadmap_, robot_, *checker_, target(), {s, g}, &weights_, options);
      ShortcutOptions direct;
      direct.motion = options.weigh.motion;
      direct.psi_max =
          planner == Planner::dynamic_visibility ? 0.05 : std::numeric_limits<double>::infinity();
      const auto r = shortcut_path(roadmap_, robot_, *checker_, target(), plain.path, direct);
      EXPECT_EQ(with.path.nodes, r.path.nodes) << "answer_query shortcuts as shortcut_path does";
      EXPECT_EQ(with.path.w_occ, r.path.w_occ);
      const double bound =
          planner == Planner::dynamic_visibility ? std::max(0.05, plain.path.psi) : plain.path.psi;
      expect_valid_shortcut(plain.path, r, bound);
      if (planner == Planner::dynamic_visibility && plain.path.status == PlanStatus::success) {
        EXPECT_LE(r.path.psi, 0.05);
      }
      // A node pair drawn again is not evaluated again: at most one evaluation per pair of the
      // path's nodes that are not neighbours, far fewer than the attempts on short paths.
      const std::size_t n = plain.path.nodes.size();
      EXPECT_LE(r.stats.evaluated_motions, n < 3 ? 0 : (n - 1) * (n - 2) / 2);
      if (r.stats.accepted > 0) ++shortened;
      total.accepted += r.stats.accepted;
      total.rejected_collision += r.stats.rejected_collision;
      total.rejected_visibility += r.stats.rejected_visibility;
      total.joint_length_before += r.stats.joint_length_before;
      total.joint_length_after += r.stats.joint_length_after;
    }
  }
  EXPECT_GT(paths, 100u);
  // The checks above must have been exercised both ways.
  EXPECT_GT(shortened, paths / 3);
  EXPECT_GT(total.rejected_collision, 0u) << "no shortcut was refused for a collision";
  EXPECT_GT(total.rejected_visibility, 0u) << "no shortcut was refused for visibility";
  EXPECT_LT(total.joint_length_after, 0.95 * total.joint_length_before);
}

TEST_F(ShortcutTest, DeterministicOffIsIdentityAndBadPathsAreRefused) {
  const auto plain = static_plan(roadmap_, weights_, 4, 90, PathCriterion::weight);
  ASSERT_EQ(plain.status, PlanStatus::success);
  ASSERT_GE(plain.nodes.size(), 3u);
  const auto one = shortcut_path(roadmap_, robot_, *checker_, target(), plain, {});
  const auto two = shortcut_path(roadmap_, robot_, *checker_, target(), plain, {});
  EXPECT_EQ(one.path.nodes, two.path.nodes);
  EXPECT_EQ(one.path.w_occ, two.path.w_occ);
  EXPECT_EQ(one.stats.attempts, two.stats.attempts);

  ShortcutOptions off;
  off.enabled = false;
  const auto same = shortcut_path(roadmap_, robot_, *checker_, target(), plain, off);
  EXPECT_EQ(same.path.nodes, plain.nodes);
  EXPECT_EQ(same.path.w_occ, plain.w_occ);
  EXPECT_EQ(same.stats.accepted, 0u);

  PlannedPath broken = plain;
  broken.motions.pop_back();
  EXPECT_THROWS_MESSAGE((void)shortcut_path(roadmap_, robot_, *checker_, target(), broken, {}),
                        InputError, "one motion per step");
  broken = plain;
  broken.nodes.back() = 1000;
  EXPECT_THROWS_MESSAGE((void)shortcut_path(roadmap_, robot_, *checker_, target(), broken, {}),
                        InputError, "path node 1000 is not among the roadmap's 150 nodes");
}

}  // namespace
}  // namespace sightline::planning
