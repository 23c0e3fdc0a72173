#pragma once
// Simple exact references the fast geometry is checked against.

#include <Eigen/Core>
#include <cstdint>
#include <map>

#include "sightline/geometry/mesh.hpp"

namespace sightline::test {

/// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
inline Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b,
                                                 const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

/// Distance from p to the nearest triangle of a soup, by looking at every triangle.
inline double brute_force_distance(const geometry::TriangleMesh& soup, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < soup.triangles.size(); ++f) {
    const Eigen::Vector3d q =
        closest_point_on_triangle(p, soup.corner(f, 0), soup.corner(f, 1), soup.corner(f, 2));
    best = std::min(best, (q - p).norm());
  }
  return best;
}

/// Merges vertices with identical coordinates (a soup's shared corners).
inline geometry::TriangleMesh weld(const geometry::TriangleMesh& soup) {
  geometry::TriangleMesh out;
  std::map<std::array<double, 3>, std::uint32_t> index;
  for (const auto& t : soup.triangles) {
    std::array<std::uint32_t, 3> welded{};
    for (int k = 0; k < 3; ++k) {
      const auto& v = soup.vertices[t[static_cast<std::size_t>(k)]];
      auto [it, inserted] =
          index.try_emplace({v.x(), v.y(), v.z()}, static_cast<std::uint32_t>(out.vertices.size()));
      if (inserted) out.vertices.push_back(v);
      welded[static_cast<std::size_t>(k)] = it->second;
    }
    out.triangles.push_back(welded);
  }
  return out;
}

}  // namespace sightline::test
