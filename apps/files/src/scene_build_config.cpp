// The scene build options file (YAML), read and written.

#include "sightline/files/scene_build_config.hpp"

#include <yaml-cpp/yaml.h>

#include "sightline/geometry/error.hpp"
#include "yaml_reader.hpp"

namespace sightline::apps {
namespace {

namespace fs = std::filesystem;
using perception::SceneBuildOptions;

// ---- reading ----------------------------------------------------------------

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

}  // namespace

BuildConfig read_build_config(const fs::path& file) {
  const ConfigReader reader(file);
  return reader.read(reader.load("build options file"));
}

// The options as the YAML text parse_config reads back (stored in the scene's provenance, so
// that `scene update` rebuilds with the same parameters). Callbacks cannot be stored.
std::string build_options_yaml(const SceneBuildOptions& o) {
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

BuildConfig read_embedded_build_config(const std::string& text, const fs::path& file,
                                       const std::string& field) {
  const ConfigReader reader(internal::YamlReader::embedded(file, field));
  return reader.read(reader.parse(text, "build options"));
}

}  // namespace sightline::apps
