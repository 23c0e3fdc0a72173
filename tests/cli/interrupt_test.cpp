// SIGINT during each long stage of the CLI: exit code 130, the "interrupted" message, the previous
// run's outputs byte-identical and no stray file. The command runs on a pseudo-terminal
// (script(1)) so that it prints its progress lines, and the signal is sent once the stage's line
// shows. How soon the process ends after the signal is bounded only generously (a hang guard, not
// a speed test: the reaction times are measured by hand).

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include "../support/robots.hpp"
#include "cli_support.hpp"
#include "sightline/geometry/cancellation.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/perception/scene_build.hpp"
#include "sightline/planning/planners.hpp"
#include "sightline/planning/roadmap.hpp"

extern char** environ;

namespace sightline::test {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kHangGuard_s = 10.0;  // the process must be gone this long after the signal

// `p` quoted, and the space after it.
std::string quoted_arg(const fs::path& p) { return test::quoted(p) + " "; }

// Every entry under a folder (hidden ones too) with the content of its files.
std::map<std::string, std::string> snapshot(const fs::path& root) {
  std::map<std::string, std::string> entries;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    entries[fs::relative(e.path(), root).string()] =
        e.is_regular_file() ? slurp(e.path()) : "<not a file>";
  }
  return entries;
}

// Whether the process catches SIGINT (bit 1 of SigCgt in /proc/PID/status).
bool catches_sigint(pid_t pid) {
  std::istringstream status(slurp("/proc/" + std::to_string(pid) + "/status"));
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("SigCgt:", 0) == 0)
      return ((std::stoull(line.substr(7), nullptr, 16) >> (SIGINT - 1)) & 1) != 0;
  }
  return false;
}

struct Stopped {
  int exit_code = -1;
  double seconds = 0.0;    // from the signal to the end of the process
  std::string transcript;  // what the command printed, progress lines included
};

class InterruptCli : public RobotCli {
 protected:
  // Runs `sightline ARGS` on a pseudo-terminal, sends SIGINT once its output holds `stage` (plain
  // text: no <regex>, in which GCC 12 warns falsely under ASan) and waits for it to end (killed
  // after a minute).
  Stopped interrupt_at(const std::string& args, const std::string& stage) {
    const fs::path pid_file = inputs_.file("pid");
    const fs::path transcript = inputs_.file("transcript");
    fs::remove(pid_file);
    fs::remove(transcript);
    const fs::path shell =
        inputs_.write("run.sh", "echo $$ > '" + pid_file.string() + "'\nexec '" +
                                    std::string(SIGHTLINE_CLI) + "' " + args + "\n");
    const std::string command = "sh '" + shell.string() + "'";
    const std::string transcript_text = transcript.string();
    const char* argv[] = {"script", "-qefc", command.c_str(), transcript_text.c_str(), nullptr};
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    pid_t script = 0;
    const int spawned =
        posix_spawnp(&script, "script", &actions, nullptr, const_cast<char* const*>(argv), environ);
    posix_spawn_file_actions_destroy(&actions);
    Stopped s;
    if (spawned != 0) {
      ADD_FAILURE() << "cannot start script(1)";
      return s;
    }
    auto ended = [&](int* code) {
      int status = 0;
      if (waitpid(script, &status, WNOHANG) != script) return false;
      *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      return true;
    };
    auto sleep = [] { std::this_thread::sleep_for(std::chrono::milliseconds(10)); };
    // Until the stage shows (however slow the start: ASan on a busy machine).
    pid_t pid = 0;
    while (pid == 0 || !catches_sigint(pid) || slurp(transcript).find(stage) == std::string::npos) {
      if (ended(&s.exit_code)) {
        ADD_FAILURE() << "ended before stage '" << stage << "' showed:\n" << slurp(transcript);
        return s;
      }
      if (pid == 0 && fs::exists(pid_file)) pid = std::atoi(slurp(pid_file).c_str());
      sleep();
    }
    const auto signalled = Clock::now();
    kill(pid, SIGINT);
    while (!ended(&s.exit_code)) {
      if (Clock::now() - signalled > std::chrono::seconds(60)) {
        kill(pid, SIGKILL);  // a hang; the check of `seconds` reports it
        waitpid(script, nullptr, 0);
        break;
      }
      sleep();
    }
    s.seconds = std::chrono::duration<double>(Clock::now() - signalled).count();
    s.transcript = slurp(transcript);
    return s;
  }

