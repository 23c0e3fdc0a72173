// The scene folder and the perception subcommands, registered on a CLI::App and run as main()
// runs them: success, and bad input leaving no partial scene folder.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../perception/perception_test_support.hpp"
#include "../support/expect_throws.hpp"
#include "../support/temp_dir.hpp"
#include "command_registry.hpp"
#include "sightline/files/scene_build_config.hpp"
#include "sightline/files/scene_folder.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline::apps {
namespace {

using test::TempDir;
namespace fs = std::filesystem;

struct Result {
  std::optional<int> code;
  std::string out, err;
};

Result run(std::vector<std::string> args) {
  CLI::App app{"test"};
  app.require_subcommand(1);
  internal::Commands commands;
  internal::add_scene_command(app, commands);
  internal::add_scan_command(app, commands);
  args.insert(args.begin(), "sightline");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
  std::ostringstream out, err;
  Result r;
  for (const auto& c : commands) {
    if (*c.app) r.code = c.run(out, err);
  }
  r.out = out.str();
  r.err = err.str();
  return r;
}

std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(SceneFolder, RoundTrip) {
  const TempDir dir;
  SceneFolder scene;
  scene.occluders.push_back({"panel", geometry::make_box({0, 0, 0}, {1, 0.01, 1})});
  scene.obstacles.push_back({"floor", geometry::make_box({-2, -2, -0.1}, {2, 2, 0})});
  scene.targets_W.push_back({0.5, 1.0, 0.5});
  scene.provenance.scans.push_back({"/data/a.pcd", perception::parse_pose("1,2,3,0,0,1")});
  scene.provenance.parameters["voxel"] = "0.01";
  scene.provenance.methods["panel"] = "slab";
  const fs::path out = dir.path() / "scene";
  write_scene_folder(out, scene);
  EXPECT_EQ(entries(dir.path()), 1u);  // no temporary sibling left
  const auto back = read_scene_folder(out);
  ASSERT_EQ(back.occluders.size(), 1u);
  EXPECT_EQ(back.occluders[0].id, "panel");
  EXPECT_EQ(back.occluders[0].mesh.triangles.size(), 12u);
  ASSERT_EQ(back.obstacles.size(), 1u);
  EXPECT_TRUE(back.octree.empty());
  ASSERT_EQ(back.targets_W.size(), 1u);
  EXPECT_TRUE(back.targets_W[0].isApprox(scene.targets_W[0]));
  ASSERT_EQ(back.provenance.scans.size(), 1u);
  EXPECT_TRUE(back.provenance.scans[0].X_WS.isApprox(scene.provenance.scans[0].X_WS));
  EXPECT_EQ(back.provenance.parameters.at("voxel"), "0.01");
  EXPECT_EQ(back.provenance.methods.at("panel"), "slab");

  // Replacing keeps only the new content.
  scene.occluders[0].id = "wall";
  write_scene_folder(out, scene);
  EXPECT_EQ(read_scene_folder(out).occluders[0].id, "wall");
  EXPECT_FALSE(fs::exists(out / "meshes" / "panel.ply"));
  EXPECT_EQ(entries(dir.path()), 1u);
}

TEST(SceneFolder, ErrorsNameFileAndLine) {
  const TempDir dir;
  fs::create_directories(dir.path() / "s");
  std::ofstream(dir.path() / "s" / "scene.yaml")
      << "format: sightline-scene 1\noccluders:\n  - id: a\n    mesh: meshes/none.ply\n";
  EXPECT_THROWS_MESSAGE(read_scene_folder(dir.path() / "s"), FileError, "none.ply");
  std::ofstream(dir.path() / "s" / "scene.yaml")
      << "format: sightline-scene 1\ntargets:\n  - [1, 2]\n";
  EXPECT_THROWS_MESSAGE(read_scene_folder(dir.path() / "s"), InputError,
                        "scene.yaml:3: field 'targets[0]': expected a list of three numbers");
  EXPECT_THROWS_MESSAGE(read_scene_folder(dir.path() / "none"), FileError, "not a scene folder");
  SceneFolder dup;
  dup.occluders = {{"a", geometry::make_box({0, 0, 0}, {1, 1, 1})},
                   {"a", geometry::make_box({2, 0, 0}, {3, 1, 1})}};
  EXPECT_THROWS_MESSAGE(write_scene_folder(dir.path() / "dup", dup), InputError,
                        "duplicate object id 'a'");
  EXPECT_FALSE(fs::exists(dir.path() / "dup"));
}

TEST(SceneFolder, AFailedWriteKeepsTheOldFolderAndLeavesNoTemporary) {
  const TempDir dir;
  SceneFolder scene;
  scene.occluders.push_back({"panel", geometry::make_box({0, 0, 0}, {1, 0.01, 1})});
  const fs::path out = dir.path() / "scene";
  write_scene_folder(out, scene);
  // The second mesh's file name is too long for the file system: the write fails half-way.
  scene.occluders.push_back({std::string(300, 'x'), geometry::make_box({2, 0, 0}, {3, 1, 1})});
  EXPECT_THROW(write_scene_folder(out, scene), FileError);
  EXPECT_EQ(entries(dir.path()), 1u);
  const auto back = read_scene_folder(out);
  ASSERT_EQ(back.occluders.size(), 1u);
  EXPECT_EQ(back.occluders[0].id, "panel");
  // And a new folder is not created at all.
  EXPECT_THROW(write_scene_folder(dir.path() / "fresh", scene), FileError);
  EXPECT_FALSE(fs::exists(dir.path() / "fresh"));
  EXPECT_EQ(entries(dir.path()), 1u);
}

class PerceptionCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto truth = test::s_panel_scene();
    geometry::write_mesh(dir_.file("panel.ply"), truth.occluders[0].mesh);
  }
  std::string simulate(const std::string& name, const std::string& pose) {
    const auto r = run({"scan", "simulate", "--scene", dir_.file("panel.ply").string(), "--camera",
                        pose, "--intrinsics", "525,525,319.5,239.5,640,480", "--noise", "0.002",
                        "--seed", "3", "-o", dir_.file(name).string()});
    EXPECT_EQ(r.code, 0);
    EXPECT_NE(r.out.find("640 x 480"), std::string::npos) << r.out;
    return dir_.file(name).string();
  }
  TempDir dir_;
};

