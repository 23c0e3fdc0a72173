#include "sightline/files/scene_folder.hpp"

#include <fcntl.h>
#include <octomap/OcTree.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/limits.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "sightline/perception/scan.hpp"
#include "yaml_archive.hpp"

namespace sightline::apps {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "sightline-scene 1";
// Version 2 adds points.pcd (the reference points); a folder without them is still written as 1.
constexpr const char* kFormat2 = "sightline-scene 2";

// Why `id` cannot name an object (its mesh file is meshes/<id>.ply), or empty.
std::string id_problem(const std::string& id) {
  if (id.empty() || id.find_first_of("/\\\0", 0, 3) != std::string::npos || id == "." ||
      id == "..") {
    return "object id '" + id + "' is empty or not usable as a file name";
  }
  return {};
}

}  // namespace

namespace internal {

/// scene.yaml as written: object entries, scan poses as [x, y, z, qw, qx, qy, qz].
struct SceneObjectEntry {
  std::string id;
  std::string mesh;  ///< relative to the folder
  std::optional<std::string> method;
};

struct ScenePose {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
};

struct SceneScanEntry {
  std::string file;
  ScenePose pose;
  std::optional<ScenePose> recorded_pose =
      std::nullopt;  ///< before alignment (ScanSource::X_WS_recorded)
};

/// Any scalar, as its text (provenance parameters).
struct ScalarText {
  std::string text;
};

struct SceneFile {
  std::string format = kFormat;
  std::vector<SceneObjectEntry> occluders, obstacles;
  std::optional<std::string> octree;  ///< relative to the folder
  std::optional<std::string> points;  ///< relative to the folder (format 2)
  std::vector<Eigen::Vector3d> targets;
  std::vector<SceneScanEntry> scans;
  std::map<std::string, ScalarText> parameters;
};

template <>
struct Codec<ScenePose> {
  static void read(const YamlReader& r, const YAML::Node& n, const std::string& f, ScenePose& v) {
    if (!n.IsSequence() || n.size() != 7) r.fail(f, "expected [x, y, z, qw, qx, qy, qz]", &n);
    double p[7];
    for (std::size_t k = 0; k < 7; ++k) p[k] = r.number(n[k], f + "[" + std::to_string(k) + "]");
    const Eigen::Quaterniond q(p[3], p[4], p[5], p[6]);
    if (q.norm() < 1e-9) r.fail(f, "the quaternion is zero", &n);
    v.X = Eigen::Isometry3d::Identity();
    v.X.linear() = q.normalized().toRotationMatrix();
    v.X.translation() << p[0], p[1], p[2];
  }
  static void write(YAML::Emitter& e, const WriteContext&, const ScenePose& v) {
    const Eigen::Quaterniond q(v.X.rotation());
    e << YAML::Flow << YAML::BeginSeq;
    for (const double x : {v.X.translation().x(), v.X.translation().y(), v.X.translation().z(),
                           q.w(), q.x(), q.y(), q.z()}) {
      e << x;
    }
    e << YAML::EndSeq;
  }
};

template <>
struct Codec<ScalarText> {
  static void read(const YamlReader& r, const YAML::Node& n, const std::string& f, ScalarText& v) {
    if (!n.IsScalar()) r.fail(f, "expected a value", &n);
    v.text = n.Scalar();
  }
  static void write(YAML::Emitter& e, const WriteContext&, const ScalarText& v) { e << v.text; }
};

template <typename Archive>
void Serialize(Archive& a, SceneObjectEntry& o) {
  a.Visit("id", o.id, Required{}, &id_problem);
  a.Visit("mesh", o.mesh, Required{});
  a.Visit("method", o.method);
}

template <typename Archive>
void Serialize(Archive& a, SceneScanEntry& s) {
  a.Visit("file", s.file, Required{});
  a.Visit("pose", s.pose, Required{});
  a.Visit("recorded_pose", s.recorded_pose);
}

template <typename Archive>
void Serialize(Archive& a, SceneFile& f) {
  a.Visit("format", f.format, Required{},
          Satisfies{[](const std::string& v) { return v == kFormat || v == kFormat2; },
                    "expected 'sightline-scene 1' or 'sightline-scene 2'"});
  a.Visit("occluders", f.occluders);
  a.Visit("obstacles", f.obstacles);
  a.Visit("octree", f.octree);
  a.Visit("points", f.points);
  a.Visit("targets", f.targets);
  a.Group("provenance", [&](auto& g) {
    g.Visit("scans", f.scans);
    g.Visit("parameters", f.parameters, Form{"expected a mapping of names to values"});
  });
}

}  // namespace internal

