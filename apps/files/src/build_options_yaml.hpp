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

template <typename Archive>
void Serialize(Archive& a, perception::SceneBuildOptions& o) {
  const perception::SceneBuildOptions defaults;
  a.Visit("crop", o.crop);
  a.Visit("voxel", o.voxel, Positive{});
  a.Group("outliers", [&](auto& g) {
    g.Visit("mean_k", o.outlier_mean_k, Range{0, 100'000});
    g.Visit("stddev", o.outlier_stddev, Positive{});
  });
  a.Group("planes", [&](auto& g) {
    g.Visit("enabled", o.remove_planes);
    g.Visit("distance", o.plane_distance, Positive{});
    g.Visit("min_inliers", o.plane_min_inliers);
    g.Visit("min_area", o.plane_min_area, NonNegative{});
    g.Visit("max", o.max_planes);
  });
  a.Group("clusters", [&](auto& g) {
    g.Visit("tolerance", o.cluster_tolerance, Positive{});
    g.Visit("min_size", o.min_cluster_size, Range{1});
    g.Visit("max_size", o.max_cluster_size, Range{1});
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
        g.Visit("enabled", o.split_planar_clusters);
        g.Visit("distance", o.split_plane_distance, Positive{});
        g.Visit("min_fraction", o.split_min_fraction,
                Satisfies{[](double v) { return v > 0.0 && v <= 1.0; }, "must be in (0, 1]"});
      },
      WrittenIf{split});
  a.Visit("method", o.method);
  // One list in the file, two in the options: index overrides first, then regions.
  std::vector<MethodEntry> methods;
  for (const auto& [i, m] : o.method_by_index) methods.push_back({i, std::nullopt, m});
  for (const auto& r : o.method_by_region) methods.push_back({std::nullopt, r.region, r.method});
  a.Visit("methods", methods);
  if constexpr (Archive::kReading) {
    o.method_by_index.clear();
    o.method_by_region.clear();
    for (const auto& m : methods) {
      if (m.index) o.method_by_index.emplace_back(*m.index, m.method);
      if (m.region) o.method_by_region.push_back({*m.region, m.method});
    }
  }
  a.Visit("thin_ratio", o.thin_ratio, Positive{});
  a.Visit("max_slab_thickness", o.max_slab_thickness, Positive{});
  a.Visit("min_slab_thickness", o.min_slab_thickness, Positive{});
  a.Visit("slab_cell_factor", o.slab_cell_factor,
          Satisfies{[](double v) { return v >= 1.0; }, "must be at least 1"});
  a.Group("octree", [&](auto& g) {
    // OctoMap addresses 2^16 cells an axis: finer cells leave the scans' rays outside the tree.
    g.Visit("resolution", o.octree_resolution,
            Satisfies{[](double v) { return v >= 0.001 && v <= 10.0; },
                      "must be between 0.001 and 10 m"});
    g.Visit("max_range", o.octree_max_range);
  });
  a.Visit("non_occluding", o.non_occluding);
  a.Group("self_filter", [&](auto& g) {
    g.Visit("boxes", o.drop_boxes);
    g.Visit("spheres", o.drop_spheres);
  });
  a.Visit(
      "id_prefix", o.id_prefix,
      Satisfies{[](const std::string& v) { return v.find_first_of("/\\") == std::string::npos; },
                "must not hold / or \\"});
}

}  // namespace sightline::apps::internal
