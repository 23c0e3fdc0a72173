// Robot model from URDF (urdfdom), forward kinematics and displacement bounds.

#include "sightline/planning/robot_model.hpp"

#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <string_view>

#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"

namespace sightline::planning {
namespace {

// urdfdom reports parse errors through console_bridge; collect them for our exception instead
// of letting them reach the terminal.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  CapturedLog() { console_bridge::useOutputHandler(this); }
  ~CapturedLog() override { console_bridge::restorePreviousOutputHandler(); }
  CapturedLog(const CapturedLog&) = delete;
  CapturedLog& operator=(const CapturedLog&) = delete;
  // Keeps the errors, joined on one line ("radius [x] is not a valid float; Could not parse
  // collision element for Link [a]": the second names the link).
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_ERROR || errors_.size() > 1000) return;
    std::string line = text;
    std::replace(line.begin(), line.end(), '\n', ' ');
    errors_ += (errors_.empty() ? "" : "; ") + line;
  }
  [[nodiscard]] const std::string& errors() const { return errors_; }

 private:
  std::string errors_;
};

// The first character that XML 1.0 does not allow: a byte sequence that is not UTF-8 (also
// overlong forms, surrogates and code points past U+10FFFF), or a control character other than
// tab, newline and carriage return. Returns a description and the byte offset, or an empty one.
struct BadCharacter {
  std::string what;
  std::size_t offset = 0;
};
BadCharacter bad_character(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
    const unsigned char c = byte(i);
    if (c < 0x80) {
      if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') {
        constexpr const char* kHex = "0123456789abcdef";
        return {std::string("control character 0x") + kHex[c >> 4] + kHex[c & 0xfu], i};
      }
      ++i;
      continue;
    }
    const std::size_t length = c >= 0xf8 ? 0 : c >= 0xf0 ? 4 : c >= 0xe0 ? 3 : c >= 0xc0 ? 2 : 0;
    char32_t code = length == 4 ? c & 0x07u : length == 3 ? c & 0x0fu : c & 0x1fu;
    bool valid = length != 0 && i + length <= text.size();
    for (std::size_t k = 1; valid && k < length; ++k) {
      valid = (byte(i + k) & 0xc0u) == 0x80u;
      code = (code << 6) | (byte(i + k) & 0x3fu);
    }
    constexpr char32_t kSmallest[] = {0, 0, 0x80, 0x800, 0x10000};
    if (!valid || code < kSmallest[length] || code > 0x10ffff ||
        (code >= 0xd800 && code <= 0xdfff)) {
      return {"bytes that are not UTF-8 text", i};
    }
    i += length;
  }
  return {};
}

// The numeric attributes urdfdom reads, by element, with how many numbers each holds. urdfdom
// refuses a malformed one in a joint, but in a link it only stops reading that link: the
// link's collision geometry (or the rest of it) silently disappears. So every one is checked
// here first, as strictly in a link as in a joint.
struct NumericAttribute {
  const char* element;
  const char* attribute;
  int count;
};
constexpr NumericAttribute kNumericAttributes[] = {
    {"origin", "xyz", 3},
    {"origin", "rpy", 3},
    {"axis", "xyz", 3},
    {"box", "size", 3},
    {"sphere", "radius", 1},
    {"cylinder", "radius", 1},
    {"cylinder", "length", 1},
    {"mesh", "scale", 3},
    {"color", "rgba", 4},
    {"mass", "value", 1},
    {"inertia", "ixx", 1},
    {"inertia", "ixy", 1},
    {"inertia", "ixz", 1},
    {"inertia", "iyy", 1},
    {"inertia", "iyz", 1},
    {"inertia", "izz", 1},
    {"limit", "lower", 1},
    {"limit", "upper", 1},
    {"limit", "effort", 1},
    {"limit", "velocity", 1},
    {"safety_controller", "soft_lower_limit", 1},
    {"safety_controller", "soft_upper_limit", 1},
    {"safety_controller", "k_position", 1},
    {"safety_controller", "k_velocity", 1},
    {"calibration", "rising", 1},
    {"calibration", "falling", 1},
    {"dynamics", "damping", 1},
    {"dynamics", "friction", 1},
    {"mimic", "multiplier", 1},
    {"mimic", "offset", 1},
};

