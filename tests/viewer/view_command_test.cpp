// `sightline view` as a user runs it: the page written, wrong or missing path files refused with a
// message naming them and nothing written.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "../cli/cli_support.hpp"
#include "sightline/viewer/viewer.hpp"

namespace sightline::test {
namespace {

class ViewCli : public RobotCli {
 protected:
  // A path file of the CRS A465 (six joints) as sightline plan writes it (format 2).
  std::string path_file(const std::string& name, std::size_t joints = 6) {
    nlohmann::json samples = nlohmann::json::array();
    for (int k = 0; k <= 10; ++k) {
      std::vector<double> q(joints, 0.0);
      q[0] = -1.0 + 0.2 * k;
      if (joints > 2) q[2] = 0.05 * k;
      samples.push_back({{"t", 0.1 * k}, {"positions", q}});
    }
    nlohmann::json j{{"format_version", 2},
                     {"waypoints", {samples.front()["positions"], samples.back()["positions"]}},
                     {"trajectory", {{"samples", samples}}}};
    return quoted(inputs_.write(name, j.dump()));
  }
  std::string view(const std::string& paths) {
    return "view " + robot() + "--mesh " + quoted(kExp3 / "scene" / "panel.ply") + " --env " +
           quoted(kExp3 / "scene" / "pillar.ply") + " --target 0.02,0.01,1.8 " + paths + " -o " +
           out("page.html");
  }
  static bool three_installed() {
    return std::filesystem::is_regular_file(viewer::default_three_module());
  }
};

TEST_F(ViewCli, WritesOnePage) {
  if (!three_installed()) GTEST_SKIP() << "three.js not installed (scripts/install-deps)";
  const RunResult r =
      run(view("--path " + path_file("a.json") + " --path " + path_file("b.json") + " --json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary.at("paths"), (nlohmann::json{"a.json", "b.json"}));
  EXPECT_EQ(summary.at("occluders"), 1);
  EXPECT_EQ(summary.at("obstacles"), 1);
  const auto page = slurp(dir_.file("page.html"));
  EXPECT_TRUE(page.starts_with("<!DOCTYPE html>"));
  EXPECT_EQ(summary.at("bytes").get<std::size_t>(), page.size());
  // Self-contained: nothing is fetched from anywhere.
  EXPECT_EQ(page.find("src=\"http"), std::string::npos);
  EXPECT_EQ(page.find("<script src"), std::string::npos);
}

TEST_F(ViewCli, MissingPathFileIsRefused) {
  expect_refused(
      view("--path " + path_file("good.json") + " --path " + quoted(inputs_.file("missing.json"))),
      "missing.json: cannot read the path file");
}

TEST_F(ViewCli, WrongPathFilesAreRefused) {
  expect_refused(view("--path " + path_file("three_joints.json", 3)),
                 "three_joints.json: trajectory sample 1 has 3 joint positions, the robot");
  expect_refused(view("--path " + quoted(inputs_.write("broken.json", "{\"waypoints\": ["))),
                 "broken.json: not a path file (sightline plan -o): not JSON");
  expect_refused(view("--path " + quoted(inputs_.write("other.json", "{\"nodes\": [1]}"))),
                 "other.json: not a path file");
  expect_refused(view("--path " + quoted(kExp3 / "experiment.yaml")),
                 "experiment.yaml: not a path file");
}

TEST_F(ViewCli, OutputOverAnInputIsRefused) {
  const std::string input = path_file("p.json");
  const RunResult r = run("view " + robot() + "--mesh " + panel() + " --target 0,0,1.8 --path " +
                          input + " -o " + input);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("p.json"), std::string::npos) << r.err;
  EXPECT_TRUE(nlohmann::json::accept(slurp(inputs_.file("p.json"))));
}

}  // namespace
}  // namespace sightline::test
