// Scene changes: occluder comparison, boundary update, the conservative edge screen, collision
// invalidation and the incremental re-weighting (see replanning.hpp).

#include "sightline/planning/replanning.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <optional>

#include "sightline/geometry/error.hpp"

namespace sightline::planning {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Runs body(i) for i in [0, n) on `threads` threads (0: all cores), polling `cancelled` per i.
template <typename Body>
void parallel(std::size_t n, std::size_t threads, const CancelHook& cancelled, const Body& body) {
  tbb::task_arena arena(threads == 0 ? tbb::this_task_arena::max_concurrency()
                                     : static_cast<int>(threads));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 8), [&](const auto& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        throw_if_cancelled(cancelled);
        body(i);
      }
    });
  });
}

std::map<std::string, const geometry::Occluder*> by_id(
    const std::vector<geometry::Occluder>& occluders) {
  std::map<std::string, const geometry::Occluder*> out;
  for (const auto& o : occluders) out[o.id] = &o;
  return out;
}

// Whether the sensor's motion qa -> qb can enter or touch a shadow of `changed`.
bool reaches(const RobotModel& robot, const geometry::OcclusionBoundary& changed,
             const Eigen::VectorXd& qa, const Eigen::VectorXd& qb,
             const MotionVisibilityOptions& options) {
  struct Sample {
    double tau, distance;
  };
  bool inside = false;
  auto sample = [&](double tau) {
    const Eigen::Vector3d p = robot.sensor_pose((1.0 - tau) * qa + tau * qb).translation();
    inside = inside || !changed.visible(p, 0);
    return Sample{tau, changed.distance(p, 0)};
  };
  auto bound = [&](double t1, double t2) {
    const auto b = robot.segment_bounds((1.0 - t1) * qa + t1 * qb, (1.0 - t2) * qa + t2 * qb);
    return options.bound == MotionVisibilityOptions::Bound::worst_case ? b.worst_case
                                                                       : b.pose_aware;
  };
  struct Interval {
    Sample a, b;
    int depth;
  };
  std::vector<Interval> stack{{sample(0.0), sample(1.0), 0}};
  while (!stack.empty() && !inside) {
    const Interval iv = stack.back();
    stack.pop_back();
    const double delta = bound(iv.a.tau, iv.b.tau);
    if (iv.a.distance + iv.b.distance > delta)
      continue;  // the arc keeps clear of the changed boundary
    if (delta <= options.epsilon || iv.depth >= options.max_depth) return true;
    const Sample m = sample(0.5 * (iv.a.tau + iv.b.tau));
    stack.push_back({m, iv.b, iv.depth + 1});
    stack.push_back({iv.a, m, iv.depth + 1});
  }
  return inside;
}

}  // namespace

OccluderChanges compare_occluders(const std::vector<geometry::Occluder>& before,
                                  const std::vector<geometry::Occluder>& after) {
  const auto old_ids = by_id(before), new_ids = by_id(after);
  OccluderChanges c;
  for (const auto& [id, o] : new_ids) {
    const auto it = old_ids.find(id);
    if (it == old_ids.end()) {
      c.added.push_back(id);
    } else if (it->second->mesh.vertices == o->mesh.vertices &&
               it->second->mesh.triangles == o->mesh.triangles) {
      c.unchanged.push_back(id);
    } else {
      c.moved.push_back(id);
    }
  }
  for (const auto& [id, o] : old_ids) {
    if (!new_ids.count(id)) c.removed.push_back(id);
  }
  return c;
}

std::size_t apply_changes(geometry::OcclusionBoundary& boundary, const OccluderChanges& changes,
                          const std::vector<geometry::Occluder>& after) {
  for (const auto& id : changes.removed) boundary.remove_occluder(id);
  const auto now = by_id(after);
  std::size_t built = 0;
  for (const auto* list : {&changes.added, &changes.moved}) {
    for (const auto& id : *list) built += boundary.set_occluder(*now.at(id));
  }
  return built;
}

std::vector<geometry::Occluder> changed_occluders(const std::vector<geometry::Occluder>& before,
                                                  const std::vector<geometry::Occluder>& after,
                                                  const OccluderChanges& changes) {
  const auto old_ids = by_id(before);
  std::vector<geometry::Occluder> out;
  for (const auto* list : {&changes.removed, &changes.moved}) {
    for (const auto& id : *list) out.push_back({"before:" + id, old_ids.at(id)->mesh});
  }
  for (auto& o : changed_occluders_now(after, changes)) out.push_back(std::move(o));
  return out;
}

std::vector<geometry::Occluder> changed_occluders_now(const std::vector<geometry::Occluder>& after,
                                                      const OccluderChanges& changes) {
  const auto new_ids = by_id(after);
  std::vector<geometry::Occluder> out;
  for (const auto* list : {&changes.added, &changes.moved}) {
    for (const auto& id : *list) out.push_back({"after:" + id, new_ids.at(id)->mesh});
  }
  return out;
}

std::vector<bool> edges_reaching(const Roadmap& roadmap, const RobotModel& robot,
                                 const geometry::OcclusionBoundary& changed,
                                 const MotionVisibilityOptions& options, std::size_t threads,
                                 const CancelHook& cancelled) {
  const auto& edges = roadmap.edges();
  std::vector<char> flags(edges.size(), 0);  // not vector<bool>: written concurrently
  parallel(edges.size(), threads, cancelled, [&](std::size_t e) {
    const auto& qa = roadmap.nodes()[edges[e].a].q;
    flags[e] = reaches(robot, changed, qa,
                       robot.nearest_equivalent(qa, roadmap.nodes()[edges[e].b].q), options);
  });
  return {flags.begin(), flags.end()};
}

