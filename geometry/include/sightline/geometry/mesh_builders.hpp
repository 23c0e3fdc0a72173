#pragma once
/// @file
/// Closed, outward-oriented meshes of simple solids: boxes and extruded polygons with holes.
/// Used for test scenes, datasets, and by perception to turn a planar polygon with holes into a
/// thin slab (an occluder whose openings survive).

#include <Eigen/Core>
#include <vector>

#include "sightline/geometry/mesh.hpp"

namespace sightline::geometry {

/// A simple polygon in the plane (either orientation; no repeated vertices).
using Polygon2 = std::vector<Eigen::Vector2d>;

/// The polygon's area, positive when its corners run counter-clockwise (the shoelace formula).
[[nodiscard]] double signed_area(const Polygon2& polygon);

/// The axis-aligned box [min, max].
[[nodiscard]] TriangleMesh make_box(const Eigen::Vector3d& min, const Eigen::Vector3d& max);

/// The polygon `outer` minus the `holes` (simple, disjoint, strictly inside `outer`), in the xy
/// plane, extruded from z = z_min to z = z_max. The faces are a constrained Delaunay
/// triangulation (CGAL) of the region, so no vertex is added. Throws InputError for fewer than
/// three vertices, zero area or z_max <= z_min.
[[nodiscard]] TriangleMesh extrude_polygon(const Polygon2& outer,
                                           const std::vector<Polygon2>& holes, double z_min,
                                           double z_max);

}  // namespace sightline::geometry
