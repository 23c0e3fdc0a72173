#include "yaml_reader.hpp"

#include <cmath>

#include "sightline/geometry/error.hpp"

namespace sightline::apps::internal {

YAML::Node YamlReader::load(const std::string& what) const {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path_, ec)) throw FileError(path_.string() + ": no such file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path_.string());
  } catch (const YAML::Exception& e) {
    throw InputError(path_.string() + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root || root.IsNull()) throw InputError(path_.string() + ": empty " + what);
  if (!root.IsMap()) throw InputError(path_.string() + ": expected a mapping of " + what + " fields");
  return root;
}

void YamlReader::fail(const std::string& field, const std::string& problem, const YAML::Node* node) const {
  std::string where = path_.string();
  if (node != nullptr && node->Mark().line >= 0) where += ":" + std::to_string(node->Mark().line + 1);
  throw InputError(where + ": field '" + field + "': " + problem);
}

YAML::Node YamlReader::child(const YAML::Node& parent, const std::string& key, const std::string& field,
                             bool required) const {
  if (!parent.IsMap()) fail(field, "expected a mapping", &parent);
  const YAML::Node node = parent[key];
  if (!node && required) fail(field, "missing", &parent);
  return node;
}

double YamlReader::number(const YAML::Node& node, const std::string& field) const {
  if (!node.IsScalar()) fail(field, "expected a number", &node);
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
    fail(field, "'" + node.Scalar() + "' is not a finite number", &node);
  }
  return value;
}

long long YamlReader::integer(const YAML::Node& node, const std::string& field, long long minimum,
                              long long maximum) const {
  if (!node.IsScalar()) fail(field, "expected a whole number", &node);
  long long value = 0;
  if (!YAML::convert<long long>::decode(node, value)) fail(field, "'" + node.Scalar() + "' is not a whole number", &node);
  if (value < minimum || value > maximum) {
    fail(field, std::to_string(value) + " is outside [" + std::to_string(minimum) + ", " + std::to_string(maximum) + "]",
         &node);
  }
  return value;
}

bool YamlReader::boolean(const YAML::Node& node, const std::string& field) const {
  bool value = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) fail(field, "expected true or false", &node);
  return value;
}

std::string YamlReader::text(const YAML::Node& node, const std::string& field) const {
  if (!node.IsScalar() || node.Scalar().empty()) fail(field, "expected a name", &node);
  return node.Scalar();
}

Eigen::Vector3d YamlReader::triple(const YAML::Node& node, const std::string& field) const {
  if (!node.IsSequence() || node.size() != 3) fail(field, "expected a list of three numbers", &node);
  return {number(node[0], field + "[0]"), number(node[1], field + "[1]"), number(node[2], field + "[2]")};
}

std::filesystem::path YamlReader::file(const YAML::Node& node, const std::string& field) const {
  const std::filesystem::path p = text(node, field);
  return p.is_absolute() ? p : path_.parent_path() / p;
}

}  // namespace sightline::apps::internal
