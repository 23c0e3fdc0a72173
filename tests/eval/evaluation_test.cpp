// The experiment runner on a tiny experiment (the bundled exp3 workcell, a 60-node roadmap, a
// few queries, ground-truth occluders): its results agree with each other and with the files it
// writes, two runs give the same results and files, and a cancelled run writes nothing.

#include "sightline/eval/evaluation.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "../support/temp_dir.hpp"
#include "sightline/files/experiment.hpp"
#include "sightline/geometry/cancellation.hpp"
#include "sightline/viewer/viewer.hpp"

namespace sightline::apps {
namespace {

const std::filesystem::path kDatasets = std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets";

std::string read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every file below `dir` (relative path -> bytes).
std::map<std::string, std::string> files_below(const std::filesystem::path& dir) {
  std::map<std::string, std::string> out;
  if (!std::filesystem::exists(dir)) return out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.is_regular_file())
      out[std::filesystem::relative(e.path(), dir).generic_string()] = read(e.path());
  }
  return out;
}

// The exp3 workcell with a 60-node roadmap and `queries` queries, in `dir`.
Experiment tiny_experiment(const test::TempDir& dir, const std::string& planner = "{kind: static}",
                           int queries = 4) {
  const auto robots = kDatasets / "robots" / "crs_a465";
  const auto scene = kDatasets / "exp3_s_channel" / "scene";
  const std::string yaml =
      "name: tiny\ntitle: \"A tiny run\"\n"
      "robot: {urdf: \"" +
      (robots / "crs_a465.urdf").string() + "\", mount: \"" + (robots / "mount.yaml").string() +
      "\"}\n" +
      "target: [0.02, 0.01, 1.8]\n"
      "obstacles:\n  - {id: pillar, mesh: \"" +
      (scene / "pillar.ply").string() + "\"}\n" +
      "roadmap: {nodes: 60, k: 6, neighbours: task, screen: fov, seed: 1}\n"
      "visibility: {field_of_view: true, epsilon: 0.01, merge: 0.01, lambda: 0.99}\n"
      "planner: " +
      planner +
      "\n"
      "trials:\n  - name: \"four queries\"\n    occluders: [{id: panel, mesh: \"" +
      (scene / "panel.ply").string() + "\"}]\n    queries: " + std::to_string(queries) +
      "\n    seed: 7\n";
  return read_experiment(dir.write("experiment.yaml", yaml));
}

EvaluationOptions options_for(const std::filesystem::path& out,
                              const std::filesystem::path& cache) {
  EvaluationOptions options;
  options.out_dir = out;
  options.cache_dir = cache;
  options.picture_queries = 1;
  options.threads = 2;
  return options;
}

// results.json without what depends on the clock.
nlohmann::json without_timings(nlohmann::json j) {
  if (j.is_object()) {
    for (const char* key : {"seconds", "total_s", "scene_s", "boundary_s"}) j.erase(key);
    for (auto& [key, value] : j.items()) value = without_timings(value);
  } else if (j.is_array()) {
    for (auto& value : j) value = without_timings(value);
  }
  return j;
}

class EvaluateTiny : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    experiment_ = new Experiment(tiny_experiment(*dir_));
    result_ = new EvaluationResult(
        evaluate(*experiment_, options_for(dir_->path() / "out", dir_->path() / "cache")));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete experiment_;
    delete dir_;
  }
  static test::TempDir* dir_;
  static Experiment* experiment_;
  static EvaluationResult* result_;
};
test::TempDir* EvaluateTiny::dir_ = nullptr;
Experiment* EvaluateTiny::experiment_ = nullptr;
EvaluationResult* EvaluateTiny::result_ = nullptr;

