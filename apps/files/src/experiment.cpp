#include "sightline/files/experiment.hpp"

#include <limits>

#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"
#include "yaml_reader.hpp"

namespace sightline::apps {
namespace {

// Why `name` cannot name the experiment's report folder (OUT/NAME) and cache files
// (NAME-roadmap-...), or empty: it must stay one file name inside the output folder.
std::string name_problem(const std::string& name) {
  if (name == "." || name == "..") return "'" + name + "' is not a usable folder name";
  if (name.size() > 128) return "longer than 128 characters";
  for (const char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '/' || c == '\\')
      return "'" + name + "' holds a path separator (the name must be one folder name)";
    if (u < 0x20 || u == 0x7f) return "holds a control character";
  }
  // UTF-8 (it becomes a path in the report and results.json).
  for (std::size_t i = 0; i < name.size();) {
    const auto u = static_cast<unsigned char>(name[i]);
    const std::size_t length = u < 0x80           ? 1
                               : (u >> 5) == 0x6  ? 2
                               : (u >> 4) == 0xe  ? 3
                               : (u >> 3) == 0x1e ? 4
                                                  : 0;
    if (length == 0 || i + length > name.size()) return "is not UTF-8 text";
    for (std::size_t k = 1; k < length; ++k) {
      if ((static_cast<unsigned char>(name[i + k]) >> 6) != 0x2) return "is not UTF-8 text";
    }
    i += length;
  }
  return {};
}

class ExperimentReader : public internal::YamlReader {
 public:
  using YamlReader::YamlReader;

  std::vector<SceneMesh> meshes(const YAML::Node& node, const std::string& field) const {
    if (!node.IsSequence() || node.size() == 0) fail(field, "expected a list of {id, mesh}", &node);
    std::vector<SceneMesh> out;
    for (const auto& [item, f] : items(node, field)) {
      allow_only(item, f, {"id", "mesh"});
      out.push_back({text(child(item, "id", f + ".id", true), f + ".id"),
                     file(child(item, "mesh", f + ".mesh", true), f + ".mesh")});
    }
    return out;
  }

  std::size_t count(const YAML::Node& node, const std::string& field) const {
    return static_cast<std::size_t>(
        integer(node, field, 1, static_cast<long long>(geometry::kMaxCount)));
  }

  // Flattens a mapping of numbers (nested one level) into "key" / "parent.key".
  void figures(const YAML::Node& node, const std::string& prefix, const std::string& field,
               ThesisFigures& out) const {
    if (!node.IsMap()) fail(field, "expected a mapping", &node);
    for (const auto& entry : node) {
      const std::string key = text(entry.first, field);
      const std::string name = prefix.empty() ? key : prefix + "." + key;
      if (key == "table" && prefix.empty()) {
        out.table = text(entry.second, field + ".table");
      } else if (entry.second.IsMap() && prefix.empty()) {
        figures(entry.second, name, field + "." + key, out);
      } else {
        out.values[name] = finite_number(entry.second, field + "." + key);
      }
    }
  }

  ExperimentTrial trial(const YAML::Node& node, const std::string& field) const {
    ExperimentTrial t;
    allow_only(
        node, field,
        {"name", "occluders", "scans", "queries", "iterations", "seed", "endpoints", "thesis"});
    t.name = text(child(node, "name", field + ".name", true), field + ".name");
    t.occluders =
        meshes(child(node, "occluders", field + ".occluders", true), field + ".occluders");
    if (const auto scans = child(node, "scans", field + ".scans", false)) {
      if (!scans.IsSequence()) fail(field + ".scans", "expected a list of PCD files", &scans);
      for (const auto& [item, f] : items(scans, field + ".scans")) t.scans.push_back(file(item, f));
    }
    if (const auto q = child(node, "queries", field + ".queries", false))
      t.queries = count(q, field + ".queries");
    if (const auto it = child(node, "iterations", field + ".iterations", false)) {
      t.iterations = count(it, field + ".iterations");
    }
    if (const auto s = child(node, "seed", field + ".seed", false)) {
      t.seed = static_cast<std::uint64_t>(
          integer(s, field + ".seed", 0, std::numeric_limits<long long>::max()));
    }
    if (const auto e = child(node, "endpoints", field + ".endpoints", false)) {
      const std::string v = text(e, field + ".endpoints");
      if (v == "any") {
        t.endpoints = ExperimentTrial::Endpoints::any;
      } else if (v == "visible") {
        t.endpoints = ExperimentTrial::Endpoints::visible;
      } else {
        fail(field + ".endpoints", "'" + v + "': expected any or visible", &e);
      }
    }
    if (const auto th = child(node, "thesis", field + ".thesis", false))
      figures(th, "", field + ".thesis", t.thesis);
    return t;
  }

