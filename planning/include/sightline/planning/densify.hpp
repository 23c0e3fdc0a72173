#pragma once
/// @file
/// Visibility-driven densification: when a query has no acceptable path on the roadmap, nodes
/// whose sensor sees the target are added near the stretch where sight is lost, and the query is
/// retried.
///
/// M. A. Baumann, "Path Planning for Improved Target Visibility", MSc thesis, UBC 2009, sections
/// 5.3 and 7.2: Algorithm 7 gives up when no candidate path keeps psi <= psi_max, and the thesis
/// names a sparse roadmap near the occluders as the cause. The exact planner (constrained.hpp)
/// turns "gives up" into a proof that this roadmap has no such path; densification then changes
/// the roadmap where the proof bites, in the manner of visibility-based PRM sampling (Siméon,
/// Laumond and Nissoux, "Visibility-based probabilistic roadmaps", 2000) and of the PRM's
/// expansion step (Kavraki et al. 1996): samples near the difficult part, kept when they are
/// useful there.
///
/// Where: the guide is the failing answer's path when it has one (the dynamic planner's best
/// candidate, the constrained search's best walk at its limit), otherwise the least-weight walk
/// without the psi bound (constrained_plan with psi_max infinite, over the same lazy edges). Its
/// loss runs longer than psi_max (all its loss runs when the bound that failed was the total
/// loss) are the failing stretches; the configurations where each begins, ends and is half way
/// are the anchors, and the start and the goal follow them. Each added node is drawn uniformly in
/// a joint box around an anchor (anchors taken in turn), within the joint limits, and kept when
/// it is collision-free and its sensor sees the target (in line of sight of the boundary, or the
/// oracle when there is no boundary, and inside the camera frustum when the visibility options
/// use the field of view), and joins the roadmap by connect_configuration (the roadmap's own
/// neighbour rule and k). Only the new edges are weighed, lazily through an EdgeVisibilityCache
/// layered over the caller's; the query is retried after every round of nodes, with anchors from
/// the new answer when it has a path, until the answer is acceptable or the node budget is spent.
///
/// Nodes are only added, never removed, and the new nodes and edges come after the roadmap's
/// own (indices unchanged), so every walk of the roadmap is a walk of the densified one: an exact
/// planner never loses a feasible answer by densification, and the answer returned is the last
/// one, or the first when no retry did better. The samples are drawn from a generator seeded by
/// options.seed and the query's start and goal: the result is the same for any thread count and
/// for the same query in any order.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>

#include "sightline/planning/collision.hpp"
#include "sightline/planning/constrained.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/roadmap.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::planning {

struct DensifyOptions {
  std::size_t budget = 0;           ///< nodes added per query at most; 0: no densification
  std::size_t nodes_per_round = 4;  ///< nodes added before each retry
  std::size_t attempts = 60;        ///< samples drawn per node, at most
  double radius = 0.2;              ///< [rad or m] half-width of the joint box around an anchor
  /// [m] An answer is acceptable when its status is success and its w_occ (distance without
  /// sight) is at most this.
  double loss_bound = std::numeric_limits<double>::infinity();
  std::uint64_t seed = 1;  ///< mixed with the query's start and goal
};

struct DensifyStats {
  std::size_t rounds = 0;              ///< retries
  std::size_t added_nodes = 0;         ///< nodes added (each with at least one edge)
  std::size_t added_edges = 0;         ///< their edges
  std::size_t samples = 0;             ///< configurations drawn
  std::size_t rejected_collision = 0;  ///< drawn in collision
  std::size_t rejected_unseen = 0;     ///< collision-free but not seeing the target
  std::size_t unconnected = 0;         ///< kept, but no free motion to a neighbour
  /// Edges evaluated by the retries and the guide (the planners' evaluated_edges summed)
  std::size_t evaluated = 0;
};

/// The planner a query is answered and retried with, on `roadmap` whose edges' visibility
/// `cache` gives (the planner may evaluate edges its own way and ignore it).
using RoadmapPlanner = std::function<PlannedPath(const Roadmap& roadmap, EdgeVisibilityCache& cache,
                                                 std::uint32_t start, std::uint32_t goal)>;

struct DensifyResult {
  /// The roadmap with the added nodes and edges after its own; empty when none were added.
  std::optional<Roadmap> roadmap;
  /// The answer on it (or the first answer, when nothing better was found); its evaluated_edges
  /// are its own search's (the first answer's, or the last retry's).
  PlannedPath path;
  DensifyStats stats;
};

/// Whether an answer needs no densification: success with w_occ <= options.loss_bound.
[[nodiscard]] bool acceptable(const PlannedPath& path, const DensifyOptions& options);

/// Densifies `roadmap` for one query whose first answer `first` (by `planner`) is not acceptable,
/// and retries (see the file comment). `cache` holds the visibility of the roadmap's edges (it
/// is extended, never changed); `checker` tests the new nodes and edges (the roadmap's scene);
/// `query` gives the psi_max beyond which a loss run fails, the visibility options (the field
/// of view test of the new nodes) and what the guide minimises (found with psi_max lifted, within
/// its label budget and cancel hook). Returns
/// `first` unchanged, with no roadmap, when the answer is acceptable or options.budget is 0.
/// Throws InputError for a start or goal beyond the roadmap or a non-positive radius.
[[nodiscard]] DensifyResult densify_query(
    const Roadmap& roadmap, const RobotModel& robot, const CollisionChecker& checker,
    const VisibilityTarget& target, EdgeVisibilityCache& cache, std::uint32_t start,
    std::uint32_t goal, const PlannedPath& first, const RoadmapPlanner& planner,
    const ConstrainedOptions& query, const DensifyOptions& options);

}  // namespace sightline::planning
