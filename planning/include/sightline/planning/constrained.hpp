#pragma once
/// @file
/// The psi-constrained planner: the path of least cost among those whose every continuous loss
/// of sight is at most psi_max, exact on the roadmap.
///
/// M. A. Baumann, "Path Planning for Improved Target Visibility", MSc thesis, UBC 2009, section
/// 5.3: Algorithm 7 looks for a path with psi <= psi_max by testing candidate shortest paths and
/// rejecting edges; it can give up (iteration limit, no candidates) where such a path exists.
/// This planner solves the same problem exactly, as a resource-constrained shortest path
/// (Irnich and Desaulniers, "Shortest path problems with resource constraints", 2005): a label
/// is (node, loss run still going on when the walk reaches it, cost); a label dominates another
/// at its node when its cost and its run are both no larger; runs are joined across motions by
/// continue_loss, the one step longest_loss folds over a path, so the psi the search bounds is
/// bit for bit the psi every planner reports.
///
/// What is optimised is a walk: a node may be visited more than once (e.g. out into sight and
/// back, to reset a run that the next motion would extend beyond psi_max). An optimal walk never
/// visits a node with a run at least as long as on an earlier visit (cutting that loop leaves a
/// walk no costlier and no longer out of sight), so the search is finite; on the thesis's
/// roadmaps the optimum is almost always a simple path.
///
/// Laziness (Cohen, Phillips and Likhachev, "Planning single-arm manipulations with n-arm
/// robots", 2014: lazy weighted A*): a label is first pushed across an edge with a lower bound of
/// the edge's cost, and the edge's visibility is evaluated only when that label reaches the front
/// of the queue; the queue is ordered by cost plus a consistent lower bound of the cost to the
/// goal (Dijkstra from the goal over the edges' cost bounds, run only as far as the nodes
/// the search reaches need it). So edges whose labels never reach
/// the front are never weighed. Evaluated edges stay in an EdgeVisibilityCache, which can outlive
/// the query (one cache per scene) and be seeded with precomputed weights.
///
/// Proving that no walk exists takes every feasible label to be extended, which on a large
/// roadmap means weighing most of it; but when the start or the goal is walled in by long losses
/// the search from that end runs dry quickly. So a second search, from the goal back to the
/// start (walks read backwards have the same cost and runs), runs beside the first (from its
/// 1024th step on, or its step number E on a roadmap of E < 1024 edges, one step for every four
/// of it) until it reaches the start; its running dry
/// proves infeasibility. Its runs are summed in the opposite order, so it accepts runs up to
/// psi_max plus a rounding margin (1e-9 relative): it is never stricter than the forward search,
/// whose answer alone is returned.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "sightline/geometry/cancellation.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/roadmap.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::planning {

/// The visibility of a roadmap's edges (motion edge.a -> edge.b), each evaluated at most once,
/// on first use. Valid for one roadmap (edges appended later, e.g. by connect_query, may be
/// asked for too), one scene, target and set of visibility options: make a new cache when any
/// of them changes. Not thread-safe.
class EdgeVisibilityCache {
 public:
  /// `evaluate` gives an edge's visibility (called at most once per edge).
  explicit EdgeVisibilityCache(std::function<MotionVisibility(std::uint32_t edge)> evaluate);
  /// Edges evaluated by evaluate_motion with `options` on `roadmap`, whose robot and target
  /// (referenced, not copied) must outlive the cache.
  EdgeVisibilityCache(const Roadmap& roadmap, const RobotModel& robot,
                      const VisibilityTarget& target, const MotionVisibilityOptions& options);
  /// A cache for a roadmap that extends the roadmap of `base`: its first `base_edges` edges are
  /// that roadmap's, in the same order (as with_node and connect_query leave them). Those are
  /// looked up in `base` (and evaluated there when new to it), the others by `evaluate`. `base`
  /// must outlive this cache.
  EdgeVisibilityCache(EdgeVisibilityCache& base, std::size_t base_edges,
                      std::function<MotionVisibility(std::uint32_t edge)> evaluate);

