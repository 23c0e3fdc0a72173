#pragma once
/// @file
/// The robot's covering spheres (planning/sphere_model.hpp) cached per robot, per user:
///
///     CACHE/spheres/FINGERPRINT.slsp
///
/// CACHE is $XDG_CACHE_HOME/sightline, else $HOME/.cache/sightline (the XDG base directory
/// rule). Per user rather than beside the robot: the spheres depend on the robot alone (its
/// collision shapes, the mesh contents and the cover options), so every scene and roadmap of a
/// robot shares them, and a robot's folder is often read-only or under version control
/// (datasets/robots in this repository), where a cache file does not belong. The file name is
/// the fingerprint (16 hex digits), so several robots and option sets live side by side; the
/// file records the fingerprint again, its format version and a checksum. A file whose
/// fingerprint, version or checksum does not match is never used (read_sphere_cache returns
/// null and the checker makes the spheres anew, which then replace it). Writes are atomic
/// (temporary file and rename; geometry/atomic_file.hpp): a failed write leaves no partial file
/// and is not an error (the cache is an optimisation).

#include <cstdint>
#include <filesystem>
#include <memory>

#include "sightline/planning/collision.hpp"
#include "sightline/planning/sphere_model.hpp"

namespace sightline::apps {

/// $XDG_CACHE_HOME/sightline/spheres, else $HOME/.cache/sightline/spheres; empty when neither
/// variable is set (no cache).
[[nodiscard]] std::filesystem::path sphere_cache_dir();

/// DIR/FINGERPRINT.slsp (16 lower-case hex digits).
[[nodiscard]] std::filesystem::path sphere_cache_file(const std::filesystem::path& dir,
                                                      std::uint64_t fingerprint);

/// The cached spheres of the robot with these options, or null when there are none or the file
/// is stale or damaged. Reads the robot's meshes (for the fingerprint).
[[nodiscard]] std::shared_ptr<const planning::SphereModel> read_sphere_cache(
    const planning::RobotModel& robot, const planning::SphereCoverOptions& options,
    const std::filesystem::path& dir = sphere_cache_dir());

/// read_sphere_cache for CollisionMethod::field (with the default cover options, as the commands
/// use), null for CollisionMethod::fcl (no spheres, and no meshes read for a fingerprint).
[[nodiscard]] std::shared_ptr<const planning::SphereModel> cached_spheres(
    const planning::RobotModel& robot, planning::CollisionMethod method,
    const std::filesystem::path& dir = sphere_cache_dir());

/// Writes the checker's spheres into the cache unless they came from it (or the checker has
/// none). Returns whether it wrote; a cache that cannot be written returns false.
bool save_sphere_cache(const planning::CollisionChecker& checker,
                       const std::filesystem::path& dir = sphere_cache_dir());

}  // namespace sightline::apps
