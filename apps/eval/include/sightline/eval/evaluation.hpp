#pragma once
/// @file
/// `sightline eval`: runs a dataset's experiment as the thesis did (chapter 6) and writes its
/// report.
///
/// Per experiment: the roadmap is built (or loaded from the cache, fingerprinted by robot,
/// obstacles and parameters) in the workcell's obstacles plus the first trial's occluders. Per
/// trial: the occluders come from the trial's scans (perception, the path a user takes) or from
/// the ground-truth meshes; seeded random queries join nodes of the roadmap's largest component
/// (for `endpoints: visible`, nodes that also see the target). Each query is answered by the
/// shortest path (joint-space length) and the visibility-aware planner of the experiment:
/// static (every edge weighted, cached like the roadmap) or dynamic (Algorithm 7; the boundary
/// updated between trials, rebuilding only the occluders that moved). The penalties are
/// compared by a paired t-test (statistics.hpp).
///
/// In a job of several ranks (EvaluationOptions::communicator, apps/distributed) every rank
/// calls evaluate(): rank 0 looks the roadmap up in the cache; when it must be built, every
/// rank builds it, sharing its collision checks, and rank 0 saves it; when it is cached, the
/// others load it too (the cache must be a folder every rank sees). The ranks weigh the edges in
/// blocks and
/// answer the queries round robin, and rank 0 gathers the records and alone draws the pictures
/// and writes the outputs, identical to a single process's but for the timings.
///
/// Outputs in the output folder: report.md (tables laid out like the thesis's, its numbers
/// beside ours), results.json (every query), pictures/ (per drawn query the top-down plot as
/// SVG, `<stem>_top.svg`, and the frames seen from the sensor as PNG, `<stem>_frames.png`).

#include <cstddef>
#include <filesystem>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sightline/distributed/communicator.hpp"
#include "sightline/eval/statistics.hpp"
#include "sightline/files/experiment.hpp"
#include "sightline/geometry/cancellation.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/trajectory.hpp"