std::string pose_text(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.rotation());
  std::ostringstream s;
  s.precision(17);
  s << X.translation().x() << ',' << X.translation().y() << ',' << X.translation().z() << ','
    << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z();
  return s.str();
}

TEST_F(PerceptionCli, SimulateBuildAndUpdate) {
  const std::string a =
      simulate("a.pcd", pose_text(perception::look_at({0.9, 0.1, 0.3}, {0, 0, 1.2})));
  const std::string b =
      simulate("b.pcd", pose_text(perception::look_at({-0.7, 0.6, 0.4}, {0, 0, 1.2})));
  const auto scene_dir = dir_.path() / "scene";
  const auto r = run({"scene", "build", "--scan", a, "--scan", b, "--target", "0.02,0.01,1.8", "-o",
                      scene_dir.string()});
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("object_0: slab, occluder"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("octree: resolution 0.05 m"), std::string::npos) << r.out;
  const auto scene = read_scene_folder(scene_dir);
  ASSERT_EQ(scene.occluders.size(), 1u);
  EXPECT_FALSE(scene.octree.empty());
  ASSERT_EQ(scene.provenance.scans.size(), 2u);
  ASSERT_EQ(scene.targets_W.size(), 1u);

  // The same scans again: nothing changed, the id stays.
  const auto changes = dir_.file("changes.yaml");
  const auto u = run({"scene", "update", scene_dir.string(), "--scan", a, "--scan", b, "-o",
                      (dir_.path() / "scene2").string(), "--changes", changes.string()});
  ASSERT_EQ(u.code, 0);
  EXPECT_NE(u.out.find("unchanged: object_0"), std::string::npos) << u.out;
  EXPECT_NE(u.out.find("moved:\n"), std::string::npos) << u.out;
  std::ifstream in(changes);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("unchanged: [object_0]"), std::string::npos) << text;
  EXPECT_EQ(read_scene_folder(dir_.path() / "scene2").occluders.at(0).id, "object_0");
}

