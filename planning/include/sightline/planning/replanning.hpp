#pragma once
/// @file
/// Planning after the scene changed: what a scene change invalidates, and only that redone.
///
/// Occluders are compared by id (a changed mesh counts as moved). The boundary is updated in
/// place, rebuilding only the changed occluders' components. Roadmap nodes and edges that now
/// collide with new or moved obstacles are removed (node indices stay). Of the static planner's
/// edge weights, only those of edges whose sensor can enter or touch the shadow of a changed
/// occluder -- before or after the change -- are recomputed.
///
/// Why the rest stay exact, not approximately right: an edge's visibility under the adaptive
/// evaluator is a function of the exact labels at its samples and of where its bisection
/// stops. An interval is split until it is settled (d1 + d2 > delta: no crossing inside) or its
/// arc bound falls below epsilon; the intervals holding a label change are never settled, so
/// they are always split down to the same dyadic intervals, chosen by the bound alone. If the
/// sensor never enters a changed shadow, every label along the edge is the same in both
/// scenes, so the crossings, segments and penalties are identical; only the evaluation counts
/// differ. The screen that decides this is conservative in the same way: it bisects the edge
/// against a boundary of the changed occluders alone and flags the edge as soon as a sample
/// lies in one of their shadows or an interval near their boundary cannot be settled above
/// epsilon.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sightline/geometry/cancellation.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/geometry/scene.hpp"
#include "sightline/planning/collision.hpp"
#include "sightline/planning/edge_weights.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::planning {

/// How two occluder sets differ, by id (each list sorted).
struct OccluderChanges {
  std::vector<std::string> added, moved, removed, unchanged;
  [[nodiscard]] bool empty() const { return added.empty() && moved.empty() && removed.empty(); }
};

[[nodiscard]] OccluderChanges compare_occluders(const std::vector<geometry::Occluder>& before,
                                                const std::vector<geometry::Occluder>& after);

/// Applies the changes to a boundary built from `before`, rebuilding only the changed
/// occluders' components; returns the number of components built.
std::size_t apply_changes(geometry::OcclusionBoundary& boundary, const OccluderChanges& changes,
                          const std::vector<geometry::Occluder>& after);

/// The changed occluders, before (removed and moved) and after (added and moved), with ids
/// made distinct ("before:ID", "after:ID"): the shadows an edge must keep clear of.
[[nodiscard]] std::vector<geometry::Occluder> changed_occluders(
    const std::vector<geometry::Occluder>& before, const std::vector<geometry::Occluder>& after,
    const OccluderChanges& changes);

/// The changed occluders as they are now (added and moved), ids "after:ID" as in
/// changed_occluders(): the new or moved obstacles a scene change brings.
[[nodiscard]] std::vector<geometry::Occluder> changed_occluders_now(
    const std::vector<geometry::Occluder>& after, const OccluderChanges& changes);

/// Flags the edges whose sensor motion can enter or touch a shadow of `changed` (a boundary of
/// changed_occluders() for the target), by the conservative bisection of the file comment
/// with options.epsilon, options.bound and options.max_depth. In parallel; throws Cancelled
/// when `cancelled` (polled per edge) returns true.
[[nodiscard]] std::vector<bool> edges_reaching(const Roadmap& roadmap, const RobotModel& robot,
                                               const geometry::OcclusionBoundary& changed,
                                               const MotionVisibilityOptions& options,
                                               std::size_t threads = 0,
                                               const CancelHook& cancelled = {});

/// Flags the edges that collide (either node or the motion) under `checker`, e.g. one holding
/// only the obstacles a change added or moved. In parallel; throws Cancelled when `cancelled`
/// (polled per node and edge) returns true.
[[nodiscard]] std::vector<bool> colliding_edges(const Roadmap& roadmap, const RobotModel& robot,
                                                const CollisionChecker& checker,
                                                std::size_t threads = 0,
                                                const CancelHook& cancelled = {});

struct SceneUpdateStats {
  std::size_t edges_before = 0;
  std::size_t edges_invalidated = 0;  ///< removed: they collide now
  std::size_t nodes_isolated = 0;     ///< nodes left without edges by the removal
  std::size_t edges_reweighed = 0;    ///< their sensor motion can reach a changed shadow
  std::size_t edges_reused = 0;
  double collision_s = 0.0, screen_s = 0.0, weigh_s = 0.0;
};

struct SceneUpdate {
  Roadmap roadmap;                  ///< without the colliding edges
  EdgeWeights weights;              ///< for the new roadmap and scene
  std::vector<std::uint32_t> kept;  ///< old index of each remaining edge
  SceneUpdateStats stats;
};

/// Updates a roadmap and its edge weights to a changed scene: `after` are the occluders now
/// (the weights hold the ones before), `boundary` the boundary of `after` for the weights'
/// target (apply_changes), `obstacles` a checker of the new or moved obstacles (or null when
/// no obstacle changed). The result equals weighing the new roadmap from scratch, evaluation
/// counts aside.
[[nodiscard]] SceneUpdate update_for_scene_change(
    const Roadmap& roadmap, const EdgeWeights& weights, const RobotModel& robot,
    const std::vector<geometry::Occluder>& after, const geometry::OcclusionBoundary& boundary,
    const CollisionChecker* obstacles, const WeighOptions& options);

struct ReplanOptions {
  /// The weighing of the changed edges; its motion options must be the weights' options.
  WeighOptions weigh;
  /// For the boundary of the scene before, built from the weights' occluders and target.
  geometry::OcclusionBoundary::Options boundary;
  /// The robot's allowed pairs (self_collision is turned off: only obstacles changed).
  CollisionChecker::Options collision;
  std::string source = "roadmap";  ///< names the roadmap in check_scene's messages
};

struct ReplanResult {
  /// The roadmap without the edges that collide now, recording every obstacle of the scene
  /// now as checked (rechecked), and its edge weights in the scene now.
  SceneUpdate update;
  OccluderChanges changes;
  /// The boundary of the occluders now for the weights' target, updated from the scene before.
  geometry::OcclusionBoundary boundary;
  std::size_t components_rebuilt = 0;  ///< of boundary.components()
  double boundary_s = 0.0;
};

/// A roadmap and its edge weights brought to a changed scene, redoing only what the change can
/// reach: the boundary of the weights' occluders updated to `occluders_now` (apply_changes);
/// the edges removed that collide with an obstacle the change brought: the obstacles of
/// `obstacles_now` that the roadmap was not checked against (unchecked_obstacles), the changed
/// occluders now (changed_occluders_now) and `changed_obstacles`; the edges re-weighed whose
/// sensor can reach a changed shadow (update_for_scene_change). Throws InputError when the
/// weights are not the roadmap's or were computed with other options than options.weigh, or
/// when the updated roadmap is still not valid in `obstacles_now` (check_scene).
[[nodiscard]] ReplanResult replan_after_change(
    const Roadmap& roadmap, const EdgeWeights& weights, const RobotModel& robot,
    const Environment& obstacles_now, const std::vector<geometry::Occluder>& occluders_now,
    const std::vector<geometry::Occluder>& changed_obstacles, const ReplanOptions& options);

}  // namespace sightline::planning
