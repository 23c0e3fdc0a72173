#include "sightline/planning/query.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../support/expect_throws.hpp"
#include "../support/robots.hpp"
#include "occluded_target_test.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::planning {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;

// A gantry camera (a 5 cm ball) on a 60-node roadmap at z in [-0.5, 0.8], under two slabs
// that shadow parts of it from the target at (0, 0, 2.2); a post stands in the workspace,
// and a hollow cage around (1.5, 1.5, 0) holds configurations that are free but reach no node.
class QueryTest : public test::OccludedTargetTest {
 protected:
  QueryTest()
      : OccludedTargetTest({{"a", geometry::make_box({-1.0, -0.2, 1.15}, {-0.6, 0.2, 1.25})},
                            {"b", geometry::make_box({0.6, 0.3, 1.15}, {1.0, 0.7, 1.25})}},
                           {0.0, 0.0, 2.2}),
        robot_(test::gantry_robot(
            {.xy_range = 2.0, .z_lower = -0.5, .z_upper = 0.8, .camera_ball = 0.05})) {
    environment_.meshes = {{"post", geometry::make_box({-0.1, -1.1, -0.5}, {0.1, -0.9, 0.8})},
                           {"cage", geometry::make_box({1.3, 1.3, -0.2}, {1.7, 1.7, 0.2})}};
    checker_.emplace(robot_, environment_, CollisionChecker::Options{});
    RoadmapBuildOptions options;
    options.parameters.nodes = 60;
    options.parameters.k = 5;
    options.parameters.metric = NeighbourMetric::joint_space;
    options.parameters.seed = 11;
    roadmap_ = build_roadmap(robot_, *checker_, environment_, {}, options).roadmap;
    weights_ = weigh_edges(roadmap_, robot_, target(), {});
  }
  // A collision-free configuration outside the cage, drawn from `rng`.
  VectorXd free_configuration(std::mt19937& rng) const {
    std::uniform_real_distribution<double> xy(-2.0, 2.0), z(-0.5, 0.8);
    for (;;) {
      const VectorXd q = Vector3d(xy(rng), xy(rng), z(rng));
      if (!checker_->check(q).collision && !in_cage(q)) return q;
    }
  }
  static bool in_cage(const VectorXd& q) {
    return q[0] > 1.2 && q[0] < 1.8 && q[1] > 1.2 && q[1] < 1.8 && std::abs(q[2]) < 0.3;
  }

  // The simple way: check, connect to the k nearest, add as a node (plan_command's old code).
  std::uint32_t connect_simply(Roadmap& roadmap, const QueryEndpoint& e) const {
    if (const auto* node = std::get_if<std::uint32_t>(&e)) return *node;
    const VectorXd& q = std::get<VectorXd>(e);
    const auto connections =
        connect_configuration(roadmap, robot_, *checker_, q, roadmap.parameters().k);
    roadmap = with_node(roadmap, robot_, q, connections);
    return static_cast<std::uint32_t>(roadmap.nodes().size() - 1);
  }

  RobotModel robot_;
  Environment environment_;
  std::optional<CollisionChecker> checker_;
  Roadmap roadmap_;
  std::vector<MotionVisibility> weights_;
};

void expect_same_path(const PlannedPath& a, const PlannedPath& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.nodes, b.nodes);
  ASSERT_EQ(a.motions.size(), b.motions.size());
  EXPECT_EQ(a.w_occ, b.w_occ);
  EXPECT_EQ(a.w_dist, b.w_dist);
  EXPECT_EQ(a.weight, b.weight);
  EXPECT_EQ(a.psi, b.psi);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.evaluated_edges, b.evaluated_edges);
}

TEST_F(QueryTest, NodeEndpointsGiveEachPlannersOwnAnswer) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::uint32_t> node(
      0, static_cast<std::uint32_t>(roadmap_.nodes().size() - 1));
  for (int i = 0; i < 12; ++i) {
    const std::uint32_t s = node(rng), g = node(rng);
    SCOPED_TRACE(std::to_string(s) + " -> " + std::to_string(g));
    const PlanQuery query{s, g};
    PlanQueryOptions options;
    options.planner = Planner::static_visibility;
    options.shortcut.enabled = false;  // the planners' own paths (shortcut_test checks the rest)
    auto a = answer_query(roadmap_, robot_, *checker_, target(), query, &weights_, options);
    EXPECT_FALSE(a.connected.problem);
    EXPECT_TRUE(a.connected.roadmap == roadmap_);
    EXPECT_EQ(a.connected.start, s);
    EXPECT_EQ(a.connected.goal, g);
    expect_same_path(a.path, static_plan(roadmap_, weights_, s, g, PathCriterion::weight));

    options.planner = Planner::shortest_path;
    a = answer_query(roadmap_, robot_, *checker_, target(), query, &weights_, options);
    expect_same_path(a.path, static_plan(roadmap_, weights_, s, g, PathCriterion::joint_length));
    a = answer_query(roadmap_, robot_, *checker_, target(), query, nullptr, options);
    expect_same_path(a.path, shortest_plan(roadmap_, robot_, target(), s, g, {}));

    options.planner = Planner::dynamic_visibility;
    options.psi_max = 0.02;
    options.iterations = 6;
    a = answer_query(roadmap_, robot_, *checker_, target(), query, &weights_, options);
    expect_same_path(a.path, dynamic_plan(roadmap_, robot_, target(), s, g,
                                          {.motion = {}, .psi_max = 0.02, .iterations = 6}));
  }
}

