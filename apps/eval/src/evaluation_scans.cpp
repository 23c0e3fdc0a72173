// sightline eval: the occluders perception builds from a trial's recorded scans.

#include "evaluation_output.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/perception/scene_build.hpp"

namespace sightline::apps {

std::vector<geometry::Occluder> occluders_from_scans(
    const std::vector<std::filesystem::path>& files, const Experiment::Perception& options,
    const CancelHook& cancelled) {
  std::vector<perception::Scan> scans;
  for (const auto& f : files) {
    throw_if_cancelled(cancelled);
    scans.push_back(perception::load_pcd(f));  // poses from VIEWPOINT
  }
  perception::SceneBuildOptions build = options;  // the experiment's perception section
  build.cancelled = cancelled;
  std::vector<geometry::Occluder> occluders;
  for (auto& object : perception::build_scene(scans, build).objects) {
    if (object.occludes) occluders.push_back(std::move(object.occluder));
  }
  return occluders;
}

}  // namespace sightline::apps
