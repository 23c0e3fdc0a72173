// `sightline scene build` and `scene update`: scans to scene folders, and scene updates with a
// change list.
#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <iomanip>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>

#include "command_registry.hpp"
#include "command_support.hpp"
#include "progress.hpp"
#include "sightline/cli/commands.hpp"
#include "sightline/cli/interrupt.hpp"
#include "sightline/files/field_cache.hpp"
#include "sightline/files/scene_build_config.hpp"
#include "sightline/files/scene_folder.hpp"
#include "sightline/files/scene_inputs.hpp"
#include "sightline/files/text_input.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/perception/scan_checks.hpp"
#include "sightline/perception/scene_build.hpp"
#include "sightline/perception/scene_change.hpp"
#include "sightline/perception/scene_update.hpp"

namespace sightline::apps {
namespace {

namespace fs = std::filesystem;
using perception::SceneBuildOptions;

nlohmann::json to_json(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// ---- shared pieces ----------------------------------------------------------------------------

// The scans in metres: a file in millimetres is scaled, its VIEWPOINT too (a pose given as
// FILE@POSE is in metres).
std::vector<perception::Scan> load_scans(const std::vector<std::string>& arguments,
                                         perception::Units units) {
  std::vector<perception::Scan> scans;
  for (const auto& a : arguments) {
    const auto arg = parse_scan_argument(a, "--scan");
    throw_if_interrupted();
    scans.push_back(perception::load_pcd(arg.file, arg.X_WS));
    perception::scale_to_metres(scans.back(), units, !arg.X_WS.has_value());
  }
  return scans;
}

// Command-line units over the file's; explicit units turn the millimetre detection off.
perception::Units resolve_units(const std::optional<perception::Units>& given,
                                BuildConfig& config) {
  if (given) config.units = given;
  if (config.units) config.options.detect_millimetres = false;
  return config.units.value_or(perception::Units::m);
}

// Targets no scan saw or inside an object, and the build's own doubts: on stderr, one line each.
std::vector<std::string> warnings_of(const perception::SceneBuildReport& report,
                                     const std::vector<perception::Scan>& scans,
                                     const std::vector<geometry::Occluder>& objects,
                                     const std::vector<Eigen::Vector3d>& targets) {
  std::vector<std::string> warnings = report.warnings;
  for (const auto& w : perception::target_warnings(scans, objects, targets))
    warnings.push_back(w.message);
  return warnings;
}

void print_warnings(std::ostream& diagnostics, const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) diagnostics << "warning: " << w << '\n';
}

perception::BuildProgress progress_printer(std::ostream& diagnostics, bool enabled) {
  if (!enabled) return {};
  return [line = internal::ProgressLine(diagnostics)](
             std::string_view stage, double fraction) mutable { line.update(stage, fraction); };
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
  for (std::size_t s = 0; s < scans.size(); ++s) {
    const auto& X_WS = updated.scan_poses_W.at(s);  // as aligned
    folder.provenance.scans.push_back(
        {fs::absolute(scans[s].source), X_WS,
         X_WS.isApprox(scans[s].X_WS) ? std::nullopt : std::optional(scans[s].X_WS)});
  }
  folder.reference_points_W = std::move(updated.reference_points_W);
  folder.provenance.parameters["build_options"] = build_options_yaml(options);
  folder.provenance.parameters["created_by"] = "sightline scene update";
  folder.provenance.parameters["updated_from"] = fs::absolute(old_dir).string();
  return folder;
}

perception::SceneBefore scene_before(const SceneFolder& folder, const octomap::OcTree* octree) {
  perception::SceneBefore before{folder.occluders, folder.provenance.methods, octree, {}, {}};
  for (const auto& s : folder.provenance.scans) {
    before.scan_poses_W.push_back(s.X_WS);
    if (s.X_WS_recorded) before.scan_poses_W.push_back(*s.X_WS_recorded);
  }
  before.reference_points_W = folder.reference_points_W;
  return before;
}

// Per scan argument, whether it gives its pose (FILE@POSE): such a pose is never aligned.
std::vector<bool> poses_given(const std::vector<std::string>& arguments) {
  std::vector<bool> given;
  for (const auto& a : arguments)
    given.push_back(parse_scan_argument(a, "--scan").X_WS.has_value());
  return given;
}

// How the update aligns: --align METHOD aligns every scan without a given pose, the default
// only those whose pose cannot be trusted.
void set_alignment(perception::SceneUpdateOptions& options,
                   const std::optional<perception::AlignmentMethod>& align) {
  if (!align) return;
  options.alignment.method = *align;
  options.align = perception::AlignScans::all;
}

nlohmann::json alignments_json(const perception::UpdatedScene& updated) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t s = 0; s < updated.alignments.size(); ++s) {
    const auto& a = updated.alignments[s];
    const Eigen::Quaterniond q(a.correction_W.rotation());
    const auto& X = updated.scan_poses_W.at(s);
    const Eigen::Quaterniond qs(X.rotation());
    out.push_back({{"status", enum_name(a.status)},
                   {"method", enum_name(a.method)},
                   {"translation", a.translation},
                   {"rotation", a.rotation},
                   {"correction",
                    {a.correction_W.translation().x(), a.correction_W.translation().y(),
                     a.correction_W.translation().z(), q.w(), q.x(), q.y(), q.z()}},
                   {"pose",
                    {X.translation().x(), X.translation().y(), X.translation().z(), qs.w(), qs.x(),
                     qs.y(), qs.z()}},
                   {"overlap_before", a.overlap_before},
                   {"overlap", a.overlap},
                   {"rmse_before", a.rmse_before},
                   {"rmse", a.rmse},
                   {"converged", a.converged},
                   {"points", a.points},
                   {"reference_points", a.reference_points},
                   {"seconds", a.seconds}});
  }
  return out;
}