// Configurations are connected as the simple way connects them, and the static planner's
// answer on the connected roadmap equals Dijkstra over weights computed from scratch.
TEST_F(QueryTest, ConfigurationEndpointsConnectAsTheSimpleWayDoes) {
  std::mt19937 rng(17);
  std::size_t configurations = 0, paths = 0;
  for (int i = 0; i < 16; ++i) {
    SCOPED_TRACE("case " + std::to_string(i));
    PlanQuery query;
    // Both, one or neither endpoint a configuration.
    if (i % 4 != 3)
      query.start = free_configuration(rng);
    else
      query.start = std::uint32_t{3};
    if (i % 4 != 2)
      query.goal = free_configuration(rng);
    else
      query.goal = std::uint32_t{40};
    const auto connected = connect_query(roadmap_, robot_, *checker_, query);
    ASSERT_FALSE(connected.problem);
    Roadmap simple = roadmap_;
    const std::uint32_t s = connect_simply(simple, query.start);
    const std::uint32_t g = connect_simply(simple, query.goal);
    EXPECT_TRUE(connected.roadmap == simple);
    EXPECT_EQ(connected.start, s);
    EXPECT_EQ(connected.goal, g);
    configurations += simple.nodes().size() - roadmap_.nodes().size();

    PlanQueryOptions options;
    options.shortcut.enabled = false;
    const auto a = answer_query(roadmap_, robot_, *checker_, target(), query, &weights_, options);
    const auto all = weigh_edges(simple, robot_, target(), {});
    const auto expected = static_plan(simple, all, s, g, PathCriterion::weight);
    EXPECT_EQ(a.path.nodes, expected.nodes);
    EXPECT_EQ(a.path.w_occ, expected.w_occ);
    EXPECT_EQ(a.path.weight, expected.weight);
    EXPECT_EQ(a.path.evaluated_edges, simple.edges().size() - roadmap_.edges().size());
    if (a.path.status == PlanStatus::success) ++paths;
  }
  EXPECT_GT(configurations, 16u);
  EXPECT_GT(paths, 8u);
}

TEST_F(QueryTest, UnusableEndpointsAreAnswersNamingTheEnd) {
  const VectorXd in_post = Vector3d(0.12, -1.0, 0.0);  // the ball touches a wall
  const VectorXd caged = Vector3d(1.5, 1.5, 0.0);
  for (const auto& n : roadmap_.nodes()) ASSERT_FALSE(in_cage(n.q));
  ASSERT_TRUE(checker_->check(in_post).collision);
  ASSERT_FALSE(checker_->check(caged).collision);
  std::mt19937 rng(2);
  const VectorXd free = free_configuration(rng);

  auto c = connect_query(roadmap_, robot_, *checker_, {in_post, free});
  ASSERT_TRUE(c.problem);
  EXPECT_EQ(c.problem->end, QueryEnd::start);
  EXPECT_EQ(c.problem->kind, EndpointProblem::Kind::in_collision);
  EXPECT_TRUE(c.problem->contact.collision);
  EXPECT_EQ(c.problem->contact.second, "env:post");

  c = connect_query(roadmap_, robot_, *checker_, {std::uint32_t{0}, caged});
  ASSERT_TRUE(c.problem);
  EXPECT_EQ(c.problem->end, QueryEnd::goal);
  EXPECT_EQ(c.problem->kind, EndpointProblem::Kind::unconnected);

  // A node that collides in the scene now (the post moved onto it).
  Environment moved = environment_;
  const Vector3d p = roadmap_.nodes()[7].q;
  moved.meshes[0].mesh =
      geometry::make_box(p - Vector3d(0.02, 0.1, 0.1), p + Vector3d(0.2, 0.1, 0.1));
  const CollisionChecker now(robot_, moved, {});
  const auto a = answer_query(roadmap_, robot_, now, target(), {std::uint32_t{2}, std::uint32_t{7}},
                              &weights_, {});
  ASSERT_TRUE(a.connected.problem);
  EXPECT_EQ(a.connected.problem->end, QueryEnd::goal);
  EXPECT_EQ(a.connected.problem->kind, EndpointProblem::Kind::in_collision);
  EXPECT_EQ(a.path.status, PlanStatus::no_path);
  EXPECT_TRUE(a.path.nodes.empty());

  // Broken preconditions throw.
  EXPECT_THROWS_MESSAGE(
      (void)connect_query(roadmap_, robot_, *checker_, {std::uint32_t{60}, std::uint32_t{0}}),
      InputError, "start node 60: the roadmap has 60 nodes");
  EXPECT_THROWS_MESSAGE(
      (void)connect_query(roadmap_, robot_, *checker_, {std::uint32_t{0}, VectorXd::Zero(2)}),
      InputError, "goal configuration");
  EXPECT_THROWS_MESSAGE((void)answer_query(roadmap_, robot_, *checker_, target(),
                                           {std::uint32_t{0}, std::uint32_t{1}}, nullptr, {}),
                        InputError, "needs the roadmap's edge weights");
}

TEST(PlannerNames, AreTheCliWords) {
  EXPECT_EQ(to_string(Planner::static_visibility), "static");
  EXPECT_EQ(to_string(Planner::dynamic_visibility), "dynamic");
  EXPECT_EQ(to_string(Planner::shortest_path), "shortest");
}

}  // namespace
}  // namespace sightline::planning