namespace {

SceneFolder read_scene_file(const fs::path& dir) {
  const internal::YamlReader reader(dir / "scene.yaml");
  const YAML::Node root = reader.load("scene file");
  internal::SceneFile file;
  internal::YamlReadArchive::read_mapping(reader, root, "", file);
  SceneFolder scene;
  std::set<std::string> seen;
  auto objects = [&](const std::vector<internal::SceneObjectEntry>& entries, const char* list) {
    std::vector<geometry::Occluder> out;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const auto& entry = entries[i];
      const std::string field = std::string(list) + "[" + std::to_string(i) + "]";
      if (!seen.insert(entry.id).second) {
        const YAML::Node item = root[list][i];
        reader.fail(field + ".id", "duplicate object id '" + entry.id + "'", &item);
      }
      if (entry.method) scene.provenance.methods[entry.id] = *entry.method;
      const fs::path mesh = dir / entry.mesh;
      auto validated = geometry::read_mesh(mesh);
      if (!validated.closed)
        throw InputError(mesh.string() + ": the mesh of '" + entry.id + "' is not closed");
      out.push_back({entry.id, std::move(validated.mesh)});
    }
    return out;
  };
  scene.occluders = objects(file.occluders, "occluders");
  scene.obstacles = objects(file.obstacles, "obstacles");
  if (file.octree) {
    scene.octree = fs::absolute(dir / *file.octree);
    std::error_code ec;
    if (!fs::is_regular_file(scene.octree, ec)) {
      const YAML::Node octree = root["octree"];
      reader.fail("octree", scene.octree.string() + ": no such file", &octree);
    }
  }
  if (file.points) {
    const fs::path points = dir / *file.points;
    std::error_code ec;
    if (!fs::is_regular_file(points, ec)) {
      const YAML::Node node = root["points"];
      reader.fail("points", points.string() + ": no such file", &node);
    }
    auto cloud = perception::load_pcd(points, Eigen::Isometry3d::Identity());
    for (const auto& p : cloud.points_W) {
      if (p.allFinite()) scene.reference_points_W.push_back(p);
    }
  }
  scene.targets_W = std::move(file.targets);
  for (auto& s : file.scans) {
    scene.provenance.scans.push_back(
        {s.file, s.pose.X,
         s.recorded_pose ? std::optional<Eigen::Isometry3d>(s.recorded_pose->X) : std::nullopt});
  }
  for (auto& [key, value] : file.parameters) scene.provenance.parameters[key] = value.text;
  return scene;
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

std::string yaml_text(const SceneFolder& scene, bool has_octree) {
  internal::SceneFile file;
  if (!scene.reference_points_W.empty()) {
    file.format = kFormat2;
    file.points = "points.pcd";
  }
  auto objects = [&](const std::vector<geometry::Occluder>& list) {
    std::vector<internal::SceneObjectEntry> out;
    for (const auto& o : list) {
      const auto m = scene.provenance.methods.find(o.id);
      out.push_back({o.id, "meshes/" + o.id + ".ply",
                     m == scene.provenance.methods.end() ? std::nullopt
                                                         : std::optional<std::string>(m->second)});
    }
    return out;
  };
  file.occluders = objects(scene.occluders);
  file.obstacles = objects(scene.obstacles);
  if (has_octree) file.octree = "octree.bt";
  file.targets = scene.targets_W;
  for (const auto& s : scene.provenance.scans) {
    internal::SceneScanEntry entry{s.file.string(), {s.X_WS}};
    if (s.X_WS_recorded) entry.recorded_pose = internal::ScenePose{*s.X_WS_recorded};
    file.scans.push_back(std::move(entry));
  }
  for (const auto& [key, value] : scene.provenance.parameters) file.parameters[key] = {value};
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  internal::YamlWriteArchive(out, {}).write_mapping(file);
  return std::string(out.c_str()) + "\n";
}

}  // namespace