  // Stopped by the signal, soon, with the outputs as they were before.
  void expect_stopped(const Stopped& s, const std::map<std::string, std::string>& before) {
    EXPECT_EQ(s.exit_code, 130) << s.transcript;
    EXPECT_NE(s.transcript.find("sightline: interrupted"), std::string::npos) << s.transcript;
    EXPECT_LT(s.seconds, kHangGuard_s);
    const auto after = snapshot(dir_.path());
    EXPECT_EQ(after.size(), before.size()) << "files appeared or disappeared";
    for (const auto& [name, content] : before) {
      const auto it = after.find(name);
      EXPECT_TRUE(it != after.end() && it->second == content) << name << " changed or disappeared";
    }
  }

  [[nodiscard]] std::string wall() const {
    return "--env " + quoted_arg(kDatasets / "exp2_wall_gap/scene/wall.ply") + "--env " +
           quoted_arg(kDatasets / "exp2_wall_gap/scene/floor.ply");
  }
};

TEST_F(InterruptCli, RoadmapBuildStopsDuringEdgeChecks) {
  ASSERT_EQ(
      run("roadmap build " + robot() + wall() + "--nodes 30 --k 5 -o " + out("r.slr")).exit_code,
      0);
  const auto before = snapshot(dir_.path());
  // Experiment 2's wall with many neighbours: the edge checks are most of the run.
  const Stopped s =
      interrupt_at("roadmap build " + robot() + wall() +
                       "--nodes 400 --k 200 --neighbours joint --threads 1 -o " + out("r.slr"),
                   "edges: ");
  expect_stopped(s, before);
}

TEST_F(InterruptCli, PlanStopsDuringEdgeWeighting) {
  const std::string roadmap = inputs_.file("r.slr").string();
  ASSERT_EQ(run("roadmap build " + robot() + "--nodes 400 --k 20 -o '" + roadmap + "'").exit_code,
            0);
  const std::string query = "plan " + robot() + "--roadmap '" + roadmap + "' --mesh " +
                            quoted_arg(kDatasets / "exp3_s_channel/scene/panel.ply") +
                            "--target 0.02,0.01,1.8 --start-node 0 --goal-node 40 --weights " +
                            out("r.weights") + " -o " + out("path.json");
  ASSERT_EQ(run(query + " --lambda 0.5").exit_code, 0);
  const auto before = snapshot(dir_.path());
  ASSERT_EQ(before.size(), 2u);
  // Another lambda: every edge is weighed again, then the weights and the path would be replaced.
  const Stopped s = interrupt_at(query + " --lambda 0.9 --threads 1", "weighting edges: ");
  expect_stopped(s, before);
}

