#include "sightline/files/robot_files.hpp"

#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <ostream>

#include "sightline/files/scene_folder.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "yaml_archive.hpp"

namespace sightline::apps {
namespace internal {

template <>
struct Codec<std::pair<std::string, std::string>> {
  static void read(const YamlReader& r, const YAML::Node& n, const std::string& f,
                   std::pair<std::string, std::string>& v) {
    if (!n.IsSequence() || n.size() != 2) r.fail(f, "expected [link, link]", &n);
    v = {r.text(n[0], f), r.text(n[1], f)};
  }
  static void write(YAML::Emitter& e, const WriteContext&,
                    const std::pair<std::string, std::string>& v) {
    e << YAML::Flow << YAML::BeginSeq << v.first << v.second << YAML::EndSeq;
  }
};

/// camera_origin: URDF's {xyz, rpy}, rpy about fixed x, y, z.
struct CameraOrigin {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();

  static CameraOrigin of(const Eigen::Isometry3d& X) {
    const Eigen::Vector3d ypr = X.rotation().eulerAngles(2, 1, 0);
    return {X.translation(), {ypr.z(), ypr.y(), ypr.x()}};
  }
  [[nodiscard]] Eigen::Isometry3d pose() const {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = xyz;
    X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    return X;
  }
};

template <typename Archive>
void Serialize(Archive& a, CameraOrigin& o) {
  a.Visit("xyz", o.xyz, Required{});
  a.Visit("rpy", o.rpy, Required{});
}

template <typename Archive>
void Serialize(Archive& a, MountFile& file) {
  auto& m = file.mount;
  a.Visit("base_link", m.base_link, WrittenIf{!m.base_link.empty()});
  a.Visit("sensor_link", m.sensor_link, Required{});
  CameraOrigin origin = CameraOrigin::of(m.X_LC);
  a.Visit("camera_origin", origin, Required{});
  if constexpr (Archive::kReading) m.X_LC = origin.pose();
  auto& fov = m.field_of_view;
  a.Group(
      "field_of_view",
      [&](auto& g) {
        g.Visit("horizontal", fov.horizontal_fov, Required{});
        g.Visit("vertical", fov.vertical_fov, Required{});
      },
      Required{});
  const geometry::CameraFrustum::Options defaults;
  a.Group(
      "range",
      [&](auto& g) {
        g.Visit("near", fov.near);
        g.Visit("far", fov.far, WrittenIf{std::isfinite(fov.far)});  // none: infinity
      },
      WrittenIf{fov.near != defaults.near || fov.far != defaults.far});
  a.Visit("allowed_collisions", file.allowed_collisions,
          Form{"expected a list of [link, link] pairs"});
  a.Visit("packages", file.packages, Form{"expected a mapping NAME: DIR"});
  a.Visit("max_acceleration", file.max_acceleration, Positive{},
          WrittenIf{file.max_acceleration != planning::kDefaultMaxAcceleration});
  a.Visit("joint_max_acceleration", file.joint_max_acceleration,
          Form{"expected a mapping JOINT: LIMIT"}, Positive{},
          WrittenIf{!file.joint_max_acceleration.empty()});
}

}  // namespace internal

MountFile read_mount_file(const std::filesystem::path& path) {
  const internal::YamlReader reader(path);
  MountFile out;
  internal::YamlReadArchive::read_mapping(reader, reader.load("mount file"), "", out);
  try {
    (void)geometry::CameraFrustum(out.mount.field_of_view);
  } catch (const InputError& e) {
    throw InputError(path.string() + ": " + e.what());
  }
  return out;
}

std::string mount_file_yaml(const MountFile& mount, const std::filesystem::path& folder) {
  return internal::yaml_document(mount, folder);
}

void write_mount_file(const std::filesystem::path& file, const MountFile& mount) {
  internal::write_yaml_document(file, mount);
}

std::pair<std::string, std::filesystem::path> parse_package(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
    throw InputError("--package '" + text + "': expected NAME=DIR");
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

planning::Environment read_environment(const std::vector<std::filesystem::path>& files) {
  planning::Environment env;
  for (const auto& file : files) {
    if (file.extension() == ".bt") {
      if (env.octree) throw InputError(file.string() + ": only one octree (.bt) may be given");
      env.octree = read_octree(file);
      continue;
    }
    env.meshes.push_back({file.stem().string(), geometry::read_mesh(file).mesh});
  }
  return env;
}

void treat_unknown_as_occupied(planning::Environment& environment) {
  if (!environment.octree)
    throw InputError("--unknown occupied needs an octree (.bt) among the --env files");
  double x0, y0, z0, x1, y1, z1;
  environment.octree->getMetricMin(x0, y0, z0);
  environment.octree->getMetricMax(x1, y1, z1);
  environment.unknown = planning::Environment::Unknown::occupied;
  environment.unknown_region =
      Eigen::AlignedBox3d(Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1));
}

LoadedRobot load_robot(const RobotFiles& args, std::ostream& diagnostics) {
  MountFile mount = read_mount_file(args.mount);
  for (const auto& p : args.packages) {
    const auto [name, dir] = parse_package(p);
    mount.packages[name] = dir;
  }
  auto model = planning::RobotModel::from_urdf_file(args.urdf, mount.mount, mount.packages);
  // A misspelt link would otherwise allow nothing, silently.
  for (std::size_t i = 0; i < mount.allowed_collisions.size(); ++i) {
    for (const auto& link :
         {mount.allowed_collisions[i].first, mount.allowed_collisions[i].second}) {
      const auto& links = model.links();
      if (std::none_of(links.begin(), links.end(), [&](const auto& l) { return l.name == link; })) {
        throw InputError(args.mount.string() + ": field 'allowed_collisions[" + std::to_string(i) +
                         "]': link '" + link + "' is not in " + args.urdf.string());
      }
    }
  }
  for (const auto& entry : mount.joint_max_acceleration) {
    const std::string& joint = entry.first;  // not a structured binding: clang 14's lambdas
    const auto& joints = model.joints();
    if (std::none_of(joints.begin(), joints.end(),
                     [&](const auto& j) { return j.name == joint; })) {
      throw InputError(args.mount.string() + ": field 'joint_max_acceleration." + joint +
                       "': joint '" + joint + "' is not a moving joint of the chain in " +
                       args.urdf.string());
    }
  }
  for (std::size_t i = 0; i < model.dof(); ++i) {
    const auto given = mount.joint_max_acceleration.find(model.joints()[i].name);
    model.set_max_acceleration(
        i, given == mount.joint_max_acceleration.end() ? mount.max_acceleration : given->second);
  }
  for (const auto& d : model.diagnostics()) diagnostics << "warning: " << d << '\n';
  return {std::move(model), std::move(mount)};
}

planning::JointLimits trajectory_limits(const RobotFiles& files, const LoadedRobot& robot) {
  try {
    return planning::joint_limits(robot.model);
  } catch (const InputError& e) {
    throw InputError(files.urdf.string() + ": " + e.what());
  }
}

std::vector<std::filesystem::path> robot_inputs(const RobotFiles& args, const LoadedRobot& robot) {
  std::vector<std::filesystem::path> inputs{args.urdf, args.mount};
  const auto& meshes = robot.model.mesh_files();
  inputs.insert(inputs.end(), meshes.begin(), meshes.end());
  return inputs;
}

}  // namespace sightline::apps
