// sightline eval: report.md (tables laid out like the thesis's) and results.json.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <type_traits>

#include "evaluation_output.hpp"
#include "sightline/geometry/atomic_file.hpp"

namespace sightline::apps {
namespace {

std::string number(double v, int digits = 4) {
  if (!std::isfinite(v)) return "n/a";
  char text[64];
  if (v != 0.0 && (std::abs(v) < 1e-3 || std::abs(v) >= 1e6)) {
    std::snprintf(text, sizeof text, "%.*e", digits - 1, v);
  } else {
    std::snprintf(text, sizeof text, "%.*g", digits, v);
  }
  return text;
}

std::string seconds(double s) {
  if (s < 1e-3) return number(s * 1e6, 3) + " µs";
  if (s < 1.0) return number(s * 1e3, 3) + " ms";
  if (s < 3600.0) return number(s, 3) + " s";
  return number(s / 3600.0, 3) + " h";
}

std::string thesis(const ThesisFigures& f, const std::string& key, int digits = 4) {
  const auto v = f.get(key);
  return v ? number(*v, digits) : "";
}

std::string thesis_seconds(const ThesisFigures& f, const std::string& key) {
  const auto v = f.get(key);
  return v ? seconds(*v) : "";
}

// The t-test rows are only meaningful when it is defined.
std::string t_value(const PairedTTest& t, double v, int digits = 4) {
  return t.defined ? number(v, digits) : "n/a";
}

// Means of the quality figures over the queries the thesis tests (the successful ones); the
// sensor ratio over those whose sensor chord is not zero.
struct QualityMeans {
  std::size_t n = 0, ratio_n = 0;
  double joint_length = 0, sensor_length = 0, sensor_ratio = 0, duration = 0, time_out_of_sight = 0,
         w_occ = 0, psi = 0;
};

QualityMeans quality_means(const TrialResult& t, bool aware) {
  QualityMeans m;
  for (const auto& query : t.queries) {
    if (query.aware.status != planning::PlanStatus::success) continue;
    const auto& q = (aware ? query.aware : query.shortest).quality;
    ++m.n;
    m.joint_length += q.joint_length;
    m.sensor_length += q.sensor_length;
    m.duration += q.duration;
    m.time_out_of_sight += q.time_out_of_sight;
    m.w_occ += q.w_occ;
    m.psi += q.psi;
    if (q.sensor_ratio) {
      ++m.ratio_n;
      m.sensor_ratio += *q.sensor_ratio;
    }
  }
  const double n = m.n > 0 ? static_cast<double>(m.n) : std::nan("");
  for (double* v :
       {&m.joint_length, &m.sensor_length, &m.duration, &m.time_out_of_sight, &m.w_occ, &m.psi})
    *v /= n;
  m.sensor_ratio = m.ratio_n > 0 ? m.sensor_ratio / static_cast<double>(m.ratio_n) : std::nan("");
  return m;
}

void quality_table(std::ostream& md, const TrialResult& t, const std::string& aware_name) {
  const QualityMeans a = quality_means(t, true), s = quality_means(t, false);
  md << "| Path quality (means, n = " << a.n << ") | " << aware_name << " | Shortest path |\n"
     << "|---|---|---|\n"
     << "| Joint-space length [rad] | " << number(a.joint_length) << " | " << number(s.joint_length)
     << " |\n"
     << "| Sensor path length [m] | " << number(a.sensor_length) << " | " << number(s.sensor_length)
     << " |\n"
     << "| Sensor path / straight line | " << number(a.sensor_ratio) << " | "
     << number(s.sensor_ratio) << " |\n"
     << "| Duration [s] | " << number(a.duration) << " | " << number(s.duration) << " |\n"
     << "| Time out of sight [s] | " << number(a.time_out_of_sight) << " | "
     << number(s.time_out_of_sight) << " |\n"
     << "| w_occ [m] | " << number(a.w_occ) << " | " << number(s.w_occ) << " |\n"
     << "| psi [m] | " << number(a.psi) << " | " << number(s.psi) << " |\n\n"
     << "Durations: each path timed stop-at-waypoint under the URDF's joint velocity limits and "
        "the "
        "mount file's acceleration limits.\n\n";
}

// The exact psi-constrained planner beside the experiment's own planner and the thesis's.
void constrained_table(std::ostream& md, const TrialResult& t, const std::string& aware_name) {
  const ConstrainedSummary& c = *t.constrained;
  const auto& f = t.thesis;
  double aware_s = 0.0, aware_edges = 0.0;
  for (const auto& q : t.queries) {
    aware_s += q.aware.seconds;
    aware_edges += static_cast<double>(q.aware.evaluated_edges);
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, t.queries.size()));
  md << "| Exact psi-constrained planner | constrained | " << aware_name
     << " | Thesis: " << aware_name << " |\n|---|---|---|---|\n"
     << "| Success (psi <= psi_max) | " << c.success << " | " << t.success << " | "
     << thesis(f, "outcomes.success") << " |\n"
     << "| Proven infeasible (no such path in the roadmap) | " << c.infeasible << " | | |\n"
     << "| Search limit | " << c.search_limit << " | | |\n"
     << "| Penalty mean, successful [m] | " << number(c.penalty.mean) << " | "
     << number(t.aware_penalty.mean) << " | " << thesis(f, "aware.penalty_mean") << " |\n"
     << "| Penalty S.D. | " << number(c.penalty.sd) << " | " << number(t.aware_penalty.sd) << " | "
     << thesis(f, "aware.penalty_sd") << " |\n"
     << "| Length mean, successful [rad] | " << number(c.length.mean) << " | "
     << number(t.aware_length.mean) << " | " << thesis(f, "aware.length_mean") << " |\n"
     << "| psi mean, successful [m] | " << number(c.psi.mean) << " | "
     << number(quality_means(t, true).psi) << " | |\n"
     << "| Mean query time, every query | " << seconds(c.all_seconds.mean) << " | "
     << seconds(aware_s / n) << " | " << thesis_seconds(f, "query_s") << " |\n"
     << "| Edges evaluated per query | " << number(c.evaluated_edges.mean) << " | "
     << number(aware_edges / n) << " | |\n"
     << "| Densified queries (nodes added, mean) | " << c.densified << " ("
     << number(c.added_nodes.mean) << ") | | |\n\n";
}

void trial_tables(std::ostream& md, const EvaluationResult& r, const TrialResult& t, bool dynamic) {
  const auto& f = t.thesis;
  md << "## " << t.name << "\n\n";
  md << "Scene: " << t.scene_source << ", " << t.occluders << " occluders (" << t.occluder_triangles
     << " triangles); occlusion boundary " << t.boundary_polygons << " polygons";
  if (t.components_reused > 0) {
    md << ", " << t.components_rebuilt << " components rebuilt and " << t.components_reused
       << " reused after the scene change";
  }
  md << ". Query endpoints drawn from " << t.endpoint_candidates << " nodes.\n\n";

  const std::string n = dynamic ? "n = " + std::to_string(t.tested) + " successful of " +
                                      std::to_string(t.queries.size())
                                : "n = " + std::to_string(t.tested);
  const std::string aware = dynamic ? "Dynamic planner" : "Occlusion avoiding";
  md << "| " << n << " | " << aware << " | Shortest path | Thesis: " << aware
     << " | Thesis: shortest path |\n"
     << "|---|---|---|---|---|\n"
     << "| Length mean [rad] | " << number(t.aware_length.mean) << " | "
     << number(t.shortest_length.mean) << " | " << thesis(f, "aware.length_mean") << " | "
     << thesis(f, "shortest.length_mean") << " |\n"
     << "| Length S.D. | " << number(t.aware_length.sd) << " | " << number(t.shortest_length.sd)
     << " | " << thesis(f, "aware.length_sd") << " | " << thesis(f, "shortest.length_sd") << " |\n"
     << "| Penalty mean [m] | " << number(t.aware_penalty.mean) << " | "
     << number(t.shortest_penalty.mean) << " | " << thesis(f, "aware.penalty_mean") << " | "
     << thesis(f, "shortest.penalty_mean") << " |\n"
     << "| Penalty S.D. | " << number(t.aware_penalty.sd) << " | " << number(t.shortest_penalty.sd)
     << " | " << thesis(f, "aware.penalty_sd") << " | " << thesis(f, "shortest.penalty_sd")
     << " |\n\n";

  const auto& test = t.test;
  md << "| Paired t-test (shortest - " << (dynamic ? "dynamic" : "occlusion avoiding")
     << ") | ours | thesis |\n"
     << "|---|---|---|\n"
     << "| Difference mean [m] | " << number(test.difference.mean) << " | "
     << thesis(f, "difference_mean") << " |\n"
     << "| Difference S.D. | " << number(test.difference.sd) << " | " << thesis(f, "difference_sd")
     << " |\n"
     << "| T(df) | " << t_value(test, test.t) << " (" << (test.defined ? number(test.df) : "n/a")
     << ") | " << thesis(f, "t") << (f.get("df") ? " (" + thesis(f, "df") + ")" : "") << " |\n"
     << "| Tcrit, one-sided 0.05 | " << t_value(test, test.t_crit_one_sided) << " | "
     << thesis(f, "t_crit") << " (as reported) |\n"
     << "| Tcrit, two-sided 0.05 | " << t_value(test, test.t_crit_two_sided) << " | |\n"
     << "| p, one-sided | " << t_value(test, test.p_one_sided) << " | " << thesis(f, "p") << " |\n"
     << "| 95% C.I. half-width [m] | " << t_value(test, test.ci95) << " | " << thesis(f, "ci95")
     << " |\n\n";
  if (test.defined) {
    md << (test.p_one_sided < 0.01
               ? "The visibility-aware paths lose sight of the target over a significantly shorter "
                 "distance than the shortest paths (one-sided p < 0.01).\n\n"
               : "The difference is not significant at p < 0.01.\n\n");
  }

  if (dynamic) {
    md << "| Outcomes | ours | thesis |\n|---|---|---|\n"
       << "| Queries | " << t.queries.size() << " | " << thesis(f, "queries") << " |\n"
       << "| Success (psi <= psi_max) | " << t.success << " | " << thesis(f, "outcomes.success")
       << " |\n"
       << "| Iteration limit | " << t.iteration_limit << " | "
       << thesis(f, "outcomes.iteration_limit") << " |\n"
       << "| No candidates left | " << t.no_candidates << " | "
       << thesis(f, "outcomes.no_candidates") << " |\n"
       << "| Mean iterations (successful) | " << number(t.aware_iterations.mean, 3) << " | "
       << thesis(f, "iterations_mean", 3) << " |\n"
       << "| Mean query time (successful) | " << seconds(t.aware_seconds.mean) << " | "
       << thesis_seconds(f, "query_s") << " |\n"
       << "| Boundary built or updated | " << seconds(t.boundary_s) << " | "
       << thesis_seconds(f, "boundary_s") << " |\n\n";
  } else {
    double query = 0.0;
    for (const auto& q : t.queries) query += q.aware.seconds;
    query /= static_cast<double>(std::max<std::size_t>(1, t.queries.size()));
    md << "| Computation | ours | thesis |\n|---|---|---|\n"
       << "| Roadmap edges | " << r.edges << " | " << thesis(f, "edges", 6) << " |\n"
       << "| Total penalty computation | " << (t.weights_reused ? "cached" : seconds(t.weights_s))
       << " | " << thesis_seconds(f, "precompute_s") << " |\n"
       << "| Mean penalty computation per edge | "
       << (t.weights_reused || r.edges == 0 ? "cached"
                                            : seconds(t.weights_s / static_cast<double>(r.edges)))
       << " | " << thesis_seconds(f, "per_edge_s") << " |\n"
       << "| Mean query time | " << seconds(query) << " | " << thesis_seconds(f, "query_s")
       << " |\n\n";
  }
  if (t.constrained) constrained_table(md, t, aware);
  quality_table(md, t, aware);
  for (const auto& p : t.pictures) {
    if (p.extension() == ".html") {  // a viewer page: a link, not an image
      md << "[3D view: " << p.filename().string() << "](" << p.generic_string() << ")\n\n";
    } else {
      md << "![" << p.filename().string() << "](" << p.generic_string() << ")\n\n";
    }
  }
}

nlohmann::json summary_json(const Summary& s) {
  return {{"n", s.n}, {"mean", s.mean}, {"sd", s.sd}};
}

nlohmann::json finite(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json quality_means_json(const QualityMeans& m) {
  return {{"n", m.n},
          {"joint_length", finite(m.joint_length)},
          {"sensor_length", finite(m.sensor_length)},
          {"sensor_ratio", finite(m.sensor_ratio)},
          {"sensor_ratio_n", m.ratio_n},
          {"duration", finite(m.duration)},
          {"time_out_of_sight", finite(m.time_out_of_sight)},
          {"w_occ", finite(m.w_occ)},
          {"psi", finite(m.psi)}};
}

nlohmann::json path_json(const PathRecord& p) {
  return {{"status", std::string(planning::to_string(p.status))},
          {"nodes", p.nodes},
          {"w_occ", p.w_occ},
          {"w_dist", p.w_dist},
          {"psi", p.psi},
          {"iterations", p.iterations},
          {"evaluated_edges", p.evaluated_edges},
          {"seconds", p.seconds},
          {"added_nodes", p.added_nodes},
          {"quality", quality_json(p.quality)}};
}

nlohmann::json results_json(const EvaluationResult& r) {
  nlohmann::json trials = nlohmann::json::array();
  for (const auto& t : r.trials) {
    nlohmann::json queries = nlohmann::json::array();
    for (const auto& q : t.queries) {
      queries.push_back({{"start", q.start},
                         {"goal", q.goal},
                         {"shortest", path_json(q.shortest)},
                         {"aware", path_json(q.aware)}});
      if (q.constrained) queries.back()["constrained"] = path_json(*q.constrained);
    }
    const auto& test = t.test;
    nlohmann::json thesis = t.thesis.values;
    thesis["table"] = t.thesis.table;
    nlohmann::json pictures = nlohmann::json::array();
    for (const auto& p : t.pictures) pictures.push_back(p.generic_string());
    trials.push_back({{"name", t.name},
                      {"scene",
                       {{"source", t.scene_source},
                        {"occluders", t.occluders},
                        {"triangles", t.occluder_triangles},
                        {"boundary_polygons", t.boundary_polygons},
                        {"components_rebuilt", t.components_rebuilt},
                        {"components_reused", t.components_reused},
                        {"scene_s", t.scene_s},
                        {"boundary_s", t.boundary_s}}},
                      {"endpoint_candidates", t.endpoint_candidates},
                      {"weights", {{"reused", t.weights_reused}, {"seconds", t.weights_s}}},
                      {"outcomes",
                       {{"success", t.success},
                        {"iteration_limit", t.iteration_limit},
                        {"no_candidates", t.no_candidates},
                        {"no_path", t.no_path}}},
                      {"tested", t.tested},
                      {"aware",
                       {{"penalty", summary_json(t.aware_penalty)},
                        {"length", summary_json(t.aware_length)},
                        {"iterations", summary_json(t.aware_iterations)},
                        {"seconds", summary_json(t.aware_seconds)},
                        {"quality", quality_means_json(quality_means(t, true))}}},
                      {"shortest",
                       {{"penalty", summary_json(t.shortest_penalty)},
                        {"length", summary_json(t.shortest_length)},
                        {"quality", quality_means_json(quality_means(t, false))}}},
                      {"t_test",
                       {{"defined", test.defined},
                        {"n", test.n},
                        {"difference", summary_json(test.difference)},
                        {"t", finite(test.t)},
                        {"df", test.df},
                        {"t_crit_one_sided", test.t_crit_one_sided},
                        {"t_crit_two_sided", test.t_crit_two_sided},
                        {"p_one_sided", test.p_one_sided},
                        {"p_two_sided", test.p_two_sided},
                        {"ci95", test.ci95}}},
                      {"thesis", thesis},
                      {"pictures", pictures},
                      {"queries", queries}});
    if (t.constrained) {
      const auto& c = *t.constrained;
      trials.back()["constrained"] = {{"outcomes",
                                       {{"success", c.success},
                                        {"infeasible", c.infeasible},
                                        {"search_limit", c.search_limit},
                                        {"no_path", c.no_path}}},
                                      {"both_success", c.both},
                                      {"penalty", summary_json(c.penalty)},
                                      {"length", summary_json(c.length)},
                                      {"psi", summary_json(c.psi)},
                                      {"seconds", summary_json(c.seconds)},
                                      {"all_seconds", summary_json(c.all_seconds)},
                                      {"evaluated_edges", summary_json(c.evaluated_edges)},
                                      {"densified", c.densified},
                                      {"added_nodes", summary_json(c.added_nodes)}};
    }
  }
  return {{"name", r.name},
          {"title", r.title},
          {"dataset", r.dataset.generic_string()},
          {"quick", r.quick},
          {"roadmap",
           {{"nodes", r.nodes},
            {"edges", r.edges},
            {"components", r.components},
            {"largest_component", r.largest_component},
            {"k", r.k},
            {"neighbours", r.neighbours},
            {"screen", r.screen},
            {"reused", r.roadmap_reused},
            {"seconds", r.roadmap_s},
            {"edge_quality",
             {{"measured", r.edge_quality.measured},
              {"joint_length_mean", r.edge_quality.joint_length},
              {"sensor_arc_mean", r.edge_quality.sensor_arc},
              {"sensor_chord_mean", r.edge_quality.sensor_chord},
              {"arc_ratio_mean", r.edge_quality.arc_ratio},
              {"arc_ratio_max", r.edge_quality.max_arc_ratio}}}}},
          {"shortcut", r.shortcut},
          {"trials", trials},
          {"total_s", r.total_s}};
}

}  // namespace

void write_outputs(EvaluationResult& r, const EvaluationOptions& options,
                   OutputTransaction& outputs) {
  std::ostringstream md;
  md << "# " << r.title << "\n\n"
     << "Dataset `" << r.dataset.generic_string() << "`"
     << (r.quick ? ", quick run (small roadmap, few queries)" : "") << ". Roadmap: " << r.nodes
     << " nodes, " << r.edges << " edges, k = " << r.k << ", neighbour rule " << r.neighbours
     << (r.neighbours == "local"         ? " (task-space neighbours joined by local motions)"
         : r.neighbours == "joint-local" ? " (joint-space neighbours joined by local motions)"
                                         : "")
     << ", node screen " << r.screen << ", " << r.components << " components (largest "
     << r.largest_component << " nodes); "
     << (r.roadmap_reused ? "loaded from the cache" : "built in " + seconds(r.roadmap_s))
     << ". Its edges (" << r.edge_quality.measured << " measured) move the joints "
     << number(r.edge_quality.joint_length, 3) << " rad and the sensor "
     << number(r.edge_quality.sensor_arc, 3) << " m on average, "
     << number(r.edge_quality.arc_ratio, 3) << " times the straight line between its ends (at most "
     << number(r.edge_quality.max_arc_ratio, 3) << "). Paths "
     << (r.shortcut ? "of the visibility-aware planner shortened by visibility-keeping shortcuts "
                      "(the shortest paths as planned)"
                    : "as planned (no shortcuts)")
     << ". Penalties are the sensor's distance travelled without the target in sight [m]; lengths "
        "are joint-space "
        "[rad]. Whole run: "
     << seconds(r.total_s) << ".\n\n";
  for (const auto& t : r.trials) trial_tables(md, r, t, r.dynamic);
  const auto report = options.out_dir / "report.md";
  const auto results = options.out_dir / "results.json";
  outputs.write(report, [&](std::ostream& os) { os << md.str(); });
  outputs.write(results, [&](std::ostream& os) {
    os << results_json(r).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  });
  r.outputs.push_back(report);
  r.outputs.push_back(results);
}

nlohmann::json quality_json(const planning::PathQuality& q) {
  nlohmann::json j = nlohmann::json::object();
  q.visit_fields([&](const char* name, const auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::optional<double>>) {
      j[name] = v ? nlohmann::json(*v) : nlohmann::json();
    } else {
      j[name] = v;
    }
  });
  return j;
}

}  // namespace sightline::apps
