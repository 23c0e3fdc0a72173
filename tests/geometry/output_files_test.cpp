#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <set>
#include <string>

#include "../support/expect_throws.hpp"
#include "../support/temp_dir.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every name in the folder, recursively, relative to it.
std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    names.insert(e.path().lexically_relative(dir).string());
  return names;
}

// A process id that is not running (a child that has exited and been reaped).
pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

// Writes `content` to dir/name, making the folders it needs.
void put(const test::TempDir& dir, const std::string& name, const std::string& content) {
  fs::create_directories(dir.file(name).parent_path());
  dir.write(name, content);
}

auto writes(const std::string& text) {
  return [text](std::ostream& os) { os << text; };
}

TEST(OutputFiles, ReplacingAFileKeepsItsPermissions) {
  test::TempDir dir;
  const auto file = dir.write("out.json", "old");
  fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write);
  write_file_atomically(file, writes("new"));
  EXPECT_EQ(slurp(file), "new");
  EXPECT_EQ(fs::status(file).permissions(), fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(listing(dir.path()), (std::set<std::string>{"out.json"}));
}

TEST(OutputFiles, RefusesDeviceNodesAndFolders) {
  EXPECT_THROWS_MESSAGE(write_file_atomically("/dev/null", writes("x")), InputError,
                        "not a regular file");
  EXPECT_THROWS_MESSAGE(write_file_atomically("/dev/full", writes("x")), InputError,
                        "not a regular file");
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  test::TempDir dir;
  fs::create_directory(dir.file("folder"));
  EXPECT_THROWS_MESSAGE(write_file_atomically(dir.file("folder"), writes("x")), InputError,
                        "is a folder");
  ASSERT_EQ(::mkfifo(dir.file("fifo").c_str(), 0600), 0);
  EXPECT_THROWS_MESSAGE(check_file_output(dir.file("fifo")), InputError, "not a regular file");
  EXPECT_EQ(listing(dir.path()), (std::set<std::string>{"fifo", "folder"}));
}

TEST(OutputFiles, ALinkIsFollowedAndKept) {
  test::TempDir dir;
  const auto target = dir.write("target.txt", "old");
  fs::create_symlink(target, dir.file("link.txt"));
  write_file_atomically(dir.file("link.txt"), writes("new"));
  EXPECT_TRUE(fs::is_symlink(dir.file("link.txt")));
  EXPECT_EQ(slurp(target), "new");
  fs::create_symlink(dir.file("missing"), dir.file("dangling"));
  EXPECT_THROWS_MESSAGE(write_file_atomically(dir.file("dangling"), writes("x")), InputError,
                        "a link to nothing");
}

TEST(OutputFiles, OutputsMustDifferFromInputs) {
  test::TempDir dir;
  const auto in = dir.write("in.ply", "mesh");
  fs::create_directory(dir.file("scans"));
  const auto scan = dir.write("scans/a.pcd", "scan");
  fs::create_symlink(in, dir.file("alias.ply"));
  fs::create_hard_link(in, dir.file("hard.ply"));
  const auto refused = [&](const fs::path& out, const std::string& message) {
    EXPECT_THROWS_MESSAGE(check_outputs_distinct({in, scan}, {out}), InputError, message);
  };
  refused(in, "is the input");
  refused(dir.path() / "scans" / ".." / "in.ply", "is the input");
  refused(dir.file("alias.ply"), "is the input");
  refused(dir.file("hard.ply"), "is the input");
  refused(dir.file("scans"), "holds the input");
  refused(dir.path(), "holds the input");
  EXPECT_THROWS_MESSAGE(check_outputs_distinct({dir.file("scans")}, {dir.file("scans/new.pcd")}),
                        InputError, "inside the input folder");
  EXPECT_THROWS_MESSAGE(check_outputs_distinct({}, {dir.file("a"), dir.path() / "." / "a"}),
                        InputError, "given twice");
  check_outputs_distinct({in, scan, ""}, {dir.file("out.ply"), dir.file("scansX"), ""});
}

TEST(OutputFiles, OnlyAFolderOfTheSameKindIsReplaced) {
  test::TempDir dir;
  const auto scene_like = [](const fs::path& relative, bool folder) {
    return relative == "scene.yaml" || (folder && relative == "meshes") ||
           (!folder && relative.parent_path() == "meshes" && relative.extension() == ".ply");
  };
  check_replaceable_folder(dir.file("absent"), "scene folder", scene_like);
  fs::create_directory(dir.file("empty"));
  check_replaceable_folder(dir.file("empty"), "scene folder", scene_like);
  put(dir, "scene/scene.yaml", "");
  put(dir, "scene/meshes/a.ply", "");
  dir.write("scene.yaml", "");  // a file, not a folder
  check_replaceable_folder(dir.file("scene"), "scene folder", scene_like);
  put(dir, "scene/meshes/notes.txt", "mine");
  EXPECT_THROWS_MESSAGE(check_replaceable_folder(dir.file("scene"), "scene folder", scene_like),
                        InputError, "holds 'meshes/notes.txt'");
  EXPECT_THROWS_MESSAGE(
      check_replaceable_folder(dir.file("scene.yaml"), "scene folder", scene_like), InputError,
      "not a folder");
}