// What is wrong with an attribute that must hold `count` finite decimal numbers, or an empty
// string. As urdfdom reads them: a vector's components are separated by spaces (a tab is part
// of a component), a single number may have blanks before it but nothing after it.
// With `workspace`, each number must also lie within the workspace bound (geometry::limits).
std::string number_problem(std::string_view text, int count, bool workspace) {
  std::vector<std::string_view> tokens;
  if (count == 1) {
    const auto first = text.find_first_not_of(" \t\r\n");
    tokens.push_back(first == std::string_view::npos ? std::string_view() : text.substr(first));
  } else {
    for (std::size_t i = 0; i < text.size();) {
      if (text[i] == ' ') {
        ++i;
        continue;
      }
      const std::size_t end = std::min(text.find(' ', i), text.size());
      tokens.push_back(text.substr(i, end - i));
      i = end;
    }
  }
  for (const std::string_view token : tokens) {
    const std::string quoted = "'" + std::string(token) + "'";
    // Decimal only: digits, one point, an exponent; from_chars also takes inf, nan and hex.
    std::string_view digits = token;
    if (!digits.empty() && (digits[0] == '+' || digits[0] == '-')) digits.remove_prefix(1);
    const bool decimal =
        !digits.empty() &&
        (std::isdigit(static_cast<unsigned char>(digits[0])) || digits[0] == '.') &&
        digits.find_first_not_of("0123456789.eE+-") == std::string_view::npos;
    double value = 0.0;
    const std::string_view parse = !token.empty() && token[0] == '+' ? token.substr(1) : token;
    const auto [ptr, ec] = std::from_chars(parse.data(), parse.data() + parse.size(), value);
    const bool whole = ptr == parse.data() + parse.size();
    if (ec == std::errc() && whole && !std::isfinite(value))
      return quoted + " is not a finite number";  // inf, nan
    if (!decimal || !whole || (ec != std::errc() && ec != std::errc::result_out_of_range)) {
      return quoted + " is not a number";
    }
    if (ec == std::errc::result_out_of_range) return quoted + " is not a finite number";
    if (workspace && !geometry::within_workspace(value)) return geometry::workspace_problem(quoted);
  }
  if (static_cast<int>(tokens.size()) != count) {
    return std::to_string(count) + " numbers expected, " + std::to_string(tokens.size()) + " given";
  }
  return {};
}

// Checks the numeric attributes of `element` and everything below it; `where` names it.
void check_numbers(const tinyxml2::XMLElement& element, const std::string& where,
                   const std::string& prefix) {
  for (const auto& a : kNumericAttributes) {
    if (std::string_view(element.Name()) != a.element) continue;
    const char* text = element.Attribute(a.attribute);
    if (!text) continue;
    // Lengths and positions (not masses, efforts or gains) are held to the workspace bound.
    const std::string_view name = a.element;
    const bool workspace = name == "origin" || name == "box" || name == "sphere" ||
                           name == "cylinder" || name == "mesh" || name == "mimic" ||
                           (name == "limit" && (a.attribute[0] == 'l' || a.attribute[0] == 'u'));
    if (const std::string problem = number_problem(text, a.count, workspace); !problem.empty()) {
      throw InputError(prefix + "line " + std::to_string(element.GetLineNum()) + ": " + where +
                       " attribute " + a.attribute + "=\"" + text + "\": " + problem);
    }
  }
  for (auto* child = element.FirstChildElement(); child; child = child->NextSiblingElement()) {
    check_numbers(*child, where + " <" + child->Name() + ">", prefix);
  }
}

// Every link's and joint's numeric attributes (see kNumericAttributes).
void check_numbers(const tinyxml2::XMLDocument& doc, const std::string& prefix) {
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) return;  // urdfdom says what is wrong
  for (auto* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string_view kind = e->Name();
    const char* name = e->Attribute("name");
    std::string where = "<" + std::string(kind) + ">";
    if ((kind == "link" || kind == "joint") && name) where = std::string(kind) + " '" + name + "'";
    check_numbers(*e, where, prefix);
  }
}

