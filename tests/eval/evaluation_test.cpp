// The evaluation's statistics and experiment files; the datasets of datasets/.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "../support/expect_throws.hpp"
#include "../support/temp_dir.hpp"
#include "sightline/eval/statistics.hpp"
#include "sightline/files/experiment.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline::apps {
namespace {

const std::filesystem::path kDatasets = std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets";

// A hand-computed example: differences 2, 3, 1, 4 -> mean 2.5, s.d. sqrt(5/3), t = sqrt(15)
// with 3 degrees of freedom, where Student's t has the closed form
// P(T > t) = 1/2 - (x / (1 + x^2) + atan(x)) / pi, x = t / sqrt(3) = sqrt(5).
TEST(Statistics, PairedTTestMatchesAHandComputedExample) {
  const auto r = paired_t_test({5, 7, 9, 6}, {3, 4, 8, 2});
  ASSERT_TRUE(r.defined);
  EXPECT_EQ(r.n, 4u);
  EXPECT_DOUBLE_EQ(r.difference.mean, 2.5);
  EXPECT_NEAR(r.difference.sd, std::sqrt(5.0 / 3.0), 1e-12);
  EXPECT_NEAR(r.t, std::sqrt(15.0), 1e-12);
  EXPECT_EQ(r.df, 3.0);
  const double x = std::sqrt(5.0);
  const double p = 0.5 - (x / (1 + x * x) + std::atan(x)) / std::numbers::pi;
  EXPECT_NEAR(r.p_one_sided, p, 1e-12);
  EXPECT_NEAR(r.p_two_sided, 2 * p, 1e-12);
  // Critical values of t(3) from the printed tables: 2.353 (0.95) and 3.182 (0.975).
  EXPECT_NEAR(r.t_crit_one_sided, 2.353363, 1e-6);
  EXPECT_NEAR(r.t_crit_two_sided, 3.182446, 1e-6);
  EXPECT_NEAR(r.ci95, 3.182446 * std::sqrt(5.0 / 3.0) / 2.0, 1e-5);
}

TEST(Statistics, ThesisCriticalValuesAndDegenerateSamples) {
  // The thesis's Tcrit for 99 degrees of freedom: 1.660 one-sided, 1.984 two-sided.
  std::vector<double> a(100), b(100);
  for (int i = 0; i < 100; ++i) {
    a[i] = 1.0 + 0.01 * i;
    b[i] = 0.5 + 0.013 * ((i * 37) % 100);
  }
  const auto r = paired_t_test(a, b);
  EXPECT_NEAR(r.t_crit_one_sided, 1.660, 5e-4);
  EXPECT_NEAR(r.t_crit_two_sided, 1.984, 5e-4);
  EXPECT_FALSE(paired_t_test({1, 2, 3}, {1, 2, 3}).defined);  // no spread
  EXPECT_FALSE(paired_t_test({1}, {0}).defined);
  EXPECT_THROW((void)paired_t_test({1, 2}, {1}), std::invalid_argument);
  const auto s = summarise({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.sd, std::sqrt(32.0 / 7.0), 1e-12);
}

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
      InputError, "'car': expected task, pose or joint");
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
