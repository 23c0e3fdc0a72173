// The viewer page's data (sightline::viewer): what it embeds, checked against the robot's own
// forward kinematics and the ray-cast line-of-sight oracle; inconsistent inputs refused.

#include "sightline/viewer/viewer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "../support/expect_throws.hpp"
#include "../support/robots.hpp"
#include "../support/temp_dir.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/frustum.hpp"
#include "sightline/geometry/line_of_sight.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/viewer/path_file.hpp"

namespace sightline::viewer {
namespace {

using nlohmann::json;

planning::RobotModel inline_arm() {
  planning::SensorMount mount;
  mount.sensor_link = "tool0";
  mount.field_of_view = {.horizontal_fov = 1.2, .vertical_fov = 0.9, .near = 0.0, .far = 5.0};
  return planning::RobotModel::from_urdf_string(test::kInlineUrdf, "inline_arm.urdf", ".", mount);
}

// `count` configurations from lo to hi (linear), one every `dt` seconds.
ViewerPath sweep(const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                 std::size_t count, double dt = 0.1) {
  ViewerPath p{name, {}, {}};
  for (std::size_t k = 0; k < count; ++k) {
    const double s = static_cast<double>(k) / static_cast<double>(count - 1);
    p.times.push_back(dt * static_cast<double>(k));
    p.configurations.push_back((1 - s) * lo + s * hi);
  }
  return p;
}

// Every number in `j` (recursively) is finite; nlohmann writes NaN and infinity as null, so a
// null inside a numeric array counts as a failure too.
void expect_finite_numbers(const json& j, const std::string& where) {
  if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (j[i].is_null()) ADD_FAILURE() << where << "[" << i << "] is null";
      expect_finite_numbers(j[i], where + "[" + std::to_string(i) + "]");
    }
  } else if (j.is_object()) {
    for (const auto& [k, v] : j.items()) expect_finite_numbers(v, where + "." + k);
  } else if (j.is_number()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << where;
  }
}

class ViewerData : public ::testing::Test {
 protected:
  ViewerData()
      : robot_(inline_arm()),
        // A wall between the arm and the target, so that the sweep is seen, hidden and seen.
        occluders_{{"wall", geometry::make_box({0.9, -0.15, 0.0}, {1.0, 0.15, 1.2})}},
        boundary_(occluders_, {target_}, {}) {
    in_.robot = &robot_;
    in_.occluders = occluders_;
    in_.obstacles = {{"floor", geometry::make_box({-2, -2, -0.02}, {2, 2, 0})}};
    in_.boundary = &boundary_;
    in_.target_W = target_;
    in_.roadmap_W = {{0.1, 0.2, 0.3}, {0.4, 0.5, 0.6}};
    in_.paths.push_back(sweep("short", {-1.2, 0.1, 0.0}, {1.2, -0.3, 0.1}, 12));
    in_.paths.push_back(sweep("long", {0.5, 0.4, 0.0}, {-0.5, -0.4, 0.2}, 1000, 0.01));
    options_.max_frames = 50;
    options_.frame_period = 0.1;  // the short path's frames are its samples
  }

  planning::RobotModel robot_;
  Eigen::Vector3d target_{2.0, 0.0, 0.6};
  std::vector<geometry::Occluder> occluders_;
  geometry::OcclusionBoundary boundary_;
  ViewerInputs in_;
  ViewerOptions options_;
};

TEST_F(ViewerData, EmbedsEachLinkOnceAndOnePosePerLinkPerFrame) {
  const json data = json::parse(viewer_data(in_, options_));
  EXPECT_EQ(data.at("format"), "sightline-viewer");
  EXPECT_EQ(data.at("version"), 1);
  // base_link, link_1, link_2, link_3 have collision shapes; tool0 has none.
  const auto& links = data.at("robot").at("links");
  ASSERT_EQ(links.size(), 4u);
  EXPECT_EQ(links[0].at("name"), "base_link");
  EXPECT_EQ(links[3].at("name"), "link_3");
  for (const auto& l : links) {
    EXPECT_GT(l.at("triangles").size(), 0u);
    EXPECT_EQ(l.at("triangles").size() % 3, 0u);
    EXPECT_EQ(l.at("vertices").size() % 3, 0u);
  }
  ASSERT_EQ(data.at("paths").size(), 2u);
  // The short path's frames are its 12 samples (0.1 s apart); the long one (10 s) gets
  // max_frames.
  for (auto [index, frames] : {std::pair<std::size_t, std::size_t>{0, 12}, {1, 50}}) {
    const auto& p = data.at("paths")[index];
    EXPECT_EQ(p.at("times").size(), frames);
    EXPECT_EQ(p.at("link_poses").size(), frames * links.size() * 7);
    EXPECT_EQ(p.at("sensor_poses").size(), frames * 7);
    EXPECT_EQ(p.at("sight").size(), frames);
  }
  const auto& long_times = data.at("paths")[1].at("times");
  EXPECT_DOUBLE_EQ(long_times.front().get<double>(), 0.0);
  EXPECT_NEAR(long_times.back().get<double>(), 9.99, 1e-9);
  EXPECT_EQ(data.at("meshes").size(), 2u);
  EXPECT_EQ(data.at("roadmap").size(), 6u);
  const auto& b = data.at("boundary");
  const auto stats = boundary_.stats();
  EXPECT_EQ(b.at("front").at("triangles").size(), 3 * stats.front_faces);
  EXPECT_EQ(b.at("separating").at("triangles").size(), 3 * 2 * stats.separating_faces);
  EXPECT_GT(stats.front_faces, 0u);
  expect_finite_numbers(data, "data");
}

