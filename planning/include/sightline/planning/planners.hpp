#pragma once
/// @file
/// The visibility-aware planners over a roadmap.
///
/// M. A. Baumann, "Path Planning for Improved Target Visibility", MSc thesis, UBC 2009:
/// the static multi-query planner (section 4.6, Algorithm 4: every edge weighted, then
/// Dijkstra) and the dynamic single-query planner (section 5.3, Algorithm 7: candidate shortest
/// paths, visibility evaluated lazily on candidate edges, edges rejected until the longest loss
/// psi is at most psi_max).

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <string_view>
#include <vector>

#include "sightline/geometry/cancellation.hpp"
#include "sightline/geometry/enum_names.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::planning {

struct WeighOptions {
  MotionVisibilityOptions motion;
  std::size_t threads = 0;  ///< 0: all cores
  /// Called now and then, from one thread at a time (any thread); may be empty. May throw to
  /// stop the weighing (the exception reaches the caller).
  std::function<void(std::size_t done, std::size_t total)> progress;
  /// Polled for every edge; when it returns true the weighing throws Cancelled. May be empty.
  CancelHook cancelled = {};
};

/// The visibility of every roadmap edge, motion from edge.a to edge.b, in edge order; in
/// parallel, the result independent of the thread count.
[[nodiscard]] std::vector<MotionVisibility> weigh_edges(const Roadmap& roadmap,
                                                        const RobotModel& robot,
                                                        const VisibilityTarget& target,
                                                        const WeighOptions& options);
/// The visibility of the listed edges only, in the order listed.
[[nodiscard]] std::vector<MotionVisibility> weigh_edges(const Roadmap& roadmap,
                                                        const RobotModel& robot,
                                                        const VisibilityTarget& target,
                                                        const WeighOptions& options,
                                                        const std::vector<std::uint32_t>& which);

enum class PlanStatus {
  success,          ///< a path (dynamic: with psi <= psi_max)
  iteration_limit,  ///< dynamic: limit reached; the path is the best seen
  no_candidates,    ///< dynamic: start and goal disconnected after rejections; best path seen
  no_path,          ///< start and goal are not connected in the roadmap
  /// constrained (constrained.hpp): proven that no walk of the roadmap from start to goal keeps
  /// every loss of sight <= psi_max (start and goal are connected); no path
  infeasible,
  /// constrained: the label or time budget ran out before the optimum or infeasibility was
  /// proven; the best feasible path found (psi <= psi_max, not proven optimal) or none
  search_limit,
};

inline constexpr std::pair<PlanStatus, const char*> kPlanStatusNames[] = {
    {PlanStatus::success, "success"},
    {PlanStatus::iteration_limit, "iteration_limit"},
    {PlanStatus::no_candidates, "no_candidates"},
    {PlanStatus::no_path, "no_path"},
    {PlanStatus::infeasible, "infeasible"},
    {PlanStatus::search_limit, "search_limit"}};
constexpr const auto& enum_names(PlanStatus) { return kPlanStatusNames; }
[[nodiscard]] inline std::string_view to_string(PlanStatus status) { return enum_name(status); }

struct PlannedPath {
  PlanStatus status = PlanStatus::no_path;
  std::vector<std::uint32_t> nodes;       ///< roadmap nodes from start to goal
  std::vector<MotionVisibility> motions;  ///< one per step, in the direction travelled
  double w_occ = 0.0, w_dist = 0.0, weight = 0.0;
  double psi = 0.0;                 ///< longest contiguous loss along the path [m]
  std::size_t iterations = 0;       ///< dynamic planner iterations
  std::size_t evaluated_edges = 0;  ///< edges whose visibility was evaluated for this query
};

/// What the static planner minimises.
enum class PathCriterion {
  weight,        ///< the mixed weight (1 - lambda) w_dist + lambda w_occ
  joint_length,  ///< the shortest-path baseline
};

/// Static planner: Dijkstra over precomputed edge visibility (weigh_edges).
[[nodiscard]] PlannedPath static_plan(const Roadmap& roadmap,
                                      const std::vector<MotionVisibility>& edges,
                                      std::uint32_t start, std::uint32_t goal,
                                      PathCriterion criterion);

/// The shortest-path baseline without precomputed weights: the path of least joint-space
/// length, its visibility evaluated on its own edges only (in parallel).
[[nodiscard]] PlannedPath shortest_plan(const Roadmap& roadmap, const RobotModel& robot,
                                        const VisibilityTarget& target, std::uint32_t start,
                                        std::uint32_t goal, const WeighOptions& options);

/// A complete Dijkstra tree from one source: the cost and predecessor of every node, so every
/// query from that source is answered by walking back from the goal (thesis 4.6: precomputed
/// trees make static queries independent of the roadmap's size).
struct PathTree {
  std::uint32_t source = 0;
  std::vector<double> cost;             ///< infinite where unreachable
  std::vector<std::uint32_t> previous;  ///< predecessor on the cheapest path; source: itself
  /// Nodes from the source to goal; empty when unreachable.
  [[nodiscard]] std::vector<std::uint32_t> path_to(std::uint32_t goal) const;
};

/// The static planner's tree from `source` under the criterion.
[[nodiscard]] PathTree path_tree(const Roadmap& roadmap, const std::vector<MotionVisibility>& edges,
                                 std::uint32_t source, PathCriterion criterion);

/// A static query answered from a precomputed tree (the same path as static_plan).
[[nodiscard]] PlannedPath static_plan(const Roadmap& roadmap,
                                      const std::vector<MotionVisibility>& edges,
                                      const PathTree& tree, std::uint32_t goal);

struct DynamicOptions {
  MotionVisibilityOptions motion;
  double psi_max = 0.05;  ///< [m]
  std::size_t iterations = 25;
  double time_budget_s = std::numeric_limits<double>::infinity();
  /// Polled every iteration and edge evaluation; when it returns true the planner throws
  /// Cancelled. May be empty.
  CancelHook cancelled = {};
};

/// Dynamic planner (Algorithm 7).
[[nodiscard]] PlannedPath dynamic_plan(const Roadmap& roadmap, const RobotModel& robot,
                                       const VisibilityTarget& target, std::uint32_t start,
                                       std::uint32_t goal, const DynamicOptions& options);

/// The node sequence of a minimum-cost path (Dijkstra; ties broken by node index), empty when
/// goal is unreachable. `cost` gives each edge's cost (infinite: not usable). Throws InputError
/// for a negative or NaN cost (as every planner here does for its edge costs).
[[nodiscard]] std::vector<std::uint32_t> cheapest_path(
    const Roadmap& roadmap, std::uint32_t start, std::uint32_t goal,
    const std::function<double(std::uint32_t edge)>& cost);

}  // namespace sightline::planning
