// sightline eval: runs datasets' experiments and prints a summary of each.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>

#include "cli_options.hpp"
#include "command_registry.hpp"
#include "command_support.hpp"
#include "option_checks.hpp"
#include "progress.hpp"
#include "sightline/cli/commands.hpp"
#include "sightline/cli/interrupt.hpp"
#include "sightline/eval/evaluation.hpp"
#include "sightline/files/experiment.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"

namespace sightline::apps {
namespace {

// The outermost folder of `dir` that does not exist yet, or empty when `dir` exists.
std::filesystem::path first_missing(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::path missing;
  for (std::filesystem::path p = std::filesystem::absolute(dir, ec);
       !p.empty() && !std::filesystem::exists(p, ec); p = p.parent_path()) {
    missing = p;
    if (p == p.parent_path()) break;
  }
  return missing;
}

// Removes `dir` and the folders below it that hold no file.
void remove_empty_folders(const std::filesystem::path& dir) {
  std::error_code ec;
  if (dir.empty() || !std::filesystem::is_directory(dir, ec)) return;
  std::vector<std::filesystem::path> folders;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.is_directory(ec)) folders.push_back(entry.path());
  }
  for (const auto& folder : folders) remove_empty_folders(folder);
  if (std::filesystem::is_empty(dir, ec)) std::filesystem::remove(dir, ec);
}

// What eval wrote into an output folder, as its results.json says: report.md, results.json, the
// pictures it lists, and the default cache/ (never deleted, only added to).
std::function<bool(const std::filesystem::path&, bool)> eval_folder_entries(
    const std::filesystem::path& dir) {
  bool ours = false;
  std::set<std::string> pictures;
  std::error_code ec;
  const auto results = dir / "results.json";
  if (std::filesystem::is_regular_file(results, ec) &&
      std::filesystem::file_size(results, ec) <= (1u << 26)) {
    std::ifstream in(results, std::ios::binary);
    const auto json = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (json.is_object() && json.contains("name") && json.contains("trials") &&
        json["trials"].is_array()) {
      ours = true;
      for (const auto& t : json["trials"]) {
        if (!t.is_object() || !t.contains("pictures") || !t["pictures"].is_array()) continue;
        for (const auto& p : t["pictures"]) {
          if (p.is_string()) pictures.insert(p.get<std::string>());
        }
      }
    }
  }
  return [ours, pictures](const std::filesystem::path& relative, bool folder) {
    const std::string top = relative.begin()->string();
    if (top == "cache") return true;
    if (!ours) return false;
    if (folder) return relative == "pictures";
    return relative == "report.md" || relative == "results.json" ||
           pictures.contains(relative.generic_string());
  };
}

// The dataset folders of `sightline eval`: those given, and with --all every exp* folder with an
// experiment.yaml under --datasets, sorted.
std::vector<std::filesystem::path> datasets_of(const EvalArguments& args) {
  std::vector<std::filesystem::path> datasets = args.datasets;
  if (args.all) {
    std::error_code ec;
    if (!std::filesystem::is_directory(args.datasets_root, ec)) {
      throw FileError(args.datasets_root.string() + ": no such folder (--datasets)");
    }
    for (const auto& e : std::filesystem::directory_iterator(args.datasets_root)) {
      if (e.is_directory() && e.path().filename().string().rfind("exp", 0) == 0 &&
          std::filesystem::exists(e.path() / "experiment.yaml")) {
        datasets.push_back(e.path());
      }
    }
    std::sort(datasets.begin(), datasets.end());
  }
  if (datasets.empty()) throw InputError("give a DATASET folder or --all");
  return datasets;
}

// Every output folder is checked before any work: never a dataset, never a folder of the user's.
void check_eval_outputs(const std::vector<Experiment>& experiments,
                        const std::vector<std::filesystem::path>& out_dirs,
                        const std::filesystem::path& cache) {
  std::vector<std::filesystem::path> inputs, outputs{cache};
  for (const auto& x : experiments) inputs.push_back(x.file.parent_path());
  outputs.insert(outputs.end(), out_dirs.begin(), out_dirs.end());
  check_outputs_distinct(inputs, outputs);
  if (std::error_code ec; !cache.empty() && std::filesystem::exists(cache, ec) &&
                          !std::filesystem::is_directory(cache, ec)) {
    throw InputError(cache.string() + ": not a folder (--cache)");
  }
  for (const auto& dir : out_dirs)
    check_replaceable_folder(dir, "eval output folder", eval_folder_entries(dir));
}

// evaluate(), and the folders it created removed again if it fails before writing into them (a
// roadmap or weights cache it wrote is kept for the next run).
EvaluationResult evaluate_cleanly(const Experiment& x, const EvaluationOptions& options) {
  const auto created = first_missing(options.out_dir);
  const auto created_cache =
      options.cache_dir.empty() ? std::filesystem::path() : first_missing(options.cache_dir);
  const bool root = options.communicator == nullptr || options.communicator->is_root();
  if (root) std::filesystem::create_directories(options.out_dir);
  try {
    return evaluate(x, options);
  } catch (...) {
    remove_empty_folders(created);
    remove_empty_folders(created_cache);
    throw;
  }
}

