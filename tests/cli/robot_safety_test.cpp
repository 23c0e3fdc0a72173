// Robot safety through the CLI (issue #24): a roadmap is used only in a scene it was checked
// against, a crafted roadmap cannot hang or crash the planner, and a URDF typo in a collision
// shape is refused instead of silently removing the shape.
//
// The world: a gantry moves a camera ball (radius 0.15 m) in x, y in [-3, 3] m and z in
// [-1, 1] m. A wall across x = 0 with a gap at y > 1 m separates the start (-2, -2, 0) from
// the goal (2, -2, 0); a small occluder far off gives the planners a scene.
//
//        y
//     3  |  .   gap   .
//     1  |  .  +---+  .
//        |  .  |   |  .
//    -2  |  S  |   |  G
//        +-----+---+-------- x
//             wall

#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "../support/robots.hpp"
#include "cli_support.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "sightline/planning/collision.hpp"
#include "sightline/planning/roadmap.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline {
namespace {

constexpr const char* kMount = R"(base_link: base
sensor_link: camera
camera_origin:
  xyz: [0.0, 0.0, 0.0]
  rpy: [0.0, 0.0, 0.0]
field_of_view:
  horizontal: 2.5
  vertical: 2.5
range:
  near: 0.05
  far: 20.0
)";

// The gantry of tests/support/robots.hpp, z in [-1, 1] m, with `ball` as the camera link's
// collision element (so a test can break it).
std::string gantry(const std::string& ball =
                       R"(<origin xyz="0 0 0"/><geometry><sphere radius="0.15"/></geometry>)",
                   double xy_range = 3.0) {
  return test::gantry_urdf(
      {.xy_range = xy_range, .z_lower = -1.0, .z_upper = 1.0, .camera_collision = ball});
}

class RobotSafety : public test::Cli {
 protected:
  void SetUp() override {
    inputs_.write("gantry.urdf", gantry());
    inputs_.write("mount.yaml", kMount);
    geometry::write_mesh(inputs_.file("wall.ply"),
                         geometry::make_box({-0.1, -3.5, -3.5}, {0.1, 1.0, 3.5}));
    geometry::write_mesh(inputs_.file("occluder.ply"),
                         geometry::make_box({2.4, 2.4, 3.9}, {2.6, 2.6, 4.1}));
  }

  std::string input(const std::string& name) const {
    return "'" + inputs_.file(name).string() + "'";
  }
  std::string robot(const std::string& urdf = "gantry.urdf") const {
    return "--robot " + input(urdf) + " --mount " + input("mount.yaml") + " ";
  }
  // A query from S to G on a roadmap (quoted path), with the occluder.
  std::string query(const std::string& command, const std::string& roadmap) const {
    return command + " " + robot() + "--roadmap " + roadmap + " --mesh " + input("occluder.ply") +
           " --target 0,0,5 --start=-2,-2,0 --goal=2,-2,0 ";
  }
  std::string wall() const { return "--env " + input("wall.ply") + " "; }

  planning::RobotModel model() const {
    planning::SensorMount mount;
    mount.base_link = "base";
    mount.sensor_link = "camera";
    return planning::RobotModel::from_urdf_file(inputs_.file("gantry.urdf"), mount);
  }

  // The trajectory samples of a path file that collide with the wall.
  std::size_t samples_in_wall(const fs::path& path_file) const {
    const auto robot = model();
    planning::Environment env;
    env.meshes.push_back({"wall", geometry::read_mesh(inputs_.file("wall.ply")).mesh});
    const planning::CollisionChecker checker(robot, env, {});
    const auto path = nlohmann::json::parse(slurp(path_file));
    std::size_t colliding = 0;
    for (const auto& sample : path["trajectory"]["samples"]) {
      const auto q = sample["positions"].get<std::vector<double>>();
      colliding += checker.check(Eigen::Map<const Eigen::VectorXd>(
                                     q.data(), static_cast<Eigen::Index>(q.size())))
                           .collision
                       ? 1
                       : 0;
    }
    EXPECT_GT(path["trajectory"]["samples"].size(), 10u);
    return colliding;
  }

