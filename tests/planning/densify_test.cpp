#include "sightline/planning/densify.hpp"

#include <gtest/gtest.h>

#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "../support/collision_scenes.hpp"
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

// A gantry camera (looking up at the target 2.2 m above the floor) under a long narrow slab
// whose shadow on the camera's plane is about 1.2 m long and 0.2 m wide; a thin wall (an
// obstacle, not an occluder) beside it on one side:
//
//        y ^     [ wall beside the shadow ]
//          |  s . . . =========== . . . g      s, g: the roadmap's only nodes, both in sight
//          |          (shadow)                 s-g: 1.2 m out of sight, psi_max 5 cm
//          +-------------------------------> x
class DensifyTest : public test::OccludedTargetTest {
 protected:
  DensifyTest()
      : OccludedTargetTest({{"slab", geometry::make_box({-0.3, -0.05, 1.15}, {0.3, 0.05, 1.25})}},
                           {0.0, 0.0, 2.2}),
        robot_(test::gantry_robot(
            {.xy_range = 1.2, .z_lower = 0.0, .z_upper = 0.4, .camera_ball = 0.05})),
        wall_(geometry::make_box({-0.7, 0.12, -0.5}, {0.7, 0.14, 1.0})),
        checker_(robot_, environment(), {}) {}

  [[nodiscard]] Environment environment() const {
    Environment env;
    env.meshes.push_back({"wall", wall_});
    return env;
  }

  // The two-node roadmap s - g (k = 4, joint-space neighbours).
  [[nodiscard]] Roadmap two_nodes() const {
    RoadmapParameters p;
    p.k = 4;
    p.metric = NeighbourMetric::joint_space;
    std::vector<RoadmapNode> nodes;
    for (const Vector3d& q : {Vector3d(-0.85, 0.0, 0.2), Vector3d(0.85, 0.0, 0.2)})
      nodes.push_back({q, robot_.sensor_pose(q)});
    std::vector<RoadmapEdge> edges{{0, 1, robot_.joint_distance(nodes[0].q, nodes[1].q)}};
    return Roadmap(p, roadmap_provenance(robot_, environment()), std::move(nodes),
                   std::move(edges));
  }

  // Every motion of the path: collision-free by dense exact sampling (1 cm), its visibility
  // recomputed by the adaptive evaluator equal to the path's, psi within psi_max, and psi by
  // the dense line-of-sight oracle within psi_max plus the evaluators' resolution.
  void expect_valid(const Roadmap& r, const PlannedPath& path, double psi_max) {
    ASSERT_EQ(path.motions.size() + 1, path.nodes.size());
    const auto radii = test::link_radii(robot_);
    std::vector<MotionVisibility> adaptive, dense;
    for (std::size_t i = 0; i + 1 < path.nodes.size(); ++i) {
      const VectorXd& qa = r.nodes()[path.nodes[i]].q;
      const VectorXd qb = robot_.nearest_equivalent(qa, r.nodes()[path.nodes[i + 1]].q);
      EXPECT_FALSE(test::dense_collides(checker_, robot_, radii, qa, qb, 0.01)) << "step " << i;
      EXPECT_FALSE(checker_.check(qa).collision);
      adaptive.push_back(evaluate_motion(robot_, target(), qa, qb, {}));
      dense.push_back(evaluate_motion(robot_, target(), qa, qb,
                                      {.evaluator = MotionVisibilityOptions::Evaluator::dense}));
    }
    EXPECT_EQ(longest_loss(adaptive), path.psi);
    EXPECT_LE(path.psi, psi_max);
    EXPECT_LE(longest_loss(dense), psi_max + 0.01);
  }

  RobotModel robot_;
  geometry::TriangleMesh wall_;
  CollisionChecker checker_;
};