  Experiment read() const {
    const YAML::Node root = load("experiment file");
    allow_only(root, "",
               {"name", "title", "robot", "target", "obstacles", "roadmap", "visibility", "planner",
                "trials", "perception", "quick"});
    Experiment x;
    x.file = path();
    const auto name = child(root, "name", "name", true);
    x.name = text(name, "name");
    if (const std::string problem = name_problem(x.name); !problem.empty())
      fail("name", problem, &name);
    x.title = text(child(root, "title", "title", true), "title");
    const auto robot = child(root, "robot", "robot", true);
    allow_only(robot, "robot", {"urdf", "mount"});
    x.urdf = file(child(robot, "urdf", "robot.urdf", true), "robot.urdf");
    x.mount = file(child(robot, "mount", "robot.mount", true), "robot.mount");
    x.target_W = triple(child(root, "target", "target", true), "target");
    if (const auto o = child(root, "obstacles", "obstacles", false))
      x.obstacles = meshes(o, "obstacles");

    const auto r = child(root, "roadmap", "roadmap", true);
    allow_only(r, "roadmap", {"nodes", "k", "neighbours", "screen", "seed"});
    x.roadmap.nodes = count(child(r, "nodes", "roadmap.nodes", true), "roadmap.nodes");
    const auto k = child(r, "k", "roadmap.k", true);
    x.roadmap.k = count(k, "roadmap.k");
    if (x.roadmap.k >= x.roadmap.nodes) fail("roadmap.k", "must be less than roadmap.nodes", &k);
    x.roadmap.neighbours =
        text(child(r, "neighbours", "roadmap.neighbours", true), "roadmap.neighbours");
    if (x.roadmap.neighbours != "task" && x.roadmap.neighbours != "pose" &&
        x.roadmap.neighbours != "joint") {
      fail("roadmap.neighbours", "'" + x.roadmap.neighbours + "': expected task, pose or joint",
           &r);
    }
    x.roadmap.screen = text(child(r, "screen", "roadmap.screen", true), "roadmap.screen");
    if (x.roadmap.screen != "fov" && x.roadmap.screen != "visible" && x.roadmap.screen != "none") {
      fail("roadmap.screen", "'" + x.roadmap.screen + "': expected fov, visible or none", &r);
    }
    if (const auto s = child(r, "seed", "roadmap.seed", false)) {
      x.roadmap.seed = static_cast<std::uint64_t>(
          integer(s, "roadmap.seed", 0, std::numeric_limits<long long>::max()));
    }

    const auto v = child(root, "visibility", "visibility", true);
    allow_only(v, "visibility", {"field_of_view", "epsilon", "merge", "lambda"});
    x.visibility.field_of_view = boolean(
        child(v, "field_of_view", "visibility.field_of_view", true), "visibility.field_of_view");
    x.visibility.epsilon =
        positive(child(v, "epsilon", "visibility.epsilon", true), "visibility.epsilon");
    x.visibility.merge =
        non_negative(child(v, "merge", "visibility.merge", true), "visibility.merge");
    x.visibility.lambda =
        number(child(v, "lambda", "visibility.lambda", true), "visibility.lambda");
    if (!(x.visibility.lambda >= 0.0 && x.visibility.lambda < 1.0))
      fail("visibility.lambda", "must be in [0, 1)", &v);

    const auto p = child(root, "planner", "planner", true);
    allow_only(p, "planner", {"kind", "psi_max"});
    const std::string kind = text(child(p, "kind", "planner.kind", true), "planner.kind");
    if (kind == "static") {
      x.planner = Experiment::Planner::static_planner;
    } else if (kind == "dynamic") {
      x.planner = Experiment::Planner::dynamic_planner;
      x.psi_max = non_negative(child(p, "psi_max", "planner.psi_max", true), "planner.psi_max");
    } else {
      fail("planner.kind", "'" + kind + "': expected static or dynamic", &p);
    }

    const auto trials = child(root, "trials", "trials", true);
    if (!trials.IsSequence() || trials.size() == 0)
      fail("trials", "expected a list of trials", &trials);
    for (const auto& [item, f] : items(trials, "trials")) x.trials.push_back(trial(item, f));

    if (const auto c = child(root, "perception", "perception", false)) {
      auto& o = x.perception;
      allow_only(c, "perception",
                 {"voxel", "cluster_tolerance", "min_cluster_size", "remove_planes",
                  "split_planar_clusters"});
      optional(c, "perception", "voxel", o.voxel, &YamlReader::positive);
      optional(c, "perception", "cluster_tolerance", o.cluster_tolerance, &YamlReader::positive);
      if (const auto e = child(c, "min_cluster_size", "perception.min_cluster_size", false)) {
        o.min_cluster_size = count(e, "perception.min_cluster_size");
      }
      optional(c, "perception", "remove_planes", o.remove_planes, &YamlReader::boolean);
      optional(c, "perception", "split_planar_clusters", o.split_planar_clusters,
               &YamlReader::boolean);
    }
    if (const auto q = child(root, "quick", "quick", false)) {
      allow_only(q, "quick", {"nodes", "k", "queries"});
      if (const auto n = child(q, "nodes", "quick.nodes", false))
        x.quick.nodes = count(n, "quick.nodes");
      if (const auto n = child(q, "queries", "quick.queries", false))
        x.quick.queries = count(n, "quick.queries");
      if (const auto quick_k = child(q, "k", "quick.k", false)) {
        x.quick.k = count(quick_k, "quick.k");
        if (x.quick.k >= x.quick.nodes) fail("quick.k", "must be less than quick.nodes", &quick_k);
      }
    }
    return x;
  }
};

}  // namespace

