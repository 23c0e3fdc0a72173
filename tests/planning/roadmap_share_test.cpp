// RoadmapBuildOptions::share, the hook that lets MPI ranks share a roadmap build's collision
// checks: a build whose checks run in several blocks, in any order, is the build without it.
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "../support/robots.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/planning/edge_weights.hpp"
#include "sightline/planning/roadmap.hpp"

namespace sightline::planning {
namespace {

// The inline 3-joint arm beside a crate: the local rule leaves components that bridges join.
struct Cell {
  RobotModel robot =
      RobotModel::from_urdf_string(test::kInlineUrdf, "inline.urdf", ".", test::mount_on("tool0"));
  Environment environment = [] {
    Environment env;
    env.meshes.push_back({"crate", geometry::make_box({0.25, -0.15, 0.0}, {0.45, 0.15, 0.45})});
    return env;
  }();
  CollisionChecker checker{robot, environment, {}};

  RoadmapBuildResult build(const ShareWork& share) const {
    RoadmapBuildOptions options;
    options.parameters.nodes = 150;
    options.parameters.k = 6;
    options.parameters.metric = NeighbourMetric::local;
    options.parameters.seed = 5;
    options.threads = 2;
    options.share = share;
    return build_roadmap(robot, checker, environment, {}, options);
  }
};

TEST(RoadmapShare, ChecksInBlocksInAnyOrderBuildTheSameRoadmap) {
  const Cell cell;
  const auto plain = cell.build({});
  ASSERT_GT(plain.stats.bridge_edges, 0u) << "the case should exercise the bridges' batches";
  for (const std::size_t blocks : {1u, 2u, 3u, 7u}) {
    std::size_t calls = 0, checked = 0;
    const ShareWork share = [&](std::size_t count, const auto& run) {
      ++calls;
      // Like ranks: contiguous blocks (empty ones too), run here last block first.
      std::vector<std::string> out(blocks);
      for (std::size_t b = blocks; b-- > 0;) {
        out[b] = run(count * b / blocks, count * (b + 1) / blocks);
        checked += out[b].size();
      }
      return out;
    };
    const auto shared = cell.build(share);
    EXPECT_EQ(roadmap_digest(shared.roadmap), roadmap_digest(plain.roadmap)) << blocks;
    EXPECT_EQ(shared.stats.bridge_edges, plain.stats.bridge_edges);
    EXPECT_GE(calls, 2u) << "the candidates and at least one batch of bridges";
    EXPECT_EQ(checked, plain.stats.candidate_edges + plain.stats.bridge_checks);
  }
}

TEST(RoadmapShare, AShareThatFailsFailsTheBuild) {
  const Cell cell;
  const ShareWork failing = [](std::size_t, const auto&) -> std::vector<std::string> {
    throw std::runtime_error("rank 1 of 2: killed");
  };
  EXPECT_THROW((void)cell.build(failing), std::runtime_error);
  // A share that loses verdicts is refused, not used.
  const ShareWork short_one = [](std::size_t count, const auto& run) {
    return std::vector<std::string>{run(0, count / 2)};
  };
  EXPECT_THROW((void)cell.build(short_one), std::logic_error);
}

}  // namespace
}  // namespace sightline::planning
