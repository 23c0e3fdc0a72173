// Visibility-preserving vertex shortcutting of planned paths (shortcut.hpp).

#include "sightline/planning/shortcut.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "sightline/geometry/error.hpp"

namespace sightline::planning {
namespace {

struct Totals {
  double w_occ = 0.0, w_dist = 0.0, weight = 0.0;
};

// Summed in path order, as the planners sum them, so that a comparison of two paths' totals is
// a comparison of the numbers they report.
Totals totals_of(const std::vector<MotionVisibility>& motions) {
  Totals t;
  for (const auto& m : motions) {
    t.w_occ += m.w_occ;
    t.w_dist += m.w_dist;
    t.weight += m.weight;
  }
  return t;
}

void check_path(const Roadmap& roadmap, const PlannedPath& path) {
  if (!path.nodes.empty() && path.nodes.size() != path.motions.size() + 1)
    throw InputError("shortcut: the path needs one motion per step");
  for (std::uint32_t n : path.nodes) {
    if (n >= roadmap.nodes().size())
      throw InputError("shortcut: path node " + std::to_string(n) + " is not among the roadmap's " +
                       std::to_string(roadmap.nodes().size()) + " nodes");
  }
}

}  // namespace

double path_joint_length(const Roadmap& roadmap, const RobotModel& robot, const PlannedPath& path) {
  check_path(roadmap, path);
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < path.nodes.size(); ++i) {
    length += robot.joint_distance(roadmap.nodes()[path.nodes[i]].q,
                                   roadmap.nodes()[path.nodes[i + 1]].q);
  }
  return length;
}

ShortcutResult shortcut_path(const Roadmap& roadmap, const RobotModel& robot,
                             const CollisionChecker& checker, const VisibilityTarget& target,
                             const PlannedPath& path, const ShortcutOptions& options) {
  check_path(roadmap, path);
  ShortcutResult result{path, {}};
  result.stats.joint_length_before = result.stats.joint_length_after =
      path_joint_length(roadmap, robot, path);
  if (!options.enabled || path.status == PlanStatus::no_path || path.nodes.size() < 3)
    return result;

  std::vector<std::uint32_t> nodes = path.nodes;
  std::vector<MotionVisibility> motions = path.motions;
  auto q_of = [&](std::uint32_t n) -> const Eigen::VectorXd& { return roadmap.nodes()[n].q; };
  std::vector<double> step;  // joint length of each step
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i)
    step.push_back(robot.joint_distance(q_of(nodes[i]), q_of(nodes[i + 1])));

  const double psi_before = longest_loss(motions);
  const double psi_bound =
      std::isfinite(options.psi_max) ? std::max(options.psi_max, psi_before) : psi_before;
  Totals current = totals_of(motions);

  // Our own mapping from the generator's numbers, so every platform tries the same pairs
  // (std::uniform_int_distribution is implementation-defined).
  std::mt19937_64 rng(options.seed);
  ShortcutStats& stats = result.stats;
  // A motion and its collision check depend on its two end nodes alone: a pair drawn again (the
  // draws repeat on short paths) is judged from what it gave the first time.
  struct Tried {
    MotionVisibility motion;
    std::optional<bool> collides;  // checked only once the visibility test passed
  };
  std::map<std::pair<std::uint32_t, std::uint32_t>, Tried> tried;
  for (std::size_t attempt = 0; attempt <= options.attempts && nodes.size() >= 3; ++attempt) {
    throw_if_cancelled(options.cancelled);
    std::size_t i = 0, j = nodes.size() - 1;  // the first attempt: start to goal directly
    if (attempt > 0) {
      i = static_cast<std::size_t>(rng() % nodes.size());
      j = static_cast<std::size_t>(rng() % nodes.size());
      if (i > j) std::swap(i, j);
    }
    ++stats.attempts;
    if (j < i + 2) continue;
    const Eigen::VectorXd& qa = q_of(nodes[i]);
    const double length = robot.joint_distance(qa, q_of(nodes[j]));
    double replaced = 0.0;
    for (std::size_t s = i; s < j; ++s) replaced += step[s];
    if (!(length < replaced)) continue;

    const Eigen::VectorXd qb = robot.nearest_equivalent(qa, q_of(nodes[j]));
    auto [at, first_time] = tried.try_emplace({nodes[i], nodes[j]});
    if (first_time) {
      at->second.motion = evaluate_motion(robot, target, qa, qb, options.motion);
      ++stats.evaluated_motions;
    }
    std::vector<MotionVisibility> candidate;
    candidate.reserve(motions.size() - (j - i) + 1);
    candidate.insert(candidate.end(), motions.begin(), motions.begin() + static_cast<long>(i));
    candidate.push_back(at->second.motion);
    candidate.insert(candidate.end(), motions.begin() + static_cast<long>(j), motions.end());
    const Totals shortened = totals_of(candidate);
    if (!(shortened.w_occ <= current.w_occ) || !(longest_loss(candidate) <= psi_bound)) {
      ++stats.rejected_visibility;
      continue;
    }
    if (!at->second.collides) at->second.collides = checker.check_motion(qa, qb).collision;
    if (*at->second.collides) {
      ++stats.rejected_collision;
      continue;
    }
    ++stats.accepted;
    motions = std::move(candidate);
    current = shortened;
    nodes.erase(nodes.begin() + static_cast<long>(i) + 1, nodes.begin() + static_cast<long>(j));
    step.erase(step.begin() + static_cast<long>(i) + 1, step.begin() + static_cast<long>(j));
    step[i] = length;
  }

  PlannedPath& out = result.path;
  out.nodes = std::move(nodes);
  out.motions = std::move(motions);
  out.w_occ = current.w_occ;
  out.w_dist = current.w_dist;
  out.weight = current.weight;
  out.psi = longest_loss(out.motions);
  stats.joint_length_after = path_joint_length(roadmap, robot, out);
  return result;
}

}  // namespace sightline::planning