TEST_F(EvaluateTiny, ResultsAreConsistent) {
  const EvaluationResult& r = *result_;
  EXPECT_EQ(r.name, "tiny");
  EXPECT_FALSE(r.dynamic);
  EXPECT_FALSE(r.roadmap_reused);
  EXPECT_EQ(r.nodes, 60u);
  EXPECT_EQ(r.k, 6u);
  EXPECT_GE(r.nodes, r.largest_component);
  EXPECT_GE(r.components, 1u);
  ASSERT_EQ(r.trials.size(), 1u);
  const TrialResult& t = r.trials[0];
  EXPECT_EQ(t.scene_source, "ground truth");
  EXPECT_EQ(t.occluders, 1u);
  ASSERT_EQ(t.queries.size(), 4u);
  EXPECT_LE(t.endpoint_candidates, r.largest_component);
  // Static planning inside one component: every query succeeds, both paths join start and goal.
  EXPECT_EQ(t.success + t.iteration_limit + t.no_candidates + t.no_path, t.queries.size());
  EXPECT_EQ(t.success, t.queries.size());
  std::vector<double> aware, shortest;
  for (const auto& q : t.queries) {
    for (const PathRecord* p : {&q.aware, &q.shortest}) {
      EXPECT_EQ(p->status, planning::PlanStatus::success);
      ASSERT_FALSE(p->nodes.empty());
      EXPECT_EQ(p->nodes.front(), q.start);
      EXPECT_EQ(p->nodes.back(), q.goal);
      EXPECT_GE(p->w_occ, 0.0);
      EXPECT_LE(p->psi, p->w_occ + 1e-12);
    }
    // The shortest path is shortest in joint space (among roadmap paths: the aware path's
    // shortcuts may leave the roadmap, so only without them).
    if (!r.shortcut) {
      EXPECT_LE(q.shortest.w_dist, q.aware.w_dist + 1e-9);
    }
    aware.push_back(q.aware.w_occ);
    shortest.push_back(q.shortest.w_occ);
  }
  // The summaries and the test are those of the queries.
  EXPECT_EQ(t.tested, 4u);
  EXPECT_DOUBLE_EQ(t.aware_penalty.mean, summarise(aware).mean);
  EXPECT_DOUBLE_EQ(t.shortest_penalty.mean, summarise(shortest).mean);
  EXPECT_DOUBLE_EQ(t.test.difference.mean, paired_t_test(shortest, aware).difference.mean);
  EXPECT_EQ(t.test.defined, paired_t_test(shortest, aware).defined);
}

// The exact constrained planner beside the static one: on the static planner's weights (none
// evaluated again), never a lower mixed weight than the unconstrained optimum, the same weight
// whenever the static path already keeps psi <= psi_max, and psi <= psi_max when it succeeds.
TEST(EvaluateConstrained, AgreesWithTheStaticPlanner) {
  const test::TempDir dir;
  Experiment x = tiny_experiment(dir);
  EvaluationOptions options = options_for(dir.path() / "out", dir.path() / "cache");
  options.constrained = true;
  options.shortcut = false;  // the planners' own optima
  options.pictures = false;
  const double lambda = x.visibility.lambda;
  const auto weight = [&](const PathRecord& p) {
    return (1.0 - lambda) * p.w_dist + lambda * p.w_occ;
  };
  std::size_t equal = 0, bounded = 0;
  for (double psi_max : {1e3, 0.05, 0.01}) {
    SCOPED_TRACE("psi_max " + std::to_string(psi_max));
    x.psi_max = psi_max;
    const EvaluationResult r = evaluate(x, options);
    ASSERT_EQ(r.trials.size(), 1u);
    const TrialResult& t = r.trials[0];
    ASSERT_TRUE(t.constrained);
    for (const auto& q : t.queries) {
      ASSERT_TRUE(q.constrained);
      const PathRecord& c = *q.constrained;
      EXPECT_EQ(c.evaluated_edges, 0u);
      if (c.status != planning::PlanStatus::success) {
        EXPECT_EQ(c.status, planning::PlanStatus::infeasible);
        EXPECT_GT(q.aware.psi, psi_max);  // else the static path would be a feasible one
        ++bounded;
        continue;
      }
      EXPECT_EQ(c.nodes.front(), q.start);
      EXPECT_EQ(c.nodes.back(), q.goal);
      EXPECT_LE(c.psi, psi_max);
      EXPECT_GE(weight(c), weight(q.aware) - 1e-9);
      if (q.aware.psi <= psi_max) {
        EXPECT_NEAR(weight(c), weight(q.aware), 1e-9);
        ++equal;
      } else {
        ++bounded;
      }
    }
    const auto& c = *t.constrained;
    EXPECT_EQ(c.success + c.infeasible + c.search_limit + c.no_path, t.queries.size());
    const auto json = nlohmann::json::parse(read(dir.path() / "out" / "results.json"));
    EXPECT_EQ(json.at("trials").at(0).at("constrained").at("outcomes").at("success"), c.success);
    EXPECT_TRUE(json.at("trials").at(0).at("queries").at(0).contains("constrained"));
    EXPECT_NE(read(dir.path() / "out" / "report.md").find("| Exact psi-constrained planner |"),
              std::string::npos);
  }
  EXPECT_GE(equal, 4u);    // psi_max 1e3: every query
  EXPECT_GT(bounded, 0u);  // the bound changed some answer (a longer path, or none)
}

