// `sightline scene build` and `scene update`: scans to scene folders, and scene updates with a
// change list.
#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <iomanip>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>

#include "command_registry.hpp"
#include "command_support.hpp"
#include "progress.hpp"
#include "sightline/cli/commands.hpp"
#include "sightline/cli/interrupt.hpp"
#include "sightline/files/scene_build_config.hpp"
#include "sightline/files/scene_folder.hpp"
#include "sightline/files/text_input.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/perception/scene_build.hpp"
#include "sightline/perception/scene_change.hpp"
#include "sightline/perception/scene_update.hpp"

namespace sightline::apps {
namespace {

namespace fs = std::filesystem;
using perception::SceneBuildOptions;

nlohmann::json to_json(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// ---- shared pieces ----------------------------------------------------------------------------

std::vector<perception::Scan> load_scans(const std::vector<std::string>& arguments) {
  std::vector<perception::Scan> scans;
  for (const auto& a : arguments) {
    const auto arg = parse_scan_argument(a, "--scan");
    throw_if_interrupted();
    scans.push_back(perception::load_pcd(arg.file, arg.X_WS));
  }
  return scans;
}

perception::BuildProgress progress_printer(std::ostream& diagnostics, bool enabled) {
  if (!enabled) return {};
  return [line = internal::ProgressLine(diagnostics)](
             std::string_view stage, double fraction) mutable { line.update(stage, fraction); };
}

SceneFolder to_folder(const perception::BuiltScene& built,
                      const std::vector<perception::Scan>& scans, const SceneBuildOptions& options,
                      const std::vector<Eigen::Vector3d>& targets) {
  SceneFolder folder;
  for (const auto& o : built.objects) {
    (o.occludes ? folder.occluders : folder.obstacles).push_back(o.occluder);
    folder.provenance.methods[o.occluder.id] = o.method;
  }
  folder.targets_W = targets;
  for (const auto& s : scans) folder.provenance.scans.push_back({fs::absolute(s.source), s.X_WS});
  folder.provenance.parameters["build_options"] = build_options_yaml(options);
  folder.provenance.parameters["created_by"] = "sightline scene build";
  return folder;
}

// The updated scene as a folder: its objects and methods, the old targets, the new scans.
SceneFolder to_folder(perception::UpdatedScene& updated, const std::vector<perception::Scan>& scans,
                      const SceneBuildOptions& options, const SceneFolder& old,
                      const fs::path& old_dir) {
  SceneFolder folder;
  folder.occluders = std::move(updated.occluders);
  folder.obstacles = std::move(updated.obstacles);
  folder.provenance.methods = std::move(updated.methods);
  folder.targets_W = old.targets_W;
  for (const auto& s : scans) folder.provenance.scans.push_back({fs::absolute(s.source), s.X_WS});
  folder.provenance.parameters["build_options"] = build_options_yaml(options);
  folder.provenance.parameters["created_by"] = "sightline scene update";
  folder.provenance.parameters["updated_from"] = fs::absolute(old_dir).string();
  return folder;
}

perception::SceneBefore scene_before(const SceneFolder& folder, const octomap::OcTree* octree) {
  return {folder.occluders, folder.provenance.methods, octree};
}

// The change list `sightline replan` reads (YAML).
std::string change_list_text(const perception::UpdatedScene& updated, const fs::path& scene) {
  const auto& change = updated.change;
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "format" << YAML::Value << "sightline-changes 1";
  e << YAML::Key << "scene" << YAML::Value << fs::absolute(scene).string();
  e << YAML::Key << "occluders" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "added" << YAML::Value << YAML::Flow << updated.added_ids;
  e << YAML::Key << "moved" << YAML::Value << YAML::BeginSeq;
  for (const auto& m : change.moved) {
    e << YAML::BeginMap << YAML::Key << "id" << YAML::Value << m.id << YAML::Key << "displacement"
      << YAML::Value << YAML::Flow
      << std::vector<double>{m.displacement_W.x(), m.displacement_W.y(), m.displacement_W.z()}
      << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "removed" << YAML::Value << YAML::Flow << change.removed;
  e << YAML::Key << "unchanged" << YAML::Value << YAML::Flow << change.unchanged << YAML::EndMap;
  e << YAML::Key << "obstacle_regions" << YAML::Value << YAML::BeginSeq;
  for (const auto& b : change.changed_regions_W) {
    e << YAML::BeginMap << YAML::Key << "min" << YAML::Value << YAML::Flow
      << std::vector<double>{b.min().x(), b.min().y(), b.min().z()} << YAML::Key << "max"
      << YAML::Value << YAML::Flow << std::vector<double>{b.max().x(), b.max().y(), b.max().z()}
      << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

nlohmann::json report_json(const perception::BuiltScene& built) {
  const auto& r = built.report;
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& s : r.stages) stages[s.name] = s.seconds;
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : built.objects) {
    objects.push_back({{"id", o.occluder.id},
                       {"method", o.method},
                       {"occludes", o.occludes},
                       {"points", o.points},
                       {"triangles", o.occluder.mesh.triangles.size()},
                       {"centroid", to_json(o.centroid_W)}});
  }
  return {{"scans", r.scans},
          {"points_in", r.points_in},
          {"points_finite", r.points_finite},
          {"points_after_crop", r.points_after_crop},
          {"points_kept", r.points_after_filter},
          {"planes", r.planes},
          {"objects", objects},
          {"triangles", r.triangles},
          {"octree",
           {{"nodes", r.octree_nodes},
            {"leafs", r.octree_leafs},
            {"occupied_leafs", r.octree_occupied_leafs}}},
          {"seconds", stages}};
}

void print_report(std::ostream& out, const perception::BuiltScene& built, double resolution) {
  const auto& r = built.report;
  out << "scans: " << r.scans << ", points in: " << r.points_in << ", finite: " << r.points_finite
      << ", after crop: " << r.points_after_crop
      << ", kept after filtering: " << r.points_after_filter << '\n';
  out << "objects: " << r.objects << " (" << r.planes
      << " support planes), triangles: " << r.triangles << '\n';
  for (const auto& o : built.objects) {
    out << "  " << o.occluder.id << ": " << o.method << ", "
        << (o.occludes ? "occluder" : "obstacle") << ", " << o.points << " points, "
        << o.occluder.mesh.triangles.size() << " triangles\n";
  }
  out << "octree: resolution " << resolution << " m, " << r.octree_nodes << " nodes, "
      << r.octree_leafs << " leafs (" << r.octree_occupied_leafs << " occupied)\n";
  out << "time [s]:";
  for (const auto& s : r.stages)
    out << ' ' << s.name << ' ' << std::fixed << std::setprecision(3) << s.seconds;
  out << std::defaultfloat << '\n';
}

nlohmann::json update_json(const perception::UpdatedScene& updated) {
  const auto& change = updated.change;
  nlohmann::json moved = nlohmann::json::array();
  for (const auto& m : change.moved)
    moved.push_back({{"id", m.id}, {"displacement", to_json(m.displacement_W)}});
  nlohmann::json regions = nlohmann::json::array();
  for (const auto& b : change.changed_regions_W) {
    regions.push_back({{"min", to_json(b.min())}, {"max", to_json(b.max())}});
  }
  return {{"added", updated.added_ids},
          {"moved", moved},
          {"removed", change.removed},
          {"unchanged", change.unchanged},
          {"octree_regions", regions},
          {"changed_voxels", change.changed_voxels},
          {"report", report_json(updated.rebuilt)}};
}

void print_update(std::ostream& out, const perception::UpdatedScene& updated) {
  const auto& change = updated.change;
  auto list = [&](const char* what, const std::vector<std::string>& ids) {
    out << what << ':';
    for (const auto& id : ids) out << ' ' << id;
    out << '\n';
  };
  list("added", updated.added_ids);
  std::vector<std::string> moved_ids;
  for (const auto& m : change.moved)
    moved_ids.push_back(m.id + " (" + std::to_string(m.displacement_W.norm()) + " m)");
  list("moved", moved_ids);
  list("removed", change.removed);
  list("unchanged", change.unchanged);
  out << "octree regions changed: " << change.changed_regions_W.size() << " ("
      << change.changed_voxels << " voxels)\n";
}

struct PreparedBuild {
  BuildConfig config;
  std::vector<perception::Scan> scans;
};

// Refuses, before any work, outputs that would overwrite an input or a folder that is not a
// scene folder sightline wrote.
void check_outputs(const std::vector<perception::Scan>& scans, std::vector<fs::path> inputs,
                   const fs::path& scene_out, const std::vector<fs::path>& files_out) {
  for (const auto& s : scans) inputs.push_back(s.source);
  std::vector<fs::path> outputs = files_out;
  outputs.push_back(scene_out);
  check_outputs_distinct(inputs, outputs);
  for (const auto& f : files_out) check_file_output(f);
  check_replaceable_folder(scene_out, "scene folder", scene_folder_entries(scene_out));
}

PreparedBuild prepare(const std::vector<std::string>& scan_args,
                      const std::optional<fs::path>& config_file,
                      const std::vector<std::string>& target_args) {
  PreparedBuild p;
  if (config_file) p.config = read_build_config(*config_file);
  std::vector<std::string> all = p.config.scans;
  all.insert(all.end(), scan_args.begin(), scan_args.end());
  if (all.empty()) throw InputError("no scan given (--scan FILE[@POSE], or 'scans' in --config)");
  for (const auto& t : target_args) p.config.targets.push_back(parse_point(t, "--target"));
  p.scans = load_scans(all);
  return p;
}

// The build options of an update: --config, else those the scene was built with (without the
// scans they listed), else the defaults.
BuildConfig update_config(const SceneUpdateArguments& args, const SceneFolder& old) {
  BuildConfig config;
  if (args.config) {
    config = read_build_config(*args.config);
  } else if (const auto it = old.provenance.parameters.find("build_options");
             it != old.provenance.parameters.end()) {
    config = read_embedded_build_config(it->second, args.scene / "scene.yaml",
                                        "provenance.parameters.build_options");
    config.scans.clear();
  }
  return config;
}

}  // namespace

int run_scene_build(const SceneBuildArguments& args, std::ostream& out, std::ostream& diagnostics) {
  if (args.out.empty()) throw InputError("no output folder given (-o SCENE_DIR)");
  auto prepared = prepare(args.scans, args.config, args.targets);
  check_outputs(prepared.scans, {args.config.value_or(fs::path())}, args.out, {});
  auto& options = prepared.config.options;
  options.cancelled = interrupted;
  const auto built = perception::build_scene(prepared.scans, options,
                                             progress_printer(diagnostics, args.progress));
  throw_if_interrupted();  // before the folder is replaced
  write_scene_folder(args.out, to_folder(built, prepared.scans, options, prepared.config.targets),
                     built.octree.get());
  if (args.json) {
    auto j = report_json(built);
    j["scene"] = args.out.string();
    internal::print_json(out, j);
  } else {
    print_report(out, built, options.octree_resolution);
    out << "wrote " << args.out.string() << '\n';
  }
  return 0;
}

int run_scene_update(const SceneUpdateArguments& args, std::ostream& out,
                     std::ostream& diagnostics) {
  const SceneFolder old = read_scene_folder(args.scene);
  const std::unique_ptr<octomap::OcTree> before =
      old.octree.empty() ? nullptr : read_octree(old.octree);
  BuildConfig config = update_config(args, old);
  std::vector<std::string> scan_args = config.scans;
  scan_args.insert(scan_args.end(), args.scans.begin(), args.scans.end());
  if (scan_args.empty()) throw InputError("no new scan given (--scan FILE[@POSE])");
  const auto scans = load_scans(scan_args);
  // In place (no -o) replaces the scene folder read above; --changes must lie outside both.
  const fs::path out_dir = args.out.value_or(args.scene);
  check_outputs(scans, {args.config.value_or(fs::path())}, out_dir,
                {args.changes.value_or(fs::path())});
  if (args.changes) check_outputs_distinct({args.scene}, {*args.changes});
  config.options.cancelled = interrupted;

  auto updated = perception::update_scene(scene_before(old, before.get()), scans,
                                          {.build = config.options, .change = {}},
                                          progress_printer(diagnostics, args.progress));

  // The change list and the scene folder are committed together: a failure leaves neither.
  const std::string changes_text = change_list_text(updated, out_dir);
  const auto octree = updated.rebuilt.octree;
  OutputTransaction outputs;
  if (args.changes) outputs.write(*args.changes, [&](std::ostream& s) { s << changes_text; });
  stage_scene_folder(outputs, out_dir, to_folder(updated, scans, config.options, old, args.scene),
                     octree.get());
  throw_if_interrupted();  // before the folder is replaced
  outputs.commit();

  if (args.json) {
    internal::print_json(out, update_json(updated));
  } else {
    print_update(out, updated);
    out << "wrote " << out_dir.string() << (args.changes ? " and " + args.changes->string() : "")
        << '\n';
  }
  return 0;
}

namespace internal {

void add_scene_command(CLI::App& app, Commands& commands) {
  struct Options {
    SceneBuildArguments build;
    SceneUpdateArguments update;
    std::string build_config, update_config, update_out, update_changes;
  };
  auto o = std::make_shared<Options>();
  auto* scene =
      app.add_subcommand("scene", "Build a scene from scans, or update one after changes");
  scene->require_subcommand(1);
  auto* build = scene->add_subcommand(
      "build", "Scans (PCD) to a scene folder: occluder meshes and an octree");
  build->add_option("--scan", o->build.scans,
                    "Scan FILE.pcd or FILE.pcd@x,y,z,qw,qx,qy,qz; repeat for several");
  build->add_option("--config", o->build_config,
                    "Build options (YAML; may list scans and targets)");
  build->add_option("--target", o->build.targets,
                    "Target X,Y,Z [m] stored in the scene; repeat for several");
  build->add_option("-o,--out", o->build.out, "Scene folder to write")->required();
  build->add_flag("--json", o->build.json, "Print the report as JSON");

  auto* update = scene->add_subcommand(
      "update", "Compare new scans with a scene; write the updated scene and a change list");
  update->add_option("scene", o->update.scene, "Scene folder")->required();
  update->add_option("--scan", o->update.scans, "New scan FILE.pcd[@POSE]; repeat for several")
      ->required();
  update->add_option("--config", o->update_config,
                     "Build options (default: those the scene was built with)");
  update->add_option("-o,--out", o->update_out,
                     "Write the updated scene here (default: replace SCENE)");
  update->add_option("--changes", o->update_changes, "Write the change list here (YAML)");
  update->add_flag("--json", o->update.json, "Print JSON");

  commands.push_back({build, [o](std::ostream& out, std::ostream& diagnostics) {
                        auto args = o->build;
                        if (!o->build_config.empty()) args.config = o->build_config;
                        args.progress = progress_wanted();
                        return run_scene_build(args, out, diagnostics);
                      }});
  commands.push_back({update, [o](std::ostream& out, std::ostream& diagnostics) {
                        auto args = o->update;
                        if (!o->update_config.empty()) args.config = o->update_config;
                        if (!o->update_out.empty()) args.out = o->update_out;
                        if (!o->update_changes.empty()) args.changes = o->update_changes;
                        args.progress = progress_wanted();
                        return run_scene_update(args, out, diagnostics);
                      }});
}

}  // namespace internal
}  // namespace sightline::apps