TEST_F(ViewerData, PosesAreTheRobotModelsForwardKinematics) {
  const json data = json::parse(viewer_data(in_, options_));
  const auto& p = data.at("paths")[0];
  const auto& poses = p.at("link_poses");
  const std::size_t shown[] = {0, 1, 2, 3};  // links with geometry, in links() order
  ASSERT_EQ(robot_.links()[4].name, "tool0");
  std::vector<Eigen::Isometry3d> X_WL(robot_.links().size());
  for (std::size_t f = 0; f < in_.paths[0].configurations.size(); ++f) {
    robot_.link_poses(in_.paths[0].configurations[f], X_WL);
    for (std::size_t l = 0; l < 4; ++l) {
      const std::size_t at = (f * 4 + l) * 7;
      const Eigen::Isometry3d& X = X_WL[shown[l]];
      const Eigen::Quaterniond q(poses[at + 6].get<double>(), poses[at + 3].get<double>(),
                                 poses[at + 4].get<double>(), poses[at + 5].get<double>());
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(poses[at + static_cast<std::size_t>(i)].get<double>(), X.translation()[i],
                    1e-4);
      EXPECT_LT((q.toRotationMatrix() - X.rotation()).cwiseAbs().maxCoeff(), 1e-4);
    }
    const Eigen::Isometry3d X_WS = robot_.sensor_pose(in_.paths[0].configurations[f]);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(p.at("sensor_poses")[f * 7 + static_cast<std::size_t>(i)].get<double>(),
                  X_WS.translation()[i], 1e-4);
  }
}

TEST_F(ViewerData, SightAgreesWithTheRayCastOracleAndTheFrustum) {
  // Many frames over a sweep that passes behind the wall: the sight code of every frame is what
  // the ray cast (occlusion) and the frustum (field of view) say.
  in_.paths = {sweep("sweep", {-1.5, 0.3, 0.0}, {1.5, -0.2, 0.2}, 300)};
  options_.max_frames = 300;
  const json data = json::parse(viewer_data(in_, options_));
  const auto& sight = data.at("paths")[0].at("sight");
  const geometry::LineOfSightOracle oracle(occluders_);
  const geometry::CameraFrustum frustum(robot_.mount().field_of_view);
  std::size_t counts[4] = {};
  for (std::size_t f = 0; f < sight.size(); ++f) {
    const Eigen::Isometry3d X_WS = robot_.sensor_pose(in_.paths[0].configurations[f]);
    if (boundary_.distance(X_WS.translation()) < 1e-6) continue;  // on the boundary: either
    const bool occluded = oracle.occluded(X_WS.translation(), target_);
    const bool out = !frustum.contains(X_WS.inverse() * target_);
    const int expected = (occluded ? 1 : 0) + (out ? 2 : 0);
    EXPECT_EQ(sight[f].get<int>(), expected) << "frame " << f;
    ++counts[expected];
  }
  EXPECT_GT(counts[0] + counts[2], 0u) << "no frame sees past the wall: the test shows nothing";
  EXPECT_GT(counts[1] + counts[3], 0u) << "no frame is occluded: the test shows nothing";
  // Without the field of view only occlusion counts.
  options_.field_of_view = false;
  const json occlusion_only = json::parse(viewer_data(in_, options_));
  for (std::size_t f = 0; f < sight.size(); ++f)
    EXPECT_EQ(occlusion_only.at("paths")[0].at("sight")[f].get<int>(), sight[f].get<int>() & 1);
}

