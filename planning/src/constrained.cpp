// The psi-constrained planner: lazy label-setting A* over (node, current loss run, cost).

#include "sightline/planning/constrained.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <queue>
#include <string>

#include "sightline/geometry/error.hpp"

namespace sightline::planning {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kBackwardRate = 4;
constexpr std::size_t kBackwardDelay = 1024;

// A bound computed from the roadmap alone must never exceed what the edge's evaluation gives:
// the stored joint length may differ from RobotModel::joint_distance by check_robot's tolerance
// (1e-9 relative), and a chord from the arc summed over sampled chords by rounding.
double deflated(double length) { return std::max(0.0, length - 4e-9 * (1.0 + length)); }

struct Label {
  double cost = 0.0;  // from the start
  double run = 0.0;   // the loss run going on at `node` [m]
  std::uint32_t node = 0;
  std::uint32_t parent = kNone;  // label index
  std::uint32_t edge = kNone;    // the edge from the parent's node
  bool alive = true;             // not dominated
};

// A queue entry: a label (edge == kNone), or a label to be extended across an edge whose
// visibility is not known yet (key from the edge's cost bound).
struct Entry {
  double key = 0.0;
  std::uint64_t order = 0;  // first pushed first among equal keys: deterministic
  std::uint32_t label = 0;
  std::uint32_t edge = kNone;
  bool operator>(const Entry& other) const {
    return key != other.key ? key > other.key : order > other.order;
  }
};

class Search {
 public:
  Search(const Roadmap& roadmap, EdgeVisibilityCache& cache, std::uint32_t goal,
         const ConstrainedOptions& options, double psi_limit)
      : roadmap_(roadmap),
        cache_(cache),
        goal_(goal),
        options_(options),
        psi_limit_(psi_limit),
        at_node_(roadmap.nodes().size()),
        used_(roadmap.edges().size(), 0) {}

  enum class Step { running, found, exhausted };

  // Starts at `start`; false when the goal cannot be reached from it at all.
  bool begin(std::uint32_t start) {
    h_.assign(roadmap_.nodes().size(), kInf);
    settled_.assign(roadmap_.nodes().size(), 0);
    h_[goal_] = 0.0;
    h_queue_.emplace(0.0, goal_);
    const double h_start = heuristic(start);
    if (!(h_start < kInf)) return false;
    labels_.push_back({0.0, 0.0, start, kNone, kNone, true});
    at_node_[start].push_back(0);
    push({h_start, 0, 0, kNone});
    return true;
  }

  // One entry taken from the queue: found when it is a label at the goal (the optimum).
  Step step() {
    while (!queue_.empty()) {
      const Entry entry = queue_.top();
      queue_.pop();
      if (!labels_[entry.label].alive) continue;  // its dominator's extensions dominate its own
      if (entry.edge != kNone) {
        extend(entry.label, entry.edge);
        return Step::running;
      }
      if (labels_[entry.label].node == goal_) {
        found_ = entry.label;
        return Step::found;
      }
      expand(entry.label);
      return Step::running;
    }
    return Step::exhausted;
  }

  [[nodiscard]] std::size_t size() const { return labels_.size() + queue_.size(); }
  [[nodiscard]] std::size_t expanded() const { return stats_.expanded; }
  [[nodiscard]] const ConstrainedStats& stats() const { return stats_; }
  [[nodiscard]] std::size_t labels() const { return labels_.size(); }
  [[nodiscard]] const std::vector<char>& used() const { return used_; }

  // The walk of the label found (the best goal label seen when none was).
  void fill(PlannedPath& path) {
    const std::uint32_t label = found_ != kNone ? found_ : best_goal_;
    if (label != kNone) fill(path, label);
  }

 private:
  std::uint32_t other_end(std::uint32_t e, std::uint32_t u) const {
    const auto& edge = roadmap_.edges()[e];
    return edge.a == u ? edge.b : edge.a;
  }

  // What the edge costs, once its visibility is known.
  double cost(std::uint32_t e, const MotionVisibility& m) const {
    const double c =
        options_.cost == PathCriterion::weight ? m.weight : roadmap_.edges()[e].joint_length;
    if (!(c >= 0.0)) {
      throw InputError("constrained planner: roadmap edge " + std::to_string(e) + " has cost " +
                       std::to_string(c) +
                       " (negative or NaN); the roadmap or its edge weights are corrupted");
    }
    return c;
  }

