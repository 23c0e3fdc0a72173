// Hostile values through the CLI (issue #24, "Hangs and crashes"): finite numbers that overflow
// later, counts that exhaust memory, files far too large, non-UTF-8 paths, experiment names that
// leave the output folder.
//
// Each refusal is checked as Cli::expect_refused does (non-zero exit, one line on stderr naming
// the file or option and the problem, nothing in the output folder), plus: exit 1 or 2 (never a
// signal, never 3) and the inputs byte-identical afterwards.

#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "cli_support.hpp"

namespace sightline {
namespace {

// A closed tetrahedron as OFF, with `far` as the x of its second vertex.
std::string tetrahedron_off(const std::string& far) {
  return "OFF\n4 4 0\n0 0 0\n" + far + " 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
}

// An ASCII PCD of three points one metre in front of the sensor.
std::string small_pcd(const std::string& viewpoint) {
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\n"
         "HEIGHT 1\nVIEWPOINT " +
         viewpoint + "\nPOINTS 3\nDATA ascii\n0 0 1\n0 1 1\n1 0 1\n";
}

class HostileValues : public test::RobotCli {
 protected:
  // What the input folder holds: size, time and (for small files) bytes of each file.
  std::map<std::string, std::string> inputs_state() const {
    std::map<std::string, std::string> state;
    for (const auto& e : fs::recursive_directory_iterator(inputs_.path())) {
      if (!e.is_regular_file()) continue;
      const auto size = e.file_size();
      std::string s = std::to_string(size) + " " +
                      std::to_string(e.last_write_time().time_since_epoch().count());
      if (size < (1u << 20)) s += " " + slurp(e.path());
      state[e.path().string()] = s;
    }
    return state;
  }

  // Refused with exit 1 or 2, one line naming the problem, nothing written, inputs unchanged.
  void refused(const std::string& args, const std::string& message) {
    SCOPED_TRACE(args);
    const auto before = inputs_state();
    const RunResult r = run(args);
    EXPECT_TRUE(r.exit_code == 1 || r.exit_code == 2) << "exit " << r.exit_code << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    std::string left;
    for (const auto& e : fs::directory_iterator(dir_.path()))
      left += " " + e.path().filename().string();
    EXPECT_TRUE(left.empty()) << "partial output left behind:" << left;
    EXPECT_TRUE(inputs_state() == before) << "an input was changed";
  }

