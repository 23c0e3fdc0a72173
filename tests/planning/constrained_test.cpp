#include "sightline/planning/constrained.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <random>
#include <set>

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
constexpr double kInf = std::numeric_limits<double>::infinity();

// A roadmap of planar nodes (q = sensor position = (x, y, 0)) and the given edges.
Roadmap planar_roadmap(const std::vector<Eigen::Vector2d>& points,
                       const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs) {
  std::vector<RoadmapNode> nodes;
  for (const auto& p : points) {
    RoadmapNode node;
    node.q = Vector3d(p.x(), p.y(), 0.0);
    node.X_WS.translation() = node.q;
    nodes.push_back(node);
  }
  std::vector<RoadmapEdge> edges;
  for (auto [a, b] : pairs) {
    if (a > b) std::swap(a, b);
    edges.push_back({a, b, (points[a] - points[b]).norm()});
  }
  return Roadmap({}, {}, std::move(nodes), std::move(edges));
}

// A motion of the given (visible?, arc length) segments, its totals as evaluate_motion makes
// them: w_dist the edge's joint length, the mixed weight under lambda.
MotionVisibility synthetic_motion(const std::vector<std::pair<bool, double>>& parts,
                                  double joint_length, double lambda) {
  MotionVisibility m;
  double run = 0.0;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const auto [visible, arc] = parts[i];
    const double begin = static_cast<double>(i) / static_cast<double>(parts.size());
    const double end = static_cast<double>(i + 1) / static_cast<double>(parts.size());
    m.segments.push_back(
        {begin, end, visible ? SegmentLabel::visible : SegmentLabel::occluded, arc});
    m.sensor_arc += arc;
    if (!visible) m.w_occ += arc;
    run = visible ? 0.0 : run + arc;
    m.longest_loss = std::max(m.longest_loss, run);
  }
  m.w_dist = joint_length;
  m.weight = (1.0 - lambda) * m.w_dist + lambda * m.w_occ;
  return m;
}

double edge_cost(const Roadmap& r, const std::vector<MotionVisibility>& edges, std::uint32_t e,
                 PathCriterion cost) {
  return cost == PathCriterion::weight ? edges[e].weight : r.edges()[e].joint_length;
}

std::uint32_t edge_between(const Roadmap& r, std::uint32_t u, std::uint32_t v) {
  for (std::uint32_t e : r.adjacency()[u]) {
    if (r.edges()[e].a == v || r.edges()[e].b == v) return e;
  }
  ADD_FAILURE() << "no edge " << u << " - " << v;
  return 0;
}

// The brute-force oracle: every walk from start to goal whose loss runs (joined across motions
// exactly as longest_loss joins them) stay within psi_max, by depth-first enumeration; the least
// cost, infinite when there is none. Walks: `simple` false enumerates every walk in which a node
// is entered again only with a shorter current run than at each earlier visit (an optimal walk
// of that kind always exists: a loop back to a node with a run at least as long can be cut
// without raising the cost or any later run), `simple` true only simple paths. Fails the test if
// the enumeration grows beyond `limit` steps (so the oracle is never silently incomplete).
struct Oracle {
  Oracle(const Roadmap& roadmap, const std::vector<MotionVisibility>& motions,
         PathCriterion criterion, double bound, bool simple_only,
         std::size_t step_limit = 20'000'000)
      : r(roadmap),
        edges(motions),
        cost(criterion),
        psi_max(bound),
        simple(simple_only),
        limit(step_limit) {}
  const Roadmap& r;
  const std::vector<MotionVisibility>& edges;
  PathCriterion cost;
  double psi_max;
  bool simple;
  std::size_t limit;
  std::size_t steps = 0;
  std::vector<std::vector<double>> visits;  // runs at earlier visits, per node
  double best = kInf;