std::vector<bool> colliding_edges(const Roadmap& roadmap, const RobotModel& robot,
                                  const CollisionChecker& checker, std::size_t threads,
                                  const CancelHook& cancelled) {
  const auto& nodes = roadmap.nodes();
  const auto& edges = roadmap.edges();
  std::vector<char> node_collides(nodes.size(), 0), edge_collides(edges.size(), 0);
  parallel(nodes.size(), threads, cancelled,
           [&](std::size_t n) { node_collides[n] = checker.check(nodes[n].q).collision; });
  parallel(edges.size(), threads, cancelled, [&](std::size_t e) {
    const auto& [a, b, length] = edges[e];
    edge_collides[e] =
        node_collides[a] || node_collides[b] ||
        checker.check_motion(nodes[a].q, robot.nearest_equivalent(nodes[a].q, nodes[b].q))
            .collision;
  });
  return {edge_collides.begin(), edge_collides.end()};
}

SceneUpdate update_for_scene_change(const Roadmap& roadmap, const EdgeWeights& weights,
                                    const RobotModel& robot,
                                    const std::vector<geometry::Occluder>& after,
                                    const geometry::OcclusionBoundary& boundary,
                                    const CollisionChecker* obstacles,
                                    const WeighOptions& options) {
  if (weights.roadmap_digest != roadmap_digest(roadmap) ||
      weights.edges.size() != roadmap.edges().size()) {
    throw InputError("scene update: the edge weights belong to another roadmap");
  }
  if (!same_results(weights.options, options.motion)) {
    throw InputError(
        "scene update: the edge weights were computed with other visibility options; weigh again");
  }
  if (boundary.targets().size() != 1 || boundary.targets()[0] != weights.target_W) {
    throw InputError("scene update: the boundary is not for the edge weights' target");
  }
  SceneUpdate update;
  update.stats.edges_before = roadmap.edges().size();

  auto start = Clock::now();
  std::vector<bool> remove(roadmap.edges().size(), false);
  if (obstacles)
    remove = colliding_edges(roadmap, robot, *obstacles, options.threads, options.cancelled);
  update.roadmap = without_edges(roadmap, remove, &update.kept);
  update.stats.edges_invalidated = roadmap.edges().size() - update.roadmap.edges().size();
  for (std::size_t n = 0; n < roadmap.nodes().size(); ++n) {
    if (!roadmap.adjacency()[n].empty() && update.roadmap.adjacency()[n].empty())
      ++update.stats.nodes_isolated;
  }
  update.stats.collision_s = seconds_since(start);

  start = Clock::now();
  const OccluderChanges changes = compare_occluders(weights.occluders, after);
  std::vector<std::uint32_t> redo;
  if (!changes.empty()) {
    const geometry::OcclusionBoundary changed(changed_occluders(weights.occluders, after, changes),
                                              {weights.target_W}, boundary.options());
    const auto reach = edges_reaching(update.roadmap, robot, changed, options.motion,
                                      options.threads, options.cancelled);
    for (std::uint32_t e = 0; e < reach.size(); ++e) {
      if (reach[e]) redo.push_back(e);
    }
  }
  update.stats.screen_s = seconds_since(start);

  start = Clock::now();
  update.weights = {roadmap_digest(update.roadmap), weights.target_W, weights.options, after, {}};
  update.weights.edges.reserve(update.kept.size());
  for (std::uint32_t old : update.kept) update.weights.edges.push_back(weights.edges[old]);
  const VisibilityTarget target{&boundary, nullptr, 0, weights.target_W};
  auto fresh = weigh_edges(update.roadmap, robot, target, options, redo);
  for (std::size_t i = 0; i < redo.size(); ++i) update.weights.edges[redo[i]] = std::move(fresh[i]);
  update.stats.edges_reweighed = redo.size();
  update.stats.edges_reused = update.kept.size() - redo.size();
  update.stats.weigh_s = seconds_since(start);
  return update;
}

ReplanResult replan_after_change(const Roadmap& roadmap, const EdgeWeights& weights,
                                 const RobotModel& robot, const Environment& obstacles_now,
                                 const std::vector<geometry::Occluder>& occluders_now,
                                 const std::vector<geometry::Occluder>& changed_obstacles,
                                 const ReplanOptions& options) {
  const auto begin = Clock::now();
  geometry::OcclusionBoundary boundary(weights.occluders, {weights.target_W}, options.boundary);
  OccluderChanges changes = compare_occluders(weights.occluders, occluders_now);
  const std::size_t rebuilt = apply_changes(boundary, changes, occluders_now);
  const double boundary_s = seconds_since(begin);

  Environment changed = unchecked_obstacles(roadmap, obstacles_now);
  for (auto& o : changed_occluders_now(occluders_now, changes))
    changed.meshes.push_back(std::move(o));
  changed.meshes.insert(changed.meshes.end(), changed_obstacles.begin(), changed_obstacles.end());
  std::optional<CollisionChecker> obstacles;
  if (!changed.meshes.empty() || changed.octree) {
    CollisionChecker::Options collision = options.collision;
    collision.self_collision = false;
    obstacles.emplace(robot, changed, collision);
  }
  SceneUpdate update = update_for_scene_change(roadmap, weights, robot, occluders_now, boundary,
                                               obstacles ? &*obstacles : nullptr, options.weigh);
  update.roadmap = rechecked(update.roadmap, obstacles_now, changed);
  check_scene(update.roadmap, robot, obstacles_now, SceneMatch::same, options.source);
  update.weights.roadmap_digest = roadmap_digest(update.roadmap);
  return {std::move(update), std::move(changes), std::move(boundary), rebuilt, boundary_s};
}

}  // namespace sightline::planning
