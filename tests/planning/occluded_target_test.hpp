#pragma once
// The base of the planning fixtures: a target point, the occluders that can hide it, and the
// occlusion boundary and line-of-sight oracle built from them.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "../support/robots.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/planning/collision.hpp"
#include "sightline/planning/motion_visibility.hpp"
#include "sightline/planning/roadmap.hpp"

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

// A real scene for the planners: a gantry camera under two slabs that hide the target above
// them, and a 20-node joint-space roadmap (k 4, seed 3) of it.
class TwoSlabGantryTest : public OccludedTargetTest {
 protected:
  TwoSlabGantryTest()
      : OccludedTargetTest({{"a", geometry::make_box({-1.0, -0.2, 1.15}, {-0.3, 0.2, 1.25})},
                            {"b", geometry::make_box({0.3, 0.3, 1.15}, {1.0, 0.7, 1.25})}},
                           {0.0, 0.0, 2.2}),
        robot_(gantry_robot({.xy_range = 1.2, .z_lower = 0.0, .z_upper = 0.4})),
        checker_(robot_, {}, {}) {
    planning::RoadmapBuildOptions options;
    options.parameters.nodes = 20;
    options.parameters.k = 4;
    options.parameters.metric = planning::NeighbourMetric::joint_space;
    options.parameters.seed = 3;
    roadmap_ = planning::build_roadmap(robot_, checker_, {}, {}, options).roadmap;
  }
  planning::RobotModel robot_;
  planning::CollisionChecker checker_;
  planning::Roadmap roadmap_;
};

}  // namespace sightline::test
