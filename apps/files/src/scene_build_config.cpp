// The scene build options file (YAML), read and written from one definition
// (build_options_yaml.hpp).

#include "sightline/files/scene_build_config.hpp"

#include <yaml-cpp/yaml.h>

#include "build_options_yaml.hpp"
#include "sightline/geometry/error.hpp"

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
  perception::SceneBuildOptions options;
};

template <typename Archive>
void Serialize(Archive& a, BuildConfigFile& c) {
  a.Visit("scans", c.scans);
  a.Visit("targets", c.targets);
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

}  // namespace sightline::apps