// urdfdom parses with tinyxml 2.6.2, which reads past the end of its buffer on some malformed
// XML (a heap overflow in TiXmlBase::ReadName, found by tests/fuzz/fuzz_urdf; its UTF-8 reader
// also steps over the terminating NUL after a truncated multi-byte character). So the text must
// be clean UTF-8 and well-formed XML by tinyxml2 first, and urdfdom gets the document as tinyxml2
// prints it: canonical XML only.
std::string canonical_xml(const std::string& xml, const std::string& src) {
  const std::string prefix = src + ": not a valid URDF: ";
  if (const auto bad = bad_character(xml); !bad.what.empty()) {
    const auto line =
        std::count(xml.begin(), xml.begin() + static_cast<std::ptrdiff_t>(bad.offset), '\n') + 1;
    throw InputError(prefix + "line " + std::to_string(line) + ": " + bad.what);
  }
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    // "XML_ERROR_MISMATCHED_ELEMENT" -> "mismatched element", and ErrorStr()'s detail after
    // "Line number=N: ", such as "XMLElement name=link".
    std::string problem = doc.ErrorName();
    for (const char* name_prefix : {"XML_ERROR_", "XML_"}) {
      if (problem.rfind(name_prefix, 0) == 0) {
        problem.erase(0, std::char_traits<char>::length(name_prefix));
        break;
      }
    }
    for (char& c : problem) {
      c = c == '_' ? ' ' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    const std::string text = doc.ErrorStr();
    if (const auto detail = text.find(": "); detail != std::string::npos) {
      problem += " (" + text.substr(detail + 2) + ")";
    }
    const int line = doc.ErrorLineNum();
    throw InputError(prefix + (line > 0 ? "line " + std::to_string(line) + ": " : std::string()) +
                     "malformed XML: " + problem);
  }
  check_numbers(doc, prefix);
  tinyxml2::XMLPrinter printer(nullptr, /*compact=*/true);
  doc.Print(&printer);
  std::string canonical = printer.CStr();
  // Character references are resolved now; they may name what the text itself could not hold.
  if (const auto bad = bad_character(canonical); !bad.what.empty()) {
    throw InputError(prefix + "a character reference (&#...;) gives " + bad.what);
  }
  return canonical;
}

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  return X;
}

Eigen::Isometry3d joint_motion(Link::Motion motion, const Eigen::Vector3d& axis, double value) {
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  if (motion == Link::Motion::revolute) {
    M.linear() = Eigen::AngleAxisd(value, axis).toRotationMatrix();
  } else if (motion == Link::Motion::prismatic) {
    M.translation() = value * axis;
  }
  return M;
}

std::filesystem::path resolve_mesh(const std::string& uri, const std::filesystem::path& base_dir,
                                   const PackageMap& packages, const std::string& where) {
  constexpr std::string_view kPackage = "package://";
  constexpr std::string_view kFile = "file://";
  if (uri.rfind(kPackage, 0) == 0) {
    const std::string rest = uri.substr(kPackage.size());
    const auto slash = rest.find('/');
    const std::string name = rest.substr(0, slash);
    const auto it = packages.find(name);
    if (it == packages.end()) {
      throw InputError(where + ": mesh '" + uri + "' names package '" + name +
                       "', which the package map does not give (--package " + name + "=DIR)");
    }
    return slash == std::string::npos ? it->second : it->second / rest.substr(slash + 1);
  }
  if (uri.rfind(kFile, 0) == 0) return uri.substr(kFile.size());
  const std::filesystem::path p(uri);
  return p.is_absolute() ? p : base_dir / p;
}

}  // namespace

RobotModel RobotModel::from_urdf_file(const std::filesystem::path& urdf, const SensorMount& mount,
                                      const PackageMap& packages) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(urdf, ec))
    throw FileError(urdf.string() + ": no such file");
  geometry::check_file_size(urdf, geometry::kMaxTextFileBytes, "URDF file");
  std::ifstream in(urdf, std::ios::binary);
  if (!in) throw FileError(urdf.string() + ": cannot open for reading");
  std::stringstream text;
  text << in.rdbuf();
  return from_urdf_string(text.str(), urdf.string(), urdf.parent_path(), mount, packages);
}