// One experiment's summary: printed as text unless `json`, returned as JSON.
nlohmann::json print_summary(std::ostream& out, const Experiment& x, const EvaluationResult& r,
                             const std::filesystem::path& report, bool json) {
  nlohmann::json trials = nlohmann::json::array();
  if (!json) {
    out << x.name << ": " << r.nodes << " nodes, " << r.edges << " edges; " << r.total_s << " s\n";
  }
  for (const auto& t : r.trials) {
    const auto& test = t.test;
    trials.push_back(
        {{"name", t.name},
         {"queries", t.queries.size()},
         {"tested", t.tested},
         {"aware_penalty", t.aware_penalty.mean},
         {"shortest_penalty", t.shortest_penalty.mean},
         {"t", test.defined ? nlohmann::json(test.t) : nlohmann::json(nullptr)},
         {"p_one_sided", test.defined ? nlohmann::json(test.p_one_sided) : nlohmann::json(nullptr)},
         {"success", t.success}});
    if (json) continue;
    out << "  " << t.name << ": " << t.queries.size() << " queries";
    if (r.dynamic)
      out << " (" << t.success << " success, " << t.iteration_limit << " iteration limit, "
          << t.no_candidates << " no candidates)";
    out << "; penalty " << t.aware_penalty.mean << " m (visibility-aware) vs "
        << t.shortest_penalty.mean << " m (shortest)";
    if (test.defined)
      out << ", t(" << test.df << ") = " << test.t << ", one-sided p = " << test.p_one_sided;
    out << '\n';
  }
  if (!json) out << "  report: " << report.string() << '\n';
  return {
      {"name", x.name}, {"report", report.string()}, {"seconds", r.total_s}, {"trials", trials}};
}

}  // namespace

int run_eval(const EvalArguments& args, std::ostream& out, std::ostream& diagnostics) {
  // Read every experiment first, so a bad file stops the run before hours of work.
  std::vector<Experiment> experiments;
  for (const auto& d : datasets_of(args)) {
    experiments.push_back(read_experiment(d));
    check_experiment_files(experiments.back());
  }
  const std::filesystem::path root = args.out.empty() ? std::filesystem::path("out") : args.out;
  // A sweep: every experiment at every point, each point's report in a folder of its own.
  const bool sweep = !args.sweep.empty();
  const std::vector<SweepPoint> points =
      sweep ? sweep_points(args.sweep) : std::vector<SweepPoint>{SweepPoint{}};
  std::vector<Experiment> runs;
  std::vector<std::filesystem::path> out_dirs;
  for (const auto& x : experiments) {
    const auto dir = experiments.size() == 1 && !args.out.empty() ? root : root / x.name;
    for (const auto& point : points) {
      runs.push_back(sweep ? with_values(x, point) : x);
      out_dirs.push_back(sweep ? dir / point.folder() : dir);
    }
  }
  EvaluationOptions common = args.evaluation;
  common.communicator = &distributed::Communicator::world();  // mpirun: shared among ranks
  if (sweep && common.cache_dir.empty()) common.cache_dir = root / "cache";  // one roadmap
  check_eval_outputs(experiments, out_dirs, common.cache_dir);
  if (sweep) {
    // The sweep's own folder holds its table, its cache and the points' folders, and nothing of
    // the user's: a folder holding anything else is refused, as eval refuses one.
    std::set<std::filesystem::path> ours{"sweep.md", "sweep.csv", "cache"};
    for (const auto& d : out_dirs) ours.insert(*d.lexically_relative(root).begin());
    check_replaceable_folder(root, "sweep output folder",
                             [&](const std::filesystem::path& relative, bool) {
                               return ours.contains(*relative.begin());
                             });
  }

  nlohmann::json summary = nlohmann::json::array();
  std::vector<SweepRow> rows;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const Experiment& x = runs[i];
    EvaluationOptions options = common;
    options.out_dir = out_dirs[i];
    options.cancelled = interrupted;
    if (args.progress) {
      options.progress = [&x, line = internal::ProgressLine(diagnostics)](
                             std::string_view stage, std::size_t done, std::size_t total) mutable {
        line.update(x.name + ": " + std::string(stage), done, total);
      };
    }
    EvaluationResult r = evaluate_cleanly(x, options);
    summary.push_back(print_summary(out, x, r, options.out_dir / "report.md", args.json));
    if (sweep) {
      rows.push_back({x.name, points[i % points.size()],
                      std::filesystem::relative(out_dirs[i], root), std::move(r)});
    }
  }
  if (sweep && common.communicator->is_root()) {
    OutputTransaction outputs;
    write_sweep_table(root, rows, outputs);
    outputs.commit();
    if (!args.json) out << "sweep: " << (root / "sweep.md").string() << '\n';
  }
  if (args.json) internal::print_json(out, summary);
  return 0;
}

