// Frames seen from the sensor, ray-cast with geometry::RayCaster.

#include "sightline/pictures/view.hpp"

#include <cmath>
#include <optional>
#include <string>

#include "raster_internal.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/frustum.hpp"
#include "sightline/geometry/ray_caster.hpp"

namespace sightline::apps {
namespace {

using internal::draw_rect_outline;
using internal::draw_ring;
using internal::mixed;
using internal::scaled;
using internal::whole;

// Unit (b - a) x (c - a) of a face; zero when degenerate.
Eigen::Vector3d unit_normal(const geometry::TriangleMesh& mesh, std::size_t f) {
  const Eigen::Vector3d& a = mesh.corner(f, 0);
  const Eigen::Vector3d n = (mesh.corner(f, 1) - a).cross(mesh.corner(f, 2) - a);
  const double length = n.norm();
  return length > 0.0 ? Eigen::Vector3d(n / length) : Eigen::Vector3d::Zero();
}

// The smallest t >= 0 with |origin + t dir - centre| = radius, if any.
std::optional<double> intersect_ball(const Eigen::Vector3d& centre, double radius,
                                     const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  const Eigen::Vector3d oc = origin - centre;
  const double a = dir.squaredNorm(), b = oc.dot(dir), c = oc.squaredNorm() - radius * radius;
  const double discriminant = b * b - a * c;
  if (discriminant < 0.0) return std::nullopt;
  const double root = std::sqrt(discriminant);
  for (const double t : {(-b - root) / a, (-b + root) / a}) {
    if (t >= 0.0) return t;
  }
  return std::nullopt;
}

constexpr Rgb kSkyLow{226, 233, 240}, kSkyHigh{118, 168, 226};

}  // namespace

View render_view(const ViewScene& scene, const ViewCamera& camera) {
  const geometry::CameraFrustum frustum(
      {.horizontal_fov = camera.horizontal_fov, .vertical_fov = camera.vertical_fov});
  if (camera.width <= 0 || camera.height <= 0 || camera.width > 16384 || camera.height > 16384) {
    throw InputError("render_view: camera size " + std::to_string(camera.width) + " x " +
                     std::to_string(camera.height) + " px is outside [1, 16384]");
  }
  if (!(scene.target_radius > 0.0) || !std::isfinite(scene.target_radius)) {
    throw InputError("render_view: target_radius " + std::to_string(scene.target_radius) +
                     " m must be positive");
  }
  // The caster's meshes: the occluders, then the obstacles.
  std::vector<geometry::TriangleMesh> meshes = scene.occluders;
  meshes.insert(meshes.end(), scene.obstacles.begin(), scene.obstacles.end());
  const geometry::RayCaster caster(meshes);
  auto is_occluder = [&](const geometry::RayHit& hit) { return hit.mesh < scene.occluders.size(); };
  std::vector<bool> one_sided;  // per occluder: open, it hides only what its front side faces
  for (const auto& mesh : scene.occluders) one_sided.push_back(!geometry::is_closed(mesh));

  const Eigen::Vector3d origin = camera.X_WC.translation();
  const Eigen::Matrix3d R_WC = camera.X_WC.rotation();
  const Eigen::Vector3d p_C = camera.X_WC.inverse() * scene.target_W;

  View view;
  // As geometry::LineOfSightOracle: any face of a closed occluder on the closed segment hides the
  // target; a face of an open one only if the target is on its front side.
  auto hides_target = [&](const geometry::RayHit& hit) {
    if (!is_occluder(hit)) return false;
    const geometry::TriangleMesh& mesh = meshes[hit.mesh];
    const Eigen::Vector3d to_target = scene.target_W - mesh.corner(hit.triangle, 0);
    return !one_sided[hit.mesh] || unit_normal(mesh, hit.triangle).dot(to_target) > 0.0;
  };
  const bool blocked = caster.any_hit(geometry::Ray::segment(origin, scene.target_W), hides_target);
  const bool in_view = frustum.contains(p_C);
  view.target_seen = in_view && !blocked && origin != scene.target_W;

  const double fx = camera.width / 2.0 / std::tan(camera.horizontal_fov / 2.0);
  const double fy = camera.height / 2.0 / std::tan(camera.vertical_fov / 2.0);
  view.image = Image(camera.width, camera.height, Rgb{});
  for (int y = 0; y < camera.height; ++y) {
    throw_if_cancelled(scene.cancelled);  // per row: a large image or scene takes seconds
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Vector3d d_C((x + 0.5 - camera.width / 2.0) / fx,
                                (y + 0.5 - camera.height / 2.0) / fy, 1.0);
      const Eigen::Vector3d d_W = R_WC * d_C.normalized();
      const auto hit = caster.first_hit({.origin = origin, .direction = d_W, .t_min = 1e-9});
      const auto ball = intersect_ball(scene.target_W, scene.target_radius, origin, d_W);
      Rgb colour;
      if (ball && (!hit || *ball <= hit->distance)) {
        colour = kTargetColour;
      } else if (hit) {
        const Rgb base = is_occluder(*hit) ? kOccluderColour : kObstacleColour;
        const Eigen::Vector3d normal = unit_normal(meshes[hit->mesh], hit->triangle);
        colour = scaled(base, 0.35 + 0.65 * std::abs(normal.dot(d_W)));
      } else {
        colour = mixed(kSkyLow, kSkyHigh, (d_W.z() + 1.0) / 2.0);
      }
      view.image.set(x, y, colour);
    }
  }

  const Rgb status = view.target_seen ? kSeenBorderColour : kHiddenBorderColour;
  const int border = std::max(1, std::min(camera.width, camera.height) / 60);
  if (in_view && p_C.z() > 0.0) {
    const Eigen::Vector2d at(camera.width / 2.0 + fx * p_C.x() / p_C.z(),
                             camera.height / 2.0 + fy * p_C.y() / p_C.z());
    draw_ring(view.image, at, std::max(4.0, std::min(camera.width, camera.height) / 20.0), 1.0,
              status);
  }
  draw_rect_outline(view.image, whole(view.image), border, status);
  return view;
}

}  // namespace sightline::apps
