#include "sightline/files/experiment.hpp"

#include <algorithm>
#include <limits>

#include "build_options_yaml.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"
#include "yaml_archive.hpp"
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

// A check that text is one of `names`.
auto one_of(std::vector<std::string> names) {
  return [names = std::move(names)](const std::string& v) -> std::string {
    if (std::find(names.begin(), names.end(), v) != names.end()) return {};
    std::string expected;
    for (std::size_t i = 0; i < names.size(); ++i)
      expected += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
    return "'" + v + "': expected " + expected;
  };
}

}  // namespace

namespace internal {

constexpr std::pair<ExperimentTrial::Endpoints, const char*> kEndpointsNames[] = {
    {ExperimentTrial::Endpoints::any, "any"}, {ExperimentTrial::Endpoints::visible, "visible"}};
constexpr std::pair<Experiment::Planner, const char*> kPlannerNames[] = {
    {Experiment::Planner::static_planner, "static"},
    {Experiment::Planner::dynamic_planner, "dynamic"}};

}  // namespace internal

constexpr const auto& enum_names(ExperimentTrial::Endpoints) { return internal::kEndpointsNames; }
constexpr const auto& enum_names(Experiment::Planner) { return internal::kPlannerNames; }

namespace internal {

// A mapping of numbers nested one level, flattened into "key" / "parent.key"; "table" is text.
template <>
struct Codec<ThesisFigures> {
  static void read(const YamlReader& r, const YAML::Node& node, const std::string& field,
                   ThesisFigures& out) {
    read(r, node, "", field, out);
  }
  static void write(YAML::Emitter& e, const WriteContext& c, const ThesisFigures& figures) {
    e << YAML::BeginMap;
    if (!figures.table.empty())  // quoted: "6.6" names a table, it is no number
      e << YAML::Key << "table" << YAML::Value << YAML::DoubleQuoted << figures.table;
    for (auto it = figures.values.begin(); it != figures.values.end();) {
      const auto dot = it->first.find('.');
      if (dot == std::string::npos) {
        e << YAML::Key << it->first << YAML::Value;
        write_number(e, c, it->second);
        ++it;
        continue;
      }
      const std::string parent = it->first.substr(0, dot + 1);
      e << YAML::Key << parent.substr(0, dot) << YAML::Value << YAML::Flow << YAML::BeginMap;
      for (; it != figures.values.end() && it->first.rfind(parent, 0) == 0; ++it) {
        e << YAML::Key << it->first.substr(parent.size()) << YAML::Value;
        write_number(e, c, it->second);
      }
      e << YAML::EndMap;
    }
    e << YAML::EndMap;
  }