TEST(PerceptionCliUpdate, AMovedPanelKeepsItsIdInTheChangeList) {
  const TempDir dir;
  auto truth = test::three_panels_scene();
  const std::vector<Eigen::Vector3d> eyes{{0.0, -0.7, 0.7}, {0.7, -0.5, 0.5}, {0.1, 1.8, 0.6}};
  auto write_scans = [&](const std::string& stem) {
    std::vector<std::string> args;
    const auto scans =
        test::simulate_views(test::meshes_of(truth.occluders), eyes, {0.0, 0.65, 0.4});
    for (std::size_t k = 0; k < scans.size(); ++k) {
      const auto file = dir.file(stem + std::to_string(k) + ".pcd");
      perception::save_pcd(file, scans[k], perception::PcdFormat::binary_compressed);
      args.push_back("--scan");
      args.push_back(file.string());
    }
    return args;
  };
  auto build = write_scans("before");
  build.insert(build.begin(), {"scene", "build"});
  build.insert(build.end(), {"-o", (dir.path() / "scene").string()});
  ASSERT_EQ(run(build).code, 0);
  const auto old_scene = read_scene_folder(dir.path() / "scene");
  ASSERT_EQ(old_scene.occluders.size(), 3u);
  std::string moved_id;
  for (const auto& o : old_scene.occluders) {
    if (geometry::bounding_box(o.mesh).center().x() > 0.2) moved_id = o.id;  // panel_c
  }
  ASSERT_FALSE(moved_id.empty());

  truth.occluders[2].mesh = geometry::transformed(
      truth.occluders[2].mesh, Eigen::Isometry3d(Eigen::Translation3d(0.2, 0.0, 0.0)));
  auto update = write_scans("after");
  update.insert(update.begin(), {"scene", "update", (dir.path() / "scene").string()});
  update.insert(update.end(), {"--changes", dir.file("changes.yaml").string()});
  const auto r = run(update);
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("moved: " + moved_id), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("added:\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("removed:\n"), std::string::npos) << r.out;
  const auto changes = YAML::LoadFile(dir.file("changes.yaml").string());
  ASSERT_EQ(changes["occluders"]["moved"].size(), 1u);
  EXPECT_EQ(changes["occluders"]["moved"][0]["id"].as<std::string>(), moved_id);
  EXPECT_NEAR(changes["occluders"]["moved"][0]["displacement"][0].as<double>(), 0.2, 0.03);
  EXPECT_EQ(changes["occluders"]["unchanged"].size(), 2u);
  EXPECT_EQ(changes["occluders"]["added"].size(), 0u);
  EXPECT_EQ(changes["occluders"]["removed"].size(), 0u);
  EXPECT_GE(changes["obstacle_regions"].size(), 1u);
  // The scene was replaced in place; the moved panel has its new mesh under its old id.
  const auto new_scene = read_scene_folder(dir.path() / "scene");
  ASSERT_EQ(new_scene.occluders.size(), 3u);
  for (const auto& o : new_scene.occluders) {
    if (o.id == moved_id) {
      EXPECT_NEAR(geometry::bounding_box(o.mesh).center().x(), 0.5, 0.03);
    }
  }
}

TEST_F(PerceptionCli, ConfigFileWithScansTargetsAndJson) {
  simulate("a.pcd", pose_text(perception::look_at({0.9, 0.1, 0.3}, {0, 0, 1.2})));
  const auto config =
      dir_.write("build.yaml",
                 "scans: [a.pcd]\ntargets: [[0.02, 0.01, 1.8]]\nvoxel: 0.015\nmethod: hull\n"
                 "octree: {resolution: 0.1}\ncrop: {min: [-1, -1, 0.5], max: [1, 1, 1.5]}\n");
  const auto out = dir_.path() / "scene";
  const auto r = run({"scene", "build", "--config", config.string(), "-o", out.string(), "--json"});
  ASSERT_EQ(r.code, 0);
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["objects"].size(), 1u);
  EXPECT_EQ(j["objects"][0]["method"], "hull");
  EXPECT_GT(j["octree"]["occupied_leafs"].get<int>(), 0);
  EXPECT_TRUE(j["seconds"].contains("octree"));
  const auto scene = read_scene_folder(out);
  ASSERT_EQ(scene.targets_W.size(), 1u);
  EXPECT_EQ(scene.provenance.methods.at("object_0"), "hull");
  // The options are kept for `scene update`.
  const auto options = YAML::Load(scene.provenance.parameters.at("build_options"));
  EXPECT_DOUBLE_EQ(options["voxel"].as<double>(), 0.015);
  EXPECT_EQ(options["method"].as<std::string>(), "hull");
}

