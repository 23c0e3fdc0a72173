#pragma once
/// @file
/// The mesh value type every module exchanges: an indexed triangle mesh in SI units.
///
/// CGAL's Surface_mesh is used inside geometry (validation, repair, boundary construction); it
/// stays out of this header so that consumers do not compile CGAL.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

namespace sightline::geometry {

/// An indexed triangle mesh. Faces are counter-clockwise seen from outside (normal
/// (b - a) x (c - a) points outward) once validated by read_mesh() or validate_mesh().
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;  ///< [m]
  std::vector<std::array<std::uint32_t, 3>> triangles;

  [[nodiscard]] bool empty() const { return triangles.empty(); }
  /// Corner k (0..2) of triangle f.
  [[nodiscard]] const Eigen::Vector3d& corner(std::size_t f, int k) const {
    return vertices[triangles[f][static_cast<std::size_t>(k)]];
  }
};

/// Axis-aligned bounding box of the vertices (empty box for an empty mesh).
[[nodiscard]] Eigen::AlignedBox3d bounding_box(const TriangleMesh& mesh);

/// Every edge is shared by exactly two faces with opposite directions.
[[nodiscard]] bool is_closed(const TriangleMesh& mesh);

/// Signed enclosed volume [m^3] (positive for a closed, outward-oriented mesh).
[[nodiscard]] double signed_volume(const TriangleMesh& mesh);

/// The mesh with every vertex mapped by X.
[[nodiscard]] TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& X);

/// Appends b's triangles (and vertices) to a.
void append(TriangleMesh& a, const TriangleMesh& b);

/// The mesh split into its pieces: triangles joined through shared vertices, each piece with
/// only its own vertices, in order of first triangle.
[[nodiscard]] std::vector<TriangleMesh> connected_parts(const TriangleMesh& mesh);

}  // namespace sightline::geometry
