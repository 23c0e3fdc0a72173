#pragma once
// Internal: reading our YAML files (mount, experiment, scene folder, scene build options) with
// errors that name the file, the field and the line; the archives of yaml_archive.hpp read
// through it.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace sightline::apps::internal {

class YamlReader {
 public:
  explicit YamlReader(std::filesystem::path path) : path_(std::move(path)) {}

  /// A reader of YAML text kept inside a field of `path` (a scene's stored build options):
  /// messages name `path` and `prefix` + "." + the field, without lines (they would count
  /// inside the text, not the file).
  static YamlReader embedded(std::filesystem::path path, std::string prefix);

  /// The file's root mapping; `what` names the kind of file in messages ("mount file"). A file
  /// larger than geometry::kMaxTextFileBytes is refused before it is read.
  [[nodiscard]] YAML::Node load(const std::string& what) const;
  /// As load(), from text (for embedded readers); an empty text is an empty mapping.
  [[nodiscard]] YAML::Node parse(const std::string& text, const std::string& what) const;

  [[noreturn]] void fail(const std::string& field, const std::string& problem,
                         const YAML::Node* node = nullptr) const;
  /// parent[key]; missing and required -> error; `field` is the dotted name for messages.
  [[nodiscard]] YAML::Node child(const YAML::Node& parent, const std::string& key,
                                 const std::string& field, bool required) const;
  /// Fails on a key of the mapping `node` that is not in `keys` (a misspelt option would
  /// otherwise be ignored silently). `field` is the mapping's dotted name, empty for the root.
  void allow_only(const YAML::Node& node, const std::string& field,
                  const std::vector<std::string>& keys) const;
  /// `node` itself when it is a list, else an error.
  [[nodiscard]] YAML::Node sequence(const YAML::Node& node, const std::string& field) const;

  struct Item {
    YAML::Node node;
    std::string field;  ///< "field[i]"
  };
  /// The entries of the list `node`, each with its field name; not a list -> error.
  [[nodiscard]] std::vector<Item> items(const YAML::Node& node, const std::string& field) const;

  /// A finite number within the workspace bound (|value| <= geometry::kMaxAbsCoordinate), as
  /// all numbers of our files that feed a computation.
  [[nodiscard]] double number(const YAML::Node& node, const std::string& field) const;
  /// A finite number of any size (figures that are only reported, such as a thesis's).
  [[nodiscard]] double finite_number(const YAML::Node& node, const std::string& field) const;
  /// A whole number in [minimum, maximum].
  [[nodiscard]] long long integer(const YAML::Node& node, const std::string& field,
                                  long long minimum, long long maximum) const;
  [[nodiscard]] bool boolean(const YAML::Node& node, const std::string& field) const;
  /// A non-empty scalar.
  [[nodiscard]] std::string text(const YAML::Node& node, const std::string& field) const;
  [[nodiscard]] Eigen::Vector3d triple(const YAML::Node& node, const std::string& field) const;
  /// A path relative to the file's folder (absolute paths kept).
  [[nodiscard]] std::filesystem::path file(const YAML::Node& node, const std::string& field) const;

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  [[nodiscard]] YAML::Node root(const YAML::Node& root, const std::string& what) const;

  std::filesystem::path path_;
  std::string prefix_;  // embedded: the field holding the text
};

}  // namespace sightline::apps::internal