  std::map<std::string, std::string> snapshot() const {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::directory_iterator(inputs_.path()))
      files[e.path().filename().string()] = slurp(e.path());
    return files;
  }

  // Refused with one line naming `message`, nothing written, the inputs byte-identical.
  void expect_refused_keeping_inputs(const std::string& args, const std::string& message) {
    const auto before = snapshot();
    expect_refused(args, message);
    EXPECT_TRUE(snapshot() == before) << "an input changed: " << args;
    const RunResult r = run(args);
    EXPECT_TRUE(r.exit_code == 1 || r.exit_code == 2) << r.exit_code;
  }

  // A roadmap built without the wall, and its weights (from a static plan), in inputs_.
  void build_without_wall() {
    RunResult r = run("roadmap build " + robot() + "--nodes 150 --k 8 -o " + input("r.slr"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run(query("plan", input("r.slr")) + "--planner static -o " + input("free.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(fs::exists(inputs_.file("r.slr.weights")));
    // The scene is a real test: the path planned without the wall goes through it.
    ASSERT_GT(samples_in_wall(inputs_.file("free.json")), 0u);
  }
};

// The issue's case: replan given an added obstacle only as --env (not --changed-obstacle), with
// --save-roadmap; then plan with that roadmap in the obstacle scene. The roadmap's edges through
// the wall must be gone, and no trajectory sample may touch the wall.
TEST_F(RobotSafety, ReplanChecksTheRoadmapAgainstAnObstacleGivenOnlyAsEnv) {
  build_without_wall();
  // The roadmap was never checked against the wall: plan refuses it there.
  expect_refused_keeping_inputs(
      query("plan", input("r.slr")) + wall() + "-o " + out("p.json"),
      "r.slr: roadmap was built for another robot, mount or scene: obstacle 'wall' is not "
      "one it was checked against");

  RunResult r = run(query("replan", input("r.slr")) + wall() + "--json --save-roadmap " +
                    out("walled.slr") + " -o " + out("replan.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = nlohmann::json::parse(r.out)["replan"];
  EXPECT_GT(report["roadmap"]["edges_invalidated"].get<int>(), 0);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_.file("replan.json")))["status"], "success");
  EXPECT_EQ(samples_in_wall(dir_.file("replan.json")), 0u);

  r = run(query("plan", out("walled.slr")) + wall() + "--planner static --no-cache -o " +
          out("walled.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_.file("walled.json")))["status"], "success");
  EXPECT_EQ(samples_in_wall(dir_.file("walled.json")), 0u);
  for (const auto& planner : {"shortest", "dynamic"}) {
    r = run(query("plan", out("walled.slr")) + wall() + "--planner " + planner + " --no-cache -o " +
            out("other.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(samples_in_wall(dir_.file("other.json")), 0u) << planner;
  }

  // The replanned roadmap now belongs to the walled scene: without the wall, plan refuses it.
  fs::remove(dir_.file("replan.json"));
  fs::remove(dir_.file("walled.json"));
  fs::remove(dir_.file("other.json"));
  fs::rename(dir_.file("walled.slr"), inputs_.file("walled.slr"));
  expect_refused_keeping_inputs(
      query("plan", input("walled.slr")) + "--no-cache -o " + out("p.json"),
      "walled.slr: roadmap was built for another robot, mount or scene: obstacle 'wall' it "
      "was checked against is not in the scene now");
}

// After a change, a roadmap node inside the new obstacle stays in the roadmap, isolated: a query
// that names it as start or goal is refused, not answered with a path that starts in the wall.
TEST_F(RobotSafety, AStartOrGoalNodeInCollisionIsRefused) {
  build_without_wall();
  RunResult r = run(query("replan", input("r.slr")) + wall() + "--save-roadmap " +
                    input("walled.slr") + " -o " + out("replan.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  fs::remove(dir_.file("replan.json"));
  const auto gantry_model = model();
  planning::Environment env;
  env.meshes.push_back({"wall", geometry::read_mesh(inputs_.file("wall.ply")).mesh});
  const planning::CollisionChecker checker(gantry_model, env, {});
  const auto roadmap = planning::load_roadmap(inputs_.file("walled.slr"));
  std::size_t inside = 0;
  while (inside < roadmap.nodes().size() && !checker.check(roadmap.nodes()[inside].q).collision)
    ++inside;
  ASSERT_LT(inside, roadmap.nodes().size()) << "no node in the wall: the test needs one";
  const std::string nodes = "plan " + robot() + "--roadmap " + input("walled.slr") + " --mesh " +
                            input("occluder.ply") + " --target 0,0,5 " + wall();
  const std::string n = std::to_string(inside);
  expect_refused_keeping_inputs(
      nodes + "--start-node " + n + " --goal=2,-2,0 --no-cache -o " + out("p.json"),
      "--start-node " + n + " is in collision");
  expect_refused_keeping_inputs(
      nodes + "--start=-2,-2,0 --goal-node " + n + " --no-cache -o " + out("p.json"),
      "--goal-node " + n + " is in collision");
}

TEST_F(RobotSafety, ReplanRefusesARoadmapOfAnotherRobot) {
  build_without_wall();
  inputs_.write("wider.urdf", gantry(R"(<geometry><sphere radius="0.15"/></geometry>)", 4.0));
  expect_refused_keeping_inputs(
      "replan " + robot("wider.urdf") + "--roadmap " + input("r.slr") + " --mesh " +
          input("occluder.ply") + " --target 0,0,5 --start=-2,-2,0 --goal=2,-2,0 -o " +
          out("p.json"),
      "r.slr: roadmap was built for another robot, mount or scene (the robot or mount "
      "differs)");
}

// Crafted roadmaps (checksum recomputed, as anyone can): refused when read, never searched.
TEST_F(RobotSafety, CraftedRoadmapValuesAreRefused) {
  build_without_wall();
  const planning::Roadmap good = planning::load_roadmap(inputs_.file("r.slr"));
  auto nodes = good.nodes();
  auto edges = good.edges();
  for (auto& e : edges) e.joint_length = -1.0;
  planning::save_roadmap(inputs_.file("negative.slr"),
                         planning::Roadmap(good.parameters(), good.provenance(), nodes, edges));
  nodes[7].q[1] = std::numeric_limits<double>::quiet_NaN();
  planning::save_roadmap(
      inputs_.file("nan.slr"),
      planning::Roadmap(good.parameters(), good.provenance(), nodes, good.edges()));
  nodes = good.nodes();
  nodes[3].q[0] = 3.5;  // beyond jx's limit of 3 m (the stored sensor pose moved with it)
  nodes[3].X_WS = model().sensor_pose(nodes[3].q);
  planning::save_roadmap(
      inputs_.file("outside.slr"),
      planning::Roadmap(good.parameters(), good.provenance(), nodes, good.edges()));
  fs::copy_file(inputs_.file("r.slr.weights"), inputs_.file("negative.slr.weights"));

  for (const auto& planner : {"static", "shortest", "dynamic"}) {
    expect_refused_keeping_inputs(
        query("plan", input("negative.slr")) + "--planner " + planner + " -o " + out("p.json"),
        "negative.slr: corrupted roadmap file (edge 0: length -1");
  }
  expect_refused_keeping_inputs(query("replan", input("negative.slr")) + "-o " + out("p.json"),
                                "negative.slr: corrupted roadmap file (edge 0: length -1");
  expect_refused_keeping_inputs(
      "roadmap info " + input("nan.slr"),
      "nan.slr: corrupted roadmap file (node 7: joint 1 value is not finite");
  expect_refused_keeping_inputs(query("plan", input("nan.slr")) + "-o " + out("p.json"),
                                "nan.slr: corrupted roadmap file");
  expect_refused_keeping_inputs(query("plan", input("outside.slr")) + "-o " + out("p.json"),
                                "outside.slr: node 3: joint 'jx' = 3.5 is outside [-3, 3]");
}

// A typo or NaN in the camera ball's origin or size: refused, where urdfdom alone dropped the
// ball and `check` said free at a configuration the correct URDF puts inside the wall.
TEST_F(RobotSafety, UrdfCollisionTyposAreRefusedNotDropped) {
  // The oracle: at x = 0.2 m the ball (radius 0.15) reaches into the wall (x <= 0.1).
  const std::string q = "--q 0.2,-2,0 ";
  RunResult r = run("check " + robot() + q + wall() + "--json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(nlohmann::json::parse(r.out)["collision"].get<bool>());

  struct Case {
    std::string name, ball, message;
  };
  const std::vector<Case> cases = {
      {"letter.urdf", R"(<origin xyz="0 0 O.1"/><geometry><sphere radius="0.15"/></geometry>)",
       "letter.urdf: not a valid URDF: line 3: link 'camera' <collision> <origin> attribute "
       "xyz=\"0 0 O.1\": 'O.1' is "
       "not a number"},
      {"radius.urdf", R"(<geometry><sphere radius="0.l2"/></geometry>)",
       "radius.urdf: not a valid URDF: line 3: link 'camera' <collision> <geometry> <sphere> "
       "attribute "
       "radius=\"0.l2\": '0.l2' is not a number"},
      {"nan.urdf", R"(<origin xyz="nan 0 0.1"/><geometry><sphere radius="0.15"/></geometry>)",
       "nan.urdf: not a valid URDF: line 3: link 'camera' <collision> <origin> attribute xyz=\"nan "
       "0 0.1\": 'nan' is "
       "not a finite number"},
      {"rpy.urdf", R"(<origin rpy="0 0 1e400"/><geometry><sphere radius="0.15"/></geometry>)",
       "rpy.urdf: not a valid URDF: line 3: link 'camera' <collision> <origin> attribute rpy"},
      {"size.urdf", R"(<geometry><box size="0.3 0.3 0,3"/></geometry>)",
       "link 'camera' <collision> <geometry> <box>"},
      {"length.urdf", R"(<geometry><cylinder radius="0.15" length="O.3"/></geometry>)",
       "link 'camera' <collision> <geometry> <cylinder> attribute length=\"O.3\": 'O.3' is not a "
       "number"},
      {"scale.urdf", R"(<geometry><mesh filename="ball.stl" scale="1 1"/></geometry>)",
       "link 'camera' <collision> <geometry> <mesh> attribute scale=\"1 1\": 3 numbers expected, 2 "
       "given"},
      {"capsule.urdf", R"(<geometry><capsule radius="0.15" length="0.3"/></geometry>)",
       "capsule.urdf: not a valid URDF: "},
      {"nogeometry.urdf", R"(<origin xyz="0 0 0"/>)", "Link [camera]"},
  };
  for (const auto& c : cases) {
    inputs_.write(c.name, gantry(c.ball));
    expect_refused_keeping_inputs("check " + robot(c.name) + q + wall(), c.message);
  }
}

}  // namespace
}  // namespace sightline