TEST_F(DensifyTest, MakesAnInfeasibleQueryFeasible) {
  ASSERT_TRUE(checker_.check(Vector3d(0.0, 0.15, 0.2)).collision);  // the wall is an obstacle
  const Roadmap r = two_nodes();
  PlanQueryOptions options;
  options.planner = Planner::constrained;
  options.psi_max = 0.05;
  options.shortcut.enabled = false;
  const auto plain =
      answer_query(r, robot_, checker_, target(), PlanQuery{0u, 1u}, nullptr, options);
  ASSERT_EQ(plain.path.status, PlanStatus::infeasible);
  EXPECT_EQ(plain.densify.added_nodes, 0u);

  options.densify.budget = 40;
  const auto dense =
      answer_query(r, robot_, checker_, target(), PlanQuery{0u, 1u}, nullptr, options);
  const Roadmap& grown = dense.connected.roadmap;
  std::cout << "[ densify ] " << dense.densify.added_nodes << " nodes, "
            << dense.densify.added_edges << " edges, " << dense.densify.rounds << " rounds, "
            << dense.densify.samples << " samples (" << dense.densify.rejected_unseen << " unseen, "
            << dense.densify.rejected_collision << " colliding); path of "
            << dense.path.nodes.size() << " nodes, psi " << dense.path.psi << " m\n";
  ASSERT_EQ(dense.path.status, PlanStatus::success);
  EXPECT_GT(dense.densify.added_nodes, 0u);
  EXPECT_LE(dense.densify.added_nodes, 40u);
  EXPECT_GT(dense.densify.rejected_unseen, 0u);     // the shadow was sampled and refused
  EXPECT_GT(dense.densify.rejected_collision, 0u);  // so was the wall
  ASSERT_EQ(grown.nodes().size(), r.nodes().size() + dense.densify.added_nodes);
  EXPECT_EQ(grown.edges().size(), r.edges().size() + dense.densify.added_edges);
  // The roadmap's own nodes and edges first, unchanged.
  for (std::size_t i = 0; i < r.nodes().size(); ++i) EXPECT_EQ(grown.nodes()[i].q, r.nodes()[i].q);
  EXPECT_EQ(grown.edges()[0].a, r.edges()[0].a);
  EXPECT_EQ(grown.edges()[0].b, r.edges()[0].b);
  EXPECT_EQ(dense.path.nodes.front(), 0u);
  EXPECT_EQ(dense.path.nodes.back(), 1u);
  expect_valid(grown, dense.path, 0.05);
  // Every added node collision-free and seeing the target.
  const geometry::CameraFrustum frustum(robot_.mount().field_of_view);
  for (std::size_t i = r.nodes().size(); i < grown.nodes().size(); ++i) {
    const auto& node = grown.nodes()[i];
    EXPECT_FALSE(checker_.check(node.q).collision);
    EXPECT_TRUE(boundary_.visible(node.X_WS.translation(), 0));
    EXPECT_TRUE(frustum.contains(node.X_WS.inverse() * target_));
    EXPECT_FALSE(oracle_.occluded(node.X_WS.translation(), target_));
  }

  // Shortened, still within psi_max and free.
  options.shortcut.enabled = true;
  const auto shortened =
      answer_query(r, robot_, checker_, target(), PlanQuery{0u, 1u}, nullptr, options);
  ASSERT_EQ(shortened.path.status, PlanStatus::success);
  expect_valid(shortened.connected.roadmap, shortened.path, 0.05);

  // Algorithm 7 on the same densified roadmap search.
  options.planner = Planner::dynamic_visibility;
  options.iterations = 50;
  const auto dynamic =
      answer_query(r, robot_, checker_, target(), PlanQuery{0u, 1u}, nullptr, options);
  std::cout << "[ densify ] dynamic: " << to_string(dynamic.path.status) << " after "
            << dynamic.densify.added_nodes << " nodes\n";
  EXPECT_GT(dynamic.densify.added_nodes, 0u);
  if (dynamic.path.status == PlanStatus::success)
    expect_valid(dynamic.connected.roadmap, dynamic.path, 0.05);
}

WeighOptions threads(std::size_t count) {
  WeighOptions o;
  o.threads = count;
  return o;
}

TEST_F(DensifyTest, IsDeterministicForOneAndTwoThreads) {
  const Roadmap r = two_nodes();
  const auto weights1 = weigh_edges(r, robot_, target(), threads(1));
  const auto weights2 = weigh_edges(r, robot_, target(), threads(2));
  PlanQueryOptions options;
  options.planner = Planner::constrained;
  options.psi_max = 0.05;
  options.densify.budget = 40;
  options.all_weights = true;
  options.weigh.threads = 1;
  const auto one =
      answer_query(r, robot_, checker_, target(), PlanQuery{0u, 1u}, &weights1, options);
  options.weigh.threads = 2;
  const auto two =
      answer_query(r, robot_, checker_, target(), PlanQuery{0u, 1u}, &weights2, options);
  EXPECT_EQ(one.path.status, PlanStatus::success);
  EXPECT_EQ(one.path.nodes, two.path.nodes);
  EXPECT_EQ(one.path.weight, two.path.weight);
  EXPECT_TRUE(one.connected.roadmap == two.connected.roadmap);
  EXPECT_EQ(one.densify.samples, two.densify.samples);
  // The weights of the grown roadmap: every edge's, equal to weighing it from scratch.
  ASSERT_EQ(one.weights.size(), one.connected.roadmap.edges().size());
  const auto fresh = weigh_edges(one.connected.roadmap, robot_, target(), threads(2));
  for (std::size_t e = 0; e < fresh.size(); ++e) {
    EXPECT_EQ(one.weights[e].weight, fresh[e].weight) << "edge " << e;
    EXPECT_EQ(two.weights[e].weight, fresh[e].weight) << "edge " << e;
  }
  // Another seed, another roadmap (the seed is used).
  options.densify.seed = 2;
  const auto other =
      answer_query(r, robot_, checker_, target(), PlanQuery{0u, 1u}, &weights1, options);
  EXPECT_FALSE(other.connected.roadmap == one.connected.roadmap);
}