// eval --densify: a query answered on the roadmap is answered the same way; one proven
// infeasible is densified (within the budget) and may become feasible, within psi_max.
TEST(EvaluateConstrained, DensifiesOnlyQueriesWithoutAPath) {
  const test::TempDir dir;
  Experiment x = tiny_experiment(dir);
  x.psi_max = 0.01;
  EvaluationOptions options = options_for(dir.path() / "out", dir.path() / "cache");
  options.constrained = true;
  options.shortcut = false;
  options.pictures = false;
  const EvaluationResult plain = evaluate(x, options);
  options.densify = 12;
  const EvaluationResult dense = evaluate(x, options);
  const auto& p = plain.trials.at(0).queries;
  const auto& d = dense.trials.at(0).queries;
  ASSERT_EQ(p.size(), d.size());
  std::size_t densified = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const PathRecord &a = *p[i].constrained, &b = *d[i].constrained;
    if (a.status == planning::PlanStatus::success) {
      EXPECT_EQ(b.nodes, a.nodes);
      EXPECT_EQ(b.added_nodes, 0u);
      continue;
    }
    EXPECT_LE(b.added_nodes, 12u);
    if (b.added_nodes > 0) ++densified;
    if (b.status == planning::PlanStatus::success) {
      EXPECT_LE(b.psi, x.psi_max);
    }
  }
  EXPECT_EQ(dense.trials.at(0).constrained->densified, densified);
  EXPECT_GT(densified, 0u);
}

// Over every query of a run, static and dynamic: the shortcuts never make a visibility-aware path
// lose more sight or break the dynamic planner's psi bound, never lengthen it, and leave the
// shortest-path baseline as planned.
// An experiment naming the thesis's joint rule runs its local form, joint-local, with the
// bounds of its roadmap.local (options override them); --thesis runs the joint rule itself.
TEST(EvaluateNeighbourRules, TheJointRuleRunsAsJointLocalWithTheExperimentsBounds) {
  const test::TempDir dir;
  Experiment x = tiny_experiment(dir, "{kind: static}", 2);
  x.roadmap.neighbours = "joint";
  x.roadmap.local.max_arc_ratio = 3.0;
  x.roadmap.local.max_joint_distance = 100.0;
  auto built = [](const EvaluationOptions& options) {
    std::vector<planning::Roadmap> roadmaps;
    for (const auto& entry : std::filesystem::directory_iterator(options.cache_dir)) {
      if (entry.path().extension() == ".slr") roadmaps.push_back(planning::load_roadmap(entry));
    }
    return roadmaps;
  };
  EvaluationOptions options = options_for(dir.path() / "out", dir.path() / "cache");
  options.pictures = false;
  EXPECT_EQ(evaluate(x, options).neighbours, "joint-local");
  auto roadmaps = built(options);
  ASSERT_EQ(roadmaps.size(), 1u);
  EXPECT_EQ(roadmaps[0].parameters().metric, planning::NeighbourMetric::joint_local);
  EXPECT_EQ(roadmaps[0].parameters().local, x.roadmap.local);

  options.cache_dir = dir.path() / "cache-override";
  options.max_arc_ratio = 1.5;
  EXPECT_EQ(evaluate(x, options).neighbours, "joint-local");
  roadmaps = built(options);
  ASSERT_EQ(roadmaps.size(), 1u);
  EXPECT_EQ(roadmaps[0].parameters().local.max_arc_ratio, 1.5);
  EXPECT_EQ(roadmaps[0].parameters().local.max_joint_distance, 100.0);

  options.cache_dir = dir.path() / "cache-thesis";
  options.thesis_rules = true;
  options.shortcut = false;
  EXPECT_EQ(evaluate(x, options).neighbours, "joint");
}