namespace sightline::apps {

/// A path's quality as JSON (sensor_ratio null when the sensor's chord is zero): the one writer
/// for `plan --json`, the path file and results.json.
[[nodiscard]] nlohmann::json quality_json(const planning::PathQuality& quality);

struct EvaluationOptions {
  std::filesystem::path out_dir;       ///< report.md, results.json, pictures/
  std::filesystem::path cache_dir;     ///< roadmaps and weights; empty: out_dir / "cache"
  bool quick = false;                  ///< the experiment's small `quick` parameters
  std::optional<std::size_t> queries;  ///< overrides every trial's query count
  bool ground_truth = false;           ///< occluders from the meshes, not from the scans
  /// The roadmap's neighbour rule; empty: the experiment's (`roadmap.neighbours` in its
  /// experiment.yaml, the rule the thesis ran it with), replaced by its local form (task by
  /// local, joint by joint-local) unless thesis_rules.
  std::optional<planning::NeighbourMetric> neighbours;
  /// Empty `neighbours`: each experiment's rule exactly as the thesis ran it (eval --thesis).
  bool thesis_rules = false;
  /// The local rules' bounds instead of the experiment's (`roadmap.local`, else the defaults
  /// of planning::LocalEdgeOptions).
  std::optional<double> max_arc_ratio, max_joint_distance;
  /// Shorten the visibility-aware planner's paths (planning/shortcut.hpp); off: the thesis's
  /// paths. The shortest-path baseline is never shortened.
  bool shortcut = true;
  bool pictures = true;
  std::size_t picture_queries = 3;  ///< queries drawn per trial
  /// Also answer every query with the exact psi-constrained planner (planning/constrained.hpp)
  /// under the experiment's psi_max, reported beside the experiment's own planner.
  bool constrained = false;
  planning::PathCriterion constrained_cost = planning::PathCriterion::weight;
  /// The constrained planner's edge cache: per trial (one scene: later queries reuse the edges
  /// earlier ones evaluated), or per query (like Algorithm 7's).
  bool constrained_cache_per_query = false;
  /// The constrained planner: when a query has no acceptable answer, densify the roadmap for
  /// that query with at most this many nodes (planning/densify.hpp, seeded by the trial's seed
  /// and the query) and retry; 0: off. The trial's roadmap stays as it is.
  std::size_t densify = 0;
  std::size_t threads = 0;  ///< 0: all cores (of each rank)
  /// The ranks sharing the work (every rank calls evaluate() with the same options); null:
  /// this process alone. Outputs are written by rank 0; the other ranks return a result
  /// without their trials' queries, summaries and outputs.
  const distributed::Communicator* communicator = nullptr;
  /// Stage name, done, total; called often, from the calling thread. May be empty.
  std::function<void(std::string_view stage, std::size_t done, std::size_t total)> progress;
  /// Polled between and inside the stages (the CLI wires it to its signal flag); throws
  /// sightline::Cancelled before any output is written.
  CancelHook cancelled;
};

/// One planner's answer to one query.
struct PathRecord {
  planning::PlanStatus status = planning::PlanStatus::no_path;
  std::vector<std::uint32_t> nodes;
  double w_occ = 0.0;   ///< the penalty: sensor distance travelled without the target in sight [m]
  double w_dist = 0.0;  ///< joint-space length [rad]
  double psi = 0.0;     ///< longest contiguous loss [m]
  std::size_t iterations = 0, evaluated_edges = 0;
  double seconds = 0.0;
  /// Joint-space and sensor path lengths, the sensor's path against the straight line, and the
  /// duration of the path timed under the robot's limits (planning/trajectory.hpp).
  planning::PathQuality quality;
  /// Nodes densification added for this query (EvaluationOptions::densify); `nodes` at or
  /// beyond the roadmap's node count are these, in the order added.
  std::size_t added_nodes = 0;
};

struct QueryRecord {
  std::uint32_t start = 0, goal = 0;
  PathRecord shortest, aware;
  std::optional<PathRecord> constrained;  ///< EvaluationOptions::constrained
};

/// The constrained planner's answers to one trial's queries.
struct ConstrainedSummary {
  std::size_t success = 0, infeasible = 0, search_limit = 0, no_path = 0;
  /// Queries that this planner and the experiment's both answered with success.
  std::size_t both = 0;
  Summary penalty, length, psi, seconds;  ///< over its successes
  Summary all_seconds, evaluated_edges;   ///< over every query
  std::size_t densified = 0;              ///< queries densification added nodes for
  Summary added_nodes;                    ///< over those queries
};

struct TrialResult {
  std::string name;
  std::string scene_source;  ///< "scans (N files)" or "ground truth"
  std::size_t occluders = 0, occluder_triangles = 0, boundary_polygons = 0;
  double scene_s = 0.0;     ///< building the occluders from the scans
  double boundary_s = 0.0;  ///< building (first trial) or updating the boundary
  std::size_t components_rebuilt = 0, components_reused = 0;
  std::size_t endpoint_candidates = 0;
  bool weights_reused = false;  ///< static: edge weights from the cache
  double weights_s = 0.0;       ///< static: weighing every edge
  std::vector<QueryRecord> queries;
  std::size_t success = 0, iteration_limit = 0, no_candidates = 0, no_path = 0;
  /// Over the queries the thesis tested: all (static), the successful ones (dynamic).
  std::size_t tested = 0;
  Summary aware_penalty, shortest_penalty, aware_length, shortest_length, aware_iterations,
      aware_seconds;
  std::optional<ConstrainedSummary> constrained;  ///< EvaluationOptions::constrained
  PairedTTest test;                               ///< shortest penalty - aware penalty
  ThesisFigures thesis;
  std::vector<std::filesystem::path> pictures;  ///< relative to the output folder
};

struct EvaluationResult {
  std::string name, title;
  std::filesystem::path dataset;
  bool quick = false;
  bool dynamic = false;  ///< the dynamic planner (else the static one)
  std::size_t nodes = 0, edges = 0, components = 0, largest_component = 0, k = 0;
  std::string neighbours, screen;
  bool roadmap_reused = false;
  double roadmap_s = 0.0;
  planning::EdgeQuality edge_quality;  ///< of up to 2000 of the roadmap's edges
  bool shortcut = false;               ///< every path shortened (EvaluationOptions::shortcut)
  std::vector<TrialResult> trials;
  double total_s = 0.0;
  std::vector<std::filesystem::path> outputs;  ///< files written
};

/// Runs the experiment and writes its outputs (see the file comment). Throws InputError /
/// FileError for bad dataset files.
EvaluationResult evaluate(const Experiment& experiment, const EvaluationOptions& options);

}  // namespace sightline::apps
