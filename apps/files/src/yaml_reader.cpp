#include "yaml_reader.hpp"

#include <algorithm>
#include <cmath>

#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"

namespace sightline::apps::internal {

YamlReader YamlReader::embedded(std::filesystem::path path, std::string prefix) {
  YamlReader reader(std::move(path));
  reader.prefix_ = std::move(prefix);
  return reader;
}

YAML::Node YamlReader::root(const YAML::Node& root, const std::string& what) const {
  const std::string where =
      prefix_.empty() ? path_.string() : path_.string() + ": field '" + prefix_ + "'";
  if (!root || root.IsNull()) throw InputError(where + ": empty " + what);
  if (!root.IsMap()) throw InputError(where + ": expected a mapping of " + what + " fields");
  return root;
}

YAML::Node YamlReader::load(const std::string& what) const {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path_, ec))
    throw FileError(path_.string() + ": no such file");
  geometry::check_file_size(path_, geometry::kMaxTextFileBytes, what);
  YAML::Node node;
  try {
    node = YAML::LoadFile(path_.string());
  } catch (const YAML::BadFile&) {
    throw FileError(path_.string() + ": cannot open for reading");
  } catch (const YAML::Exception& e) {
    throw InputError(path_.string() + ":" + std::to_string(e.mark.line + 1) +
                     ": not valid YAML: " + e.msg);
  }
  return root(node, what);
}

YAML::Node YamlReader::parse(const std::string& text, const std::string& what) const {
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail("", "not valid YAML: " + e.msg);
  }
  if (!node || node.IsNull()) return YAML::Node(YAML::NodeType::Map);
  return root(node, what);
}

void YamlReader::fail(const std::string& field, const std::string& problem,
                      const YAML::Node* node) const {
  std::string where = path_.string();
  // Lines of embedded text count inside the text, not the file.
  if (prefix_.empty() && node != nullptr && node->Mark().line >= 0)
    where += ":" + std::to_string(node->Mark().line + 1);
  const std::string name = prefix_.empty() ? field
                           : field.empty() ? prefix_
                                           : prefix_ + "." + field;
  throw InputError(where + (name.empty() ? "" : ": field '" + name + "'") + ": " + problem);
}

YAML::Node YamlReader::child(const YAML::Node& parent, const std::string& key,
                             const std::string& field, bool required) const {
  if (!parent.IsMap()) {
    const auto dot = field.rfind('.');
    fail(dot == std::string::npos ? field : field.substr(0, dot), "expected a mapping", &parent);
  }
  const YAML::Node node = parent[key];
  if (!node && required) fail(field, "missing", &parent);
  return node;
}

void YamlReader::allow_only(const YAML::Node& node, const std::string& field,
                            const std::vector<std::string>& keys) const {
  if (!node.IsMap()) fail(field, "expected a mapping", &node);
  for (const auto& entry : node) {
    const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : std::string();
    if (std::find(keys.begin(), keys.end(), key) != keys.end()) continue;
    std::string expected;
    for (std::size_t i = 0; i < keys.size(); ++i)
      expected += (i == 0 ? "" : i + 1 == keys.size() ? " or " : ", ") + keys[i];
    fail(field.empty() ? key : field + "." + key, "unknown key (expected " + expected + ")",
         &entry.first);
  }
}

YAML::Node YamlReader::sequence(const YAML::Node& node, const std::string& field) const {
  if (!node.IsSequence()) fail(field, "expected a list", &node);
  return node;
}

std::vector<YamlReader::Item> YamlReader::items(const YAML::Node& node,
                                                const std::string& field) const {
  std::vector<Item> out;
  for (std::size_t i = 0; i < sequence(node, field).size(); ++i)
    out.push_back({node[i], field + "[" + std::to_string(i) + "]"});
  return out;
}

double YamlReader::finite_number(const YAML::Node& node, const std::string& field) const {
  if (!node.IsScalar()) fail(field, "expected a number", &node);
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
    fail(field, "'" + node.Scalar() + "' is not a finite number", &node);
  }
  return value;
}

double YamlReader::number(const YAML::Node& node, const std::string& field) const {
  const double value = finite_number(node, field);
  if (!geometry::within_workspace(value))
    fail(field, geometry::workspace_problem("'" + node.Scalar() + "'"), &node);
  return value;
}

long long YamlReader::integer(const YAML::Node& node, const std::string& field, long long minimum,
                              long long maximum) const {
  if (!node.IsScalar()) fail(field, "expected a whole number", &node);
  long long value = 0;
  if (!YAML::convert<long long>::decode(node, value))
    fail(field, "'" + node.Scalar() + "' is not a whole number", &node);
  if (value < minimum || value > maximum) {
    fail(field,
         std::to_string(value) + " is outside [" + std::to_string(minimum) + ", " +
             std::to_string(maximum) + "]",
         &node);
  }
  return value;
}

bool YamlReader::boolean(const YAML::Node& node, const std::string& field) const {
  bool value = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value))
    fail(field, "expected true or false", &node);
  return value;
}

std::string YamlReader::text(const YAML::Node& node, const std::string& field) const {
  if (!node.IsScalar() || node.Scalar().empty()) fail(field, "expected a name", &node);
  return node.Scalar();
}

Eigen::Vector3d YamlReader::triple(const YAML::Node& node, const std::string& field) const {
  if (!node.IsSequence() || node.size() != 3)
    fail(field, "expected a list of three numbers", &node);
  return {number(node[0], field + "[0]"), number(node[1], field + "[1]"),
          number(node[2], field + "[2]")};
}

std::filesystem::path YamlReader::file(const YAML::Node& node, const std::string& field) const {
  const std::filesystem::path p = text(node, field);
  return p.is_absolute() ? p : path_.parent_path() / p;
}

}  // namespace sightline::apps::internal
