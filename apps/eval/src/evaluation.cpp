// sightline eval: the experiments of the thesis's chapter 6 run on a dataset (evaluation.hpp).

#include "sightline/eval/evaluation.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <sstream>

#include "evaluation_output.hpp"
#include "query_messages.hpp"
#include "sightline/distributed/shared_weighing.hpp"
#include "sightline/distributed/shared_work.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/files/scene_inputs.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/frustum.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "sightline/planning/constrained.hpp"
#include "sightline/planning/densify.hpp"
#include "sightline/planning/edge_weights.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/replanning.hpp"
#include "sightline/planning/roadmap.hpp"
#include "sightline/planning/shortcut.hpp"
#include "sightline/planning/trajectory.hpp"

namespace sightline::apps {
namespace {

using Clock = std::chrono::steady_clock;
using geometry::Occluder;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string hex(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
  return text;
}

// FNV-1a over a few values, for cache file names (the files carry their own checks).
class NameHash {
 public:
  template <typename T>
  NameHash& add(const T& v) {
    const auto* p = reinterpret_cast<const unsigned char*>(&v);
    for (std::size_t i = 0; i < sizeof v; ++i) value_ = (value_ ^ p[i]) * 1099511628211ULL;
    return *this;
  }
  NameHash& add(const std::string& s) {
    for (unsigned char c : s) value_ = (value_ ^ c) * 1099511628211ULL;
    return add(s.size());
  }
  [[nodiscard]] std::uint64_t value() const { return value_; }