// A closed cube of n x n squares per side, [x0, x0 + size]^3 shifted by y0 (ASCII PLY).
std::string dense_cube(int n, double x0, double y0, double size) {
  std::map<std::array<int, 3>, int> index;
  std::ostringstream vertices, faces;
  auto vertex = [&](std::array<int, 3> c) {
    const auto [it, added] = index.emplace(c, static_cast<int>(index.size()));
    if (added)
      vertices << x0 + size * c[0] / n << ' ' << y0 + size * c[1] / n << ' ' << size * c[2] / n
               << '\n';
    return it->second;
  };
  int count = 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (const int side : {0, n}) {
      for (int a = 0; a < n; ++a) {
        for (int b = 0; b < n; ++b) {
          auto at = [&](int u, int v) {
            std::array<int, 3> c{};
            c[static_cast<std::size_t>(axis)] = side;
            c[static_cast<std::size_t>((axis + 1) % 3)] = u;
            c[static_cast<std::size_t>((axis + 2) % 3)] = v;
            return vertex(c);
          };
          const int p00 = at(a, b), p10 = at(a + 1, b), p11 = at(a + 1, b + 1), p01 = at(a, b + 1);
          if (side == n) {
            faces << "3 " << p00 << ' ' << p10 << ' ' << p11 << "\n3 " << p00 << ' ' << p11 << ' '
                  << p01 << '\n';
          } else {
            faces << "3 " << p00 << ' ' << p11 << ' ' << p10 << "\n3 " << p00 << ' ' << p01 << ' '
                  << p11 << '\n';
          }
          count += 2;
        }
      }
    }
  }
  return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(index.size()) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
         std::to_string(count) + "\nproperty list uchar int vertex_indices\nend_header\n" +
         vertices.str() + faces.str();
}

TEST_F(InterruptCli, EvalStopsDuringPictures) {
  // Experiment 3 with a finely meshed obstacle out of the robot's reach: each frame of the
  // pictures is ray cast against its 77k triangles, so the picture stage takes seconds.
  const fs::path dataset = inputs_.path() / "exp3";
  fs::copy(kDatasets / "exp3_s_channel", dataset, fs::copy_options::recursive);
  std::string yaml = slurp(dataset / "experiment.yaml");
  for (std::size_t at; (at = yaml.find("../robots/")) != std::string::npos;) {
    yaml.replace(at, 10, (kDatasets / "robots").string() + "/");
  }
  yaml.replace(yaml.find("obstacles:"), 10,
               "obstacles:\n  - {id: dense, mesh: scene/dense.ply}\n  #");
  inputs_.write("exp3/experiment.yaml", yaml);
  inputs_.write("exp3/scene/dense.ply", dense_cube(80, 2.0, 1.5, 0.5));
  const std::string eval =
      "eval " + quoted_arg(dataset) + "--quick --ground-truth -o " + out("report");
  ASSERT_EQ(run(eval + " --queries 4").exit_code, 0);
  const auto before = snapshot(dir_.path());
  ASSERT_TRUE(before.count("report/report.md") && before.count("report/pictures"));
  // More queries: the report would change; the cached roadmap and weights are reused.
  const Stopped s = interrupt_at(eval + " --queries 5", "pictures: ");
  expect_stopped(s, before);
}

TEST_F(InterruptCli, SceneBuildStopsDuringOctree) {
  std::string scans;
  for (int i = 1; i <= 3; ++i)
    scans += "--scan " +
             quoted_arg(kDatasets / ("exp3_s_channel/scans/view_" + std::to_string(i) + ".pcd"));
  ASSERT_EQ(run("scene build " + scans + "--target 0.02,0.01,1.8 -o " + out("cell")).exit_code, 0);
  const auto before = snapshot(dir_.path());
  // A 1280 x 960 scan inserted eight times into a 1 cm octree: the octree is most of the run.
  const fs::path big = inputs_.file("big.pcd");
  std::string meshes;
  for (const char* m : {"panel", "floor", "pillar"})
    meshes +=
        "--mesh " + quoted_arg(kDatasets / "exp3_s_channel/scene" / (std::string(m) + ".ply"));
  ASSERT_EQ(run("scan simulate " + meshes +
                "--camera 0.7,-0.7,0.4,0.83368,-0.398159,-0.164923,0.345322 "
                "--intrinsics 1050,1050,639.5,479.5,1280,960 --noise 0.002 -o '" +
                big.string() + "'")
                .exit_code,
            0);
  const fs::path config = inputs_.write("fine.yaml", "voxel: 0.005\noctree:\n  resolution: 0.01\n");
  std::string many;
  for (int i = 0; i < 8; ++i) many += "--scan '" + big.string() + "' ";
  const Stopped s = interrupt_at("scene build --config '" + config.string() + "' " + many +
                                     "--target 0.02,0.01,1.8 -o " + out("cell"),
                                 "merge+crop");
  expect_stopped(s, before);
}

