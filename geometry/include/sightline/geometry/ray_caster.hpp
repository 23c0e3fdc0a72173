#pragma once
/// @file
/// Ray casting against triangle meshes: the first face a ray hits, or whether a segment hits any
/// face. One AABB tree (CGAL's, kept out of this header) over every triangle of the meshes; every
/// ray-triangle test is one Möller–Trumbore test (T. Möller, B. Trumbore, "Fast, minimum storage
/// ray-triangle intersection", J. Graphics Tools 2(1), 1997) on closed triangles, both sides of
/// every face. The depth-camera simulator and the sensor-view pictures cast with it.

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <span>

#include "sightline/geometry/mesh.hpp"

namespace sightline::geometry {

/// The points origin + t direction with t in [t_min, t_max] (`direction` need not be unit; t is
/// in units of its length). Origin and direction must be finite.
struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  double t_min = 0.0;
  double t_max = std::numeric_limits<double>::infinity();

  /// The closed segment from `from` to `to`: t in [0, 1] along to - from.
  [[nodiscard]] static Ray segment(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
    return {.origin = from, .direction = to - from, .t_min = 0.0, .t_max = 1.0};
  }
};

/// Where a ray hits a face.
struct RayHit {
  double distance = 0.0;     ///< the ray parameter t of the hit, in [t_min, t_max]
  std::size_t mesh = 0;      ///< index of the mesh in the caster's input
  std::size_t triangle = 0;  ///< index of the face in that mesh
};

class RayCaster {
 public:
  /// Decides for a face the ray hits whether the hit counts (for example: only faces of some
  /// meshes, or only faces seen from one side).
  using HitFilter = std::function<bool(const RayHit&)>;

  /// A tree over every triangle of `meshes` (copied; the meshes need not outlive the caster).
  /// Degenerate faces are never hit.
  explicit RayCaster(std::span<const TriangleMesh> meshes);
  ~RayCaster();
  RayCaster(RayCaster&&) noexcept;
  RayCaster& operator=(RayCaster&&) noexcept;

  /// The hit with the smallest t, ties to the smallest (mesh, triangle); nullopt if the ray hits
  /// no face. A ray in the plane of a face does not hit it. Thread-safe. Throws InputError for a
  /// non-finite origin or direction.
  [[nodiscard]] std::optional<RayHit> first_hit(const Ray& ray) const;

  /// Whether the ray hits a face that `accept` accepts (every face without one): the same hits
  /// as first_hit, but any one of them ends the search. Thread-safe. Throws InputError for a
  /// non-finite origin or direction.
  [[nodiscard]] bool any_hit(const Ray& ray, const HitFilter& accept = {}) const;

  /// Number of triangles over all meshes.
  [[nodiscard]] std::size_t size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline::geometry
