// The distance field cached in a scene folder (see the header).

#include "sightline/files/field_cache.hpp"

#include <octomap/OcTree.h>

#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "sightline/files/robot_files.hpp"
#include "sightline/files/scene_inputs.hpp"
#include "sightline/files/sphere_cache.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::apps {
namespace {

bool write_field(const std::filesystem::path& scene, const planning::DistanceField& field) {
  if (scene.empty()) return false;
  try {
    write_file_atomically(scene_field_file(scene), [&](std::ostream& out) { field.write(out); });
    return true;
  } catch (const InputError&) {
    return false;
  }
}

}  // namespace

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

planning::FieldObstacles field_obstacles(const planning::Environment& environment) {
  return planning::field_obstacles(environment, planning::checked_octree(environment));
}

const char* to_string(FieldReport::How how) {
  switch (how) {
    case FieldReport::How::none:
      return "none";
    case FieldReport::How::reused:
      return "reused";
    case FieldReport::How::updated:
      return "updated";
    case FieldReport::How::built:
      return "built";
    case FieldReport::How::carried:
      return "carried";
  }
  return "none";
}

std::string to_text(const FieldReport& report) {
  std::ostringstream s;
  switch (report.how) {
    case FieldReport::How::none:
      return "none yet (built by the first command that checks collisions)";
    case FieldReport::How::reused:
      return "unchanged";
    case FieldReport::How::updated:
      s << "updated locally, " << report.cells_written << " cells of " << report.cells;
      return s.str();
    case FieldReport::How::built:
      s << "built anew (" << report.cells << " cells)";
      return s.str();
    case FieldReport::How::carried:
      return "carried over (it was built with obstacles besides the scene's, such as --env "
             "files); the first command that checks collisions with them updates it locally";
  }
  return "none";
}

std::shared_ptr<const planning::DistanceField> field_for(
    const planning::Environment& environment,
    const std::shared_ptr<const planning::DistanceField>& earlier,
    const planning::DistanceField::Options& options, FieldReport* report) {
  const planning::FieldObstacles now = field_obstacles(environment);
  auto cells = [](const planning::DistanceField& f) {
    return static_cast<std::uint64_t>(f.size()[0] * f.size()[1] * f.size()[2]);
  };
  if (earlier && earlier->fingerprint() == planning::DistanceField::fingerprint(now, options)) {
    if (report) *report = {FieldReport::How::reused, 0, cells(*earlier)};
    return earlier;
  }
  if (!earlier) {
    auto field = std::make_shared<const planning::DistanceField>(now, options);
    if (report) *report = {FieldReport::How::built, cells(*field), cells(*field)};
    return field;
  }
  planning::DistanceField::UpdateStats stats;
  auto field =
      std::make_shared<const planning::DistanceField>(earlier->updated(now, options, &stats));
  if (report) {
    *report = {stats.local ? FieldReport::How::updated : FieldReport::How::built,
               stats.local ? stats.cells_written : cells(*field), cells(*field)};
  }
  return field;
}

namespace {

FieldReport update_scene_field_or_throw(
    planning::Environment old_environment,
    const std::shared_ptr<const planning::DistanceField>& old_field,
    const std::filesystem::path& new_scene) {
  const planning::DistanceField::Options options = planning::CollisionChecker::Options{}.field;
  // Which environment the old field was built for: the old folder alone, its octree's unknown
  // space free or occupied (as `--unknown occupied` sets it).
  bool matched = false, occupied = false;
  for (const bool fill : {false, true}) {
    if (fill) {
      if (!old_environment.octree) break;
      treat_unknown_as_occupied(old_environment);
    }
    if (old_field->fingerprint() ==
        planning::DistanceField::fingerprint(field_obstacles(old_environment), options)) {
      matched = true;
      occupied = fill;
      break;
    }
  }
  if (!matched) {
    if (!write_field(new_scene, *old_field)) return {};
    return {FieldReport::How::carried, 0, 0};
  }
  planning::Environment now = environment_of({}, new_scene);
  if (occupied) {
    if (!now.octree) return {};
    treat_unknown_as_occupied(now);
  }
  FieldReport report;
  const auto field = field_for(now, old_field, options, &report);
  if (!write_field(new_scene, *field)) return {};
  return report;
}

}  // namespace

FieldReport update_scene_field(planning::Environment old_environment,
                               const std::shared_ptr<const planning::DistanceField>& old_field,
                               const std::filesystem::path& new_scene) {
  if (!old_field) return {};
  try {
    return update_scene_field_or_throw(std::move(old_environment), old_field, new_scene);
  } catch (const InputError&) {
    return {};  // the field is a cache: the first command that checks collisions builds it
  }
}

planning::CollisionChecker scene_checker(
    const planning::RobotModel& robot, planning::Environment environment,
    const std::vector<std::pair<std::string, std::string>>& allowed_pairs,
    planning::CollisionMethod method, const std::filesystem::path& scene, FieldReport* report) {
  const planning::CollisionChecker::Options options{.allowed_pairs = allowed_pairs,
                                                    .method = method,
                                                    .sphere_model = cached_spheres(robot, method)};
  const auto cached = read_scene_field(scene);
  FieldReport made;
  // A cached field: reused when fresh, else updated locally (or built anew) here; without one
  // the checker builds it.
  if (cached && method == planning::CollisionMethod::field)
    environment.field = field_for(environment, cached, options.field, &made);
  planning::CollisionChecker checker(robot, std::move(environment), options);
  const auto field = checker.field();
  if (field && field != cached) {
    if (!checker.field_reused()) {  // the checker built it
      const auto n =
          static_cast<std::uint64_t>(field->size()[0] * field->size()[1] * field->size()[2]);
      made = {FieldReport::How::built, n, n};
    }
    write_field(scene, *field);
  }
  if (report) *report = made;
  save_sphere_cache(checker);
  return checker;
}

}  // namespace sightline::apps
