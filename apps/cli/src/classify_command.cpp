// `sightline classify`: points labelled visible or occluded, with their distance to the
// occlusion boundary.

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

namespace sightline::apps {
namespace {

using internal::build_boundary;
using internal::BuiltBoundary;
using internal::Clock;
using internal::milliseconds_since;
using internal::occluders_json;
using internal::to_json;

}  // namespace

int run_classify(const ClassifyArguments& args, std::ostream& out, std::ostream& diagnostics) {
  auto inputs = args.scene.meshes;
  inputs.push_back(args.points);
  internal::check_file_outputs(inputs, {args.out.value_or(std::filesystem::path())});
  const auto points = read_points_csv(args.points);
  const BuiltBoundary scene = build_boundary(args.scene, diagnostics);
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
    internal::print_json(out, j);
  } else if (args.out) {
    out << "classified " << points.size() << " points: " << visible_count << " visible, "
        << points.size() - visible_count << " occluded (" << classify_ms << " ms)\nwrote "
        << args.out->string() << '\n';
  } else {
    out << csv.str();
  }
  return 0;
}

namespace internal {

void add_classify_command(CLI::App& app, Commands& commands) {
  struct Options {
    SceneOptions scene;
    std::string points, out;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  auto* command = app.add_subcommand(
      "classify", "Label points visible/occluded and give their distance to the boundary");
  add_scene_options(*command, o->scene);
  command->add_option("--points", o->points, "CSV file of x,y,z rows")->required();
  command->add_option("--out", o->out, "Write x,y,z,visible,distance rows here (CSV)");
  command->add_flag("--json", o->json, "Print a JSON summary (and the rows without --out)");
  commands.push_back({command, [o](std::ostream& out, std::ostream& diagnostics) {
                        ClassifyArguments a{to_scene(o->scene), o->points, std::nullopt, o->json};
                        if (!o->out.empty()) a.out = o->out;
                        return run_classify(a, out, diagnostics);
                      }});
}

}  // namespace internal
}  // namespace sightline::apps