// The libraries' hooks, without the CLI: each long computation polls its hook (up to its last
// step) and throws Cancelled when the hook says so.

// A hook that asks to stop at its n-th poll (0: never), counting the polls.
class StopAt {
 public:
  explicit StopAt(std::size_t n) : n_(n) {}
  [[nodiscard]] CancelHook hook() {
    return [this] { return ++polls_ == n_; };
  }
  [[nodiscard]] std::size_t polls() const { return polls_; }

 private:
  std::size_t n_;
  std::atomic<std::size_t> polls_{0};
};

class CancelHooks : public ::testing::Test {
 protected:
  CancelHooks()
      : robot_(gantry_robot()), checker_(robot_, {}, {}), boundary_(occluders_, {target_}, {}) {
    options_.parameters.nodes = 60;
    options_.parameters.k = 6;
  }

  const Eigen::Vector3d target_{0.0, 0.0, 2.0};
  std::vector<geometry::Occluder> occluders_{
      {"slab", geometry::make_box({-0.2, -0.2, 0.9}, {0.2, 0.2, 1.1})}};
  planning::RobotModel robot_;
  planning::CollisionChecker checker_;
  geometry::OcclusionBoundary boundary_;
  planning::RoadmapBuildOptions options_;
};

TEST_F(CancelHooks, RoadmapBuildPollsEverySampleNodeAndEdge) {
  StopAt never(0);
  options_.cancelled = never.hook();
  const auto built = planning::build_roadmap(robot_, checker_, {}, {}, options_);
  EXPECT_GE(never.polls(), built.stats.samples + built.stats.nodes + built.stats.candidate_edges);
  StopAt last(never.polls());  // the same build, stopped at its last poll (an edge check)
  options_.cancelled = last.hook();
  EXPECT_THROW((void)planning::build_roadmap(robot_, checker_, {}, {}, options_), Cancelled);
}

TEST_F(CancelHooks, WeighingAndPlanningStop) {
  const auto roadmap = planning::build_roadmap(robot_, checker_, {}, {}, options_).roadmap;
  const planning::VisibilityTarget target{&boundary_, nullptr, 0, target_};
  StopAt never(0);
  planning::WeighOptions weigh;
  weigh.cancelled = never.hook();
  EXPECT_EQ(planning::weigh_edges(roadmap, robot_, target, weigh).size(), roadmap.edges().size());
  EXPECT_GE(never.polls(), roadmap.edges().size());
  StopAt last(roadmap.edges().size());
  weigh.cancelled = last.hook();
  EXPECT_THROW((void)planning::weigh_edges(roadmap, robot_, target, weigh), Cancelled);
  planning::DynamicOptions dynamic;
  dynamic.cancelled = [] { return true; };
  EXPECT_THROW((void)planning::dynamic_plan(roadmap, robot_, target, 0, 1, dynamic), Cancelled);
}

TEST_F(CancelHooks, BoundaryAndSceneBuildsStop) {
  EXPECT_THROW(
      geometry::OcclusionBoundary(occluders_, {target_}, {.cancelled = [] { return true; }}),
      Cancelled);
  perception::Scan scan;
  for (int i = 0; i < 100; ++i)
    scan.points_W.emplace_back(0.01f * static_cast<float>(i % 10),
                               0.01f * static_cast<float>(i / 10), 1.0f);
  scan.width = scan.points_W.size();
  scan.height = 1;
  scan.points_in = scan.points_W.size();
  perception::SceneBuildOptions options;
  options.cancelled = [] { return true; };
  EXPECT_THROW((void)perception::build_scene({scan}, options), Cancelled);
}

}  // namespace
}  // namespace sightline::test
