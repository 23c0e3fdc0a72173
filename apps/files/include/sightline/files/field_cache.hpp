#pragma once
/// @file
/// The environment's distance field (planning/distance_field.hpp) cached in a scene folder:
///
///     SCENE/distance_field.sldf
///
/// written by the first command that builds a checker for the scene (roadmap build, plan,
/// replan) and reused by the next ones. The file records the fingerprint of the obstacles it
/// was built from (the scene's meshes, its octree as checked, the unknown-space mode, any --env
/// obstacles) and of the field options; CollisionChecker uses a cached field only when that
/// fingerprint is the one of the obstacles and options now, and otherwise builds a new one,
/// which then replaces the file. A stale, damaged or foreign file is never used.

#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sightline/planning/collision.hpp"

namespace sightline::apps {

/// SCENE/distance_field.sldf.
[[nodiscard]] std::filesystem::path scene_field_file(const std::filesystem::path& scene);

/// The cached field of the scene folder, or null when there is none or it cannot be read (a
/// damaged file counts as none: the checker builds a new field and the file is replaced).
[[nodiscard]] std::shared_ptr<const planning::DistanceField> read_scene_field(
    const std::filesystem::path& scene);

/// Writes the checker's field into the scene folder atomically (geometry/atomic_file.hpp), unless
/// it was the cached one or the checker has none. Returns whether it wrote. A folder that cannot
/// be written is not an error (the field is a cache): returns false.
bool save_scene_field(const std::filesystem::path& scene,
                      const planning::CollisionChecker& checker);

/// The collision checker of a command run on `scene` (may be empty): the scene folder's cached
/// field (used only when it is of these obstacles) and the robot's cached spheres, each saved
/// when the checker had to build it (a failed save is skipped).
[[nodiscard]] planning::CollisionChecker scene_checker(
    const planning::RobotModel& robot, planning::Environment environment,
    const std::vector<std::pair<std::string, std::string>>& allowed_pairs,
    planning::CollisionMethod method, const std::filesystem::path& scene);

}  // namespace sightline::apps