  std::string input(const std::string& name, const std::string& content) const {
    fs::create_directories(inputs_.file(name).parent_path());
    return quoted(inputs_.write(name, content));
  }
  // A sparse file of 2 GiB that starts with `header` (no disk used, nothing to read).
  std::string sparse(const std::string& name, const std::string& header) const {
    fs::create_directories(inputs_.file(name).parent_path());
    const fs::path p = inputs_.write(name, header);
    fs::resize_file(p, std::uintmax_t{2} << 30);
    return quoted(p);
  }
  std::string mount_with(const std::string& from, const std::string& to) const {
    return input("mount.yaml", replaced(slurp(kCrs / "mount.yaml"), from, to));
  }
  std::string experiment_with(const std::string& folder, const std::string& from,
                              const std::string& to) const {
    input(folder + "/experiment.yaml", replaced(slurp(kExp3 / "experiment.yaml"), from, to));
    return quoted(inputs_.file(folder));
  }
  // A scene folder of one closed tetrahedron whose scene.yaml holds `targets`.
  std::string scene_with_targets(const std::string& targets) const {
    input("scene/meshes/a.off", tetrahedron_off("1"));
    input("scene/scene.yaml",
          "format: sightline-scene 1\noccluders:\n  - id: a\n    mesh: meshes/a.off\n"
          "targets: " +
              targets + "\n");
    return quoted(inputs_.file("scene"));
  }
  std::string simulate(const std::string& scene) const {
    return "scan simulate --mesh " + scene +
           " --camera 0.3,0.3,3,0,1,0,0 --intrinsics 26,26,16,12,32,24 -o " + out("s.pcd");
  }
  static std::string q0() { return "--q 0,0,0,0,0,0 "; }
  static std::string robot_with_mount(const std::string& mount) {
    return "--robot " + quoted(kCrs / "crs_a465.urdf") + " --mount " + mount + " ";
  }
};

// ---- finite coordinates that overflow later (were SIGFPE, exit 136) ---------------------------

TEST_F(HostileValues, CoordinatesOnTheCommandLineBeyondTheWorkspaceAreRefused) {
  const std::string bound = "is beyond the workspace bound (|value| <= 1e+06)";
  refused("boundary --mesh " + panel() + " --target 1e308,0,0",
          "--target '1e308,0,0': '1e308' " + bound);
  refused("boundary --mesh " + panel() + " --target=-2e6,0,0",
          "--target '-2e6,0,0': '-2e6' " + bound);
  refused("classify --mesh " + panel() + " --target 1,0,0.5 --radius 1e308 --points " + points(),
          "--radius: '1e308' " + bound);
  refused("motion " + robot() + "--mesh " + panel() +
              " --target 0,0,1.8 --from 0,0,0,0,0,0 --to 0,0,0,0,0,1e308",
          "--to '0,0,0,0,0,1e308': '1e308' " + bound);
  refused("fk " + robot() + "--q 1e308,0,0,0,0,0", "--q '1e308,0,0,0,0,0': '1e308' " + bound);
  refused("motion " + robot() + "--mesh " + panel() +
              " --target 0,0,1.8 --from 0,0,0,0,0,0 --to 0,0,0,0,0,0 --epsilon 1e300",
          "--epsilon: '1e300' " + bound);
  refused("scan simulate --mesh " + panel() +
              " --camera 1e308,0,3,0,1,0,0 --intrinsics 26,26,16,12,32,24 -o " + out("s.pcd"),
          "--camera: '1e308' " + bound);
  refused("scene build --scan " + quoted(kExp3 / "scans" / "view_1.pcd") +
              "@1e308,0,0,1,0,0,0 -o " + out("scene"),
          "'1e308' " + bound);
}

TEST_F(HostileValues, CoordinatesInFilesBeyondTheWorkspaceAreRefused) {
  const std::string bound = "is beyond the workspace bound (|value| <= 1e+06)";
  const std::string target = " --target 0.2,0.2,5";
  refused("boundary --mesh " + input("far.off", tetrahedron_off("1e308")) + target,
          "far.off: OFF line 4: '1e308' " + bound);
  refused("boundary --mesh " +
              input("far.ply",
                    "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\n"
                    "property double y\nproperty double z\nelement face 4\n"
                    "property list uchar int vertex_indices\nend_header\n"
                    "0 0 0\n1e308 0 0\n0 1 0\n0 0 1\n"
                    "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n") +
              target,
          "far.ply: vertex 1: 1e+308 " + bound);
  refused("classify --mesh " + panel() + " --target 1,0,0.5 --points " +
              input("far.csv", "x,y,z\n0,0,0\n1e308,0,0\n"),
          "far.csv:3: '1e308' " + bound);
  refused("motion " +
              robot_with_mount(mount_with("xyz: [0.0, 0.0, 0.05]", "xyz: [1e308, 0.0, 0.05]")) +
              "--mesh " + panel() + " --target 0,0,1.8 --from 0,0,0,0,0,0 --to 0.5,0.5,0,0,0,0",
          "mount.yaml:7: field 'camera_origin.xyz[0]': '1e308' " + bound);
  refused("motion " + robot_with_mount(mount_with("far: 4.0", "far: 1e300")) + "--mesh " + panel() +
              " --target 0,0,1.8 --from 0,0,0,0,0,0 --to 0.5,0.5,0,0,0,0",
          "field 'range.far': '1e300' " + bound);
  refused(simulate(scene_with_targets("[[1e308, 0, 0]]")),
          "scene.yaml:5: field 'targets[0][0]': '1e308' " + bound);
  refused("eval " +
              experiment_with("exp", "target: [0.02, 0.01, 1.8]", "target: [0.02, 1e308, 1.8]") +
              " -o " + out("report"),
          "experiment.yaml:11: field 'target[1]': '1e308' " + bound);
  refused("scene build --scan " + quoted(kExp3 / "scans" / "view_1.pcd") + " --config " +
              input("build.yaml", "crop: {min: [-1e308, 0, 0], max: [1, 1, 1]}\n") + " -o " +
              out("scene"),
          "build.yaml:1: field 'crop.min[0]': '-1e308' " + bound);
  refused("scene build --scan " + input("far.pcd", small_pcd("1e10 0 0 1 0 0 0")) + " -o " +
              out("scene"),
          "far.pcd: VIEWPOINT: 1e+10 " + bound);
  // Points within the bound in the sensor frame, beyond it in the world.
  refused("scene build --scan " + input("edge.pcd", small_pcd("0 0 0 1 0 0 0")) +
              "@1e6,0,0,1,0,0,0 -o " + out("scene"),
          "edge.pcd: point 2 in the world frame: 1000001 " + bound);
}

// ---- counts from the command line (were std::bad_alloc, exit 3) ------------------------------

TEST_F(HostileValues, CountsOnTheCommandLineAreBounded) {
  const std::string build = "roadmap build " + robot() + "--screen none -o " + out("r.slr") + " ";
  refused(build + "--nodes 2000000000", "--nodes: '2000000000' is too large (at most 10000000)");
  refused(build + "--k 2000000000", "--k: '2000000000' is too large (at most 10000000)");
  refused(build + "--threads 2000000000", "--threads: '2000000000' is too large (at most 1024)");
  refused(build + "--seed 99999999999999999999999",
          "--seed: '99999999999999999999999' is too large");
  refused("eval " + quoted(kExp3) + " --queries 2000000000 -o " + out("report"),
          "--queries: '2000000000' is too large (at most 10000000)");
  refused("eval " + quoted(kExp3) + " --threads 5000 -o " + out("report"),
          "--threads: '5000' is too large");
  const std::string plan = "plan " + robot() + "--roadmap " + quoted(inputs_.file("r.slr")) +
                           " --mesh " + panel() + " --target 0,0,1.8 -o " + out("p.json") + " ";
  refused(plan + "--start-node 99999999999 --goal-node 1",
          "--start-node: '99999999999' is too large");
  refused(plan + "--start-node 0 --goal-node 1 --planner dynamic --iterations 2000000000",
          "--iterations: '2000000000' is too large (at most 10000000)");
  refused("scan simulate --mesh " + panel() +
              " --camera 0,0,3,0,1,0,0 --intrinsics 26,26,16,12,1000000,1000000 -o " + out("s.pcd"),
          "--intrinsics: WIDTH * HEIGHT = 1000000 * 1000000 is above the limit");
}

// ---- files judged by their size before they are read (were read whole, or bad_alloc) ---------

TEST_F(HostileValues, FilesLargerThanTheLimitAreRefusedBeforeTheyAreRead) {
  const std::string too_large = ": too large (2147483648 bytes; the limit for ";
  refused("boundary --mesh " + sparse("big.off", tetrahedron_off("1")) + " --target 0,0,1",
          "big.off" + too_large + "mesh files is 1073741824)");
  refused("boundary --mesh " + sparse("big.ply", "ply\n") + " --target 0,0,1",
          "big.ply" + too_large + "mesh files");
  refused("classify --mesh " + panel() + " --target 0,0,1 --points " + sparse("big.csv", "x,y,z\n"),
          "big.csv" + too_large + "points files");
  refused("fk " + robot_with_mount(sparse("big.yaml", "base_link: base_link\n")) + q0(),
          "big.yaml" + too_large + "mount files is 16777216)");
  refused("fk --robot " + sparse("big.urdf", "<robot name='r'>") + " --mount " +
              quoted(kCrs / "mount.yaml") + " " + q0(),
          "big.urdf" + too_large + "URDF files is 16777216)");
  refused("check " + robot() + "--env " + sparse("big.bt", "# Octomap OcTree binary file\n") + " " +
              q0(),
          "big.bt" + too_large + "octree files");
  refused("scene build --scan " + sparse("big.pcd", "# .PCD v0.7\n") + "@0,0,0,1,0,0,0 -o " +
              out("scene"),
          "big.pcd" + too_large + "PCD files");
  sparse("big/experiment.yaml", "name: big\n");
  refused("eval " + quoted(inputs_.file("big")) + " -o " + out("report"),
          "experiment.yaml" + too_large + "experiment files");
  sparse("bigscene/scene.yaml", "format: sightline-scene 1\n");
  refused(simulate(quoted(inputs_.file("bigscene"))), "scene.yaml" + too_large + "scene files");
}

// ---- non-UTF-8 paths (were a JSON exception after some outputs were written) -----------------

TEST_F(HostileValues, NonUtf8PathsWork) {
  const std::string ff = "\xff", fe = "\xfe";
  auto ok = [&](const std::string& args, const std::string& file) -> RunResult {
    SCOPED_TRACE(args);
    const RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir_.file(file))) << file;
    EXPECT_TRUE(nlohmann::json::accept(r.out)) << r.out;
    return r;
  };
  ok("boundary --mesh " + panel() + " --target 0,0,1 --json --out " + out(ff + ".ply"),
     ff + ".ply");
  ok("classify --mesh " + panel() + " --target 0,0,1 --points " + points() + " --json --out " +
         out(fe + ".csv"),
     fe + ".csv");
  ok("scan simulate --mesh " + panel() +
         " --camera 0,0,3,0,1,0,0 --intrinsics 26,26,16,12,32,24 --json -o " + out(ff + ".pcd"),
     ff + ".pcd");
  ok("roadmap build " + robot() + "--env " + panel() + " --nodes 10 --k 3 --json -o " +
         out(fe + ".slr"),
     fe + ".slr");
  ok("plan " + robot() + "--roadmap " + out(fe + ".slr") + " --mesh " + panel() + " --env " +
         panel() + " --target 0.02,0.01,1.8 --start-node 0 --goal-node 5 --json -o " +
         out(ff + ".json"),
     ff + ".json");
  const RunResult r = ok("eval " + quoted(kExp3) + " --quick --no-pictures --json -o " + out(ff),
                         ff + "/results.json");
  EXPECT_TRUE(fs::exists(dir_.file(ff) / "report.md"));
  EXPECT_NE(r.out.find("\xef\xbf\xbd"), std::string::npos) << "the invalid byte shown as U+FFFD";
}

