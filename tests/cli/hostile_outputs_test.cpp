// Outputs that can never destroy inputs or a user's data (issue #24, "Data loss"): every command
// refuses an output that is one of its inputs (also through a link or a hard link), a folder
// output that is not a folder of the same kind sightline wrote, and device nodes; multi-file
// outputs are all or nothing, files left by a killed run are cleaned by the next, and a replaced
// file keeps its permissions. After every refusal the inputs and the previous outputs are
// byte-identical and no file is left behind.

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <map>
#include <set>

#include "cli_support.hpp"

namespace sightline {
namespace {

// Every file and folder below `dir` with its content (folders: "/"), to compare before/after.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> s;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    s[e.path().lexically_relative(dir).string()] = e.is_directory() ? "/" : slurp(e.path());
  }
  return s;
}

class HostileOutputs : public test::RobotCli {
 protected:
  static constexpr const char* kTarget = " --target 0.02,0.01,1.8 ";

  // The inputs of a test, in inputs_: a copy of the panel mesh, the points and a 10-node roadmap.
  void SetUp() override {
    fs::copy_file(kExample / "panel.ply", in("panel.ply"));
    fs::copy_file(kExample / "points.csv", in("points.csv"));
  }
  fs::path in(const std::string& name) const { return inputs_.file(name); }
  std::string q(const std::string& name) const { return quoted(in(name)); }
  void build_roadmap() {
    const RunResult r = run("roadmap build " + robot() + "--env " + q("panel.ply") +
                            " --nodes 10 --k 3 -o " + q("r.slr"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  std::string plan_args() const {
    return "plan " + robot() + "--roadmap " + q("r.slr") + " --mesh " + q("panel.ply") + " --env " +
           q("panel.ply") + kTarget + "--start-node 0 --goal-node 5 ";
  }

  // Refused (exit 1 or 2, one line holding `message`), the inputs unchanged, no output left.
  void expect_kept(const std::string& args, const std::string& message) {
    const auto before = snapshot(inputs_.path());
    expect_refused(args, message);
    EXPECT_EQ(snapshot(inputs_.path()), before) << args;
  }
};

TEST_F(HostileOutputs, AnOutputThatIsAnInputIsRefused) {
  build_roadmap();
  const std::string is_input = "is the input";
  expect_kept("boundary --mesh " + q("panel.ply") + kTarget + "--out " + q("panel.ply"), is_input);
  expect_kept("classify --mesh " + q("panel.ply") + kTarget + "--points " + q("points.csv") +
                  " --out " + q("points.csv"),
              is_input);
  expect_kept("roadmap build " + robot() + "--env " + q("panel.ply") + " --nodes 10 --k 3 -o " +
                  q("panel.ply"),
              is_input);
  expect_kept(plan_args() + "-o " + q("r.slr"), is_input);
  expect_kept(plan_args() + "-o " + q("r.slr.weights"), "given twice");
  expect_kept(plan_args() + "--weights " + q("panel.ply") + " -o " + out("p.json"), is_input);
  expect_kept("scan simulate --mesh " + q("panel.ply") +
                  " --camera 0.7,-0.7,0.4,0.83368,-0.398159,-0.164923,0.345322 --intrinsics "
                  "26,26,16,12,32,24 -o " +
                  q("panel.ply"),
              is_input);
  // Through a symbolic link and a hard link, and spelt with "..".
  fs::create_symlink(in("panel.ply"), in("alias.ply"));
  fs::create_hard_link(in("panel.ply"), in("hard.ply"));
  for (const auto& name : {"alias.ply", "hard.ply"}) {
    expect_kept("boundary --mesh " + q("panel.ply") + kTarget + "--out " + q(name), is_input);
  }
  expect_kept("boundary --mesh " + q("panel.ply") + kTarget + "--out " +
                  quoted(inputs_.path() / ".." / inputs_.path().filename() / "panel.ply"),
              is_input);
}

TEST_F(HostileOutputs, SceneFoldersReplaceOnlySceneFolders) {
  const std::string scans = " --scan " + quoted(kExp3 / "scans" / "view_1.pcd") + " --scan " +
                            quoted(kExp3 / "scans" / "view_2.pcd") + kTarget;
  // A folder of the user's, a file, and the folder holding the scans.
  fs::create_directory(in("mine"));
  inputs_.write("mine/notes.txt", "my notes");
  expect_kept("scene build" + scans + "-o " + q("mine"), "holds 'notes.txt'");
  expect_kept("scene build" + scans + "-o " + q("points.csv"), "not a folder");
  fs::create_directory(in("scans"));
  fs::copy_file(kExp3 / "scans" / "view_1.pcd", in("scans/view_1.pcd"));
  expect_kept("scene build --scan " + q("scans/view_1.pcd") + kTarget + "-o " + q("scans"),
              "holds the input");
  // A scene folder is replaced, and an update of it writes the change list beside it, never in it.
  RunResult r = run("scene build" + scans + "-o " + out("scene"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto scene = snapshot(dir_.path());
  const std::string update =
      "scene update " + out("scene") + " --scan " + quoted(kExp3 / "scans" / "view_3.pcd");
  r = run(update + " --changes " + quoted(dir_.path() / "scene" / "scene.yaml"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("inside the input folder"), std::string::npos) << r.err;
  EXPECT_EQ(snapshot(dir_.path()), scene);
  // A file of the user's in the scene folder makes it the user's folder.
  std::ofstream(dir_.path() / "scene" / "meshes" / "readme.txt") << "mine";
  const auto with_mine = snapshot(dir_.path());
  r = run(update + " -o " + out("scene"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("holds 'meshes/readme.txt'"), std::string::npos) << r.err;
  EXPECT_EQ(snapshot(dir_.path()), with_mine);
  fs::remove(dir_.path() / "scene" / "meshes" / "readme.txt");
  r = run(update + " --changes " + out("changes.yaml"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_.path() / "changes.yaml"));
}

TEST_F(HostileOutputs, DeviceNodesAndFoldersAreNotOutputFiles) {
  for (const char* device : {"/dev/null", "/dev/full"}) {
    const RunResult r = run("boundary --mesh " + q("panel.ply") + kTarget + "--out " + device);
    EXPECT_EQ(r.exit_code, 1) << device;
    EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_character_file(device));
  }
  fs::create_directory(dir_.file("folder"));
  const RunResult r = run("boundary --mesh " + q("panel.ply") + kTarget + "--out " + out("folder"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("is a folder"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(dir_.file("folder")));
}

TEST_F(HostileOutputs, EvalWritesOnlyIntoItsOwnFolders) {
  fs::create_directory(in("mine"));
  inputs_.write("mine/thesis.tex", "years of work");
  const std::string eval = "eval " + quoted(kExp3) + " --quick --queries 1 --no-pictures -o ";
  expect_kept(eval + q("mine"), "holds 'thesis.tex'");
  expect_kept(eval + quoted(kExp3), "is the input");
  expect_kept(eval + quoted(kExp3 / "out"), "inside the input folder");
  // A sweep writes its table and cache into OUT itself: only into a folder of its own.
  expect_kept(eval + q("mine") + " --sweep lambda=0.5,0.9", "not a sweep output folder");
}

TEST_F(HostileOutputs, AMultiFileCommandWithOneBadOutputWritesNothing) {
  build_roadmap();
  RunResult r = run(plan_args() + "-o " + q("p.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // replan writes the path, the roadmap and the weights together; one of them cannot be written.
  fs::create_directory(dir_.file("taken.slr"));
  const auto before = snapshot(inputs_.path());
  r = run("replan " + robot() + "--roadmap " + q("r.slr") + " --mesh " + q("panel.ply") +
          " --env " + q("panel.ply") + kTarget + "--start-node 0 --goal-node 5 --save-roadmap " +
          out("taken.slr") + " --save-weights " + out("new.weights") + " -o " + out("p.json"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("taken.slr"), std::string::npos) << r.err;
  EXPECT_EQ(snapshot(inputs_.path()), before);
  EXPECT_EQ(snapshot(dir_.path()), (std::map<std::string, std::string>{{"taken.slr", "/"}}));
}

TEST_F(HostileOutputs, AKilledRunsFilesAreCleanedAndPermissionsKept) {
  // A file staged by a run that was killed (its process is gone).
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  const std::string stale = ".b.ply.sightline-tmp." + std::to_string(child) + ".0";
  std::ofstream(dir_.file(stale)) << "half a mesh";
  std::ofstream(dir_.file("b.ply")) << "old";
  ::chmod(dir_.file("b.ply").c_str(), 0640);
  const RunResult r = run("boundary --mesh " + q("panel.ply") + kTarget + "--out " + out("b.ply"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir_.file(stale)));
  EXPECT_NE(slurp(dir_.file("b.ply")), "old");
  struct stat st {};
  ASSERT_EQ(::stat(dir_.file("b.ply").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
}

}  // namespace
}  // namespace sightline

namespace sightline {
namespace {

// The cases a hostile tester found after the first round (each was mishandled then).
class HostileOutputsAgain : public HostileOutputs {};

TEST_F(HostileOutputsAgain, AUrdfsMeshIsAnInput) {
  std::string urdf = slurp(test::kCrs / "crs_a465.urdf");
  const std::string cylinder = R"(<geometry><cylinder radius="0.12" length="0.20"/></geometry>)";
  ASSERT_NE(urdf.find(cylinder), std::string::npos);
  // base_link's visual and collision shapes become meshes: both are the user's files.
  const auto collision = urdf.find(cylinder, urdf.find("<collision>"));
  urdf.replace(collision, cylinder.size(),
               R"(<geometry><mesh filename="base.ply" scale="0.1 0.1 0.1"/></geometry>)");
  urdf.replace(urdf.find(cylinder), cylinder.size(),
               R"(<geometry><mesh filename="look.ply"/></geometry>)");
  inputs_.write("r.urdf", urdf);
  fs::copy_file(test::kCrs / "mount.yaml", in("mount.yaml"));
  fs::copy_file(kExample / "panel.ply", in("base.ply"));
  const std::string robot = "--robot " + q("r.urdf") + " --mount " + q("mount.yaml") + " ";
  expect_kept("roadmap build " + robot + "--nodes 10 --k 3 -o " + q("base.ply"), "is the input");
  inputs_.write("look.ply", "a visual mesh, never loaded");
  expect_kept("roadmap build " + robot + "--nodes 10 --k 3 -o " + q("look.ply"), "is the input");
  fs::create_symlink(in("base.ply"), dir_.file("link.ply"));
  const auto before = snapshot(inputs_.path());
  const RunResult r = run("roadmap build " + robot + "--nodes 10 --k 3 -o " + out("link.ply"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("is the input"), std::string::npos) << r.err;
  EXPECT_EQ(snapshot(inputs_.path()), before);
}

TEST_F(HostileOutputsAgain, FolderOutputsSpeltWithDotsOrASlash) {
  const std::string scan = " --scan " + quoted(kExp3 / "scans" / "view_1.pcd") + kTarget;
  RunResult r = run("scene build" + scan + "-o " + out("s"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string dotted = quoted(dir_.path() / "s" / ".." / "s");
  r = run("scene update " + out("s") + " --scan " + quoted(kExp3 / "scans" / "view_2.pcd") +
          " -o " + dotted);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run("scene build" + scan + "-o " + dotted);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run("scene build" + scan + "-o " + quoted(dir_.path() / "new") + "/");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // Two scene folders and nothing else: no hidden staged folder, journal or stray folder.
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_.path()))
    names.insert(e.path().filename().string());
  EXPECT_EQ(names, (std::set<std::string>{"new", "s"}));
  EXPECT_TRUE(fs::exists(dir_.path() / "s" / "scene.yaml"));
  EXPECT_TRUE(fs::exists(dir_.path() / "new" / "scene.yaml"));
}

TEST_F(HostileOutputsAgain, OnlyWhatSightlineWroteCountsAsItsFolder) {
  const std::string build =
      "scene build --scan " + quoted(kExp3 / "scans" / "view_1.pcd") + kTarget + "-o ";
  // A folder of the user's that happens to hold a scene.yaml.
  fs::create_directory(in("m"));
  inputs_.write("m/scene.yaml", "my: settings\n");
  expect_kept(build + q("m"), "holds 'scene.yaml'");
  // A .ply of the user's in a scene folder's meshes/, which scene.yaml does not list.
  RunResult r = run(build + q("sc"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  inputs_.write("sc/meshes/my_fixture.ply", "keep");
  expect_kept(build + q("sc"), "holds 'meshes/my_fixture.ply'");
  // A file of the user's among an eval folder's pictures.
  const std::string eval =
      "eval " + quoted(kExp3) + " --quick --queries 1 --no-pictures -o " + q("ev");
  r = run(eval);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  inputs_.write("ev/pictures/my_notes.txt", "notes");
  expect_kept(eval, "holds 'pictures/my_notes.txt'");
  // --cache that is a file.
  expect_kept("eval " + quoted(kExp3) + " --quick --queries 1 --no-pictures -o " + out("ev2") +
                  " --cache " + q("points.csv"),
              "points.csv: not a folder (--cache)");
}

TEST_F(HostileOutputsAgain, ANameTooLongForTheFileSystemIsBadInput) {
  build_roadmap();
  const std::string name(248, 'b');
  fs::copy_file(in("r.slr"), in(name + ".sl"));
  expect_kept("plan " + robot() + "--roadmap " + q(name + ".sl") + " --mesh " + q("panel.ply") +
                  " --env " + q("panel.ply") + kTarget + "--start-node 0 --goal-node 5 -o " +
                  out("p.json"),
              "File name too long");
}

}  // namespace
}  // namespace sightline
