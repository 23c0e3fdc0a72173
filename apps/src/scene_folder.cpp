#include "sightline/apps/scene_folder.hpp"

#include <fcntl.h>
#include <octomap/OcTree.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline::apps {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "sightline-scene 1";

std::string at(const fs::path& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return file.string() + (m.line >= 0 ? ":" + std::to_string(m.line + 1) : std::string()) + ": ";
}

template <typename T>
T scalar(const fs::path& file, const YAML::Node& node, const std::string& field) {
  if (!node || !node.IsScalar())
    throw InputError(at(file, node) + "'" + field + "' must be a scalar");
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(at(file, node) + "'" + field + "' has the wrong type ('" + node.Scalar() +
                     "')");
  }
}

Eigen::Vector3d point(const fs::path& file, const YAML::Node& node, const std::string& field) {
  if (!node.IsSequence() || node.size() != 3)
    throw InputError(at(file, node) + "'" + field + "' must be [x, y, z]");
  Eigen::Vector3d p;
  for (std::size_t k = 0; k < 3; ++k)
    p[static_cast<Eigen::Index>(k)] = scalar<double>(file, node[k], field);
  if (!p.allFinite()) throw InputError(at(file, node) + "'" + field + "' is not finite");
  return p;
}

void check_id(const std::string& id, std::set<std::string>& seen, const std::string& where) {
  if (id.empty() || id.find_first_of("/\\\0", 0, 3) != std::string::npos || id == "." ||
      id == "..") {
    throw InputError(where + "object id '" + id + "' is empty or not usable as a file name");
  }
  if (!seen.insert(id).second) throw InputError(where + "duplicate object id '" + id + "'");
}

std::vector<geometry::Occluder> read_objects(const fs::path& dir, const fs::path& file,
                                             const YAML::Node& list, const std::string& field,
                                             std::set<std::string>& seen) {
  std::vector<geometry::Occluder> out;
  if (!list) return out;
  if (!list.IsSequence()) throw InputError(at(file, list) + "'" + field + "' must be a list");
  for (const auto& item : list) {
    if (!item.IsMap())
      throw InputError(at(file, item) + "each of '" + field + "' needs id and mesh");
    const auto id = scalar<std::string>(file, item["id"], field + ".id");
    check_id(id, seen, at(file, item));
    const fs::path mesh = dir / scalar<std::string>(file, item["mesh"], field + ".mesh");
    auto validated = geometry::read_mesh(mesh);
    if (!validated.closed)
      throw InputError(mesh.string() + ": the mesh of '" + id + "' is not closed");
    out.push_back({id, std::move(validated.mesh)});
  }
  return out;
}

// Runs f with standard error discarded: OctoMap's binary reader and writer report progress there
// (std::cerr and fprintf(stderr)), and a command prints only its own output. Redirecting file
// descriptor 2 is process-wide, so this is only used around those short calls.
template <typename F>
auto without_stderr(F&& f) {
  std::ostringstream sink;
  std::streambuf* previous = std::cerr.rdbuf(sink.rdbuf());
  std::fflush(stderr);
  const int saved = ::dup(2);
  const int null = ::open("/dev/null", O_WRONLY);
  if (saved >= 0 && null >= 0) ::dup2(null, 2);
  struct Restore {
    std::streambuf* buffer;
    int saved, null;
    ~Restore() {
      std::fflush(stderr);
      if (saved >= 0 && null >= 0) ::dup2(saved, 2);
      if (saved >= 0) ::close(saved);
      if (null >= 0) ::close(null);
      std::cerr.rdbuf(buffer);
    }
  } restore{previous, saved, null};
  return f();
}

YAML::Node pose_node(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.rotation());
  YAML::Node n;
  n.SetStyle(YAML::EmitterStyle::Flow);
  for (const double v : {X.translation().x(), X.translation().y(), X.translation().z(), q.w(),
                         q.x(), q.y(), q.z()}) {
    n.push_back(v);
  }
  return n;
}