  // A lower bound of the edge's cost from the roadmap alone (no visibility).
  double cost_bound(std::uint32_t e) const {
    const auto& edge = roadmap_.edges()[e];
    if (options_.cost == PathCriterion::joint_length) return edge.joint_length;
    const auto& o = options_.motion;
    const double length = o.length == MotionVisibilityOptions::LengthMetric::joint_space
                              ? edge.joint_length
                              : (roadmap_.nodes()[edge.a].X_WS.translation() -
                                 roadmap_.nodes()[edge.b].X_WS.translation())
                                    .norm();
    // w = (1 - lambda) w_dist + lambda w_occ with w_occ >= 0, or in hard mode the prohibitive
    // weight of a lossy edge.
    const double bound = (1.0 - o.lambda) * deflated(length);
    return o.hard ? std::min(bound, std::max(0.0, o.prohibitive)) : bound;
  }

  // Dijkstra from the goal over the cost bounds: a consistent heuristic (h(u) <= bound(u, v) +
  // h(v)), infinite where the goal cannot be reached. Run on demand, only until the node asked
  // for is settled (the values are those of the full run: the same settling order, paused), so a
  // query near its goal does not pay for the whole roadmap.
  double heuristic(std::uint32_t v) {
    while (!settled_[v] && !h_queue_.empty()) {
      const auto [du, u] = h_queue_.top();
      h_queue_.pop();
      if (settled_[u] || du > h_[u]) continue;
      settled_[u] = 1;
      for (std::uint32_t e : roadmap_.adjacency()[u]) {
        const double bound = cost_bound(e);
        if (!(bound >= 0.0)) {
          throw InputError("constrained planner: roadmap edge " + std::to_string(e) +
                           " has a negative or NaN length");
        }
        const std::uint32_t w = other_end(e, u);
        if (!settled_[w] && du + bound < h_[w]) {
          h_[w] = du + bound;
          h_queue_.emplace(h_[w], w);
        }
      }
    }
    return settled_[v] ? h_[v] : kInf;
  }

  void push(Entry entry) {
    entry.order = order_++;
    queue_.push(entry);
  }

  void expand(std::uint32_t index) {
    ++stats_.expanded;
    const std::uint32_t u = labels_[index].node;
    const double g = labels_[index].cost;
    for (std::uint32_t e : roadmap_.adjacency()[u]) {
      const std::uint32_t v = other_end(e, u);
      const double h = heuristic(v);
      if (!(h < kInf)) continue;
      if (cache_.contains(e)) {
        extend(index, e);
      } else {
        push({g + cost_bound(e) + h, 0, index, e});
      }
    }
  }

  // The label `index` extended across edge e: kept unless a run exceeds psi_max or a label at
  // the far node dominates it (labels it dominates are retired).
  void extend(std::uint32_t index, std::uint32_t e) {
    throw_if_cancelled(options_.cancelled);
    const MotionVisibility& m = cache_.get(e);
    used_[e] = 1;
    const Label from = labels_[index];  // copied: labels_ may grow below
    const Traversal traversal =
        roadmap_.edges()[e].a == from.node ? Traversal::forward : Traversal::backward;
    const LossRun loss = continue_loss({0.0, from.run}, m, traversal);
    if (loss.longest > psi_limit_) {
      ++stats_.infeasible;
      return;
    }
    const double c = cost(e, m);
    if (c == kInf) return;
    const std::uint32_t v = other_end(e, from.node);
    const double g = from.cost + c;
    auto& here = at_node_[v];
    for (std::uint32_t k : here) {
      if (labels_[k].cost <= g && labels_[k].run <= loss.current) {
        ++stats_.dominated;
        return;
      }
    }
    std::erase_if(here, [&](std::uint32_t k) {
      if (g <= labels_[k].cost && loss.current <= labels_[k].run) {
        labels_[k].alive = false;
        ++stats_.dominated;
        return true;
      }
      return false;
    });
    const auto label = static_cast<std::uint32_t>(labels_.size());
    labels_.push_back({g, loss.current, v, index, e, true});
    here.push_back(label);
    if (v == goal_ && (best_goal_ == kNone || g < labels_[best_goal_].cost)) best_goal_ = label;
    push({g + heuristic(v), 0, label, kNone});
  }

