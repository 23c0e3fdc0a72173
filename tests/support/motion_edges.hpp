#pragma once
// Motions like bench/planning_bench.cpp's edge sets, for the motion evaluator's tests.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <random>
#include <utility>
#include <vector>

#include "sightline/planning/roadmap.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::test {

/// A configuration drawn uniformly within the joint limits.
inline Eigen::VectorXd random_configuration(const planning::RobotModel& robot, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd q(robot.dof());
  for (std::size_t i = 0; i < robot.dof(); ++i) {
    const auto& j = robot.joints()[i];
    q[static_cast<Eigen::Index>(i)] = j.lower + (j.upper - j.lower) * u(rng);
  }
  return q;
}

/// The benchmark's two sets (seed 2012): 200 short random motions, then each of the first 40 of
/// 600 random configurations with `target` in the camera's view joined to the one whose sensor
/// is nearest its own (long joint motions that cross the boundary about 3 times).
inline std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> benchmark_like_edges(
    const planning::RobotModel& robot, const Eigen::Vector3d& target) {
  std::mt19937 rng(2012);
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> edges;
  for (int n = 0; n < 200; ++n) {
    const Eigen::VectorXd qa = random_configuration(robot, rng);
    edges.emplace_back(qa, qa + 0.15 * (random_configuration(robot, rng) - qa));
  }
  const auto screen = planning::target_in_view(robot, target);
  std::vector<Eigen::VectorXd> nodes;
  std::vector<Eigen::Vector3d> p;
  while (nodes.size() < 600) {
    const Eigen::VectorXd q = random_configuration(robot, rng);
    const Eigen::Isometry3d X = robot.sensor_pose(q);
    if (!screen(q, X)) continue;
    nodes.push_back(q);
    p.push_back(X.translation());
  }
  for (std::size_t i = 0; i < 40; ++i) {
    std::size_t nearest = i == 0 ? 1 : 0;
    for (std::size_t j = 0; j < nodes.size(); ++j) {
      if (j != i && (p[j] - p[i]).squaredNorm() < (p[nearest] - p[i]).squaredNorm()) nearest = j;
    }
    edges.emplace_back(nodes[i], nodes[nearest]);
  }
  return edges;
}

}  // namespace sightline::test