namespace internal {

void add_eval_command(CLI::App& app, Commands& commands) {
  struct Options {
    EvalArguments args;
    std::size_t queries = 0;
    bool no_pictures = false;
    planning::NeighbourMetric neighbours = planning::NeighbourMetric::local;
    bool no_shortcut = false, thesis = false;
    std::vector<std::string> sweep;
    bool progress = false;
  };
  auto o = std::make_shared<Options>();
  auto* command = app.add_subcommand(
      "eval", "Run the thesis's experiments on datasets: tables, t-tests, pictures");
  command->add_option("dataset", o->args.datasets,
                      "Dataset folder (with experiment.yaml); several allowed");
  command->add_flag("--all", o->args.all, "Every exp* dataset under --datasets");
  command->add_option("--datasets", o->args.datasets_root, "Where --all looks")
      ->capture_default_str();
  command->add_option("-o,--out", o->args.out,
                      "Report folder (several datasets: their parent; default out/NAME)");
  command->add_option("--cache", o->args.evaluation.cache_dir,
                      "Roadmap and weights cache (default OUT/cache)");
  auto* queries_option =
      command->add_option("--queries", o->queries, "Queries per trial (default: the experiment's)")
          ->check(whole_number(1, geometry::kMaxCount));
  command->add_flag("--quick", o->args.evaluation.quick,
                    "Small roadmaps and few queries (the experiments' quick settings)");
  command->add_flag("--ground-truth", o->args.evaluation.ground_truth,
                    "Occluders from the dataset's meshes instead of its scans");
  command->add_flag("--no-pictures", o->no_pictures, "Skip the pictures (SVG plots, PNG frames)");
  auto* neighbours_option =
      add_choice(*command, "--neighbours", o->neighbours,
                 "Neighbour rule instead of the experiment's (its task rule runs as local, "
                 "its joint rule as joint-local): local, joint-local, task, pose or joint");
  command
      ->add_option("--max-arc-ratio", o->args.evaluation.max_arc_ratio,
                   "local, joint-local: bound on an edge's sensor arc over its chord "
                   "(default: the experiment's roadmap.local, else 2)")
      ->check(CLI::Range(1.0, 1e6));
  command
      ->add_option("--max-joint-distance", o->args.evaluation.max_joint_distance,
                   "local, joint-local: bound on an edge's joint-space length [rad] "
                   "(default: the experiment's roadmap.local, else 2)")
      ->check(CLI::Range(1e-9, 1e6));
  command->add_flag("--no-shortcut", o->no_shortcut, "Keep the planners' paths as they are");
  command->add_flag("--constrained", o->args.evaluation.constrained,
                    "Also answer every query with the exact psi-constrained planner, reported "
                    "beside the experiment's planner");
  add_choice(*command, "--constrained-cost", o->args.evaluation.constrained_cost,
             {{"weight", planning::PathCriterion::weight},
              {"length", planning::PathCriterion::joint_length}},
             "What the constrained planner minimises: weight (the static planner's) or length");
  command->add_flag("--constrained-cache-per-query", o->args.evaluation.constrained_cache_per_query,
                    "Constrained planner: a fresh edge cache per query, not per trial");
  command
      ->add_option("--densify", o->args.evaluation.densify,
                   "Constrained planner: when a query has no path within psi_max, add up to N "
                   "nodes that see the target near where sight is lost, and retry (0: off)")
      ->check(whole_number(0, geometry::kMaxCount))
      ->capture_default_str();
  command->add_flag("--thesis", o->thesis,
                    "The thesis's mode: each experiment's own neighbour rule (its "
                    "experiment.yaml: task or joint) and no shortcutting");
  command->add_option("--threads", o->args.evaluation.threads, "Threads (0: all cores)")
      ->check(whole_number(0, kMaxThreads));
  command->add_flag("--json", o->args.json, "Print a JSON summary");
  command->add_flag("--progress", o->progress,
                    "Show the progress line even when standard error is not a terminal (under "
                    "mpirun, whose ranks write to pipes: rank 0 shows it)");
  command->add_option("--sweep", o->sweep,
                      "NAME=V1,V2,...: run at every combination of these values (lambda, "
                      "epsilon, merge, psi_max; repeat for several), reports in OUT/POINT and "
                      "one table OUT/sweep.md");
  commands.push_back(
      {command,
       [o, queries_option, neighbours_option](std::ostream& out, std::ostream& diagnostics) {
         o->args.sweep.clear();
         for (const auto& text : o->sweep)
           o->args.sweep.push_back(parse_sweep_axis(text, "--sweep"));
         if (*queries_option) o->args.evaluation.queries = o->queries;
         if (*neighbours_option) o->args.evaluation.neighbours = o->neighbours;
         o->args.evaluation.shortcut = !o->no_shortcut;
         if (o->thesis) {
           o->args.evaluation.neighbours.reset();
           o->args.evaluation.thesis_rules = true;
           o->args.evaluation.shortcut = false;
         }
         o->args.evaluation.pictures = !o->no_pictures;
         o->args.progress = o->progress || progress_wanted();
         return run_eval(o->args, out, diagnostics);
       },
       /*shared_among_ranks=*/true});
}

}  // namespace internal
}  // namespace sightline::apps
