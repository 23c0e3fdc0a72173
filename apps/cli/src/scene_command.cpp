// `sightline scene build`, `scene update` and `scan simulate`: scans to scene folders, scene
// updates with a change list, and simulated depth scans.
#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>

#include "command_registry.hpp"
#include "option_checks.hpp"
#include "progress.hpp"
#include "sightline/cli/commands.hpp"
#include "sightline/cli/interrupt.hpp"
#include "sightline/files/scene_build_config.hpp"
#include "sightline/files/scene_folder.hpp"
#include "sightline/files/text_input.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "sightline/perception/scan.hpp"
#include "sightline/perception/scene_build.hpp"
#include "sightline/perception/scene_change.hpp"
#include "sightline/perception/simulator.hpp"

namespace sightline::apps {
namespace {

namespace fs = std::filesystem;
using perception::SceneBuildOptions;

constexpr double kMaxScanPixels = 1e8;  // POINTS a PCD file may hold (pcd_io.cpp)

nlohmann::json to_json(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// ---- shared pieces ----------------------------------------------------------------------------

std::vector<perception::Scan> load_scans(const std::vector<std::string>& arguments) {
  std::vector<perception::Scan> scans;
  for (const auto& a : arguments) {
    const auto arg = perception::parse_scan_argument(a);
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
    out << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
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
  BuildConfig config;
  if (args.config) {
    config = read_build_config(*args.config);
  } else if (const auto it = old.provenance.parameters.find("build_options");
             it != old.provenance.parameters.end()) {
    config = read_embedded_build_config(it->second, args.scene / "scene.yaml",
                                        "provenance.parameters.build_options");
    config.scans.clear();
  }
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
  const auto built =
      perception::build_scene(scans, config.options, progress_printer(diagnostics, args.progress));

  std::vector<geometry::Occluder> fresh;
  std::vector<std::size_t> fresh_index;
  for (std::size_t k = 0; k < built.objects.size(); ++k) {
    if (!built.objects[k].occludes) continue;
    fresh.push_back(built.objects[k].occluder);
    fresh_index.push_back(k);
  }
  auto change = perception::compare_objects(old.occluders, fresh);
  if (before) perception::compare_octrees(*before, *built.octree, {}, change);

  // The updated scene: unchanged objects keep mesh and id, moved ones keep the id with the new
  // mesh, added ones get fresh ids.
  SceneFolder updated = to_folder(built, scans, config.options, old.targets_W);
  updated.occluders.clear();
  updated.provenance.methods.clear();
  std::set<std::string> used;
  for (const auto& o : old.occluders) used.insert(o.id);
  for (const auto& o : updated.obstacles) used.insert(o.id);
  auto method_of = [&](std::size_t fresh_k) { return built.objects[fresh_index[fresh_k]].method; };
  for (std::size_t u = 0; u < change.unchanged.size(); ++u) {
    for (const auto& o : old.occluders) {
      if (o.id == change.unchanged[u]) updated.occluders.push_back(o);
    }
    const auto m = old.provenance.methods.find(change.unchanged[u]);
    if (m != old.provenance.methods.end())
      updated.provenance.methods[change.unchanged[u]] = m->second;
  }
  for (const auto& m : change.moved) {
    updated.occluders.push_back({m.id, fresh[m.new_index].mesh});
    updated.provenance.methods[m.id] = method_of(m.new_index);
  }
  std::vector<std::string> added_ids;
  std::size_t next = 0;
  for (const std::size_t a : change.added) {
    std::string id;
    do id = config.options.id_prefix + std::to_string(next++);
    while (used.contains(id));
    used.insert(id);
    added_ids.push_back(id);
    updated.occluders.push_back({id, fresh[a].mesh});
    updated.provenance.methods[id] = method_of(a);
  }
  for (const auto& o : built.objects) {
    if (!o.occludes) updated.provenance.methods[o.occluder.id] = o.method;
  }
  updated.provenance.parameters["created_by"] = "sightline scene update";
  updated.provenance.parameters["updated_from"] = fs::absolute(args.scene).string();

  // The change list and the scene folder are committed together: a failure leaves neither.
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "format" << YAML::Value << "sightline-changes 1";
  e << YAML::Key << "scene" << YAML::Value << fs::absolute(out_dir).string();
  e << YAML::Key << "occluders" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "added" << YAML::Value << YAML::Flow << added_ids;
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
  const std::string changes_text = std::string(e.c_str()) + "\n";
  OutputTransaction outputs;
  if (args.changes) outputs.write(*args.changes, [&](std::ostream& s) { s << changes_text; });
  stage_scene_folder(outputs, out_dir, updated, built.octree.get());
  throw_if_interrupted();  // before the folder is replaced
  outputs.commit();

  if (args.json) {
    nlohmann::json moved = nlohmann::json::array();
    for (const auto& m : change.moved)
      moved.push_back({{"id", m.id}, {"displacement", to_json(m.displacement_W)}});
    nlohmann::json regions = nlohmann::json::array();
    for (const auto& b : change.changed_regions_W) {
      regions.push_back({{"min", to_json(b.min())}, {"max", to_json(b.max())}});
    }
    out << nlohmann::json{{"added", added_ids},          {"moved", moved},
                          {"removed", change.removed},   {"unchanged", change.unchanged},
                          {"octree_regions", regions},   {"changed_voxels", change.changed_voxels},
                          {"report", report_json(built)}}
               .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
        << '\n';
  } else {
    auto list = [&](const char* what, const std::vector<std::string>& ids) {
      out << what << ':';
      for (const auto& id : ids) out << ' ' << id;
      out << '\n';
    };
    list("added", added_ids);
    std::vector<std::string> moved_ids;
    for (const auto& m : change.moved)
      moved_ids.push_back(m.id + " (" + std::to_string(m.displacement_W.norm()) + " m)");
    list("moved", moved_ids);
    list("removed", change.removed);
    list("unchanged", change.unchanged);
    out << "octree regions changed: " << change.changed_regions_W.size() << " ("
        << change.changed_voxels << " voxels)\n";
    out << "wrote " << out_dir.string() << (args.changes ? " and " + args.changes->string() : "")
        << '\n';
  }
  return 0;
}

int run_scan_simulate(const ScanSimulateArguments& args, std::ostream& out,
                      std::ostream& /*diagnostics*/) {
  if (args.out.empty()) throw InputError("no output file given (-o FILE.pcd)");
  check_outputs_distinct(args.scene, {args.out});
  check_file_output(args.out);
  // PCL throws an untyped exception for a file it cannot create; name the problem first.
  if (const fs::path folder = args.out.parent_path(); !folder.empty()) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
      throw FileError(args.out.string() + ": cannot open for writing (no folder " +
                      folder.string() + ")");
  }
  std::vector<geometry::TriangleMesh> scene;
  for (const auto& p : args.scene) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      const auto folder = read_scene_folder(p);
      for (const auto* list : {&folder.occluders, &folder.obstacles}) {
        for (const auto& o : *list) scene.push_back(o.mesh);
      }
    } else {
      scene.push_back(geometry::read_mesh(p).mesh);
    }
  }
  if (scene.empty()) throw InputError("no scene given (--scene MESH_OR_SCENE_DIR)");
  perception::DepthCamera camera;
  const Eigen::VectorXd k = parse_vector(args.intrinsics, "--intrinsics");
  if (k.size() != 6)
    throw InputError("--intrinsics: '" + args.intrinsics + "' needs fx,fy,cx,cy,WIDTH,HEIGHT");
  camera.fx = k[0];
  camera.fy = k[1];
  camera.cx = k[2];
  camera.cy = k[3];
  if (k[4] < 1 || k[5] < 1 || k[4] != std::floor(k[4]) || k[5] != std::floor(k[5])) {
    throw InputError("--intrinsics: WIDTH and HEIGHT must be positive integers");
  }
  // The simulator's and the PCD reader's limit, checked here to name the option.
  if (k[4] * k[5] > kMaxScanPixels) {
    throw InputError("--intrinsics: WIDTH * HEIGHT = " + std::to_string(std::llround(k[4])) +
                     " * " + std::to_string(std::llround(k[5])) + " is above the limit of " +
                     "100000000 pixels");
  }
  camera.width = static_cast<std::size_t>(k[4]);
  camera.height = static_cast<std::size_t>(k[5]);
  if (!args.range.empty()) {
    const Eigen::VectorXd r = parse_vector(args.range, "--range");
    if (r.size() != 2) throw InputError("--range: '" + args.range + "' needs MIN,MAX");
    camera.min_range = r[0];
    camera.max_range = r[1];
  }
  camera.noise_sigma = args.noise;
  camera.noise_quadratic = args.noise_quadratic;
  camera.dropout = args.dropout;
  camera.seed = args.seed;
  const auto X_WC = perception::parse_pose(args.camera, "--camera");
  auto scan = perception::simulate_scan(scene, camera, X_WC);
  // A scan without a return is no use, and load_pcd refuses it.
  if (scan.finite_points() == 0) {
    throw InputError("--camera '" + args.camera +
                     "': no ray of the camera hits the scene; nothing written");
  }
  const auto format = args.format == "ascii" ? perception::PcdFormat::ascii
                      : args.format == "binary_compressed"
                          ? perception::PcdFormat::binary_compressed
                          : perception::PcdFormat::binary;
  perception::save_pcd(args.out, scan, format);
  if (args.json) {
    out << nlohmann::json{{"file", args.out.string()},
                          {"width", scan.width},
                          {"height", scan.height},
                          {"returns", scan.finite_points()}}
               .dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
        << '\n';
  } else {
    out << "wrote " << args.out.string() << ": " << scan.width << " x " << scan.height << ", "
        << scan.finite_points() << " returns\n";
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

void add_scan_command(CLI::App& app, Commands& commands) {
  auto a = std::make_shared<ScanSimulateArguments>();
  auto* scan = app.add_subcommand("scan", "Depth scans");
  scan->require_subcommand(1);
  auto* simulate = scan->add_subcommand(
      "simulate", "Simulate a depth-camera scan of a mesh scene (organized PCD)");
  simulate->add_option("--scene,--mesh", a->scene, "Mesh file or scene folder; repeat for several")
      ->required();
  simulate
      ->add_option("--camera", a->camera,
                   "Camera pose x,y,z,qw,qx,qy,qz or x,y,z,roll,pitch,yaw (optical frame: z "
                   "forward, y down)")
      ->required();
  simulate->add_option("--intrinsics", a->intrinsics, "fx,fy,cx,cy,WIDTH,HEIGHT [pixels]")
      ->required();
  simulate->add_option("--range", a->range, "MIN,MAX depth [m] (default 0.1,6)");
  simulate->add_option("--noise", a->noise, "Depth noise sigma [m]")->check(internal::kNonNegative);
  simulate->add_option("--noise-quadratic", a->noise_quadratic, "Extra sigma per depth^2 [1/m]")
      ->check(internal::kNonNegative);
  simulate->add_option("--dropout", a->dropout, "Probability of a missing return")
      ->check(internal::kProbability);
  simulate->add_option("--seed", a->seed, "Random seed")
      ->check(internal::whole_number(0, internal::kMaxSeed))
      ->capture_default_str();
  simulate->add_option("--format", a->format, "ascii, binary or binary_compressed")
      ->check(CLI::IsMember({"ascii", "binary", "binary_compressed"}))
      ->capture_default_str();
  simulate->add_option("-o,--out", a->out, "PCD file to write")->required();
  simulate->add_flag("--json", a->json, "Print JSON");
  commands.push_back({simulate, [a](std::ostream& out, std::ostream& diagnostics) {
                        return run_scan_simulate(*a, out, diagnostics);
                      }});
}

}  // namespace internal
}  // namespace sightline::apps
