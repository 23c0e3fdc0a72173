#include "sightline/files/robot_files.hpp"

#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <ostream>

#include "sightline/files/scene_folder.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "yaml_reader.hpp"

namespace sightline::apps {
namespace {

class MountReader : public internal::YamlReader {
 public:
  using YamlReader::YamlReader;

  MountFile read() const {
    const YAML::Node root = load("mount file");
    allow_only(root, "",
               {"base_link", "sensor_link", "camera_origin", "field_of_view", "range",
                "allowed_collisions", "packages"});
    MountFile out;
    auto& m = out.mount;
    if (const auto base = child(root, "base_link", "base_link", false))
      m.base_link = text(base, "base_link");
    m.sensor_link = text(child(root, "sensor_link", "sensor_link", true), "sensor_link");
    const auto origin = child(root, "camera_origin", "camera_origin", true);
    allow_only(origin, "camera_origin", {"xyz", "rpy"});
    const Eigen::Vector3d xyz =
        triple(child(origin, "xyz", "camera_origin.xyz", true), "camera_origin.xyz");
    const Eigen::Vector3d rpy =
        triple(child(origin, "rpy", "camera_origin.rpy", true), "camera_origin.rpy");
    m.X_LC = Eigen::Isometry3d::Identity();
    m.X_LC.translation() = xyz;
    m.X_LC.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                       Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                          .toRotationMatrix();
    const auto fov = child(root, "field_of_view", "field_of_view", true);
    allow_only(fov, "field_of_view", {"horizontal", "vertical"});
    m.field_of_view.horizontal_fov = number(
        child(fov, "horizontal", "field_of_view.horizontal", true), "field_of_view.horizontal");
    m.field_of_view.vertical_fov =
        number(child(fov, "vertical", "field_of_view.vertical", true), "field_of_view.vertical");
    if (const auto range = child(root, "range", "range", false)) {
      allow_only(range, "range", {"near", "far"});
      optional(range, "range", "near", m.field_of_view.near, &YamlReader::number);
      optional(range, "range", "far", m.field_of_view.far, &YamlReader::number);
    }
    try {
      (void)geometry::CameraFrustum(m.field_of_view);
    } catch (const InputError& e) {
      throw InputError(path().string() + ": " + e.what());
    }
    if (const auto allowed = child(root, "allowed_collisions", "allowed_collisions", false)) {
      if (!allowed.IsSequence())
        fail("allowed_collisions", "expected a list of [link, link] pairs", &allowed);
      for (const auto& [pair, field] : items(allowed, "allowed_collisions")) {
        if (!pair.IsSequence() || pair.size() != 2) fail(field, "expected [link, link]", &pair);
        out.allowed_collisions.emplace_back(text(pair[0], field), text(pair[1], field));
      }
    }
    if (const auto packages = child(root, "packages", "packages", false)) {
      if (!packages.IsMap()) fail("packages", "expected a mapping NAME: DIR", &packages);
      for (const auto& entry : packages) {
        const std::string name = text(entry.first, "packages");
        out.packages[name] = file(entry.second, "packages." + name);
      }
    }
    return out;
  }
};

}  // namespace

MountFile read_mount_file(const std::filesystem::path& path) { return MountReader(path).read(); }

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
  for (const auto& d : model.diagnostics()) diagnostics << "warning: " << d << '\n';
  return {std::move(model), std::move(mount)};
}

std::vector<std::filesystem::path> robot_inputs(const RobotFiles& args, const LoadedRobot& robot) {
  std::vector<std::filesystem::path> inputs{args.urdf, args.mount};
  const auto& meshes = robot.model.mesh_files();
  inputs.insert(inputs.end(), meshes.begin(), meshes.end());
  return inputs;
}

}  // namespace sightline::apps
