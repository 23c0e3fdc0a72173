#pragma once
/// @file
/// Spheres that cover a robot's collision geometry, link by link: every point of every
/// collision shape (URDF box, cylinder, sphere, mesh) lies inside some sphere of its link. The
/// collision checker (collision.hpp) tests them against the environment's distance field and
/// against each other before it asks FCL (the sphere-tree idea of Hubbard 1996 and of
/// sphere-based planners such as VAMP, Thomason et al. 2024).
///
/// How the cover is made and why it covers:
/// - Mesh: triangles longer than the cell edge are split at their edge midpoints (the pieces
///   cover the triangle), then grouped by the grid cell of their centroid. Each group's sphere is
///   centred on the bounding box of its corners and reaches the farthest corner. A sphere is
///   convex, so holding a triangle's three corners it holds the whole triangle.
/// - Box: split into sub-boxes of edge at most the cell edge; each sphere circumscribes one.
/// - Cylinder: the sub-boxes of its bounding box that meet the cylinder (a sub-box that does
///   not is dropped: it holds no point of the cylinder).
/// - Sphere: itself.
/// The cell edge starts at Options::cell and grows by a quarter until the link has at most
/// Options::max_spheres spheres. Radii get a 1e-9 m margin for rounding.
///
/// Inflation: every sphere holds at least one point v of the geometry (a corner), so a point of
/// the sphere lies within radius + |centre - v| of the geometry; LinkSpheres::inflation is the
/// largest such figure over the link's spheres (a bound on the extra volume's thickness).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "sightline/geometry/mesh.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::planning {

/// A ball in a link's frame L.
struct Sphere {
  Eigen::Vector3d p_LC = Eigen::Vector3d::Zero();  ///< centre [m]
  double radius = 0.0;                             ///< [m]
};

struct SphereCoverOptions {
  double cell = 0.03;            ///< [m] starting cell edge; finite and > 0
  std::size_t max_spheres = 16;  ///< per link (at least 1)
};

/// The spheres of one link and how loose they are.
struct LinkSpheres {
  std::vector<Sphere> spheres;  ///< empty for a link without collision geometry
  double inflation = 0.0;       ///< [m] see the file comment
};

/// Spheres covering every triangle of `mesh_L` (in the link frame), with their inflation.
/// Throws InputError for options out of range.
[[nodiscard]] LinkSpheres cover_mesh(const geometry::TriangleMesh& mesh_L,
                                     const SphereCoverOptions& options);

/// Spheres covering one collision shape; `mesh_L` is the shape's mesh already scaled and placed
/// in the link frame when the shape is a mesh (ignored otherwise).
[[nodiscard]] LinkSpheres cover_shape(const CollisionShape& shape,
                                      const geometry::TriangleMesh& mesh_L,
                                      const SphereCoverOptions& options);

/// Spheres covering a whole link's shapes (the meshes given as for cover_shape, one per shape),
/// with the cell grown until the count is at most Options::max_spheres.
[[nodiscard]] LinkSpheres cover_link(const std::vector<CollisionShape>& shapes,
                                     const std::vector<geometry::TriangleMesh>& meshes_L,
                                     const SphereCoverOptions& options);

/// A robot's spheres, per entry of RobotModel::links(), with a digest of what they were made
/// from (the collision shapes, the mesh contents and the options).
struct SphereModel {
  std::vector<LinkSpheres> links;
  std::uint64_t fingerprint = 0;
};

/// Every link's collision-shape meshes in the link frame (scaled and placed by the shape's
/// origin), one per entry of Link::collision (empty for primitives), per entry of
/// RobotModel::links().
using LinkMeshes = std::vector<std::vector<geometry::TriangleMesh>>;

/// Reads the collision meshes of every link (geometry::read_mesh) as LinkMeshes. Throws
/// InputError or FileError for unreadable meshes.
[[nodiscard]] LinkMeshes read_link_meshes(const RobotModel& robot);

/// Covers every link. Reads the collision meshes (read_link_meshes) unless given them.
[[nodiscard]] SphereModel make_sphere_model(const RobotModel& robot,
                                            const SphereCoverOptions& options);
[[nodiscard]] SphereModel make_sphere_model(const RobotModel& robot, const LinkMeshes& meshes_L,
                                            const SphereCoverOptions& options);

/// The digest make_sphere_model would record for `robot` and `options`: the links' names, their
/// collision shapes (kinds, origins, sizes) and every mesh triangle, the options and the format
/// version. Reads the meshes unless given them.
[[nodiscard]] std::uint64_t sphere_model_fingerprint(const RobotModel& robot,
                                                     const SphereCoverOptions& options);
[[nodiscard]] std::uint64_t sphere_model_fingerprint(const RobotModel& robot,
                                                     const LinkMeshes& meshes_L,
                                                     const SphereCoverOptions& options);

/// Writes / reads a sphere model (magic, version, fingerprint, spheres, checksum). read throws
/// InputError naming `source` for a damaged file or when the fingerprint is not `expected`.
void write_sphere_model(std::ostream& out, const SphereModel& model);
[[nodiscard]] SphereModel read_sphere_model(std::istream& in, const std::string& source,
                                            std::uint64_t expected);

}  // namespace sightline::planning