TEST_F(PerceptionCli, BadScansLeaveNoSceneFolder) {
  const std::string good =
      simulate("good.pcd", pose_text(perception::look_at({0.9, 0.1, 0.3}, {0, 0, 1.2})));
  const auto out = dir_.path() / "scene";
  const auto nan =
      dir_.write("nan.pcd",
                 "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\n"
                 "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\nnan nan nan\n");
  const auto noview = dir_.write("noview.pcd",
                                 "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                 "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto cut = dir_.write("cut.pcd", bytes.substr(0, bytes.size() / 2));
  const auto before = entries(dir_.path());
  for (const auto& [file, message] : std::vector<std::pair<fs::path, std::string>>{
           {nan, "nan.pcd: no finite point"},
           {noview, "noview.pcd: no VIEWPOINT line"},
           {cut, "cut.pcd: "},
           {dir_.file("absent.pcd"), "absent.pcd: no such file"}}) {
    EXPECT_THROWS_MESSAGE(
        run({"scene", "build", "--scan", good, "--scan", file.string(), "-o", out.string()}),
        InputError, message);
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(entries(dir_.path()), before);  // no temporary folder either
  }
  EXPECT_THROWS_MESSAGE(run({"scene", "build", "--scan", good + "@1,2,3", "-o", out.string()}),
                        InputError, "needs 7 numbers");
  const auto config = dir_.write("bad.yaml", "voxel: 0.01\nplanes:\n  distanse: 0.02\n");
  EXPECT_THROWS_MESSAGE(
      run({"scene", "build", "--scan", good, "--config", config.string(), "-o", out.string()}),
      InputError, "bad.yaml:3: field 'planes.distanse': unknown key");
  EXPECT_FALSE(fs::exists(out));
}

TEST(SceneBuildHelp, ListsEveryBuildOption) {
  CLI::App app{"test"};
  internal::Commands commands;
  internal::add_scene_command(app, commands);
  for (const char* name : {"build", "update"}) {
    const std::string help = app.get_subcommand("scene")->get_subcommand(name)->help();
    const auto fields = build_option_fields();
    ASSERT_GT(fields.size(), 30u);
    for (const auto& f : fields) {
      EXPECT_NE(help.find(f.flag + " "), std::string::npos) << name << ": " << f.flag;
    }
    EXPECT_NE(help.find("--units"), std::string::npos) << help;
    EXPECT_NE(help.find("the command line overrides the file"), std::string::npos) << help;
  }
  // Every key of the options file is an option: the file written with every field set.
  perception::SceneBuildOptions all;
  all.crop = perception::Box{{0, 0, 0}, {1, 1, 1}};
  all.split_planar_clusters = true;
  all.segmentation = perception::Segmentation::thesis;
  all.organized_distance = 0.03;
  all.sensor_min_range = 0.5;
  all.swell_ratio = 5.0;
  all.detect_millimetres = false;
  all.max_memory_gb = 2.0;
  all.plane_min_share = 0.1;
  all.plane_angle_deg = 4.0;
  std::vector<std::string> keys;
  const std::function<void(const YAML::Node&, const std::string&)> walk =
      [&](const YAML::Node& node, const std::string& prefix) {
        for (const auto& entry : node) {
          const std::string key = prefix + entry.first.as<std::string>();
          const bool group = entry.second.IsMap() && key != "crop";
          if (group) {
            walk(entry.second, key + ".");
          } else {
            keys.push_back(key);
          }
        }
      };
  walk(YAML::Load(build_options_yaml(all)), "");
  ASSERT_GT(keys.size(), 30u);
  const auto offered = build_option_fields();
  for (const auto& key : keys) {
    EXPECT_TRUE(std::any_of(offered.begin(), offered.end(), [&](const BuildOptionField& f) {
      return f.key == key;
    })) << key;
  }
}

// The scan written as a file in millimetres would be: points and VIEWPOINT x 1000.
fs::path write_scaled(const fs::path& from, const fs::path& to, double factor,
                      const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  auto scan = perception::load_pcd(from);
  for (auto& p : scan.points_W) p = (factor * p.cast<double>() + offset).cast<float>();
  scan.X_WS.translation() = factor * scan.X_WS.translation() + offset;
  perception::save_pcd(to, scan, perception::PcdFormat::binary_compressed);
  return to;
}

TEST_F(PerceptionCli, MillimetresAreRefusedAndBuiltWithUnitsMm) {
  const std::string a =
      simulate("a.pcd", pose_text(perception::look_at({0.9, 0.1, 0.3}, {0, 0, 1.2})));
  const auto mm = write_scaled(a, dir_.file("mm.pcd"), 1000.0);
  const auto out = dir_.path() / "scene";
  EXPECT_THROWS_MESSAGE(run({"scene", "build", "--scan", mm.string(), "-o", out.string()}),
                        InputError, "mm.pcd: the points span");
  EXPECT_THROWS_MESSAGE(run({"scene", "build", "--scan", mm.string(), "-o", out.string()}),
                        InputError, "pass --units mm");
  EXPECT_FALSE(fs::exists(out));
  const auto r =
      run({"scene", "build", "--scan", mm.string(), "--units", "mm", "-o", out.string(), "--json"});
  ASSERT_EQ(r.code, 0);
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["objects"].size(), 1u);
  // The same scene as from the file in metres.
  const auto m = run({"scene", "build", "--scan", a, "-o", (dir_.path() / "m").string(), "--json"});
  ASSERT_EQ(m.code, 0);
  const auto jm = nlohmann::json::parse(m.out);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(j["objects"][0]["centroid"][k].get<double>(),
                jm["objects"][0]["centroid"][k].get<double>(), 0.01);
  }
  // In a config file too.
  const auto config = dir_.write("mm.yaml", "scans: [mm.pcd]\nunits: mm\n");
  EXPECT_EQ(
      run({"scene", "build", "--config", config.string(), "-o", (dir_.path() / "c").string()}).code,
      0);
}