TEST_F(ViewerData, LargeMeshesAreSimplified) {
  // A finely tessellated box: 2 * 6 * n^2 triangles.
  geometry::TriangleMesh fine;
  const int n = 60;
  for (int face = 0; face < 6; ++face) {
    const int axis = face / 2;
    const double side = face % 2 ? 1.0 : 0.0;
    const auto base = static_cast<std::uint32_t>(fine.vertices.size());
    for (int i = 0; i <= n; ++i) {
      for (int k = 0; k <= n; ++k) {
        Eigen::Vector3d v;
        v[axis] = side;
        v[(axis + 1) % 3] = static_cast<double>(i) / n;
        v[(axis + 2) % 3] = static_cast<double>(k) / n;
        fine.vertices.push_back(v + Eigen::Vector3d(3, 3, 0));
      }
    }
    for (std::uint32_t i = 0; i < n; ++i) {
      for (std::uint32_t k = 0; k < n; ++k) {
        const std::uint32_t a = base + i * (n + 1) + k, b = a + 1, c = a + n + 1, d = c + 1;
        fine.triangles.push_back({a, b, d});
        fine.triangles.push_back({a, d, c});
      }
    }
  }
  in_.obstacles = {{"fine", fine}};
  options_.max_mesh_triangles = 2000;
  const json data = json::parse(viewer_data(in_, options_));
  const auto& mesh = data.at("meshes")[1];
  ASSERT_EQ(mesh.at("name"), "fine");
  const std::size_t triangles = mesh.at("triangles").size() / 3;
  EXPECT_LE(triangles, 2000u);
  EXPECT_GE(triangles, 500u);
  EXPECT_LT(fine.triangles.size(), 50000u);
  EXPECT_EQ(data.at("meshes")[0].at("triangles").size(), 36u);  // the small wall as it was
}

TEST_F(ViewerData, InconsistentInputsAreRefusedNamingThePath) {
  auto wrong = in_;
  wrong.paths[0].configurations[3] = Eigen::VectorXd::Zero(5);
  EXPECT_THROWS_MESSAGE(viewer_data(wrong, options_), InputError,
                        "path short, configuration 4 has 5 joint values, the robot");
  wrong = in_;
  wrong.paths[1].times[7] = -1.0;
  EXPECT_THROWS_MESSAGE(viewer_data(wrong, options_), InputError, "path long, configuration 8");
  wrong = in_;
  wrong.paths[0].configurations[0][0] = 4.0;  // beyond j1's limit of 3
  EXPECT_THROWS_MESSAGE(viewer_data(wrong, options_), InputError, "path short, configuration 1");
  wrong = in_;
  wrong.paths[0].times.pop_back();
  EXPECT_THROWS_MESSAGE(viewer_data(wrong, options_), InputError, "11 times for 12");
  wrong = in_;
  wrong.robot = nullptr;
  EXPECT_THROWS_MESSAGE(viewer_data(wrong, options_), InputError, "no robot");
}

TEST_F(ViewerData, WithoutPathsTheRobotStandsAtHome) {
  in_.paths.clear();
  in_.home = Eigen::Vector3d(0.3, 0.2, 0.1);
  const json data = json::parse(viewer_data(in_, options_));
  EXPECT_TRUE(data.at("paths").empty());
  EXPECT_EQ(data.at("home").at("link_poses").size(), 4u * 7u);
}

TEST_F(ViewerData, PageInlinesThreeAndNothingEndsItsScriptsEarly) {
  test::TempDir dir;
  options_.three_module = dir.write("three.module.min.js", "export const REVISION = '170';\n");
  in_.occluders[0].id = "</script><b>wall</b><!--";
  boundary_ = geometry::OcclusionBoundary(in_.occluders, {target_}, {});
  options_.title = "a <b>title</b>";
  const std::string page = viewer_page(in_, options_);
  EXPECT_TRUE(page.starts_with("<!DOCTYPE html>"));
  EXPECT_NE(page.find("export const REVISION = '170';"), std::string::npos);
  EXPECT_NE(page.find("<title>a &lt;b&gt;title&lt;/b&gt;</title>"), std::string::npos);
  std::size_t closes = 0;
  for (std::size_t at = 0; (at = page.find("</script", at)) != std::string::npos; ++at) ++closes;
  EXPECT_EQ(closes, 3u);  // data, three.js, the viewer
  EXPECT_EQ(page.find("<!--"), std::string::npos);
  // The embedded data is the JSON of viewer_data, escapes aside.
  const auto begin = page.find('>', page.find("id=\"sightline-data\"")) + 1;
  const json embedded = json::parse(page.substr(begin, page.find("</script>", begin) - begin));
  EXPECT_EQ(embedded, json::parse(viewer_data(in_, options_)));
  EXPECT_EQ(embedded.at("meshes")[0].at("name"), "</script><b>wall</b><!--");

  const auto file = dir.file("page.html");
  write_viewer_page(file, in_, options_);
  std::ifstream in(file, std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), page);
}