RobotModel RobotModel::from_urdf_string(const std::string& xml, std::string_view source,
                                        const std::filesystem::path& base_dir,
                                        const SensorMount& mount, const PackageMap& packages) {
  const std::string src(source);
  if (xml.find_first_not_of(" \t\r\n") == std::string::npos) throw InputError(src + ": empty URDF");
  urdf::ModelInterfaceSharedPtr model;
  {
    CapturedLog log;
    model = urdf::parseURDF(canonical_xml(xml, src));
    // urdfdom returns a model after some errors, without what it could not read (a link it
    // stopped reading loses its collision geometry): any error refuses the file.
    if (!model || !log.errors().empty()) {
      throw InputError(src + ": not a valid URDF" +
                       (log.errors().empty() ? std::string() : ": " + log.errors()));
    }
  }
  // urdfdom links hold their children by shared_ptr, so a URDF whose links loop leaks its whole
  // model; break the links apart when we are done (everything needed is copied out).
  struct BreakCycles {
    urdf::ModelInterfaceSharedPtr& model;
    ~BreakCycles() {
      for (auto& [name, link] : model->links_) {
        link->child_links.clear();
        link->child_joints.clear();
      }
    }
  } break_cycles{model};
  RobotModel robot;
  robot.name_ = model->getName();
  robot.mount_ = mount;
  if (robot.mount_.base_link.empty()) robot.mount_.base_link = model->getRoot()->name;
  const urdf::LinkConstSharedPtr base = model->getLink(robot.mount_.base_link);
  if (!base)
    throw InputError(src + ": base link '" + robot.mount_.base_link + "' is not in the URDF");
  urdf::LinkConstSharedPtr sensor = model->getLink(mount.sensor_link);
  if (mount.sensor_link.empty() || !sensor) {
    throw InputError(src + ": sensor link '" + mount.sensor_link + "' is not in the URDF");
  }

  // The path from the sensor link up to the base link: its movable joints are the DOFs.
  std::vector<urdf::JointConstSharedPtr> path;
  std::vector<urdf::LinkSharedPtr> all_links;
  model->getLinks(all_links);
  for (auto link = sensor; link != base; link = link->getParent()) {
    if (path.size() > all_links.size()) throw InputError(src + ": the links form a loop");
    if (!link->getParent() || !link->parent_joint) {
      throw InputError(src + ": no kinematic path from base link '" + robot.mount_.base_link +
                       "' to sensor link '" + mount.sensor_link + "'");
    }
    path.push_back(link->parent_joint);
  }
  std::reverse(path.begin(), path.end());
  std::map<std::string, int> dof_of;
  for (const auto& joint : path) {
    const std::string where = src + ": joint '" + joint->name + "'";
    if (joint->type == urdf::Joint::FLOATING || joint->type == urdf::Joint::PLANAR) {
      throw InputError(where + ": floating and planar joints are not supported");
    }
    if (joint->type == urdf::Joint::FIXED || joint->mimic) continue;
    Joint j;
    j.name = joint->name;
    if (joint->type == urdf::Joint::CONTINUOUS) {
      j.type = Joint::Type::continuous;
      j.lower = -std::numbers::pi;
      j.upper = std::numbers::pi;
    } else {
      j.type =
          joint->type == urdf::Joint::PRISMATIC ? Joint::Type::prismatic : Joint::Type::revolute;
      if (!joint->limits) throw InputError(where + ": has no <limit>");
      j.lower = joint->limits->lower;
      j.upper = joint->limits->upper;
      if (!(j.lower <= j.upper)) {
        std::ostringstream msg;
        msg << where << ": lower limit " << j.lower << " > upper limit " << j.upper;
        throw InputError(msg.str());
      }
    }
    if (joint->limits) {
      // A joint's speed limit times the trajectories a controller replays: a sign slip or a
      // zero placeholder (some exporters write velocity="0") must not become a limit.
      j.max_velocity = joint->limits->velocity;
      if (!(j.max_velocity > 0.0) || !std::isfinite(j.max_velocity)) {
        std::ostringstream msg;
        msg << where << ": <limit velocity> is " << j.max_velocity
            << "; it must be a positive number [rad/s or m/s]";
        throw InputError(msg.str());
      }
    }
    dof_of[j.name] = static_cast<int>(robot.joints_.size());
    robot.joints_.push_back(j);
  }
  if (robot.joints_.empty()) {
    throw InputError(src + ": the chain from '" + robot.mount_.base_link + "' to '" +
                     mount.sensor_link + "' has no movable joint");
  }
  if (robot.joints_.size() > kMaxDof) {
    throw InputError(src + ": " + std::to_string(robot.joints_.size()) +
                     " degrees of freedom; at most " + std::to_string(kMaxDof) + " are supported");
  }

  // Every link below the base, parents first.
  std::vector<std::pair<urdf::LinkConstSharedPtr, int>> queue{{base, -1}};
  for (std::size_t next = 0; next < queue.size(); ++next) {
    if (queue.size() > all_links.size()) throw InputError(src + ": the links form a loop");
    const auto [link, parent] = queue[next];
    Link out;
    out.name = link->name;
    out.parent = parent;
    if (parent >= 0) {
      const auto& joint = link->parent_joint;
      const std::string where = src + ": joint '" + joint->name + "'";
      if (joint->type == urdf::Joint::FLOATING || joint->type == urdf::Joint::PLANAR) {
        throw InputError(where + ": floating and planar joints are not supported");
      }
      out.joint_name = joint->name;
      out.X_PJ = to_isometry(joint->parent_to_joint_origin_transform);
      if (joint->type != urdf::Joint::FIXED) {
        out.motion = joint->type == urdf::Joint::PRISMATIC ? Link::Motion::prismatic
                                                           : Link::Motion::revolute;
        const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
        if (!(axis.norm() > 1e-9)) throw InputError(where + ": zero axis");
        out.axis_J = axis.normalized();
        if (const auto it = dof_of.find(joint->name); it != dof_of.end()) {
          out.dof = it->second;
        } else if (joint->mimic && dof_of.count(joint->mimic->joint_name)) {
          out.dof = dof_of.at(joint->mimic->joint_name);
          out.multiplier = joint->mimic->multiplier;
          out.offset = joint->mimic->offset;
          // The mimic joint's own limits narrow the joint it follows, so that every configuration
          // sightline samples, checks or plans keeps both within their limits.
          if (joint->limits && joint->type != urdf::Joint::CONTINUOUS && out.multiplier != 0.0) {
            Joint& followed = robot.joints_[static_cast<std::size_t>(out.dof)];
            const double a = (joint->limits->lower - out.offset) / out.multiplier;
            const double b = (joint->limits->upper - out.offset) / out.multiplier;
            const double lower = std::max(followed.lower, std::min(a, b)),
                         upper = std::min(followed.upper, std::max(a, b));
            if (!(lower <= upper)) {
              throw InputError(where + ": mimics '" + followed.name +
                               "', which no value within its limits keeps " +
                               "within this joint's limits");
            }
            if (lower > followed.lower || upper < followed.upper) {
              std::ostringstream msg;
              msg << src << ": joint '" << followed.name << "' limited to [" << lower << ", "
                  << upper << "] so that '" << joint->name
                  << "', which mimics it, stays within its limits";
              robot.diagnostics_.push_back(msg.str());
              followed.lower = lower;
              followed.upper = upper;
              if (followed.type == Joint::Type::continuous)
                followed.type = Joint::Type::revolute;  // no longer wraps
            }
          }
        } else {
          // Not driven by the chain: held at zero (or its nearest limit).
          double value = 0.0;
          if (joint->limits && joint->type != urdf::Joint::CONTINUOUS) {
            value = std::clamp(0.0, joint->limits->lower,
                               std::max(joint->limits->lower, joint->limits->upper));
          }
          out.offset = value;
          robot.diagnostics_.push_back(
              where + " is off the sensor chain" +
              (joint->mimic ? " and mimics '" + joint->mimic->joint_name + "', also off it" : "") +
              "; held at " + std::to_string(value));
        }
      }
    }
    // Visual meshes are not loaded, but they are the user's files too (never an output).
    for (const auto& visual : link->visual_array) {
      if (!visual || !visual->geometry || visual->geometry->type != urdf::Geometry::MESH) continue;
      try {
        robot.files_.push_back(resolve_mesh(
            static_cast<const urdf::Mesh&>(*visual->geometry).filename, base_dir, packages, src));
      } catch (const InputError&) {  // a package the map does not give: nothing there to protect
      }
    }
    for (const auto& collision : link->collision_array) {
      const std::string where = src + ": link '" + link->name + "' <collision>";
      if (!collision || !collision->geometry)
        throw InputError(where + ": no geometry could be read");
      CollisionShape shape;
      shape.X_LG = to_isometry(collision->origin);
      const auto& g = *collision->geometry;
      switch (g.type) {
        case urdf::Geometry::BOX: {
          const auto& box = static_cast<const urdf::Box&>(g);
          shape.kind = CollisionShape::Kind::box;
          shape.size = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cylinder = static_cast<const urdf::Cylinder&>(g);
          shape.kind = CollisionShape::Kind::cylinder;
          shape.size = Eigen::Vector3d(cylinder.radius, cylinder.length, 0.0);
          break;
        }
        case urdf::Geometry::SPHERE:
          shape.kind = CollisionShape::Kind::sphere;
          shape.size = Eigen::Vector3d(static_cast<const urdf::Sphere&>(g).radius, 0.0, 0.0);
          break;
        case urdf::Geometry::MESH: {
          const auto& mesh = static_cast<const urdf::Mesh&>(g);
          shape.kind = CollisionShape::Kind::mesh;
          shape.mesh_file = resolve_mesh(mesh.filename, base_dir, packages, where);
          robot.files_.push_back(shape.mesh_file);
          shape.mesh_scale = Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z);
          std::error_code ec;
          if (!std::filesystem::is_regular_file(shape.mesh_file, ec)) {
            throw InputError(where + ": mesh '" + mesh.filename + "' not found at " +
                             shape.mesh_file.string());
          }
          break;
        }
      }
      if (shape.kind != CollisionShape::Kind::mesh && !(shape.size.array() >= 0.0).all()) {
        throw InputError(where + ": negative size");
      }
      out.collision.push_back(std::move(shape));
    }
    const int index = static_cast<int>(robot.links_.size());
    robot.links_.push_back(std::move(out));
    for (const auto& child : link->child_links) queue.emplace_back(child, index);
  }
  // Links outside the base's subtree (e.g. a "world" root above it) are not part of the robot.
  for (const auto& link : all_links) {
    if (robot.link_index(link->name) < 0 && !link->collision_array.empty()) {
      robot.diagnostics_.push_back(src + ": link '" + link->name + "' is not below base link '" +
                                   robot.mount_.base_link + "'; its collision geometry is ignored");
    }
  }
  robot.build_chain();
  return robot;
}

