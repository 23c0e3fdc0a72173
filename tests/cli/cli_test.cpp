// End-to-end tests of the sightline executable: what a user sees, including bad input.

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_support.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/files/text_input.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "sightline/planning/motion_visibility.hpp"

namespace sightline {
namespace {

TEST_F(Cli, BoundaryWritesAColouredMeshAndJsonCounts) {
  const RunResult r = run("boundary --mesh " + panel() + " --target 0.02,0.01,1.8 --out " +
                          out("b.ply") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["components"], 1);
  EXPECT_EQ(j["front_faces"], 32);  // the panel's top face, triangulated around the S
  EXPECT_GT(j["separating_faces"].get<int>(), 0);
  EXPECT_EQ(j["polygons"], j["front_faces"].get<int>() + j["separating_faces"].get<int>());
  const auto written = geometry::read_mesh(dir_.file("b.ply"));
  EXPECT_EQ(written.mesh.triangles.size(), j["triangles"].get<std::size_t>());
  EXPECT_NE(slurp(dir_.file("b.ply")).find("property uchar red"), std::string::npos);
}

TEST_F(Cli, BoundaryPrintsReadableCountsAndWritesOtherFormats) {
  const RunResult r =
      run("boundary --mesh " + panel() + " --target 0.02,0.01,1.8 --caps --out " + out("b.off"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("32 front faces"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("build time"), std::string::npos);
  EXPECT_NE(r.out.find("32 cap faces"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir_.file("b.off")));
}

TEST_F(Cli, ClassifyWritesOneRowPerPointMatchingTheLibrary) {
  const RunResult r = run("classify --mesh " + panel() + " --target 0.02,0.01,1.8 --points " +
                          points() + " --out " + out("c.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir_.file("c.csv"));
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "x,y,z,visible,distance");
  const auto expected = apps::read_points_csv(kExample / "points.csv");
  std::size_t rows = 0, visible = 0;
  for (std::string line; std::getline(in, line); ++rows) {
    std::stringstream s(line);
    double x, y, z, d;
    int v;
    char c;
    s >> x >> c >> y >> c >> z >> c >> v >> c >> d;
    ASSERT_LT(rows, expected.size());
    EXPECT_EQ(x, expected[rows].x());
    EXPECT_GE(d, 0.0);
    visible += static_cast<std::size_t>(v);
  }
  EXPECT_EQ(rows, expected.size());
  EXPECT_GT(visible, 0u);
  EXPECT_LT(visible, rows);
}

TEST_F(Cli, ClassifyToStdoutAndJson) {
  RunResult r = run("classify --mesh " + panel() + " --target 0.02,0.01,1.8 --points " + points());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("x,y,z,visible,distance\n", 0), 0u);
  r = run("classify --mesh " + panel() + " --target 0.02,0.01,1.8 --target 0.3,0.3,1.7 --points " +
          points() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["points"], 441);
  EXPECT_EQ(j["rows"].size(), 441u);
  EXPECT_EQ(j["rows"][0]["per_target"].size(), 2u);
}

TEST_F(Cli, MeshDiagnosticsAreWarnings) {
  auto box = geometry::make_box({0, 0, 0}, {0.2, 0.2, 0.2});
  box.triangles.pop_back();  // open
  geometry::write_mesh(inputs_.file("open.stl"), box);
  const RunResult r =
      run("boundary --mesh '" + inputs_.file("open.stl").string() + "' --target 1,1,1");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: "), std::string::npos);
  EXPECT_NE(r.err.find("open mesh"), std::string::npos);
}

TEST_F(Cli, RefusesBadInputWithAClearMessageAndNoOutputFile) {
  const std::string target = " --target 0.02,0.01,1.8 ";
  // Missing, empty and malformed files.
  expect_refused("boundary --mesh " + out("none.ply") + target + "--out " + out("b.ply"),
                 "none.ply: no such file");
  inputs_.write("empty.off", "");
  expect_refused("boundary --mesh '" + inputs_.file("empty.off").string() + "'" + target +
                     "--out " + out("b.ply"),
                 "empty.off");
  expect_refused("classify --mesh " + panel() + target + "--points " + out("none.csv") + " --out " +
                     out("c.csv"),
                 "none.csv: no such file");
  // Malformed CSV rows name the file and the line.
  for (const auto& [content, message] : std::vector<std::pair<std::string, std::string>>{
           {"x,y,z\n0,0,0\n1,2\n", "bad.csv:3: expected three"},
           {"0,0,0\n0,zero,0\n", "bad.csv:2: 'zero' is not a number"},
           {"0,0,nan\n", "bad.csv:1: 'nan' is not finite"},
           {"# nothing\n", "bad.csv: no points"},
           {"0,0,0\n100,0,0\n", "bad.csv: point 2 is"}}) {
    inputs_.write("bad.csv", content);
    const RunResult r = run("classify --mesh " + panel() + target + "--points '" +
                            inputs_.file("bad.csv").string() + "' --out " + out("c.csv"));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir_.file("c.csv")));
  }
  // Non-numeric or malformed targets, a target inside an occluder.
  expect_refused("boundary --mesh " + panel() + " --target 0.02,one,1.8 --out " + out("b.ply"),
                 "--target '0.02,one,1.8': 'one' is not a number");
  expect_refused("boundary --mesh " + panel() + " --target 1,2 --out " + out("b.ply"),
                 "--target '1,2'");
  expect_refused("boundary --mesh " + panel() + " --target 0.3,0.3,1.205 --out " + out("b.ply"),
                 "lies inside occluder 'panel'");
  // Usage errors: unknown option, missing required option, bad number.
  expect_refused("boundary --mesh " + panel() + target + "--bogus", "--bogus");
  expect_refused("boundary" + target, "--mesh");
  expect_refused("boundary --mesh " + panel() + target + "--radius -1", "--radius");
  expect_refused("boundary --mesh " + panel() + target + "--out " + out("b.xyz"),
                 "unknown mesh format");
  expect_refused("", "subcommand");
}

TEST_F(RobotCli, FkPrintsTheSensorPoseOfTheLibrary) {
  const RunResult r = run("fk " + robot() + "--q 0.1,0.2,0.3,0.4,0.5,0.6 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto mount = apps::read_mount_file(kCrs / "mount.yaml");
  const auto model = planning::RobotModel::from_urdf_file(kCrs / "crs_a465.urdf", mount.mount);
  Eigen::VectorXd q(6);
  q << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  const Eigen::Vector3d p = model.sensor_pose(q).translation();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(j["sensor"]["position"][k].get<double>(), p[k], 1e-12);
  EXPECT_EQ(j["links"].size(), model.links().size());
  EXPECT_EQ(j["joints"][0], "joint_1");
  const RunResult text = run("fk " + robot() + "--q 0,0,0,0,0,0");
  EXPECT_NE(text.out.find("sensor: position"), std::string::npos) << text.out;
}

TEST_F(RobotCli, CheckReportsTheCollidingPair) {
  // The arm bent over so the wrist reaches into a crate 45 cm in front of it.
  geometry::write_mesh(inputs_.file("crate.stl"),
                       geometry::make_box({0.3, -0.2, 0.0}, {0.7, 0.2, 0.5}));
  const std::string env = "--env '" + inputs_.file("crate.stl").string() + "' ";
  RunResult r = run("check " + robot() + env + "--q 0,1.2,0.6,0,0,0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["collision"].get<bool>());
  EXPECT_EQ(j["pair"][1], "env:crate");
  r = run("check " + robot() + env + "--q 0,0,0,0,0,0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("free: clearance"), std::string::npos) << r.out;
  // The same crate as an octree.
  octomap::OcTree tree(0.02);
  for (double x = 0.31; x < 0.7; x += 0.02) {
    for (double y = -0.19; y < 0.2; y += 0.02) {
      for (double z = 0.01; z < 0.5; z += 0.02) tree.updateNode(x, y, z, true);
    }
  }
  ASSERT_TRUE(tree.writeBinary(inputs_.file("crate.bt").string()));
  r = run("check " + robot() + "--env '" + inputs_.file("crate.bt").string() +
          "' --q 0,1.2,0.6,0,0,0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["collision"].get<bool>());
  EXPECT_EQ(j["pair"][1], "env:octree");
}

TEST_F(RobotCli, RoadmapBuildAndInfo) {
  geometry::write_mesh(inputs_.file("crate.stl"),
                       geometry::make_box({0.3, -0.2, 0.0}, {0.7, 0.2, 0.5}));
  const std::string args =
      "roadmap build " + robot() + "--env '" + inputs_.file("crate.stl").string() +
      "' --nodes 40 --k 5 --neighbours task --screen fov --target 0.02,0.01,1.8 --seed 3 ";
  RunResult r = run(args + "--threads 1 -o " + out("a.slr") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["nodes"], 40);
  EXPECT_GT(j["edges"].get<int>(), 40);
  EXPECT_EQ(j["parameters"]["k"], 5);
  EXPECT_GT(j["samples"]["screened_out"].get<int>(), 0);
  r = run(args + "--threads 2 -o " + out("b.slr"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("nodes: 40"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(dir_.file("a.slr")), slurp(dir_.file("b.slr")));  // whatever the thread count
  r = run("roadmap info " + out("a.slr") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto info = nlohmann::json::parse(r.out);
  EXPECT_EQ(info["edges"], j["edges"]);
  EXPECT_EQ(info["dof"], 6);
  EXPECT_EQ(info["parameters"]["neighbours"], "task");
  r = run("roadmap info " + out("a.slr"));
  EXPECT_NE(r.out.find("k 5, neighbours task, seed 3"), std::string::npos) << r.out;
}

TEST_F(RobotCli, RoadmapRefusesBadInput) {
  const std::string base = "roadmap build " + robot() + "--nodes 10 --k 3 ";
  expect_refused(base + "--screen fov -o " + out("r.slr"), "--screen fov needs --target");
  expect_refused(base + "--screen fov --target 1,2 -o " + out("r.slr"), "--target '1,2'");
  expect_refused(base + "--neighbours cosine -o " + out("r.slr"), "--neighbours");
  expect_refused(base + "--require 0,0,0 -o " + out("r.slr"),
                 "--require '0,0,0': 3 values for 6 joints");
  expect_refused("roadmap build " + robot() + "--nodes 0 -o " + out("r.slr"),
                 "--nodes must be at least 1");
  expect_refused(base + "-o '" + (dir_.path() / "missing" / "r.slr").string() + "'",
                 "cannot open for writing");
  expect_refused("roadmap info " + out("none.slr"), "none.slr: no such file");
  expect_refused("roadmap info '" + inputs_.write("junk.slr", "junk").string() + "'",
                 "not a sightline roadmap file");
  expect_refused("roadmap", "subcommand");
}

TEST_F(RobotCli, MotionPrintsCrossingsSegmentsAndPenaltiesOfTheLibrary) {
  const std::string args = "motion " + robot() + "--mesh " + panel() +
                           " --target 0.02,0.01,1.8 --from 0,0,0,0,0,0 --to 1.5,0.8,0.5,0,0.3,0 ";
  RunResult r = run(args + "--json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto mount = apps::read_mount_file(kCrs / "mount.yaml");
  const auto model = planning::RobotModel::from_urdf_file(kCrs / "crs_a465.urdf", mount.mount);
  const std::vector<geometry::Occluder> occluders{
      {"panel", geometry::read_mesh(kExample / "panel.ply").mesh}};
  const Eigen::Vector3d target(0.02, 0.01, 1.8);
  const geometry::OcclusionBoundary boundary(occluders, {target}, {});
  Eigen::VectorXd qa = Eigen::VectorXd::Zero(6), qb(6);
  qb << 1.5, 0.8, 0.5, 0, 0.3, 0;
  const auto mv = planning::evaluate_motion(model, {&boundary, nullptr, 0, target}, qa, qb, {});
  EXPECT_EQ(j["crossings"].size(), mv.crossings.size());
  EXPECT_EQ(j["segments"].size(), mv.segments.size());
  EXPECT_NEAR(j["w_occ"].get<double>(), mv.w_occ, 1e-12);
  EXPECT_GT(mv.crossings.size(), 0u);
  EXPECT_EQ(j["segments"][0]["label"], "visible");
  r = run(args + "--evaluator dense --fov off");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("w_occ"), std::string::npos);
  EXPECT_NE(r.out.find(" 0 distance"), std::string::npos) << r.out;  // dense asks no distances
  // The ideal dense sampler (epsilon / 2 over the true arcs) finds the adaptive one's crossings.
  r = run(args + "--evaluator ideal_dense --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["crossings"].size(), mv.crossings.size());
  expect_refused(args + "--lambda 1", "--lambda");
  expect_refused("motion " + robot() + "--mesh " + panel() +
                     " --target 0.02,0.01,1.8 --from 0,0 --to 0,0,0,0,0,0",
                 "--from '0,0': 2 values for 6 joints");
  expect_refused("motion " + robot() + "--mesh " + out("none.ply") +
                     " --target 0,0,2 --from 0,0,0,0,0,0 --to 0,0,0,0,0,0",
                 "none.ply: no such file");
}

TEST_F(RobotCli, PlanWithEveryPlannerWritesAControllerTrajectory) {
  const std::string env = panel_env();
  ASSERT_NO_FATAL_FAILURE(build_cell_roadmap(60, 6));
  const std::string base = plan_on_cell() + "--target 0.02,0.01,1.8 --start-node 0 --goal-node 40 ";
  std::map<std::string, nlohmann::json> paths;
  RunResult r;
  for (const char* planner : {"static", "shortest", "dynamic"}) {
    r = run(base + "--planner " + planner + " -o " + out(std::string(planner) + ".json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    paths[planner] = nlohmann::json::parse(slurp(dir_.file(std::string(planner) + ".json")));
    const auto& p = paths[planner];
    EXPECT_EQ(p["nodes"].front(), 0);
    EXPECT_EQ(p["nodes"].back(), 40);
    EXPECT_EQ(p["trajectory"]["joint_names"].size(), 6u);
    EXPECT_GT(p["trajectory"]["samples"].size(), p["nodes"].size());
    EXPECT_EQ(p["edges"].size() + 1, p["nodes"].size());
  }
  EXPECT_EQ(paths["static"]["status"], "success");
  // The visibility-aware path is never worse on the mixed weight than the shortest one.
  EXPECT_LE(paths["static"]["weight"].get<double>(),
            paths["shortest"]["weight"].get<double>() + 1e-9);
  // The exact constrained planner with no effective psi bound is the static planner on the same
  // weights file (none evaluated again); with a bound its path keeps it, or it proves none can.
  for (const char* planner : {"static", "constrained"}) {
    r = run(base + "--planner " + planner + " --psi-max 1000 --no-shortcut -o " +
            out(std::string("unbounded_") + planner + ".json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const auto unbounded = [&](const char* planner) {
    return nlohmann::json::parse(slurp(dir_.file(std::string("unbounded_") + planner + ".json")));
  };
  EXPECT_EQ(unbounded("constrained")["status"], "success");
  EXPECT_NEAR(unbounded("constrained")["weight"].get<double>(),
              unbounded("static")["weight"].get<double>(), 1e-12);
  EXPECT_EQ(unbounded("constrained")["evaluated_edges"], 0);
  r = run(base + "--planner constrained --psi-max 0.01 -o " + out("bounded.json"));
  const auto bounded = nlohmann::json::parse(slurp(dir_.file("bounded.json")));
  if (bounded["status"] == "success") {
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_LE(bounded["psi"].get<double>(), 0.01);
  } else {
    EXPECT_EQ(bounded["status"], "infeasible");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("no path of the roadmap keeps every loss of sight within --psi-max"),
              std::string::npos)
        << r.err;
  }
  for (const char* f : {"unbounded_static.json", "unbounded_constrained.json", "bounded.json"})
    std::filesystem::remove(dir_.file(f));
  // From an arbitrary configuration, connected into the roadmap.
  r = run(plan_on_cell() +
          "--target 0.02,0.01,1.8 --start 0,0,0,0,0,0 --goal-node 40 --planner dynamic -o " +
          out("q.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_.file("q.json")))["nodes"].front(), 60);
  // Bad queries leave no file.
  std::filesystem::remove(dir_.file("static.json"));
  std::filesystem::remove(dir_.file("shortest.json"));
  std::filesystem::remove(dir_.file("dynamic.json"));
  std::filesystem::remove(dir_.file("q.json"));
  std::filesystem::rename(dir_.file("cell.slr"), inputs_.file("cell.slr"));
  std::filesystem::rename(dir_.file("cell.slr.weights"), inputs_.file("cell.slr.weights"));
  const std::string moved = " --roadmap '" + inputs_.file("cell.slr").string() + "' --mesh " +
                            panel() + " --target 0.02,0.01,1.8 ";
  expect_refused("plan " + robot() + moved + "--start-node 0 --goal-node 40 -o " + out("p.json"),
                 "built for another robot, mount or scene");
  expect_refused(
      "plan " + robot() + moved + env + "--start-node 0 --goal-node 999 -o " + out("p.json"),
      "--goal-node 999: the roadmap has 60 nodes");
  expect_refused("plan " + robot() + moved + env + "--start-node 0 -o " + out("p.json"),
                 "give --goal-node I or --goal Q");
  expect_refused(
      "plan " + robot() + moved + env + "--start 0,0,9,0,0,0 --goal-node 1 -o " + out("p.json"),
      "--start '0,0,9,0,0,0': joint 'joint_3' = 9 is outside");
}

// Weights are cached beside the roadmap and reused; after the panel moves, replan re-weighs
// only what the move can reach and answers as planning from scratch would.
// A query the roadmap cannot answer within psi_max is answered on a densified roadmap, which is
// saved with its weights and plans the same query again without densifying.
TEST_F(RobotCli, PlanDensifiesAndSavesTheRoadmapItPlannedOn) {
  ASSERT_NO_FATAL_FAILURE(build_cell_roadmap(60, 6));
  const std::string base = plan_on_cell() +
                           "--target 0.02,0.01,1.8 --start-node 0 --goal-node 10 "
                           "--planner constrained --psi-max 0.02 --json ";
  RunResult r = run(base + "--no-cache -o " + out("plain.json"));
  ASSERT_EQ(r.exit_code, 1) << r.err;  // proven: the roadmap has no such path
  EXPECT_EQ(nlohmann::json::parse(r.out)["status"], "infeasible");

  r = run(base + "--densify 30 --save-roadmap " + out("grown.slr") + " -o " + out("dense.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto dense = nlohmann::json::parse(r.out);
  EXPECT_EQ(dense["status"], "success");
  EXPECT_LE(dense["psi"].get<double>(), 0.02);
  const auto added = dense["densify"]["added_nodes"].get<std::size_t>();
  EXPECT_GT(added, 0u);
  EXPECT_LE(added, 30u);
  EXPECT_EQ(dense["saved"]["nodes"].get<std::size_t>(), 60 + added);
  bool through_new_node = false;
  for (const auto& n : dense["nodes"]) through_new_node |= n.get<std::size_t>() >= 60;
  EXPECT_TRUE(through_new_node) << dense["nodes"];

  // The saved roadmap answers the query as it is, with the weights saved beside it.
  r = run("plan " + robot() + "--roadmap " + out("grown.slr") + " --mesh " + panel() + " " +
          panel_env() +
          "--target 0.02,0.01,1.8 --start-node 0 --goal-node 10 --planner constrained "
          "--psi-max 0.02 --json -o " +
          out("again.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto again = nlohmann::json::parse(r.out);
  EXPECT_EQ(again["status"], "success");
  EXPECT_EQ(again["weights"]["reused"], true);
  EXPECT_EQ(again["densify"]["added_nodes"], 0);
  EXPECT_LE(again["psi"].get<double>(), 0.02);
  EXPECT_LE(again["weight"].get<double>(), dense["weight"].get<double>() + 1e-9);
}

TEST_F(RobotCli, PlanCachesWeightsAndReplanReusesThem) {
  ASSERT_NO_FATAL_FAILURE(build_cell_roadmap(60, 6));
  const std::string query = "--target 0.02,0.01,1.8 --start-node 0 --goal-node 40 --json ";
  const std::string base = plan_on_cell() + query;
  RunResult r = run(base + "-o " + out("first.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto first = nlohmann::json::parse(r.out);
  EXPECT_FALSE(first["weights"]["reused"].get<bool>());
  ASSERT_TRUE(std::filesystem::exists(dir_.file("cell.slr.weights")));
  r = run(base + "-o " + out("second.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto second = nlohmann::json::parse(r.out);
  EXPECT_TRUE(second["weights"]["reused"].get<bool>());
  EXPECT_EQ(second["evaluated_edges"], 0);
  EXPECT_EQ(second["nodes"], first["nodes"]);
  EXPECT_EQ(second["w_occ"], first["w_occ"]);
  r = run(base + "--planner shortest -o " + out("shortest.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["evaluated_edges"], 0);

  // The panel moves 12 cm along x.
  auto moved = geometry::read_mesh(kExample / "panel.ply").mesh;
  for (auto& v : moved.vertices) v.x() += 0.12;
  std::filesystem::create_directories(inputs_.file("moved"));
  geometry::write_mesh(inputs_.file("moved/panel.ply"), moved);
  const std::string after = "--mesh '" + inputs_.file("moved/panel.ply").string() + "' --env '" +
                            inputs_.file("moved/panel.ply").string() + "' ";
  r = run("replan " + robot() + "--roadmap " + out("cell.slr") + " " + after + query + "-o " +
          out("replan.json") + " --save-roadmap " + out("moved.slr") + " --save-weights " +
          out("moved.slr.weights"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto replanned = nlohmann::json::parse(r.out);
  const auto& report = replanned["replan"];
  EXPECT_EQ(report["occluders"]["moved"], nlohmann::json::array({"panel"}));
  EXPECT_GE(report["boundary"]["components_rebuilt"].get<int>(), 1);
  const int reweighed = report["weights"]["reweighed"], reused = report["weights"]["reused"];
  EXPECT_GT(reweighed, 0);
  EXPECT_EQ(reweighed + reused + report["roadmap"]["edges_invalidated"].get<int>(),
            report["roadmap"]["edges_before"].get<int>());
  r = run("plan " + robot() + "--roadmap " + out("moved.slr") + " " + after + query +
          "--no-cache -o " + out("scratch.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto scratch = nlohmann::json::parse(r.out);
  EXPECT_EQ(replanned["nodes"], scratch["nodes"]);
  EXPECT_EQ(replanned["w_occ"], scratch["w_occ"]);
  EXPECT_EQ(replanned["psi"], scratch["psi"]);
  // The saved weights are reused by a plan in the moved scene.
  r = run("plan " + robot() + "--roadmap " + out("moved.slr") + " " + after + query + "-o " +
          out("again.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["weights"]["reused"].get<bool>());

  // Replan needs the weights of the scene before, for the same target.
  for (const char* f : {"first.json", "second.json", "shortest.json", "replan.json", "scratch.json",
                        "again.json", "moved.slr", "moved.slr.weights"}) {
    std::filesystem::remove(dir_.file(f));
  }
  std::filesystem::rename(dir_.file("cell.slr"), inputs_.file("cell.slr"));
  std::filesystem::rename(dir_.file("cell.slr.weights"), inputs_.file("cell.weights"));
  const std::string roadmap = "--roadmap '" + inputs_.file("cell.slr").string() + "' ";
  expect_refused("replan " + robot() + roadmap + after + query + "-o " + out("p.json"),
                 "replan needs the edge weights of the scene before the change");
  expect_refused("replan " + robot() + roadmap + after + "--weights '" +
                     inputs_.file("cell.weights").string() +
                     "' --target 0,0,1.8 --start-node 0 --goal-node 40 -o " + out("p.json"),
                 "--target differs from the target of");
}

// SIGINT stops a long run cleanly: exit code 130, a message, and no output file.
TEST_F(RobotCli, InterruptedRoadmapBuildLeavesNoFile) {
  const auto err = inputs_.file("interrupt.err");
  const std::string command =
      "'" + std::string(SIGHTLINE_CLI) + "' roadmap build " + robot() + "--env " + panel() +
      " --nodes 20000 --k 30 -o " + out("big.slr") + " 2> '" + err.string() +
      "' & pid=$!; "
      // A background job starts with SIGINT ignored: wait until the handler is in
      // (SigCgt has bit 1), however slow the start (ASan on a busy machine).
      "until grep -qi '^SigCgt:.*[2367abef]$' /proc/$pid/status 2>/dev/null; do sleep 0.1; done; "
      "sleep 1; kill -INT $pid; wait $pid";
  const int status = std::system(command.c_str());  // sh -c: $pid is the shell's
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(err);
  EXPECT_NE(slurp(err).find("interrupted"), std::string::npos) << slurp(err);
  EXPECT_EQ(dir_.file_count(), 0u);
}

TEST_F(RobotCli, RefusesBadRobotInput) {
  const std::string urdf = "--robot '" + (kCrs / "crs_a465.urdf").string() + "' ";
  const std::string mount = "--mount '" + (kCrs / "mount.yaml").string() + "' ";
  const std::string q = "--q 0,0,0,0,0,0 ";
  auto input = [&](const std::string& name, const std::string& content) {
    return "'" + inputs_.write(name, content).string() + "' ";
  };
  expect_refused("fk --robot " + out("none.urdf") + " " + mount + q, "none.urdf: no such file");
  expect_refused("fk --robot " + input("empty.urdf", "") + mount + q, "empty.urdf: empty URDF");
  expect_refused("fk --robot " + input("bad.urdf", "<robot name='x'><link") + mount + q,
                 "bad.urdf: not a valid URDF");
  expect_refused("fk " + urdf + "--mount " + out("none.yaml") + " " + q, "none.yaml: no such file");
  expect_refused("fk " + urdf + "--mount " + input("empty.yaml", "") + q,
                 "empty.yaml: empty mount file");
  expect_refused("fk " + urdf + "--mount " + input("broken.yaml", "sensor_link: [tool0\n") + q,
                 "broken.yaml:");
  const std::string base = "sensor_link: tool0\ncamera_origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}\n";
  expect_refused("fk " + urdf + "--mount " + input("nofov.yaml", base) + q,
                 "field 'field_of_view': missing");
  expect_refused(
      "fk " + urdf + "--mount " +
          input("badfov.yaml", base + "field_of_view: {horizontal: wide, vertical: 0.7}\n") + q,
      "badfov.yaml:3: field 'field_of_view.horizontal': 'wide' is not a finite number");
  expect_refused(
      "fk " + urdf + "--mount " +
          input("bigfov.yaml", base + "field_of_view: {horizontal: 4, vertical: 0.7}\n") + q,
      "bigfov.yaml: camera frustum: horizontal_fov");
  expect_refused("fk " + urdf + "--mount " +
                     input("xyz.yaml",
                           "sensor_link: tool0\ncamera_origin: {xyz: [0, 0], rpy: [0, 0, 0]}\n"
                           "field_of_view: {horizontal: 1, vertical: 0.7}\n") +
                     q,
                 "field 'camera_origin.xyz': expected a list of three numbers");
  expect_refused("fk " + urdf + "--mount " +
                     input("camera.yaml",
                           "sensor_link: camera\ncamera_origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}\n"
                           "field_of_view: {horizontal: 1, vertical: 0.7}\n") +
                     q,
                 "sensor link 'camera' is not in the URDF");
  expect_refused("fk " + urdf + mount + "--q 0,0,0", "--q '0,0,0': 3 values for 6 joints");
  expect_refused("fk " + urdf + mount + "--q 0,0,nan,0,0,0", "'nan' is not finite");
  expect_refused("fk " + urdf + mount + "--q 0,0,9,0,0,0", "joint 'joint_3' = 9 is outside");
  expect_refused("fk " + urdf + mount + q + "--package nodir",
                 "--package 'nodir': expected NAME=DIR");
  expect_refused("check " + urdf + mount + q + "--env " + input("tree.bt", "not an octree"),
                 "tree.bt: not a readable OctoMap");
  expect_refused("check " + urdf + mount + q + "--unknown occupied",
                 "--unknown occupied needs an octree");
  expect_refused("check " + urdf + mount + q + "--unknown maybe", "--unknown");
}

// The quick evaluation of every dataset, end to end: each report and results file parses and
// holds the thesis's tables.
TEST_F(Cli, EvalQuickRunsEveryDatasetAndItsReportParses) {
  const std::string datasets =
      "'" + (std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets").string() + "'";
  const RunResult r =
      run("eval --all --quick --queries 2 --datasets " + datasets + " -o " + out("eval"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::map<std::string, std::string> tables{{"exp1_car_body", "8.071"},
                                                  {"exp2_wall_gap", "8.071"},
                                                  {"exp3_s_channel", "14.27"},
                                                  {"exp4_moving_panels", "4.891"}};
  for (const auto& [name, thesis_t] : tables) {
    SCOPED_TRACE(name);
    const auto folder = dir_.file("eval") / name;
    const auto results = nlohmann::json::parse(slurp(folder / "results.json"));
    EXPECT_EQ(results["name"], name);
    EXPECT_GT(results["roadmap"]["edges"].get<int>(), 0);
    ASSERT_FALSE(results["trials"].empty());
    for (const auto& trial : results["trials"]) {
      ASSERT_EQ(trial["queries"].size(), 2u);
      for (const auto& q : trial["queries"]) {
        EXPECT_NE(q["start"], q["goal"]);
        // The visibility-aware path never loses more sight than the shortest one by more than
        // the mixing allows (static) or is the best seen, starting from the shortest (dynamic).
        if (q["aware"]["status"] == "success" && name != "exp4_moving_panels") {
          EXPECT_LE(
              q["aware"]["w_occ"].get<double>(),
              q["shortest"]["w_occ"].get<double>() +
                  0.01 / 0.99 *
                      (q["shortest"]["w_dist"].get<double>() - q["aware"]["w_dist"].get<double>()) +
                  1e-9);
        }
      }
    }
    const std::string report = slurp(folder / "report.md");
    EXPECT_NE(report.find("| Penalty mean [m] |"), std::string::npos);
    EXPECT_NE(report.find("| T(df) |"), std::string::npos);
    EXPECT_NE(report.find(thesis_t), std::string::npos) << report;
    EXPECT_NE(r.out.find(name), std::string::npos);
  }
  // A second run reuses the cached roadmaps.
  const RunResult again =
      run("eval " + datasets.substr(0, datasets.size() - 1) +
          "/exp3_s_channel' --quick --queries 2 -o " + out("eval/exp3_s_channel") + " --json");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_TRUE(nlohmann::json::parse(
                  slurp(dir_.file("eval/exp3_s_channel/results.json")))["roadmap"]["reused"]
                  .get<bool>());
}

TEST_F(Cli, EvalRefusesBadDatasets) {
  expect_refused("eval " + out("missing"), "missing: no such dataset folder or experiment file");
  expect_refused("eval", "give a DATASET folder or --all");
  expect_refused("eval --all --datasets " + out("none"), "none: no such folder");
}

TEST_F(Cli, NegativeCoordinatesAreValues) {
  const RunResult r = run("boundary --mesh " + panel() + " --target=-0.02,0.01,1.8");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// Epsilon is part of the weights-cache key: plan weighs again for another epsilon and reuses
// the weights for the same one (the default is MotionVisibilityOptions'); replan takes it too
// and refuses weights computed with another.
TEST_F(RobotCli, PlanAndReplanTakeEpsilonAndTheWeightsCacheKeysOnIt) {
  const std::string env = panel_env();
  ASSERT_NO_FATAL_FAILURE(build_cell_roadmap(40, 5));
  const std::string base =
      plan_on_cell() + "--target 0.02,0.01,1.8 --start-node 0 --goal-node 30 --json ";
  const double default_epsilon = planning::MotionVisibilityOptions{}.epsilon;
  std::ostringstream same_as_default;
  same_as_default << default_epsilon;
  // (flags, reused): each run against the weights the one before left.
  const std::vector<std::pair<std::string, bool>> runs = {
      {"", false},
      {"--epsilon " + same_as_default.str() + " ", true},
      {"--epsilon 0.025 ", false},
      {"--epsilon 0.025 ", true},
      {"", false},
  };
  std::map<std::string, nlohmann::json> paths;
  RunResult r;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& [flags, reused] = runs[i];
    r = run(base + flags + "-o " + out("p" + std::to_string(i) + ".json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto report = nlohmann::json::parse(r.out);
    EXPECT_EQ(report["weights"]["reused"].get<bool>(), reused) << "run " << i << ": " << flags;
    EXPECT_EQ(report["evaluated_edges"].get<int>() == 0, reused) << "run " << i << ": " << flags;
    EXPECT_EQ(r.err.find("weighing again") != std::string::npos, i > 0 && !reused) << r.err;
    paths[flags] = report;
  }
  // The default and an explicit default give the same path; a coarser epsilon is its own key.
  EXPECT_EQ(paths[""]["w_occ"], paths["--epsilon " + same_as_default.str() + " "]["w_occ"]);
  // The weights file now holds the default's weights: replan with the default takes them, with
  // another epsilon it refuses them.
  for (std::size_t i = 0; i < runs.size(); ++i)
    std::filesystem::remove(dir_.file("p" + std::to_string(i) + ".json"));
  std::filesystem::rename(dir_.file("cell.slr"), inputs_.file("cell.slr"));
  std::filesystem::rename(dir_.file("cell.slr.weights"), inputs_.file("cell.slr.weights"));
  const std::string query = "--roadmap '" + inputs_.file("cell.slr").string() + "' --mesh " +
                            panel() + " " + env +
                            "--target 0.02,0.01,1.8 --start-node 0 --goal-node 30 ";
  r = run("replan " + robot() + query + "-o " + out("replan.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::filesystem::remove(dir_.file("replan.json"));
  expect_refused("replan " + robot() + query + "--epsilon 0.025 -o " + out("replan.json"),
                 "the edge weights were computed with other visibility options");
  for (const char* bad : {"0", "-0.01", "nan", "inf", "abc"}) {
    expect_refused("plan " + robot() + query + "--epsilon " + bad + " -o " + out("bad.json"),
                   "--epsilon");
  }
}

}  // namespace
}  // namespace sightline
