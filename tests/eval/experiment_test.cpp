// Experiment files: the datasets of datasets/ read, bad files named.

#include "sightline/files/experiment.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "../support/expect_throws.hpp"
#include "../support/temp_dir.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline::apps {
namespace {

const std::filesystem::path kDatasets = std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets";

TEST(Experiment, EveryDatasetReadsAndItsFilesExist) {
  for (const char* name :
       {"exp1_car_body", "exp2_wall_gap", "exp3_s_channel", "exp4_moving_panels"}) {
    SCOPED_TRACE(name);
    const Experiment x = read_experiment(kDatasets / name);
    EXPECT_EQ(x.name, name);
    EXPECT_TRUE(std::filesystem::exists(x.urdf)) << x.urdf;
    EXPECT_TRUE(std::filesystem::exists(x.mount)) << x.mount;
    for (const auto& o : x.obstacles)
      EXPECT_TRUE(geometry::is_closed(geometry::read_mesh(o.mesh).mesh)) << o.mesh;
    ASSERT_FALSE(x.trials.empty());
    for (const auto& t : x.trials) {
      for (const auto& o : t.occluders)
        EXPECT_TRUE(geometry::is_closed(geometry::read_mesh(o.mesh).mesh)) << o.mesh;
      EXPECT_FALSE(t.thesis.table.empty());
      EXPECT_TRUE(t.thesis.get("t").has_value());
    }
  }
  const Experiment x4 = read_experiment(kDatasets / "exp4_moving_panels" / "experiment.yaml");
  EXPECT_EQ(x4.planner, Experiment::Planner::dynamic_planner);
  ASSERT_EQ(x4.trials.size(), 3u);
  EXPECT_EQ(x4.trials[0].iterations, 25u);
  EXPECT_EQ(x4.trials[1].occluders[0].mesh, x4.trials[0].occluders[0].mesh);  // YAML anchors
  EXPECT_NE(x4.trials[2].occluders[0].mesh, x4.trials[0].occluders[0].mesh);
  EXPECT_EQ(x4.trials[1].thesis.get("outcomes.success"), 46.0);
}

TEST(Experiment, BadFilesNameTheFileFieldAndLine) {
  test::TempDir dir;
  const std::string good =
      std::string("name: x\ntitle: t\nrobot: {urdf: r.urdf, mount: m.yaml}\ntarget: [0, 0, 1]\n") +
      "roadmap: {nodes: 10, k: 3, neighbours: task, screen: none}\n" +
      "visibility: {field_of_view: true, epsilon: 0.01, merge: 0.01, lambda: 0.99}\n" +
      "planner: {kind: static}\n" + "trials:\n  - name: a\n    occluders: [{id: p, mesh: p.ply}]\n";
  EXPECT_EQ(read_experiment(dir.write("ok.yaml", good)).trials.size(), 1u);
  EXPECT_THROWS_MESSAGE((void)read_experiment(dir.path() / "none.yaml"), FileError,
                        "none.yaml: no such dataset folder or experiment file");
  EXPECT_THROWS_MESSAGE((void)read_experiment(dir.write("empty.yaml", "")), InputError,
                        "empty experiment file");
  EXPECT_THROWS_MESSAGE((void)read_experiment(dir.write("bad.yaml", "name: [x\n")), InputError,
                        "not valid YAML");
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  EXPECT_THROWS_MESSAGE((void)read_experiment(dir.write("k.yaml", replaced("k: 3", "k: 0"))),
                        InputError, "k.yaml:5: field 'roadmap.k': 0 is outside");
  EXPECT_THROWS_MESSAGE(
      (void)read_experiment(dir.write("l.yaml", replaced("lambda: 0.99", "lambda: 1.5"))),
      InputError, "field 'visibility.lambda': must be in [0, 1)");
  EXPECT_THROWS_MESSAGE(
      (void)read_experiment(dir.write("n.yaml", replaced("neighbours: task", "neighbours: car"))),
      InputError, "'car': expected local, joint-local, task, pose or joint");
  EXPECT_THROWS_MESSAGE(
      (void)read_experiment(dir.write("p.yaml", replaced("kind: static", "kind: dynamic"))),
      InputError, "field 'planner.psi_max': missing");
  EXPECT_THROWS_MESSAGE((void)read_experiment(dir.write(
                            "t.yaml", replaced("target: [0, 0, 1]", "target: [0, nan, 1]"))),
                        InputError, "field 'target[1]': 'nan' is not a finite number");
  EXPECT_THROWS_MESSAGE(
      (void)read_experiment(
          dir.write("o.yaml", replaced("occluders: [{id: p, mesh: p.ply}]", "occluders: []"))),
      InputError, "trials[0].occluders");
}

}  // namespace
}  // namespace sightline::apps