TEST(OutputFiles, ATransactionCommitsFilesAndAFolderTogether) {
  test::TempDir dir;
  dir.write("a.txt", "old a");
  put(dir, "scene/old.txt", "old scene");
  OutputTransaction outputs;
  outputs.write(dir.file("a.txt"), writes("new a"));
  outputs.write_to(dir.file("b.txt"),
                   [](const fs::path& staged) { std::ofstream(staged) << "new b"; });
  fs::permissions(dir.file("scene"),
                  fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
  const fs::path folder = outputs.stage_folder(dir.file("scene"));
  std::ofstream(folder / "new.txt") << "new scene";
  EXPECT_EQ(slurp(dir.file("a.txt")), "old a");
  outputs.commit();
  EXPECT_EQ(slurp(dir.file("a.txt")), "new a");
  EXPECT_EQ(slurp(dir.file("b.txt")), "new b");
  EXPECT_EQ(fs::status(dir.file("scene")).permissions(),
            fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
  EXPECT_EQ(listing(dir.path()),
            (std::set<std::string>{"a.txt", "b.txt", "scene", "scene/new.txt"}));
}

TEST(OutputFiles, AFailedCommitChangesNothing) {
  test::TempDir dir;
  dir.write("a.txt", "old a");
  {
    OutputTransaction outputs;
    outputs.write(dir.file("a.txt"), writes("new a"));
    outputs.write(dir.file("b.txt"), writes("new b"));
    fs::create_directory(dir.file("b.txt"));  // appears after staging
    EXPECT_THROWS_MESSAGE(outputs.commit(), FileError, "b.txt: is not a regular file");
  }
  EXPECT_EQ(slurp(dir.file("a.txt")), "old a");
  EXPECT_EQ(listing(dir.path()), (std::set<std::string>{"a.txt", "b.txt"}));
  {
    OutputTransaction outputs;
    outputs.write(dir.file("a.txt"), writes("new a"));
  }  // never committed
  EXPECT_EQ(slurp(dir.file("a.txt")), "old a");
  EXPECT_EQ(listing(dir.path()), (std::set<std::string>{"a.txt", "b.txt"}));
}

TEST(OutputFiles, AKilledRunIsCleanedUpOrCompletedByTheNext) {
  test::TempDir dir;
  const std::string dead = std::to_string(dead_pid());
  // Staged but never committed: removed.
  dir.write(".x.json.sightline-tmp." + dead + ".0", "partial");
  fs::create_directories(dir.file(".scene.sightline-tmp." + dead + ".1/meshes"));
  // Staged by a live run (this process): kept.
  const std::string live = ".y.json.sightline-tmp." + std::to_string(::getpid()) + ".99";
  dir.write(live, "in progress");
  // Staged on another machine (a shared file system): whether it still runs cannot be seen: kept.
  const std::string elsewhere = ".z.json.sightline-tmp." + dead + ".7@another-host";
  dir.write(elsewhere, "in progress there");
  // A commit cut short after its journal: the first file was moved, the folder and the second
  // file were not.
  dir.write("a.txt", "new a");
  dir.write("b.txt", "old b");
  dir.write(".b.txt.sightline-tmp." + dead + ".3", "new b");
  dir.write(".b.txt.sightline-old." + dead + ".3", "old b");
  put(dir, "scene/old.txt", "old scene");
  put(dir, ".scene.sightline-tmp." + dead + ".4/new.txt", "new scene");
  const auto entry = [&](char kind, const std::string& staged, const std::string& destination,
                         const std::string& backup) {
    std::string line(1, kind);
    for (const auto& name : {staged, destination, backup}) {
      const std::string p = name.empty() ? "" : (dir.path() / name).string();
      line += " " + std::to_string(p.size()) + ":" + p;
    }
    return line + "\n";
  };
  dir.write(".sightline-journal." + dead + ".5",
            "sightline-journal 1\n" +
                entry('F', ".a.txt.sightline-tmp." + dead + ".2", "a.txt", "") +
                entry('F', ".b.txt.sightline-tmp." + dead + ".3", "b.txt",
                      ".b.txt.sightline-old." + dead + ".3") +
                entry('D', ".scene.sightline-tmp." + dead + ".4", "scene",
                      ".scene.sightline-old." + dead + ".4"));
  write_file_atomically(dir.file("other.txt"), writes("other"));  // recovers the folder first
  EXPECT_EQ(slurp(dir.file("a.txt")), "new a");
  EXPECT_EQ(slurp(dir.file("b.txt")), "new b");
  EXPECT_EQ(slurp(dir.file("scene/new.txt")), "new scene");
  EXPECT_EQ(listing(dir.path()), (std::set<std::string>{"a.txt", "b.txt", "other.txt", "scene",
                                                        "scene/new.txt", live, elsewhere}));
}

}  // namespace
}  // namespace sightline
