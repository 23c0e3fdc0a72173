#pragma once
// Field-by-field comparisons of the file formats' structs, for the read/write identity tests.

#include <gtest/gtest.h>

#include "expect_fields.hpp"
#include "sightline/files/experiment.hpp"
#include "sightline/perception/scene_build.hpp"

namespace sightline::apps::test {

inline void expect_same(const perception::Box& a, const perception::Box& b) {
  EXPECT_EQ(a.min_W, b.min_W);
  EXPECT_EQ(a.max_W, b.max_W);
}

inline void expect_same(const std::vector<perception::Box>& a,
                        const std::vector<perception::Box>& b) {
  sightline::test::expect_each(a, b, [](const auto& s, const auto& t) { expect_same(s, t); });
}

/// Every build parameter of SceneBuildOptions (the callbacks are not parameters).
inline void expect_same(const perception::SceneBuildOptions& a,
                        const perception::SceneBuildOptions& b) {
  using O = perception::SceneBuildOptions;
  ASSERT_EQ(a.crop.has_value(), b.crop.has_value());
  if (a.crop) expect_same(*a.crop, *b.crop);
  sightline::test::expect_fields_eq(
      a, b, &O::voxel, &O::outlier_mean_k, &O::outlier_stddev, &O::remove_planes,
      &O::plane_distance, &O::plane_min_inliers, &O::plane_min_area, &O::max_planes,
      &O::cluster_tolerance, &O::min_cluster_size, &O::max_cluster_size, &O::split_planar_clusters,
      &O::split_plane_distance, &O::split_min_fraction, &O::method, &O::method_by_index,
      &O::thin_ratio, &O::max_slab_thickness, &O::min_slab_thickness, &O::slab_cell_factor,
      &O::octree_resolution, &O::octree_max_range, &O::id_prefix, &O::plane_min_share,
      &O::plane_angle_deg, &O::segmentation, &O::organized_distance, &O::concavity_tolerance_deg,
      &O::sensor_min_range, &O::swell_ratio, &O::swell_cell, &O::detect_millimetres,
      &O::max_memory_gb);
  sightline::test::expect_each(a.method_by_region, b.method_by_region,
                               [](const auto& s, const auto& t) {
                                 expect_same(s.region, t.region);
                                 EXPECT_EQ(s.method, t.method);
                               });
  expect_same(a.non_occluding, b.non_occluding);
  expect_same(a.drop_boxes, b.drop_boxes);
  sightline::test::expect_each(a.drop_spheres, b.drop_spheres, [](const auto& s, const auto& t) {
    EXPECT_EQ(s.centre_W, t.centre_W);
    EXPECT_EQ(s.radius, t.radius);
  });
}

/// Build options with every parameter away from its default (and awkward doubles).
inline perception::SceneBuildOptions every_build_option_set() {
  using perception::Box;
  using perception::ReconstructionMethod;
  perception::SceneBuildOptions o;
  o.crop = Box{{-1.5, -2.25, -0.1}, {1.5, 2.25, 3.0}};
  o.voxel = 0.1 + 0.2;  // 0.30000000000000004: needs all 17 digits
  o.outlier_mean_k = 7;
  o.outlier_stddev = 1.0 / 3.0;
  o.remove_planes = false;
  o.plane_distance = 0.015;
  o.plane_min_inliers = 123;
  o.plane_min_area = 0.5;
  o.max_planes = 4;
  o.cluster_tolerance = 0.045;
  o.min_cluster_size = 12;
  o.max_cluster_size = 99'999;
  o.split_planar_clusters = true;
  o.split_plane_distance = 0.021;
  o.split_min_fraction = 0.2;
  o.method = ReconstructionMethod::slab;
  o.method_by_index = {{2, ReconstructionMethod::hull}, {0, ReconstructionMethod::voxels}};
  o.method_by_region = {{Box{{0, 0, 0}, {1, 1, 1}}, ReconstructionMethod::hull},
                        {Box{{-1, -1, -1}, {0, 0, 0}}, ReconstructionMethod::automatic}};
  o.thin_ratio = 0.2;
  o.max_slab_thickness = 0.1;
  o.min_slab_thickness = 0.02;
  o.slab_cell_factor = 2.25;
  o.octree_resolution = 0.04;
  o.octree_max_range = 3.5;
  o.non_occluding = {Box{{0, 0, 0}, {0.5, 0.5, 0.5}}};
  o.drop_boxes = {Box{{1, 1, 1}, {2, 2, 2}}, Box{{-3, -3, -3}, {-2, -2, -2}}};
  o.drop_spheres = {{{0.1, 0.2, 0.3}, 0.25}};
  o.id_prefix = "thing_";
  o.plane_min_share = 0.07;
  o.plane_angle_deg = 4.5;
  o.segmentation = perception::Segmentation::thesis;
  o.organized_distance = 0.025;
  o.concavity_tolerance_deg = 12.5;
  o.sensor_min_range = 0.45;
  o.swell_ratio = 3.5;
  o.swell_cell = 0.04;
  o.detect_millimetres = false;
  o.max_memory_gb = 1.5;
  return o;
}

}  // namespace sightline::apps::test