TEST(EvaluateShortcuts, NeverLoseSightOnAnyQuery) {
  std::size_t shortened = 0;
  for (const char* planner : {"{kind: static}", "{kind: dynamic, psi_max: 0.02}"}) {
    SCOPED_TRACE(planner);
    const test::TempDir dir;
    const Experiment x = tiny_experiment(dir, planner, 12);
    EvaluationOptions options = options_for(dir.path() / "out", dir.path() / "cache");
    options.pictures = false;
    const EvaluationResult with = evaluate(x, options);
    options.shortcut = false;
    const EvaluationResult without = evaluate(x, options);
    EXPECT_EQ(with.neighbours, "local");  // the experiment's task rule runs as local
    ASSERT_EQ(with.trials.size(), 1u);
    const auto& a = with.trials[0].queries;
    const auto& b = without.trials[0].queries;
    ASSERT_EQ(a.size(), 12u);
    ASSERT_EQ(b.size(), a.size());
    for (std::size_t q = 0; q < a.size(); ++q) {
      SCOPED_TRACE("query " + std::to_string(q));
      EXPECT_EQ(a[q].shortest.nodes, b[q].shortest.nodes);
      EXPECT_EQ(a[q].shortest.w_occ, b[q].shortest.w_occ);
      EXPECT_EQ(a[q].aware.status, b[q].aware.status);
      EXPECT_LE(a[q].aware.w_occ, b[q].aware.w_occ + 1e-12);
      EXPECT_LE(a[q].aware.w_dist, b[q].aware.w_dist + 1e-12);
      if (with.dynamic && b[q].aware.status == planning::PlanStatus::success) {
        EXPECT_LE(a[q].aware.psi, std::max(x.psi_max, b[q].aware.psi) + 1e-12);
      }
      if (a[q].aware.nodes.size() < b[q].aware.nodes.size()) ++shortened;
    }
  }
  EXPECT_GT(shortened, 0u) << "no path was shortened: the test shows nothing";
}

TEST_F(EvaluateTiny, WrittenFilesAgreeWithTheResult) {
  const auto out = dir_->path() / "out";
  const TrialResult& t = result_->trials[0];
  EXPECT_EQ(result_->outputs,
            (std::vector<std::filesystem::path>{out / "report.md", out / "results.json"}));
  // One query drawn: its top-down plot, its frames and (with three.js installed) its viewer page.
  const bool page = std::filesystem::is_regular_file(viewer::default_three_module());
  ASSERT_EQ(t.pictures.size(), page ? 3u : 2u);
  EXPECT_EQ(t.pictures[0], "pictures/tiny_four_queries_query_1_top.svg");
  EXPECT_EQ(t.pictures[1], "pictures/tiny_four_queries_query_1_frames.png");
  if (page) {
    EXPECT_EQ(t.pictures[2], "pictures/tiny_four_queries_query_1_view.html");
    EXPECT_TRUE(read(out / t.pictures[2]).starts_with("<!DOCTYPE html>"));
  }
  std::set<std::string> expected{"report.md", "results.json"};
  for (const auto& p : t.pictures) expected.insert(p.generic_string());
  std::set<std::string> written;
  for (const auto& [name, bytes] : files_below(out)) written.insert(name);
  EXPECT_EQ(written, expected);
  EXPECT_TRUE(read(out / t.pictures[0]).starts_with("<?xml"));
  EXPECT_TRUE(read(out / t.pictures[1]).starts_with("\x89PNG"));

  const auto json = nlohmann::json::parse(read(out / "results.json"));
  const auto& trial = json.at("trials").at(0);
  ASSERT_EQ(trial.at("queries").size(), t.queries.size());
  for (std::size_t i = 0; i < t.queries.size(); ++i) {
    const auto& q = trial.at("queries").at(i);
    EXPECT_EQ(q.at("start"), t.queries[i].start);
    EXPECT_EQ(q.at("aware").at("status"), "success");
    EXPECT_EQ(q.at("aware").at("nodes").get<std::vector<std::uint32_t>>(),
              t.queries[i].aware.nodes);
    EXPECT_EQ(q.at("shortest").at("w_occ").get<double>(), t.queries[i].shortest.w_occ);
    // Path quality of both paths: joint length as the planner measured it (w_dist, joint
    // space), the sensor's path no shorter than its chord, a positive duration.
    for (const char* who : {"aware", "shortest"}) {
      const auto& quality = q.at(who).at("quality");
      const PathRecord& p =
          std::string(who) == "aware" ? t.queries[i].aware : t.queries[i].shortest;
      EXPECT_NEAR(quality.at("joint_length").get<double>(), p.w_dist, 1e-9 * (1 + p.w_dist));
      EXPECT_EQ(quality.at("joint_length").get<double>(), p.quality.joint_length);
      EXPECT_GE(quality.at("sensor_length").get<double>(),
                quality.at("sensor_chord").get<double>() - 1e-12);
      EXPECT_GT(quality.at("duration").get<double>(), 0.0);
      EXPECT_EQ(quality.at("w_occ").get<double>(), p.w_occ);
      EXPECT_EQ(quality.at("psi").get<double>(), p.psi);
      EXPECT_TRUE(quality.contains("sensor_ratio") && quality.contains("time_out_of_sight"));
    }
  }
  for (const char* who : {"aware", "shortest"}) {
    const auto& means = trial.at(who).at("quality");
    EXPECT_EQ(means.at("n"), t.tested);
    double sum = 0.0;
    for (const auto& q : t.queries)
      sum += (std::string(who) == "aware" ? q.aware : q.shortest).quality.duration;
    EXPECT_NEAR(means.at("duration").get<double>(), sum / static_cast<double>(t.tested), 1e-9);
  }
  EXPECT_EQ(trial.at("outcomes").at("success"), t.success);
  nlohmann::json pictures = nlohmann::json::array();
  for (const auto& p : t.pictures) pictures.push_back(p.generic_string());
  EXPECT_EQ(trial.at("pictures"), pictures);
  const std::string report = read(out / "report.md");
  EXPECT_NE(report.find("](pictures/tiny_four_queries_query_1_top.svg)"), std::string::npos);
  EXPECT_NE(report.find("| n = 4 |"), std::string::npos);
  EXPECT_NE(report.find("| Path quality (means, n = 4) |"), std::string::npos);
  EXPECT_NE(report.find("| Sensor path / straight line |"), std::string::npos);
}

