#include "sightline/planning/roadmap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <tuple>

#include "../support/expect_throws.hpp"
#include "../support/robots.hpp"
#include "../support/temp_dir.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/planning/edge_weights.hpp"
#include "sightline/planning/planners.hpp"

namespace sightline::planning {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The inline 3-joint arm, a crate beside it, and the target above.
class RoadmapTest : public ::testing::Test {
 protected:
  RoadmapTest()
      : robot_(RobotModel::from_urdf_string(test::kInlineUrdf, "inline.urdf", ".",
                                            test::mount_on("tool0"))),
        environment_(make_environment()),
        checker_(robot_, environment_, {}) {}

  static Environment make_environment() {
    Environment env;
    env.meshes.push_back({"crate", geometry::make_box({0.25, -0.15, 0.0}, {0.45, 0.15, 0.45})});
    return env;
  }

  RoadmapBuildResult build(std::size_t nodes, std::size_t k, NeighbourMetric metric,
                           std::size_t threads = 1, std::uint64_t seed = 7,
                           const NodeScreen& screen = {}) {
    RoadmapBuildOptions options;
    options.parameters.nodes = nodes;
    options.parameters.k = k;
    options.parameters.metric = metric;
    options.parameters.seed = seed;
    options.threads = threads;
    return build_roadmap(robot_, checker_, environment_, screen, options);
  }

  // A local-rule roadmap (120 nodes, k = 5): the same with 1 and 2 threads, and the same, rule
  // and bounds included, after a save to `file` and a load. The roadmap and the file's bytes.
  std::pair<Roadmap, std::string> built_and_round_tripped(NeighbourMetric metric,
                                                          const std::filesystem::path& file) {
    auto one = build(120, 5, metric, 1, 9);
    const auto two = build(120, 5, metric, 2, 9);
    EXPECT_TRUE(one.roadmap == two.roadmap);
    EXPECT_EQ(roadmap_digest(one.roadmap), roadmap_digest(two.roadmap));
    save_roadmap(file, one.roadmap);
    const Roadmap back = load_roadmap(file);
    EXPECT_TRUE(back == one.roadmap);
    EXPECT_EQ(back.parameters().metric, metric);
    EXPECT_EQ(back.parameters().local, one.roadmap.parameters().local);
    EXPECT_EQ(roadmap_digest(back), roadmap_digest(one.roadmap));
    return {std::move(one.roadmap), bytes_of(file)};
  }

  RobotModel robot_;
  Environment environment_;
  CollisionChecker checker_;
};

TEST_F(RoadmapTest, NodesAreValidAndScreenedAndEdgesFreeUnderADenseCheck) {
  // A target the camera sees in some poses: 1 m in front of it at q = (0.3, -0.5, 0.1).
  const Vector3d target = robot_.sensor_pose(Vector3d(0.3, -0.5, 0.1)) * Vector3d(0.0, 0.0, 1.0);
  const auto screen = target_in_view(robot_, target);
  const auto result = build(120, 6, NeighbourMetric::task_space, 2, 7, screen);
  const auto& roadmap = result.roadmap;
  ASSERT_EQ(roadmap.nodes().size(), 120u);
  EXPECT_GT(result.stats.rejected_screen, 0u);
  EXPECT_GT(result.stats.rejected_collision, 0u);
  const geometry::CameraFrustum frustum(robot_.mount().field_of_view);
  for (const auto& n : roadmap.nodes()) {
    EXPECT_FALSE(checker_.check(n.q).collision);
    EXPECT_TRUE(frustum.contains(n.X_WS.inverse() * target));
    EXPECT_TRUE(n.X_WS.isApprox(robot_.sensor_pose(n.q)));
  }
  ASSERT_GT(roadmap.edges().size(), 100u);
  for (const auto& e : roadmap.edges()) {
    const VectorXd& qa = roadmap.nodes()[e.a].q;
    const VectorXd qb = robot_.nearest_equivalent(qa, roadmap.nodes()[e.b].q);
    for (int i = 0; i <= 200; ++i) {
      const double tau = i / 200.0;
      ASSERT_FALSE(checker_.check((1 - tau) * qa + tau * qb).collision)
          << "edge " << e.a << "-" << e.b;
    }
    EXPECT_NEAR(e.joint_length, robot_.joint_distance(qa, qb), 1e-12);
  }
}

TEST_F(RoadmapTest, NeighboursMatchBruteForceUnderEveryMetric) {
  for (const auto metric :
       {NeighbourMetric::task_space, NeighbourMetric::sensor_pose, NeighbourMetric::joint_space}) {
    SCOPED_TRACE(std::string(to_string(metric)));
    const auto result = build(80, 5, metric);
    const auto& nodes = result.roadmap.nodes();
    std::set<std::pair<std::uint32_t, std::uint32_t>> brute;
    for (std::uint32_t i = 0; i < nodes.size(); ++i) {
      std::vector<std::pair<double, std::uint32_t>> all;
      for (std::uint32_t j = 0; j < nodes.size(); ++j) {
        if (j != i) all.emplace_back(node_distance(robot_, metric, 0.1, nodes[i], nodes[j]), j);
      }
      std::sort(all.begin(), all.end());
      for (std::size_t n = 0; n < 5; ++n)
        brute.emplace(std::min(i, all[n].second), std::max(i, all[n].second));
    }
    EXPECT_EQ(result.stats.candidate_edges, brute.size());
    EXPECT_GT(result.stats.rejected_edges, 0u) << "the crate should block some candidate edges";
    std::set<std::pair<std::uint32_t, std::uint32_t>> kept;
    for (const auto& e : result.roadmap.edges()) {
      EXPECT_TRUE(brute.count({e.a, e.b}))
          << e.a << "-" << e.b << " is not a brute-force neighbour pair";
      kept.emplace(e.a, e.b);
    }
    for (const auto& [a, b] : brute) {
      if (!kept.count({a, b})) {
        EXPECT_TRUE(
            checker_.check_motion(nodes[a].q, robot_.nearest_equivalent(nodes[a].q, nodes[b].q))
                .collision);
      }
    }
  }
}

TEST_F(RoadmapTest, SameSeedSameRoadmapWhateverTheThreadCount) {
  const auto one = build(100, 6, NeighbourMetric::task_space, 1);
  const auto two = build(100, 6, NeighbourMetric::task_space, 2);
  EXPECT_TRUE(one.roadmap == two.roadmap);
  const auto other_seed = build(100, 6, NeighbourMetric::task_space, 1, 8);
  EXPECT_FALSE(one.roadmap == other_seed.roadmap);
  test::TempDir dir;
  save_roadmap(dir.file("one.slr"), one.roadmap);
  save_roadmap(dir.file("two.slr"), two.roadmap);
  std::ifstream a(dir.file("one.slr"), std::ios::binary), b(dir.file("two.slr"), std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(a), {}),
            std::string(std::istreambuf_iterator<char>(b), {}));
}

