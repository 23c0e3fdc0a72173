// A dataset's experiment.yaml: read and written from one definition (experiment.cpp).

#include "sightline/files/experiment.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "compare.hpp"
#include "expect_fields.hpp"
#include "expect_throws.hpp"
#include "sightline/geometry/error.hpp"
#include "temp_dir.hpp"

namespace sightline::apps {
namespace {

namespace fs = std::filesystem;
const fs::path kDatasets = fs::path(SIGHTLINE_SOURCE_DIR) / "datasets";

void expect_same(const std::vector<SceneMesh>& a, const std::vector<SceneMesh>& b) {
  sightline::test::expect_each(a, b, [](const SceneMesh& s, const SceneMesh& t) {
    sightline::test::expect_fields_eq(s, t, &SceneMesh::id, &SceneMesh::mesh);
  });
}

// Every field but `file` (where it was read from).
void expect_same(const Experiment& a, const Experiment& b) {
  using sightline::test::expect_fields_eq;
  using E = Experiment;
  expect_fields_eq(a, b, &E::name, &E::title, &E::urdf, &E::mount, &E::target_W, &E::planner,
                   &E::psi_max);
  expect_same(a.obstacles, b.obstacles);
  using R = E::Roadmap;
  expect_fields_eq(a.roadmap, b.roadmap, &R::nodes, &R::k, &R::neighbours, &R::screen, &R::seed,
                   &R::local);
  using V = E::Visibility;
  expect_fields_eq(a.visibility, b.visibility, &V::field_of_view, &V::epsilon, &V::merge,
                   &V::lambda);
  sightline::test::expect_each(a.trials, b.trials, [](const auto& s, const auto& t) {
    using T = ExperimentTrial;
    expect_fields_eq(s, t, &T::name, &T::scans, &T::queries, &T::iterations, &T::seed,
                     &T::endpoints);
    expect_same(s.occluders, t.occluders);
    expect_fields_eq(s.thesis, t.thesis, &ThesisFigures::table, &ThesisFigures::values);
  });
  test::expect_same(a.perception, b.perception);
  using Q = E::Quick;
  expect_fields_eq(a.quick, b.quick, &Q::nodes, &Q::k, &Q::queries);
}

using sightline::test::slurp;

TEST(ExperimentFile, ReadOfWriteIsIdentityWithEveryFieldSet) {
  sightline::test::TempDir dir;
  Experiment x;
  x.name = "every_field";
  x.title = "Every field: set";
  x.urdf = dir.path() / "robot" / "r.urdf";
  x.mount = "/opt/robot/mount.yaml";
  x.target_W = {0.1 + 0.2, -1.0 / 3.0, 1.8};
  x.obstacles = {{"pillar", dir.path() / "pillar.ply"}, {"floor", dir.path() / "f.stl"}};
  x.roadmap = {300, 7, "pose", "visible", 9, {4, 3.0, 50.0, 0.002}};
  x.visibility = {false, 0.02, 0.03, 0.5};
  x.planner = Experiment::Planner::dynamic_planner;
  x.psi_max = 0.07;
  ExperimentTrial t;
  t.name = "first";
  t.occluders = {{"panel", dir.path() / "panel.ply"}};
  t.scans = {dir.path() / "scans" / "a.pcd", dir.path() / "b.pcd"};
  t.queries = 12;
  t.iterations = 40;
  t.seed = 2009;
  t.endpoints = ExperimentTrial::Endpoints::visible;
  t.thesis.table = "6.6";
  t.thesis.values = {{"n", 100},
                     {"aware.penalty_mean", 0.713},
                     {"aware.penalty_sd", 1.024},
                     {"outcomes.success", 46},
                     {"p", 9.356e-26},
                     {"precompute_s", 93960}};
  x.trials = {t, t};
  x.trials[1].name = "second";
  x.trials[1].thesis = {};
  x.perception = test::every_build_option_set();
  x.quick = {50, 4, 2};
  write_experiment(dir.file("experiment.yaml"), x);
  const Experiment back = read_experiment(dir.file("experiment.yaml"));
  expect_same(back, x);
  EXPECT_EQ(back.file, dir.file("experiment.yaml"));
  // Paths inside the file's folder are written relative to it.
  EXPECT_NE(slurp(dir.file("experiment.yaml")).find("urdf: robot/r.urdf\n"), std::string::npos);
}

TEST(ExperimentFile, WriteOfReadIsIdentityOnTheBundledExperiments) {
  for (const char* name :
       {"exp1_car_body", "exp2_wall_gap", "exp3_s_channel", "exp4_moving_panels"}) {
    SCOPED_TRACE(name);
    const Experiment bundled = read_experiment(kDatasets / name);
    // Beside the original, relative paths stay relative; elsewhere they are written as read.
    EXPECT_NE(experiment_yaml(bundled, kDatasets / name).find("urdf: ../robots/"),
              std::string::npos);
    sightline::test::TempDir dir;
    write_experiment(dir.file("experiment.yaml"), bundled);
    const Experiment again = read_experiment(dir.file("experiment.yaml"));
    expect_same(again, bundled);
    EXPECT_EQ(experiment_yaml(again, dir.path()), slurp(dir.file("experiment.yaml")));
  }
}

const std::string kMinimal =
    std::string("name: x\ntitle: t\nrobot: {urdf: r.urdf, mount: m.yaml}\ntarget: [0, 0, 1]\n") +
    "roadmap: {nodes: 10, k: 3, neighbours: task, screen: none}\n" +
    "visibility: {field_of_view: true, epsilon: 0.01, merge: 0.01, lambda: 0.99}\n" +
    "planner: {kind: static}\n" + "trials:\n  - name: a\n    occluders: [{id: p, mesh: p.ply}]\n";

TEST(ExperimentFile, AMissingKeyKeepsTheDefault) {
  sightline::test::TempDir dir;
  const Experiment x = read_experiment(dir.write("x.yaml", kMinimal));
  const Experiment defaults;
  const ExperimentTrial trial;
  EXPECT_EQ(x.roadmap.seed, defaults.roadmap.seed);
  EXPECT_EQ(x.psi_max, defaults.psi_max);
  ASSERT_EQ(x.trials.size(), 1u);
  EXPECT_EQ(x.trials[0].queries, trial.queries);
  EXPECT_EQ(x.trials[0].iterations, trial.iterations);
  EXPECT_EQ(x.trials[0].seed, trial.seed);
  EXPECT_EQ(x.trials[0].endpoints, trial.endpoints);
  EXPECT_TRUE(x.trials[0].scans.empty());
  EXPECT_TRUE(x.obstacles.empty());
  test::expect_same(x.perception, perception::SceneBuildOptions{});
  EXPECT_EQ(x.quick.nodes, defaults.quick.nodes);
  EXPECT_EQ(x.quick.k, defaults.quick.k);
  EXPECT_EQ(x.quick.queries, defaults.quick.queries);
}

TEST(ExperimentFile, VisibilityDefaultsAreThePlannersOwn) {
  const Experiment x;
  const planning::MotionVisibilityOptions planner;
  EXPECT_EQ(x.visibility.epsilon, planner.epsilon);
  EXPECT_EQ(x.visibility.merge, planner.merge);
  EXPECT_EQ(x.visibility.lambda, planner.lambda);
}

TEST(ExperimentFile, PerceptionTakesEveryBuildOptionAndTheOlderFlatKeys) {
  sightline::test::TempDir dir;
  const Experiment flat = read_experiment(
      dir.write("flat.yaml", kMinimal + "perception:\n  voxel: 0.03\n  cluster_tolerance: 0.05\n"
                                        "  min_cluster_size: 100\n  remove_planes: false\n"
                                        "  split_planar_clusters: true\n"));
  perception::SceneBuildOptions expected;
  expected.voxel = 0.03;
  expected.cluster_tolerance = 0.05;
  expected.min_cluster_size = 100;
  expected.remove_planes = false;
  expected.split_planar_clusters = true;
  test::expect_same(flat.perception, expected);
  const Experiment nested = read_experiment(dir.write(
      "nested.yaml", kMinimal +
                         "perception:\n  octree: {resolution: 0.1}\n  clusters: {min_size: 5}\n"
                         "  split: {enabled: true, distance: 0.04}\n  method: hull\n"));
  expected = {};
  expected.octree_resolution = 0.1;
  expected.min_cluster_size = 5;
  expected.split_planar_clusters = true;
  expected.split_plane_distance = 0.04;
  expected.method = perception::ReconstructionMethod::hull;
  test::expect_same(nested.perception, expected);
}

TEST(ExperimentFile, UnknownKeysAndBadValuesNameTheLineAndField) {
  sightline::test::TempDir dir;
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = kMinimal;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  EXPECT_THROWS_MESSAGE((void)read_experiment(dir.write("k.yaml", kMinimal + "quik: {}\n")),
                        InputError, "k.yaml:11: field 'quik': unknown key");
  EXPECT_THROWS_MESSAGE(
      (void)read_experiment(dir.write("p.yaml", kMinimal + "perception:\n  voxl: 0.1\n")),
      InputError, "p.yaml:12: field 'perception.voxl': unknown key");
  EXPECT_THROWS_MESSAGE(
      (void)read_experiment(dir.write("n.yaml", replaced("name: x", "name: a/b"))), InputError,
      "n.yaml:1: field 'name': 'a/b' holds a path separator");
  EXPECT_THROWS_MESSAGE(
      (void)read_experiment(dir.write("e.yaml", replaced("name: a\n",
                                                         "name: a\n    endpoints: "
                                                         "all\n"))),
      InputError, "e.yaml:10: field 'trials[0].endpoints': 'all': expected any or visible");
  EXPECT_THROWS_MESSAGE(
      (void)read_experiment(dir.write("s.yaml", replaced("screen: none", "screen: some"))),
      InputError, "s.yaml:5: field 'roadmap.screen': 'some': expected fov, visible or none");
  EXPECT_THROWS_MESSAGE((void)read_experiment(dir.write("t.yaml", replaced("title: t\n", ""))),
                        InputError, "t.yaml:1: field 'title': missing");
  EXPECT_THROWS_MESSAGE(
      (void)read_experiment(dir.write(
          "l.yaml", replaced("screen: none}", "screen: none, local: {max_arc_ratio: 0.5}}"))),
      InputError, "field 'roadmap.local.max_arc_ratio': must be at least 1");
}

// The local rules' bounds (roadmap.local) are read, and written only when not the defaults.
TEST(ExperimentFile, RoadmapLocalBoundsAreReadAndWrittenOnlyWhenSet) {
  sightline::test::TempDir dir;
  const Experiment plain = read_experiment(dir.write("x.yaml", kMinimal));
  EXPECT_EQ(plain.roadmap.local, planning::LocalEdgeOptions{});
  EXPECT_EQ(experiment_yaml(plain, dir.path()).find("local"), std::string::npos);
  std::string text = kMinimal;
  text.replace(text.find("screen: none}"), 13,
               "screen: none, local: {max_arc_ratio: 3, max_joint_distance: 100}}");
  const Experiment set = read_experiment(dir.write("l.yaml", text));
  EXPECT_EQ(set.roadmap.local.max_arc_ratio, 3.0);
  EXPECT_EQ(set.roadmap.local.max_joint_distance, 100.0);
  EXPECT_EQ(set.roadmap.local.candidates, planning::LocalEdgeOptions{}.candidates);
  const std::string written = experiment_yaml(set, dir.path());
  EXPECT_NE(written.find("max_arc_ratio: 3"), std::string::npos) << written;
  EXPECT_NE(written.find("max_joint_distance: 100"), std::string::npos) << written;
}

}  // namespace
}  // namespace sightline::apps
