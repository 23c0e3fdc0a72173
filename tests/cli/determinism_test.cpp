// The same inputs and seed give the same files and reports, whatever the thread count: roadmap
// files, edge weights, planned and replanned paths, and the evaluation's whole output folder
// (timings aside).

#include <cctype>
#include <nlohmann/json.hpp>
#include <set>
#include <string_view>

#include "cli_support.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline {
namespace {

// Timings are the only thing allowed to differ: JSON members named "seconds", "*_seconds" or "*_s",
// and durations printed as "<number> µs|ms|s|h" in the report.
nlohmann::json without_timings(nlohmann::json j) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      const std::string& key = it.key();
      if (key == "seconds" || key.ends_with("_seconds") ||
          (key.size() > 2 && key.ends_with("_s"))) {
        it = j.erase(it);
      } else {
        it.value() = without_timings(it.value());
        ++it;
      }
    }
  } else if (j.is_array()) {
    for (auto& e : j) e = without_timings(e);
  }
  return j;
}

// Without <regex>: GCC 12 gives false -Wmaybe-uninitialized in it under ASan.
std::string without_timings(const std::string& text) {
  const auto is_word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; };
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    if (std::isdigit(static_cast<unsigned char>(text[i])) && (i == 0 || !is_word(text[i - 1]))) {
      std::size_t end = i;
      while (end < text.size() &&
             std::string_view("0123456789.e+-").find(text[end]) != std::string_view::npos)
        ++end;
      for (const std::string unit : {" µs", " ms", " s", " h"}) {
        const std::size_t after = end + unit.size();
        if (text.compare(end, unit.size(), unit) == 0 &&
            (after == text.size() || !is_word(text[after]))) {
          out += "<time>";
          i = after;
          break;
        }
      }
      if (i < end) {  // not a duration: keep the number
        out.append(text, i, end - i);
        i = end;
      }
      continue;
    }
    out += text[i++];
  }
  return out;
}

// Every regular file under `root`, by its path relative to it.
std::set<std::filesystem::path> files_under(const std::filesystem::path& root) {
  std::set<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) files.insert(std::filesystem::relative(e.path(), root));
  }
  return files;
}

void expect_same_contents(const std::filesystem::path& a, const std::filesystem::path& b) {
  SCOPED_TRACE(a.filename().string());
  ASSERT_TRUE(std::filesystem::exists(a));
  ASSERT_TRUE(std::filesystem::exists(b));
  const std::string x = slurp(a), y = slurp(b);
  if (a.extension() == ".json") {
    const auto difference = nlohmann::json::diff(without_timings(nlohmann::json::parse(x)),
                                                 without_timings(nlohmann::json::parse(y)));
    EXPECT_TRUE(difference.empty()) << difference.dump().substr(0, 2000);
  } else if (a.extension() == ".md") {
    EXPECT_EQ(without_timings(x), without_timings(y));
  } else {
    EXPECT_TRUE(x == y) << "the files differ byte for byte";
  }
}

TEST_F(RobotCli, RoadmapWeightsPathsAndReplansAreTheSameOnOneOrSeveralThreads) {
  const std::string env = "--env " + panel() + " ";
  auto moved = geometry::read_mesh(test::kExample / "panel.ply").mesh;
  for (auto& v : moved.vertices) v.x() += 0.12;
  const auto moved_panel = inputs_.file("moved.ply");
  geometry::write_mesh(moved_panel, moved);
  // Each run writes the same names (the path files name the roadmap), then its outputs move to
  // a folder of their own.
  const std::string roadmap = out("r.slr");
  const std::string query = robot() + "--roadmap " + roadmap + " " + env +
                            "--target 0.02,0.01,1.8 --start-node 0 --goal-node 50 ";
  const std::vector<std::string> outputs{"r.slr",        "r.slr.weights", "plan.json",
                                         "dynamic.json", "replan.json",   "replan.weights"};
  for (const std::string threads : {"1", "2", "3"}) {
    SCOPED_TRACE("threads " + threads);
    const std::string t = "--threads " + threads + " ";
    RunResult r =
        run("roadmap build " + robot() + env +
            "--nodes 80 --k 6 --screen fov --target 0.02,0.01,1.8 " + t + "-o " + roadmap);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run("plan " + query + t + "--mesh " + panel() + " -o " + out("plan.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run("plan " + query + t + "--mesh " + panel() + " --planner dynamic --no-cache -o " +
            out("dynamic.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run("replan " + query + t + "--mesh '" + moved_panel.string() + "' --env '" +
            moved_panel.string() + "' -o " + out("replan.json") + " --save-weights " +
            out("replan.weights"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::filesystem::create_directory(dir_.file(threads));
    for (const auto& name : outputs)
      std::filesystem::rename(dir_.file(name), dir_.file(threads) / name);
  }
  for (const auto& name : outputs) {
    expect_same_contents(dir_.file("1") / name, dir_.file("2") / name);
    expect_same_contents(dir_.file("1") / name, dir_.file("3") / name);
  }
}

// The whole output folder of a quick evaluation (report, results, pictures, cached roadmap and
// weights) is the same on one thread and on two, timings aside.
TEST_F(RobotCli, EvaluationOutputIsTheSameOnOneOrTwoThreads) {
  const std::string dataset =
      "'" + (std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets" / "exp3_s_channel").string() +
      "'";
  for (const std::string threads : {"1", "2"}) {
    const RunResult r = run("eval " + dataset + " --quick --queries 3 --threads " + threads +
                            " -o " + out("eval" + threads));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const auto one = dir_.file("eval1"), two = dir_.file("eval2");
  const auto files = files_under(one);
  EXPECT_EQ(files, files_under(two));
  EXPECT_TRUE(files.contains("report.md"));
  EXPECT_TRUE(files.contains("results.json"));
  for (const auto& f : files) expect_same_contents(one / f, two / f);
}

}  // namespace
}  // namespace sightline
