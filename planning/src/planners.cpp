// Static (Alg. 4) and dynamic (Alg. 7) visibility-aware planners.

#include "sightline/planning/planners.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <numeric>
#include <optional>
#include <queue>
#include <set>
#include <string>

#include "sightline/geometry/error.hpp"

namespace sightline::planning {
namespace {

std::uint32_t edge_between(const Roadmap& roadmap, std::uint32_t u, std::uint32_t v) {
  for (std::uint32_t e : roadmap.adjacency()[u]) {
    const auto& edge = roadmap.edges()[e];
    if ((edge.a == u && edge.b == v) || (edge.a == v && edge.b == u)) return e;
  }
  throw std::logic_error("no roadmap edge between consecutive path nodes");
}

void check_nodes(const Roadmap& roadmap, std::uint32_t start, std::uint32_t goal) {
  const auto n = roadmap.nodes().size();
  if (start >= n || goal >= n) {
    throw InputError("planner: start node " + std::to_string(start) + " or goal node " +
                     std::to_string(goal) + " is not among the roadmap's " + std::to_string(n) +
                     " nodes");
  }
}

// Fills the path's motions and totals from per-edge visibility, given a node sequence.
void summarise(PlannedPath& path, const Roadmap& roadmap,
               const std::function<const MotionVisibility&(std::uint32_t edge)>& motion_of) {
  path.motions.clear();
  path.w_occ = path.w_dist = path.weight = 0.0;
  for (std::size_t i = 0; i + 1 < path.nodes.size(); ++i) {
    const std::uint32_t e = edge_between(roadmap, path.nodes[i], path.nodes[i + 1]);
    const MotionVisibility& m = motion_of(e);
    path.motions.push_back(roadmap.edges()[e].a == path.nodes[i] ? m : reversed(m));
    path.w_occ += m.w_occ;
    path.w_dist += m.w_dist;
    path.weight += m.weight;
  }
  path.psi = longest_loss(path.motions);
}

}  // namespace

// Fewer edges than this are weighed without a BoundaryDistanceField of their own (its build,
// well under a millisecond for a panel, would not pay for a query's few new edges).
constexpr std::size_t kEdgesForAField = 64;

std::vector<MotionVisibility> weigh_edges(const Roadmap& roadmap, const RobotModel& robot,
                                          const VisibilityTarget& target,
                                          const WeighOptions& options,
                                          const std::vector<std::uint32_t>& which) {
  const auto& edges = roadmap.edges();
  for (std::uint32_t e : which) {
    if (e >= edges.size()) throw std::out_of_range("weigh_edges: edge index beyond the roadmap");
  }
  // The adaptive evaluator asks exact distances of the boundary clipped to the robot's reach
  // (BoundaryDistanceField's hierarchy, without its grid: the same crossings, 3x cheaper
  // distances), made here for the batch when the caller gave none and the batch pays for it.
  VisibilityTarget with_field = target;
  std::optional<BoundaryDistanceField> own_field;
  if (!target.field && target.boundary &&
      options.motion.evaluator == MotionVisibilityOptions::Evaluator::adaptive &&
      which.size() >= kEdgesForAField) {
    own_field.emplace(*target.boundary, target.index,
                      BoundaryDistanceField::Options{.workspace = MotionBounds(robot).reach_box(),
                                                     .grid = false});
    with_field.field = &*own_field;
  }
  std::vector<MotionVisibility> out(which.size());
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;  // the callback is called from one thread at a time
  const int threads = options.threads == 0 ? tbb::this_task_arena::max_concurrency()
                                           : static_cast<int>(options.threads);
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, which.size(), 8), [&](const auto& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        throw_if_cancelled(options.cancelled);  // per edge: a range can hold thousands
        const auto& edge = edges[which[i]];
        const auto& qa = roadmap.nodes()[edge.a].q;
        out[i] = evaluate_motion(robot, with_field, qa,
                                 robot.nearest_equivalent(qa, roadmap.nodes()[edge.b].q),
                                 options.motion);
      }
      const std::size_t now = done += range.size();
      if (options.progress) {
        const std::lock_guard lock(progress_mutex);
        options.progress(now, which.size());
      }
    });
  });
  return out;
}

