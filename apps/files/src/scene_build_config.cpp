// The scene build options file (YAML), read and written from one definition
// (build_options_yaml.hpp).

#include "sightline/files/scene_build_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>

#include "build_options_yaml.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/perception/scene_update.hpp"

namespace sightline::apps {
namespace internal {

/// A `scans` entry, FILE[@POSE], its file made relative to the config file's folder.
struct ScanText {
  std::string text;
};

template <>
struct Codec<ScanText> {
  static void read(const YamlReader& r, const YAML::Node& n, const std::string& f, ScanText& v) {
    const std::string text = r.text(n, f);
    perception::ScanArgument arg;
    try {
      arg = perception::parse_scan_argument(text);
    } catch (const InputError& e) {
      r.fail(f, e.what(), &n);
    }
    const std::filesystem::path file =
        arg.file.is_absolute() ? arg.file : r.path().parent_path() / arg.file;
    v.text = file.string() + (arg.X_WS ? text.substr(text.rfind('@')) : std::string());
  }
  static void write(YAML::Emitter& e, const WriteContext&, const ScanText& v) { e << v.text; }
};

struct BuildConfigFile {
  std::vector<ScanText> scans;
  std::vector<Eigen::Vector3d> targets;
  std::optional<perception::Units> units;
  perception::SceneBuildOptions options;
};

template <typename Archive>
void Serialize(Archive& a, BuildConfigFile& c) {
  a.Visit("scans", c.scans);
  a.Visit("targets", c.targets);
  a.Visit("units", c.units);
  Serialize(a, c.options);  // the options' keys beside scans and targets
}

}  // namespace internal

namespace {

BuildConfig read_config(const internal::YamlReader& reader, const YAML::Node& root) {
  internal::BuildConfigFile file;
  internal::YamlReadArchive::read_mapping(reader, root, "", file);
  BuildConfig c;
  c.options = std::move(file.options);
  for (auto& scan : file.scans) c.scans.push_back(std::move(scan.text));
  c.targets = std::move(file.targets);
  c.units = file.units;
  return c;
}

}  // namespace

BuildConfig read_build_config(const std::filesystem::path& file) {
  const internal::YamlReader reader(file);
  return read_config(reader, reader.load("build options file"));
}

BuildConfig read_embedded_build_config(const std::string& text, const std::filesystem::path& file,
                                       const std::string& field) {
  const auto reader = internal::YamlReader::embedded(file, field);
  return read_config(reader, reader.parse(text, "build options"));
}

// One flow mapping, doubles to 17 digits: a scene's provenance stores it, and `scene update`
// rebuilds with exactly these parameters. Callbacks cannot be stored.
std::string build_options_yaml(const perception::SceneBuildOptions& options) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::Flow;
  internal::YamlWriteArchive(e, {}).write_mapping(options);
  return e.c_str();
}

SceneFolder built_scene_folder(const perception::BuiltScene& built,
                               const std::vector<perception::Scan>& scans,
                               const perception::SceneBuildOptions& options,
                               const std::vector<Eigen::Vector3d>& targets) {
  SceneFolder folder;
  for (const auto& o : built.objects) {
    (o.occludes ? folder.occluders : folder.obstacles).push_back(o.occluder);
    folder.provenance.methods[o.occluder.id] = o.method;
  }
  folder.targets_W = targets;
  for (const auto& s : scans)
    folder.provenance.scans.push_back({std::filesystem::absolute(s.source), s.X_WS, std::nullopt});
  folder.provenance.parameters["build_options"] = build_options_yaml(options);
  folder.provenance.parameters["created_by"] = "sightline scene build";
  folder.reference_points_W =
      perception::alignment_reference(scans, perception::SceneUpdateOptions{}.reference_voxel);
  return folder;
}

namespace internal {
namespace {

// The command-line form of a field: its flag, description and whether it repeats; from the
// Serialize of the options, as the YAML archives walk it.
class OptionFieldCollector {
 public:
  static constexpr bool kReading = false;

