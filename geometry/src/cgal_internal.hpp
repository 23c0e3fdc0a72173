#pragma once
// CGAL types shared by geometry's translation units. Not installed: CGAL stays out of the
// public headers.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <Eigen/Core>

namespace sightline::geometry::internal {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using Segment3 = Kernel::Segment_3;
using Triangle3 = Kernel::Triangle_3;

inline Point3 to_cgal(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }
inline Eigen::Vector3d to_eigen(const Point3& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace sightline::geometry::internal