std::vector<MotionVisibility> weigh_edges(const Roadmap& roadmap, const RobotModel& robot,
                                          const VisibilityTarget& target,
                                          const WeighOptions& options) {
  std::vector<std::uint32_t> all(roadmap.edges().size());
  std::iota(all.begin(), all.end(), 0u);
  return weigh_edges(roadmap, robot, target, options, all);
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// Dijkstra from start, stopping once `stop` is settled (kNone: the whole tree); ties broken by
// the lower predecessor index.
PathTree dijkstra(const Roadmap& roadmap, std::uint32_t start, std::uint32_t stop,
                  const std::function<double(std::uint32_t edge)>& cost) {
  const std::size_t n = roadmap.nodes().size();
  PathTree tree{start, std::vector<double>(n, kInf), std::vector<std::uint32_t>(n, kNone)};
  using Entry = std::pair<double, std::uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  tree.cost[start] = 0.0;
  tree.previous[start] = start;
  queue.emplace(0.0, start);
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > tree.cost[u]) continue;
    if (u == stop) break;
    for (std::uint32_t e : roadmap.adjacency()[u]) {
      const double c = cost(e);
      // Dijkstra is exact only for costs >= 0; a negative one makes it relax forever.
      if (!(c >= 0.0)) {
        throw InputError("planner: roadmap edge " + std::to_string(e) + " has cost " +
                         std::to_string(c) +
                         " (negative or NaN); the roadmap or its edge weights are corrupted");
      }
      if (c == kInf) continue;
      const auto& edge = roadmap.edges()[e];
      const std::uint32_t v = edge.a == u ? edge.b : edge.a;
      const double candidate = d + c;
      if (candidate < tree.cost[v] || (candidate == tree.cost[v] && u < tree.previous[v])) {
        tree.cost[v] = candidate;
        tree.previous[v] = u;
        queue.emplace(candidate, v);
      }
    }
  }
  return tree;
}

std::function<double(std::uint32_t)> criterion_cost(const Roadmap& roadmap,
                                                    const std::vector<MotionVisibility>& edges,
                                                    PathCriterion criterion) {
  if (edges.size() != roadmap.edges().size()) {
    throw InputError("static planner: " + std::to_string(edges.size()) + " edge weights for " +
                     std::to_string(roadmap.edges().size()) + " roadmap edges");
  }
  if (criterion == PathCriterion::weight)
    return [&edges](std::uint32_t e) { return edges[e].weight; };
  return [&roadmap](std::uint32_t e) { return roadmap.edges()[e].joint_length; };
}

// The static planner's answer for a node sequence (empty: no path).
PlannedPath static_path(const Roadmap& roadmap, const std::vector<MotionVisibility>& edges,
                        std::vector<std::uint32_t> nodes) {
  PlannedPath path;
  path.nodes = std::move(nodes);
  if (path.nodes.empty()) return path;
  path.status = PlanStatus::success;
  summarise(path, roadmap, [&](std::uint32_t e) -> const MotionVisibility& { return edges[e]; });
  return path;
}

}  // namespace

std::vector<std::uint32_t> PathTree::path_to(std::uint32_t goal) const {
  if (goal >= cost.size() || !(cost[goal] < kInf)) return {};
  std::vector<std::uint32_t> path{goal};
  while (path.back() != source) {
    if (path.size() > cost.size() || previous[path.back()] >= cost.size()) {
      throw InputError("planner: the path tree's predecessors do not lead back to its source");
    }
    path.push_back(previous[path.back()]);
  }
  std::reverse(path.begin(), path.end());
  return path;
}

std::vector<std::uint32_t> cheapest_path(const Roadmap& roadmap, std::uint32_t start,
                                         std::uint32_t goal,
                                         const std::function<double(std::uint32_t edge)>& cost) {
  return dijkstra(roadmap, start, goal, cost).path_to(goal);
}

PathTree path_tree(const Roadmap& roadmap, const std::vector<MotionVisibility>& edges,
                   std::uint32_t source, PathCriterion criterion) {
  check_nodes(roadmap, source, source);
  return dijkstra(roadmap, source, kNone, criterion_cost(roadmap, edges, criterion));
}

PlannedPath static_plan(const Roadmap& roadmap, const std::vector<MotionVisibility>& edges,
                        const PathTree& tree, std::uint32_t goal) {
  check_nodes(roadmap, tree.source, goal);
  if (tree.cost.size() != roadmap.nodes().size())
    throw InputError("static planner: the tree is for another roadmap");
  return static_path(roadmap, edges, tree.path_to(goal));
}