void print_alignments(std::ostream& out, const perception::UpdatedScene& updated) {
  for (std::size_t s = 0; s < updated.alignments.size(); ++s) {
    const auto& a = updated.alignments[s];
    out << "scan " << s + 1 << ": ";
    if (a.status == perception::AlignmentStatus::off ||
        a.status == perception::AlignmentStatus::trusted) {
      out << (a.status == perception::AlignmentStatus::off ? "not aligned (alignment off)"
                                                           : "not aligned (pose trusted)")
          << '\n';
      continue;
    }
    if (a.status == perception::AlignmentStatus::kept)
      out << "recorded pose kept, the fit did not improve: ";
    const Eigen::Vector3d t = a.correction_W.translation();
    out << "aligned (" << enum_name(a.method) << "): moved " << a.translation << " m [" << t.x()
        << ' ' << t.y() << ' ' << t.z() << "], turned " << a.rotation * 180.0 / M_PI
        << " deg; overlap " << a.overlap_before << " -> " << a.overlap << ", RMS " << a.rmse_before
        << " -> " << a.rmse << " m, " << a.seconds << " s\n";
  }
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
  e << YAML::Key << "unchanged" << YAML::Value << YAML::Flow << change.unchanged;
  e << YAML::Key << "observed" << YAML::Value << YAML::Flow << updated.observed_ids << YAML::EndMap;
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
  // Where every input point went; the counts add up to points_in.
  nlohmann::json fates = nlohmann::json::object();
  for (const auto& [fate, name] : perception::kPointFateNames) fates[name] = r.fates[fate];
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
          {"points", fates},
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
  out << "points by fate:";
  for (const auto& [fate, name] : perception::kPointFateNames) {
    if (r.fates[fate] > 0) out << ' ' << name << ' ' << r.fates[fate];
  }
  out << " (of " << r.points_in << ")\n";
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
          {"observed", updated.observed_ids},
          {"alignment", alignments_json(updated)},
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
  list("observed (new to the scene, seen for the first time)", updated.observed_ids);
  print_alignments(out, updated);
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
                      const std::vector<std::string>& target_args,
                      const std::vector<BuildOptionValue>& build_options,
                      const std::optional<perception::Units>& units) {
  PreparedBuild p;
  if (config_file) p.config = read_build_config(*config_file);
  std::vector<std::string> all = p.config.scans;
  all.insert(all.end(), scan_args.begin(), scan_args.end());
  if (all.empty()) throw InputError("no scan given (--scan FILE[@POSE], or 'scans' in --config)");
  for (const auto& t : target_args) p.config.targets.push_back(parse_point(t, "--target"));
  apply_build_options(p.config.options, build_options);  // the command line over the file
  p.scans = load_scans(all, resolve_units(units, p.config));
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
  auto prepared = prepare(args.scans, args.config, args.targets, args.build_options, args.units);
  check_outputs(prepared.scans, {args.config.value_or(fs::path())}, args.out, {});
  auto& options = prepared.config.options;
  options.cancelled = interrupted;
  const auto built = perception::build_scene(prepared.scans, options,
                                             progress_printer(diagnostics, args.progress));
  throw_if_interrupted();  // before the folder is replaced
  std::vector<geometry::Occluder> objects;
  for (const auto& o : built.objects) objects.push_back(o.occluder);
  const auto warnings = warnings_of(built.report, prepared.scans, objects, prepared.config.targets);
  write_scene_folder(args.out,
                     built_scene_folder(built, prepared.scans, options, prepared.config.targets),
                     built.octree.get());
  print_warnings(diagnostics, warnings);
  if (args.json) {
    auto j = report_json(built);
    j["warnings"] = warnings;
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
  // The old folder's distance field and environment, read before an in-place update replaces
  // them: the new folder's field is made by a local update of that field (field_cache.hpp).
  const auto old_field = read_scene_field(args.scene);
  planning::Environment old_environment =
      old_field ? environment_of({}, args.scene) : planning::Environment{};
  BuildConfig config = update_config(args, old);
  apply_build_options(config.options, args.build_options);  // the command line over the file
  std::vector<std::string> scan_args = config.scans;
  scan_args.insert(scan_args.end(), args.scans.begin(), args.scans.end());
  if (scan_args.empty()) throw InputError("no new scan given (--scan FILE[@POSE])");
  const auto scans = load_scans(scan_args, resolve_units(args.units, config));
  // In place (no -o) replaces the scene folder read above; --changes must lie outside both.
  const fs::path out_dir = args.out.value_or(args.scene);
  check_outputs(scans, {args.config.value_or(fs::path())}, out_dir,
                {args.changes.value_or(fs::path())});
  if (args.changes) check_outputs_distinct({args.scene}, {*args.changes});
  config.options.cancelled = interrupted;

  perception::SceneUpdateOptions update_options;
  update_options.build = config.options;
  update_options.pose_given = poses_given(scan_args);
  set_alignment(update_options, args.align);
  auto updated = perception::update_scene(scene_before(old, before.get()), scans, update_options,
                                          progress_printer(diagnostics, args.progress));

  // The change list and the scene folder are committed together: a failure leaves neither.
  const std::string changes_text = change_list_text(updated, out_dir);
  std::vector<geometry::Occluder> objects = updated.occluders;  // before to_folder moves them
  objects.insert(objects.end(), updated.obstacles.begin(), updated.obstacles.end());
  const auto warnings = warnings_of(updated.rebuilt.report, scans, objects, old.targets_W);
  const auto octree = updated.rebuilt.octree;
  OutputTransaction outputs;
  if (args.changes) outputs.write(*args.changes, [&](std::ostream& s) { s << changes_text; });
  stage_scene_folder(outputs, out_dir, to_folder(updated, scans, config.options, old, args.scene),
                     octree.get());
  throw_if_interrupted();  // before the folder is replaced
  outputs.commit();
  print_warnings(diagnostics, warnings);
  const FieldReport field = update_scene_field(std::move(old_environment), old_field, out_dir);

  if (args.json) {
    auto j = update_json(updated);
    j["warnings"] = warnings;
    j["distance_field"] = {{"made", to_string(field.how)},
                           {"cells_written", field.cells_written},
                           {"cells", field.cells}};
    internal::print_json(out, j);
  } else {
    print_update(out, updated);
    out << "wrote " << out_dir.string() << (args.changes ? " and " + args.changes->string() : "")
        << '\n';
    out << "distance field: " << to_text(field) << '\n';
  }
  return 0;
}

namespace internal {

namespace {

constexpr const char* kBuildOptionsGroup =
    "Build options (each also a key of the --config file; the command line overrides the file; "
    "values are YAML as in the file)";

// `--units` and every build option (build_option_fields: the YAML file's fields), their texts
// kept in `texts` by key.
void add_build_options(CLI::App& command, std::string& units,
                       std::map<std::string, std::vector<std::string>>& texts) {
  command
      .add_option("--units", units,
                  "Units of the scans' coordinates and VIEWPOINT: m or mm (default: --config's "
                  "'units', else m with a scan that looks like millimetres refused); a FILE@POSE "
                  "pose is in metres")
      ->check(CLI::IsMember({"m", "mm"}));
  for (const auto& field : build_option_fields()) {
    auto* option = command.add_option(field.flag, texts[field.key], field.description);
    option->expected(1)->group(kBuildOptionsGroup);
    option->type_name(field.repeatable ? "YAML (repeat)" : "YAML");
    if (field.repeatable) option->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  }
}

std::vector<BuildOptionValue> build_option_values(
    const std::map<std::string, std::vector<std::string>>& texts) {
  std::vector<BuildOptionValue> values;
  for (const auto& [key, given] : texts) {
    if (!given.empty()) values.push_back({key, given});
  }
  return values;
}

std::optional<perception::Units> units_of(const std::string& text) {
  if (text.empty()) return std::nullopt;
  return enum_value<perception::Units>(text);
}

}  // namespace

void add_scene_command(CLI::App& app, Commands& commands) {
  struct Options {
    SceneBuildArguments build;
    SceneUpdateArguments update;
    std::string build_config, update_config, update_out, update_changes;
    std::string build_units, update_units;
    std::string update_align;
    bool update_no_align = false;
    std::map<std::string, std::vector<std::string>> build_texts, update_texts;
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
                    "Build options file (YAML; may list scans, targets and units; every key below "
                    "is also an option, and the command line overrides the file)");
  build->add_option("--target", o->build.targets,
                    "Target X,Y,Z [m] stored in the scene; repeat for several");
  build->add_option("-o,--out", o->build.out, "Scene folder to write")->required();
  build->add_flag("--json", o->build.json, "Print the report as JSON");
  add_build_options(*build, o->build_units, o->build_texts);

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
  update
      ->add_option("--align", o->update_align,
                   "Align every new scan without a FILE@POSE pose to the scene with this method "
                   "(off, icp, gicp or ndt); default: gicp for the scans whose pose cannot be "
                   "trusted (the identity, or the pose of another scan)")
      ->check(CLI::IsMember({"off", "icp", "gicp", "ndt"}));
  update->add_flag("--no-align", o->update_no_align,
                   "Use every scan's pose as given (the same as --align off)");
  add_build_options(*update, o->update_units, o->update_texts);

  commands.push_back({build, [o](std::ostream& out, std::ostream& diagnostics) {
                        auto args = o->build;
                        if (!o->build_config.empty()) args.config = o->build_config;
                        args.units = units_of(o->build_units);
                        args.build_options = build_option_values(o->build_texts);
                        args.progress = progress_wanted();
                        return run_scene_build(args, out, diagnostics);
                      }});
  commands.push_back({update, [o](std::ostream& out, std::ostream& diagnostics) {
                        auto args = o->update;
                        if (!o->update_config.empty()) args.config = o->update_config;
                        if (!o->update_out.empty()) args.out = o->update_out;
                        if (!o->update_changes.empty()) args.changes = o->update_changes;
                        args.units = units_of(o->update_units);
                        args.build_options = build_option_values(o->update_texts);
                        if (!o->update_align.empty())
                          args.align = enum_value<perception::AlignmentMethod>(o->update_align);
                        if (o->update_no_align) args.align = perception::AlignmentMethod::off;
                        args.progress = progress_wanted();
                        return run_scene_update(args, out, diagnostics);
                      }});
}

}  // namespace internal
}  // namespace sightline::apps
