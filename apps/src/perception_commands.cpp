// `sightline scene build`, `scene update` and `scan simulate`: scans to scene folders, scene
// updates with a change list, and simulated depth scans.
#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>

#include "option_checks.hpp"
#include "perception_cli.hpp"
#include "progress.hpp"
#include "sightline/apps/interrupt.hpp"
#include "sightline/apps/scene_folder.hpp"
#include "sightline/apps/text_input.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/perception/scene_build.hpp"
#include "sightline/perception/scene_change.hpp"
#include "sightline/perception/simulator.hpp"
#include "yaml_reader.hpp"

namespace sightline::apps {
namespace {

namespace fs = std::filesystem;
using perception::SceneBuildOptions;

constexpr double kMaxScanPixels = 1e8;  // POINTS a PCD file may hold (pcd_io.cpp)

nlohmann::json to_json(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// ---- build options from YAML ----------------------------------------------------------------

struct BuildConfig {
  SceneBuildOptions options;
  std::vector<std::string> scans;  // FILE[@POSE], relative to the config file's folder
  std::vector<Eigen::Vector3d> targets;
};

class ConfigReader : public internal::YamlReader {
 public:
  using YamlReader::YamlReader;
  explicit ConfigReader(YamlReader reader) : YamlReader(std::move(reader)) {}

  BuildConfig read(const YAML::Node& root) const {
    BuildConfig c;
    SceneBuildOptions& o = c.options;
    allow_only(root, "",
               {"scans", "targets", "crop", "voxel", "outliers", "planes", "clusters", "method",
                "methods", "thin_ratio", "max_slab_thickness", "min_slab_thickness",
                "slab_cell_factor", "octree", "non_occluding", "self_filter", "id_prefix"});
    if (const auto n = child(root, "scans", "scans", false)) {
      for (const auto& [item, field] : items(n, "scans")) {
        const std::string text = this->text(item, field);
        perception::ScanArgument arg;
        try {
          arg = perception::parse_scan_argument(text);
        } catch (const InputError& e) {
          fail(field, without_prefix(e.what(), "--scan "), &item);
        }
        const fs::path file = arg.file.is_absolute() ? arg.file : path().parent_path() / arg.file;
        c.scans.push_back(file.string() +
                          (arg.X_WS ? text.substr(text.rfind('@')) : std::string()));
      }
    }
    if (const auto n = child(root, "targets", "targets", false)) {
      for (const auto& [item, field] : items(n, "targets"))
        c.targets.push_back(triple(item, field));
    }
    if (const auto n = child(root, "crop", "crop", false)) o.crop = box(n, "crop");
    optional(root, "", "voxel", o.voxel, &YamlReader::positive);
    if (const auto n = child(root, "outliers", "outliers", false)) {
      allow_only(n, "outliers", {"mean_k", "stddev"});
      if (const auto e = child(n, "mean_k", "outliers.mean_k", false)) {
        o.outlier_mean_k = static_cast<int>(integer(e, "outliers.mean_k", 0, 100'000));
      }
      optional(n, "outliers", "stddev", o.outlier_stddev, &YamlReader::positive);
    }
    if (const auto n = child(root, "planes", "planes", false)) {
      allow_only(n, "planes", {"enabled", "distance", "min_inliers", "min_area", "max"});
      optional(n, "planes", "enabled", o.remove_planes, &YamlReader::boolean);
      optional(n, "planes", "distance", o.plane_distance, &YamlReader::positive);
      if (const auto e = child(n, "min_inliers", "planes.min_inliers", false)) {
        o.plane_min_inliers = count(e, "planes.min_inliers", 0);
      }
      optional(n, "planes", "min_area", o.plane_min_area, &YamlReader::non_negative);
      if (const auto e = child(n, "max", "planes.max", false))
        o.max_planes = count(e, "planes.max", 0);
    }
    if (const auto n = child(root, "clusters", "clusters", false)) {
      allow_only(n, "clusters", {"tolerance", "min_size", "max_size"});
      optional(n, "clusters", "tolerance", o.cluster_tolerance, &YamlReader::positive);
      if (const auto e = child(n, "min_size", "clusters.min_size", false))
        o.min_cluster_size = count(e, "clusters.min_size", 1);
      if (const auto e = child(n, "max_size", "clusters.max_size", false))
        o.max_cluster_size = count(e, "clusters.max_size", 1);
      if (o.max_cluster_size < o.min_cluster_size)
        fail("clusters.max_size", "must be at least clusters.min_size", &n);
    }
    if (const auto n = child(root, "method", "method", false)) o.method = method(n, "method");
    if (const auto n = child(root, "methods", "methods", false)) {
      for (const auto& [item, field] : items(n, "methods")) {
        allow_only(item, field, {"index", "region", "method"});
        const auto m = method(child(item, "method", field + ".method", true), field + ".method");
        const auto index = child(item, "index", field + ".index", false);
        const auto region = child(item, "region", field + ".region", false);
        if (!index && !region) fail(field, "needs index or region", &item);
        if (index) o.method_by_index.emplace_back(count(index, field + ".index", 0), m);
        if (region) o.method_by_region.push_back({box(region, field + ".region"), m});
      }
    }
    optional(root, "", "thin_ratio", o.thin_ratio, &YamlReader::positive);
    optional(root, "", "max_slab_thickness", o.max_slab_thickness, &YamlReader::positive);
    optional(root, "", "min_slab_thickness", o.min_slab_thickness, &YamlReader::positive);
    if (const auto n = child(root, "slab_cell_factor", "slab_cell_factor", false)) {
      o.slab_cell_factor = number(n, "slab_cell_factor");
      if (o.slab_cell_factor < 1.0) fail("slab_cell_factor", "must be at least 1", &n);
    }
    if (const auto n = child(root, "octree", "octree", false)) {
      allow_only(n, "octree", {"resolution", "max_range"});
      if (const auto e = child(n, "resolution", "octree.resolution", false)) {
        // OctoMap addresses 2^16 cells an axis: finer cells leave the scans' rays outside the tree.
        o.octree_resolution = number(e, "octree.resolution");
        if (!(o.octree_resolution >= 0.001 && o.octree_resolution <= 10.0)) {
          fail("octree.resolution", "must be between 0.001 and 10 m", &e);
        }
      }
      optional(n, "octree", "max_range", o.octree_max_range, &YamlReader::number);
    }
    if (const auto n = child(root, "non_occluding", "non_occluding", false)) {
      for (const auto& [item, field] : items(n, "non_occluding"))
        o.non_occluding.push_back(box(item, field));
    }
    if (const auto n = child(root, "self_filter", "self_filter", false)) {
      allow_only(n, "self_filter", {"boxes", "spheres"});
      if (const auto boxes = child(n, "boxes", "self_filter.boxes", false)) {
        for (const auto& [item, field] : items(boxes, "self_filter.boxes"))
          o.drop_boxes.push_back(box(item, field));
      }
      if (const auto spheres = child(n, "spheres", "self_filter.spheres", false)) {
        for (const auto& [item, field] : items(spheres, "self_filter.spheres")) {
          allow_only(item, field, {"centre", "radius"});
          o.drop_spheres.push_back(
              {triple(child(item, "centre", field + ".centre", true), field + ".centre"),
               positive(child(item, "radius", field + ".radius", true), field + ".radius")});
        }
      }
    }
    if (const auto n = child(root, "id_prefix", "id_prefix", false)) {
      o.id_prefix = text(n, "id_prefix");
      if (o.id_prefix.find_first_of("/\\") != std::string::npos)
        fail("id_prefix", "must not hold / or \\", &n);
    }
    return c;
  }

 private:
  // A perception message without the option name it starts with (the field names it here).
  static std::string without_prefix(const std::string& message, const std::string& prefix) {
    const auto colon = message.find(": ");
    if (message.rfind(prefix, 0) != 0 || colon == std::string::npos) return message;
    return message.substr(colon + 2);
  }

  std::size_t count(const YAML::Node& node, const std::string& field, long long minimum) const {
    return static_cast<std::size_t>(
        integer(node, field, minimum, std::numeric_limits<long long>::max()));
  }

  perception::ReconstructionMethod method(const YAML::Node& node, const std::string& field) const {
    const std::string name = text(node, field);
    try {
      return perception::parse_reconstruction_method(name, field);
    } catch (const InputError& e) {
      fail(field, without_prefix(e.what(), field), &node);
    }
  }

  perception::Box box(const YAML::Node& node, const std::string& field) const {
    allow_only(node, field, {"min", "max"});
    perception::Box b{triple(child(node, "min", field + ".min", true), field + ".min"),
                      triple(child(node, "max", field + ".max", true), field + ".max")};
    if (!(b.min_W.array() < b.max_W.array()).all())
      fail(field, "needs min < max in x, y and z", &node);
    return b;
  }
};

BuildConfig read_config(const fs::path& file) {
  const ConfigReader reader(file);
  return reader.read(reader.load("build options file"));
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
    throw_if_interrupted();
    scans.push_back(perception::load_pcd(arg.file, arg.X_WS));
  }
  return scans;
}

perception::BuildProgress progress_printer(std::ostream& diagnostics, bool enabled) {
  if (!enabled) return {};
  return [line = internal::ProgressLine(diagnostics)](
             std::string_view stage, double fraction) mutable { line.update(stage, fraction); };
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

// Refuses, before any work, outputs that would overwrite an input or a folder that is not a
// scene folder sightline wrote.
void check_outputs(const std::vector<perception::Scan>& scans, std::vector<fs::path> inputs,
                   const fs::path& scene_out, const std::vector<fs::path>& files_out) {
  for (const auto& s : scans) inputs.push_back(s.source);
  std::vector<fs::path> outputs = files_out;
  outputs.push_back(scene_out);
  check_outputs_distinct(inputs, outputs);
  for (const auto& f : files_out) check_file_output(f);
  check_replaceable_folder(scene_out, "scene folder", scene_folder_entries(scene_out));
}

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
  check_outputs(prepared.scans, {args.config.value_or(fs::path())}, args.out, {});
  auto& options = prepared.config.options;
  options.cancelled = interrupted;
  const auto built =
      perception::build_scene(prepared.scans, options, progress_printer(diagnostics, progress));
  throw_if_interrupted();  // before the folder is replaced
  write_scene_folder(args.out, to_folder(built, prepared.scans, options, prepared.config.targets),
                     built.octree.get());
  if (args.json) {
    auto j = report_json(built);
    j["scene"] = args.out.string();
    out << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  } else {
    print_report(out, built, options.octree_resolution);
    out << "wrote " << args.out.string() << '\n';
  }
  return 0;
}

int run_scene_update(const SceneUpdateArguments& args, std::ostream& out, std::ostream& diagnostics,
                     bool progress) {
  const SceneFolder old = read_scene_folder(args.scene);
  const std::unique_ptr<octomap::OcTree> before =
      old.octree.empty() ? nullptr : read_octree(old.octree);
  BuildConfig config;
  if (args.config) {
    config = read_config(*args.config);
  } else if (const auto it = old.provenance.parameters.find("build_options");
             it != old.provenance.parameters.end()) {
    const ConfigReader reader(internal::YamlReader::embedded(
        args.scene / "scene.yaml", "provenance.parameters.build_options"));
    config = reader.read(reader.parse(it->second, "build options"));
    config.scans.clear();
  }
  std::vector<std::string> scan_args = config.scans;
  scan_args.insert(scan_args.end(), args.scans.begin(), args.scans.end());
  if (scan_args.empty()) throw InputError("no new scan given (--scan FILE[@POSE])");
  const auto scans = load_scans(scan_args);
  // In place (no -o) replaces the scene folder read above; --changes must lie outside both.
  const fs::path out_dir = args.out.value_or(args.scene);
  check_outputs(scans, {args.config.value_or(fs::path())}, out_dir,
                {args.changes.value_or(fs::path())});
  if (args.changes) check_outputs_distinct({args.scene}, {*args.changes});
  config.options.cancelled = interrupted;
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
  if (before) perception::compare_octrees(*before, *built.octree, {}, change);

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

  // The change list and the scene folder are committed together: a failure leaves neither.
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "format" << YAML::Value << "sightline-changes 1";
  e << YAML::Key << "scene" << YAML::Value << fs::absolute(out_dir).string();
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
  OutputTransaction outputs;
  if (args.changes) outputs.write(*args.changes, [&](std::ostream& s) { s << changes_text; });
  stage_scene_folder(outputs, out_dir, updated, built.octree.get());
  throw_if_interrupted();  // before the folder is replaced
  outputs.commit();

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
               .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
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
    out << "wrote " << out_dir.string() << (args.changes ? " and " + args.changes->string() : "")
        << '\n';
  }
  return 0;
}

int run_scan_simulate(const ScanSimulateArguments& args, std::ostream& out,
                      std::ostream& /*diagnostics*/) {
  if (args.out.empty()) throw InputError("no output file given (-o FILE.pcd)");
  check_outputs_distinct(args.scene, {args.out});
  check_file_output(args.out);
  // PCL throws an untyped exception for a file it cannot create; name the problem first.
  if (const fs::path folder = args.out.parent_path(); !folder.empty()) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
      throw FileError(args.out.string() + ": cannot open for writing (no folder " +
                      folder.string() + ")");
  }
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
  // The simulator's and the PCD reader's limit, checked here to name the option.
  if (k[4] * k[5] > kMaxScanPixels) {
    throw InputError("--intrinsics: WIDTH * HEIGHT = " + std::to_string(std::llround(k[4])) +
                     " * " + std::to_string(std::llround(k[5])) + " is above the limit of " +
                     "100000000 pixels");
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
  // A scan without a return is no use, and load_pcd refuses it.
  if (scan.finite_points() == 0) {
    throw InputError("--camera '" + args.camera +
                     "': no ray of the camera hits the scene; nothing written");
  }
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
               .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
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
      ->check(internal::kNonNegative);
  simulate_
      ->add_option("--noise-quadratic", simulate_args_.noise_quadratic,
                   "Extra sigma per depth^2 [1/m]")
      ->check(internal::kNonNegative);
  simulate_->add_option("--dropout", simulate_args_.dropout, "Probability of a missing return")
      ->check(internal::kProbability);
  simulate_->add_option("--seed", simulate_args_.seed, "Random seed")
      ->check(internal::whole_number(0, internal::kMaxSeed))
      ->capture_default_str();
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
