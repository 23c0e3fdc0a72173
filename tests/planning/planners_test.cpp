#include "sightline/planning/planners.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "../support/expect_throws.hpp"
#include "../support/robots.hpp"
#include "occluded_target_test.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::planning {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;

// A 4 x 4 grid of camera positions at z = 0.2 under a slab whose shadow there covers
// |x|, |y| < 0.4 (target at (0, 0, 2)); each node joined to its 4 nearest.
//
//   y  o  o  o  o      o: node; the four middle nodes lie in the shadow
//      o  #  #  o
//      o  #  #  o
//      o  o  o  o  x
class PlannerTest : public test::OccludedTargetTest {
 protected:
  PlannerTest()
      : OccludedTargetTest({{"slab", geometry::make_box({-0.2, -0.2, 0.9}, {0.2, 0.2, 1.1})}},
                           {0.0, 0.0, 2.0}),
        robot_(test::gantry_robot()),
        checker_(robot_, {}, {}) {
    RoadmapBuildOptions options;
    for (double x : {-0.9, -0.3, 0.3, 0.9}) {
      for (double y : {-0.9, -0.3, 0.3, 0.9}) options.required.push_back(Vector3d(x, y, 0.2));
    }
    options.parameters.nodes = options.required.size();
    options.parameters.k = 4;
    roadmap_ = build_roadmap(robot_, checker_, {}, {}, options).roadmap;
  }
  static std::uint32_t node(int i, int j) { return static_cast<std::uint32_t>(4 * i + j); }

  RobotModel robot_;
  CollisionChecker checker_;
  Roadmap roadmap_;
};

// Every simple path from start to goal, by depth-first search.
void all_paths(const Roadmap& r, std::uint32_t u, std::uint32_t goal,
               std::vector<std::uint32_t>& edges, std::vector<bool>& seen,
               const std::function<void(const std::vector<std::uint32_t>&)>& visit) {
  if (u == goal) {
    visit(edges);
    return;
  }
  seen[u] = true;
  for (std::uint32_t e : r.adjacency()[u]) {
    const std::uint32_t v = r.edges()[e].a == u ? r.edges()[e].b : r.edges()[e].a;
    if (seen[v]) continue;
    edges.push_back(e);
    all_paths(r, v, goal, edges, seen, visit);
    edges.pop_back();
  }
  seen[u] = false;
}

TEST_F(PlannerTest, StaticPathHasTheMinimumWeightOfAllPaths) {
  const auto weights = weigh_edges(roadmap_, robot_, target(), {});
  for (const auto& [start, goal] :
       {std::pair{node(0, 0), node(3, 3)}, std::pair{node(0, 1), node(3, 2)},
        std::pair{node(1, 0), node(2, 3)}}) {
    double brute = std::numeric_limits<double>::infinity();
    double brute_length = std::numeric_limits<double>::infinity();
    std::vector<std::uint32_t> edges;
    std::vector<bool> seen(roadmap_.nodes().size(), false);
    all_paths(roadmap_, start, goal, edges, seen, [&](const std::vector<std::uint32_t>& path) {
      double w = 0.0, l = 0.0;
      for (std::uint32_t e : path) {
        w += weights[e].weight;
        l += roadmap_.edges()[e].joint_length;
      }
      brute = std::min(brute, w);
      brute_length = std::min(brute_length, l);
    });
    const auto aware = static_plan(roadmap_, weights, start, goal, PathCriterion::weight);
    const auto shortest = static_plan(roadmap_, weights, start, goal, PathCriterion::joint_length);
    ASSERT_EQ(aware.status, PlanStatus::success);
    EXPECT_NEAR(aware.weight, brute, 1e-9);
    EXPECT_NEAR(shortest.w_dist, brute_length, 1e-9);
    EXPECT_EQ(aware.nodes.front(), start);
    EXPECT_EQ(aware.nodes.back(), goal);
    // The occluded length is never worse than the shortest path's by more than lambda allows.
    const double lambda = 0.99;
    EXPECT_LE(aware.w_occ - shortest.w_occ,
              (1 - lambda) / lambda * (shortest.w_dist - aware.w_dist) + 1e-9);
  }
  // Around the shadow, not through it.
  const auto around = static_plan(roadmap_, weights, node(0, 1), node(3, 2), PathCriterion::weight);
  EXPECT_NEAR(around.w_occ, 0.0, 1e-9);
  EXPECT_NEAR(around.psi, 0.0, 1e-9);
}

