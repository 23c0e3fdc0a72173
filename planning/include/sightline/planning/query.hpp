#pragma once
/// @file
/// One planning query on a roadmap: start and goal (roadmap nodes or configurations connected
/// into the roadmap, thesis section 3.6), answered by one of the planners of planners.hpp, and
/// the answer sampled densely for a controller.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <variant>
#include <vector>

#include "sightline/geometry/enum_names.hpp"
#include "sightline/planning/collision.hpp"
#include "sightline/planning/constrained.hpp"
#include "sightline/planning/densify.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/roadmap.hpp"
#include "sightline/planning/robot_model.hpp"
#include "sightline/planning/shortcut.hpp"

namespace sightline::planning {

/// A start or goal: a roadmap node index, or a configuration to connect into the roadmap.
using QueryEndpoint = std::variant<std::uint32_t, Eigen::VectorXd>;

struct PlanQuery {
  QueryEndpoint start = std::uint32_t{0};
  QueryEndpoint goal = std::uint32_t{0};
};

/// Which end of a query.
enum class QueryEnd { start, goal };

/// Why an endpoint cannot be used (an answer, not an error: the caller words it).
struct EndpointProblem {
  enum class Kind {
    in_collision,  ///< the node or configuration collides in the scene now
    unconnected,   ///< a configuration with no collision-free motion to any of its neighbours
  };
  QueryEnd end = QueryEnd::start;
  Kind kind = Kind::in_collision;
  CollisionChecker::Contact contact;  ///< in_collision: who touches whom
};

struct ConnectedQuery {
  /// The roadmap with each configuration endpoint added as a node (start first), joined by its
  /// collision-free motions to its k nearest nodes (k of the roadmap, at least 1); the new
  /// edges follow the roadmap's own, so edge weights of the roadmap stay valid for them.
  Roadmap roadmap;
  std::uint32_t start = 0, goal = 0;  ///< node indices in `roadmap`
  /// The first endpoint that cannot be used (the start before the goal; the goal is then not
  /// looked at); the other fields are meaningless when set.
  std::optional<EndpointProblem> problem;
};

/// Checks both endpoints in the scene of `checker` (a node too: after a scene change it may
/// collide) and connects configuration endpoints into the roadmap, the start first (so the
/// goal may connect to it). Throws InputError for a node index beyond the roadmap or a
/// configuration with the wrong number of joints.
[[nodiscard]] ConnectedQuery connect_query(const Roadmap& roadmap, const RobotModel& robot,
                                           const CollisionChecker& checker, const PlanQuery& query);

/// The planners a query can be answered with.
enum class Planner {
  static_visibility,   ///< Dijkstra on the precomputed mixed weight (static_plan)
  dynamic_visibility,  ///< Algorithm 7, visibility evaluated lazily (dynamic_plan)
  shortest_path,       ///< the joint-length baseline
  /// the exact psi-constrained planner (constrained_plan), lazy unless weights are given
  constrained,
};

inline constexpr std::pair<Planner, const char*> kPlannerNames[] = {
    {Planner::static_visibility, "static"},
    {Planner::dynamic_visibility, "dynamic"},
    {Planner::shortest_path, "shortest"},
    {Planner::constrained, "constrained"}};
constexpr const auto& enum_names(Planner) { return kPlannerNames; }
[[nodiscard]] inline std::string_view to_string(Planner planner) { return enum_name(planner); }

struct PlanQueryOptions {
  Planner planner = Planner::static_visibility;
  /// The visibility options of every planner (the weights' options for the static planner),
  /// and the threads, progress and cancel hook of the weighing (the dynamic planner polls the
  /// hook too).
  WeighOptions weigh;
  double psi_max = DynamicOptions{}.psi_max;             ///< dynamic and constrained [m]
  std::size_t iterations = DynamicOptions{}.iterations;  ///< dynamic planner
  /// Constrained planner: what it minimises and its label budget (its psi_max, visibility
  /// options and cancel hook are the fields above and below).
  PathCriterion constrained_cost = ConstrainedOptions{}.cost;
  std::size_t max_labels = ConstrainedOptions{}.max_labels;
  /// Shortcutting of the planner's path (shortcut.hpp), on by default; its visibility options,
  /// psi bound and cancel hook are taken from the fields above (weigh.motion, psi_max for the
  /// dynamic planner, weigh.cancelled), so only enabled, attempts and seed are read here.
  ShortcutOptions shortcut;
  /// Dynamic and constrained planners: visibility-driven densification (densify.hpp) when the
  /// answer is not acceptable, within densify.budget nodes (0: off); the new nodes are checked
  /// with the query's checker, their edges weighed lazily with weigh.motion.
  DensifyOptions densify;
  /// Fill QueryAnswer::weights with the weights of every edge of the answer's roadmap: the
  /// given ones, then the others (edges added here, or all when none are given) weighed now,
  /// e.g. to save the densified roadmap with its weights.
  bool all_weights = false;
};

struct QueryAnswer {
  ConnectedQuery connected;  ///< the roadmap the path's node indices refer to
  /// The path; when connected.problem is set, empty with status no_path. evaluated_edges counts
  /// the edges whose visibility this call evaluated (not counting the shortcuts' motions).
  /// Shortened by shortcut_path unless options.shortcut.enabled is false.
  PlannedPath path;
  ShortcutStats shortcut;  ///< what shortcutting did (nothing when off)
  DensifyStats densify;    ///< what densification did (nothing when off or not needed)
  /// options.all_weights: per edge of connected.roadmap, in edge order.
  std::vector<MotionVisibility> weights;
};

/// Connects the query (connect_query) and answers it with options.planner. `weights` are the
/// roadmap's edge weights (weigh_edges, in edge order) or null: the static planner needs them
/// (InputError otherwise); the shortest-path baseline uses them when given (Dijkstra on joint
/// length), else evaluates only its own path's edges; the constrained planner uses them when
/// given, else evaluates lazily; the dynamic planner does not use them.
/// When they are used, the edges that connect configuration endpoints are weighed here
/// (without progress calls). A dynamic or constrained answer that is not acceptable is then
/// densified (options.densify: connected.roadmap receives the new nodes, after the endpoints),
/// and the path shortened (options.shortcut).
[[nodiscard]] QueryAnswer answer_query(const Roadmap& roadmap, const RobotModel& robot,
                                       const CollisionChecker& checker,
                                       const VisibilityTarget& target, const PlanQuery& query,
                                       const std::vector<MotionVisibility>* weights,
                                       const PlanQueryOptions& options);

}  // namespace sightline::planning