SceneFolder read_scene_folder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_regular_file(dir / "scene.yaml", ec)) {
    throw FileError((dir / "scene.yaml").string() + ": no such file (not a scene folder?)");
  }
  return read_scene_file(dir);
}

namespace {

// OctoMap's binary format (.bt): a text header, then the tree depth first, two bytes a node
// holding two bits a child (10 free leaf, 01 occupied leaf, 11 inner node, 00 none).
// OcTree::readBinaryData trusts the bytes: it recurses without a depth limit and reads on past
// the end of the data. So the bytes are checked here first, and their node count against the
// header's.
// Whether all of `text` is a number, stored in `value`.
template <typename T>
bool whole_text(const std::string& text, T& value) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size();
}

class OctreeData {
 public:
  explicit OctreeData(const std::string& bytes) : bytes_(bytes) {}

  // The number of nodes of the tree; empty `problem` when the bytes hold exactly one tree.
  std::size_t count(std::string& problem) {
    nodes_ = 1;  // the root
    if (!node(0)) {
      problem = too_deep_ ? "corrupted octree data (deeper than 16 levels)"
                          : "truncated or corrupted octree data";
    } else if (at_ != bytes_.size()) {
      problem = "corrupted octree data (" + std::to_string(bytes_.size() - at_) +
                " bytes after the tree)";
    }
    return nodes_;
  }

 private:
  static constexpr int kDepth = 16;  // OcTree's fixed depth: nodes at depth 16 are leaves

  bool node(int depth) {
    if (at_ + 2 > bytes_.size()) return false;
    const auto low = static_cast<unsigned char>(bytes_[at_]);
    const auto high = static_cast<unsigned char>(bytes_[at_ + 1]);
    at_ += 2;
    const unsigned bits = low | (static_cast<unsigned>(high) << 8);
    int inner = 0;
    for (int child = 0; child < 8; ++child) {
      const unsigned code = (bits >> (2 * child)) & 3u;
      if (code != 0) ++nodes_;
      if (code == 3) ++inner;
    }
    if (inner > 0 && depth + 1 >= kDepth) {
      too_deep_ = true;
      return false;
    }
    for (int i = 0; i < inner; ++i) {
      if (!node(depth + 1)) return false;
    }
    return true;
  }

  const std::string& bytes_;
  std::size_t at_ = 0;
  std::size_t nodes_ = 0;
  bool too_deep_ = false;
};

}  // namespace

