#pragma once
// Shared by the environment's DistanceField (distance_field.cpp) and the occlusion boundary's
// field (boundary_field.cpp). Not installed.

#include <Eigen/Core>

namespace sightline::planning::internal {

/// Squared distance from p to the triangle (a, b, c) [m^2].
[[nodiscard]] double squared_distance_to_triangle(const Eigen::Vector3d& p,
                                                  const Eigen::Vector3d& a,
                                                  const Eigen::Vector3d& b,
                                                  const Eigen::Vector3d& c);

}  // namespace sightline::planning::internal
