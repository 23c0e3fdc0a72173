#pragma once
// The base of the planning fixtures: a target point, the occluders that can hide it, and the
// occlusion boundary and line-of-sight oracle built from them.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/planning/motion_visibility.hpp"

namespace sightline::test {

class OccludedTargetTest : public ::testing::Test {
 protected:
  OccludedTargetTest(std::vector<geometry::Occluder> occluders, const Eigen::Vector3d& target_W)
      : target_(target_W),
        occluders_(std::move(occluders)),
        boundary_(occluders_, {target_}, {}),
        oracle_(occluders_) {}

  [[nodiscard]] planning::VisibilityTarget target() const {
    return {&boundary_, &oracle_, 0, target_};
  }

  const Eigen::Vector3d target_;
  std::vector<geometry::Occluder> occluders_;
  geometry::OcclusionBoundary boundary_;
  geometry::LineOfSightOracle oracle_;
};

}  // namespace sightline::test
