#include "sightline/perception/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sightline/geometry/error.hpp"
#include "sightline/geometry/ray_caster.hpp"

namespace sightline::perception {
namespace {

using Eigen::Vector3d;

// splitmix64: a per-pixel random stream that depends only on (seed, pixel), so the result does
// not depend on the order pixels are processed in.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double uniform(std::uint64_t& state) {
  state = mix(state);
  return static_cast<double>(state >> 11) * (1.0 / 9007199254740992.0);  // [0, 1)
}

double gaussian(std::uint64_t& state) {  // Box-Muller
  const double u1 = std::max(uniform(state), 1e-300);
  const double u2 = uniform(state);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

void check_camera(const DepthCamera& c) {
  auto bad = [](const std::string& what) { throw InputError("depth camera: " + what); };
  if (c.width == 0 || c.height == 0) bad("width and height must be positive");
  if (c.width * c.height > 100'000'000) bad("more than 1e8 pixels");
  if (!(c.fx > 0.0) || !(c.fy > 0.0) || !std::isfinite(c.fx) || !std::isfinite(c.fy))
    bad("fx and fy must be positive");
  if (!std::isfinite(c.cx) || !std::isfinite(c.cy)) bad("cx and cy must be finite");
  if (!(c.min_range >= 0.0) || !(c.max_range > c.min_range) || !std::isfinite(c.max_range)) {
    bad("the range needs 0 <= min < max (finite)");
  }
  if (!(c.noise_sigma >= 0.0) || !(c.noise_quadratic >= 0.0) || !std::isfinite(c.noise_sigma) ||
      !std::isfinite(c.noise_quadratic)) {
    bad("noise must be finite and non-negative");
  }
  if (!(c.dropout >= 0.0 && c.dropout <= 1.0)) bad("dropout must be in [0, 1]");
}

}  // namespace

Scan simulate_scan(const std::vector<geometry::TriangleMesh>& scene, const DepthCamera& camera,
                   const Eigen::Isometry3d& X_WC) {
  check_camera(camera);
  if (!X_WC.matrix().allFinite()) throw InputError("depth camera: the pose is not finite");
  const geometry::RayCaster caster(scene);
  Scan scan;
  scan.X_WS = X_WC;
  scan.width = camera.width;
  scan.height = camera.height;
  scan.points_in = camera.width * camera.height;
  scan.points_W.assign(scan.points_in,
                       Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  const Vector3d o_W = X_WC.translation();
  const Eigen::Matrix3d R_WC = X_WC.linear();
  for (std::size_t v = 0; v < camera.height; ++v) {
    for (std::size_t u = 0; u < camera.width; ++u) {
      const std::size_t index = v * camera.width + u;
      // Ray with unit depth: the hit parameter is the depth z in C.
      const Vector3d d_C((static_cast<double>(u) - camera.cx) / camera.fx,
                         (static_cast<double>(v) - camera.cy) / camera.fy, 1.0);
      // Hits closer than 1e-12 m are the camera on a face, not a return.
      const auto hit = caster.first_hit({.origin = o_W, .direction = R_WC * d_C, .t_min = 1e-12});
      if (!hit) continue;
      double z = hit->distance;
      std::uint64_t state = mix(camera.seed ^ mix(index));
      if (camera.dropout > 0.0 && uniform(state) < camera.dropout) continue;
      const double sigma = camera.noise_sigma + camera.noise_quadratic * z * z;
      if (sigma > 0.0) z += sigma * gaussian(state);
      if (z < camera.min_range || z > camera.max_range) continue;
      scan.points_W[index] = (o_W + R_WC * (z * d_C)).cast<float>();
    }
  }
  return scan;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye_W, const Eigen::Vector3d& at_W,
                          const Eigen::Vector3d& up_W) {
  const Vector3d z = at_W - eye_W;
  if (z.norm() < 1e-12) throw InputError("look_at: the eye is at the point looked at");
  const Vector3d zn = z.normalized();
  Vector3d x = zn.cross(up_W);  // right = forward x up, so that -y (image up) is near up_W
  if (x.norm() < 1e-9 * std::max(1.0, up_W.norm()))
    throw InputError("look_at: the view direction is parallel to up");
  x.normalize();
  const Vector3d y = zn.cross(x);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = y;
  X.linear().col(2) = zn;
  X.translation() = eye_W;
  return X;
}

}  // namespace sightline::perception