 private:
  static void read(const YamlReader& r, const YAML::Node& node, const std::string& prefix,
                   const std::string& field, ThesisFigures& out) {
    if (!node.IsMap()) r.fail(field, "expected a mapping", &node);
    for (const auto& entry : node) {
      const std::string key = r.text(entry.first, field);
      const std::string name = prefix.empty() ? key : prefix + "." + key;
      if (key == "table" && prefix.empty()) {
        out.table = r.text(entry.second, field + ".table");
      } else if (entry.second.IsMap() && prefix.empty()) {
        read(r, entry.second, name, field + "." + key, out);
      } else {
        out.values[name] = r.finite_number(entry.second, field + "." + key);
      }
    }
  }
};

// A count of things a run makes (nodes, queries, ...).
constexpr Range kCount{1, static_cast<long long>(geometry::kMaxCount)};
constexpr Range kSeed{0, std::numeric_limits<long long>::max()};

template <typename Archive>
void Serialize(Archive& a, SceneMesh& m) {
  a.Visit("id", m.id, Required{});
  a.Visit("mesh", m.mesh, Required{});
}

template <typename Archive>
void Serialize(Archive& a, ExperimentTrial& t) {
  a.Visit("name", t.name, Required{});
  a.Visit("occluders", t.occluders, Required{}, Form{"expected a list of {id, mesh}", true});
  a.Visit("scans", t.scans, Form{"expected a list of PCD files"});
  a.Visit("queries", t.queries, kCount);
  a.Visit("iterations", t.iterations, kCount);
  a.Visit("seed", t.seed, kSeed);
  a.Visit("endpoints", t.endpoints);
  a.Visit("thesis", t.thesis);
}

template <typename Archive>
void Serialize(Archive& a, Experiment& x) {
  a.Visit("name", x.name, Required{}, &name_problem);
  a.Visit("title", x.title, Required{});
  a.Group(
      "robot",
      [&](auto& g) {
        g.Visit("urdf", x.urdf, Required{});
        g.Visit("mount", x.mount, Required{});
      },
      Required{});
  a.Visit("target", x.target_W, Required{});
  a.Visit("obstacles", x.obstacles, Form{"expected a list of {id, mesh}", true});
  a.Group(
      "roadmap",
      [&](auto& g) {
        auto& r = x.roadmap;
        g.Visit("nodes", r.nodes, Required{}, kCount);
        g.Visit("k", r.k, Required{}, kCount);
        g.Check(r.k < r.nodes, "k", "must be less than roadmap.nodes");
        g.Visit("neighbours", r.neighbours, Required{},
                one_of({"local", "joint-local", "task", "pose", "joint"}));
        g.Visit("screen", r.screen, Required{}, one_of({"fov", "visible", "none"}));
        g.Visit("seed", r.seed, kSeed);
        g.Group(
            "local",
            [&](auto& l) {
              l.Visit("candidates", r.local.candidates, Range{1, 1000});
              l.Visit("max_arc_ratio", r.local.max_arc_ratio,
                      Satisfies{[](double v) { return v >= 1.0; }, "must be at least 1"});
              l.Visit("max_joint_distance", r.local.max_joint_distance, Positive{});
              l.Visit("arc_slack", r.local.arc_slack, NonNegative{});
            },
            WrittenIf{r.local != planning::LocalEdgeOptions{}});
      },
      Required{});
  a.Group(
      "visibility",
      [&](auto& g) {
        auto& v = x.visibility;
        g.Visit("field_of_view", v.field_of_view, Required{});
        g.Visit("epsilon", v.epsilon, Required{}, Positive{});
        g.Visit("merge", v.merge, Required{}, NonNegative{});
        g.Visit("lambda", v.lambda, Required{});
        g.Check(v.lambda >= 0.0 && v.lambda < 1.0, "lambda", "must be in [0, 1)", Where::mapping);
      },
      Required{});
  a.Group(
      "planner",
      [&](auto& g) {
        g.Visit("kind", x.planner, Required{});
        g.Visit("psi_max", x.psi_max, NonNegative{},
                Required{x.planner == Experiment::Planner::dynamic_planner});
      },
      Required{});
  a.Visit("trials", x.trials, Required{}, Form{"expected a list of trials", true});
  a.Group("perception", [&](auto& g) {
    Serialize(g, x.perception);
    // The flat keys of the five options experiments could set before (read, not written).
    auto& o = x.perception;
    g.Visit("cluster_tolerance", o.cluster_tolerance, Positive{}, ReadOnly{});
    g.Visit("min_cluster_size", o.min_cluster_size, kCount, ReadOnly{});
    g.Visit("remove_planes", o.remove_planes, ReadOnly{});
    g.Visit("split_planar_clusters", o.split_planar_clusters, ReadOnly{});
  });
  a.Group("quick", [&](auto& g) {
    auto& q = x.quick;
    g.Visit("nodes", q.nodes, kCount);
    g.Visit("k", q.k, kCount);
    g.Check(q.k < q.nodes, "k", "must be less than quick.nodes");
    g.Visit("queries", q.queries, kCount);
  });
}

}  // namespace internal

namespace {}  // namespace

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
  const internal::YamlReader reader(file);
  Experiment x;
  internal::YamlReadArchive::read_mapping(reader, reader.load("experiment file"), "", x);
  x.file = file;
  return x;
}

std::string experiment_yaml(const Experiment& experiment, const std::filesystem::path& folder) {
  return internal::yaml_document(experiment, folder);
}

void write_experiment(const std::filesystem::path& file, const Experiment& experiment) {
  internal::write_yaml_document(file, experiment);
}

}  // namespace sightline::apps