TEST_F(RoadmapTest, SaveLoadRoundTripIsIdentical) {
  const auto result = build(60, 5, NeighbourMetric::sensor_pose);
  test::TempDir dir;
  save_roadmap(dir.file("r.slr"), result.roadmap);
  EXPECT_EQ(result.roadmap.fingerprint(), roadmap_fingerprint(robot_, environment_));
  EXPECT_EQ(result.roadmap.provenance(), roadmap_provenance(robot_, environment_));
  const Roadmap loaded = load_roadmap(dir.file("r.slr"), robot_, environment_, SceneMatch::same);
  EXPECT_TRUE(loaded == result.roadmap);
  EXPECT_EQ(loaded.structure().edges, result.stats.edges);
  EXPECT_EQ(loaded.structure().components, result.stats.components);
}

TEST_F(RoadmapTest, CorruptTruncatedMismatchedAndNewerFilesAreRefused) {
  const auto result = build(40, 4, NeighbourMetric::task_space);
  test::TempDir dir;
  save_roadmap(dir.file("r.slr"), result.roadmap);
  std::ifstream in(dir.file("r.slr"), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  EXPECT_THROWS_MESSAGE((void)load_roadmap(dir.file("none.slr")), FileError,
                        "none.slr: no such file");
  EXPECT_THROWS_MESSAGE((void)load_roadmap(dir.write("text.slr", "hello, roadmap")), InputError,
                        "text.slr: not a sightline roadmap file");
  EXPECT_THROWS_MESSAGE((void)load_roadmap(dir.write("cut.slr", bytes.substr(0, bytes.size() / 2))),
                        InputError, "cut.slr: truncated or corrupted");
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  EXPECT_THROWS_MESSAGE((void)load_roadmap(dir.write("flip.slr", flipped)), InputError,
                        "checksum mismatch");
  std::string newer = bytes;
  newer[8] = 9;  // the version field follows the 8-byte magic
  EXPECT_THROWS_MESSAGE((void)load_roadmap(dir.write("new.slr", newer)), InputError,
                        "version 9 is newer than this sightline reads (4)");
  Environment moved = environment_;
  moved.meshes[0].mesh.vertices[0].x() += 0.01;
  EXPECT_THROWS_MESSAGE((void)load_roadmap(dir.file("r.slr"), robot_, moved, SceneMatch::same),
                        InputError,
                        "built for another robot, mount or scene: obstacle 'crate' is not one it "
                        "was checked against");
  EXPECT_NO_THROW((void)load_roadmap(dir.file("r.slr"), robot_, environment_, SceneMatch::same));
}

// The bytes of a roadmap file with its checksum recomputed after `edit` changed its body: what
// a hostile file looks like (the checksum is not a MAC).
std::string rechecksummed(std::string bytes, const std::function<void(std::string& body)>& edit) {
  std::string body = bytes.substr(0, bytes.size() - 8);
  edit(body);
  std::uint64_t h = 14695981039346656037ULL;
  for (const unsigned char c : body) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  body.append(reinterpret_cast<const char*>(&h), sizeof h);
  return body;
}

TEST_F(RoadmapTest, ProvenanceRecordsEachObstacleAndIsCheckedInTheSceneItIsUsedIn) {
  const auto result = build(40, 4, NeighbourMetric::task_space);
  const Roadmap& roadmap = result.roadmap;
  ASSERT_EQ(roadmap.provenance().obstacles.size(), 1u);
  EXPECT_EQ(roadmap.provenance().obstacles[0].id, "crate");
  EXPECT_EQ(roadmap.provenance().robot, robot_fingerprint(robot_));

  // The same crate under another name is the same obstacle; a moved one and a new one are not.
  Environment renamed = environment_;
  renamed.meshes[0].id = "box";
  EXPECT_NO_THROW(check_scene(roadmap, robot_, renamed, SceneMatch::same, "r.slr"));
  Environment added = environment_;
  added.meshes.push_back({"pillar", geometry::make_box({-0.4, -0.1, 0.0}, {-0.3, 0.1, 1.0})});
  EXPECT_THROWS_MESSAGE(
      check_scene(roadmap, robot_, added, SceneMatch::obstacles_may_be_gone, "r.slr"), InputError,
      "r.slr: roadmap was built for another robot, mount or scene: obstacle 'pillar' is not one it "
      "was checked against");
  // A removed obstacle: refused where the scene must be the same, harmless for a scene change.
  EXPECT_THROWS_MESSAGE(check_scene(roadmap, robot_, Environment{}, SceneMatch::same, "r.slr"),
                        InputError,
                        "obstacle 'crate' it was checked against is not in the scene now");
  EXPECT_NO_THROW(
      check_scene(roadmap, robot_, Environment{}, SceneMatch::obstacles_may_be_gone, "r.slr"));

  // What a scene change must check: only the pillar.
  const Environment unchecked = unchecked_obstacles(roadmap, added);
  ASSERT_EQ(unchecked.meshes.size(), 1u);
  EXPECT_EQ(unchecked.meshes[0].id, "pillar");
  EXPECT_FALSE(unchecked.octree);
  // A re-stamp without the check records nothing new, so the roadmap stays refused there...
  const Roadmap unstamped = rechecked(roadmap, added, Environment{});
  EXPECT_THROWS_MESSAGE(check_scene(unstamped, robot_, added, SceneMatch::same, "r.slr"),
                        InputError, "obstacle 'pillar' is not one it was checked against");
  // ...and with it, the roadmap belongs to the scene now (and forgets what is gone).
  const Roadmap stamped = rechecked(roadmap, added, unchecked);
  EXPECT_NO_THROW(check_scene(stamped, robot_, added, SceneMatch::same, "r.slr"));
  EXPECT_EQ(stamped.provenance(), roadmap_provenance(robot_, added));
  Environment only_pillar;
  only_pillar.meshes.push_back(added.meshes[1]);
  EXPECT_EQ(rechecked(roadmap, only_pillar, unchecked).provenance(),
            roadmap_provenance(robot_, only_pillar));
  // The weights' binding (roadmap_digest) changes with the record.
  EXPECT_NE(roadmap_digest(stamped), roadmap_digest(roadmap));

  // Another robot (other limits) is refused whatever the scene.
  std::string other_urdf = test::kInlineUrdf;
  other_urdf.replace(other_urdf.find("lower=\"-3\" upper=\"3\""), 20, "lower=\"-2\" upper=\"2\"");
  const auto other =
      RobotModel::from_urdf_string(other_urdf, "other.urdf", ".", test::mount_on("tool0"));
  EXPECT_THROWS_MESSAGE(
      check_robot(roadmap, other, "r.slr"), InputError,
      "r.slr: roadmap was built for another robot, mount or scene (the robot or mount differs)");
}

TEST_F(RoadmapTest, CraftedValuesAreRefusedAfterReading) {
  const auto result = build(30, 4, NeighbourMetric::task_space);
  const Roadmap& good = result.roadmap;
  ASSERT_GT(good.edges().size(), 2u);
  test::TempDir dir;
  // A roadmap with one thing changed, written with a valid checksum.
  auto with =
      [&](const std::string& name,
          const std::function<void(std::vector<RoadmapNode>&, std::vector<RoadmapEdge>&)>& edit) {
        auto nodes = good.nodes();
        auto edges = good.edges();
        edit(nodes, edges);
        save_roadmap(dir.file(name), Roadmap(good.parameters(), good.provenance(), nodes, edges));
        return dir.file(name);
      };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROWS_MESSAGE(
      (void)load_roadmap(with("negative.slr", [](auto&, auto& e) { e[1].joint_length = -1.0; })),
      InputError, "negative.slr: corrupted roadmap file (edge 1: length -1");
  EXPECT_THROWS_MESSAGE(
      (void)load_roadmap(with("nan_edge.slr", [&](auto&, auto& e) { e[0].joint_length = nan; })),
      InputError, "nan_edge.slr: corrupted roadmap file (edge 0: length");
  EXPECT_THROWS_MESSAGE(
      (void)load_roadmap(with("nan_joint.slr", [&](auto& n, auto&) { n[3].q[1] = nan; })),
      InputError, "nan_joint.slr: corrupted roadmap file (node 3: joint 1 value is not finite");
  EXPECT_THROWS_MESSAGE(
      (void)load_roadmap(with("huge_joint.slr", [&](auto& n, auto&) { n[2].q[0] = 1e308; })),
      InputError, "huge_joint.slr: corrupted roadmap file (node 2: joint 0");
  EXPECT_THROWS_MESSAGE(
      (void)load_roadmap(
          with("far_pose.slr", [&](auto& n, auto&) { n[4].X_WS.translation().x() = 1e308; })),
      InputError,
      "far_pose.slr: corrupted roadmap file (node 4: sensor pose is not finite or beyond 1e6 m)");
  EXPECT_THROWS_MESSAGE(
      (void)load_roadmap(
          with("skew_pose.slr", [&](auto& n, auto&) { n[4].X_WS.linear()(0, 1) += 0.5; })),
      InputError,
      "skew_pose.slr: corrupted roadmap file (node 4: sensor pose is not a rigid transform)");

  // Values a file can hold but this robot cannot: outside the joint limits, a sensor pose or an
  // edge length that is not the robot's.
  const auto outside = with("outside.slr", [](auto& n, auto&) { n[5].q[2] = 0.5; });
  EXPECT_NO_THROW((void)load_roadmap(outside));
  EXPECT_THROWS_MESSAGE((void)load_roadmap(outside, robot_), InputError,
                        "outside.slr: node 5: joint 'j3' = 0.5 is outside [0, 0.2]");
  const auto pose = with("pose.slr", [](auto& n, auto&) { n[6].X_WS.translation().z() += 0.01; });
  EXPECT_THROWS_MESSAGE((void)load_roadmap(pose, robot_), InputError,
                        "pose.slr: node 6: the stored sensor pose is not the robot's");
  const auto length = with("length.slr", [](auto&, auto& e) { e[2].joint_length *= 0.5; });
  EXPECT_THROWS_MESSAGE((void)load_roadmap(length, robot_), InputError,
                        "length.slr: edge 2: stored length");
  EXPECT_NO_THROW((void)load_roadmap(with("same.slr", [](auto&, auto&) {}), robot_));

  // Indices out of range or not ordered, in bytes (a Roadmap cannot even hold them): the last
  // edge is the 16 bytes before the checksum, a and b first.
  save_roadmap(dir.file("r.slr"), good);
  const std::string bytes = bytes_of(dir.file("r.slr"));
  const std::size_t last_edge = bytes.size() - 8 - 16;
  auto set_node = [&](std::size_t at, std::uint32_t value) {
    return [at, value](std::string& body) { std::memcpy(body.data() + at, &value, sizeof value); };
  };
  EXPECT_THROWS_MESSAGE((void)load_roadmap(dir.write(
                            "beyond.slr", rechecksummed(bytes, set_node(last_edge + 4, 30)))),
                        InputError,
                        "beyond.slr: corrupted roadmap file (edge " +
                            std::to_string(good.edges().size() - 1) + " to no node)");
  const std::uint32_t b = good.edges().back().b;
  EXPECT_THROWS_MESSAGE(
      (void)load_roadmap(dir.write("loop.slr", rechecksummed(bytes, set_node(last_edge, b)))),
      InputError, "node indices not in increasing order");

  // A version-1 file (one fingerprint where the record is now) is read, but no robot may use it.
  const std::string v1 = rechecksummed(bytes, [](std::string& body) {
    body[8] = 1;
    // magic 8, version 4, robot 8, count 8, then per obstacle: id length 4, id, digest 8.
    const std::size_t record = 8 + 4 + 8 + 8 + 4 + std::string("crate").size() + 8;
    body.erase(8 + 4 + 8, record - (8 + 4 + 8));
  });
  const auto old = dir.write("old.slr", v1);
  const Roadmap read = load_roadmap(old);
  EXPECT_EQ(read.nodes().size(), good.nodes().size());
  EXPECT_EQ(read.provenance().robot, 0u);
  EXPECT_THROWS_MESSAGE((void)load_roadmap(old, robot_), InputError,
                        "old.slr: roadmap file of an older format");
  EXPECT_THROWS_MESSAGE((void)load_roadmap(old, robot_), InputError,
                        "rebuild it (sightline roadmap build)");
}

// Defence in depth: a negative or NaN cost that reached a planner is refused, never searched.
TEST_F(RoadmapTest, PlannersRefuseNegativeAndNanCosts) {
  const auto result = build(30, 4, NeighbourMetric::task_space);
  auto edges = result.roadmap.edges();
  edges[0].joint_length = -1.0;
  const Roadmap crafted(result.roadmap.parameters(), result.roadmap.provenance(),
                        result.roadmap.nodes(), edges);
  const auto cost = [&](std::uint32_t e) { return crafted.edges()[e].joint_length; };
  EXPECT_THROWS_MESSAGE((void)cheapest_path(crafted, edges[0].a, 29, cost), InputError,
                        "planner: roadmap edge 0 has cost -1");
  std::vector<MotionVisibility> weights(crafted.edges().size());
  weights[0].weight = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROWS_MESSAGE(
      (void)static_plan(result.roadmap, weights, edges[0].a, 29, PathCriterion::weight), InputError,
      "(negative or NaN)");
  EXPECT_THROWS_MESSAGE((void)path_tree(result.roadmap, weights, edges[0].b, PathCriterion::weight),
                        InputError, "(negative or NaN)");
  // Infinite costs still mean "not usable".
  const auto blocked = cheapest_path(result.roadmap, 0, 0, [](std::uint32_t) { return kInfinity; });
  EXPECT_EQ(blocked, std::vector<std::uint32_t>{0});
}

TEST_F(RoadmapTest, CraftedWeightsAreRefusedAfterReading) {
  const auto result = build(20, 3, NeighbourMetric::task_space);
  EdgeWeights weights{roadmap_digest(result.roadmap), Vector3d(0, 0, 2), {}, {}, {}};
  weights.edges.resize(result.roadmap.edges().size());
  test::TempDir dir;
  save_edge_weights(dir.file("good.weights"), weights);
  EXPECT_NO_THROW((void)load_edge_weights(dir.file("good.weights")));
  EXPECT_TRUE(weights_match(load_edge_weights(dir.file("good.weights")), result.roadmap, {},
                            Vector3d(0, 0, 2), {}));
  // Weights of the evaluator before issue 17 (format version 1, the same layout) load, but
  // match no query: a cache of them is weighed again.
  const std::string v1 =
      rechecksummed(bytes_of(dir.file("good.weights")), [](std::string& body) { body[8] = 1; });
  const auto old = load_edge_weights(dir.write("v1.weights", v1));
  EXPECT_EQ(old.version, 1u);
  EXPECT_EQ(old.edges.size(), weights.edges.size());
  EXPECT_FALSE(weights_match(old, result.roadmap, {}, Vector3d(0, 0, 2), {}));
  auto crafted = [&](const std::string& name, const std::function<void(EdgeWeights&)>& edit) {
    EdgeWeights w = weights;
    edit(w);
    save_edge_weights(dir.file(name), w);
    return dir.file(name);
  };
  EXPECT_THROWS_MESSAGE(
      (void)load_edge_weights(crafted("neg.weights", [](auto& w) { w.edges[1].weight = -5.0; })),
      InputError,
      "neg.weights: corrupted edge weights file (edge penalty or length negative or NaN)");
  EXPECT_THROWS_MESSAGE((void)load_edge_weights(crafted(
                            "nan.weights", [](auto& w) { w.edges[0].w_occ = std::nan(""); })),
                        InputError, "nan.weights: corrupted edge weights file");
  EXPECT_THROWS_MESSAGE(
      (void)load_edge_weights(crafted("far.weights", [](auto& w) { w.target_W.x() = 1e308; })),
      InputError, "far.weights: corrupted edge weights file (target not finite or beyond 1e6 m)");
  // Occluders the boundary is rebuilt from (replan): each needs triangles and an id of its own.
  const geometry::Occluder box{"box", geometry::make_box({0, 0, 0}, {1, 1, 1})};
  EXPECT_THROWS_MESSAGE(
      (void)load_edge_weights(crafted("flat.weights",
                                      [&](auto& w) {
                                        w.occluders = {box};
                                        w.occluders[0].mesh.triangles.clear();
                                      })),
      InputError,
      "flat.weights: corrupted edge weights file (an occluder without triangles: 'box')");
  EXPECT_THROWS_MESSAGE((void)load_edge_weights(crafted("twice.weights",
                                                        [&](auto& w) {
                                                          w.occluders = {box, box};
                                                        })),
                        InputError,
                        "twice.weights: corrupted edge weights file (occluder id 'box' twice)");
}

TEST_F(RoadmapTest, RequiredNodesComeFirstAndArbitraryConfigurationsConnect) {
  RoadmapBuildOptions options;
  options.parameters.nodes = 50;
  options.parameters.k = 5;
  VectorXd home(3);
  home << 0.0, -1.0, 0.0;
  options.required = {home};
  const auto result = build_roadmap(robot_, checker_, environment_, {}, options);
  EXPECT_EQ(result.roadmap.nodes()[0].q, home);
  VectorXd start(3);
  start << 2.0, -0.5, 0.1;
  ASSERT_FALSE(checker_.check(start).collision);
  const auto connections = connect_configuration(result.roadmap, robot_, checker_, start, 5);
  ASSERT_FALSE(connections.empty());
  for (const auto& c : connections) {
    EXPECT_FALSE(checker_.check_motion(start, result.roadmap.nodes()[c.node].q).collision);
  }
  // A required node in collision is refused.
  VectorXd into_crate(3);
  into_crate << 0.0, 0.3, 0.0;
  ASSERT_TRUE(checker_.check(into_crate).collision);
  options.required = {into_crate};
  EXPECT_THROWS_MESSAGE((void)build_roadmap(robot_, checker_, environment_, {}, options),
                        InputError, "required node 0 is in collision");
}

TEST_F(RoadmapTest, ImpossibleScreenGivesUpWithAMessage) {
  RoadmapBuildOptions options;
  options.parameters.nodes = 10;
  options.max_attempts_per_node = 200;
  const NodeScreen never = [](const VectorXd&, const Eigen::Isometry3d&) { return false; };
  EXPECT_THROWS_MESSAGE((void)build_roadmap(robot_, checker_, environment_, never, options),
                        InputError, "no valid node found in 200 samples");
}

// node_screen against the screens it chooses from, on random configurations (a gantry under a
// slab that hides the target from part of the workspace).
TEST(NodeScreens, EachKindIsItsScreen) {
  const RobotModel robot = test::gantry_robot();
  const Vector3d target(0.0, 0.0, 2.0);
  const std::vector<geometry::Occluder> occluders{
      {"slab", geometry::make_box({-0.4, -0.4, 0.9}, {0.4, 0.4, 1.1})}};
  const geometry::OcclusionBoundary boundary(occluders, {target}, {});
  const NodeScreen in_view = target_in_view(robot, target);
  const NodeScreen seen = target_seen(robot, boundary, 0);
  EXPECT_FALSE(node_screen(ScreenKind::none, robot, occluders, target));
  NodeScreen fov = node_screen(ScreenKind::field_of_view, robot, occluders, target);
  NodeScreen visible = node_screen(ScreenKind::visible, robot, occluders, target);
  // A copy outlives the screen it was copied from (it shares the boundary).
  const NodeScreen visible_copy = visible;
  visible = nullptr;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::size_t passed_fov = 0, passed_visible = 0;
  for (int i = 0; i < 3000; ++i) {
    const VectorXd q = Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Isometry3d X_WS = robot.sensor_pose(q);
    ASSERT_EQ(fov(q, X_WS), in_view(q, X_WS)) << q.transpose();
    ASSERT_EQ(visible_copy(q, X_WS), seen(q, X_WS)) << q.transpose();
    passed_fov += in_view(q, X_WS);
    passed_visible += seen(q, X_WS);
  }
  EXPECT_GT(passed_fov, passed_visible);  // the slab hides the target from some poses in view
  EXPECT_GT(passed_visible, 0u);
  EXPECT_LT(passed_fov, 3000u);
  for (const ScreenKind kind : {ScreenKind::none, ScreenKind::field_of_view, ScreenKind::visible})
    EXPECT_EQ(parse_screen_kind(to_string(kind)), kind);
  EXPECT_EQ(to_string(ScreenKind::field_of_view), "fov");
  EXPECT_THROWS_MESSAGE((void)parse_screen_kind("seen"), InputError,
                        "'seen': expected fov, visible or none");
}

TEST(RobotModelWrap, ContinuousJointsTakeTheShortWayRound) {
  const auto robot = RobotModel::from_urdf_string(
      "<robot name='r'><link name='base'/><link name='arm'/>"
      "<joint name='j' type='continuous'><parent link='base'/><child link='arm'/><axis xyz='0 0 "
      "1'/></joint></robot>",
      "wrap.urdf", ".", test::mount_on("arm"));
  ASSERT_EQ(robot.joints()[0].type, Joint::Type::continuous);
  VectorXd a(1), b(1);
  a << 3.0;
  b << -3.0;
  EXPECT_NEAR(robot.joint_distance(a, b), 2 * std::numbers::pi - 6.0, 1e-12);
  EXPECT_NEAR(robot.nearest_equivalent(a, b)[0], 2 * std::numbers::pi - 3.0, 1e-12);
}

// Components against reachability by transitive closure, on random graphs (some with isolated
// nodes, some empty).
TEST(RoadmapComponents, MatchReachabilityOnRandomGraphs) {
  std::mt19937_64 rng(14);
  for (int trial = 0; trial < 50; ++trial) {
    const std::uint32_t n = static_cast<std::uint32_t>(rng() % 25);
    std::vector<RoadmapEdge> edges;
    for (std::uint32_t e = 0; n > 1 && e < n * (trial % 3) / 2; ++e) {
      const auto a = static_cast<std::uint32_t>(rng() % n),
                 b = static_cast<std::uint32_t>(rng() % n);
      if (a != b) edges.push_back({std::min(a, b), std::max(a, b), 1.0});
    }
    const Roadmap roadmap({}, {}, std::vector<RoadmapNode>(n), edges);
    std::vector<std::vector<bool>> reach(n, std::vector<bool>(n, false));
    for (std::uint32_t i = 0; i < n; ++i) reach[i][i] = true;
    for (const auto& e : edges) reach[e.a][e.b] = reach[e.b][e.a] = true;
    for (std::uint32_t k = 0; k < n; ++k) {
      for (std::uint32_t i = 0; i < n; ++i) {
        for (std::uint32_t j = 0; j < n; ++j)
          reach[i][j] = reach[i][j] || (reach[i][k] && reach[k][j]);
      }
    }
    const auto parts = roadmap.components();
    std::vector<int> part_of(n, -1);
    for (std::size_t p = 0; p < parts.size(); ++p) {
      ASSERT_FALSE(parts[p].empty());
      EXPECT_TRUE(std::is_sorted(parts[p].begin(), parts[p].end()));
      if (p > 0) {
        EXPECT_LT(parts[p - 1].front(), parts[p].front());
      }
      for (const std::uint32_t v : parts[p]) {
        EXPECT_EQ(part_of[v], -1) << "node " << v << " in two components";
        part_of[v] = static_cast<int>(p);
      }
    }
    for (std::uint32_t i = 0; i < n; ++i) {
      ASSERT_NE(part_of[i], -1) << "node " << i << " in no component";
      for (std::uint32_t j = 0; j < n; ++j) EXPECT_EQ(part_of[i] == part_of[j], reach[i][j]);
    }
    const RoadmapStats stats = roadmap.structure();
    EXPECT_EQ(stats.components, parts.size());
    std::size_t largest = 0;
    for (const auto& part : parts) largest = std::max(largest, part.size());
    EXPECT_EQ(stats.largest_component, largest);
  }
}

}  // namespace
}  // namespace sightline::planning

