// The robot's spheres cached per user (see the header).

#include "sightline/files/sphere_cache.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::apps {

std::filesystem::path sphere_cache_dir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg != nullptr && *xdg == '/') return std::filesystem::path(xdg) / "sightline" / "spheres";
  const char* home = std::getenv("HOME");
  if (home != nullptr && *home == '/')
    return std::filesystem::path(home) / ".cache" / "sightline" / "spheres";
  return {};
}

std::filesystem::path sphere_cache_file(const std::filesystem::path& dir,
                                        std::uint64_t fingerprint) {
  char name[32];
  std::snprintf(name, sizeof name, "%016llx.slsp", static_cast<unsigned long long>(fingerprint));
  return dir / name;
}

std::shared_ptr<const planning::SphereModel> read_sphere_cache(
    const planning::RobotModel& robot, const planning::SphereCoverOptions& options,
    const std::filesystem::path& dir) {
  if (dir.empty()) return nullptr;
  const std::uint64_t expected = planning::sphere_model_fingerprint(robot, options);
  const auto file = sphere_cache_file(dir, expected);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return nullptr;
  std::ifstream in(file, std::ios::binary);
  if (!in) return nullptr;
  try {
    auto model = planning::read_sphere_model(in, file.string(), expected);
    if (model.links.size() != robot.links().size()) return nullptr;
    return std::make_shared<const planning::SphereModel>(std::move(model));
  } catch (const InputError&) {
    return nullptr;  // stale or damaged: made anew, and the file replaced
  }
}

std::shared_ptr<const planning::SphereModel> cached_spheres(const planning::RobotModel& robot,
                                                            planning::CollisionMethod method,
                                                            const std::filesystem::path& dir) {
  if (method != planning::CollisionMethod::field) return nullptr;
  return read_sphere_cache(robot, {}, dir);
}

bool save_sphere_cache(const planning::CollisionChecker& checker,
                       const std::filesystem::path& dir) {
  const auto model = checker.sphere_model();
  if (dir.empty() || !model || checker.sphere_model_reused()) return false;
  try {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) return false;
    write_file_atomically(sphere_cache_file(dir, model->fingerprint),
                          [&](std::ostream& out) { planning::write_sphere_model(out, *model); });
    return true;
  } catch (const InputError&) {  // FileError included
    return false;
  } catch (const std::filesystem::filesystem_error&) {
    return false;
  }
}

}  // namespace sightline::apps
