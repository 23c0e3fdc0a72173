// Helpers shared by the subcommand sources.

#include "command_support.hpp"

#include <algorithm>
#include <chrono>
#include <ostream>

#include "sightline/files/text_input.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::apps::internal {

Eigen::VectorXd configuration(const planning::RobotModel& robot, const std::string& text,
                              const std::string& option) {
  const Eigen::VectorXd q = parse_vector(text, option);
  robot.check_configuration(q, option + " '" + text + "'");
  return q;
}

void check_file_outputs(const std::vector<std::filesystem::path>& inputs,
                        const std::vector<std::filesystem::path>& outputs) {
  check_outputs_distinct(inputs, outputs);
  for (const auto& o : outputs) check_file_output(o);
}

nlohmann::json segments_json(const planning::MotionVisibility& motion) {
  nlohmann::json segments = nlohmann::json::array();
  for (const auto& s : motion.segments) {
    segments.push_back({{"tau", {s.tau_begin, s.tau_end}},
                        {"label", planning::to_string(s.label)},
                        {"arc_length", s.arc_length}});
  }
  return segments;
}

double milliseconds_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

BuiltBoundary build_boundary(const SceneArguments& args, std::ostream& diagnostics) {
  if (args.targets_W.empty()) throw InputError("no target given (--target X,Y,Z)");
  auto loaded = load_occluders(args.meshes);
  for (const auto& l : loaded) {
    for (const auto& d : l.diagnostics) diagnostics << "warning: " << d << '\n';
  }
  std::vector<geometry::Occluder> occluders;
  for (const auto& l : loaded) occluders.push_back(l.occluder);
  const auto start = Clock::now();
  geometry::OcclusionBoundary boundary(std::move(occluders), args.targets_W, args.boundary);
  return {std::move(loaded), std::move(boundary), milliseconds_since(start)};
}

nlohmann::json occluders_json(const std::vector<LoadedOccluder>& loaded) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& l : loaded) {
    list.push_back({{"id", l.occluder.id},
                    {"file", l.file.string()},
                    {"triangles", l.occluder.mesh.triangles.size()},
                    {"closed", l.closed},
                    {"diagnostics", l.diagnostics}});
  }
  return list;
}

}  // namespace sightline::apps::internal
