#pragma once
/// @file
/// A virtual depth camera: ray-casts a mesh scene from a pose and returns an organized scan,
/// with seeded range noise and dropout. The datasets' scans and the perception tests use it.

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sightline/geometry/mesh.hpp"
#include "sightline/perception/scan.hpp"

namespace sightline::perception {

/// A pinhole depth camera. Its optical frame C: x right, y down, z forward (the viewing
/// direction); pixel (u, v) looks along ((u - cx) / fx, (v - cy) / fy, 1).
struct DepthCamera {
  std::size_t width = 640;        ///< [pixels]
  std::size_t height = 480;       ///< [pixels]
  double fx = 525.0, fy = 525.0;  ///< focal lengths [pixels]
  double cx = 319.5, cy = 239.5;  ///< principal point [pixels]
  double min_range = 0.1;         ///< returns with a smaller depth (z in C) are missing [m]
  double max_range = 6.0;         ///< returns with a larger depth are missing [m]
  /// Standard deviation of the depth noise at depth z: noise_sigma + noise_quadratic * z^2
  /// [m] (structured-light sensors grow quadratically with depth). The point moves along its
  /// pixel ray.
  double noise_sigma = 0.0;      ///< [m]
  double noise_quadratic = 0.0;  ///< [1/m]
  double dropout = 0.0;          ///< probability that a valid return is missing, in [0, 1]
  std::uint64_t seed = 1;        ///< noise and dropout are a function of (seed, pixel) only
};

/// Ray-casts every pixel against the triangles of `scene` (both sides of every face are hit;
/// the nearest hit counts). The result is organized (width x height, row-major), in the world
/// frame, with missing returns as NaN, X_WS = X_WC and an empty source. Deterministic for a
/// seed. Throws InputError for invalid camera parameters.
[[nodiscard]] Scan simulate_scan(const std::vector<geometry::TriangleMesh>& scene,
                                 const DepthCamera& camera, const Eigen::Isometry3d& X_WC);

/// The pose of a camera at `eye_W` looking at `at_W`, its image "up" (-y of C) as close to
/// `up_W` as possible. Throws InputError when eye == at or the view is parallel to up.
[[nodiscard]] Eigen::Isometry3d look_at(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& at_W,
                                        const Eigen::Vector3d& up_W = Eigen::Vector3d::UnitZ());

}  // namespace sightline::perception
