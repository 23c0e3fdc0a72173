#pragma once
// Internal: reading our YAML files (mount, experiment) with errors that name the file, the
// field and the line.

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>

namespace sightline::apps::internal {

class YamlReader {
 public:
  explicit YamlReader(std::filesystem::path path) : path_(std::move(path)) {}

  /// The file's root mapping; `what` names the kind of file in messages ("mount file").
  [[nodiscard]] YAML::Node load(const std::string& what) const;

  [[noreturn]] void fail(const std::string& field, const std::string& problem, const YAML::Node* node = nullptr) const;
  /// parent[key]; missing and required -> error; `field` is the dotted name for messages.
  [[nodiscard]] YAML::Node child(const YAML::Node& parent, const std::string& key, const std::string& field,
                                 bool required) const;
  [[nodiscard]] double number(const YAML::Node& node, const std::string& field) const;
  /// A whole number in [minimum, maximum].
  [[nodiscard]] long long integer(const YAML::Node& node, const std::string& field, long long minimum,
                                  long long maximum) const;
  [[nodiscard]] bool boolean(const YAML::Node& node, const std::string& field) const;
  [[nodiscard]] std::string text(const YAML::Node& node, const std::string& field) const;
  [[nodiscard]] Eigen::Vector3d triple(const YAML::Node& node, const std::string& field) const;
  /// A path relative to the file's folder (absolute paths kept).
  [[nodiscard]] std::filesystem::path file(const YAML::Node& node, const std::string& field) const;

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace sightline::apps::internal