TEST_F(DensifyTest, RefusesBadOptions) {
  const Roadmap r = two_nodes();
  EdgeVisibilityCache cache(r, robot_, target(), {});
  PlannedPath failed;
  failed.status = PlanStatus::infeasible;
  const RoadmapPlanner planner = [](const Roadmap&, EdgeVisibilityCache&, std::uint32_t,
                                    std::uint32_t) { return PlannedPath{}; };
  EXPECT_THROWS_MESSAGE((void)densify_query(r, robot_, checker_, target(), cache, 0, 7, failed,
                                            planner, {}, {.budget = 4}),
                        InputError, "goal node 7");
  EXPECT_THROWS_MESSAGE((void)densify_query(r, robot_, checker_, target(), cache, 0, 1, failed,
                                            planner, {}, {.budget = 4, .radius = 0.0}),
                        InputError, "radius");
  // Budget 0 or an acceptable answer: nothing added, the answer as it was.
  const auto off =
      densify_query(r, robot_, checker_, target(), cache, 0, 1, failed, planner, {}, {.budget = 0});
  EXPECT_FALSE(off.roadmap);
  EXPECT_EQ(off.path.status, PlanStatus::infeasible);
}

// The layered cache: the base roadmap's edges from the base (evaluated there once), the new
// ones by its own evaluator.
TEST(LayeredEdgeCache, LooksUpBaseEdgesInTheBase) {
  std::vector<int> base_calls(3, 0), own_calls(5, 0);
  EdgeVisibilityCache base([&](std::uint32_t e) {
    ++base_calls.at(e);
    MotionVisibility m;
    m.weight = static_cast<double>(e);
    return m;
  });
  EdgeVisibilityCache layered(base, 3, [&](std::uint32_t e) {
    ++own_calls.at(e);
    MotionVisibility m;
    m.weight = 10.0 + static_cast<double>(e);
    return m;
  });
  EXPECT_EQ(base.get(1).weight, 1.0);
  EXPECT_TRUE(layered.contains(1));
  EXPECT_FALSE(layered.contains(0));
  for (std::uint32_t e = 0; e < 5; ++e) EXPECT_EQ(layered.get(e).weight, e < 3 ? e : 10.0 + e);
  EXPECT_EQ(layered.get(4).weight, 14.0);
  EXPECT_EQ(base_calls, (std::vector<int>{1, 1, 1}));
  EXPECT_EQ(own_calls, (std::vector<int>{0, 0, 0, 1, 1}));
  EXPECT_EQ(layered.evaluations(), 5u);
  EXPECT_TRUE(base.contains(0));
  EXPECT_FALSE(base.contains(3));
}

// Densification never loses a feasible answer, nor makes an optimum costlier: on a sampled
// roadmap under two slabs, every query answered with a loss bound of 0 (so every answer that
// loses any sight is densified), against the same query undensified.
using DensifySceneTest = test::TwoSlabGantryTest;

TEST_F(DensifySceneTest, NeverMakesAFeasibleQueryInfeasible) {
  const auto n = static_cast<std::uint32_t>(roadmap_.nodes().size());
  std::size_t feasible = 0, densified = 0, improved = 0, rescued = 0;
  for (double psi_max : {0.0, 0.02, 0.05}) {
    for (std::uint32_t s = 0; s < n; s += 3) {
      for (std::uint32_t g = 1; g < n; g += 4) {
        if (s == g) continue;
        SCOPED_TRACE(std::to_string(s) + " -> " + std::to_string(g) + ", psi_max " +
                     std::to_string(psi_max));
        PlanQueryOptions options;
        options.planner = Planner::constrained;
        options.psi_max = psi_max;
        options.shortcut.enabled = false;
        const auto plain =
            answer_query(roadmap_, robot_, checker_, target(), PlanQuery{s, g}, nullptr, options);
        options.densify = {.budget = 8, .loss_bound = 0.0};
        const auto dense =
            answer_query(roadmap_, robot_, checker_, target(), PlanQuery{s, g}, nullptr, options);
        if (dense.densify.added_nodes > 0) ++densified;
        if (plain.path.status == PlanStatus::success) {
          ++feasible;
          ASSERT_EQ(dense.path.status, PlanStatus::success);
          EXPECT_LE(dense.path.weight, plain.path.weight * (1.0 + 1e-12));
          if (dense.path.weight < plain.path.weight) ++improved;
        } else if (dense.path.status == PlanStatus::success) {
          ++rescued;
        }
        if (dense.path.status == PlanStatus::success) {
          EXPECT_LE(dense.path.psi, psi_max);
          EXPECT_EQ(dense.path.nodes.front(), s);
          EXPECT_EQ(dense.path.nodes.back(), g);
        }
      }
    }
  }
  std::cout << "[ densify ] " << feasible << " feasible queries, " << densified << " densified, "
            << improved << " cheaper after it, " << rescued << " infeasible ones made feasible\n";
  EXPECT_GT(feasible, 10u);
  EXPECT_GT(densified, 10u);
}

}  // namespace
}  // namespace sightline::planning