  void fill(PlannedPath& path, std::uint32_t label) {
    std::vector<std::uint32_t> chain;
    for (std::uint32_t l = label; l != kNone; l = labels_[l].parent) chain.push_back(l);
    std::reverse(chain.begin(), chain.end());
    for (std::uint32_t l : chain) {
      const Label& here = labels_[l];
      if (here.edge != kNone) {
        const MotionVisibility& m = cache_.get(here.edge);
        path.motions.push_back(roadmap_.edges()[here.edge].a == path.nodes.back() ? m
                                                                                  : reversed(m));
        path.w_occ += m.w_occ;
        path.w_dist += m.w_dist;
        path.weight += m.weight;
      }
      path.nodes.push_back(here.node);
    }
    path.psi = longest_loss(path.motions);
  }

  const Roadmap& roadmap_;
  EdgeVisibilityCache& cache_;
  std::uint32_t goal_;
  const ConstrainedOptions& options_;
  double psi_limit_;
  std::vector<double> h_;      // the heuristic's Dijkstra: tentative or settled distances
  std::vector<char> settled_;  // per node: h_ final
  std::priority_queue<std::pair<double, std::uint32_t>,
                      std::vector<std::pair<double, std::uint32_t>>, std::greater<>>
      h_queue_;
  std::vector<Label> labels_;
  std::vector<std::vector<std::uint32_t>> at_node_;  // labels alive there
  std::vector<char> used_;                           // per edge: its visibility was used
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue_;
  std::uint64_t order_ = 0;
  std::uint32_t best_goal_ = kNone;
  std::uint32_t found_ = kNone;
  ConstrainedStats stats_;
};

}  // namespace

EdgeVisibilityCache::EdgeVisibilityCache(
    std::function<MotionVisibility(std::uint32_t edge)> evaluate)
    : evaluate_(std::move(evaluate)) {}

EdgeVisibilityCache::EdgeVisibilityCache(const Roadmap& roadmap, const RobotModel& robot,
                                         const VisibilityTarget& target,
                                         const MotionVisibilityOptions& options)
    : EdgeVisibilityCache([&roadmap, &robot, target, options](std::uint32_t e) {
        const auto& edge = roadmap.edges().at(e);
        const auto& qa = roadmap.nodes()[edge.a].q;
        return evaluate_motion(robot, target, qa,
                               robot.nearest_equivalent(qa, roadmap.nodes()[edge.b].q), options);
      }) {}

EdgeVisibilityCache::EdgeVisibilityCache(
    EdgeVisibilityCache& base, std::size_t base_edges,
    std::function<MotionVisibility(std::uint32_t edge)> evaluate)
    : evaluate_(std::move(evaluate)), base_(&base), base_edges_(base_edges) {}

void EdgeVisibilityCache::seed(const std::vector<MotionVisibility>& weights) {
  if (slot_.size() < weights.size()) slot_.resize(weights.size(), kNone);
  for (std::size_t e = 0; e < weights.size(); ++e) {
    if (slot_[e] != kNone ||
        (base_ && e < base_edges_ && base_->contains(static_cast<std::uint32_t>(e))))
      continue;
    slot_[e] = static_cast<std::uint32_t>(motions_.size());
    motions_.push_back(std::make_unique<MotionVisibility>(weights[e]));
  }
}

bool EdgeVisibilityCache::contains(std::uint32_t edge) const {
  if (edge < slot_.size() && slot_[edge] != kNone) return true;
  return base_ && edge < base_edges_ && base_->contains(edge);
}

const MotionVisibility& EdgeVisibilityCache::get(std::uint32_t edge) {
  // Seeded weights of a base edge are this cache's own; otherwise the base holds it.
  if (base_ && edge < base_edges_ && !(edge < slot_.size() && slot_[edge] != kNone))
    return base_->get(edge);
  if (edge >= slot_.size()) slot_.resize(static_cast<std::size_t>(edge) + 1, kNone);
  if (slot_[edge] == kNone) {
    auto motion = std::make_unique<MotionVisibility>(evaluate_(edge));
    ++evaluations_;
    slot_[edge] = static_cast<std::uint32_t>(motions_.size());
    motions_.push_back(std::move(motion));
  }
  return *motions_[slot_[edge]];
}