namespace sightline::planning {
namespace {

// The thesis's rule must stay byte-for-byte what it was when the local rule was added: these
// digests were taken from roadmaps built before that change (same seeds, same parameters), and
// their files are still version 2.
TEST_F(RoadmapTest, TaskRuleRoadmapsAreUnchangedSinceTheLocalRuleWasAdded) {
  const auto fov = target_in_view(
      robot_, robot_.sensor_pose(Vector3d(0.3, -0.5, 0.1)) * Vector3d(0.0, 0.0, 1.0));
  const auto plain = build(200, 8, NeighbourMetric::task_space, 2, 3);
  const auto screened = build(150, 12, NeighbourMetric::task_space, 1, 11, fov);
  EXPECT_EQ(roadmap_digest(plain.roadmap), 0xf0876b4f810eddcdULL);
  EXPECT_EQ(roadmap_digest(screened.roadmap), 0xc540ff4f4e5a6afaULL);
  test::TempDir dir;
  save_roadmap(dir.file("task.slr"), plain.roadmap);
  std::ifstream in(dir.file("task.slr"), std::ios::binary);
  const std::string bytes(std::istreambuf_iterator<char>(in), {});
  ASSERT_GT(bytes.size(), 12u);
  EXPECT_EQ(bytes[8], 2) << "a task-rule roadmap is written as version 2";
}

// The oracle of an edge's locality: the sensor's arc by sampling 10 times finer than the rule.
double fine_arc(const RobotModel& robot, const VectorXd& qa, const VectorXd& qb) {
  const VectorXd b = robot.nearest_equivalent(qa, qb);
  const int steps = 2000;
  double arc = 0.0;
  Vector3d previous = robot.sensor_pose(qa).translation();
  for (int i = 1; i <= steps; ++i) {
    const double tau = static_cast<double>(i) / steps;
    const Vector3d p = robot.sensor_pose((1 - tau) * qa + tau * b).translation();
    arc += (p - previous).norm();
    previous = p;
  }
  return arc;
}

// A local rule's roadmap against brute force: of each node's candidates * k nearest under
// `ranking` (the rule's own metric without the filter), the k nearest local ones, then the free
// ones among those pairs, then bridges from the other candidates; and every non-bridge edge
// local by a dense sampling of its sensor arc. Returns the roadmap.
class LocalRuleTest : public RoadmapTest {
 protected:
  Roadmap check_local_rule(NeighbourMetric rule, NeighbourMetric ranking, std::size_t nodes_wanted,
                           std::size_t k, std::uint64_t seed, const LocalEdgeOptions& options) {
    RoadmapBuildOptions build_options;
    build_options.parameters.nodes = nodes_wanted;
    build_options.parameters.k = k;
    build_options.parameters.metric = rule;
    build_options.parameters.seed = seed;
    build_options.parameters.local = options;
    build_options.threads = 2;
    const auto result = build_roadmap(robot_, checker_, environment_, {}, build_options);
    const auto& roadmap = result.roadmap;
    const LocalEdgeOptions local = roadmap.parameters().local;
    EXPECT_EQ(roadmap.parameters().metric, rule);
    EXPECT_EQ(local, options);
    EXPECT_GT(roadmap.edges().size(), nodes_wanted);
    EXPECT_GT(result.stats.rejected_nonlocal, 0u) << "the rule should turn some candidates down";
    const auto& nodes = roadmap.nodes();
    auto free = [&](std::uint32_t a, std::uint32_t b) {
      return !checker_.check_motion(nodes[a].q, robot_.nearest_equivalent(nodes[a].q, nodes[b].q))
                  .collision;
    };
    std::set<std::pair<std::uint32_t, std::uint32_t>> brute, pool;
    for (std::uint32_t i = 0; i < nodes.size(); ++i) {
      std::vector<std::pair<double, std::uint32_t>> all;
      for (std::uint32_t j = 0; j < nodes.size(); ++j) {
        if (j != i) all.emplace_back(node_distance(robot_, ranking, 0.1, nodes[i], nodes[j]), j);
      }
      std::sort(all.begin(), all.end());
      std::size_t taken = 0;
      for (std::size_t n = 0; n < std::min(all.size(), k * local.candidates); ++n) {
        const std::uint32_t j = all[n].second;
        const VectorXd& qa = nodes[std::min(i, j)].q;
        const VectorXd qb = robot_.nearest_equivalent(qa, nodes[std::max(i, j)].q);
        if (taken < k && is_local_motion(robot_, local, qa, qb)) {
          ++taken;
          brute.emplace(std::min(i, j), std::max(i, j));
        } else {
          pool.emplace(std::min(i, j), std::max(i, j));
        }
      }
    }
    EXPECT_EQ(result.stats.candidate_edges, brute.size());
    std::set<std::pair<std::uint32_t, std::uint32_t>> expected;
    std::vector<std::uint32_t> part(nodes.size());
    std::iota(part.begin(), part.end(), 0u);
    auto find = [&](std::uint32_t x) {
      while (part[x] != x) x = part[x];
      return x;
    };
    for (const auto& [a, b] : brute) {
      if (free(a, b)) {
        expected.emplace(a, b);
        part[find(a)] = find(b);
      }
    }
    // Bridges, one at a time (Kruskal): shortest joint motion first, kept when it joins two
    // components and is free.
    std::vector<std::tuple<double, std::uint32_t, std::uint32_t>> order;
    for (const auto& [a, b] : pool) {
      if (!brute.count({a, b}))
        order.emplace_back(robot_.joint_distance(nodes[a].q, nodes[b].q), a, b);
    }
    std::sort(order.begin(), order.end());
    std::size_t bridges = 0;
    for (const auto& [length, a, b] : order) {
      if (find(a) == find(b) || !free(a, b)) continue;
      part[find(a)] = find(b);
      expected.emplace(a, b);
      ++bridges;
    }
    EXPECT_GT(bridges, 0u) << "the case should need bridges";
    EXPECT_EQ(result.stats.bridge_edges, bridges);
    std::set<std::pair<std::uint32_t, std::uint32_t>> got;
    for (const auto& e : roadmap.edges()) got.emplace(e.a, e.b);
    EXPECT_EQ(got, expected);
    std::size_t parts = 0;
    for (std::uint32_t i = 0; i < nodes.size(); ++i) parts += find(i) == i ? 1 : 0;
    EXPECT_EQ(roadmap.structure().components, parts);

    // Every edge but the bridges is local, by a sampling 100 times finer than the rule's.
    double ratio_sum = 0.0;
    for (const auto& e : roadmap.edges()) {
      if (!brute.count({e.a, e.b})) continue;
      const auto& a = roadmap.nodes()[e.a];
      const auto& b = roadmap.nodes()[e.b];
      const double chord = (b.X_WS.translation() - a.X_WS.translation()).norm();
      const double arc = fine_arc(robot_, a.q, b.q);
      // The rule's coarser sampling may see up to a fraction of a millimetre less arc.
      EXPECT_LE(arc, local.max_arc_ratio * chord + local.arc_slack + 5e-4) << e.a << "-" << e.b;
      EXPECT_LE(e.joint_length, local.max_joint_distance + 1e-12);
      if (chord > local.arc_slack) ratio_sum += arc / chord;
    }
    EXPECT_GT(ratio_sum, 0.0);
    return roadmap;
  }
};

double mean_edge_length(const Roadmap& roadmap) {
  double sum = 0.0;
  for (const auto& e : roadmap.edges()) sum += e.joint_length;
  return sum / static_cast<double>(roadmap.edges().size());
}

TEST_F(LocalRuleTest, LocalRuleEdgesAreLocalAndItsNeighboursMatchBruteForce) {
  const Roadmap roadmap =
      check_local_rule(NeighbourMetric::local, NeighbourMetric::task_space, 150, 6, 5, {});
  // The thesis's rule on the same nodes joins far longer motions.
  const auto task = build(150, 6, NeighbourMetric::task_space, 2, 5);
  EXPECT_LT(mean_edge_length(roadmap), mean_edge_length(task.roadmap));
}

TEST_F(LocalRuleTest, JointLocalRuleEdgesAreLocalAndItsNeighboursMatchBruteForce) {
  // This arm's joint-space neighbours hardly stray (arc / chord 1.013 on average, at most
  // 1.07): tight caps, so that the rule turns candidates down and needs bridges, and fewer
  // candidates, so that their limit matters too.
  LocalEdgeOptions options;
  options.candidates = 4;
  options.max_arc_ratio = 1.01;
  options.max_joint_distance = 1.5;
  options.arc_slack = 0.001;
  const Roadmap roadmap = check_local_rule(NeighbourMetric::joint_local,
                                           NeighbourMetric::joint_space, 150, 6, 5, options);
  // The joint rule on the same nodes: its sensor arcs stray further from the straight line on
  // average (the bridges, not local by design, may stray more than its edges).
  const auto joint = build(150, 6, NeighbourMetric::joint_space, 2, 5);
  ASSERT_EQ(joint.roadmap.nodes().size(), roadmap.nodes().size());
  for (std::size_t i = 0; i < roadmap.nodes().size(); ++i)
    EXPECT_EQ(joint.roadmap.nodes()[i].q, roadmap.nodes()[i].q);
  const EdgeQuality local = edge_quality(roadmap, robot_, 100000, 1);
  const EdgeQuality thesis = edge_quality(joint.roadmap, robot_, 100000, 1);
  EXPECT_LT(local.arc_ratio, thesis.arc_ratio);
}

TEST_F(RoadmapTest, LocalRuleIsIndependentOfThreadsAndRoundTripsAsVersion3) {
  test::TempDir dir;
  const auto [one, bytes] = built_and_round_tripped(NeighbourMetric::local, dir.file("local.slr"));
  EXPECT_EQ(bytes[8], 3);
  // Different local options make a different roadmap, and the file records them.
  RoadmapBuildOptions options;
  options.parameters.metric = NeighbourMetric::local;
  options.parameters.nodes = 120;
  options.parameters.k = 5;
  options.parameters.seed = 9;
  options.parameters.local.max_arc_ratio = 1.1;
  options.threads = 1;
  const auto tight = build_roadmap(robot_, checker_, environment_, {}, options);
  EXPECT_FALSE(tight.roadmap == one);
  EXPECT_NE(roadmap_digest(tight.roadmap), roadmap_digest(one));
  options.parameters.local.max_arc_ratio = 0.5;
  EXPECT_THROWS_MESSAGE((void)build_roadmap(robot_, checker_, environment_, {}, options),
                        InputError, "max_arc_ratio must be a number >= 1");
}

TEST_F(RoadmapTest, JointLocalRuleIsIndependentOfThreadsAndRoundTripsAsVersion4) {
  test::TempDir dir;
  const auto [one, bytes] =
      built_and_round_tripped(NeighbourMetric::joint_local, dir.file("joint-local.slr"));
  // Not the local rule's roadmap: the same filter over other candidates.
  const auto local = build(120, 5, NeighbourMetric::local, 1, 9);
  EXPECT_NE(roadmap_digest(one), roadmap_digest(local.roadmap));
  EXPECT_EQ(bytes[8], 4) << "version 4, which readers of version 3 refuse as newer";
  // A version-3 file claiming the joint-local rule is not one this writer makes.
  EXPECT_THROWS_MESSAGE(
      (void)load_roadmap(
          dir.write("v3.slr", rechecksummed(bytes, [](std::string& body) { body[8] = 3; }))),
      InputError, "v3.slr: corrupted roadmap file (metric 4)");
  EXPECT_EQ(parse_neighbour_metric("joint-local"), NeighbourMetric::joint_local);
  EXPECT_EQ(to_string(NeighbourMetric::joint_local), "joint-local");
  EXPECT_THROWS_MESSAGE((void)parse_neighbour_metric("joint_local"), InputError,
                        "expected local, joint-local, task, pose or joint");
}

// A query configuration joins a joint-local roadmap by local motions, nearest in joint space
// first; one that no local motion reaches still connects (by the joint rule's motions).
TEST_F(RoadmapTest, JointLocalRuleConnectsQueriesByLocalMotions) {
  const auto result = build(150, 6, NeighbourMetric::joint_local, 2, 5);
  const Roadmap& roadmap = result.roadmap;
  const LocalEdgeOptions& local = roadmap.parameters().local;
  const VectorXd q = Vector3d(0.4, -0.6, 0.3);
  ASSERT_FALSE(checker_.check(q).collision);
  const auto connections = connect_configuration(roadmap, robot_, checker_, q, 4);
  ASSERT_FALSE(connections.empty());
  double previous = 0.0;
  for (const auto& c : connections) {
    const VectorXd& b = roadmap.nodes()[c.node].q;
    EXPECT_TRUE(is_local_motion(robot_, local, q, robot_.nearest_equivalent(q, b)));
    const double chord =
        (roadmap.nodes()[c.node].X_WS.translation() - robot_.sensor_pose(q).translation()).norm();
    EXPECT_LE(fine_arc(robot_, q, b), local.max_arc_ratio * chord + local.arc_slack + 5e-4);
    EXPECT_GE(c.joint_length, previous) << "nearest in joint space first";
    previous = c.joint_length;
  }
}

// The thesis's joint rule (experiments 1-2) must stay byte for byte what it was before the
// joint-local rule was added: its joint-rule path is the one of 09f8e0d (the roadmaps that
// `sightline roadmap build --neighbours joint` of 09f8e0d and of the change write for the
// experiments' robots are byte-identical), this digest was taken when the rule was added, and
// the file is still version 2.
TEST_F(RoadmapTest, JointRuleRoadmapsAreUnchangedSinceTheJointLocalRuleWasAdded) {
  const auto plain = build(200, 8, NeighbourMetric::joint_space, 2, 3);
  EXPECT_EQ(roadmap_digest(plain.roadmap), 0x04ad51084d1dd386ULL);
  test::TempDir dir;
  save_roadmap(dir.file("joint.slr"), plain.roadmap);
  const std::string bytes = bytes_of(dir.file("joint.slr"));
  ASSERT_GT(bytes.size(), 12u);
  EXPECT_EQ(bytes[8], 2) << "a joint-rule roadmap is written as version 2";
}

TEST(SensorArcLength, MatchesAnArcOfKnownLength) {
  // A one-joint arm whose camera sits 0.5 m from the axis: a turn of 2 rad is an arc of 1 m.
  const auto robot = RobotModel::from_urdf_string(
      R"(<robot name="r"><link name="base"/><link name="arm"/>
      <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
      <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint></robot>)",
      "r.urdf", ".", [] {
        SensorMount m;
        m.sensor_link = "arm";
        m.X_LC.translation() = Vector3d(0.5, 0.0, 0.0);
        return m;
      }());
  const VectorXd a = VectorXd::Constant(1, -1.0), b = VectorXd::Constant(1, 1.0);
  EXPECT_NEAR(sensor_arc_length(robot, a, b, 1e-3), 1.0, 1e-6);
  const double chord = 2 * 0.5 * std::sin(1.0);
  EXPECT_NEAR(sensor_arc_length(robot, a, b, 10.0), chord, 1e-12);  // one step: the chord
  LocalEdgeOptions local;
  local.max_joint_distance = 3.0;
  local.arc_slack = 0.0;
  local.max_arc_ratio = 1.0 / chord + 1e-3;
  EXPECT_TRUE(is_local_motion(robot, local, a, b));
  local.max_arc_ratio = 1.0 / chord - 1e-3;
  EXPECT_FALSE(is_local_motion(robot, local, a, b));
  local.max_arc_ratio = 2.0;
  local.max_joint_distance = 1.9;
  EXPECT_FALSE(is_local_motion(robot, local, a, b));
  EXPECT_THROWS_MESSAGE((void)sensor_arc_length(robot, a, b, 0.0), InputError,
                        "max_step must be a positive number");
}

}  // namespace
}  // namespace sightline::planning
