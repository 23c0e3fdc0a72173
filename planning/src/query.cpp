// A planning query: endpoints connected into the roadmap, one planner, a dense trajectory.

#include "sightline/planning/query.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sightline/geometry/error.hpp"

namespace sightline::planning {
namespace {

const char* name_of(QueryEnd end) { return end == QueryEnd::start ? "start" : "goal"; }

// Checks one endpoint and, for a configuration, adds it to `roadmap`; sets `node`.
std::optional<EndpointProblem> connect(Roadmap& roadmap, const RobotModel& robot,
                                       const CollisionChecker& checker,
                                       const QueryEndpoint& endpoint, QueryEnd end,
                                       std::uint32_t& node) {
  const auto* index = std::get_if<std::uint32_t>(&endpoint);
  if (index && *index >= roadmap.nodes().size()) {
    throw InputError(std::string("plan query: ") + name_of(end) + " node " +
                     std::to_string(*index) + ": the roadmap has " +
                     std::to_string(roadmap.nodes().size()) + " nodes");
  }
  const Eigen::VectorXd q = index ? roadmap.nodes()[*index].q : std::get<Eigen::VectorXd>(endpoint);
  if (!index) robot.check_configuration(q, std::string(name_of(end)) + " configuration");
  auto contact = checker.check(q);
  if (contact.collision)
    return EndpointProblem{end, EndpointProblem::Kind::in_collision, std::move(contact)};
  if (index) {
    node = *index;
    return std::nullopt;
  }
  const auto connections = connect_configuration(roadmap, robot, checker, q,
                                                 std::max<std::size_t>(roadmap.parameters().k, 1));
  if (connections.empty()) return EndpointProblem{end, EndpointProblem::Kind::unconnected, {}};
  roadmap = with_node(roadmap, robot, q, connections);
  node = static_cast<std::uint32_t>(roadmap.nodes().size() - 1);
  return std::nullopt;
}

}  // namespace

ConnectedQuery connect_query(const Roadmap& roadmap, const RobotModel& robot,
                             const CollisionChecker& checker, const PlanQuery& query) {
  ConnectedQuery c;
  c.roadmap = roadmap;
  c.problem = connect(c.roadmap, robot, checker, query.start, QueryEnd::start, c.start);
  if (!c.problem)
    c.problem = connect(c.roadmap, robot, checker, query.goal, QueryEnd::goal, c.goal);
  return c;
}

QueryAnswer answer_query(const Roadmap& roadmap, const RobotModel& robot,
                         const CollisionChecker& checker, const VisibilityTarget& target,
                         const PlanQuery& query, const std::vector<MotionVisibility>* weights,
                         const PlanQueryOptions& options) {
  if (options.planner == Planner::static_visibility && !weights)
    throw InputError("plan query: the static planner needs the roadmap's edge weights");
  if (weights && weights->size() > roadmap.edges().size())
    throw InputError("plan query: the edge weights belong to another roadmap");
  QueryAnswer a;
  a.connected = connect_query(roadmap, robot, checker, query);
  if (a.connected.problem) return a;
  const Roadmap& connected = a.connected.roadmap;
  const std::uint32_t start = a.connected.start, goal = a.connected.goal;

  // The weights extended to the edges that connect the endpoints.
  const bool use_weights = weights && options.planner != Planner::dynamic_visibility;
  const std::vector<MotionVisibility>* edges = weights;
  std::vector<MotionVisibility> extended;
  std::size_t evaluated = 0;
  if (use_weights && weights->size() < connected.edges().size()) {
    std::vector<std::uint32_t> added;
    for (auto e = static_cast<std::uint32_t>(weights->size()); e < connected.edges().size(); ++e)
      added.push_back(e);
    WeighOptions quiet = options.weigh;
    quiet.progress = nullptr;
    extended = *weights;
    for (auto& m : weigh_edges(connected, robot, target, quiet, added))
      extended.push_back(std::move(m));
    edges = &extended;
    evaluated = added.size();
  }

  // The constrained planner's edges (and the densified roadmap's guide's): lazy, or the weights.
  const bool searched =
      options.planner == Planner::dynamic_visibility || options.planner == Planner::constrained;
  std::optional<EdgeVisibilityCache> cache;
  if (searched) cache.emplace(connected, robot, target, options.weigh.motion);
  if (searched && use_weights) cache->seed(*edges);
  const ConstrainedOptions constrained{.motion = options.weigh.motion,
                                       .psi_max = options.psi_max,
                                       .cost = options.constrained_cost,
                                       .max_labels = options.max_labels,
                                       .cancelled = options.weigh.cancelled};
  const RoadmapPlanner dynamic = [&](const Roadmap& r, EdgeVisibilityCache&, std::uint32_t s,
                                     std::uint32_t g) {
    return dynamic_plan(r, robot, target, s, g,
                        {.motion = options.weigh.motion,
                         .psi_max = options.psi_max,
                         .iterations = options.iterations,
                         .cancelled = options.weigh.cancelled});
  };
  const RoadmapPlanner exact = [&](const Roadmap& r, EdgeVisibilityCache& c, std::uint32_t s,
                                   std::uint32_t g) {
    return constrained_plan(r, c, s, g, constrained).path;
  };
  switch (options.planner) {
    case Planner::dynamic_visibility:
      a.path = dynamic(connected, *cache, start, goal);
      break;
    case Planner::static_visibility:
      a.path = static_plan(connected, *edges, start, goal, PathCriterion::weight);
      a.path.evaluated_edges = evaluated;
      break;
    case Planner::shortest_path:
      if (use_weights) {
        a.path = static_plan(connected, *edges, start, goal, PathCriterion::joint_length);
        a.path.evaluated_edges = evaluated;
      } else {
        a.path = shortest_plan(connected, robot, target, start, goal, options.weigh);
      }
      break;
    case Planner::constrained:
      a.path = exact(connected, *cache, start, goal);
      a.path.evaluated_edges += evaluated;
      break;
  }
  if (searched) {
    auto densified = densify_query(connected, robot, checker, target, *cache, start, goal, a.path,
                                   options.planner == Planner::constrained ? exact : dynamic,
                                   constrained, options.densify);
    a.densify = densified.stats;
    const std::size_t first = a.path.evaluated_edges;
    a.path = std::move(densified.path);
    a.path.evaluated_edges = first + a.densify.evaluated;
    if (densified.roadmap) a.connected.roadmap = std::move(*densified.roadmap);
  }
  if (options.all_weights) {
    if (use_weights) {
      a.weights = *edges;
    } else if (weights) {
      a.weights = *weights;
    }
    std::vector<std::uint32_t> rest;
    for (auto e = static_cast<std::uint32_t>(a.weights.size()); e < connected.edges().size(); ++e)
      rest.push_back(e);
    WeighOptions quiet = options.weigh;
    quiet.progress = nullptr;
    for (auto& m : weigh_edges(connected, robot, target, quiet, rest))
      a.weights.push_back(std::move(m));
  }
  ShortcutOptions shortcut = options.shortcut;
  shortcut.motion = options.weigh.motion;
  shortcut.psi_max =
      options.planner == Planner::dynamic_visibility || options.planner == Planner::constrained
          ? options.psi_max
          : std::numeric_limits<double>::infinity();
  shortcut.cancelled = options.weigh.cancelled;
  auto shortened = shortcut_path(connected, robot, checker, target, a.path, shortcut);
  a.path = std::move(shortened.path);
  a.shortcut = shortened.stats;
  return a;
}

}  // namespace sightline::planning