  double solve(std::uint32_t start, std::uint32_t goal) {
    visits.assign(r.nodes().size(), {});
    visits[start].push_back(0.0);
    walk(start, goal, 0.0, 0.0);
    EXPECT_LE(steps, limit) << "oracle enumeration too large";
    return best;
  }
  void walk(std::uint32_t u, std::uint32_t goal, double run, double g) {
    if (u == goal) {
      best = std::min(best, g);
      return;
    }
    if (++steps > limit) return;
    for (std::uint32_t e : r.adjacency()[u]) {
      const auto& edge = r.edges()[e];
      const std::uint32_t v = edge.a == u ? edge.b : edge.a;
      // Exactly longest_loss's rule, written out here (not continue_loss) to be independent.
      double current = run, longest = 0.0;
      std::vector<LabelledSegment> segments = edges[e].segments;
      if (edge.a != u) std::reverse(segments.begin(), segments.end());
      for (const auto& s : segments) {
        current = s.label == SegmentLabel::visible ? 0.0 : current + s.arc_length;
        longest = std::max(longest, current);
      }
      if (longest > psi_max) continue;
      bool allowed = true;
      for (double earlier : visits[v]) allowed = allowed && !simple && current < earlier;
      if (!allowed) continue;
      visits[v].push_back(current);
      walk(v, goal, current, g + edge_cost(r, edges, e, cost));
      visits[v].pop_back();
    }
  }
};

// What a planner's walk costs and loses, recomputed from its nodes.
void expect_consistent(const Roadmap& r, const std::vector<MotionVisibility>& edges,
                       const PlannedPath& path, PathCriterion cost, double psi_max, double& total) {
  total = 0.0;
  ASSERT_FALSE(path.nodes.empty());
  ASSERT_EQ(path.motions.size() + 1, path.nodes.size());
  std::vector<MotionVisibility> motions;
  for (std::size_t i = 0; i + 1 < path.nodes.size(); ++i) {
    const std::uint32_t e = edge_between(r, path.nodes[i], path.nodes[i + 1]);
    total += edge_cost(r, edges, e, cost);
    motions.push_back(r.edges()[e].a == path.nodes[i] ? edges[e] : reversed(edges[e]));
  }
  EXPECT_EQ(path.psi, longest_loss(motions));
  EXPECT_LE(path.psi, psi_max);
}

struct RandomCase {
  Roadmap roadmap;
  std::vector<MotionVisibility> edges;
};

RandomCase random_case(std::mt19937& rng, std::size_t n, double lambda) {
  std::uniform_real_distribution<double> unit(0.0, 1.0), arc(0.004, 0.03);
  std::vector<Eigen::Vector2d> points;
  for (std::size_t i = 0; i < n; ++i) points.emplace_back(unit(rng), unit(rng));
  // A spanning chain (so most queries are connected) plus random extra edges, no duplicates.
  std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::uint32_t i = 1; i < n; ++i) {
    const auto j = static_cast<std::uint32_t>(rng() % i);
    if (unit(rng) < 0.9) pairs.emplace(j, i);
  }
  const std::size_t extra = n / 2 + rng() % (n + 1);
  for (std::size_t k = 0; k < extra; ++k) {
    auto a = static_cast<std::uint32_t>(rng() % n), b = static_cast<std::uint32_t>(rng() % n);
    if (a == b) continue;
    if (a > b) std::swap(a, b);
    pairs.emplace(a, b);
  }
  RandomCase c{planar_roadmap(points, {pairs.begin(), pairs.end()}), {}};
  for (const auto& edge : c.roadmap.edges()) {
    std::vector<std::pair<bool, double>> parts(1 + rng() % 4);
    for (auto& p : parts) p = {unit(rng) < 0.5, arc(rng)};
    c.edges.push_back(synthetic_motion(parts, edge.joint_length, lambda));
  }
  return c;
}