  template <typename T, typename... Options>
  void Visit(const char* key, T& value, const Options&... options) {
    if constexpr (kHas<ReadOnly, Options...>) return;
    BuildOptionField f;
    f.key = prefix_ + key;
    f.flag = "--" + f.key;
    std::replace(f.flag.begin(), f.flag.end(), '_', '-');
    std::replace(f.flag.begin(), f.flag.end(), '.', '-');
    f.repeatable = IsVector<T>::value;
    const Doc doc = find_option<Doc>(options...);
    f.description = std::string(doc.text) + " (default: " + default_text(value) + ")";
    fields.push_back(std::move(f));
  }
  template <typename F, typename... Options>
  void Group(const char* key, F&& fields_of, const Options&...) {
    const std::string outer = prefix_;
    prefix_ += std::string(key) + ".";
    fields_of(*this);
    prefix_ = outer;
  }
  void Check(bool, const char*, const std::string&, Where = Where::value) {}

  std::vector<BuildOptionField> fields;

 private:
  // The value as the file would hold it, in flow style and shortest numbers.
  template <typename T>
  static std::string default_text(const T& value) {
    YAML::Emitter e;
    e << YAML::Flow << YAML::BeginMap;
    YamlWriteArchive(e, {{}, true}).Visit("v", value);
    e << YAML::EndMap;
    std::string text = e.c_str();  // "{v: ...}"
    if (text.size() < 6) return "none";
    return text.substr(4, text.size() - 5);
  }

  std::string prefix_;
};

// A YAML mapping nested by the dotted key, `value` at its end: "a.b" -> {a: {b: value}}.
YAML::Node nested(const std::string& key, const YAML::Node& value) {
  const auto dot = key.find('.');
  YAML::Node node(YAML::NodeType::Map);
  if (dot == std::string::npos) {
    node[key] = value;
  } else {
    node[key.substr(0, dot)] = nested(key.substr(dot + 1), value);
  }
  return node;
}

}  // namespace
}  // namespace internal

std::vector<BuildOptionField> build_option_fields() {
  internal::OptionFieldCollector collector;
  perception::SceneBuildOptions defaults;
  internal::Serialize(collector, defaults);
  return std::move(collector.fields);
}

void apply_build_options(perception::SceneBuildOptions& options,
                         const std::vector<BuildOptionValue>& values) {
  const auto fields = build_option_fields();
  perception::SceneBuildOptions result = options;  // all or nothing: a refused value changes none
  for (const auto& v : values) {
    const auto field = std::find_if(fields.begin(), fields.end(),
                                    [&](const BuildOptionField& f) { return f.key == v.key; });
    if (field == fields.end()) throw InputError("unknown build option '" + v.key + "'");
    if (v.texts.empty()) continue;
    const std::string shown = field->flag + " '" + v.texts.back() + "'";
    const auto reader = internal::YamlReader::embedded("command line", "");
    YAML::Node value;
    try {
      if (field->repeatable) {
        value = YAML::Node(YAML::NodeType::Sequence);
        for (const auto& t : v.texts) value.push_back(YAML::Load(t));
      } else {
        value = YAML::Load(v.texts.back());  // the last occurrence wins
      }
    } catch (const YAML::Exception& e) {
      throw InputError(shown + ": not a YAML value (" + e.msg + ")");
    }
    try {
      internal::YamlReadArchive::read_mapping(reader, internal::nested(v.key, value), "", result);
    } catch (const InputError& e) {
      // "command line:LINE: field 'KEY': PROBLEM" -> "FLAG 'TEXT': PROBLEM"
      const std::string message = e.what();
      const auto at = message.find("': ", message.find("field '"));
      throw InputError(shown + ": " + (at == std::string::npos ? message : message.substr(at + 3)));
    }
  }
  options = std::move(result);
}

}  // namespace sightline::apps
