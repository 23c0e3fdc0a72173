// `sightline boundary`: the occlusion boundary of targets among occluder meshes.

#include <chrono>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "cli_options.hpp"
#include "command_registry.hpp"
#include "command_support.hpp"
#include "option_checks.hpp"
#include "sightline/cli/commands.hpp"
#include "sightline/cli/interrupt.hpp"
#include "sightline/files/text_input.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline::apps {
namespace {

using internal::build_boundary;
using internal::BuiltBoundary;
using internal::occluders_json;
using internal::to_json;

using geometry::OcclusionBoundary;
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

int run_boundary(const BoundaryArguments& args, std::ostream& out, std::ostream& diagnostics) {
  internal::check_file_outputs(args.scene.meshes, {args.out.value_or(std::filesystem::path())});
  const BuiltBoundary scene = build_boundary(args.scene, diagnostics);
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
    internal::print_json(out, j);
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

namespace internal {

void add_boundary_command(CLI::App& app, Commands& commands) {
  struct Options {
    SceneOptions scene;
    std::string out;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  auto* command = app.add_subcommand(
      "boundary", "Build the occlusion boundary of targets among occluder meshes");
  add_scene_options(*command, o->scene);
  command->add_option("--out", o->out,
                      "Write the boundary mesh (.ply with colours, .off, .obj, .stl)");
  command->add_flag("--json", o->json, "Print the counts as JSON");
  commands.push_back({command, [o](std::ostream& out, std::ostream& diagnostics) {
                        BoundaryArguments a{to_scene(o->scene), std::nullopt, o->json};
                        if (!o->out.empty()) a.out = o->out;
                        return run_boundary(a, out, diagnostics);
                      }});
}

}  // namespace internal
}  // namespace sightline::apps