 private:
  std::uint64_t value_ = 14695981039346656037ULL;
};

std::vector<Occluder> read_meshes(const std::vector<SceneMesh>& meshes) {
  std::vector<Occluder> out;
  for (const auto& m : meshes) out.push_back({m.id, geometry::read_mesh(m.mesh).mesh});
  return out;
}

std::size_t triangles(const std::vector<Occluder>& occluders) {
  std::size_t n = 0;
  for (const auto& o : occluders) n += o.mesh.triangles.size();
  return n;
}

// The occluders a trial sees: from its scans (perception) or its ground-truth meshes.
struct TrialScene {
  std::vector<Occluder> occluders;
  std::string source;
  double seconds = 0.0;
};

TrialScene trial_scene(const Experiment& x, const ExperimentTrial& trial,
                       const EvaluationOptions& options) {
  const auto begin = Clock::now();
  TrialScene scene;
  if (options.ground_truth || trial.scans.empty()) {
    scene.occluders = read_meshes(trial.occluders);
    scene.source = "ground truth";
  } else {
    scene.occluders = occluders_from_scans(trial.scans, x.perception, options.cancelled);
    scene.source = "scans (" + std::to_string(trial.scans.size()) + " files)";
  }
  scene.seconds = seconds_since(begin);
  return scene;
}

// Seeded query endpoints; the mapping from random numbers is our own so that every platform
// draws the same queries (std::uniform_int_distribution is implementation-defined).
std::vector<std::pair<std::uint32_t, std::uint32_t>> draw_queries(
    const std::vector<std::uint32_t>& candidates, std::size_t count, std::uint64_t seed) {
  if (candidates.size() < 2) return {};
  std::mt19937_64 rng(seed);
  auto pick = [&] { return candidates[rng() % candidates.size()]; };
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  while (out.size() < count) {
    const std::uint32_t s = pick();
    std::uint32_t g = pick();
    while (g == s) g = pick();
    out.emplace_back(s, g);
  }
  return out;
}

// The local rule's options, for the roadmap cache's file name.
std::string local_options_key(const planning::RoadmapParameters& p) {
  std::ostringstream key;
  key.precision(17);
  key << p.local.candidates << ' ' << p.local.max_arc_ratio << ' ' << p.local.max_joint_distance
      << ' ' << p.local.arc_slack;
  return key.str();
}

// What a path's quality figures are computed with (the trial's roadmap, the robot's limits).
struct QualityContext {
  const planning::Roadmap& roadmap;
  const planning::RobotModel& robot;
  planning::TrajectoryOptions timing;
};

PathRecord record(const planning::PlannedPath& p, double seconds, const QualityContext& c) {
  PathRecord r{p.status,     p.nodes,           p.w_occ, p.w_dist, p.psi,
               p.iterations, p.evaluated_edges, seconds, {}};
  const auto q = planning::path_configurations(c.roadmap, p);
  r.quality = planning::path_quality(
      c.robot, q, planning::time_path(c.robot, q, p.motions, c.timing), p.w_occ, p.psi);
  return r;
}

void summarise_trial(TrialResult& t) {
  std::vector<double> aware_penalty, shortest_penalty, aware_length, shortest_length, iterations,
      seconds;
  for (const auto& q : t.queries) {
    switch (q.aware.status) {
      case planning::PlanStatus::success:
        ++t.success;
        break;
      case planning::PlanStatus::iteration_limit:
        ++t.iteration_limit;
        break;
      case planning::PlanStatus::no_candidates:
        ++t.no_candidates;
        break;
      case planning::PlanStatus::no_path:
      case planning::PlanStatus::infeasible:  // neither is the dynamic planner's
      case planning::PlanStatus::search_limit:
        ++t.no_path;
        break;
    }
    if (q.aware.status != planning::PlanStatus::success) continue;  // the thesis tests these
    aware_penalty.push_back(q.aware.w_occ);
    shortest_penalty.push_back(q.shortest.w_occ);
    aware_length.push_back(q.aware.w_dist);
    shortest_length.push_back(q.shortest.w_dist);
    iterations.push_back(static_cast<double>(q.aware.iterations));
    seconds.push_back(q.aware.seconds);
  }
  t.tested = aware_penalty.size();
  t.aware_penalty = summarise(aware_penalty);
  t.shortest_penalty = summarise(shortest_penalty);
  t.aware_length = summarise(aware_length);
  t.shortest_length = summarise(shortest_length);
  t.aware_iterations = summarise(iterations);
  t.aware_seconds = summarise(seconds);
  t.test = paired_t_test(shortest_penalty, aware_penalty);
}

ConstrainedSummary summarise_constrained(const TrialResult& t) {
  ConstrainedSummary c;
  std::vector<double> penalty, length, psi, seconds, all_seconds, evaluated, added;
  for (const auto& q : t.queries) {
    if (!q.constrained) continue;
    const PathRecord& p = *q.constrained;
    all_seconds.push_back(p.seconds);
    evaluated.push_back(static_cast<double>(p.evaluated_edges));
    if (p.added_nodes > 0) {
      ++c.densified;
      added.push_back(static_cast<double>(p.added_nodes));
    }
    switch (p.status) {
      case planning::PlanStatus::success:
        ++c.success;
        if (q.aware.status == planning::PlanStatus::success) ++c.both;
        penalty.push_back(p.w_occ);
        length.push_back(p.w_dist);
        psi.push_back(p.psi);
        seconds.push_back(p.seconds);
        break;
      case planning::PlanStatus::infeasible:
        ++c.infeasible;
        break;
      case planning::PlanStatus::search_limit:
        ++c.search_limit;
        break;
      default:
        ++c.no_path;
        break;
    }
  }
  c.penalty = summarise(penalty);
  c.length = summarise(length);
  c.psi = summarise(psi);
  c.seconds = summarise(seconds);
  c.all_seconds = summarise(all_seconds);
  c.evaluated_edges = summarise(evaluated);
  c.added_nodes = summarise(added);
  return c;
}

// The local rules keep the thesis's rules' neighbours and join only local motions, so they
// replace them: local the task rule (experiments 3-4), joint-local the joint rule (experiments
// 1-2, whose datasets set its bounds in roadmap.local: on their 1000-node roadmaps the default
// joint cap keeps a few edges per node and doubles experiment 1's penalty; bench/RESULTS.md).
planning::NeighbourMetric neighbour_rule(const Experiment& x, const EvaluationOptions& options) {
  if (options.neighbours) return *options.neighbours;
  const auto rule = planning::parse_neighbour_metric(x.roadmap.neighbours);
  if (options.thesis_rules) return rule;
  if (rule == planning::NeighbourMetric::task_space) return planning::NeighbourMetric::local;
  if (rule == planning::NeighbourMetric::joint_space) return planning::NeighbourMetric::joint_local;
  return rule;
}

planning::LocalEdgeOptions local_edges(const Experiment& x, const EvaluationOptions& options) {
  planning::LocalEdgeOptions local = x.roadmap.local;
  if (options.max_arc_ratio) local.max_arc_ratio = *options.max_arc_ratio;
  if (options.max_joint_distance) local.max_joint_distance = *options.max_joint_distance;
  return local;
}

}  // namespace

EvaluationResult evaluate(const Experiment& x, const EvaluationOptions& options) {
  const auto begin = Clock::now();
  // Several ranks: rank 0 owns the cache entries it writes and the outputs; see the file comment
  // of evaluation.hpp.
  const distributed::Communicator& ranks =
      options.communicator ? *options.communicator : distributed::Communicator::self();
  const bool root = ranks.is_root();
  const bool shared = ranks.size() > 1;
  auto progress = [&](std::string_view stage, std::size_t done, std::size_t total) {
    throw_if_cancelled(options.cancelled);
    if (options.progress) options.progress(stage, done, total);
  };
  std::ostringstream ignored;
  const auto robot = load_robot({x.urdf, x.mount, {}}, ignored);
  // Every path is timed for its quality figures: a joint without a velocity limit is refused
  // before any work.
  const planning::JointLimits limits = trajectory_limits({x.urdf, x.mount, {}}, robot);
  const bool dynamic = x.planner == Experiment::Planner::dynamic_planner;

  // The report, the results and the pictures replace the previous run's all together (pictures/
  // as a whole, so that no picture of an earlier run stays behind).
  if (root) std::filesystem::create_directories(options.out_dir);
  // Staged when first drawn into, after the ranks' work of the first trial: a job whose rank is
  // killed before leaves nothing in out_dir.
  OutputTransaction outputs;
  std::filesystem::path staged_pictures;
  auto pictures = [&] {
    if (staged_pictures.empty())
      staged_pictures = outputs.stage_folder(options.out_dir / "pictures");
    return staged_pictures;
  };

  EvaluationResult result;
  result.name = x.name;
  result.title = x.title;
  result.dataset = x.file.parent_path();
  result.quick = options.quick;
  result.dynamic = dynamic;

  // The scenes of every trial first: the first trial's occluders are obstacles of the roadmap.
  std::vector<TrialScene> scenes;
  for (std::size_t i = 0; i < x.trials.size(); ++i) {
    progress("scene", i, x.trials.size());
    scenes.push_back(trial_scene(x, x.trials[i], options));
  }

  // The roadmap, from the cache when it was built with the same robot, obstacles and parameters.
  planning::Environment env;
  const std::vector<Occluder> obstacles = read_meshes(x.obstacles);
  env.meshes = obstacles;
  for (const auto& o : scenes.front().occluders) env.meshes.push_back({"occluder:" + o.id, o.mesh});
  planning::RoadmapBuildOptions build;
  build.parameters.nodes = options.quick ? x.quick.nodes : x.roadmap.nodes;
  build.parameters.k = options.quick ? x.quick.k : x.roadmap.k;
  build.parameters.metric = neighbour_rule(x, options);
  build.parameters.local = local_edges(x, options);
  build.parameters.seed = x.roadmap.seed;
  build.threads = options.threads;
  build.progress = [&](std::string_view stage, std::size_t done, std::size_t total) {
    progress("roadmap " + std::string(stage), done, total);
  };
  build.cancelled = options.cancelled;
  const planning::NodeScreen screen =
      planning::node_screen(planning::parse_screen_kind(x.roadmap.screen), robot.model,
                            scenes.front().occluders, x.target_W, {.cancelled = options.cancelled});
  build.parameters.screen = x.roadmap.screen;
  const std::uint64_t fingerprint = planning::roadmap_fingerprint(robot.model, env);
  const std::filesystem::path cache =
      options.cache_dir.empty() ? options.out_dir / "cache" : options.cache_dir;
  if (root) std::filesystem::create_directories(cache);
  const auto& bp = build.parameters;
  NameHash roadmap_name;
  roadmap_name.add(fingerprint).add(bp.nodes).add(bp.k).add(bp.metric).add(bp.seed).add(bp.screen);
  // The local rule's options too; nothing more for the other rules, so their names stay.
  if (planning::is_local_rule(bp.metric)) roadmap_name.add(local_options_key(bp));
  const std::filesystem::path roadmap_file =
      cache / (x.name + "-roadmap-" + hex(roadmap_name.value()) + ".slr");
  planning::Roadmap roadmap;
  const auto roadmap_begin = Clock::now();
  bool reused = false;
  if (root && std::filesystem::exists(roadmap_file)) {
    try {
      roadmap = planning::load_roadmap(roadmap_file, robot.model, env, planning::SceneMatch::same);
      const auto& p = roadmap.parameters();
      reused = p.nodes == bp.nodes && p.k == bp.k && p.metric == bp.metric && p.seed == bp.seed &&
               p.screen == bp.screen && (!planning::is_local_rule(p.metric) || p.local == bp.local);
    } catch (const InputError&) {
      reused = false;  // a damaged cache entry is rebuilt
    }
  }
  // Also what the shortcuts are checked with: the roadmap's obstacles.
  const planning::CollisionChecker checker(robot.model, env,
                                           {.allowed_pairs = robot.mount.allowed_collisions});
  // Rank 0 decides: every rank then builds the roadmap, sharing its collision checks, or the
  // others load what rank 0 loaded.
  if (shared) reused = ranks.broadcast(std::string(1, reused ? '1' : '0')) == "1";
  if (!reused) {
    if (shared) build.share = distributed::share_among(ranks);
    roadmap = planning::build_roadmap(robot.model, checker, env, screen, build).roadmap;
    if (root) planning::save_roadmap(roadmap_file, roadmap);
  } else if (!root) {
    roadmap = planning::load_roadmap(roadmap_file, robot.model, env, planning::SceneMatch::same);
  }
  result.roadmap_reused = reused;
  result.roadmap_s = seconds_since(roadmap_begin);
  const auto structure = roadmap.structure();
  result.nodes = structure.nodes;
  result.edges = structure.edges;
  result.components = structure.components;
  result.largest_component = structure.largest_component;
  result.k = bp.k;
  result.neighbours = planning::to_string(bp.metric);
  if (root)
    result.edge_quality = planning::edge_quality(roadmap, robot.model, 2000, options.threads);
  result.shortcut = options.shortcut;
  result.screen = x.roadmap.screen;
  // The first of the largest components (std::max_element keeps the first).
  const auto components = roadmap.components();
  const std::vector<std::uint32_t> component =
      components.empty()
          ? std::vector<std::uint32_t>{}
          : *std::max_element(components.begin(), components.end(),
                              [](const auto& p, const auto& q) { return p.size() < q.size(); });

  planning::WeighOptions weigh;
  weigh.motion.field_of_view = x.visibility.field_of_view;
  weigh.motion.epsilon = x.visibility.epsilon;
  weigh.motion.merge = x.visibility.merge;
  weigh.motion.lambda = x.visibility.lambda;
  weigh.threads = options.threads;
  weigh.cancelled = options.cancelled;

  std::optional<geometry::OcclusionBoundary> boundary;
  std::vector<Occluder> previous;
  const geometry::CameraFrustum frustum(robot.model.mount().field_of_view);
  for (std::size_t i = 0; i < x.trials.size(); ++i) {
    const ExperimentTrial& trial = x.trials[i];
    const TrialScene& scene = scenes[i];
    TrialResult t;
    t.name = trial.name;
    t.thesis = trial.thesis;
    t.scene_source = scene.source;
    t.scene_s = scene.seconds;
    t.occluders = scene.occluders.size();
    t.occluder_triangles = triangles(scene.occluders);

    // The boundary: built for the first trial, then only the occluders that changed rebuilt.
    auto start = Clock::now();
    if (!boundary) {
      boundary.emplace(scene.occluders, std::vector<Eigen::Vector3d>{x.target_W},
                       geometry::OcclusionBoundary::Options{.cancelled = options.cancelled});
      t.components_rebuilt = boundary->components().size();
    } else {
      t.components_rebuilt = planning::apply_changes(
          *boundary, planning::compare_occluders(previous, scene.occluders), scene.occluders);
    }
    t.boundary_s = seconds_since(start);
    t.components_reused = boundary->components().size() - t.components_rebuilt;
    t.boundary_polygons = boundary->stats().polygons();
    previous = scene.occluders;
    const planning::VisibilityTarget visibility{&*boundary, nullptr, 0, x.target_W};

    std::vector<std::uint32_t> candidates;
    for (std::uint32_t v : component) {
      const auto& X = roadmap.nodes()[v].X_WS;
      const bool sees =
          boundary->visible(X.translation(), 0) && frustum.contains(X.inverse() * x.target_W);
      if (trial.endpoints == ExperimentTrial::Endpoints::any || sees) candidates.push_back(v);
    }
    t.endpoint_candidates = candidates.size();
    const std::size_t count = options.queries ? *options.queries
                              : options.quick ? x.quick.queries
                                              : trial.queries;
    const auto queries = draw_queries(candidates, count, trial.seed);

    std::vector<planning::MotionVisibility> weights;
    if (!dynamic) {
      start = Clock::now();
      const std::filesystem::path weights_file =
          cache /
          (x.name + "-weights-" +
           hex(NameHash().add(planning::roadmap_digest(roadmap)).add(i).value()) + ".weights");
      if (root && std::filesystem::exists(weights_file)) {
        try {
          auto cached = planning::load_edge_weights(weights_file);
          if (planning::weights_match(cached, roadmap, scene.occluders, x.target_W, weigh.motion)) {
            weights = std::move(cached.edges);
            t.weights_reused = true;
          }
        } catch (const InputError&) {
          t.weights_reused = false;  // a damaged cache entry is recomputed
        }
      }
      if (shared && ranks.broadcast(t.weights_reused ? "1" : "0") == "1" && !root) {
        auto cached = planning::load_edge_weights(weights_file);
        if (!planning::weights_match(cached, roadmap, scene.occluders, x.target_W, weigh.motion))
          throw InputError(weights_file.string() +
                           ": not the weights rank 0 read (is --cache on a "
                           "file system every rank shares?)");
        weights = std::move(cached.edges);
        t.weights_reused = true;
      }
      if (!t.weights_reused) {
        planning::WeighOptions o = weigh;
        o.progress = [&](std::size_t done, std::size_t total) {
          progress("weights: " + trial.name, done, total);
        };
        weights = distributed::weigh_edges_shared(ranks, roadmap, robot.model, visibility, o,
                                                  distributed::Delivery::every_rank);
        if (root) {
          planning::save_edge_weights(weights_file, {planning::roadmap_digest(roadmap), x.target_W,
                                                     weigh.motion, scene.occluders, weights});
        }
      }
      t.weights_s = seconds_since(start);
    }

    planning::WeighOptions serial = weigh;
    serial.threads = 1;  // per-query timings on one core
    // The visibility-aware paths shortened inside the timed region (it is the user's path; the
    // dynamic planner's psi may grow up to psi_max). The shortest path, the baseline, stays as
    // the thesis planned it: shortcuts that keep sight would make it partly visibility-aware.
    auto shortened = [&](planning::PlannedPath path, double psi_max) {
      if (!options.shortcut) return path;
      return planning::shortcut_path(
                 roadmap, robot.model, checker, visibility, path,
                 {.motion = weigh.motion, .psi_max = psi_max, .cancelled = options.cancelled})
          .path;
    };
    // The samples are not kept: one a second is enough for the duration and time out of sight.
    const QualityContext quality{roadmap, robot.model, {.limits = limits, .sample_period = 1.0}};
    constexpr double kNoBound = std::numeric_limits<double>::infinity();
    // The constrained planner's edges of this trial's scene, evaluated on first use (or the
    // static planner's weights).
    std::optional<planning::EdgeVisibilityCache> scene_edges;
    // Several ranks answer the queries round robin (query q on rank q mod size).
    std::vector<std::pair<std::size_t, QueryRecord>> records;
    for (std::size_t q = 0; q < queries.size(); ++q) {
      if (q % static_cast<std::size_t>(ranks.size()) != static_cast<std::size_t>(ranks.rank()))
        continue;
      progress("queries: " + trial.name, q, queries.size());
      const auto [s, g] = queries[q];
      QueryRecord r{s, g, {}, {}, std::nullopt};
      start = Clock::now();
      if (dynamic) {
        const auto shortest =
            planning::shortest_plan(roadmap, robot.model, visibility, s, g, serial);
        r.shortest = record(shortest, seconds_since(start), quality);
        start = Clock::now();
        const auto aware = shortened(planning::dynamic_plan(roadmap, robot.model, visibility, s, g,
                                                            {.motion = weigh.motion,
                                                             .psi_max = x.psi_max,
                                                             .iterations = trial.iterations,
                                                             .cancelled = options.cancelled}),
                                     x.psi_max);
        r.aware = record(aware, seconds_since(start), quality);
      } else {
        const auto shortest =
            planning::static_plan(roadmap, weights, s, g, planning::PathCriterion::joint_length);
        r.shortest = record(shortest, seconds_since(start), quality);
        start = Clock::now();
        const auto aware = shortened(
            planning::static_plan(roadmap, weights, s, g, planning::PathCriterion::weight),
            kNoBound);
        r.aware = record(aware, seconds_since(start), quality);
      }
      if (options.constrained) {
        if (!scene_edges || options.constrained_cache_per_query) {
          scene_edges.emplace(roadmap, robot.model, visibility, weigh.motion);
          if (!dynamic) scene_edges->seed(weights);
        }
        start = Clock::now();
        const planning::ConstrainedOptions exact{.motion = weigh.motion,
                                                 .psi_max = x.psi_max,
                                                 .cost = options.constrained_cost,
                                                 .cancelled = options.cancelled};
        auto path = planning::constrained_plan(roadmap, *scene_edges, s, g, exact).path;
        // Densified for this query alone (the trial's roadmap and cache stay as they are), with
        // a seed of the trial's.
        std::optional<planning::Roadmap> grown;
        std::size_t added = 0;
        if (options.densify > 0 && !planning::acceptable(path, {})) {
          auto d = planning::densify_query(
              roadmap, robot.model, checker, visibility, *scene_edges, s, g, path,
              [&](const planning::Roadmap& grown_roadmap, planning::EdgeVisibilityCache& c,
                  std::uint32_t a, std::uint32_t b) {
                return planning::constrained_plan(grown_roadmap, c, a, b, exact).path;
              },
              exact, {.budget = options.densify, .seed = trial.seed});
          const std::size_t first = path.evaluated_edges;
          path = std::move(d.path);
          path.evaluated_edges = first + d.stats.evaluated;
          added = d.stats.added_nodes;
          grown = std::move(d.roadmap);
        }
        const planning::Roadmap& answered = grown ? *grown : roadmap;
        if (options.shortcut) {
          path = planning::shortcut_path(
                     answered, robot.model, checker, visibility, path,
                     {.motion = weigh.motion, .psi_max = x.psi_max, .cancelled = options.cancelled})
                     .path;
        }
        r.constrained = record(path, seconds_since(start), {answered, robot.model, quality.timing});
        r.constrained->added_nodes = added;
      }
      records.emplace_back(q, std::move(r));
    }
    if (shared) {  // rank 0 gathers every rank's records, in query order
      const auto parts = ranks.gather(encode_queries(records));
      records.clear();
      for (const auto& part : parts) {
        for (auto& record : decode_queries(part)) records.push_back(std::move(record));
      }
      std::sort(records.begin(), records.end(),
                [](const auto& a, const auto& b) { return a.first < b.first; });
    }
    for (auto& record : records) t.queries.push_back(std::move(record.second));
    progress("queries: " + trial.name, queries.size(), queries.size());
    if (!root) {
      result.trials.push_back(std::move(t));
      continue;  // rank 0 summarises, draws and writes
    }
    summarise_trial(t);
    if (options.constrained) t.constrained = summarise_constrained(t);
    if (options.pictures) {
      draw_trial_pictures(t, {x, robot.model, roadmap, scene.occluders, obstacles, *boundary},
                          options, pictures());
    }
    result.trials.push_back(std::move(t));
  }
  result.total_s = seconds_since(begin);
  if (!root) return result;
  (void)pictures();  // replaced by an empty folder when none are drawn
  write_outputs(result, options, outputs);
  throw_if_cancelled(
      options.cancelled);  // the last moment at which an interrupt keeps the previous outputs
  outputs.commit();
  return result;
}

}  // namespace sightline::apps