TEST_F(ViewerData, MissingThreeIsRefusedAndNothingIsWritten) {
  test::TempDir dir;
  options_.three_module = dir.file("no_such/three.module.min.js");
  EXPECT_THROWS_MESSAGE(write_viewer_page(dir.file("page.html"), in_, options_), FileError,
                        "three.js is not installed");
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
  // A build that imports other files (three >= r171 splits into three.core) cannot be inlined.
  options_.three_module = dir.write("split.js", "import{a}from\"./three.core.min.js\";export{a};");
  EXPECT_THROWS_MESSAGE(viewer_page(in_, options_), InputError, "imports other files");
}

// Path files as `sightline plan -o` writes them.
class PathFile : public ::testing::Test {
 protected:
  std::filesystem::path write(const std::string& name, const json& j) {
    return dir_.write(name, j.dump(2));
  }
  static json samples(const std::vector<std::vector<double>>& positions) {
    json s = json::array();
    double t = 0.0;
    for (const auto& q : positions) {
      s.push_back({{"t", t}, {"positions", q}, {"label", "visible"}});
      t += 0.5;
    }
    return s;
  }
  planning::RobotModel robot_ = inline_arm();
  test::TempDir dir_;
};

TEST_F(PathFile, ReadsTheTimedTrajectory) {
  const json j{{"format_version", 2},
               {"waypoints", {{0, 0, 0}, {1, 0.5, 0.1}}},
               {"trajectory",
                {{"joint_names", {"j1", "j2", "j3"}},
                 {"samples", samples({{0, 0, 0}, {0.5, 0.25, 0.05}, {1, 0.5, 0.1}})}}}};
  const ViewerPath p = read_path_file(write("plan.json", j), robot_);
  EXPECT_EQ(p.name, "plan.json");
  EXPECT_EQ(p.times, (std::vector<double>{0.0, 0.5, 1.0}));
  ASSERT_EQ(p.configurations.size(), 3u);
  EXPECT_DOUBLE_EQ(p.configurations[1][1], 0.25);
}

TEST_F(PathFile, FormatOneHasWaypointsOnly) {
  const ViewerPath p =
      read_path_file(write("old.json", {{"waypoints", {{0, 0, 0}, {1, 0.5, 0.1}}}}), robot_);
  EXPECT_EQ(p.times, (std::vector<double>{0.0, 1.0}));
}

TEST_F(PathFile, WrongOrMissingFilesAreRefusedNamingThem) {
  EXPECT_THROWS_MESSAGE(read_path_file(dir_.file("missing.json"), robot_), FileError,
                        "missing.json: cannot read the path file");
  EXPECT_THROWS_MESSAGE(read_path_file(dir_.write("text.json", "{\"waypoints\": [1,"), robot_),
                        InputError, "text.json: not a path file (sightline plan -o): not JSON");
  EXPECT_THROWS_MESSAGE(read_path_file(write("other.json", {{"nodes", {1, 2}}}), robot_),
                        InputError, "other.json: not a path file");
  EXPECT_THROWS_MESSAGE(
      read_path_file(write("six.json", {{"waypoints", {{0, 0, 0, 0, 0, 0}}}}), robot_), InputError,
      "six.json: waypoint 1 has 6 joint positions, the robot (inline_arm) has 3");
  EXPECT_THROWS_MESSAGE(read_path_file(write("names.json", {{"waypoints", json::array()},
                                                            {"trajectory",
                                                             {{"joint_names", {"a", "b", "c"}},
                                                              {"samples", samples({{0, 0, 0}})}}}}),
                                       robot_),
                        InputError,
                        "names.json: its joint names [\"a\",\"b\",\"c\"] are not the robot's");
  EXPECT_THROWS_MESSAGE(
      read_path_file(write("limits.json", {{"waypoints", {{0, 0, 0.5}}}}), robot_), InputError,
      "limits.json: waypoint 1");
  EXPECT_THROWS_MESSAGE(
      read_path_file(write("empty.json", {{"status", "no_path"}, {"waypoints", json::array()}}),
                     robot_),
      InputError, "empty.json: the path is empty (status \"no_path\")");
  json back{{"waypoints", json::array()},
            {"trajectory", {{"samples", samples({{0, 0, 0}, {0.1, 0, 0}})}}}};
  back["trajectory"]["samples"][1]["t"] = -1.0;
  EXPECT_THROWS_MESSAGE(read_path_file(write("back.json", back), robot_), InputError,
                        "back.json: trajectory sample 2 has a time");
}

}  // namespace
}  // namespace sightline::viewer