Eigen::Isometry3d read_pose(const fs::path& file, const YAML::Node& node) {
  if (!node.IsSequence() || node.size() != 7) {
    throw InputError(at(file, node) + "'pose' must be [x, y, z, qw, qx, qy, qz]");
  }
  double v[7];
  for (std::size_t k = 0; k < 7; ++k) v[k] = scalar<double>(file, node[k], "pose");
  const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (q.norm() < 1e-9) throw InputError(at(file, node) + "'pose' has a zero quaternion");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() << v[0], v[1], v[2];
  return X;
}

std::string yaml_text(const SceneFolder& scene, bool has_octree) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  YAML::Node root;
  root["format"] = kFormat;
  auto objects = [&](const std::vector<geometry::Occluder>& list) {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (const auto& o : list) {
      YAML::Node n;
      n["id"] = o.id;
      n["mesh"] = "meshes/" + o.id + ".ply";
      const auto m = scene.provenance.methods.find(o.id);
      if (m != scene.provenance.methods.end()) n["method"] = m->second;
      seq.push_back(n);
    }
    return seq;
  };
  root["occluders"] = objects(scene.occluders);
  root["obstacles"] = objects(scene.obstacles);
  if (has_octree) root["octree"] = "octree.bt";
  YAML::Node targets(YAML::NodeType::Sequence);
  for (const auto& t : scene.targets_W) {
    YAML::Node p;
    p.SetStyle(YAML::EmitterStyle::Flow);
    p.push_back(t.x());
    p.push_back(t.y());
    p.push_back(t.z());
    targets.push_back(p);
  }
  root["targets"] = targets;
  YAML::Node provenance;
  YAML::Node scans(YAML::NodeType::Sequence);
  for (const auto& s : scene.provenance.scans) {
    YAML::Node n;
    n["file"] = s.file.string();
    n["pose"] = pose_node(s.X_WS);
    scans.push_back(n);
  }
  provenance["scans"] = scans;
  YAML::Node parameters(YAML::NodeType::Map);
  for (const auto& [k, v] : scene.provenance.parameters) parameters[k] = v;
  provenance["parameters"] = parameters;
  root["provenance"] = provenance;
  out << root;
  return std::string(out.c_str()) + "\n";
}

}  // namespace

SceneFolder read_scene_folder(const fs::path& dir) {
  const fs::path file = dir / "scene.yaml";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    throw FileError(file.string() + ": no such file (not a scene folder?)");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::ParserException& e) {
    throw InputError(file.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw FileError(file.string() + ": " + e.what());
  }
  if (!root.IsMap()) throw InputError(file.string() + ": the top level must be a map");
  if (!root["format"] || scalar<std::string>(file, root["format"], "format") != kFormat) {
    throw InputError(at(file, root["format"]) + "'format' must be '" + kFormat + "'");
  }
  SceneFolder scene;
  std::set<std::string> seen;
  scene.occluders = read_objects(dir, file, root["occluders"], "occluders", seen);
  scene.obstacles = read_objects(dir, file, root["obstacles"], "obstacles", seen);
  if (root["octree"]) {
    scene.octree = fs::absolute(dir / scalar<std::string>(file, root["octree"], "octree"));
    if (!fs::is_regular_file(scene.octree, ec))
      throw FileError(at(file, root["octree"]) + scene.octree.string() + ": no such file");
  }
  if (const auto targets = root["targets"]) {
    if (!targets.IsSequence()) throw InputError(at(file, targets) + "'targets' must be a list");
    for (const auto& t : targets) scene.targets_W.push_back(point(file, t, "targets"));
  }
  if (const auto provenance = root["provenance"]) {
    if (const auto scans = provenance["scans"]) {
      for (const auto& s : scans) {
        scene.provenance.scans.push_back(
            {scalar<std::string>(file, s["file"], "provenance.scans.file"),
             read_pose(file, s["pose"])});
      }
    }
    if (const auto parameters = provenance["parameters"]) {
      for (const auto& kv : parameters) {
        scene.provenance.parameters[kv.first.as<std::string>()] =
            scalar<std::string>(file, kv.second, "parameters");
      }
    }
  }
  for (const char* field : {"occluders", "obstacles"}) {
    for (const auto& item : root[field]) {
      if (item["method"])
        scene.provenance.methods[item["id"].as<std::string>()] = item["method"].as<std::string>();
    }
  }
  return scene;
}

