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
///
/// A stale field is not thrown away: the file also records the obstacles' parts (a digest and a
/// bounding box per mesh and per chunk of octree leaves, DistanceField::Part), so that the field
/// of the obstacles now is made from it by a local update (DistanceField::updated) where the
/// parts differ, equal bit for bit to a field built anew. `sightline scene update` makes the new
/// folder's field that way from the old folder's (update_scene_field).

#include <cstdint>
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

/// The obstacles CollisionChecker builds its distance field from for `environment`: the meshes
/// in order, then the occupied leaves of the octree as checked (unknown space of
/// unknown_region filled when Unknown::occupied). Points into environment.meshes.
[[nodiscard]] planning::FieldObstacles field_obstacles(const planning::Environment& environment);

/// How a field came to be.
struct FieldReport {
  enum class How {
    none,     ///< no field made (no earlier field to update)
    reused,   ///< the earlier field was of these obstacles already
    updated,  ///< updated locally from the earlier field
    built,    ///< built anew (no local update possible: another grid or other options)
    carried,  ///< scene update: the old field copied, stale, for a later command to update
  } how = How::none;
  std::uint64_t cells_written = 0;  ///< cells recomputed (updated) or built
  std::uint64_t cells = 0;          ///< cells of the field
};

/// "updated locally, N cells of M", "built anew (M cells)", "unchanged", "carried over (...)",
/// "none yet (...)".
[[nodiscard]] std::string to_text(const FieldReport& report);
/// "none", "reused", "updated", "built", "carried".
[[nodiscard]] const char* to_string(FieldReport::How how);

/// The field of `environment`'s obstacles with these options, made from `earlier` (null, stale
/// or fresh): `earlier` itself when fresh, else its local update (built anew when none is
/// possible), else (no `earlier`) built anew.
[[nodiscard]] std::shared_ptr<const planning::DistanceField> field_for(
    const planning::Environment& environment,
    const std::shared_ptr<const planning::DistanceField>& earlier,
    const planning::DistanceField::Options& options, FieldReport* report = nullptr);

/// `sightline scene update`: the field of the updated folder `new_scene`, made by a local update
/// of the old folder's field `old_field` (read before an in-place update replaced it) and saved
/// in `new_scene`. `old_environment` is the old folder's (environment_of({}, old folder)); the
/// old field is updated when it was the one of that folder alone, with the octree's unknown space
/// free or occupied (the same mode is used for the new folder). A field built with other
/// obstacles besides (--env files) is copied into the new folder as it is (How::carried): stale
/// there, never used as it is, it is updated locally by the first command that checks
/// collisions with those obstacles (scene_checker). Without an old field nothing is made
/// (How::none). A failure (the new folder unreadable, a failed save) is skipped (How::none).
FieldReport update_scene_field(planning::Environment old_environment,
                               const std::shared_ptr<const planning::DistanceField>& old_field,
                               const std::filesystem::path& new_scene);

/// The collision checker of a command run on `scene` (may be empty): the scene folder's cached
/// field (used when it is of these obstacles, updated locally when it is stale, see field_for)
/// and the robot's cached spheres, each saved when it was not the cached one (a failed save is
/// skipped). `report`, when given, says how the field came to be.
[[nodiscard]] planning::CollisionChecker scene_checker(
    const planning::RobotModel& robot, planning::Environment environment,
    const std::vector<std::pair<std::string, std::string>>& allowed_pairs,
    planning::CollisionMethod method, const std::filesystem::path& scene,
    FieldReport* report = nullptr);

}  // namespace sightline::apps