// The planner's answer is the brute-force optimum over walks, on many small random roadmaps,
// both costs, several psi_max; infeasible exactly when the oracle finds no walk; never costlier
// than the best simple path; the lazy cache gives the same answer as precomputed weights and
// evaluates each edge at most once.
TEST(ConstrainedPlanner, EqualsBruteForceOnRandomRoadmaps) {
  std::mt19937 rng(20261215);
  std::size_t feasible = 0, infeasible = 0, disconnected = 0, revisits = 0, better_than_simple = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    const double lambda = trial % 3 == 0 ? 0.5 : 0.99;
    const std::size_t n = 4 + rng() % 5;
    const RandomCase c = random_case(rng, n, lambda);
    const auto start = static_cast<std::uint32_t>(rng() % n);
    auto goal = static_cast<std::uint32_t>(rng() % n);
    if (goal == start) goal = static_cast<std::uint32_t>((start + 1) % n);
    const double psi_max = std::array{0.02, 0.035, 0.05, 0.08}[rng() % 4];
    const PathCriterion cost = trial % 2 == 0 ? PathCriterion::weight : PathCriterion::joint_length;
    SCOPED_TRACE("trial " + std::to_string(trial));

    ConstrainedOptions options;
    options.motion.lambda = lambda;
    options.psi_max = psi_max;
    options.cost = cost;
    std::vector<int> calls(c.edges.size(), 0);
    EdgeVisibilityCache lazy([&](std::uint32_t e) {
      ++calls[e];
      return c.edges[e];
    });
    const auto answer = constrained_plan(c.roadmap, lazy, start, goal, options);
    EdgeVisibilityCache seeded([](std::uint32_t) -> MotionVisibility {
      ADD_FAILURE() << "a seeded cache evaluated an edge";
      return {};
    });
    seeded.seed(c.edges);
    const auto precomputed = constrained_plan(c.roadmap, seeded, start, goal, options);
    EXPECT_EQ(answer.path.nodes, precomputed.path.nodes);
    EXPECT_EQ(precomputed.stats.evaluated, 0u);
    for (int k : calls) EXPECT_LE(k, 1);
    EXPECT_EQ(answer.stats.evaluated, lazy.evaluations());

    Oracle walks(c.roadmap, c.edges, cost, psi_max, false);
    Oracle paths(c.roadmap, c.edges, cost, psi_max, true);
    const double best = walks.solve(start, goal), best_simple = paths.solve(start, goal);
    EXPECT_LE(best, best_simple);
    const bool connected = [&] {
      const auto components = c.roadmap.components();
      for (const auto& comp : components) {
        const bool has_start = std::find(comp.begin(), comp.end(), start) != comp.end();
        if (has_start) return std::find(comp.begin(), comp.end(), goal) != comp.end();
      }
      return false;
    }();
    if (!connected) {
      ++disconnected;
      EXPECT_EQ(answer.path.status, PlanStatus::no_path);
      EXPECT_TRUE(answer.path.nodes.empty());
      continue;
    }
    if (best == kInf) {
      ++infeasible;
      EXPECT_EQ(answer.path.status, PlanStatus::infeasible);
      EXPECT_TRUE(answer.path.nodes.empty());
      continue;
    }
    ++feasible;
    ASSERT_EQ(answer.path.status, PlanStatus::success);
    EXPECT_EQ(answer.path.nodes.front(), start);
    EXPECT_EQ(answer.path.nodes.back(), goal);
    double total = 0.0;
    expect_consistent(c.roadmap, c.edges, answer.path, cost, psi_max, total);
    EXPECT_NEAR(total, best, 1e-12 * (1.0 + best));
    if (std::set<std::uint32_t>(answer.path.nodes.begin(), answer.path.nodes.end()).size() <
        answer.path.nodes.size()) {
      ++revisits;
    }
    if (best < best_simple) ++better_than_simple;
  }
  // The seeds cover every outcome (else the test would not test them).
  EXPECT_GT(feasible, 100u);
  EXPECT_GT(infeasible, 20u);
  EXPECT_GT(disconnected, 0u);
  EXPECT_GT(better_than_simple, 0u);
  EXPECT_GE(revisits, better_than_simple);
  std::cout << "[ constrained ] " << feasible << " feasible, " << infeasible << " infeasible, "
            << disconnected << " disconnected; " << better_than_simple
            << " optima only reachable by revisiting a node\n";
}

