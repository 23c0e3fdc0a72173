// The timed trajectory and the path quality of plan and replan: in the path file, as CSV, in the
// JSON summary; and the limits they are timed with refused when they are bad.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline {
namespace {

std::vector<std::string> split(const std::string& line, char by) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, by);) out.push_back(cell);
  return out;
}

std::vector<std::string> lines(const std::string& text) { return split(text, '\n'); }

class TrajectoryCli : public RobotCli {
 protected:
  const std::string query_ = "--target 0.02,0.01,1.8 --start-node 0 --goal-node 40 ";

  // Checks a path file's trajectory against its waypoints and limits.
  static void expect_timed(const nlohmann::json& p) {
    EXPECT_EQ(p.at("format_version"), 2);
    const auto& traj = p.at("trajectory");
    EXPECT_EQ(traj.at("timing"), "stop_at_waypoint");
    const auto v = traj.at("max_velocity").get<std::vector<double>>();
    const auto a = traj.at("max_acceleration").get<std::vector<double>>();
    ASSERT_EQ(v.size(), 6u);
    EXPECT_EQ(v[0], 3.0);  // the CRS A465's URDF
    EXPECT_EQ(a[0], 1.0);  // the default: the bundled mount file gives none
    const double period = traj.at("sample_period").get<double>();
    const auto& samples = traj.at("samples");
    ASSERT_GT(samples.size(), 2u);
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const auto& s = samples[k];
      if (k + 1 < samples.size()) {
        EXPECT_NEAR(s.at("t").get<double>(), static_cast<double>(k) * period, 1e-9);
      }
      const auto qd = s.at("velocities").get<std::vector<double>>();
      for (std::size_t j = 0; j < 6; ++j) EXPECT_LE(std::abs(qd[j]), v[j] * (1 + 1e-12));
      EXPECT_TRUE(s.contains("positions") && s.contains("label") && s.contains("accelerations"));
    }
    EXPECT_EQ(samples.back().at("positions"), p.at("waypoints").back());
    EXPECT_EQ(samples.front().at("positions"), p.at("waypoints").front());
    EXPECT_DOUBLE_EQ(samples.back().at("t").get<double>(), traj.at("duration").get<double>());
    const auto& q = p.at("quality");
    EXPECT_EQ(q.at("duration"), traj.at("duration"));
    EXPECT_EQ(q.at("w_occ"), p.at("w_occ"));
    EXPECT_EQ(q.at("psi"), p.at("psi"));
    EXPECT_GT(q.at("joint_length").get<double>(), 0.0);
    EXPECT_GE(q.at("sensor_length").get<double>(), q.at("sensor_chord").get<double>());
    EXPECT_GE(q.at("sensor_ratio").get<double>(), 1.0);
  }
};

