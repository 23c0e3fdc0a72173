// Visibility-driven densification: visible nodes added near the failing stretch, then a retry.

#include "sightline/planning/densify.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "sightline/geometry/error.hpp"
#include "sightline/geometry/frustum.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"

namespace sightline::planning {
namespace {

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  // splitmix64 of the running value: a seed that differs with every input.
  std::uint64_t z = h ^ (v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// How good an answer is, lower better: acceptable, success, a path at a limit, no path.
int rank(const PlannedPath& path, const DensifyOptions& options) {
  if (acceptable(path, options)) return 0;
  if (path.status == PlanStatus::success) return 1;
  return path.nodes.empty() ? 3 : 2;
}

// The configurations where the path's loss runs longer than `bound` begin, are half way and end
// (runs joined across motions as longest_loss joins them).
std::vector<Eigen::VectorXd> stretch_anchors(const Roadmap& roadmap, const RobotModel& robot,
                                             const PlannedPath& path, double bound) {
  std::vector<Eigen::VectorXd> anchors;
  if (path.nodes.size() != path.motions.size() + 1) return anchors;
  struct Piece {
    std::size_t motion;
    double tau_begin, tau_end, arc;
  };
  const auto at = [&](std::size_t motion, double tau) {
    const Eigen::VectorXd& qa = roadmap.nodes()[path.nodes[motion]].q;
    const Eigen::VectorXd qb =
        robot.nearest_equivalent(qa, roadmap.nodes()[path.nodes[motion + 1]].q);
    return Eigen::VectorXd((1.0 - tau) * qa + tau * qb);
  };
  std::vector<Piece> run;
  double length = 0.0;
  const auto close_run = [&] {
    if (!run.empty() && length > bound) {
      anchors.push_back(at(run.front().motion, run.front().tau_begin));
      double half = 0.5 * length;
      for (const Piece& p : run) {
        if (half <= p.arc) {
          const double f = p.arc > 0.0 ? half / p.arc : 0.0;
          anchors.push_back(at(p.motion, p.tau_begin + f * (p.tau_end - p.tau_begin)));
          break;
        }
        half -= p.arc;
      }
      anchors.push_back(at(run.back().motion, run.back().tau_end));
    }
    run.clear();
    length = 0.0;
  };
  for (std::size_t i = 0; i < path.motions.size(); ++i) {
    for (const auto& s : path.motions[i].segments) {
      if (is_visible(s.label)) {
        close_run();
      } else {
        run.push_back({i, s.tau_begin, s.tau_end, s.arc_length});
        length += s.arc_length;
      }
    }
  }
  close_run();
  return anchors;
}

// The anchors of an answer: its failing stretches (every loss run when none is longer than
// psi_max, e.g. when the total loss failed), then the start and the goal.
std::vector<Eigen::VectorXd> anchors_of(const Roadmap& roadmap, const RobotModel& robot,
                                        const PlannedPath& guide, std::uint32_t start,
                                        std::uint32_t goal, double psi_max) {
  auto anchors = stretch_anchors(roadmap, robot, guide, psi_max);
  if (anchors.empty()) anchors = stretch_anchors(roadmap, robot, guide, 0.0);
  anchors.push_back(roadmap.nodes()[start].q);
  anchors.push_back(roadmap.nodes()[goal].q);
  return anchors;
}

class Sampler {
 public:
  Sampler(const RobotModel& robot, const CollisionChecker& checker, const VisibilityTarget& target,
          const MotionVisibilityOptions& motion, const DensifyOptions& options, std::uint64_t seed,
          DensifyStats& stats)
      : robot_(robot),
        checker_(checker),
        target_(target),
        field_of_view_(motion.field_of_view),
        frustum_(robot.mount().field_of_view),
        options_(options),
        rng_(seed),
        stats_(stats) {
    if (!target.boundary && !target.oracle)
      throw InputError("densify: the visibility target has neither a boundary nor an oracle");
  }

  // A collision-free configuration near `anchor` whose sensor sees the target, or none.
  std::optional<Eigen::VectorXd> draw(const Eigen::VectorXd& anchor) {
    std::uniform_real_distribution<double> offset(-options_.radius, options_.radius);
    Eigen::VectorXd q(anchor.size());
    for (std::size_t attempt = 0; attempt < options_.attempts; ++attempt) {
      ++stats_.samples;
      for (Eigen::Index j = 0; j < q.size(); ++j) {
        const Joint& joint = robot_.joints()[static_cast<std::size_t>(j)];
        q[j] = anchor[j] + offset(rng_);
        if (joint.type != Joint::Type::continuous)
          q[j] = std::clamp(q[j], joint.lower, joint.upper);
      }
      if (!sees(robot_.sensor_pose(q))) {
        ++stats_.rejected_unseen;
        continue;
      }
      if (checker_.check(q).collision) {
        ++stats_.rejected_collision;
        continue;
      }
      return q;
    }
    return std::nullopt;
  }

 private:
  bool sees(const Eigen::Isometry3d& X_WS) const {
    if (field_of_view_ && !frustum_.contains(X_WS.inverse() * target_.target_W)) return false;
    const Eigen::Vector3d p_W = X_WS.translation();
    return target_.boundary ? target_.boundary->visible(p_W, target_.index)
                            : !target_.oracle->occluded(p_W, target_.target_W);
  }

  const RobotModel& robot_;
  const CollisionChecker& checker_;
  const VisibilityTarget& target_;
  bool field_of_view_;
  geometry::CameraFrustum frustum_;
  const DensifyOptions& options_;
  std::mt19937_64 rng_;
  DensifyStats& stats_;
};

}  // namespace

bool acceptable(const PlannedPath& path, const DensifyOptions& options) {
  return path.status == PlanStatus::success && path.w_occ <= options.loss_bound;
}

DensifyResult densify_query(const Roadmap& roadmap, const RobotModel& robot,
                            const CollisionChecker& checker, const VisibilityTarget& target,
                            EdgeVisibilityCache& cache, std::uint32_t start, std::uint32_t goal,
                            const PlannedPath& first, const RoadmapPlanner& planner,
                            const ConstrainedOptions& query, const DensifyOptions& options) {
  const auto n = roadmap.nodes().size();
  if (start >= n || goal >= n) {
    throw InputError("densify: start node " + std::to_string(start) + " or goal node " +
                     std::to_string(goal) + " is not among the roadmap's " + std::to_string(n) +
                     " nodes");
  }
  if (!(options.radius > 0.0) || !std::isfinite(options.radius))
    throw InputError("densify: the sampling radius must be a positive number");
  if (options.nodes_per_round == 0) throw InputError("densify: nodes_per_round must be at least 1");
  DensifyResult result;
  result.path = first;
  if (options.budget == 0 || acceptable(first, options)) return result;

  Roadmap dense = roadmap;
  const MotionVisibilityOptions& motion = query.motion;
  // The new edges are weighed on the densified roadmap (its variable outlives the cache, and
  // with_node keeps every earlier edge's index).
  EdgeVisibilityCache layered(
      cache, roadmap.edges().size(), [&dense, &robot, &target, &motion](std::uint32_t e) {
        const auto& edge = dense.edges().at(e);
        const auto& qa = dense.nodes()[edge.a].q;
        return evaluate_motion(robot, target, qa,
                               robot.nearest_equivalent(qa, dense.nodes()[edge.b].q), motion);
      });
  // Where the first answer lost sight; with no path, where the least-weight walk does.
  const auto guide = [&](const PlannedPath& answer) {
    if (!answer.nodes.empty()) return answer;
    ConstrainedOptions relaxed = query;
    relaxed.psi_max = std::numeric_limits<double>::infinity();
    relaxed.cost = PathCriterion::weight;
    auto path = constrained_plan(dense, layered, start, goal, relaxed).path;
    result.stats.evaluated += path.evaluated_edges;
    return path;
  };
  std::vector<Eigen::VectorXd> anchors =
      anchors_of(dense, robot, guide(first), start, goal, query.psi_max);

  DensifyStats& stats = result.stats;
  Sampler sampler(robot, checker, target, motion, options, mix(mix(options.seed, start), goal),
                  stats);
  const std::size_t k = std::max<std::size_t>(roadmap.parameters().k, 1);
  const std::size_t max_rounds =
      2 * ((options.budget + options.nodes_per_round - 1) / options.nodes_per_round);
  std::size_t next = 0;
  PlannedPath current = first;
  for (std::size_t round = 0; round < max_rounds && stats.added_nodes < options.budget; ++round) {
    throw_if_cancelled(query.cancelled);
    const std::size_t wanted =
        std::min(options.nodes_per_round, options.budget - stats.added_nodes);
    std::size_t added = 0;
    for (std::size_t j = 0; j < wanted; ++j) {
      const auto q = sampler.draw(anchors[next++ % anchors.size()]);
      if (!q) continue;
      const auto connections = connect_configuration(dense, robot, checker, *q, k);
      if (connections.empty()) {
        ++stats.unconnected;
        continue;
      }
      dense = with_node(dense, robot, *q, connections);
      ++added;
      stats.added_edges += connections.size();
    }
    stats.added_nodes += added;
    if (added == 0) continue;
    ++stats.rounds;
    current = planner(dense, layered, start, goal);
    stats.evaluated += current.evaluated_edges;
    if (acceptable(current, options)) break;
    if (!current.nodes.empty())
      anchors = anchors_of(dense, robot, current, start, goal, query.psi_max);
  }
  if (stats.added_nodes > 0) result.roadmap = std::move(dense);
  if (rank(current, options) <= rank(first, options)) result.path = std::move(current);
  return result;
}

}  // namespace sightline::planning
