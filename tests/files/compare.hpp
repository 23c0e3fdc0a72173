#pragma once
// Field-by-field comparisons of the file formats' structs, for the read/write identity tests.

#include <gtest/gtest.h>

#include "sightline/files/experiment.hpp"
#include "sightline/perception/scene_build.hpp"

namespace sightline::apps::test {

inline void expect_same(const perception::Box& a, const perception::Box& b) {
  EXPECT_EQ(a.min_W, b.min_W);
  EXPECT_EQ(a.max_W, b.max_W);
}

inline void expect_same(const std::vector<perception::Box>& a,
                        const std::vector<perception::Box>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) expect_same(a[i], b[i]);
}

/// Every build parameter of SceneBuildOptions (the callbacks are not parameters).
inline void expect_same(const perception::SceneBuildOptions& a,
                        const perception::SceneBuildOptions& b) {
  ASSERT_EQ(a.crop.has_value(), b.crop.has_value());
  if (a.crop) expect_same(*a.crop, *b.crop);
  EXPECT_EQ(a.voxel, b.voxel);
  EXPECT_EQ(a.outlier_mean_k, b.outlier_mean_k);
  EXPECT_EQ(a.outlier_stddev, b.outlier_stddev);
  EXPECT_EQ(a.remove_planes, b.remove_planes);
  EXPECT_EQ(a.plane_distance, b.plane_distance);
  EXPECT_EQ(a.plane_min_inliers, b.plane_min_inliers);
  EXPECT_EQ(a.plane_min_area, b.plane_min_area);
  EXPECT_EQ(a.max_planes, b.max_planes);
  EXPECT_EQ(a.cluster_tolerance, b.cluster_tolerance);
  EXPECT_EQ(a.min_cluster_size, b.min_cluster_size);
  EXPECT_EQ(a.max_cluster_size, b.max_cluster_size);
  EXPECT_EQ(a.split_planar_clusters, b.split_planar_clusters);
  EXPECT_EQ(a.split_plane_distance, b.split_plane_distance);
  EXPECT_EQ(a.split_min_fraction, b.split_min_fraction);
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.method_by_index, b.method_by_index);
  ASSERT_EQ(a.method_by_region.size(), b.method_by_region.size());
  for (std::size_t i = 0; i < a.method_by_region.size(); ++i) {
    expect_same(a.method_by_region[i].region, b.method_by_region[i].region);
    EXPECT_EQ(a.method_by_region[i].method, b.method_by_region[i].method);
  }
  EXPECT_EQ(a.thin_ratio, b.thin_ratio);
  EXPECT_EQ(a.max_slab_thickness, b.max_slab_thickness);
  EXPECT_EQ(a.min_slab_thickness, b.min_slab_thickness);
  EXPECT_EQ(a.slab_cell_factor, b.slab_cell_factor);
  EXPECT_EQ(a.octree_resolution, b.octree_resolution);
  EXPECT_EQ(a.octree_max_range, b.octree_max_range);
  expect_same(a.non_occluding, b.non_occluding);
  expect_same(a.drop_boxes, b.drop_boxes);
  ASSERT_EQ(a.drop_spheres.size(), b.drop_spheres.size());
  for (std::size_t i = 0; i < a.drop_spheres.size(); ++i) {
    EXPECT_EQ(a.drop_spheres[i].centre_W, b.drop_spheres[i].centre_W);
    EXPECT_EQ(a.drop_spheres[i].radius, b.drop_spheres[i].radius);
  }
  EXPECT_EQ(a.id_prefix, b.id_prefix);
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
  return o;
}

}  // namespace sightline::apps::test
