// The bad-input matrix through the CLI: every subcommand, every kind of bad file or value.
//
// Each case runs the executable and expects what Cli::expect_refused checks: a non-zero exit,
// one line on stderr holding the expected fragment (which names the file, and the line and field
// where they are known), and nothing left in the output folder. The valid inputs come from
// datasets/ or are made with the CLI (a tiny roadmap, its weights, a scene folder with its octree);
// the bad ones are made from them: missing, empty, cut in half, bytes flipped, garbage, wrong
// types, NaN/inf, out-of-range numbers, unknown keys and options. Cases cli_test.cpp has already
// (a missing mesh for boundary, an empty OFF, malformed CSV rows, the mount and URDF basics, ...)
// are not repeated.

#include <memory>
#include <vector>

#include "cli_support.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline {
namespace {

struct Case {
  std::string args;     // after `sightline`
  std::string message;  // a fragment of the one-line error
};

std::string first_half(const std::string& bytes) { return bytes.substr(0, bytes.size() / 2); }

// Every 7th byte from a third of the way in, changed.
std::string flipped(std::string bytes) {
  for (std::size_t i = bytes.size() / 3; i < bytes.size(); i += 7)
    bytes[i] = static_cast<char>(bytes[i] ^ 0x5a);
  return bytes;
}

// Every occurrence (no <regex>: GCC 12 gives false -Wmaybe-uninitialized in it under ASan).
std::string replaced_all(std::string text, const std::string& from, const std::string& to) {
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

// The line that starts with `key`, replaced by `line`.
std::string with_line(std::string text, const std::string& key, const std::string& line) {
  const auto at = text.find(key);
  EXPECT_NE(at, std::string::npos) << key;
  if (at != std::string::npos) text.replace(at, text.find('\n', at) - at, line);
  return text;
}

const std::string kGarbage =
    std::string("\x00\x01\x02 garbage \xff\xfe\n", 16) + "not what it should be\n";

// The valid inputs made once for all tests (a roadmap, its weights, a scene folder, an octree),
// and the bad files written from them.
class BadInput : public test::RobotCli {
 protected:
  static fs::path shared() {
    static const std::unique_ptr<test::TempDir> dir = [] {
      auto d = std::make_unique<test::TempDir>();
      fs::create_directories(d->path() / "good");
      return d;
    }();
    return dir->path();
  }

  void SetUp() override {
    if (fs::exists(good("panel.stl"))) return;  // made last
    const std::string env = "--env " + panel() + " ";
    RunResult r =
        run("roadmap build " + robot() + env + "--nodes 10 --k 3 -o " + quoted(good("r.slr")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run("plan " + robot() + "--roadmap " + quoted(good("r.slr")) + " --mesh " + panel() + " " +
            env + target() + "--start-node 0 --goal-node 5 -o " + quoted(good("p.json")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run("scene build --scan " + quoted(kExp3 / "scans" / "view_1.pcd") + " --scan " +
            quoted(kExp3 / "scans" / "view_2.pcd") + " " + target() + "-o " +
            quoted(good("scene")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto panel_mesh = geometry::read_mesh(kExample / "panel.ply").mesh;
    for (const char* format : {"ply", "off", "obj", "stl"})
      geometry::write_mesh(good(std::string("panel.") + format), panel_mesh);
  }

  static fs::path good(const std::string& name) { return shared() / "good" / name; }
  // Writes a bad input file (with a '/' in the name, in a folder) and returns its path; bad()
  // returns it quoted for a command line.
  static fs::path write_bad(const std::string& name, const std::string& content) {
    const fs::path p = shared() / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }
  static std::string bad(const std::string& name, const std::string& content) {
    return quoted(write_bad(name, content));
  }
  static std::string missing(const std::string& name) {
    return quoted(shared() / "missing" / name);
  }
  // A copy of the good scene folder with its scene.yaml or octree.bt replaced.
  static std::string scene_with(const std::string& name, const std::string& file,
                                const std::string& content) {
    const fs::path dir = shared() / name;
    fs::remove_all(dir);
    fs::copy(good("scene"), dir, fs::copy_options::recursive);
    std::ofstream(dir / file, std::ios::binary) << content;
    return quoted(dir);
  }

  static std::string target() { return "--target 0.02,0.01,1.8 "; }
  std::string roadmap() const { return "--roadmap " + quoted(good("r.slr")) + " "; }
  // A query on the good roadmap, with the robot, target and goal options given.
  std::string query(const std::string& command, const std::string& robot_options,
                    const std::string& target_option, const std::string& goal) const {
    return command + " " + robot_options + roadmap() + "--mesh " + panel() + " --env " + panel() +
           " " + target_option + "--start-node 0 --goal-node " + goal + " ";
  }
  std::string plan() const { return query("plan", robot(), target(), "5"); }
  std::string replan() const { return query("replan", robot(), target(), "5"); }
  static std::string urdf() { return "--robot " + quoted(kCrs / "crs_a465.urdf") + " "; }
  static std::string mount() { return "--mount " + quoted(kCrs / "mount.yaml") + " "; }
  static std::string q() { return "--q 0,0,0,0,0,0 "; }
  static std::string scan(const std::string& name) { return quoted(kExp3 / "scans" / name); }
  std::string simulate() const {
    return "scan simulate --mesh " + panel() +
           " --camera 0.7,-0.7,0.4,0.83368,-0.398159,-0.164923,0.345322 "
           "--intrinsics 26,26,16,12,32,24 ";
  }

  // Each case on its own: what one left behind is reported once, not by every later case.
  void expect_all_refused(const std::vector<Case>& cases) {
    for (const auto& c : cases) {
      expect_refused(c.args, c.message);
      for (const auto& e : fs::directory_iterator(dir_.path())) fs::remove_all(e.path());
    }
  }
};

// ---- meshes: PLY, OFF, OBJ, STL, through every subcommand that reads one ----------------------

TEST_F(BadInput, MeshFilesInEveryFormat) {
  std::vector<Case> cases;
  for (const std::string format : {"ply", "off", "obj", "stl"}) {
    const std::string valid = slurp(good("panel." + format));
    auto boundary = [&](const std::string& mesh) {
      return "boundary --mesh " + mesh + " " + target() + "--out " + out("b.ply");
    };
    if (format != "off")
      cases.push_back({boundary(bad("empty." + format, "")), "empty." + format + ": "});
    cases.push_back({boundary(bad("half." + format, first_half(valid))), "half." + format + ": "});
    cases.push_back({boundary(bad("garbage." + format, kGarbage)), "garbage." + format + ": "});
    if (format != "stl")
      cases.push_back({boundary(missing("panel." + format)), "panel." + format + ": no such file"});
  }
  // Flipped bytes: text formats no longer parse; a binary STL's header counts more triangles.
  for (const std::string format : {"ply", "off", "obj"}) {
    cases.push_back({"boundary --mesh " +
                         bad("flip." + format, flipped(slurp(good("panel." + format)))) + " " +
                         target() + "--out " + out("b.ply"),
                     "flip." + format + ": "});
  }
  std::string stl = slurp(good("panel.stl"));
  stl[80] = '\xff';
  stl[81] = '\xff';
  cases.push_back({"boundary --mesh " + bad("count.stl", stl) + " " + target(),
                   "count.stl: malformed or truncated mesh file"});

  // Wrong types, NaN/inf and out-of-range numbers in the text formats: the first vertex's x.
  const std::string ply = slurp(good("panel.ply")), off = slurp(good("panel.off")),
                    obj = slurp(good("panel.obj"));
  auto ply_vertex = [&](const std::string& x) {
    const auto body = ply.find("end_header\n") + 11;
    return ply.substr(0, body) + x + ply.substr(ply.find(' ', body));
  };
  auto off_vertex = [&](const std::string& x) {
    // The first vertex line after "OFF" and the counts.
    const auto counts_end = off.find('\n', off.find('\n') + 1) + 1;
    const auto first = off.find_first_not_of("\n", counts_end);
    return off.substr(0, first) + x + off.substr(off.find(' ', first));
  };
  auto obj_vertex = [&](const std::string& x) {
    const auto v = obj.find("\nv ") + 3;
    return obj.substr(0, v) + x + obj.substr(obj.find(' ', v));
  };
  for (const std::string value : {"abc", "nan", "inf", "1e999"}) {
    cases.push_back({"classify --mesh " + bad("v-" + value + ".ply", ply_vertex(value)) + " " +
                         target() + "--points " + points(),
                     "v-" + value + ".ply: "});
    cases.push_back({"motion " + robot() + "--mesh " +
                         bad("v-" + value + ".off", off_vertex(value)) + " " + target() +
                         "--from 0,0,0,0,0,0 --to 0,0.1,0,0,0,0",
                     "v-" + value + ".off: "});
    cases.push_back(
        {"check " + robot() + q() + "--env " + bad("v-" + value + ".obj", obj_vertex(value)),
         "v-" + value + ".obj: "});
  }
  // A face naming a vertex that does not exist.
  const auto face = ply.rfind('\n', ply.size() - 2) + 1;
  cases.push_back({"roadmap build " + robot() + "--nodes 10 --k 3 --env " +
                       bad("index.ply", ply.substr(0, face) + "3 0 1 99999\n") + " -o " +
                       out("r.slr"),
                   "index.ply: face 63 refers to vertex 99999 of 32"});
  // ASCII STL with a word and a NaN for a coordinate.
  const std::string ascii =
      "solid s\nfacet normal 0 0 1\nouter loop\nvertex X 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
      "endloop\nendfacet\nendsolid s\n";
  cases.push_back({"scan simulate --mesh " + bad("word.stl", replaced(ascii, "X", "abc")) +
                       " --camera 0,0,0,0,0,0 --intrinsics 26,26,16,12,32,24 -o " + out("s.pcd"),
                   "word.stl: "});
  cases.push_back(
      {plan() + "-o " + out("p.json") + " --mesh " + bad("nan.stl", replaced(ascii, "X", "nan")),
       "nan.stl: "});
  // Every subcommand that takes a mesh, once more with garbage.
  cases.push_back(
      {replan() + "--changed-obstacle " + bad("garbage.stl", kGarbage) + " -o " + out("p.json"),
       "garbage.stl: empty mesh"});
  cases.push_back({"motion " + robot() + "--mesh " + missing("panel.stl") + " " + target() +
                       "--from 0,0,0,0,0,0 --to 0,0,0,0,0,0",
                   "panel.stl: no such file"});
  cases.push_back({"check " + robot() + q() + "--env " + bad("panel.xyz", "0 0 0\n"),
                   "panel.xyz: unknown mesh format"});
  expect_all_refused(cases);
}

// ---- URDF ------------------------------------------------------------------------------------

TEST_F(BadInput, UrdfFiles) {
  const std::string valid = slurp(kCrs / "crs_a465.urdf");
  const std::string limit = R"(<limit lower="-3.05432619" upper="3.05432619")";
  auto robot_from = [&](const std::string& name, const std::string& text) {
    return "--robot " + bad(name, text) + " " + mount();
  };
  expect_all_refused({
      {"check " + robot_from("half.urdf", first_half(valid)) + q(), "half.urdf: not a valid URDF"},
      {"motion " + robot_from("flip.urdf", flipped(valid)) + "--mesh " + panel() + " " + target() +
           "--from 0,0,0,0,0,0 --to 0,0,0,0,0,0",
       "flip.urdf: not a valid URDF"},
      {"roadmap build " + robot_from("garbage.urdf", kGarbage) + "--nodes 10 --k 3 -o " +
           out("r.slr"),
       "garbage.urdf: not a valid URDF"},
      {"fk " +
           robot_from("abc.urdf",
                      replaced(valid, limit, R"(<limit lower="abc" upper="3.05432619")")) +
           q(),
       "abc.urdf: not a valid URDF"},
      {query("plan",
             robot_from("nan.urdf",
                        replaced(valid, limit, R"(<limit lower="nan" upper="3.05432619")")),
             target(), "5") +
           "-o " + out("p.json"),
       "nan.urdf: not a valid URDF"},
      {query("replan",
             robot_from("inf.urdf", replaced(valid, limit, R"(<limit lower="-3" upper="inf")")),
             target(), "5") +
           "-o " + out("p.json"),
       "inf.urdf: not a valid URDF"},
      {"fk " +
           robot_from("range.urdf",
                      replaced(valid, limit, R"(<limit lower="5" upper="3.05432619")")) +
           q(),
       "range.urdf: joint 'joint_1': lower limit 5 > upper limit"},
      {"fk " +
           robot_from("axis.urdf",
                      replaced(valid, R"(<axis xyz="0 0 1"/>)", R"(<axis xyz="0 0 0"/>)")) +
           q(),
       "axis.urdf: joint 'joint_1': zero axis"},
  });
}

// ---- sensor mount YAML -----------------------------------------------------------------------

TEST_F(BadInput, MountFiles) {
  const std::string valid = slurp(kCrs / "mount.yaml");
  const std::string base =
      "sensor_link: tool0\ncamera_origin: {xyz: [0, 0, 0.05], rpy: [0, 0, 0]}\n"
      "field_of_view: {horizontal: 1, vertical: 0.7}\n";
  auto with = [&](const std::string& name, const std::string& text) {
    return urdf() + "--mount " + bad(name, text) + " ";
  };
  expect_all_refused({
      {"check " + with("half.yaml", valid.substr(0, valid.find("rpy:"))) + q(),
       "half.yaml:7: field 'camera_origin.rpy': missing"},
      {"roadmap build " + with("garbage.yaml", kGarbage) + "--nodes 10 --k 3 -o " + out("r.slr"),
       "garbage.yaml: expected a mapping of mount file fields"},
      {"motion " + with("nan.yaml", replaced(base, "xyz: [0, 0, 0.05]", "xyz: [0, .nan, 0.05]")) +
           "--mesh " + panel() + " " + target() + "--from 0,0,0,0,0,0 --to 0,0,0,0,0,0",
       "nan.yaml:2: field 'camera_origin.xyz[1]': '.nan' is not a finite number"},
      {"fk " + with("inf.yaml", replaced(base, "rpy: [0, 0, 0]", "rpy: [0, .inf, 0]")) + q(),
       "inf.yaml:2: field 'camera_origin.rpy[1]': '.inf' is not a finite number"},
      {"fk " +
           with("type.yaml", replaced(base, "{xyz: [0, 0, 0.05], rpy: [0, 0, 0]}", "[0, 0, 0]")) +
           q(),
       "type.yaml:2: field 'camera_origin': expected a mapping"},
      {"fk " + with("range.yaml", base + "range: {near: 5, far: 1}\n") + q(),
       "range.yaml: camera frustum: far"},
      {"fk " + with("negative.yaml", replaced(base, "vertical: 0.7", "vertical: -0.7")) + q(),
       "negative.yaml: camera frustum: vertical_fov"},
      {"fk " + with("unknown.yaml", base + "sensor_lnk: tool0\n") + q(),
       "unknown.yaml:4: field 'sensor_lnk': unknown key"},
      {"fk " + with("fovkey.yaml", replaced(base, "vertical: 0.7", "vertical: 0.7, diagonal: 1")) +
           q(),
       "fovkey.yaml:3: field 'field_of_view.diagonal': unknown key"},
      {"fk " + with("pair.yaml", base + "allowed_collisions: [[link_1, gripper]]\n") + q(),
       "pair.yaml: field 'allowed_collisions[0]': link 'gripper' is not in"},
      {"fk " + with("pairs.yaml", base + "allowed_collisions: link_1\n") + q(),
       "pairs.yaml:4: field 'allowed_collisions': expected a list of [link, link] pairs"},
      {query("plan", with("packages.yaml", base + "packages: [a, b]\n"), target(), "5") + "-o " +
           out("p.json"),
       "packages.yaml:4: field 'packages': expected a mapping NAME: DIR"},
      {query("replan", urdf() + "--mount " + missing("mount.yaml") + " ", target(), "5") + "-o " +
           out("p.json"),
       "mount.yaml: no such file"},
  });
}

// ---- scene folders: scene.yaml and its meshes ------------------------------------------------

TEST_F(BadInput, SceneFolders) {
  const std::string valid = slurp(good("scene") / "scene.yaml");
  const std::string head = "format: sightline-scene 1\n";
  auto build = [&](const std::string& scene) {
    return "roadmap build " + robot() + "--nodes 10 --k 3 --scene " + scene + " -o " + out("r.slr");
  };
  auto scene = [&](const std::string& name, const std::string& text) {
    return scene_with(name, "scene.yaml", text);
  };
  expect_all_refused({
      {build(missing("scene")), "missing/scene/scene.yaml: no such file (not a scene folder?)"},
      {build(scene("s-empty", "")), "s-empty/scene.yaml: empty scene file"},
      {build(scene("s-half", valid.substr(0, valid.find("pose:") + 12))), "s-half/scene.yaml:"},
      {build(scene("s-garbage", kGarbage)), "s-garbage/scene.yaml: "},
      {"plan " + robot() + roadmap() + "--scene " +
           scene("s-format", "format: sightline-scene 3\n") + " " + target() +
           "--start-node 0 --goal-node 5 -o " + out("p.json"),
       "s-format/scene.yaml:1: field 'format': expected 'sightline-scene 1' or 'sightline-scene "
       "2'"},
      {"replan " + robot() + roadmap() + "--scene " +
           scene("s-list", head + "occluders: object_0\n") + " " + target() +
           "--start-node 0 --goal-node 5 -o " + out("p.json"),
       "s-list/scene.yaml:2: field 'occluders': expected a list"},
      {simulate() + "--scene " +
           scene("s-id", head + "occluders:\n  - {id: [a], mesh: meshes/object_0.ply}\n") + " -o " +
           out("s.pcd"),
       "s-id/scene.yaml:3: field 'occluders[0].id': expected a name"},
      {build(scene("s-nomesh", head + "occluders:\n  - {id: a}\n")),
       "s-nomesh/scene.yaml:3: field 'occluders[0].mesh': missing"},
      {build(scene("s-dup", head + "occluders:\n  - {id: a, mesh: meshes/object_0.ply}\n  - {id: "
                                   "a, mesh: meshes/object_0.ply}\n")),
       "s-dup/scene.yaml:4: field 'occluders[1].id': duplicate object id 'a'"},
      {build(scene("s-nan", head + "targets:\n  - [0, .nan, 1]\n")),
       "s-nan/scene.yaml:3: field 'targets[0][1]': '.nan' is not a finite number"},
      {build(scene("s-abc", head + "targets:\n  - [0, abc, 1]\n")),
       "s-abc/scene.yaml:3: field 'targets[0][1]': 'abc' is not a finite number"},
      {build(scene("s-key", head + "occluder:\n  - {id: a, mesh: meshes/object_0.ply}\n")),
       "s-key/scene.yaml:2: field 'occluder': unknown key"},
      {build(scene(
           "s-pose",
           head + "provenance:\n  scans:\n    - {file: a.pcd, pose: [1, 2, .inf, 1, 0, 0, 0]}\n")),
       "s-pose/scene.yaml:4: field 'provenance.scans[0].pose[2]': '.inf' is not a finite number"},
      {build(scene("s-params", head + "provenance:\n  parameters: [1, 2]\n")),
       "s-params/scene.yaml:3: field 'provenance.parameters': expected a mapping"},
      {build(scene("s-method",
                   head + "occluders:\n  - {id: a, mesh: meshes/object_0.ply, method: [slab]}\n")),
       "s-method/scene.yaml:3: field 'occluders[0].method': expected a name"},
      {build(scene("s-octree", head + "octree: none.bt\n")),
       "s-octree/scene.yaml:2: field 'octree': "},
      {build(scene("s-meshfile", head + "occluders:\n  - {id: a, mesh: meshes/none.ply}\n")),
       "s-meshfile/meshes/none.ply: no such file"},
      {"scene update " + scene("s-update", head + "targets: {a: 1}\n") + " --scan " +
           scan("view_3.pcd") + " -o " + out("s2"),
       "s-update/scene.yaml:2: field 'targets': expected a list"},
  });
  // A scene's mesh: garbage, and an open one.
  const std::string with_mesh = head + "occluders:\n  - {id: a, mesh: meshes/a.ply}\n";
  const std::string garbage_scene = scene("s-garbage-mesh", with_mesh);
  std::ofstream(shared() / "s-garbage-mesh" / "meshes" / "a.ply") << kGarbage;
  const std::string open_scene = scene("s-open-mesh", with_mesh);
  geometry::write_mesh(shared() / "s-open-mesh" / "meshes" / "a.ply", [&] {
    auto m = geometry::read_mesh(kExample / "panel.ply").mesh;
    m.triangles.pop_back();
    return m;
  }());
  expect_all_refused({
      {build(garbage_scene), "s-garbage-mesh/meshes/a.ply: not a PLY file"},
      {build(open_scene), "s-open-mesh/meshes/a.ply: the mesh of 'a' is not closed"},
  });
}

// ---- OctoMap octrees (.bt): --env and a scene folder's octree.bt -----------------------------

TEST_F(BadInput, OctreeFiles) {
  const std::string valid = slurp(good("scene") / "octree.bt");
  const auto data = valid.find("data\n") + 5;
  const std::string header = valid.substr(0, data), body = valid.substr(data);
  const auto size_line = header.find("size ");
  const std::string size = header.substr(size_line, header.find('\n', size_line) - size_line);
  auto check = [&](const std::string& name, const std::string& content) {
    return "check " + robot() + q() + "--env " + bad(name, content);
  };
  expect_all_refused({
      {check("empty.bt", ""), "empty.bt: not a readable OctoMap binary octree (.bt)"},
      {check("half.bt", first_half(valid)), "half.bt: truncated or corrupted octree data"},
      {check("flip.bt", header + flipped(body)), "flip.bt: corrupted octree data"},
      {check("garbage.bt", kGarbage), "garbage.bt: not a readable OctoMap binary octree (.bt)"},
      {check("res-abc.bt", replaced(valid, "res 0.05", "res abc")),
       "res-abc.bt:6: resolution 'abc' is not a number"},
      {check("res-nan.bt", replaced(valid, "res 0.05", "res nan")),
       "res-nan.bt:6: resolution 'nan' is not a number"},
      {check("res-huge.bt", replaced(valid, "res 0.05", "res 1e300")),
       "res-huge.bt:6: resolution '1e300' is not a number in (0, 1000] m"},
      {check("id.bt", replaced(valid, "id OcTree", "id ColorOcTree")),
       "id.bt:4: octree type 'ColorOcTree' is not OcTree"},
      {check("size.bt", replaced(valid, size, "size 99999")), "size.bt: corrupted octree data"},
      {check("size-abc.bt", replaced(valid, size, "size abc")),
       "size-abc.bt:5: size 'abc' is not a node count"},
      {check("tail.bt", valid + "extra"),
       "tail.bt: corrupted octree data (5 bytes after the tree)"},
      {check("two.bt", valid) + " --env " + quoted(good("scene") / "octree.bt"),
       "octree.bt: only one octree (.bt) may be given"},
      {"roadmap build " + robot() + "--nodes 10 --k 3 --env " +
           bad("b-half.bt", first_half(valid)) + " -o " + out("r.slr"),
       "b-half.bt: truncated or corrupted octree data"},
      {plan() + "-o " + out("p.json") + " --env " + bad("p-flip.bt", header + flipped(body)),
       "p-flip.bt: corrupted octree data"},
      {"roadmap build " + robot() + "--nodes 10 --k 3 --scene " +
           scene_with("o-half", "octree.bt", first_half(valid)) + " -o " + out("r.slr"),
       "o-half/octree.bt: truncated or corrupted octree data"},
      {"scene update " + scene_with("o-res", "octree.bt", replaced(valid, "res 0.05", "res -1")) +
           " --scan " + scan("view_3.pcd") + " -o " + out("s2"),
       "o-res/octree.bt:6: resolution '-1' is not a number"},
  });
}

// ---- roadmaps (.slr) and edge weights --------------------------------------------------------

TEST_F(BadInput, RoadmapAndWeightsFiles) {
  const std::string slr = slurp(good("r.slr")), weights = slurp(good("r.slr.weights"));
  std::string newer = slr;
  newer[8] = 99;
  std::string newer_weights = weights;
  newer_weights[8] = 99;
  auto plan_with = [&](const std::string& roadmap_file) {
    return "plan " + robot() + "--roadmap " + roadmap_file + " --mesh " + panel() + " --env " +
           panel() + " " + target() + "--start-node 0 --goal-node 5 -o " + out("p.json");
  };
  expect_all_refused({
      {"roadmap info " + bad("empty.slr", ""), "empty.slr: not a sightline roadmap file"},
      {"roadmap info " + bad("half.slr", first_half(slr)),
       "half.slr: truncated or corrupted roadmap file (checksum mismatch)"},
      {plan_with(bad("flip.slr", flipped(slr))),
       "flip.slr: truncated or corrupted roadmap file (checksum mismatch)"},
      {plan_with(bad("newer.slr", newer)), "newer.slr: roadmap file format version 99 is newer"},
      {plan_with(missing("r.slr")), "r.slr: no such file"},
      {"replan " + robot() + "--roadmap " + bad("garbage.slr", kGarbage) + " --mesh " + panel() +
           " " + target() + "--start-node 0 --goal-node 5 -o " + out("p.json"),
       "garbage.slr: not a sightline roadmap file"},
      {plan() + "-o " + out("p.json") + " --weights " + bad("empty.weights", ""),
       "empty.weights: not a sightline edge weights file"},
      {plan() + "-o " + out("p.json") + " --weights " + bad("half.weights", first_half(weights)),
       "half.weights: truncated or corrupted edge weights file (checksum mismatch)"},
      {replan() + "-o " + out("p.json") + " --weights " + bad("flip.weights", flipped(weights)),
       "flip.weights: truncated or corrupted edge weights file (checksum mismatch)"},
      {replan() + "-o " + out("p.json") + " --weights " + bad("newer.weights", newer_weights),
       "newer.weights: edge weights file format version 99 is newer"},
      {replan() + "-o " + out("p.json") + " --weights " + bad("garbage.weights", kGarbage),
       "garbage.weights: not a sightline edge weights file"},
      // A roadmap given as weights, and the other way round.
      {replan() + "-o " + out("p.json") + " --weights " + quoted(good("r.slr")),
       "r.slr: not a sightline edge weights file"},
      {"roadmap info " + quoted(good("r.slr.weights")),
       "r.slr.weights: not a sightline roadmap file"},
  });
}

// ---- CSV points ------------------------------------------------------------------------------

TEST_F(BadInput, CsvPointFiles) {
  const std::string valid = slurp(kExample / "points.csv");
  const auto cut = valid.find(',', valid.size() / 2);  // inside a row, after its first number
  auto classify = [&](const std::string& file) {
    return "classify --mesh " + panel() + " " + target() + "--points " + file + " --out " +
           out("c.csv");
  };
  expect_all_refused({
      {classify(bad("empty.csv", "")), "empty.csv: no points"},
      {classify(bad("half.csv", valid.substr(0, cut))), "half.csv:"},
      {classify(bad("garbage.csv", kGarbage)),
       "garbage.csv:1: expected three comma-separated numbers"},
      {classify(bad("inf.csv", "0,0,0\n0,inf,0\n")), "inf.csv:2: 'inf' is not finite"},
      {classify(bad("huge.csv", "0,0,1e400\n")), "huge.csv:1: '1e400' is out of range"},
      {classify(bad("four.csv", "0,0,0,0\n")),
       "four.csv:1: expected three comma-separated numbers x,y,z, found 4 fields"},
      {"classify --mesh " + panel() + " " + target() + "--points " + points() + " --out " +
           quoted(dir_.path() / "missing" / "c.csv"),
       "c.csv: cannot open for writing"},
  });
}

// ---- PCD scans: scene build, scene update, eval ----------------------------------------------

TEST_F(BadInput, PcdScans) {
  const std::string valid = slurp(kExp3 / "scans" / "view_1.pcd");  // binary_compressed
  const auto data = valid.find("DATA binary_compressed\n") + 23;
  const std::string header = valid.substr(0, data);
  auto build = [&](const std::string& file) {
    return "scene build --scan " + file + " -o " + out("scene");
  };
  expect_all_refused({
      {build(missing("view.pcd")), "view.pcd: no such file"},
      {build(bad("empty.pcd", "")), "empty.pcd: empty file (not a PCD file)"},
      {build(bad("half.pcd", first_half(valid))), "half.pcd: malformed point data"},
      {build(bad("flip.pcd", header + flipped(valid.substr(data)))),
       "flip.pcd: malformed point data"},
      {build(bad("garbage.pcd", kGarbage)), "garbage.pcd: line 1: unknown header entry"},
      {build(bad("width.pcd", replaced(valid, "WIDTH 320", "WIDTH abc"))),
       "width.pcd: line 7: WIDTH needs a non-negative integer"},
      {build(bad("negative.pcd", replaced(valid, "HEIGHT 240", "HEIGHT -1"))),
       "negative.pcd: line 8: HEIGHT needs a non-negative integer"},
      {build(bad("type.pcd", replaced(valid, "TYPE F F F", "TYPE U U U"))),
       "type.pcd: field 'x' must be of type F"},
      {build(bad("key.pcd", replaced(valid, "VERSION 0.7", "VERSION 0.7\nCOLOUR red"))),
       "key.pcd: line 3: unknown header entry 'COLOUR'"},
      {build(bad("zero.pcd", with_line(valid, "VIEWPOINT ", "VIEWPOINT 0 0 0 0 0 0 0"))),
       "zero.pcd: VIEWPOINT is not a valid pose"},
      {build(bad("data.pcd", replaced(valid, "DATA binary_compressed", "DATA zip"))),
       "data.pcd: malformed point data"},
      {build(scan("view_1.pcd") + "@1,2,3,1,0,0,nan"),
       "'nan' in '1,2,3,1,0,0,nan' is not a finite number"},
      {build(scan("view_1.pcd") + "@1,2,3,0,0,0,0"), "the quaternion in '1,2,3,0,0,0,0' is zero"},
      {"scene update " + quoted(good("scene")) + " --scan " + bad("u-half.pcd", first_half(valid)) +
           " -o " + out("s2"),
       "u-half.pcd: malformed point data"},
      {"scene update " + quoted(good("scene")) + " --scan " + scan("view_3.pcd") + "@1,2 -o " +
           out("s2"),
       "'1,2' needs 7 numbers"},
  });
}

// ---- scene build options (--config) and the options stored in a scene -------------------------

TEST_F(BadInput, SceneBuildOptionFiles) {
  auto build = [&](const std::string& name, const std::string& text) {
    return "scene build --scan " + scan("view_1.pcd") + " --config " + bad(name, text) + " -o " +
           out("scene");
  };
  expect_all_refused({
      {"scene build --scan " + scan("view_1.pcd") + " --config " + missing("build.yaml") + " -o " +
           out("scene"),
       "build.yaml: no such file"},
      {build("empty.yaml", ""), "empty.yaml: empty build options file"},
      {build("half.yaml", "planes: {enabled: true, distance: 0.0"), "half.yaml:1: not valid YAML"},
      {build("garbage.yaml", kGarbage),
       "garbage.yaml: expected a mapping of build options file fields"},
      {build("abc.yaml", "voxel: abc\n"),
       "abc.yaml:1: field 'voxel': 'abc' is not a finite number"},
      {build("nan.yaml", "octree: {max_range: .nan}\n"),
       "nan.yaml:1: field 'octree.max_range': '.nan' is not a finite number"},
      {build("inf.yaml", "voxel: .inf\n"),
       "inf.yaml:1: field 'voxel': '.inf' is not a finite number"},
      {build("negative.yaml", "outliers: {mean_k: -3}\n"),
       "negative.yaml:1: field 'outliers.mean_k': -3 is outside"},
      {build("float.yaml", "planes: {min_inliers: 2.5}\n"),
       "float.yaml:1: field 'planes.min_inliers': '2.5' is not a whole number"},
      {build("bool.yaml", "planes: {enabled: maybe}\n"),
       "bool.yaml:1: field 'planes.enabled': expected true or false"},
      {build("res.yaml", "octree: {resolution: 1e-9}\n"),
       "res.yaml:1: field 'octree.resolution': must be between 0.001 and 10 m"},
      {build("sizes.yaml", "clusters: {min_size: 10, max_size: 5}\n"),
       "sizes.yaml:1: field 'clusters.max_size': must be at least"},
      {build("crop.yaml", "crop: {min: [0, 0, 0], max: [1, 0, 1]}\n"),
       "crop.yaml:1: field 'crop': needs min < max"},
      {build("method.yaml", "method: magic\n"),
       "method.yaml:1: field 'method': unknown reconstruction method 'magic'"},
      {build("methods.yaml", "methods: [{method: hull}]\n"),
       "methods.yaml:1: field 'methods[0]': needs index or region"},
      {build("sphere.yaml", "self_filter: {spheres: [{centre: [0, 0, 0]}]}\n"),
       "sphere.yaml:1: field 'self_filter.spheres[0].radius': missing"},
      {build("list.yaml", "scans: {a: 1}\n"), "list.yaml:1: field 'scans': expected a list"},
      {build("prefix.yaml", "id_prefix: a/b\n"),
       "prefix.yaml:1: field 'id_prefix': must not hold /"},
      {build("key.yaml", "voxel: 0.01\nplanes:\n  distanse: 0.02\n"),
       "key.yaml:3: field 'planes.distanse': unknown key"},
      {"scene build --config " + bad("scans.yaml", "scans: [none.pcd]\n") + " -o " + out("scene"),
       "none.pcd: no such file"},
      {"scene update " + quoted(good("scene")) + " --scan " + scan("view_3.pcd") + " --config " +
           bad("u.yaml", "voxel: -1\n") + " -o " + out("s2"),
       "u.yaml:1: field 'voxel': must be positive"},
  });
  // The build options a scene stores for `scene update`, damaged.
  const std::string stored = slurp(good("scene") / "scene.yaml");
  expect_all_refused({
      {"scene update " +
           scene_with("stored-abc", "scene.yaml",
                      replaced(stored, "{voxel: 0.01,", "{voxel: abc,")) +
           " --scan " + scan("view_3.pcd") + " -o " + out("s2"),
       "stored-abc/scene.yaml: field 'provenance.parameters.build_options.voxel': 'abc' is not a "
       "finite number"},
      {"scene update " +
           scene_with("stored-yaml", "scene.yaml",
                      replaced(stored, "{voxel: 0.01,", "{voxel: [,")) +
           " --scan " + scan("view_3.pcd") + " -o " + out("s2"),
       "stored-yaml/scene.yaml: field 'provenance.parameters.build_options': not valid YAML"},
  });
}

// ---- experiment.yaml (eval) ------------------------------------------------------------------

TEST_F(BadInput, ExperimentFiles) {
  // exp3's experiment with its paths made absolute, so that it can be written elsewhere.
  std::string valid = slurp(kExp3 / "experiment.yaml");
  valid = replaced_all(valid, "../robots/", (kDatasets / "robots").string() + "/");
  for (const std::string before : {"mesh: ", "[", ", "}) {
    for (const std::string folder : {"scene/", "scans/"}) {
      valid = replaced_all(valid, before + folder, before + kExp3.string() + "/" + folder);
    }
  }
  auto eval = [&](const std::string& name, const std::string& text) {
    return "eval " + bad(name + "/experiment.yaml", text) +
           " --quick --queries 1 --no-pictures -o " + out("ev");
  };
  const fs::path half_pcd =
      write_bad("half.pcd", first_half(slurp(kExp3 / "scans" / "view_1.pcd")));
  const fs::path garbage_ply = write_bad("garbage.ply", kGarbage);
  const fs::path bad_mount = write_bad("badmount/m.yaml", "sensor_link: tool0\n");
  expect_all_refused({
      {eval("empty", ""), "empty/experiment.yaml: empty experiment file"},
      {eval("half", first_half(valid)), "half/experiment.yaml:"},
      {eval("garbage", kGarbage), "garbage/experiment.yaml: "},
      {eval("abc", replaced(valid, "nodes: 150", "nodes: abc")),
       "abc/experiment.yaml:53: field 'quick.nodes': 'abc' is not a whole number"},
      {eval("nan", replaced(valid, "lambda: 0.99", "lambda: .nan")),
       "nan/experiment.yaml:26: field 'visibility.lambda': '.nan' is not a finite number"},
      {eval("inf", replaced(valid, "epsilon: 0.01 ", "epsilon: .inf ")),
       "inf/experiment.yaml:24: field 'visibility.epsilon': '.inf' is not a finite number"},
      {eval("lambda", replaced(valid, "lambda: 0.99", "lambda: 1")),
       "lambda/experiment.yaml:23: field 'visibility.lambda': must be in [0, 1)"},
      {eval("merge", replaced(valid, "merge: 0.01", "merge: -1")),
       "merge/experiment.yaml:25: field 'visibility.merge': must not be negative"},
      {eval("k", replaced(valid, "k: 8", "k: 5000")),
       "k/experiment.yaml:54: field 'quick.k': must be less than quick.nodes"},
      {eval("seed", replaced(valid, "seed: 2009", "seed: -1")),
       "seed/experiment.yaml:35: field 'trials[0].seed': -1 is outside"},
      {eval("key", replaced(valid, "roadmap:\n", "roadmap:\n  nodez: 4\n")),
       "key/experiment.yaml:17: field 'roadmap.nodez': unknown key"},
      {eval("mesh", replaced(valid, "scene/panel.ply", "scene/none.ply")),
       "mesh/experiment.yaml: field 'trials[0].occluders[0].mesh': "},
      {eval("scan", replaced(valid, "scans/view_2.pcd", "scans/none.pcd")),
       "scan/experiment.yaml: field 'trials[0].scans[1]': "},
      {eval("urdf", replaced(valid, "crs_a465.urdf", "none.urdf")),
       "urdf/experiment.yaml: field 'robot.urdf': "},
      {eval("badscan", replaced(valid, kExp3.string() + "/scans/view_1.pcd", half_pcd.string())),
       "half.pcd: malformed point data"},
      {eval("badmesh", replaced(valid, kExp3.string() + "/scene/pillar.ply", garbage_ply.string())),
       "garbage.ply: "},
      {eval("badmount", replaced(valid, (kDatasets / "robots").string() + "/crs_a465/mount.yaml",
                                 bad_mount.string())),
       "m.yaml:1: field 'camera_origin': missing"},
  });
}

// ---- options: wrong types, NaN/inf, out-of-range numbers, unknown options, for every subcommand

TEST_F(BadInput, OptionValues) {
  const std::string from_to = "--from 0,0,0,0,0,0 --to 0,0.1,0,0,0,0 ";
  const std::string motion = "motion " + robot() + "--mesh " + panel() + " " + target() + from_to;
  const std::string build = "roadmap build " + robot() + "-o " + out("r.slr") + " ";
  const std::string eval = "eval " + quoted(kExp3) + " --quick --queries 1 -o " + out("ev") + " ";
  const std::string scene_build =
      "scene build --scan " + scan("view_1.pcd") + " -o " + out("scene") + " ";
  const std::string scene_update = "scene update " + quoted(good("scene")) + " --scan " +
                                   scan("view_3.pcd") + " -o " + out("s2") + " ";
  const std::string simulate_out = simulate() + "-o " + out("s.pcd") + " ";
  expect_all_refused({
      // boundary, classify
      {"boundary --mesh " + panel() + " " + target() + "--radius nan",
       "--radius: 'nan' is not a positive number"},
      {"boundary --mesh " + panel() + " --target 0.02,0.01,inf",
       "--target '0.02,0.01,inf': 'inf' is not finite"},
      {"boundary --mesh " + panel() + " --target 0.02,0.01,1e400",
       "--target '0.02,0.01,1e400': '1e400' is out of range"},
      {"boundary --mesh " + panel() + " " + target() + "--out " +
           quoted(dir_.path() / "missing" / "b.ply"),
       "b.ply: cannot open for writing"},
      {"classify --mesh " + panel() + " " + target() + "--points " + points() + " --radius abc",
       "--radius: 'abc' is not a positive number"},
      {"classify --mesh " + panel() + " " + target() + "--points " + points() + " --bogus",
       "--bogus"},
      // fk, check
      {"fk " + robot() + "--q 0,0,0,0,0,abc", "--q '0,0,0,0,0,abc': 'abc' is not a number"},
      {"fk " + robot() + "--q 0,0,0,0,0,inf", "--q '0,0,0,0,0,inf': 'inf' is not finite"},
      {"fk " + robot() + q() + "--bogus", "--bogus"},
      {"check " + robot() + "--q 0,0,0,0,0,1e999",
       "--q '0,0,0,0,0,1e999': '1e999' is out of range"},
      {"check " + robot() + q() + "--unknown occupied --bogus", "--bogus"},
      // roadmap build, roadmap info
      {build + "--nodes -5", "--nodes: '-5' is not a whole number >= 0"},
      {build + "--nodes 1e3", "--nodes: '1e3' is not a whole number >= 0"},
      {build + "--nodes 99999999999999999999999",
       "--nodes: '99999999999999999999999' is too large"},
      {build + "--nodes 10 --k 10", "--k 10 must be less than --nodes 10"},
      {build + "--nodes 10 --k 3 --seed -1", "--seed: '-1' is not a whole number >= 0"},
      {build + "--nodes 10 --k 3 --threads abc", "--threads: 'abc' is not a whole number >= 0"},
      {build + "--nodes 10 --k 3 --orientation-weight nan",
       "--orientation-weight: 'nan' is not a number >= 0"},
      {build + "--nodes 10 --k 3 --screen fov --target 0,inf,1",
       "--target '0,inf,1': 'inf' is not finite"},
      {build + "--nodes 10 --k 3 --require 0,0,0,0,0,nan",
       "--require '0,0,0,0,0,nan': 'nan' is not finite"},
      {build + "--nodes 10 --k 3 --bogus", "--bogus"},
      {"roadmap info " + quoted(good("r.slr")) + " --bogus", "--bogus"},
      // motion
      {motion + "--epsilon nan", "--epsilon: 'nan' is not a positive number"},
      {motion + "--epsilon 0", "--epsilon: '0' is not a positive number"},
      {motion + "--lambda inf", "--lambda: 'inf' is not a number in [0, 1)"},
      {"motion " + robot() + "--mesh " + panel() + " " + target() +
           "--from 0,0,0,0,0,0 --to 0,0,0,0,0,nan",
       "--to '0,0,0,0,0,nan': 'nan' is not finite"},
      {motion + "--bogus", "--bogus"},
      // plan, replan
      {plan() + "-o " + out("p.json") + " --psi-max nan", "--psi-max: 'nan' is not a number >= 0"},
      {plan() + "-o " + out("p.json") + " --lambda nan",
       "--lambda: 'nan' is not a number in [0, 1)"},
      {plan() + "-o " + out("p.json") + " --planner dynamic --iterations 0",
       "--iterations: '0' is not a whole number >= 1"},
      {plan() + "-o " + out("p.json") + " --threads -1",
       "--threads: '-1' is not a whole number >= 0"},
      {plan() + "-o " + out("p.json") + " --start-node -1",
       "--start-node: '-1' is not a whole number >= 0"},
      {query("plan", robot(), "--target 0,0,nan ", "5") + "-o " + out("p.json"),
       "--target '0,0,nan': 'nan' is not finite"},
      {plan() + "-o " + out("p.json") + " --bogus", "--bogus"},
      {plan() + "-o " + quoted(dir_.path() / "missing" / "p.json"),
       "p.json: cannot open for writing"},
      // The weights would be written before the path: neither is left behind.
      {"plan " + robot() + "--roadmap " + quoted(good("r.slr")) + " --weights " + out("w.weights") +
           " --mesh " + panel() + " --env " + panel() + " " + target() +
           "--start-node 0 --goal-node 5 -o " + quoted(dir_.path() / "missing" / "p.json"),
       "p.json: cannot open for writing"},
      {"plan " + robot() + "--roadmap " + quoted(good("r.slr")) + " --weights " + out("w.weights") +
           " --mesh " + panel() + " --env " + panel() + " " + target() +
           "--start-node 0 --goal-node 99 -o " + out("p.json"),
       "--goal-node 99: the roadmap has 10 nodes"},
      {replan() + "-o " + out("p.json") + " --psi-max inf",
       "--psi-max: 'inf' is not a number >= 0"},
      {query("replan", robot(), target(), "99") + "-o " + out("p.json") + " --save-roadmap " +
           out("s.slr") + " --save-weights " + out("s.weights"),
       "--goal-node 99: the roadmap has 10 nodes"},
      {replan() + "-o " + out("p.json") + " --bogus", "--bogus"},
      // eval
      {eval + "--queries 0", "--queries: '0' is not a whole number >= 1"},
      {eval + "--threads -1", "--threads: '-1' is not a whole number >= 0"},
      {eval + "--bogus", "--bogus"},
      // scene build, scene update
      {scene_build + "--target 0,nan,1", "--target '0,nan,1': 'nan' is not finite"},
      {scene_build + "--bogus", "--bogus"},
      {scene_update + "--changes " + quoted(dir_.path() / "missing" / "changes.yaml"),
       "changes.yaml: cannot open for writing"},
      {scene_update + "--bogus", "--bogus"},
      {"scene bogus", "subcommand"},
      // scan simulate
      {simulate_out + "--noise nan", "--noise: 'nan' is not a number >= 0"},
      {simulate_out + "--noise-quadratic -1", "--noise-quadratic: '-1' is not a number >= 0"},
      {simulate_out + "--dropout 2", "--dropout: '2' is not a number in [0, 1]"},
      {simulate_out + "--seed -1", "--seed: '-1' is not a whole number >= 0"},
      {simulate_out + "--range 5,1", "depth camera: the range needs 0 <= min < max"},
      {simulate_out + "--range 1,2,3", "--range: '1,2,3' needs MIN,MAX"},
      {simulate_out + "--format xyz", "--format"},
      {simulate_out + "--bogus", "--bogus"},
      {"scan simulate --mesh " + panel() +
           " --camera 0,0,0,0,0,abc --intrinsics 26,26,16,12,32,24 -o " + out("s.pcd"),
       "--camera: 'abc' in '0,0,0,0,0,abc' is not a finite number"},
      {"scan simulate --mesh " + panel() +
           " --camera 0,0,0,0,0,0 --intrinsics 26,26,16,12,32.5,24 -o " + out("s.pcd"),
       "--intrinsics: WIDTH and HEIGHT must be positive integers"},
      {"scan simulate --mesh " + panel() +
           " --camera 0,0,0,0,0,0 --intrinsics nan,26,16,12,32,24 -o " + out("s.pcd"),
       "--intrinsics 'nan,26,16,12,32,24': 'nan' is not finite"},
      // Looking away from the panel: no return, and no scan written.
      {"scan simulate --mesh " + panel() +
           " --camera 0,0,5,0,0,0 --intrinsics 26,26,16,12,32,24 -o " + out("s.pcd"),
       "--camera '0,0,5,0,0,0': no ray of the camera hits the scene"},
      {"scan simulate --mesh " + panel() +
           " --camera 0,0,0,0,0,0 --intrinsics 26,26,16,12,32,24 -o " +
           quoted(dir_.path() / "missing" / "s.pcd"),
       "s.pcd: "},
      {"scan bogus", "subcommand"},
  });
}

// Bugs in perception/src/pcd_io.cpp that the matrix finds (see the report of the change that
// added this file); enable when fixed.
TEST_F(BadInput, PcdValuesThePcdReaderAccepts) {
  const std::string valid = slurp(kExp3 / "scans" / "view_1.pcd");
  auto build = [&](const std::string& file) {
    return "scene build --scan " + file + " -o " + out("scene");
  };
  const std::string ascii =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3\n";
  expect_all_refused({
      {build(bad("vp-nan.pcd", replaced(valid, "VIEWPOINT 0.7", "VIEWPOINT nan"))), "vp-nan.pcd: "},
      {build(bad("vp-abc.pcd", replaced(valid, "VIEWPOINT 0.7", "VIEWPOINT abc"))), "vp-abc.pcd: "},
      {build(bad("points.pcd", replaced(valid, "POINTS 76800", "POINTS 99999999999"))),
       "points.pcd: "},
      {build(bad("ascii-abc.pcd", ascii + "1 abc 3\n")), "ascii-abc.pcd: "},
  });
}

}  // namespace
}  // namespace sightline