TEST_F(PerceptionCli, TheSharedTabletopInMillimetresIsRefused) {
  const auto dir = test::shared_scans_dir();
  if (!dir || !fs::exists(*dir / "mosd_learn" / "learn0.pcd"))
    GTEST_SKIP() << "../shared/data/scans/mosd_learn/learn0.pcd is absent";
  const auto mm =
      write_scaled(*dir / "mosd_learn" / "learn0.pcd", dir_.file("learn0_mm.pcd"), 1000.0);
  const auto out = dir_.path() / "scene";
  EXPECT_THROWS_MESSAGE(run({"scene", "build", "--scan", mm.string(), "-o", out.string()}),
                        InputError, "learn0_mm.pcd: the points span");
  const auto far = write_scaled(*dir / "mosd_learn" / "learn0.pcd", dir_.file("learn0_far.pcd"),
                                1.0, {5000.0, 0.0, 0.0});
  EXPECT_THROWS_MESSAGE(run({"scene", "build", "--scan", far.string(), "-o", out.string()}),
                        InputError, "learn0_far.pcd: the sensor origin (VIEWPOINT) (5000, 0, 0)");
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(PerceptionCli, AFarViewpointIsRefused) {
  const std::string a =
      simulate("a.pcd", pose_text(perception::look_at({0.9, 0.1, 0.3}, {0, 0, 1.2})));
  const auto far = write_scaled(a, dir_.file("far.pcd"), 1.0, {5000.0, 0.0, 0.0});
  const auto out = dir_.path() / "scene";
  EXPECT_THROWS_MESSAGE(run({"scene", "build", "--scan", far.string(), "-o", out.string()}),
                        InputError, "far.pcd: the sensor origin (VIEWPOINT) (5000.9, 0.1, 0.3)");
  EXPECT_FALSE(fs::exists(out));
  // A coarser octree reaches it.
  EXPECT_EQ(run({"scene", "build", "--scan", far.string(), "--octree-resolution", "0.2", "-o",
                 out.string()})
                .code,
            0);
}

TEST_F(PerceptionCli, WarningsAndPointCounts) {
  const Eigen::Isometry3d X = perception::look_at({0.9, 0.1, 0.3}, {0, 0, 1.2});
  const std::string a = simulate("a.pcd", pose_text(X));
  const Eigen::Vector3d behind = X * Eigen::Vector3d(0.0, 0.0, -1.0);
  const Eigen::Vector3d aside = X * Eigen::Vector3d(3.0, 0.0, 1.0);
  auto text = [](const Eigen::Vector3d& p) {
    return std::to_string(p.x()) + "," + std::to_string(p.y()) + "," + std::to_string(p.z());
  };
  const auto out = dir_.path() / "scene";
  const auto r = run({"scene", "build", "--scan", a, "--target", text(behind), "--target",
                      text(aside), "--target", "0.02,0.01,1.8", "-o", out.string(), "--json"});
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(r.err.find("warning: target 0 "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("behind every camera"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("warning: target 1 "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("outside every scan's field of view"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("target 2 "), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["warnings"].size(), 2u);
  std::size_t sum = 0;
  for (const auto& [fate, count] : j["points"].items()) sum += count.get<std::size_t>();
  EXPECT_EQ(sum, j["points_in"].get<std::size_t>());
  EXPECT_EQ(j["points_in"].get<std::size_t>(), 640u * 480u);
  EXPECT_GT(j["points"]["non_finite"].get<std::size_t>(), 0u);
  // A target inside the panel's mesh.
  const auto scene = read_scene_folder(out);
  const Eigen::Vector3d inside = geometry::bounding_box(scene.occluders.at(0).mesh).center();
  const auto r2 = run({"scene", "build", "--scan", a, "--target", text(inside), "--method", "hull",
                       "-o", (dir_.path() / "scene2").string()});
  ASSERT_EQ(r2.code, 0);
  EXPECT_NE(r2.err.find("is inside object_0"), std::string::npos) << r2.err;
  EXPECT_NE(r2.out.find("points by fate: non_finite"), std::string::npos) << r2.out;
}

TEST_F(PerceptionCli, CommandLineOptionsOverrideTheConfigFile) {
  simulate("a.pcd", pose_text(perception::look_at({0.9, 0.1, 0.3}, {0, 0, 1.2})));
  const auto config = dir_.write("build.yaml", "scans: [a.pcd]\nvoxel: 0.015\nmethod: slab\n");
  const auto out = dir_.path() / "scene";
  const auto r = run({"scene", "build", "--config", config.string(), "--voxel", "0.02", "--crop",
                      "{min: [-1, -1, 0.5], max: [1, 1, 1.5]}", "--outliers-mean-k", "10", "-o",
                      out.string()});
  ASSERT_EQ(r.code, 0);
  const auto options = YAML::Load(read_scene_folder(out).provenance.parameters.at("build_options"));
  EXPECT_DOUBLE_EQ(options["voxel"].as<double>(), 0.02);
  EXPECT_EQ(options["method"].as<std::string>(), "slab");  // from the file
  EXPECT_EQ(options["outliers"]["mean_k"].as<int>(), 10);
  EXPECT_DOUBLE_EQ(options["crop"]["max"][2].as<double>(), 1.5);
  EXPECT_THROWS_MESSAGE(run({"scene", "build", "--config", config.string(), "--voxel", "-1", "-o",
                             (dir_.path() / "bad").string()}),
                        InputError, "--voxel '-1': must be positive");
  EXPECT_THROWS_MESSAGE(
      run({"scene", "build", "--config", config.string(), "--crop",
           "{min: [1, 1, 1], max: [0, 0, 0]}", "-o", (dir_.path() / "bad").string()}),
      InputError, "--crop '{min: [1, 1, 1], max: [0, 0, 0]}': needs min < max");
  EXPECT_FALSE(fs::exists(dir_.path() / "bad"));
}

TEST(PerceptionCliDispatch, OtherSubcommandsAreNotOurs) {
  CLI::App app{"test"};
  internal::Commands commands;
  internal::add_scene_command(app, commands);
  internal::add_scan_command(app, commands);
  app.add_subcommand("other", "");
  const char* argv[] = {"sightline", "other"};
  app.parse(2, argv);
  for (const auto& c : commands) EXPECT_FALSE(*c.app);
}

}  // namespace
}  // namespace sightline::apps