//   s --- v --- g      s->v ends 4 cm out of sight, v->g starts 2 cm out of sight: psi 6 cm
//         |            v->u is in sight all along: out to u and back resets the run
//         u
TEST(ConstrainedPlanner, RevisitsANodeToRegainSightAndProvesInfeasibility) {
  const Roadmap r = planar_roadmap({{0, 0}, {1, 0}, {2, 0}, {1, -1}}, {{0, 1}, {1, 2}, {1, 3}});
  const std::vector<MotionVisibility> edges{
      synthetic_motion({{true, 0.01}, {false, 0.04}}, 1.0, 0.99),
      synthetic_motion({{false, 0.02}, {true, 0.01}}, 1.0, 0.99),
      synthetic_motion({{true, 0.01}}, 1.0, 0.99)};
  EdgeVisibilityCache cache([&](std::uint32_t e) { return edges[e]; });
  const auto walk = constrained_plan(r, cache, 0, 2, {.motion = {}, .psi_max = 0.05});
  EXPECT_EQ(walk.path.status, PlanStatus::success);
  EXPECT_EQ(walk.path.nodes, (std::vector<std::uint32_t>{0, 1, 3, 1, 2}));
  EXPECT_NEAR(walk.path.psi, 0.04, 1e-15);
  // psi 6 cm allowed: straight through.
  EXPECT_EQ(constrained_plan(r, cache, 0, 2, {.motion = {}, .psi_max = 0.06}).path.nodes,
            (std::vector<std::uint32_t>{0, 1, 2}));

  // Without the detour no walk stays within 5 cm: proven, not given up.
  const Roadmap line = planar_roadmap({{0, 0}, {1, 0}, {2, 0}}, {{0, 1}, {1, 2}});
  EdgeVisibilityCache line_cache([&](std::uint32_t e) { return edges[e]; });
  const auto none = constrained_plan(line, line_cache, 0, 2, {.motion = {}, .psi_max = 0.05});
  EXPECT_EQ(none.path.status, PlanStatus::infeasible);
  EXPECT_TRUE(none.path.nodes.empty());
  // A disconnected goal is no_path, not infeasible.
  const Roadmap split = planar_roadmap({{0, 0}, {1, 0}, {2, 0}}, {{0, 1}});
  EdgeVisibilityCache split_cache([&](std::uint32_t e) { return edges[e]; });
  EXPECT_EQ(constrained_plan(split, split_cache, 0, 2, {}).path.status, PlanStatus::no_path);
  // The label budget stops the search with its own status.
  EdgeVisibilityCache small([&](std::uint32_t e) { return edges[e]; });
  const auto limited = constrained_plan(
      r, small, 0, 2,
      {.motion = {}, .psi_max = 0.05, .cost = PathCriterion::weight, .max_labels = 2});
  EXPECT_EQ(limited.path.status, PlanStatus::search_limit);
  EXPECT_LE(limited.stats.labels, 3u);
}

TEST(ConstrainedPlanner, RefusesBadInput) {
  const Roadmap r = planar_roadmap({{0, 0}, {1, 0}}, {{0, 1}});
  EdgeVisibilityCache cache([](std::uint32_t) { return MotionVisibility{}; });
  EXPECT_THROWS_MESSAGE(constrained_plan(r, cache, 0, 5, {}), InputError, "goal node 5");
  EXPECT_THROWS_MESSAGE(constrained_plan(r, cache, 0, 1, {.motion = {}, .psi_max = std::nan("")}),
                        InputError, "psi_max");
  EdgeVisibilityCache broken([](std::uint32_t) {
    MotionVisibility m;
    m.weight = -1.0;
    return m;
  });
  EXPECT_THROWS_MESSAGE(constrained_plan(r, broken, 0, 1, {}), InputError, "negative or NaN");
}

// On a real scene (a gantry camera under two slabs, visibility evaluated for real): the lazy
// planner equals the brute-force optimum over the edges weighed up front, and evaluates fewer
// edges than the roadmap has.
class ConstrainedSceneTest : public test::TwoSlabGantryTest {
 protected:
  ConstrainedSceneTest() : weights_(weigh_edges(roadmap_, robot_, target(), {})) {}
  std::vector<MotionVisibility> weights_;
};