TEST_F(TrajectoryCli, PlanWritesTheTimedTrajectoryAsJsonAndCsv) {
  ASSERT_NO_FATAL_FAILURE(build_cell_roadmap(60, 6));
  RunResult r = run(plan_on_cell() + query_ + "--json -o " + out("p.json") + " --trajectory-csv " +
                    out("p.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  const auto p = nlohmann::json::parse(slurp(dir_.file("p.json")));
  ASSERT_NO_FATAL_FAILURE(expect_timed(p));
  // The summary has the quality, not the samples.
  EXPECT_EQ(summary.at("quality"), p.at("quality"));
  EXPECT_FALSE(summary.contains("trajectory"));

  // The CSV: a header of joint names, then one row per sample, equal to the path file's.
  const auto rows = lines(slurp(dir_.file("p.csv")));
  const auto& samples = p["trajectory"]["samples"];
  ASSERT_EQ(rows.size(), samples.size() + 1);
  const auto header = split(rows[0], ',');
  ASSERT_EQ(header.size(), 1u + 6u + 6u + 1u);
  EXPECT_EQ(header[0], "t");
  const auto names = p["trajectory"]["joint_names"].get<std::vector<std::string>>();
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_EQ(header[1 + j], names[j]);
    EXPECT_EQ(header[7 + j], names[j] + "_velocity");
  }
  EXPECT_EQ(header.back(), "label");
  for (const std::size_t k : {std::size_t{0}, samples.size() / 2, samples.size() - 1}) {
    const auto cells = split(rows[k + 1], ',');
    ASSERT_EQ(cells.size(), header.size());
    EXPECT_EQ(std::stod(cells[0]), samples[k]["t"].get<double>());
    for (std::size_t j = 0; j < 6; ++j) {
      EXPECT_EQ(std::stod(cells[1 + j]), samples[k]["positions"][j].get<double>());
      EXPECT_EQ(std::stod(cells[7 + j]), samples[k]["velocities"][j].get<double>());
    }
    EXPECT_EQ(cells.back(), samples[k]["label"]);
  }

  // A coarser period: fewer samples, the same duration.
  r = run(plan_on_cell() + query_ + "--sample-period 0.1 -o " + out("coarse.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("quality: joint length"), std::string::npos) << r.out;
  const auto coarse = nlohmann::json::parse(slurp(dir_.file("coarse.json")));
  EXPECT_EQ(coarse["trajectory"]["duration"], p["trajectory"]["duration"]);
  EXPECT_LT(coarse["trajectory"]["samples"].size(), samples.size());
}

TEST_F(TrajectoryCli, ReplanWritesTheTimedTrajectoryToo) {
  ASSERT_NO_FATAL_FAILURE(build_cell_roadmap(60, 6));
  ASSERT_EQ(run(plan_on_cell() + query_ + "-o " + out("first.json")).exit_code, 0);
  auto moved = geometry::read_mesh(kExample / "panel.ply").mesh;
  for (auto& v : moved.vertices) v.x() += 0.12;
  geometry::write_mesh(inputs_.file("moved.ply"), moved);
  const std::string after = "--mesh '" + inputs_.file("moved.ply").string() + "' --env '" +
                            inputs_.file("moved.ply").string() + "' ";
  const RunResult r =
      run("replan " + robot() + "--roadmap " + out("cell.slr") + " " + after + query_ +
          "--json -o " + out("replan.json") + " --trajectory-csv " + out("replan.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto p = nlohmann::json::parse(slurp(dir_.file("replan.json")));
  ASSERT_NO_FATAL_FAILURE(expect_timed(p));
  EXPECT_EQ(nlohmann::json::parse(r.out).at("quality"), p.at("quality"));
  EXPECT_EQ(lines(slurp(dir_.file("replan.csv"))).size(), p["trajectory"]["samples"].size() + 1);
}

// Bad limits and outputs: a message naming the file and the joint or field, exit non-zero and
// nothing written.
TEST_F(TrajectoryCli, BadLimitsAndOutputsAreRefusedBeforeAnythingIsWritten) {
  // The URDF with joint_2's velocity limit zero, then negative.
  const std::string urdf = slurp(kCrs / "crs_a465.urdf");
  const auto at = urdf.find("velocity=\"3.0\"", urdf.find("name=\"joint_2\""));
  ASSERT_NE(at, std::string::npos);
  const std::string mount = "--mount " + quoted(kCrs / "mount.yaml") + " ";
  const std::string rest = "--roadmap " + quoted(inputs_.file("none.slr")) + " --mesh " + panel() +
                           " " + query_ + "-o " + out("p.json") + " --trajectory-csv " +
                           out("p.csv");
  for (const std::string bad : {"0", "-3"}) {
    std::string text = urdf;
    text.replace(at, 14, "velocity=\"" + bad + "\"");
    std::ofstream(inputs_.file("bad.urdf")) << text;
    expect_refused("plan --robot " + quoted(inputs_.file("bad.urdf")) + " " + mount + rest,
                   "bad.urdf: joint 'joint_2': <limit velocity> is " + bad);
  }
  // Acceleration limits in the mount file: zero, negative, NaN; a joint that is not there.
  const std::string good_mount = slurp(kCrs / "mount.yaml");
  const std::string robot_urdf = "--robot " + quoted(kCrs / "crs_a465.urdf") + " ";
  for (const std::string bad : {"0", "-1", ".nan"}) {
    std::ofstream(inputs_.file("m.yaml")) << good_mount << "max_acceleration: " << bad << "\n";
    expect_refused("plan " + robot_urdf + "--mount " + quoted(inputs_.file("m.yaml")) + " " + rest,
                   "m.yaml:15: field 'max_acceleration'");
    std::ofstream(inputs_.file("j.yaml"))
        << good_mount << "joint_max_acceleration: {joint_3: " << bad << "}\n";
    expect_refused("plan " + robot_urdf + "--mount " + quoted(inputs_.file("j.yaml")) + " " + rest,
                   "field 'joint_max_acceleration.joint_3'");
  }
  std::ofstream(inputs_.file("n.yaml")) << good_mount << "joint_max_acceleration: {elbow: 2}\n";
  expect_refused("plan " + robot_urdf + "--mount " + quoted(inputs_.file("n.yaml")) + " " + rest,
                 "field 'joint_max_acceleration.elbow': joint 'elbow' is not a moving joint");

  // Outputs: the CSV over an input or over the path file, and a bad period.
  ASSERT_NO_FATAL_FAILURE(build_cell_roadmap(30, 5));
  const std::string base = plan_on_cell() + query_;
  std::filesystem::rename(dir_.file("cell.slr"), inputs_.file("cell.slr"));
  const std::string moved_base = replaced(base, out("cell.slr"), quoted(inputs_.file("cell.slr")));
  expect_refused(
      moved_base + "-o " + out("p.json") + " --trajectory-csv " + quoted(kCrs / "mount.yaml"),
      "is the input");
  expect_refused(moved_base + "-o " + out("p.json") + " --trajectory-csv " + out("p.json"),
                 "given twice as an output");
  expect_refused(moved_base + "-o " + out("p.json") + " --sample-period 0", "--sample-period");
}

}  // namespace
}  // namespace sightline