PlannedPath static_plan(const Roadmap& roadmap, const std::vector<MotionVisibility>& edges,
                        std::uint32_t start, std::uint32_t goal, PathCriterion criterion) {
  check_nodes(roadmap, start, goal);
  return static_path(
      roadmap, edges,
      cheapest_path(roadmap, start, goal, criterion_cost(roadmap, edges, criterion)));
}

PlannedPath shortest_plan(const Roadmap& roadmap, const RobotModel& robot,
                          const VisibilityTarget& target, std::uint32_t start, std::uint32_t goal,
                          const WeighOptions& options) {
  check_nodes(roadmap, start, goal);
  const auto nodes = cheapest_path(
      roadmap, start, goal, [&](std::uint32_t e) { return roadmap.edges()[e].joint_length; });
  std::vector<std::uint32_t> on_path;
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i)
    on_path.push_back(edge_between(roadmap, nodes[i], nodes[i + 1]));
  std::map<std::uint32_t, MotionVisibility> evaluated;
  auto found = weigh_edges(roadmap, robot, target, options, on_path);
  for (std::size_t i = 0; i < on_path.size(); ++i)
    evaluated.emplace(on_path[i], std::move(found[i]));
  PlannedPath path;
  path.nodes = nodes;
  if (path.nodes.empty()) return path;
  path.status = PlanStatus::success;
  path.evaluated_edges = on_path.size();
  summarise(path, roadmap,
            [&](std::uint32_t e) -> const MotionVisibility& { return evaluated.at(e); });
  return path;
}

PlannedPath dynamic_plan(const Roadmap& roadmap, const RobotModel& robot,
                         const VisibilityTarget& target, std::uint32_t start, std::uint32_t goal,
                         const DynamicOptions& options) {
  check_nodes(roadmap, start, goal);
  const auto begin = std::chrono::steady_clock::now();
  std::map<std::uint32_t, MotionVisibility> cache;  // visibility of the edges evaluated so far
  std::set<std::uint32_t> disabled;
  auto motion_of = [&](std::uint32_t e) -> const MotionVisibility& {
    auto it = cache.find(e);
    if (it == cache.end()) {
      throw_if_cancelled(options.cancelled);
      const auto& edge = roadmap.edges()[e];
      const auto& qa = roadmap.nodes()[edge.a].q;
      it = cache
               .emplace(e, evaluate_motion(robot, target, qa,
                                           robot.nearest_equivalent(qa, roadmap.nodes()[edge.b].q),
                                           options.motion))
               .first;
    }
    return it->second;
  };
  PlannedPath best;
  bool have_best = false;
  PlanStatus outcome = PlanStatus::iteration_limit;
  std::size_t iteration = 0;
  while (iteration < options.iterations) {
    throw_if_cancelled(options.cancelled);
    ++iteration;
    PlannedPath candidate;
    candidate.nodes = cheapest_path(roadmap, start, goal, [&](std::uint32_t e) {
      return disabled.count(e) ? std::numeric_limits<double>::infinity()
                               : roadmap.edges()[e].joint_length;
    });
    if (candidate.nodes.empty()) {
      outcome = have_best ? PlanStatus::no_candidates : PlanStatus::no_path;
      break;
    }
    summarise(candidate, roadmap, motion_of);
    if (!have_best || candidate.psi < best.psi ||
        (candidate.psi == best.psi && candidate.weight < best.weight)) {
      best = candidate;
      have_best = true;
    }
    if (candidate.psi <= options.psi_max) {
      best = candidate;
      outcome = PlanStatus::success;
      break;
    }
    // Reject every edge that alone loses the target for longer than psi_max; if none does,
    // the path's edge of highest occlusion penalty.
    bool rejected = false;
    std::uint32_t worst = 0;
    double worst_occ = -1.0;
    for (std::size_t i = 0; i + 1 < candidate.nodes.size(); ++i) {
      const std::uint32_t e = edge_between(roadmap, candidate.nodes[i], candidate.nodes[i + 1]);
      const auto& m = motion_of(e);
      if (m.longest_loss > options.psi_max) {
        disabled.insert(e);
        rejected = true;
      }
      if (m.w_occ > worst_occ) {
        worst_occ = m.w_occ;
        worst = e;
      }
    }
    if (!rejected) disabled.insert(worst);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    if (elapsed > options.time_budget_s) break;
  }
  best.status = have_best ? outcome : PlanStatus::no_path;
  best.iterations = iteration;
  best.evaluated_edges = cache.size();
  return best;
}

}  // namespace sightline::planning
