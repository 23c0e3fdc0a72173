// `sightline classify`: points labelled visible or occluded, with their distance to the
// occlusion boundary.

#include <algorithm>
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

// Refuses points at or beyond the boundary radius from a target: the boundary does not reach
// them.
void check_within_radius(const std::vector<Eigen::Vector3d>& points, const SceneArguments& scene,
                         const std::filesystem::path& file) {
  const double radius = scene.boundary.radius;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t t = 0; t < scene.targets_W.size(); ++t) {
      const double d = (points[i] - scene.targets_W[t]).norm();
      if (d >= radius) {
        std::ostringstream msg;
        msg << file.string() << ": point " << i + 1 << " is " << d << " m from target " << t
            << ", outside the boundary radius " << radius << " m (raise --radius)";
        throw InputError(msg.str());
      }
    }
  }
}

// A point's labels: visible from each target, from all, and its distance to the boundary.
struct Label {
  std::vector<int> per_target;
  bool all = true;
  double distance = 0.0;
};

std::vector<Label> classify(const geometry::OcclusionBoundary& boundary,
                            const std::vector<Eigen::Vector3d>& points) {
  std::vector<Label> labels;
  for (const auto& p : points) {
    Label l;
    for (std::size_t t = 0; t < boundary.targets().size(); ++t) {
      l.per_target.push_back(boundary.visible(p, t) ? 1 : 0);
      l.all = l.all && l.per_target.back() == 1;
    }
    l.distance = boundary.distance(p);
    labels.push_back(std::move(l));
  }
  return labels;
}

// x,y,z,visible,distance rows (and visible_T per target when there are several).
std::string csv_text(const std::vector<Eigen::Vector3d>& points, const std::vector<Label>& labels,
                     std::size_t targets) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "x,y,z,visible,distance";
  if (targets > 1) {
    for (std::size_t t = 0; t < targets; ++t) csv << ",visible_" << t;
  }
  csv << '\n';
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& p = points[i];
    const Label& l = labels[i];
    csv << p.x() << ',' << p.y() << ',' << p.z() << ',' << (l.all ? 1 : 0) << ',' << l.distance;
    if (targets > 1) {
      for (int v : l.per_target) csv << ',' << v;
    }
    csv << '\n';
  }
  return csv.str();
}

nlohmann::json rows_json(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Label>& labels) {
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t i = 0; i < points.size(); ++i) {
    rows.push_back({{"point", to_json(points[i])},
                    {"visible", labels[i].all},
                    {"distance", labels[i].distance},
                    {"per_target", labels[i].per_target}});
  }
  return rows;
}

}  // namespace

int run_classify(const ClassifyArguments& args, std::ostream& out, std::ostream& diagnostics) {
  auto inputs = args.scene.meshes;
  inputs.push_back(args.points);
  internal::check_file_outputs(inputs, {args.out.value_or(std::filesystem::path())});
  const auto points = read_points_csv(args.points);
  const BuiltBoundary scene = build_boundary(args.scene, diagnostics);
  check_within_radius(points, args.scene, args.points);

  const auto start = Clock::now();
  const std::vector<Label> labels = classify(scene.boundary, points);
  const std::string csv = csv_text(points, labels, args.scene.targets_W.size());
  const double classify_ms = milliseconds_since(start);
  const auto visible_count = static_cast<std::size_t>(
      std::count_if(labels.begin(), labels.end(), [](const Label& l) { return l.all; }));

  if (args.out) write_file_atomically(*args.out, [&](std::ostream& os) { os << csv; });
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
      j["rows"] = rows_json(points, labels);
    }
    internal::print_json(out, j);
  } else if (args.out) {
    out << "classified " << points.size() << " points: " << visible_count << " visible, "
        << points.size() - visible_count << " occluded (" << classify_ms << " ms)\nwrote "
        << args.out->string() << '\n';
  } else {
    out << csv;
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