  /// Stores precomputed visibility (weigh_edges) of edges 0 .. weights.size() - 1; they are then
  /// never evaluated.
  void seed(const std::vector<MotionVisibility>& weights);
  [[nodiscard]] bool contains(std::uint32_t edge) const;
  /// The edge's visibility, evaluated now if it was not yet. The reference stays valid for the
  /// cache's lifetime.
  [[nodiscard]] const MotionVisibility& get(std::uint32_t edge);
  /// How many edges `evaluate` was called for (and the base's, for a layered cache).
  [[nodiscard]] std::size_t evaluations() const {
    return evaluations_ + (base_ ? base_->evaluations() : 0);
  }

 private:
  std::function<MotionVisibility(std::uint32_t)> evaluate_;
  EdgeVisibilityCache* base_ = nullptr;  // edges below base_edges_ are its
  std::size_t base_edges_ = 0;
  std::vector<std::uint32_t> slot_;  // per edge: index into motions_, or none
  std::vector<std::unique_ptr<MotionVisibility>> motions_;
  std::size_t evaluations_ = 0;
};

struct ConstrainedOptions {
  /// How the edges' costs are computed and bounded before evaluation (lambda, length metric,
  /// hard mode), and what a cache made by constrained_plan's convenience overload evaluates with.
  MotionVisibilityOptions motion;
  double psi_max = 0.05;  ///< the longest acceptable contiguous loss of sight [m]
  /// What the path minimises: the static planner's mixed weight (default: of the feasible paths,
  /// the one that loses least sight, length breaking near-ties), or joint length (the feasible
  /// path Algorithm 7 is after: its candidates are shortest paths).
  PathCriterion cost = PathCriterion::weight;
  /// Labels kept (each about 40 bytes, plus its queue entries): beyond it the search stops with
  /// PlanStatus::search_limit rather than grow without bound.
  std::size_t max_labels = 2'000'000;
  double time_budget_s = std::numeric_limits<double>::infinity();  ///< then search_limit too
  /// Polled for every label expanded and edge evaluated; throws Cancelled. May be empty.
  CancelHook cancelled = {};
};

struct ConstrainedStats {
  std::size_t labels = 0;      ///< labels created by both searches (the starts' included)
  std::size_t expanded = 0;    ///< labels taken from the queues and extended
  std::size_t dominated = 0;   ///< labels discarded or retired by dominance
  std::size_t infeasible = 0;  ///< extensions discarded because a run exceeded psi_max
  std::size_t evaluated = 0;   ///< edges evaluated by this call (cache misses)
  std::size_t looked_up = 0;   ///< distinct edges whose visibility this call used
};

struct ConstrainedResult {
  /// status success (the optimum), infeasible (proof: no walk of this roadmap from start to
  /// goal keeps every loss of sight <= psi_max), no_path (start and goal disconnected) or
  /// search_limit (the best feasible walk found, not proven optimal, or none). nodes may repeat
  /// (see the file comment); motions, w_occ, w_dist, weight and psi as every planner reports
  /// them (psi by longest_loss); evaluated_edges = stats.evaluated; iterations = stats.expanded.
  PlannedPath path;
  ConstrainedStats stats;
};

/// The psi-constrained planner over the edges of `cache` (see the file comment). Throws
/// InputError for a start or goal beyond the roadmap, psi_max negative or NaN, or a negative or
/// NaN edge cost.
[[nodiscard]] ConstrainedResult constrained_plan(const Roadmap& roadmap, EdgeVisibilityCache& cache,
                                                 std::uint32_t start, std::uint32_t goal,
                                                 const ConstrainedOptions& options);

/// The same with a cache for this query only (edges evaluated with options.motion).
[[nodiscard]] ConstrainedResult constrained_plan(const Roadmap& roadmap, const RobotModel& robot,
                                                 const VisibilityTarget& target,
                                                 std::uint32_t start, std::uint32_t goal,
                                                 const ConstrainedOptions& options);

}  // namespace sightline::planning
