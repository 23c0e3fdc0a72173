#include "sightline/geometry/frustum.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "sightline/geometry/error.hpp"

namespace sightline::geometry {

CameraFrustum::CameraFrustum(const Options& options) : options_(options) {
  auto check_angle = [](double angle, const char* name) {
    if (!(angle > 0.0 && angle < std::numbers::pi)) {
      throw InputError(std::string("camera frustum: ") + name + " = " + std::to_string(angle) +
                       " rad is outside (0, pi)");
    }
  };
  check_angle(options.horizontal_fov, "horizontal_fov");
  check_angle(options.vertical_fov, "vertical_fov");
  if (!(options.near >= 0.0) || std::isinf(options.near)) {
    throw InputError("camera frustum: near = " + std::to_string(options.near) +
                     " m must be finite and >= 0");
  }
  if (!(options.far > options.near)) {
    throw InputError("camera frustum: far = " + std::to_string(options.far) +
                     " m must be greater than near = " + std::to_string(options.near) + " m");
  }
  const double a = options.horizontal_fov / 2.0;
  const double b = options.vertical_fov / 2.0;
  auto add = [this](const Eigen::Vector3d& n, double c) {
    normals_[wall_count_] = n;
    offsets_[wall_count_] = c;
    ++wall_count_;
  };
  add({-std::cos(a), 0.0, std::sin(a)}, 0.0);  // x <= z tan(a)
  add({std::cos(a), 0.0, std::sin(a)}, 0.0);   // -x <= z tan(a)
  add({0.0, -std::cos(b), std::sin(b)}, 0.0);
  add({0.0, std::cos(b), std::sin(b)}, 0.0);
  if (options.near > 0.0) add({0.0, 0.0, 1.0}, -options.near);
  if (std::isfinite(options.far)) add({0.0, 0.0, -1.0}, options.far);
}

double CameraFrustum::signed_distance_bound(const Eigen::Vector3d& p_C) const {
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < wall_count_; ++i) d = std::min(d, normals_[i].dot(p_C) + offsets_[i]);
  return d;
}

bool CameraFrustum::contains(const Eigen::Vector3d& p_C) const {
  return signed_distance_bound(p_C) >= 0.0;
}

double CameraFrustum::signed_distance(const Eigen::Vector3d& p_C) const {
  const double bound = signed_distance_bound(p_C);
  if (bound >= 0.0) return bound;  // inside a convex set: the nearest wall plane is exact
  // Outside: the closest point lies in the relative interior of a face, an edge or a vertex,
  // where it is the projection onto that feature's affine hull. Every feasible projection is a
  // point of the frustum, so the smallest feasible one is the closest point.
  const double tolerance = 1e-9 * (1.0 + p_C.norm());
  auto feasible = [&](const Eigen::Vector3d& q) {
    for (int i = 0; i < wall_count_; ++i) {
      if (normals_[i].dot(q) + offsets_[i] < -tolerance) return false;
    }
    return true;
  };
  double best = std::numeric_limits<double>::infinity();
  auto consider = [&](const Eigen::Vector3d& q) {
    if (feasible(q)) best = std::min(best, (q - p_C).norm());
  };
  for (int i = 0; i < wall_count_; ++i) {
    consider(p_C - (normals_[i].dot(p_C) + offsets_[i]) * normals_[i]);
    for (int j = i + 1; j < wall_count_; ++j) {
      Eigen::Matrix<double, 2, 3> N;
      N.row(0) = normals_[i].transpose();
      N.row(1) = normals_[j].transpose();
      const Eigen::Matrix2d G = N * N.transpose();
      if (std::abs(G.determinant()) < 1e-12) continue;  // parallel walls
      const Eigen::Vector2d r(normals_[i].dot(p_C) + offsets_[i],
                              normals_[j].dot(p_C) + offsets_[j]);
      consider(p_C - N.transpose() * G.inverse() * r);
      for (int k = j + 1; k < wall_count_; ++k) {
        Eigen::Matrix3d M;
        M << normals_[i].transpose(), normals_[j].transpose(), normals_[k].transpose();
        if (std::abs(M.determinant()) < 1e-12) continue;
        consider(M.inverse() * Eigen::Vector3d(-offsets_[i], -offsets_[j], -offsets_[k]));
      }
    }
  }
  return -best;
}

}  // namespace sightline::geometry