TEST_F(PlannerTest, PathTreesAnswerLikeDijkstra) {
  const auto weights = weigh_edges(roadmap_, robot_, target(), {});
  for (const auto criterion : {PathCriterion::weight, PathCriterion::joint_length}) {
    for (std::uint32_t source : {node(0, 0), node(1, 2), node(3, 1)}) {
      const auto tree = path_tree(roadmap_, weights, source, criterion);
      for (std::uint32_t goal = 0; goal < roadmap_.nodes().size(); ++goal) {
        const auto direct = static_plan(roadmap_, weights, source, goal, criterion);
        const auto answered = static_plan(roadmap_, weights, tree, goal);
        EXPECT_EQ(answered.nodes, direct.nodes);
        EXPECT_EQ(answered.weight, direct.weight);
        EXPECT_EQ(answered.psi, direct.psi);
      }
    }
  }
}

TEST_F(PlannerTest, ParallelWeightingEqualsSerialWeighting) {
  WeighOptions serial, parallel;
  serial.threads = 1;
  parallel.threads = 2;
  const auto one = weigh_edges(roadmap_, robot_, target(), serial);
  const auto two = weigh_edges(roadmap_, robot_, target(), parallel);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t e = 0; e < one.size(); ++e) {
    EXPECT_EQ(one[e].weight, two[e].weight);
    EXPECT_EQ(one[e].crossings.size(), two[e].crossings.size());
    EXPECT_EQ(one[e].longest_loss, two[e].longest_loss);
  }
}

TEST_F(PlannerTest, DynamicPlannerOutcomes) {
  DynamicOptions options;
  options.psi_max = 0.05;
  // Success: a path around the shadow exists; its psi, re-measured by the dense evaluator, is
  // within psi_max.
  const auto ok = dynamic_plan(roadmap_, robot_, target(), node(0, 0), node(3, 3), options);
  ASSERT_EQ(ok.status, PlanStatus::success);
  EXPECT_LE(ok.psi, options.psi_max);
  std::vector<MotionVisibility> dense;
  for (std::size_t i = 0; i + 1 < ok.nodes.size(); ++i) {
    dense.push_back(evaluate_motion(robot_, target(), roadmap_.nodes()[ok.nodes[i]].q,
                                    roadmap_.nodes()[ok.nodes[i + 1]].q,
                                    {.evaluator = MotionVisibilityOptions::Evaluator::dense}));
  }
  EXPECT_LE(longest_loss(dense), options.psi_max + 0.01);
  EXPECT_GT(ok.evaluated_edges, 0u);
  EXPECT_LT(ok.evaluated_edges, roadmap_.edges().size());
  // Starting in the shadow, no path can keep psi at 0: one iteration ends at the limit...
  options.psi_max = 0.0;
  options.iterations = 1;
  const auto limited = dynamic_plan(roadmap_, robot_, target(), node(1, 1), node(3, 3), options);
  EXPECT_EQ(limited.status, PlanStatus::iteration_limit);
  EXPECT_FALSE(limited.nodes.empty());
  EXPECT_EQ(limited.iterations, 1u);
  // ...and with no limit the rejections disconnect start and goal: no candidates left.
  options.iterations = 1000;
  const auto exhausted = dynamic_plan(roadmap_, robot_, target(), node(1, 1), node(3, 3), options);
  EXPECT_EQ(exhausted.status, PlanStatus::no_candidates);
  EXPECT_FALSE(exhausted.nodes.empty());  // the best path seen
  EXPECT_GT(exhausted.iterations, 1u);
}

TEST_F(PlannerTest, DisconnectedAndInvalidQueries) {
  // Two nodes far apart with k = 1 neighbours each under the thesis's rule: two components (the
  // local rule's bridges would join them).
  RoadmapBuildOptions options;
  options.parameters.metric = NeighbourMetric::task_space;
  options.required = {Vector3d(-2, 0, 0.2), Vector3d(-1.9, 0, 0.2), Vector3d(2, 0, 0.2),
                      Vector3d(1.9, 0, 0.2)};
  options.parameters.nodes = 4;
  options.parameters.k = 1;
  const auto split = build_roadmap(robot_, checker_, {}, {}, options).roadmap;
  const auto weights = weigh_edges(split, robot_, target(), {});
  EXPECT_EQ(static_plan(split, weights, 0, 2, PathCriterion::weight).status, PlanStatus::no_path);
  EXPECT_EQ(dynamic_plan(split, robot_, target(), 0, 2, {}).status, PlanStatus::no_path);
  EXPECT_THROWS_MESSAGE((void)static_plan(split, weights, 0, 9, PathCriterion::weight), InputError,
                        "goal node 9");
}

}  // namespace
}  // namespace sightline::planning
