// The distance field cached in a scene folder (see the header).

#include "sightline/files/field_cache.hpp"

#include <cstring>
#include <fstream>
#include <limits>

#include "sightline/files/sphere_cache.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::apps {

std::filesystem::path scene_field_file(const std::filesystem::path& scene) {
  return scene / "distance_field.sldf";
}

std::shared_ptr<const planning::DistanceField> read_scene_field(
    const std::filesystem::path& scene) {
  const auto file = scene_field_file(scene);
  std::error_code ec;
  if (scene.empty() || !std::filesystem::is_regular_file(file, ec)) return nullptr;
  std::ifstream in(file, std::ios::binary);
  if (!in) return nullptr;
  try {
    // The fingerprint is checked by CollisionChecker against the obstacles it is given; read
    // the one the file records.
    char head[8 + 4 + 8];
    if (!in.read(head, sizeof head)) return nullptr;
    std::uint64_t recorded = 0;
    std::memcpy(&recorded, head + 12, sizeof recorded);
    in.seekg(0);
    return std::make_shared<const planning::DistanceField>(
        planning::DistanceField::read(in, file.string(), recorded));
  } catch (const InputError&) {
    return nullptr;
  }
}

bool save_scene_field(const std::filesystem::path& scene,
                      const planning::CollisionChecker& checker) {
  const auto field = checker.field();
  if (scene.empty() || !field || checker.field_reused()) return false;
  try {
    write_file_atomically(scene_field_file(scene), [&](std::ostream& out) { field->write(out); });
    return true;
  } catch (const InputError&) {
    return false;
  }
}

planning::CollisionChecker scene_checker(
    const planning::RobotModel& robot, planning::Environment environment,
    const std::vector<std::pair<std::string, std::string>>& allowed_pairs,
    planning::CollisionMethod method, const std::filesystem::path& scene) {
  environment.field = read_scene_field(scene);
  planning::CollisionChecker checker(robot, std::move(environment),
                                     {.allowed_pairs = allowed_pairs,
                                      .method = method,
                                      .sphere_model = cached_spheres(robot, method)});
  save_scene_field(scene, checker);
  save_sphere_cache(checker);
  return checker;
}

}  // namespace sightline::apps