TEST_F(EvaluateTiny, TwoRunsGiveTheSameResultsAndFiles) {
  const test::TempDir again;
  const auto second =
      evaluate(*experiment_, options_for(again.path() / "out", again.path() / "cache"));
  EXPECT_FALSE(second.roadmap_reused);  // built afresh, in its own cache
  ASSERT_EQ(second.trials.size(), 1u);
  const auto& a = result_->trials[0].queries;
  const auto& b = second.trials[0].queries;
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].start, b[i].start);
    EXPECT_EQ(a[i].aware.nodes, b[i].aware.nodes);
    EXPECT_EQ(a[i].shortest.nodes, b[i].shortest.nodes);
    EXPECT_EQ(a[i].aware.w_occ, b[i].aware.w_occ);
  }
  const auto out1 = dir_->path() / "out", out2 = again.path() / "out";
  for (const auto& p : second.trials[0].pictures) {
    EXPECT_EQ(read(out1 / p), read(out2 / p)) << p;
  }
  EXPECT_EQ(without_timings(nlohmann::json::parse(read(out1 / "results.json"))),
            without_timings(nlohmann::json::parse(read(out2 / "results.json"))));
  EXPECT_EQ(files_below(dir_->path() / "cache"), files_below(again.path() / "cache"));
}

TEST_F(EvaluateTiny, ACancelledRunWritesNothing) {
  // A run into a fresh folder with the warm cache, counting the polls of the hook.
  const auto cache = dir_->path() / "cache";
  std::size_t polls = 0;
  {
    const test::TempDir counted;
    EvaluationOptions options = options_for(counted.path() / "out", cache);
    options.cancelled = [&polls] { return ++polls, false; };
    EXPECT_TRUE(evaluate(*experiment_, options).roadmap_reused);
  }
  ASSERT_GT(polls, 3u);
  // Stopped at the first poll, in the middle, and at the last one: nothing in a new output
  // folder, and an earlier run's outputs are left as they were.
  const auto earlier = files_below(dir_->path() / "out");
  for (const std::size_t stop : {std::size_t{1}, polls / 2, polls}) {
    SCOPED_TRACE("cancelled at poll " + std::to_string(stop) + " of " + std::to_string(polls));
    const test::TempDir fresh;
    for (const auto& out : {fresh.path() / "out", dir_->path() / "out"}) {
      EvaluationOptions options = options_for(out, cache);
      std::size_t n = 0;
      options.cancelled = [&n, stop] { return ++n >= stop; };
      EXPECT_THROW(static_cast<void>(evaluate(*experiment_, options)), Cancelled);
    }
    EXPECT_TRUE(files_below(fresh.path() / "out").empty());
    EXPECT_EQ(files_below(dir_->path() / "out"), earlier);
  }
}

}  // namespace
}  // namespace sightline::apps