std::unique_ptr<octomap::OcTree> read_octree(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FileError(file.string() + ": cannot open for reading");
  // The header is parsed here (rather than by OcTree::readBinary) to name the problem.
  std::string line;
  double resolution = 0.0;
  bool data = false;
  std::size_t number = 0;
  while (!data && std::getline(in, line) && ++number < 64) {
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "res") words >> resolution;
    if (key == "id") {
      std::string id;
      words >> id;
      if (id != "OcTree") {
        throw InputError(file.string() + ":" + std::to_string(number) + ": octree type '" + id +
                         "' is not OcTree");
      }
    }
    data = key == "data";
  }
  if (!data || !(resolution > 0.0))
    throw InputError(file.string() + ": not an OctoMap binary (.bt) file");
  auto tree = std::make_unique<octomap::OcTree>(resolution);
  without_stderr([&] { tree->readBinaryData(in); });
  if (!in) throw InputError(file.string() + ": truncated octree data");
  return tree;
}

void write_scene_folder(const fs::path& dir, const SceneFolder& scene,
                        const octomap::OcTree* octree) {
  std::set<std::string> seen;
  for (const auto* list : {&scene.occluders, &scene.obstacles}) {
    for (const auto& o : *list) check_id(o.id, seen, dir.string() + ": ");
  }
  static std::atomic<unsigned> counter{0};
  const fs::path parent = dir.parent_path().empty() ? fs::path(".") : dir.parent_path();
  const std::string stem = "." + dir.filename().string() + ".tmp." + std::to_string(::getpid()) +
                           "." + std::to_string(counter++);
  const fs::path tmp = parent / stem;
  const fs::path old = parent / (stem + ".old");
  std::error_code ec;
  try {
    fs::create_directories(tmp / "meshes", ec);
    if (ec)
      throw FileError(dir.string() +
                      ": cannot create a temporary folder beside it: " + ec.message());
    for (const auto* list : {&scene.occluders, &scene.obstacles}) {
      for (const auto& o : *list) geometry::write_mesh(tmp / "meshes" / (o.id + ".ply"), o.mesh);
    }
    bool has_octree = false;
    if (octree != nullptr) {
      // OcTree::writeBinary is not const (it prunes); write a copy.
      octomap::OcTree copy(*octree);
      const auto file = (tmp / "octree.bt").string();
      if (!without_stderr([&] { return copy.writeBinary(file); }))
        throw FileError(dir.string() + ": cannot write octree.bt");
      has_octree = true;
    } else if (!scene.octree.empty()) {
      fs::copy_file(scene.octree, tmp / "octree.bt", ec);
      if (ec) throw FileError(scene.octree.string() + ": cannot copy the octree: " + ec.message());
      has_octree = true;
    }
    const std::string text = yaml_text(scene, has_octree);
    write_file_atomically(tmp / "scene.yaml", [&](std::ostream& out) { out << text; });
    // Replace: move the old folder aside, move the new one in, then delete the old one.
    const bool existed = fs::exists(dir, ec);
    if (existed) {
      fs::rename(dir, old, ec);
      if (ec)
        throw FileError(dir.string() + ": cannot replace the existing folder: " + ec.message());
    }
    fs::rename(tmp, dir, ec);
    if (ec) {
      std::error_code ignored;
      if (existed) fs::rename(old, dir, ignored);
      throw FileError(dir.string() + ": cannot move the new scene into place: " + ec.message());
    }
    if (existed) fs::remove_all(old, ec);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(tmp, ignored);
    throw;
  }
}

}  // namespace sightline::apps