int RobotModel::link_index(std::string_view name) const {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

void RobotModel::build_chain() {
  const int sensor = link_index(mount_.sensor_link);
  std::vector<std::size_t> path;  // link indices from the base (exclusive) to the sensor link
  for (int k = sensor; k > 0; k = links_[static_cast<std::size_t>(k)].parent) {
    path.push_back(static_cast<std::size_t>(k));
  }
  std::reverse(path.begin(), path.end());

  auto extension = [this](const Link& link) {
    if (link.motion != Link::Motion::prismatic || link.dof < 0) return 0.0;
    const Joint& j = joints_[static_cast<std::size_t>(link.dof)];
    return std::abs(link.multiplier) * std::max(std::abs(j.lower), std::abs(j.upper)) +
           std::abs(link.offset);
  };

  Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
  for (std::size_t k : path) {
    const Link& link = links_[k];
    F = F * link.X_PJ;
    if (link.motion == Link::Motion::fixed || link.dof < 0) {
      F = F * joint_motion(link.motion, link.axis_J, link.offset);
      continue;
    }
    ChainJoint c;
    c.X_prev_J = F;
    c.axis_J = link.axis_J;
    c.prismatic = link.motion == Link::Motion::prismatic;
    c.dof = link.dof;
    c.multiplier = link.multiplier;
    c.offset = link.offset;
    c.reach = extension(link);
    chain_.push_back(c);
    F = Eigen::Isometry3d::Identity();
  }
  X_last_C_ = F * mount_.X_LC;
  // Worst-case reach from each chain joint's origin to the camera: the lengths of the fixed
  // offsets after it, plus the extensions of the prismatic joints from it on (Eq. 4.2).
  double distal = X_last_C_.translation().norm();
  for (std::size_t i = chain_.size(); i-- > 0;) {
    chain_[i].reach += distal;
    distal = chain_[i].reach + chain_[i].X_prev_J.translation().norm();
  }

  // The same per link, for the motion collision check.
  link_path_reach_.assign(links_.size(), {});
  for (std::size_t k = 1; k < links_.size(); ++k) {
    const Link& link = links_[k];
    const auto parent = static_cast<std::size_t>(link.parent);
    auto& mine = link_path_reach_[k];
    for (const auto& [joint, reach] : link_path_reach_[parent]) {
      mine.emplace_back(joint, reach + link.X_PJ.translation().norm() + extension(link));
    }
    if (link.motion != Link::Motion::fixed && link.dof >= 0) mine.emplace_back(k, extension(link));
  }
}

double RobotModel::joint_value(int dof, double multiplier, double offset,
                               const Eigen::Ref<const Eigen::VectorXd>& q) const {
  return dof < 0 ? offset : multiplier * q[dof] + offset;
}

void RobotModel::set_max_acceleration(std::size_t joint, double value) {
  if (joint >= joints_.size()) {
    throw InputError("acceleration limit for joint " + std::to_string(joint) + " of " +
                     std::to_string(joints_.size()));
  }
  if (!(value > 0.0) || !std::isfinite(value)) {
    std::ostringstream msg;
    msg << "joint '" << joints_[joint].name << "': acceleration limit " << value
        << " must be a positive number [rad/s^2 or m/s^2]";
    throw InputError(msg.str());
  }
  joints_[joint].max_acceleration = value;
}

void RobotModel::check_configuration(const Eigen::Ref<const Eigen::VectorXd>& q,
                                     std::string_view what) const {
  if (static_cast<std::size_t>(q.size()) != dof()) {
    throw InputError(std::string(what) + ": " + std::to_string(q.size()) + " values for " +
                     std::to_string(dof()) + " joints");
  }
  for (std::size_t i = 0; i < dof(); ++i) {
    const Joint& j = joints_[i];
    const double v = q[static_cast<Eigen::Index>(i)];
    if (!std::isfinite(v))
      throw InputError(std::string(what) + ": joint '" + j.name + "' is not finite");
    if (j.type != Joint::Type::continuous && (v < j.lower - 1e-12 || v > j.upper + 1e-12)) {
      std::ostringstream msg;
      msg << what << ": joint '" << j.name << "' = " << v << " is outside [" << j.lower << ", "
          << j.upper << "]";
      throw InputError(msg.str());
    }
  }
}

Eigen::VectorXd RobotModel::nearest_equivalent(const Eigen::Ref<const Eigen::VectorXd>& qa,
                                               const Eigen::Ref<const Eigen::VectorXd>& qb) const {
  Eigen::VectorXd out = qb;
  for (std::size_t i = 0; i < dof(); ++i) {
    if (joints_[i].type != Joint::Type::continuous) continue;
    const auto k = static_cast<Eigen::Index>(i);
    const double two_pi = 2.0 * std::numbers::pi;
    out[k] = qa[k] + std::remainder(qb[k] - qa[k], two_pi);
  }
  return out;
}

double RobotModel::joint_distance(const Eigen::Ref<const Eigen::VectorXd>& qa,
                                  const Eigen::Ref<const Eigen::VectorXd>& qb) const {
  double sum = 0.0;
  for (std::size_t i = 0; i < dof(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    double d = qb[k] - qa[k];
    if (joints_[i].type == Joint::Type::continuous) d = std::remainder(d, 2.0 * std::numbers::pi);
    sum += d * d;
  }
  return std::sqrt(sum);
}

Eigen::Isometry3d RobotModel::sensor_pose(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (const ChainJoint& c : chain_) {
    const double value = joint_value(c.dof, c.multiplier, c.offset, q);
    X = X * c.X_prev_J *
        joint_motion(c.prismatic ? Link::Motion::prismatic : Link::Motion::revolute, c.axis_J,
                     value);
  }
  return X * X_last_C_;
}

void RobotModel::link_poses(const Eigen::Ref<const Eigen::VectorXd>& q,
                            std::vector<Eigen::Isometry3d>& X_WL) const {
  X_WL[0] = Eigen::Isometry3d::Identity();
  for (std::size_t k = 1; k < links_.size(); ++k) {
    const Link& link = links_[k];
    X_WL[k] = X_WL[static_cast<std::size_t>(link.parent)] * link.X_PJ *
              joint_motion(link.motion, link.axis_J,
                           joint_value(link.dof, link.multiplier, link.offset, q));
  }
}

SegmentBounds RobotModel::segment_bounds(const Eigen::Ref<const Eigen::VectorXd>& qa,
                                         const Eigen::Ref<const Eigen::VectorXd>& qb) const {
  // Joint origins and axes at qa, and the sensor position there.
  std::array<Eigen::Vector3d, kMaxDof> origin, axis;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < chain_.size(); ++i) {
    const ChainJoint& c = chain_[i];
    X = X * c.X_prev_J;
    origin[i] = X.translation();
    axis[i] = X.linear() * c.axis_J;
    const double value = joint_value(c.dof, c.multiplier, c.offset, qa);
    X = X * joint_motion(c.prismatic ? Link::Motion::prismatic : Link::Motion::revolute, c.axis_J,
                         value);
  }
  const Eigen::Vector3d p_S = (X * X_last_C_).translation();

  SegmentBounds b;
  double distal = 0.0;  // pose-aware bound of the sensor's motion due to the joints after i
  for (std::size_t i = chain_.size(); i-- > 0;) {
    const ChainJoint& c = chain_[i];
    const double delta = c.dof < 0 ? 0.0 : std::abs(c.multiplier * (qb[c.dof] - qa[c.dof]));
    if (c.prismatic) {
      b.worst_case += delta;
      distal += delta;
      continue;
    }
    b.worst_case += delta * c.reach;
    // The sensor's distance to axis i changes only through the joints distal to i.
    const Eigen::Vector3d r = p_S - origin[i];
    const double rho = (r - r.dot(axis[i]) * axis[i]).norm();
    distal += delta * std::min(c.reach, rho + distal);
  }
  b.pose_aware = std::min(distal, b.worst_case);
  return b;
}

double RobotModel::camera_frame_bound(const Eigen::Ref<const Eigen::VectorXd>& qa,
                                      const Eigen::Ref<const Eigen::VectorXd>& qb,
                                      const Eigen::Vector3d& target_W) const {
  const double sensor = segment_bounds(qa, qb).pose_aware;
  double rotation = 0.0;  // bound on the camera's rotation angle along the segment [rad]
  for (const ChainJoint& c : chain_) {
    if (!c.prismatic && c.dof >= 0) rotation += std::abs(c.multiplier * (qb[c.dof] - qa[c.dof]));
  }
  const double distance = (target_W - sensor_pose(qa).translation()).norm();
  return sensor + rotation * (distance + sensor);
}

double RobotModel::path_bound(std::size_t link, std::size_t skip, double link_radius,
                              const Eigen::Ref<const Eigen::VectorXd>& qa,
                              const Eigen::Ref<const Eigen::VectorXd>& qb) const {
  double bound = 0.0;
  const auto& path = link_path_reach_[link];
  for (std::size_t i = skip; i < path.size(); ++i) {
    const Link& j = links_[path[i].first];
    const double delta = std::abs(j.multiplier * (qb[j.dof] - qa[j.dof]));
    bound += j.motion == Link::Motion::prismatic ? delta : delta * (path[i].second + link_radius);
  }
  return bound;
}

double RobotModel::link_displacement_bound(std::size_t link, double link_radius,
                                           const Eigen::Ref<const Eigen::VectorXd>& qa,
                                           const Eigen::Ref<const Eigen::VectorXd>& qb) const {
  return path_bound(link, 0, link_radius, qa, qb);
}

double RobotModel::relative_displacement_bound(std::size_t link_a, double radius_a,
                                               std::size_t link_b, double radius_b,
                                               const Eigen::Ref<const Eigen::VectorXd>& qa,
                                               const Eigen::Ref<const Eigen::VectorXd>& qb) const {
  // Paths from the base share a prefix (the joints above the links' common ancestor); those
  // joints move both links rigidly together.
  const auto& pa = link_path_reach_[link_a];
  const auto& pb = link_path_reach_[link_b];
  std::size_t shared = 0;
  while (shared < pa.size() && shared < pb.size() && pa[shared].first == pb[shared].first) ++shared;
  return path_bound(link_a, shared, radius_a, qa, qb) +
         path_bound(link_b, shared, radius_b, qa, qb);
}

}  // namespace sightline::planning
