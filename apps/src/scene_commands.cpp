#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "command_support.hpp"
#include "sightline/apps/commands.hpp"
#include "sightline/apps/text_input.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline::apps {
namespace {

using internal::to_json;

using geometry::OcclusionBoundary;
using Clock = std::chrono::steady_clock;

double milliseconds_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct BuiltScene {
  std::vector<LoadedOccluder> loaded;
  OcclusionBoundary boundary;
  double build_ms;
};

BuiltScene build_scene(const SceneArguments& args, std::ostream& diagnostics) {
  if (args.targets_W.empty()) throw InputError("no target given (--target X,Y,Z)");
  auto loaded = load_occluders(args.meshes);
  for (const auto& l : loaded) {
    for (const auto& d : l.diagnostics) diagnostics << "warning: " << d << '\n';
  }
  std::vector<geometry::Occluder> occluders;
  for (const auto& l : loaded) occluders.push_back(l.occluder);
  const auto start = Clock::now();
  OcclusionBoundary boundary(std::move(occluders), args.targets_W, args.boundary);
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

// A distinct colour per face kind, so MeshLab shows the parts apart.
geometry::FaceColour colour_of(OcclusionBoundary::FaceKind kind) {
  switch (kind) {
    case OcclusionBoundary::FaceKind::front:
      return {230, 180, 40};
    case OcclusionBoundary::FaceKind::separating:
      return {70, 130, 220};
    case OcclusionBoundary::FaceKind::cap:
      return {160, 160, 160};
  }
  return {};
}

}  // namespace

std::vector<LoadedOccluder> load_occluders(const std::vector<std::filesystem::path>& meshes) {
  if (meshes.empty()) throw InputError("no occluder mesh given (--mesh FILE)");
  std::vector<LoadedOccluder> out;
  std::map<std::string, int> seen;
  for (const auto& file : meshes) {
    auto validated = geometry::read_mesh(file);
    std::string id = file.stem().string();
    if (const int n = ++seen[id]; n > 1) id += "#" + std::to_string(n);
    LoadedOccluder l{file, {id, std::move(validated.mesh)}, validated.closed, {}};
    for (const auto& d : validated.diagnostics) l.diagnostics.push_back(d.message);
    out.push_back(std::move(l));
  }
  return out;
}

int run_boundary(const BoundaryArguments& args, std::ostream& out, std::ostream& diagnostics) {
  internal::check_file_outputs(args.scene.meshes, {args.out.value_or(std::filesystem::path())});
  const BuiltScene scene = build_scene(args.scene, diagnostics);
  const auto stats = scene.boundary.stats();
  if (args.out) {
    const auto surface = scene.boundary.surface();
    if (geometry::mesh_format_from_path(*args.out) == geometry::MeshFormat::ply) {
      std::vector<geometry::FaceColour> colours;
      for (const auto kind : surface.kinds) colours.push_back(colour_of(kind));
      geometry::write_coloured_ply(*args.out, surface.mesh, colours);
    } else {
      geometry::write_mesh(*args.out, surface.mesh);
    }
  }
  if (args.json) {
    nlohmann::json targets = nlohmann::json::array();
    for (const auto& t : args.scene.targets_W) targets.push_back(to_json(t));
    nlohmann::json j{{"occluders", occluders_json(scene.loaded)},
                     {"targets", targets},
                     {"radius", args.scene.boundary.radius},
                     {"caps", args.scene.boundary.caps},
                     {"components", stats.components},
                     {"front_faces", stats.front_faces},
                     {"separating_faces", stats.separating_faces},
                     {"cap_faces", stats.cap_faces},
                     {"polygons", stats.polygons()},
                     {"triangles", stats.triangles},
                     {"build_ms", scene.build_ms}};
    j["output"] = args.out ? nlohmann::json(args.out->string()) : nlohmann::json(nullptr);
    out << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
    return 0;
  }
  std::size_t occluder_triangles = 0;
  for (const auto& l : scene.loaded) occluder_triangles += l.occluder.mesh.triangles.size();
  out << "occluders: " << scene.loaded.size() << " (" << occluder_triangles
      << " triangles), targets: " << args.scene.targets_W.size() << "\n"
      << "boundary: " << stats.components << " components, " << stats.polygons() << " polygons ("
      << stats.front_faces << " front faces, " << stats.separating_faces << " separating faces, "
      << stats.cap_faces << " cap faces; " << stats.triangles << " triangles)\n"
      << "build time: " << scene.build_ms << " ms\n";
  if (args.out) out << "wrote " << args.out->string() << '\n';
  return 0;
}

int run_classify(const ClassifyArguments& args, std::ostream& out, std::ostream& diagnostics) {
  auto inputs = args.scene.meshes;
  inputs.push_back(args.points);
  internal::check_file_outputs(inputs, {args.out.value_or(std::filesystem::path())});
  const auto points = read_points_csv(args.points);
  const BuiltScene scene = build_scene(args.scene, diagnostics);
  const auto& targets = args.scene.targets_W;
  const double radius = args.scene.boundary.radius;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t t = 0; t < targets.size(); ++t) {
      const double d = (points[i] - targets[t]).norm();
      if (d >= radius) {
        std::ostringstream msg;
        msg << args.points.string() << ": point " << i + 1 << " is " << d << " m from target " << t
            << ", outside the boundary radius " << radius << " m (raise --radius)";
        throw InputError(msg.str());
      }
    }
  }

  const auto start = Clock::now();
  std::ostringstream csv;
  csv.precision(17);
  csv << "x,y,z,visible,distance";
  if (targets.size() > 1) {
    for (std::size_t t = 0; t < targets.size(); ++t) csv << ",visible_" << t;
  }
  csv << '\n';
  nlohmann::json rows = nlohmann::json::array();
  std::size_t visible_count = 0;
  for (const auto& p : points) {
    std::vector<int> per_target;
    bool all = true;
    for (std::size_t t = 0; t < targets.size(); ++t) {
      per_target.push_back(scene.boundary.visible(p, t) ? 1 : 0);
      all = all && per_target.back() == 1;
    }
    const double distance = scene.boundary.distance(p);
    visible_count += all ? 1 : 0;
    csv << p.x() << ',' << p.y() << ',' << p.z() << ',' << (all ? 1 : 0) << ',' << distance;
    if (targets.size() > 1) {
      for (int v : per_target) csv << ',' << v;
    }
    csv << '\n';
    if (args.json && !args.out) {
      rows.push_back({{"point", to_json(p)},
                      {"visible", all},
                      {"distance", distance},
                      {"per_target", per_target}});
    }
  }
  const double classify_ms = milliseconds_since(start);
  if (args.out) {
    write_file_atomically(*args.out, [&](std::ostream& os) { os << csv.str(); });
  }
  if (args.json) {
    nlohmann::json j{{"occluders", occluders_json(scene.loaded)},
                     {"points", points.size()},
                     {"visible", visible_count},
                     {"occluded", points.size() - visible_count},
                     {"build_ms", scene.build_ms},
                     {"classify_ms", classify_ms}};
    if (args.out) {
      j["output"] = args.out->string();
    } else {
      j["rows"] = rows;
    }
    out << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  } else if (args.out) {
    out << "classified " << points.size() << " points: " << visible_count << " visible, "
        << points.size() - visible_count << " occluded (" << classify_ms << " ms)\nwrote "
        << args.out->string() << '\n';
  } else {
    out << csv.str();
  }
  return 0;
}

}  // namespace sightline::apps
