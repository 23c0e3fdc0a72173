#pragma once
// Internal: perception::SceneBuildOptions as YAML, its one definition (read by the build options
// file, a scene's stored options and an experiment's perception section; written to a scene's
// provenance). See yaml_archive.hpp.

#include <string>
#include <vector>

#include "sightline/geometry/error.hpp"
#include "sightline/perception/scene_build.hpp"
#include "yaml_archive.hpp"

namespace sightline::apps::internal {

// A perception message without the option name it starts with (the field names it here).
inline std::string without_prefix(const std::string& message, const std::string& prefix) {
  const auto colon = message.find(": ");
  if (message.rfind(prefix, 0) != 0 || colon == std::string::npos) return message;
  return message.substr(colon + 2);
}

template <>
struct Codec<perception::ReconstructionMethod> {
  static void read(const YamlReader& r, const YAML::Node& n, const std::string& f,
                   perception::ReconstructionMethod& v) {
    const std::string name = r.text(n, f);
    try {
      v = perception::parse_reconstruction_method(name, f);
    } catch (const InputError& e) {
      r.fail(f, without_prefix(e.what(), f), &n);
    }
  }
  static void write(YAML::Emitter& e, const WriteContext&, perception::ReconstructionMethod v) {
    e << perception::to_string(v);
  }
};

template <typename Archive>
void Serialize(Archive& a, perception::Box& b) {
  a.Visit("min", b.min_W, Required{});
  a.Visit("max", b.max_W, Required{});
  a.Check((b.min_W.array() < b.max_W.array()).all(), "", "needs min < max in x, y and z",
          Where::mapping);
}

template <typename Archive>
void Serialize(Archive& a, perception::Sphere& s) {
  a.Visit("centre", s.centre_W, Required{});
  a.Visit("radius", s.radius, Required{}, Positive{});
}

/// One entry of `methods`: an override by object index, by region, or both.
struct MethodEntry {
  std::optional<std::size_t> index;
  std::optional<perception::Box> region;
  perception::ReconstructionMethod method = perception::ReconstructionMethod::automatic;
};

template <typename Archive>
void Serialize(Archive& a, MethodEntry& m) {
  a.Visit("index", m.index);
  a.Visit("region", m.region);
  a.Visit("method", m.method, Required{});
  a.Check(m.index || m.region, "", "needs index or region", Where::mapping);
}

/// A field's one-line description: the command-line help (`scene build --help`) comes from it.
/// The YAML archives ignore it.
struct Doc {
  const char* text = "";
};

template <>
struct Codec<perception::Segmentation> {
  static void read(const YamlReader& r, const YAML::Node& n, const std::string& f,
                   perception::Segmentation& v) {
    const std::string name = r.text(n, f);
    if (name == "automatic") {  // the enum's own spelling
      v = perception::Segmentation::automatic;
      return;
    }
    const auto value = enum_value<perception::Segmentation>(name);
    if (!value)
      r.fail(f, "'" + name + "': expected " + enum_choices<perception::Segmentation>(), &n);
    v = *value;
  }
  static void write(YAML::Emitter& e, const WriteContext&, perception::Segmentation v) {
    e << enum_name(v);
  }
};

template <typename Archive>
void Serialize(Archive& a, perception::SceneBuildOptions& o) {
  const perception::SceneBuildOptions defaults;
  a.Visit(
      "crop", o.crop,
      Doc{"workspace crop box {min: [X, Y, Z], max: [X, Y, Z]} [m]; points outside are dropped"});
  a.Visit("voxel", o.voxel, Positive{}, Doc{"voxel-grid leaf size [m]; also the slab/voxel cell"});
  a.Group("outliers", [&](auto& g) {
    g.Visit("mean_k", o.outlier_mean_k, Range{0, 100'000},
            Doc{"statistical outlier removal: neighbours per point (0: off)"});
    g.Visit("stddev", o.outlier_stddev, Positive{},
            Doc{"statistical outlier removal: drop beyond mean + this many std devs"});
  });
  a.Group("planes", [&](auto& g) {
    g.Visit("enabled", o.remove_planes, Doc{"remove support planes (they become obstacles)"});
    g.Visit("distance", o.plane_distance, Positive{}, Doc{"plane inlier distance [m]"});
    g.Visit("min_inliers", o.plane_min_inliers, Doc{"points a support plane needs at least"});
    g.Visit("min_area", o.plane_min_area, NonNegative{},
            Doc{"thesis segmentation: area a support plane needs at least [m^2]"});
    g.Visit("max", o.max_planes, Doc{"thesis segmentation: support planes at most"});
    g.Visit("min_share", o.plane_min_share,
            Satisfies{[](double v) { return v > 0.0 && v <= 1.0; }, "must be in (0, 1]"},
            WrittenIf{o.plane_min_share != defaults.plane_min_share},
            Doc{"auto segmentation: share of the points a support plane holds at least"});
    g.Visit("angle_deg", o.plane_angle_deg,
            Satisfies{[](double v) { return v > 0.0 && v < 90.0; }, "must be in (0, 90)"},
            WrittenIf{o.plane_angle_deg != defaults.plane_angle_deg},
            Doc{"organized planes: normal tolerance [deg]"});
  });
  a.Group("clusters", [&](auto& g) {
    g.Visit("tolerance", o.cluster_tolerance, Positive{}, Doc{"Euclidean clustering distance [m]"});
    g.Visit("min_size", o.min_cluster_size, Range{1},
            Doc{"smaller clusters are dropped as noise [points]"});
    g.Visit("max_size", o.max_cluster_size, Range{1}, Doc{"larger clusters are dropped [points]"});
    g.Check(o.max_cluster_size >= o.min_cluster_size, "max_size",
            "must be at least clusters.min_size", Where::mapping);
  });
  // Written only when set, so that the options stored by scenes built before it stay the same.
  const bool split = o.split_planar_clusters != defaults.split_planar_clusters ||
                     o.split_plane_distance != defaults.split_plane_distance ||
                     o.split_min_fraction != defaults.split_min_fraction;
  a.Group(
      "split",
      [&](auto& g) {
        g.Visit("enabled", o.split_planar_clusters,
                Doc{"split clusters that are not thin into planar parts (slabs)"});
        g.Visit("distance", o.split_plane_distance, Positive{},
                Doc{"planar parts: RANSAC inlier distance [m]"});
        g.Visit("min_fraction", o.split_min_fraction,
                Satisfies{[](double v) { return v > 0.0 && v <= 1.0; }, "must be in (0, 1]"},
                Doc{"planar parts: share of the cluster's points at least"});
      },
      WrittenIf{split});
  // Written only when not the default, as `split`.
  a.Visit("segmentation", o.segmentation, WrittenIf{o.segmentation != defaults.segmentation},
          Doc{"auto (PCL's organized pipeline for one organized scan, planes by share) or "
              "thesis (voxel grid, RANSAC planes by area, Euclidean clusters)"});
  a.Group(
      "organized",
      [&](auto& g) {
        g.Visit("distance", o.organized_distance, Positive{},
                Doc{"organized clustering: neighbour distance [m at 1 m depth, x depth^2]"});
        g.Visit("concavity_tolerance_deg", o.concavity_tolerance_deg,
                Satisfies{[](double v) { return v >= 0.0 && v <= 180.0; }, "must be in [0, 180]"},
                Doc{"organized clustering: largest concave bend within one object [deg]"});
      },
      WrittenIf{o.organized_distance != defaults.organized_distance ||
                o.concavity_tolerance_deg != defaults.concavity_tolerance_deg});
  a.Visit("sensor_min_range", o.sensor_min_range, NonNegative{},
          WrittenIf{o.sensor_min_range != defaults.sensor_min_range},
          Doc{"auto segmentation: points nearer their sensor are its own returns [m]; 0 keeps"});
  a.Group(
      "swell",
      [&](auto& g) {
        g.Visit("ratio", o.swell_ratio,
                Satisfies{[](double v) { return v > 1.0; }, "must be above 1"},
                Doc{"warn when a mesh's volume exceeds this times its points' occupied volume"});
        g.Visit("cell", o.swell_cell, Positive{}, Doc{"cell of the occupied volume [m]"});
      },
      WrittenIf{o.swell_ratio != defaults.swell_ratio || o.swell_cell != defaults.swell_cell});
  a.Visit("method", o.method, Doc{"reconstruction: auto, hull, slab or voxels"});
  // One list in the file, two in the options: index overrides first, then regions.
  std::vector<MethodEntry> methods;
  for (const auto& [i, m] : o.method_by_index) methods.push_back({i, std::nullopt, m});
  for (const auto& r : o.method_by_region) methods.push_back({std::nullopt, r.region, r.method});
  a.Visit("methods", methods,
          Doc{"per-object method {index: N, method: M} or {region: {min: .., max: ..}, method: "
              "M}; repeat for several"});
  if constexpr (Archive::kReading) {
    o.method_by_index.clear();
    o.method_by_region.clear();
    for (const auto& m : methods) {
      if (m.index) o.method_by_index.emplace_back(*m.index, m.method);
      if (m.region) o.method_by_region.push_back({*m.region, m.method});
    }
  }
  a.Visit("thin_ratio", o.thin_ratio, Positive{},
          Doc{"auto method: a slab when the smallest extent < this x the middle one"});
  a.Visit("max_slab_thickness", o.max_slab_thickness, Positive{},
          Doc{"auto method: thicker clusters are not slabs [m]"});
  a.Visit("min_slab_thickness", o.min_slab_thickness, Positive{},
          Doc{"slabs are at least this thick [m]"});
  a.Visit("slab_cell_factor", o.slab_cell_factor,
          Satisfies{[](double v) { return v >= 1.0; }, "must be at least 1"},
          Doc{"slab raster cell as a multiple of the voxel (>= 1)"});
  a.Group("octree", [&](auto& g) {
    // OctoMap addresses 2^16 cells an axis: finer cells leave the scans' rays outside the tree.
    g.Visit("resolution", o.octree_resolution,
            Satisfies{[](double v) { return v >= 0.001 && v <= 10.0; },
                      "must be between 0.001 and 10 m"},
            Doc{"octree cell size [m] (0.001 to 10)"});
    g.Visit("max_range", o.octree_max_range,
            Doc{"rays longer than this are truncated [m]; negative: unlimited"});
  });
  a.Visit("non_occluding", o.non_occluding,
          Doc{"box {min: [X, Y, Z], max: [X, Y, Z]}: objects centred inside do not occlude; "
              "repeat for several"});
  a.Group("self_filter", [&](auto& g) {
    g.Visit("boxes", o.drop_boxes,
            Doc{"box {min: [X, Y, Z], max: [X, Y, Z]}: points inside are dropped first; repeat"});
    g.Visit("spheres", o.drop_spheres,
            Doc{"sphere {centre: [X, Y, Z], radius: R}: points inside are dropped first; repeat"});
  });
  a.Visit(
      "id_prefix", o.id_prefix,
      Satisfies{[](const std::string& v) { return v.find_first_of("/\\") == std::string::npos; },
                "must not hold / or \\"},
      Doc{"occluder ids are this prefix + index"});
  // Written only when not the default, so that stored options stay as they were.
  a.Visit("detect_millimetres", o.detect_millimetres,
          WrittenIf{o.detect_millimetres != defaults.detect_millimetres},
          Doc{"refuse a scan that looks like millimetres read as metres (off with --units)"});
  a.Visit("max_memory_gb", o.max_memory_gb, Positive{},
          WrittenIf{o.max_memory_gb != defaults.max_memory_gb},
          Doc{"refuse a build estimated to need more memory than this [GB]"});
}

}  // namespace sightline::apps::internal