std::optional<double> ThesisFigures::get(const std::string& key) const {
  const auto it = values.find(key);
  if (it == values.end()) return std::nullopt;
  return it->second;
}

void check_experiment_files(const Experiment& x) {
  auto check = [&](const std::filesystem::path& file, const std::string& field) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) {
      throw FileError(x.file.string() + ": field '" + field + "': " + file.string() +
                      ": no such file");
    }
  };
  check(x.urdf, "robot.urdf");
  check(x.mount, "robot.mount");
  for (std::size_t i = 0; i < x.obstacles.size(); ++i)
    check(x.obstacles[i].mesh, "obstacles[" + std::to_string(i) + "].mesh");
  for (std::size_t t = 0; t < x.trials.size(); ++t) {
    const std::string trial = "trials[" + std::to_string(t) + "]";
    const auto& occluders = x.trials[t].occluders;
    for (std::size_t i = 0; i < occluders.size(); ++i) {
      check(occluders[i].mesh, trial + ".occluders[" + std::to_string(i) + "].mesh");
    }
    const auto& scans = x.trials[t].scans;
    for (std::size_t i = 0; i < scans.size(); ++i)
      check(scans[i], trial + ".scans[" + std::to_string(i) + "]");
  }
}

Experiment read_experiment(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw FileError(path.string() + ": no such dataset folder or experiment file");
  const auto file = std::filesystem::is_directory(path, ec) ? path / "experiment.yaml" : path;
  return ExperimentReader(file).read();
}

}  // namespace sightline::apps
