#pragma once
/// @file
/// The camera's field of view as a frustum in the camera frame C (thesis sections 3.4.1, 3.8):
/// the camera looks along +z, the horizontal field of view opens in x, the vertical in y, and an
/// optional near and far range close it.

#include <Eigen/Core>
#include <limits>

namespace sightline::geometry {

class CameraFrustum {
 public:
  struct Options {
    double horizontal_fov = 1.0;  ///< full opening angle in x [rad], in (0, pi)
    double vertical_fov = 0.75;   ///< full opening angle in y [rad], in (0, pi)
    double near = 0.0;            ///< [m], 0 for none
    double far = std::numeric_limits<double>::infinity();  ///< [m], infinity for none
  };

  /// Throws InputError for angles outside (0, pi) or a range with far <= near or near < 0.
  explicit CameraFrustum(const Options& options);

  /// Euclidean signed distance from p_C to the frustum's boundary: positive inside, negative
  /// outside, zero on a wall. Exact (the closest point of the convex frustum is found among its
  /// faces, edges and vertices).
  [[nodiscard]] double signed_distance(const Eigen::Vector3d& p_C) const;

  /// A cheap lower bound on |signed_distance| with the same sign: the nearest wall plane inside,
  /// the largest wall-plane violation outside. 1-Lipschitz, so bisection may use it.
  [[nodiscard]] double signed_distance_bound(const Eigen::Vector3d& p_C) const;

  /// p_C is inside or on the frustum.
  [[nodiscard]] bool contains(const Eigen::Vector3d& p_C) const;

  [[nodiscard]] const Options& options() const { return options_; }

 private:
  Options options_;
  // Walls as unit normals n (pointing inward) and offsets c: inside iff n.p + c >= 0 for all.
  int wall_count_ = 0;
  Eigen::Vector3d normals_[6];
  double offsets_[6] = {};
};

}  // namespace sightline::geometry