ConstrainedResult constrained_plan(const Roadmap& roadmap, EdgeVisibilityCache& cache,
                                   std::uint32_t start, std::uint32_t goal,
                                   const ConstrainedOptions& options) {
  const auto n = roadmap.nodes().size();
  if (start >= n || goal >= n) {
    throw InputError("constrained planner: start node " + std::to_string(start) + " or goal node " +
                     std::to_string(goal) + " is not among the roadmap's " + std::to_string(n) +
                     " nodes");
  }
  if (!(options.psi_max >= 0.0))
    throw InputError("constrained planner: psi_max must be a non-negative number of metres");
  if (options.cost == PathCriterion::weight &&
      !(options.motion.lambda >= 0.0 && options.motion.lambda < 1.0)) {
    throw InputError("constrained planner: lambda must be in [0, 1)");
  }
  // The forward search finds the optimum. A search from the goal back to the start runs beside
  // it, only to prove infeasibility early: the walks are the same backwards (same
  // costs, same runs), and when the start or the goal is walled in, the search from that end
  // runs dry long before the other. Its runs are summed in the opposite order, so it accepts
  // runs up to psi_max plus a rounding margin: it can only be more permissive than the forward
  // search, so its running dry is a proof for the forward one too. It stops once it reaches the
  // start (then a walk exists and the forward search will find the best).
  const auto begin = std::chrono::steady_clock::now();
  const std::size_t evaluations_before = cache.evaluations();
  Search forward(roadmap, cache, goal, options, options.psi_max);
  Search backward(roadmap, cache, start, options, options.psi_max * (1.0 + 1e-9) + 1e-12);
  ConstrainedResult result;
  if (!forward.begin(start)) {
    result.path.status = PlanStatus::no_path;
    return result;
  }
  // Begun (its Dijkstra heuristic computed) only when it first steps: most queries never get there.
  bool backward_running = true, backward_begun = false;
  // On a small roadmap, once the forward search has taken a step per edge.
  const std::size_t delay = std::min(kBackwardDelay, roadmap.edges().size());
  PlanStatus status = PlanStatus::search_limit;
  for (std::size_t steps = 0;; ++steps) {
    throw_if_cancelled(options.cancelled);
    if (forward.size() + backward.size() > options.max_labels ||
        ((steps & 255) == 0 &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count() >
             options.time_budget_s)) {
      status = PlanStatus::search_limit;
      break;
    }
    const auto f = forward.step();
    if (f != Search::Step::running) {
      status = f == Search::Step::found ? PlanStatus::success : PlanStatus::infeasible;
      break;
    }
    // From the delay-th forward step on (most queries are answered before: no extra
    // work for them), one backward step per kBackwardRate forward steps: at most a quarter more
    // work where a walk exists, a proof at most that many times slower than the backward search
    // alone would give it.
    if (backward_running && steps >= delay && steps % kBackwardRate == 0) {
      if (!backward_begun) {
        backward_begun = true;
        backward_running = backward.begin(goal);
        if (!backward_running) continue;
      }
      const auto b = backward.step();
      if (b == Search::Step::exhausted) {
        status = PlanStatus::infeasible;
        break;
      }
      backward_running = b == Search::Step::running;
    }
  }
  ConstrainedStats& stats = result.stats;
  for (const Search* search : {&forward, &backward}) {
    stats.labels += search->labels();
    stats.expanded += search->stats().expanded;
    stats.dominated += search->stats().dominated;
    stats.infeasible += search->stats().infeasible;
  }
  stats.evaluated = cache.evaluations() - evaluations_before;
  for (std::size_t e = 0; e < roadmap.edges().size(); ++e)
    stats.looked_up += forward.used()[e] || backward.used()[e] ? 1 : 0;
  result.path.status = status;
  if (status != PlanStatus::infeasible) forward.fill(result.path);
  result.path.iterations = stats.expanded;
  result.path.evaluated_edges = stats.evaluated;
  return result;
}

ConstrainedResult constrained_plan(const Roadmap& roadmap, const RobotModel& robot,
                                   const VisibilityTarget& target, std::uint32_t start,
                                   std::uint32_t goal, const ConstrainedOptions& options) {
  EdgeVisibilityCache cache(roadmap, robot, target, options.motion);
  return constrained_plan(roadmap, cache, start, goal, options);
}

}  // namespace sightline::planning
