#pragma once
/// @file
/// Shortening a planned path without losing more sight of the target: randomised vertex
/// shortcutting (Geraerts and Overmars, "Creating high-quality paths for motion planning",
/// IJRR 2007, section 3.1) with a visibility-aware acceptance test.
///
/// A shortcut replaces the steps between two path nodes i < j - 1 by the straight joint-space
/// motion from node i to node j. It is accepted only when
/// - the motion passes the conservative CollisionChecker::check_motion,
/// - it is shorter in joint space than the steps it replaces,
/// - the path's w_occ, summed over its motions evaluated by evaluate_motion (the machinery the
///   planners weigh edges with), does not grow, and
/// - the path's longest loss psi does not grow beyond max(psi_max, the path's psi before).
/// So the shortened path is never in collision, never loses sight for longer in total, and a
/// dynamic path that met its psi_max still meets it.
///
/// Why not OMPL's PathSimplifier: its shortcutting accepts by a scalar cost (the mixed weight
/// would trade w_occ for joint length) and cannot express the psi bound, which is a property of
/// the whole path, not a sum over motions. The shortcuts here join path nodes only, so the
/// path's nodes stay nodes of its roadmap (files, pictures and replanning keep working on the
/// roadmap the path refers to); the new motions are in `PlannedPath::motions`, and they need not
/// be roadmap edges.

#include <cstddef>
#include <cstdint>
#include <limits>

#include "sightline/geometry/cancellation.hpp"
#include "sightline/planning/collision.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/roadmap.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::planning {

struct ShortcutOptions {
  bool enabled = true;  ///< off: the planner's path as it is (the thesis's behaviour)
  /// The visibility options the path's motions were evaluated with (the planner's).
  MotionVisibilityOptions motion;
  /// A dynamic path's loss bound [m]: the shortened path's psi stays at most max(psi_max, the
  /// path's psi before). Infinite (static and shortest paths): psi stays at most the path's psi
  /// before.
  double psi_max = std::numeric_limits<double>::infinity();
  std::size_t attempts = 60;  ///< random node pairs tried (after the start-to-goal pair)
  std::uint64_t seed = 1;     ///< of the node pairs tried
  CancelHook cancelled = {};  ///< polled before every attempt; throws Cancelled
};

/// What shortcutting did to one path.
struct ShortcutStats {
  std::size_t attempts = 0;  ///< node pairs tried
  std::size_t accepted = 0;  ///< shortcuts taken
  std::size_t rejected_collision = 0, rejected_visibility = 0;
  std::size_t evaluated_motions = 0;                           ///< evaluate_motion calls
  double joint_length_before = 0.0, joint_length_after = 0.0;  ///< [rad, m]
};

struct ShortcutResult {
  PlannedPath path;  ///< nodes of the same roadmap, motions along the new path
  ShortcutStats stats;
};

/// Shortens `path` (a path of `roadmap`, one motion per step in the direction travelled, as the
/// planners return it; see the file comment). A path of status no_path or with fewer than three
/// nodes is returned unchanged, as is every path when options.enabled is false. Deterministic:
/// the same inputs and seed give the same path. Throws InputError when `path` is not a path of
/// `roadmap`.
[[nodiscard]] ShortcutResult shortcut_path(const Roadmap& roadmap, const RobotModel& robot,
                                           const CollisionChecker& checker,
                                           const VisibilityTarget& target, const PlannedPath& path,
                                           const ShortcutOptions& options);

/// The joint-space length of a path of `roadmap` (continuous joints the short way round).
[[nodiscard]] double path_joint_length(const Roadmap& roadmap, const RobotModel& robot,
                                       const PlannedPath& path);

}  // namespace sightline::planning