std::unique_ptr<octomap::OcTree> read_octree(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw FileError(file.string() + ": no such file");
  geometry::check_file_size(file, geometry::kMaxDataFileBytes, "octree file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FileError(file.string() + ": cannot open for reading");
  const std::string source = file.string();
  auto bad = [&](std::size_t line, const std::string& problem) {
    throw InputError(source + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                     problem);
  };
  // The header, parsed here (rather than by OcTree::readBinary) to name the problem.
  std::string line;
  std::size_t number = 0;
  if (!std::getline(in, line) || line.rfind("# Octomap OcTree binary file", 0) != 0) {
    bad(0,
        "not a readable OctoMap binary octree (.bt): no '# Octomap OcTree binary file' on the "
        "first line");
  }
  ++number;
  double resolution = 0.0;
  long long size = -1;
  bool has_id = false, data = false;
  while (!data && std::getline(in, line)) {
    ++number;
    std::istringstream words(line);
    std::string key, value, rest;
    if (!(words >> key) || key[0] == '#') continue;
    if (key == "data") {
      data = true;
      break;
    }
    if (!(words >> value) || (words >> rest))
      bad(number, "'" + key.substr(0, 40) + "' needs one value");
    if (key == "id") {
      if (value != "OcTree") bad(number, "octree type '" + value.substr(0, 40) + "' is not OcTree");
      has_id = true;
    } else if (key == "size") {
      if (!whole_text(value, size) || size < 0)
        bad(number, "size '" + value.substr(0, 40) + "' is not a node count");
    } else if (key == "res") {
      if (!whole_text(value, resolution) || !std::isfinite(resolution) || !(resolution > 0.0) ||
          resolution > 1000.0) {
        bad(number, "resolution '" + value.substr(0, 40) + "' is not a number in (0, 1000] m");
      }
    } else {
      bad(number, "unknown header entry '" + key.substr(0, 40) + "'");
    }
    if (number > 64) break;
  }
  if (!data || !has_id || size < 0 || resolution == 0.0) {
    bad(0, "not a readable OctoMap binary octree (.bt): the header needs id, size, res and data");
  }
  if (size == 0) bad(0, "the octree is empty");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw FileError(source + ": read error");
  std::string problem;
  const std::size_t nodes = OctreeData(bytes).count(problem);
  if (!problem.empty()) bad(0, problem);
  if (nodes != static_cast<std::size_t>(size)) {
    bad(0, "corrupted octree data (" + std::to_string(nodes) + " nodes, the header says " +
               std::to_string(size) + ")");
  }
  auto tree = std::make_unique<octomap::OcTree>(resolution);
  std::istringstream stream(bytes);
  without_stderr([&] { tree->readBinaryData(stream); });
  if (!stream || tree->size() != nodes) bad(0, "truncated or corrupted octree data");
  return tree;
}

std::function<bool(const fs::path&, bool)> scene_folder_entries(const fs::path& dir) {
  // What the folder's scene.yaml says it holds, when it is one that sightline wrote.
  std::string listed;
  std::error_code ec;
  if (fs::is_regular_file(dir / "scene.yaml", ec) &&
      fs::file_size(dir / "scene.yaml", ec) <= (1u << 24)) {
    std::ifstream in(dir / "scene.yaml", std::ios::binary);
    listed.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (listed.rfind(std::string("format: ") + kFormat + "\n", 0) != 0 &&
        listed.rfind(std::string("format: ") + kFormat2 + "\n", 0) != 0)
      listed.clear();
  }
  return [listed](const fs::path& relative, bool folder) {
    if (listed.empty()) return false;  // no scene.yaml of ours: nothing in it is ours
    if (folder) return relative == "meshes";
    if (relative == "scene.yaml") return true;
    if (relative == "distance_field.sldf") return true;  // the checker's cache (field_cache.hpp)
    if (relative == "octree.bt") return listed.find("\noctree: octree.bt\n") != std::string::npos;
    if (relative == "points.pcd") return listed.find("\npoints: points.pcd\n") != std::string::npos;
    return relative.parent_path() == "meshes" && relative.extension() == ".ply" &&
           listed.find("mesh: " + relative.generic_string() + "\n") != std::string::npos;
  };
}

void stage_scene_folder(OutputTransaction& outputs, const fs::path& dir, const SceneFolder& scene,
                        const octomap::OcTree* octree) {
  std::set<std::string> seen;
  for (const auto* list : {&scene.occluders, &scene.obstacles}) {
    for (const auto& o : *list) {
      if (const std::string problem = id_problem(o.id); !problem.empty())
        throw InputError(dir.string() + ": " + problem);
      if (!seen.insert(o.id).second)
        throw InputError(dir.string() + ": duplicate object id '" + o.id + "'");
    }
  }
  check_replaceable_folder(dir, "scene folder", scene_folder_entries(dir));
  const fs::path tmp = outputs.stage_folder(dir);
  std::error_code ec;
  fs::create_directory(tmp / "meshes", ec);
  if (ec) throw FileError(dir.string() + ": cannot create a folder beside it: " + ec.message());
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
  if (!scene.reference_points_W.empty()) {
    perception::Scan points;
    points.points_W = scene.reference_points_W;
    perception::save_pcd(tmp / "points.pcd", points, perception::PcdFormat::binary_compressed);
  }
  const std::string text = yaml_text(scene, has_octree);
  std::ofstream out(tmp / "scene.yaml", std::ios::binary);
  out << text;
  out.flush();
  if (!out) throw FileError(dir.string() + ": cannot write scene.yaml");
}

void write_scene_folder(const fs::path& dir, const SceneFolder& scene,
                        const octomap::OcTree* octree) {
  OutputTransaction outputs;
  stage_scene_folder(outputs, dir, scene, octree);
  outputs.commit();
}

}  // namespace sightline::apps