// ---- experiment names confined to the output folder -------------------------------------------

TEST_F(HostileValues, ExperimentNamesThatLeaveTheOutputFolderAreRefused) {
  const std::string from = "name: exp3_s_channel";
  const std::string escape = "sightline-escape-" + dir_.path().filename().string();
  for (const auto& [name, message] :
       std::vector<std::pair<std::string, std::string>>{{"../" + escape, "holds a path separator"},
                                                        {"a/b", "holds a path separator"},
                                                        {"'a\\\\b'", "holds a path separator"},
                                                        {"..", "'..' is not a usable folder name"},
                                                        {"'.'", "'.' is not a usable folder name"},
                                                        {"\"a\\tb\"", "holds a control character"},
                                                        {"a\xff", "is not UTF-8 text"}}) {
    const std::string dataset = experiment_with("exp_named", from, "name: " + name);
    refused("eval --all --datasets " + quoted(inputs_.path()) + " -o " + out("reports"),
            "experiment.yaml:6: field 'name': ");
    refused("eval " + dataset + " -o " + out("report"), "experiment.yaml:6: field 'name': ");
    refused("eval " + dataset + " -o " + out("report"), message);
  }
  EXPECT_FALSE(fs::exists(dir_.path().parent_path() / escape));
  EXPECT_FALSE(fs::exists(fs::current_path() / escape));
}

}  // namespace
}  // namespace sightline
