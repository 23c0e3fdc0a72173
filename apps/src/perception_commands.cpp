// `sightline scene build`, `scene update` and `scan simulate`: scans to scene folders, scene
// updates with a change list, and simulated depth scans.
#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>

#include "perception_cli.hpp"
#include "sightline/apps/scene_folder.hpp"
#include "sightline/apps/text_input.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/perception/scene_build.hpp"
#include "sightline/perception/scene_change.hpp"
#include "sightline/perception/simulator.hpp"

namespace sightline::apps {
namespace {

namespace fs = std::filesystem;
using perception::SceneBuildOptions;

nlohmann::json to_json(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// ---- build options from YAML ----------------------------------------------------------------

std::string at(const std::string& source, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return source + (m.line >= 0 ? ":" + std::to_string(m.line + 1) : std::string()) + ": ";
}

template <typename T>
T get(const std::string& source, const YAML::Node& node, const std::string& field) {
  if (!node.IsScalar()) throw InputError(at(source, node) + "'" + field + "' must be a scalar");
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(at(source, node) + "'" + field + "' has the wrong type ('" + node.Scalar() +
                     "')");
  }
}

double positive(const std::string& source, const YAML::Node& node, const std::string& field) {
  const auto v = get<double>(source, node, field);
  if (!(v > 0.0) || !std::isfinite(v))
    throw InputError(at(source, node) + "'" + field + "' must be positive");
  return v;
}

Eigen::Vector3d vec3(const std::string& source, const YAML::Node& node, const std::string& field) {
  if (!node.IsSequence() || node.size() != 3)
    throw InputError(at(source, node) + "'" + field + "' must be [x, y, z]");
  Eigen::Vector3d p;
  for (std::size_t k = 0; k < 3; ++k)
    p[static_cast<Eigen::Index>(k)] = get<double>(source, node[k], field);
  if (!p.allFinite()) throw InputError(at(source, node) + "'" + field + "' is not finite");
  return p;
}

perception::Box box(const std::string& source, const YAML::Node& node, const std::string& field) {
  if (!node.IsMap() || !node["min"] || !node["max"])
    throw InputError(at(source, node) + "'" + field + "' needs min and max");
  perception::Box b{vec3(source, node["min"], field + ".min"),
                    vec3(source, node["max"], field + ".max")};
  if (!(b.min_W.array() < b.max_W.array()).all())
    throw InputError(at(source, node) + "'" + field + "' needs min < max");
  return b;
}

void require_keys(const std::string& source, const YAML::Node& node,
                  const std::set<std::string>& keys, const std::string& what) {
  if (!node.IsMap()) throw InputError(at(source, node) + "'" + what + "' must be a map");
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    if (!keys.contains(key))
      throw InputError(at(source, kv.first) + "unknown key '" + key + "' in " + what);
  }
}

struct BuildConfig {
  SceneBuildOptions options;
  std::vector<std::string> scans;  // FILE[@POSE], relative to the config file's folder
  std::vector<Eigen::Vector3d> targets;
};

BuildConfig parse_config(const YAML::Node& root, const std::string& source, const fs::path& base) {
  BuildConfig c;
  SceneBuildOptions& o = c.options;
  if (!root || root.IsNull()) return c;
  require_keys(source, root,
               {"scans", "targets", "crop", "voxel", "outliers", "planes", "clusters", "method",
                "methods", "thin_ratio", "max_slab_thickness", "min_slab_thickness",
                "slab_cell_factor", "octree", "non_occluding", "self_filter", "id_prefix"},
               "the build configuration");
  if (const auto n = root["scans"]) {
    for (const auto& s : n) {
      const auto text = get<std::string>(source, s, "scans");
      const auto arg = perception::parse_scan_argument(text);
      const fs::path file = arg.file.is_absolute() ? arg.file : base / arg.file;
      const auto at_pos = text.rfind('@');
      c.scans.push_back(file.string() + (arg.X_WS ? text.substr(at_pos) : std::string()));
    }
  }
  if (const auto n = root["targets"]) {
    for (const auto& t : n) c.targets.push_back(vec3(source, t, "targets"));
  }
  if (const auto n = root["crop"]) o.crop = box(source, n, "crop");
  if (const auto n = root["voxel"]) o.voxel = positive(source, n, "voxel");
  if (const auto n = root["outliers"]) {
    require_keys(source, n, {"mean_k", "stddev"}, "outliers");
    if (n["mean_k"]) o.outlier_mean_k = get<int>(source, n["mean_k"], "outliers.mean_k");
    if (n["stddev"]) o.outlier_stddev = positive(source, n["stddev"], "outliers.stddev");
  }
  if (const auto n = root["planes"]) {
    require_keys(source, n, {"enabled", "distance", "min_inliers", "min_area", "max"}, "planes");
    if (n["enabled"]) o.remove_planes = get<bool>(source, n["enabled"], "planes.enabled");
    if (n["distance"]) o.plane_distance = positive(source, n["distance"], "planes.distance");
    if (n["min_inliers"])
      o.plane_min_inliers = get<std::size_t>(source, n["min_inliers"], "planes.min_inliers");
    if (n["min_area"]) o.plane_min_area = get<double>(source, n["min_area"], "planes.min_area");
    if (n["max"]) o.max_planes = get<std::size_t>(source, n["max"], "planes.max");
  }
  if (const auto n = root["clusters"]) {
    require_keys(source, n, {"tolerance", "min_size", "max_size"}, "clusters");
    if (n["tolerance"])
      o.cluster_tolerance = positive(source, n["tolerance"], "clusters.tolerance");
    if (n["min_size"])
      o.min_cluster_size = get<std::size_t>(source, n["min_size"], "clusters.min_size");
    if (n["max_size"])
      o.max_cluster_size = get<std::size_t>(source, n["max_size"], "clusters.max_size");
  }
  if (const auto n = root["method"])
    o.method = perception::parse_reconstruction_method(get<std::string>(source, n, "method"),
                                                       at(source, n) + "method");
  if (const auto n = root["methods"]) {
    for (const auto& m : n) {
      require_keys(source, m, {"index", "region", "method"}, "methods");
      if (!m["method"]) throw InputError(at(source, m) + "each of 'methods' needs 'method'");
      const auto method = perception::parse_reconstruction_method(
          get<std::string>(source, m["method"], "method"), at(source, m["method"]) + "method");
      if (m["index"])
        o.method_by_index.emplace_back(get<std::size_t>(source, m["index"], "methods.index"),
                                       method);
      if (m["region"])
        o.method_by_region.push_back({box(source, m["region"], "methods.region"), method});
    }
  }
  if (const auto n = root["thin_ratio"]) o.thin_ratio = positive(source, n, "thin_ratio");
  if (const auto n = root["max_slab_thickness"])
    o.max_slab_thickness = positive(source, n, "max_slab_thickness");
  if (const auto n = root["min_slab_thickness"])
    o.min_slab_thickness = positive(source, n, "min_slab_thickness");
  if (const auto n = root["slab_cell_factor"])
    o.slab_cell_factor = positive(source, n, "slab_cell_factor");
  if (const auto n = root["octree"]) {
    require_keys(source, n, {"resolution", "max_range"}, "octree");
    if (n["resolution"])
      o.octree_resolution = positive(source, n["resolution"], "octree.resolution");
    if (n["max_range"])
      o.octree_max_range = get<double>(source, n["max_range"], "octree.max_range");
  }
  if (const auto n = root["non_occluding"]) {
    for (const auto& b : n) o.non_occluding.push_back(box(source, b, "non_occluding"));
  }
  if (const auto n = root["self_filter"]) {
    require_keys(source, n, {"boxes", "spheres"}, "self_filter");
    for (const auto& b : n["boxes"]) o.drop_boxes.push_back(box(source, b, "self_filter.boxes"));
    for (const auto& s : n["spheres"]) {
      require_keys(source, s, {"centre", "radius"}, "self_filter.spheres");
      o.drop_spheres.push_back(
          {vec3(source, s["centre"], "centre"), positive(source, s["radius"], "radius")});
    }
  }
  if (const auto n = root["id_prefix"]) o.id_prefix = get<std::string>(source, n, "id_prefix");
  return c;
}

BuildConfig read_config(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw FileError(file.string() + ": no such file");
  try {
    return parse_config(YAML::LoadFile(file.string()), file.string(), file.parent_path());
  } catch (const YAML::ParserException& e) {
    throw InputError(file.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

// The options as the YAML text parse_config reads back (stored in the scene's provenance, so
// that `scene update` rebuilds with the same parameters). Callbacks cannot be stored.
std::string options_yaml(const SceneBuildOptions& o) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::Flow << YAML::BeginMap;
  auto v3 = [&](const Eigen::Vector3d& p) {
    e << YAML::Flow << YAML::BeginSeq << p.x() << p.y() << p.z() << YAML::EndSeq;
  };
  auto bx = [&](const perception::Box& b) {
    e << YAML::BeginMap << YAML::Key << "min" << YAML::Value;
    v3(b.min_W);
    e << YAML::Key << "max" << YAML::Value;
    v3(b.max_W);
    e << YAML::EndMap;
  };
  if (o.crop) {
    e << YAML::Key << "crop" << YAML::Value;
    bx(*o.crop);
  }
  e << YAML::Key << "voxel" << YAML::Value << o.voxel;
  e << YAML::Key << "outliers" << YAML::Value << YAML::BeginMap << YAML::Key << "mean_k"
    << YAML::Value << o.outlier_mean_k << YAML::Key << "stddev" << YAML::Value << o.outlier_stddev
    << YAML::EndMap;
  e << YAML::Key << "planes" << YAML::Value << YAML::BeginMap << YAML::Key << "enabled"
    << YAML::Value << o.remove_planes << YAML::Key << "distance" << YAML::Value << o.plane_distance
    << YAML::Key << "min_inliers" << YAML::Value << o.plane_min_inliers << YAML::Key << "min_area"
    << YAML::Value << o.plane_min_area << YAML::Key << "max" << YAML::Value << o.max_planes
    << YAML::EndMap;
  e << YAML::Key << "clusters" << YAML::Value << YAML::BeginMap << YAML::Key << "tolerance"
    << YAML::Value << o.cluster_tolerance << YAML::Key << "min_size" << YAML::Value
    << o.min_cluster_size << YAML::Key << "max_size" << YAML::Value << o.max_cluster_size
    << YAML::EndMap;
  e << YAML::Key << "method" << YAML::Value << perception::to_string(o.method);
  e << YAML::Key << "methods" << YAML::Value << YAML::BeginSeq;
  for (const auto& [i, m] : o.method_by_index) {
    e << YAML::BeginMap << YAML::Key << "index" << YAML::Value << i << YAML::Key << "method"
      << YAML::Value << perception::to_string(m) << YAML::EndMap;
  }
  for (const auto& r : o.method_by_region) {
    e << YAML::BeginMap << YAML::Key << "region" << YAML::Value;
    bx(r.region);
    e << YAML::Key << "method" << YAML::Value << perception::to_string(r.method) << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "thin_ratio" << YAML::Value << o.thin_ratio << YAML::Key << "max_slab_thickness"
    << YAML::Value << o.max_slab_thickness << YAML::Key << "min_slab_thickness" << YAML::Value
    << o.min_slab_thickness << YAML::Key << "slab_cell_factor" << YAML::Value << o.slab_cell_factor;
  e << YAML::Key << "octree" << YAML::Value << YAML::BeginMap << YAML::Key << "resolution"
    << YAML::Value << o.octree_resolution << YAML::Key << "max_range" << YAML::Value
    << o.octree_max_range << YAML::EndMap;
  e << YAML::Key << "non_occluding" << YAML::Value << YAML::BeginSeq;
  for (const auto& b : o.non_occluding) bx(b);
  e << YAML::EndSeq;
  e << YAML::Key << "self_filter" << YAML::Value << YAML::BeginMap << YAML::Key << "boxes"
    << YAML::Value << YAML::BeginSeq;
  for (const auto& b : o.drop_boxes) bx(b);
  e << YAML::EndSeq << YAML::Key << "spheres" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : o.drop_spheres) {
    e << YAML::BeginMap << YAML::Key << "centre" << YAML::Value;
    v3(s.centre_W);
    e << YAML::Key << "radius" << YAML::Value << s.radius << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  e << YAML::Key << "id_prefix" << YAML::Value << o.id_prefix;
  e << YAML::EndMap;
  return e.c_str();
}

// ---- shared pieces ----------------------------------------------------------------------------

std::vector<perception::Scan> load_scans(const std::vector<std::string>& arguments) {
  std::vector<perception::Scan> scans;
  for (const auto& a : arguments) {
    const auto arg = perception::parse_scan_argument(a);
    scans.push_back(perception::load_pcd(arg.file, arg.X_WS));
  }
  return scans;
}

perception::BuildProgress progress_printer(std::ostream& diagnostics, bool enabled) {
  if (!enabled) return {};
  return [&diagnostics](std::string_view stage, double fraction) {
    diagnostics << "\r" << std::setw(3) << static_cast<int>(std::lround(100.0 * fraction)) << "% "
                << stage << "                " << std::flush;
    if (fraction >= 1.0) diagnostics << '\n';
  };
}

SceneFolder to_folder(const perception::BuiltScene& built,
                      const std::vector<perception::Scan>& scans, const SceneBuildOptions& options,
                      const std::vector<Eigen::Vector3d>& targets) {
  SceneFolder folder;
  for (const auto& o : built.objects) {
    (o.occludes ? folder.occluders : folder.obstacles).push_back(o.occluder);
    folder.provenance.methods[o.occluder.id] = o.method;
  }
  folder.targets_W = targets;
  for (const auto& s : scans) folder.provenance.scans.push_back({fs::absolute(s.source), s.X_WS});
  folder.provenance.parameters["build_options"] = options_yaml(options);
  folder.provenance.parameters["created_by"] = "sightline scene build";
  return folder;
}

nlohmann::json report_json(const perception::BuiltScene& built) {
  const auto& r = built.report;
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& s : r.stages) stages[s.name] = s.seconds;
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : built.objects) {
    objects.push_back({{"id", o.occluder.id},
                       {"method", o.method},
                       {"occludes", o.occludes},
                       {"points", o.points},
                       {"triangles", o.occluder.mesh.triangles.size()},
                       {"centroid", to_json(o.centroid_W)}});
  }
  return {{"scans", r.scans},
          {"points_in", r.points_in},
          {"points_finite", r.points_finite},
          {"points_after_crop", r.points_after_crop},
          {"points_kept", r.points_after_filter},
          {"planes", r.planes},
          {"objects", objects},
          {"triangles", r.triangles},
          {"octree",
           {{"nodes", r.octree_nodes},
            {"leafs", r.octree_leafs},
            {"occupied_leafs", r.octree_occupied_leafs}}},
          {"seconds", stages}};
}

void print_report(std::ostream& out, const perception::BuiltScene& built, double resolution) {
  const auto& r = built.report;
  out << "scans: " << r.scans << ", points in: " << r.points_in << ", finite: " << r.points_finite
      << ", after crop: " << r.points_after_crop
      << ", kept after filtering: " << r.points_after_filter << '\n';
  out << "objects: " << r.objects << " (" << r.planes
      << " support planes), triangles: " << r.triangles << '\n';
  for (const auto& o : built.objects) {
    out << "  " << o.occluder.id << ": " << o.method << ", "
        << (o.occludes ? "occluder" : "obstacle") << ", " << o.points << " points, "
        << o.occluder.mesh.triangles.size() << " triangles\n";
  }
  out << "octree: resolution " << resolution << " m, " << r.octree_nodes << " nodes, "
      << r.octree_leafs << " leafs (" << r.octree_occupied_leafs << " occupied)\n";
  out << "time [s]:";
  for (const auto& s : r.stages)
    out << ' ' << s.name << ' ' << std::fixed << std::setprecision(3) << s.seconds;
  out << std::defaultfloat << '\n';
}

struct PreparedBuild {
  BuildConfig config;
  std::vector<perception::Scan> scans;
};

PreparedBuild prepare(const std::vector<std::string>& scan_args,
                      const std::optional<fs::path>& config_file,
                      const std::vector<std::string>& target_args) {
  PreparedBuild p;
  if (config_file) p.config = read_config(*config_file);
  std::vector<std::string> all = p.config.scans;
  all.insert(all.end(), scan_args.begin(), scan_args.end());
  if (all.empty()) throw InputError("no scan given (--scan FILE[@POSE], or 'scans' in --config)");
  for (const auto& t : target_args) p.config.targets.push_back(parse_point(t, "--target"));
  p.scans = load_scans(all);
  return p;
}

}  // namespace

int run_scene_build(const SceneBuildArguments& args, std::ostream& out, std::ostream& diagnostics,
                    bool progress) {
  if (args.out.empty()) throw InputError("no output folder given (-o SCENE_DIR)");
  auto prepared = prepare(args.scans, args.config, args.targets);
  const auto& options = prepared.config.options;
  const auto built =
      perception::build_scene(prepared.scans, options, progress_printer(diagnostics, progress));
  write_scene_folder(args.out, to_folder(built, prepared.scans, options, prepared.config.targets),
                     built.octree.get());
  if (args.json) {
    auto j = report_json(built);
    j["scene"] = args.out.string();
    out << j.dump(2) << '\n';
  } else {
    print_report(out, built, options.octree_resolution);
    out << "wrote " << args.out.string() << '\n';
  }
  return 0;
}

int run_scene_update(const SceneUpdateArguments& args, std::ostream& out, std::ostream& diagnostics,
                     bool progress) {
  const SceneFolder old = read_scene_folder(args.scene);
  BuildConfig config;
  if (args.config) {
    config = read_config(*args.config);
  } else if (const auto it = old.provenance.parameters.find("build_options");
             it != old.provenance.parameters.end()) {
    const std::string source =
        (args.scene / "scene.yaml").string() + " (provenance.parameters.build_options)";
    try {
      config = parse_config(YAML::Load(it->second), source, args.scene);
    } catch (const YAML::ParserException& e) {
      throw InputError(source + ": " + e.msg);
    }
    config.scans.clear();
  }
  std::vector<std::string> scan_args = config.scans;
  scan_args.insert(scan_args.end(), args.scans.begin(), args.scans.end());
  if (scan_args.empty()) throw InputError("no new scan given (--scan FILE[@POSE])");
  const auto scans = load_scans(scan_args);
  const auto built =
      perception::build_scene(scans, config.options, progress_printer(diagnostics, progress));

  std::vector<geometry::Occluder> fresh;
  std::vector<std::size_t> fresh_index;
  for (std::size_t k = 0; k < built.objects.size(); ++k) {
    if (!built.objects[k].occludes) continue;
    fresh.push_back(built.objects[k].occluder);
    fresh_index.push_back(k);
  }
  auto change = perception::compare_objects(old.occluders, fresh);
  if (!old.octree.empty()) {
    const auto before = read_octree(old.octree);
    perception::compare_octrees(*before, *built.octree, {}, change);
  }

  // The updated scene: unchanged objects keep mesh and id, moved ones keep the id with the new
  // mesh, added ones get fresh ids.
  SceneFolder updated = to_folder(built, scans, config.options, old.targets_W);
  updated.occluders.clear();
  updated.provenance.methods.clear();
  std::set<std::string> used;
  for (const auto& o : old.occluders) used.insert(o.id);
  for (const auto& o : updated.obstacles) used.insert(o.id);
  auto method_of = [&](std::size_t fresh_k) { return built.objects[fresh_index[fresh_k]].method; };
  for (std::size_t u = 0; u < change.unchanged.size(); ++u) {
    for (const auto& o : old.occluders) {
      if (o.id == change.unchanged[u]) updated.occluders.push_back(o);
    }
    const auto m = old.provenance.methods.find(change.unchanged[u]);
    if (m != old.provenance.methods.end())
      updated.provenance.methods[change.unchanged[u]] = m->second;
  }
  for (const auto& m : change.moved) {
    updated.occluders.push_back({m.id, fresh[m.new_index].mesh});
    updated.provenance.methods[m.id] = method_of(m.new_index);
  }
  std::vector<std::string> added_ids;
  std::size_t next = 0;
  for (const std::size_t a : change.added) {
    std::string id;
    do id = config.options.id_prefix + std::to_string(next++);
    while (used.contains(id));
    used.insert(id);
    added_ids.push_back(id);
    updated.occluders.push_back({id, fresh[a].mesh});
    updated.provenance.methods[id] = method_of(a);
  }
  for (const auto& o : built.objects) {
    if (!o.occludes) updated.provenance.methods[o.occluder.id] = o.method;
  }
  updated.provenance.parameters["created_by"] = "sightline scene update";
  updated.provenance.parameters["updated_from"] = fs::absolute(args.scene).string();

  // The change list first (atomically), then the scene: a failure leaves no partial output.
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "format" << YAML::Value << "sightline-changes 1";
  e << YAML::Key << "scene" << YAML::Value << fs::absolute(args.out.value_or(args.scene)).string();
  e << YAML::Key << "occluders" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "added" << YAML::Value << YAML::Flow << added_ids;
  e << YAML::Key << "moved" << YAML::Value << YAML::BeginSeq;
  for (const auto& m : change.moved) {
    e << YAML::BeginMap << YAML::Key << "id" << YAML::Value << m.id << YAML::Key << "displacement"
      << YAML::Value << YAML::Flow
      << std::vector<double>{m.displacement_W.x(), m.displacement_W.y(), m.displacement_W.z()}
      << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "removed" << YAML::Value << YAML::Flow << change.removed;
  e << YAML::Key << "unchanged" << YAML::Value << YAML::Flow << change.unchanged << YAML::EndMap;
  e << YAML::Key << "obstacle_regions" << YAML::Value << YAML::BeginSeq;
  for (const auto& b : change.changed_regions_W) {
    e << YAML::BeginMap << YAML::Key << "min" << YAML::Value << YAML::Flow
      << std::vector<double>{b.min().x(), b.min().y(), b.min().z()} << YAML::Key << "max"
      << YAML::Value << YAML::Flow << std::vector<double>{b.max().x(), b.max().y(), b.max().z()}
      << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  const std::string changes_text = std::string(e.c_str()) + "\n";
  write_scene_folder(args.out.value_or(args.scene), updated, built.octree.get());
  if (args.changes)
    write_file_atomically(*args.changes, [&](std::ostream& s) { s << changes_text; });

  if (args.json) {
    nlohmann::json moved = nlohmann::json::array();
    for (const auto& m : change.moved)
      moved.push_back({{"id", m.id}, {"displacement", to_json(m.displacement_W)}});
    nlohmann::json regions = nlohmann::json::array();
    for (const auto& b : change.changed_regions_W) {
      regions.push_back({{"min", to_json(b.min())}, {"max", to_json(b.max())}});
    }
    out << nlohmann::json{{"added", added_ids},          {"moved", moved},
                          {"removed", change.removed},   {"unchanged", change.unchanged},
                          {"octree_regions", regions},   {"changed_voxels", change.changed_voxels},
                          {"report", report_json(built)}}
               .dump(2)
        << '\n';
  } else {
    auto list = [&](const char* what, const std::vector<std::string>& ids) {
      out << what << ':';
      for (const auto& id : ids) out << ' ' << id;
      out << '\n';
    };
    list("added", added_ids);
    std::vector<std::string> moved_ids;
    for (const auto& m : change.moved)
      moved_ids.push_back(m.id + " (" + std::to_string(m.displacement_W.norm()) + " m)");
    list("moved", moved_ids);
    list("removed", change.removed);
    list("unchanged", change.unchanged);
    out << "octree regions changed: " << change.changed_regions_W.size() << " ("
        << change.changed_voxels << " voxels)\n";
    out << "wrote " << args.out.value_or(args.scene).string()
        << (args.changes ? " and " + args.changes->string() : "") << '\n';
  }
  return 0;
}

int run_scan_simulate(const ScanSimulateArguments& args, std::ostream& out,
                      std::ostream& /*diagnostics*/) {
  if (args.out.empty()) throw InputError("no output file given (-o FILE.pcd)");
  std::vector<geometry::TriangleMesh> scene;
  for (const auto& p : args.scene) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      const auto folder = read_scene_folder(p);
      for (const auto* list : {&folder.occluders, &folder.obstacles}) {
        for (const auto& o : *list) scene.push_back(o.mesh);
      }
    } else {
      scene.push_back(geometry::read_mesh(p).mesh);
    }
  }
  if (scene.empty()) throw InputError("no scene given (--scene MESH_OR_SCENE_DIR)");
  perception::DepthCamera camera;
  const Eigen::VectorXd k = parse_vector(args.intrinsics, "--intrinsics");
  if (k.size() != 6)
    throw InputError("--intrinsics: '" + args.intrinsics + "' needs fx,fy,cx,cy,WIDTH,HEIGHT");
  camera.fx = k[0];
  camera.fy = k[1];
  camera.cx = k[2];
  camera.cy = k[3];
  if (k[4] < 1 || k[5] < 1 || k[4] != std::floor(k[4]) || k[5] != std::floor(k[5])) {
    throw InputError("--intrinsics: WIDTH and HEIGHT must be positive integers");
  }
  camera.width = static_cast<std::size_t>(k[4]);
  camera.height = static_cast<std::size_t>(k[5]);
  if (!args.range.empty()) {
    const Eigen::VectorXd r = parse_vector(args.range, "--range");
    if (r.size() != 2) throw InputError("--range: '" + args.range + "' needs MIN,MAX");
    camera.min_range = r[0];
    camera.max_range = r[1];
  }
  camera.noise_sigma = args.noise;
  camera.noise_quadratic = args.noise_quadratic;
  camera.dropout = args.dropout;
  camera.seed = args.seed;
  const auto X_WC = perception::parse_pose(args.camera, "--camera");
  auto scan = perception::simulate_scan(scene, camera, X_WC);
  const auto format = args.format == "ascii" ? perception::PcdFormat::ascii
                      : args.format == "binary_compressed"
                          ? perception::PcdFormat::binary_compressed
                          : perception::PcdFormat::binary;
  perception::save_pcd(args.out, scan, format);
  if (args.json) {
    out << nlohmann::json{{"file", args.out.string()},
                          {"width", scan.width},
                          {"height", scan.height},
                          {"returns", scan.finite_points()}}
               .dump(2)
        << '\n';
  } else {
    out << "wrote " << args.out.string() << ": " << scan.width << " x " << scan.height << ", "
        << scan.finite_points() << " returns\n";
  }
  return 0;
}

PerceptionCommands::PerceptionCommands(CLI::App& app) {
  auto* scene =
      app.add_subcommand("scene", "Build a scene from scans, or update one after changes");
  scene->require_subcommand(1);
  build_ = scene->add_subcommand("build",
                                 "Scans (PCD) to a scene folder: occluder meshes and an octree");
  build_->add_option("--scan", build_args_.scans,
                     "Scan FILE.pcd or FILE.pcd@x,y,z,qw,qx,qy,qz; repeat for several");
  build_->add_option("--config", build_config_, "Build options (YAML; may list scans and targets)");
  build_->add_option("--target", build_args_.targets,
                     "Target X,Y,Z [m] stored in the scene; repeat for several");
  build_->add_option("-o,--out", build_args_.out, "Scene folder to write")->required();
  build_->add_flag("--json", build_args_.json, "Print the report as JSON");

  update_ = scene->add_subcommand(
      "update", "Compare new scans with a scene; write the updated scene and a change list");
  update_->add_option("scene", update_args_.scene, "Scene folder")->required();
  update_->add_option("--scan", update_args_.scans, "New scan FILE.pcd[@POSE]; repeat for several")
      ->required();
  update_->add_option("--config", update_config_,
                      "Build options (default: those the scene was built with)");
  update_->add_option("-o,--out", update_out_,
                      "Write the updated scene here (default: replace SCENE)");
  update_->add_option("--changes", update_changes_, "Write the change list here (YAML)");
  update_->add_flag("--json", update_args_.json, "Print JSON");

  auto* scan = app.add_subcommand("scan", "Depth scans");
  scan->require_subcommand(1);
  simulate_ = scan->add_subcommand("simulate",
                                   "Simulate a depth-camera scan of a mesh scene (organized PCD)");
  simulate_
      ->add_option("--scene,--mesh", simulate_args_.scene,
                   "Mesh file or scene folder; repeat for several")
      ->required();
  simulate_
      ->add_option("--camera", simulate_args_.camera,
                   "Camera pose x,y,z,qw,qx,qy,qz or x,y,z,roll,pitch,yaw (optical frame: z "
                   "forward, y down)")
      ->required();
  simulate_
      ->add_option("--intrinsics", simulate_args_.intrinsics, "fx,fy,cx,cy,WIDTH,HEIGHT [pixels]")
      ->required();
  simulate_->add_option("--range", simulate_args_.range, "MIN,MAX depth [m] (default 0.1,6)");
  simulate_->add_option("--noise", simulate_args_.noise, "Depth noise sigma [m]")
      ->check(CLI::NonNegativeNumber);
  simulate_
      ->add_option("--noise-quadratic", simulate_args_.noise_quadratic,
                   "Extra sigma per depth^2 [1/m]")
      ->check(CLI::NonNegativeNumber);
  simulate_->add_option("--dropout", simulate_args_.dropout, "Probability of a missing return")
      ->check(CLI::Range(0.0, 1.0));
  simulate_->add_option("--seed", simulate_args_.seed, "Random seed")->capture_default_str();
  simulate_->add_option("--format", simulate_args_.format, "ascii, binary or binary_compressed")
      ->check(CLI::IsMember({"ascii", "binary", "binary_compressed"}))
      ->capture_default_str();
  simulate_->add_option("-o,--out", simulate_args_.out, "PCD file to write")->required();
  simulate_->add_flag("--json", simulate_args_.json, "Print JSON");
}

std::optional<int> PerceptionCommands::run(std::ostream& out, std::ostream& diagnostics,
                                           bool progress) {
  if (*build_) {
    auto args = build_args_;
    if (!build_config_.empty()) args.config = build_config_;
    return run_scene_build(args, out, diagnostics, progress);
  }
  if (*update_) {
    auto args = update_args_;
    if (!update_config_.empty()) args.config = update_config_;
    if (!update_out_.empty()) args.out = update_out_;
    if (!update_changes_.empty()) args.changes = update_changes_;
    return run_scene_update(args, out, diagnostics, progress);
  }
  if (*simulate_) return run_scan_simulate(simulate_args_, out, diagnostics);
  return std::nullopt;
}

}  // namespace sightline::apps