TEST_F(ConstrainedSceneTest, LazyAnswerEqualsBruteForceOverAllWeights) {
  const auto n = static_cast<std::uint32_t>(roadmap_.nodes().size());
  std::size_t solved = 0, proven = 0, evaluated = 0, queries = 0;
  for (double psi_max : {0.0, 0.02, 0.05, 0.1, 0.2}) {
    for (std::uint32_t s = 0; s < n; s += 2) {
      for (std::uint32_t g = 1; g < n; g += 3) {
        if (s == g) continue;
        SCOPED_TRACE(std::to_string(s) + " -> " + std::to_string(g) + ", psi_max " +
                     std::to_string(psi_max));
        ConstrainedOptions options;
        options.psi_max = psi_max;
        const auto answer = constrained_plan(roadmap_, robot_, target(), s, g, options);
        ++queries;
        evaluated += answer.stats.evaluated;
        Oracle oracle(roadmap_, weights_, PathCriterion::weight, psi_max, false, 5'000'000);
        const double best = oracle.solve(s, g);
        if (answer.path.status == PlanStatus::no_path) continue;
        if (best == kInf) {
          EXPECT_EQ(answer.path.status, PlanStatus::infeasible);
          ++proven;
          continue;
        }
        ASSERT_EQ(answer.path.status, PlanStatus::success);
        double total = 0.0;
        expect_consistent(roadmap_, weights_, answer.path, PathCriterion::weight, psi_max, total);
        EXPECT_NEAR(total, best, 1e-12 * (1.0 + best));
        ++solved;
      }
    }
  }
  std::cout << "[ constrained ] " << solved << " solved, " << proven << " proven infeasible, "
            << evaluated << " edges evaluated over " << queries << " queries of "
            << roadmap_.edges().size() << " edges\n";
  EXPECT_GT(solved, 5u);
  EXPECT_GT(proven, 0u);
  EXPECT_LT(evaluated, queries * roadmap_.edges().size());
}

// answer_query dispatches to the constrained planner: on the roadmap's weights nothing is
// evaluated again, lazily the same path; shortcutting keeps psi within psi_max.
TEST_F(ConstrainedSceneTest, AnswerQueryRunsTheConstrainedPlanner) {
  std::size_t answered = 0;
  for (std::uint32_t s = 0; s < 6; ++s) {
    const std::uint32_t g = s + 10;
    SCOPED_TRACE(std::to_string(s) + " -> " + std::to_string(g));
    PlanQueryOptions options;
    options.planner = Planner::constrained;
    options.psi_max = 0.05;
    options.shortcut.enabled = false;
    const auto direct =
        constrained_plan(roadmap_, robot_, target(), s, g, {.motion = {}, .psi_max = 0.05});
    const auto seeded =
        answer_query(roadmap_, robot_, checker_, target(), PlanQuery{s, g}, &weights_, options);
    const auto lazy =
        answer_query(roadmap_, robot_, checker_, target(), PlanQuery{s, g}, nullptr, options);
    EXPECT_EQ(seeded.path.status, direct.path.status);
    EXPECT_EQ(seeded.path.nodes, direct.path.nodes);
    EXPECT_EQ(seeded.path.evaluated_edges, 0u);
    EXPECT_EQ(lazy.path.nodes, direct.path.nodes);
    EXPECT_EQ(lazy.path.evaluated_edges, direct.path.evaluated_edges);
    options.shortcut.enabled = true;
    const auto shortened =
        answer_query(roadmap_, robot_, checker_, target(), PlanQuery{s, g}, &weights_, options);
    EXPECT_EQ(shortened.path.status, direct.path.status);
    if (direct.path.status == PlanStatus::success) {
      EXPECT_LE(shortened.path.psi, 0.05);
      ++answered;
    }
  }
  EXPECT_GT(answered, 0u);
}

}  // namespace
}  // namespace sightline::planning
