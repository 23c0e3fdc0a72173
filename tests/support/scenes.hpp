#pragma once
// Occluder scenes shaped after the thesis's experiments (chapter 6), built from their
// descriptions. Shared by tests, benchmarks and the bundled example.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>
#include <string>
#include <vector>

#include "sightline/geometry/scene.hpp"

namespace sightline::test {

struct TestScene {
  std::string name;
  std::vector<geometry::Occluder> occluders;
  std::vector<Eigen::Vector3d> targets;
  Eigen::AlignedBox3d sample_box;  // where random query points are drawn
};

/// A 40 cm box, target off every face plane.
TestScene box_scene();
/// Experiment 3: a 70x70 cm, 1 cm thick panel with a squared-off "S" cut-out (15 cm outer
/// channels, 10 cm middle), target 0.6 m above it.
TestScene s_panel_scene();
/// Experiment 1: a car-body-like shell of 4 cm slabs with window and door openings, target
/// inside.
TestScene car_body_scene();
/// A U-shaped prism seen from above and aside, so that one edge-connected front-face component
/// shadows itself (rays enter it twice).
TestScene u_shape_scene();
/// Experiment 4: three separate rectangular panels whose shadows overlap.
TestScene three_panels_scene();
/// The S panel and a box with two targets.
TestScene two_targets_scene();

std::vector<TestScene> all_scenes();

/// Seeded random points in a scene's sample box, within 0.9 * radius of every target (the
/// region a boundary of that radius describes).
class PointSampler {
 public:
  PointSampler(const TestScene& scene, double radius, unsigned seed)
      : scene_(scene), radius_(radius), rng_(seed) {}
  Eigen::Vector3d next() {
    for (;;) {
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) {
        p[k] = std::uniform_real_distribution<double>(scene_.sample_box.min()[k],
                                                      scene_.sample_box.max()[k])(rng_);
      }
      bool inside = true;
      for (const auto& t : scene_.targets) inside = inside && (p - t).norm() < 0.9 * radius_;
      if (inside) return p;
    }
  }

 private:
  const TestScene& scene_;
  double radius_;
  std::mt19937 rng_;
};

}  // namespace sightline::test
