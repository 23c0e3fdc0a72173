#pragma once
// Helpers of the perception tests: the shared real scans, simulated workcell scans, and the
// visibility comparison between a reconstructed and a ground-truth scene.

#include <filesystem>
#include <optional>
#include <vector>

#include "scenes.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/perception/scene_build.hpp"
#include "sightline/perception/simulator.hpp"

namespace sightline::test {

/// ${SIGHTLINE_SOURCE_DIR}/../shared/data/scans when it exists.
inline std::optional<std::filesystem::path> shared_scans_dir() {
  const std::filesystem::path dir =
      std::filesystem::path(SIGHTLINE_SOURCE_DIR) / ".." / "shared" / "data" / "scans";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return std::nullopt;
  return dir;
}

inline std::vector<geometry::TriangleMesh> meshes_of(
    const std::vector<geometry::Occluder>& occluders) {
  std::vector<geometry::TriangleMesh> out;
  for (const auto& o : occluders) out.push_back(o.mesh);
  return out;
}

/// Scans of the meshes from cameras at `eyes` looking at `at`, a little noise, seeded.
inline std::vector<perception::Scan> simulate_views(
    const std::vector<geometry::TriangleMesh>& meshes, const std::vector<Eigen::Vector3d>& eyes,
    const Eigen::Vector3d& at, double noise = 0.002) {
  std::vector<perception::Scan> scans;
  perception::DepthCamera camera;
  camera.noise_sigma = noise;
  camera.dropout = 0.02;
  for (std::size_t k = 0; k < eyes.size(); ++k) {
    camera.seed = 100 + k;
    scans.push_back(perception::simulate_scan(meshes, camera, perception::look_at(eyes[k], at)));
  }
  return scans;
}

inline std::vector<geometry::Occluder> occluders_of(const perception::BuiltScene& built) {
  std::vector<geometry::Occluder> out;
  for (const auto& o : built.objects) {
    if (o.occludes) out.push_back(o.occluder);
  }
  return out;
}

struct Agreement {
  std::size_t compared = 0, agreed = 0;
  [[nodiscard]] double fraction() const {
    return compared == 0 ? 0.0 : static_cast<double>(agreed) / static_cast<double>(compared);
  }
};

/// Visibility of the scene's first target from seeded random points farther than `margin` from
/// the ground-truth boundary: reconstruction vs ground truth (ray-cast oracles).
inline Agreement visibility_agreement(const TestScene& truth,
                                      const std::vector<geometry::Occluder>& rebuilt,
                                      std::size_t samples, double margin = 0.03) {
  const geometry::OcclusionBoundary boundary(truth.occluders, truth.targets, {});
  const geometry::LineOfSightOracle truth_oracle(truth.occluders);
  const geometry::LineOfSightOracle rebuilt_oracle(rebuilt);
  PointSampler sampler(truth, boundary.options().radius, 7);
  Agreement a;
  const Eigen::Vector3d t = truth.targets[0];
  while (a.compared < samples) {
    const Eigen::Vector3d p = sampler.next();
    if (boundary.distance(p, 0) <= margin) continue;
    ++a.compared;
    a.agreed += truth_oracle.occluded(p, t) == rebuilt_oracle.occluded(p, t) ? 1 : 0;
  }
  return a;
}

}  // namespace sightline::test
