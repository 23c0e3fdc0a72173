#include "sightline/planning/replanning.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <random>

#include "../support/expect_fields.hpp"
#include "../support/expect_throws.hpp"
#include "../support/robots.hpp"
#include "../support/temp_dir.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::planning {
namespace {

using Eigen::Vector3d;
using geometry::Occluder;

Occluder box(const std::string& id, const Vector3d& centre, const Vector3d& half) {
  return {id, geometry::make_box(centre - half, centre + half)};
}

std::vector<Occluder> with(std::vector<Occluder> occluders, const Occluder& o) {
  for (auto& x : occluders) {
    if (x.id == o.id) {
      x = o;
      return occluders;
    }
  }
  occluders.push_back(o);
  return occluders;
}

std::vector<Occluder> without(std::vector<Occluder> occluders, const std::string& id) {
  std::erase_if(occluders, [&](const Occluder& o) { return o.id == id; });
  return occluders;
}

// Equal visibility results (evaluation counts aside).
void expect_same(const MotionVisibility& a, const MotionVisibility& b, std::size_t edge) {
  SCOPED_TRACE("edge " + std::to_string(edge));
  using C = VisibilityCrossing;
  using S = LabelledSegment;
  test::expect_each(a.crossings, b.crossings, [](const C& s, const C& t) {
    test::expect_fields_eq(s, t, &C::tau, &C::kind, &C::p_W);
  });
  test::expect_each(a.segments, b.segments, [](const S& s, const S& t) {
    test::expect_fields_eq(s, t, &S::label, &S::tau_begin, &S::arc_length);
  });
  using M = MotionVisibility;
  test::expect_fields_eq(a, b, &M::w_occ, &M::w_dist, &M::weight, &M::longest_loss);
}

bool same_result(const MotionVisibility& a, const MotionVisibility& b) {
  return a.w_occ == b.w_occ && a.crossings.size() == b.crossings.size() &&
         a.segments.size() == b.segments.size();
}

class ReplanningTest : public ::testing::Test {
 protected:
  ReplanningTest()
      // A 5 cm ball around the camera, so obstacles can block it.
      : robot_(test::gantry_robot(
            {.xy_range = 2.0, .z_lower = -0.5, .z_upper = 0.8, .camera_ball = 0.05})),
        occluders_{box("a", {-0.8, 0.0, 1.2}, {0.2, 0.2, 0.05}),
                   box("b", {0.8, 0.5, 1.2}, {0.2, 0.2, 0.05}),
                   box("c", {0.0, -0.9, 1.3}, {0.3, 0.1, 0.05})} {
    const CollisionChecker free(robot_, {}, {});
    RoadmapBuildOptions options;
    options.parameters.nodes = 70;
    options.parameters.k = 5;
    options.parameters.metric = NeighbourMetric::joint_space;
    options.parameters.seed = 7;
    roadmap_ = build_roadmap(robot_, free, {}, {}, options).roadmap;
    const geometry::OcclusionBoundary boundary(occluders_, {target_}, {});
    weights_ = {roadmap_digest(roadmap_),
                target_,
                {},
                occluders_,
                weigh_edges(roadmap_, robot_, {&boundary, nullptr, 0, target_}, {})};
  }

  const Vector3d target_{0.0, 0.0, 2.2};
  RobotModel robot_;
  std::vector<Occluder> occluders_;
  Roadmap roadmap_;
  EdgeWeights weights_;
};

TEST_F(ReplanningTest, ComparesOccludersById) {
  auto after = with(without(occluders_, "b"), box("d", {0, 0, 1}, {0.1, 0.1, 0.1}));
  after = with(after, box("a", {-0.7, 0.0, 1.2}, {0.2, 0.2, 0.05}));
  const auto c = compare_occluders(occluders_, after);
  EXPECT_EQ(c.added, std::vector<std::string>{"d"});
  EXPECT_EQ(c.moved, std::vector<std::string>{"a"});
  EXPECT_EQ(c.removed, std::vector<std::string>{"b"});
  EXPECT_EQ(c.unchanged, std::vector<std::string>{"c"});
  EXPECT_TRUE(compare_occluders(occluders_, occluders_).empty());
  const auto changed = changed_occluders(occluders_, after, c);
  ASSERT_EQ(changed.size(), 4u);  // before:b, before:a, after:d, after:a
  EXPECT_EQ(changed[0].id, "before:b");
  EXPECT_EQ(changed[3].id, "after:a");
}

TEST_F(ReplanningTest, BoundaryUpdateRebuildsOnlyChangedOccluders) {
  geometry::OcclusionBoundary boundary(occluders_, {target_}, {});
  const auto after = with(without(occluders_, "b"), box("c", {0.1, -0.9, 1.3}, {0.3, 0.1, 0.05}));
  const std::size_t built = apply_changes(boundary, compare_occluders(occluders_, after), after);
  EXPECT_EQ(built, 1u);  // the moved box's one front component
  const geometry::OcclusionBoundary fresh(after, {target_}, {});
  EXPECT_EQ(boundary.stats().components, fresh.stats().components);
  EXPECT_EQ(boundary.stats().triangles, fresh.stats().triangles);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int i = 0; i < 2000; ++i) {
    const Vector3d p(u(rng), u(rng), 0.5 * u(rng));
    ASSERT_EQ(boundary.visible(p, 0), fresh.visible(p, 0)) << p.transpose();
    ASSERT_DOUBLE_EQ(boundary.distance(p, 0), fresh.distance(p, 0));
  }
}

// The incremental update equals weighing the changed scene from scratch, on several changes,
// and does real work both ways: some edges reused, some re-weighed, some results changed.
TEST_F(ReplanningTest, IncrementalUpdateEqualsFullRecomputation) {
  struct Change {
    std::string name;
    std::vector<Occluder> after;
    std::vector<Occluder> new_obstacles;
  };
  const Occluder post = box("post", {0.0, 0.6, 0.2}, {0.15, 0.15, 0.6});
  const std::vector<Change> changes{
      {"move a", with(occluders_, box("a", {-0.5, 0.1, 1.2}, {0.2, 0.2, 0.05})), {}},
      {"remove b", without(occluders_, "b"), {}},
      {"add d", with(occluders_, box("d", {0.3, 0.3, 1.5}, {0.15, 0.15, 0.05})), {}},
      {"move a and c, add an obstacle",
       with(with(occluders_, box("a", {-0.8, 0.3, 1.2}, {0.2, 0.2, 0.05})),
            box("c", {0.2, -0.9, 1.3}, {0.3, 0.1, 0.05})),
       {post}},
  };
  for (const auto& change : changes) {
    SCOPED_TRACE(change.name);
    geometry::OcclusionBoundary boundary(occluders_, {target_}, {});
    apply_changes(boundary, compare_occluders(occluders_, change.after), change.after);
    std::unique_ptr<CollisionChecker> obstacles;
    if (!change.new_obstacles.empty()) {
      Environment environment;
      environment.meshes = change.new_obstacles;
      CollisionChecker::Options options;
      options.self_collision = false;
      obstacles = std::make_unique<CollisionChecker>(robot_, environment, options);
    }
    const auto update = update_for_scene_change(roadmap_, weights_, robot_, change.after, boundary,
                                                obstacles.get(), {});
    const auto& s = update.stats;
    EXPECT_GT(s.edges_reused, 0u);
    EXPECT_GT(s.edges_reweighed, 0u);
    EXPECT_EQ(s.edges_reused + s.edges_reweighed + s.edges_invalidated, roadmap_.edges().size());
    if (obstacles) {
      EXPECT_GT(s.edges_invalidated, 0u);
      for (const auto& e : update.roadmap.edges()) {
        const auto& qa = update.roadmap.nodes()[e.a].q;
        EXPECT_FALSE(obstacles->check_motion(qa, update.roadmap.nodes()[e.b].q).collision);
      }
    } else {
      EXPECT_EQ(s.edges_invalidated, 0u);
    }
    EXPECT_EQ(update.weights.roadmap_digest, roadmap_digest(update.roadmap));

    const geometry::OcclusionBoundary fresh(change.after, {target_}, {});
    const auto full = weigh_edges(update.roadmap, robot_, {&fresh, nullptr, 0, target_}, {});
    ASSERT_EQ(full.size(), update.weights.edges.size());
    std::size_t differ = 0;
    for (std::size_t e = 0; e < full.size(); ++e) {
      expect_same(update.weights.edges[e], full[e], e);
      if (!same_result(weights_.edges[update.kept[e]], full[e])) ++differ;
    }
    EXPECT_GT(differ, 0u);
    EXPECT_TRUE(weights_match(update.weights, update.roadmap, change.after, target_, {}));
  }
}

// replan_after_change against the sequence of calls it replaces (the replan command's old
// code, the changed obstacles picked by their "after:" id), on random scene changes: occluders
// moved, removed and added, obstacles added to the scene and named as changed.
TEST_F(ReplanningTest, ReplanAfterChangeEqualsTheStepsItReplaces) {
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> coin(0, 1);
  const auto random_box = [&](const std::string& id, double z) {
    return box(id, {u(rng), u(rng), z}, {0.1 + 0.1 * std::abs(u(rng)), 0.1, 0.1});
  };
  std::size_t invalidated = 0, reweighed = 0, rebuilt = 0;
  for (int i = 0; i < 10; ++i) {
    SCOPED_TRACE("case " + std::to_string(i));
    std::vector<Occluder> after = occluders_;
    if (coin(rng)) after = with(after, random_box("a", 1.2));
    if (coin(rng)) after = without(after, "b");
    if (coin(rng)) after = with(after, random_box("d", 1.4));
    Environment now;
    if (coin(rng)) now.meshes.push_back(box("post", {u(rng), u(rng), 0.2}, {0.1, 0.1, 0.6}));
    std::vector<Occluder> named;
    if (coin(rng)) named.push_back(box("crate", {u(rng), u(rng), 0.0}, {0.2, 0.2, 0.2}));
    if (i == 0) after = with(after, random_box("c", 1.3));  // at least one change of each kind
    if (i == 1) now.meshes.push_back(box("post", {0.3, 0.3, 0.2}, {0.1, 0.1, 0.6}));

    // The steps, one by one.
    geometry::OcclusionBoundary boundary(weights_.occluders, {weights_.target_W}, {});
    const OccluderChanges changes = compare_occluders(weights_.occluders, after);
    const std::size_t built = apply_changes(boundary, changes, after);
    Environment changed = unchecked_obstacles(roadmap_, now);
    for (const auto& o : changed_occluders(weights_.occluders, after, changes)) {
      if (o.id.rfind("after:", 0) == 0) changed.meshes.push_back(o);
    }
    for (const auto& o : named) changed.meshes.push_back(o);
    std::unique_ptr<CollisionChecker> obstacles;
    if (!changed.meshes.empty()) {
      CollisionChecker::Options options;
      options.self_collision = false;
      obstacles = std::make_unique<CollisionChecker>(robot_, changed, options);
    }
    SceneUpdate expected =
        update_for_scene_change(roadmap_, weights_, robot_, after, boundary, obstacles.get(), {});
    expected.roadmap = rechecked(expected.roadmap, now, changed);
    check_scene(expected.roadmap, robot_, now, SceneMatch::same, "r");
    expected.weights.roadmap_digest = roadmap_digest(expected.roadmap);

    const ReplanResult r = replan_after_change(roadmap_, weights_, robot_, now, after, named, {});
    EXPECT_EQ(r.changes.added, changes.added);
    EXPECT_EQ(r.changes.moved, changes.moved);
    EXPECT_EQ(r.changes.removed, changes.removed);
    EXPECT_EQ(r.changes.unchanged, changes.unchanged);
    EXPECT_EQ(r.components_rebuilt, built);
    EXPECT_EQ(r.boundary.components().size(), boundary.components().size());
    EXPECT_TRUE(r.update.roadmap == expected.roadmap);
    EXPECT_EQ(r.update.kept, expected.kept);
    EXPECT_EQ(r.update.weights.roadmap_digest, expected.weights.roadmap_digest);
    EXPECT_EQ(r.update.weights.target_W, expected.weights.target_W);
    ASSERT_EQ(r.update.weights.occluders.size(), expected.weights.occluders.size());
    ASSERT_EQ(r.update.weights.edges.size(), expected.weights.edges.size());
    for (std::size_t e = 0; e < expected.weights.edges.size(); ++e) {
      expect_same(r.update.weights.edges[e], expected.weights.edges[e], e);
      EXPECT_EQ(r.update.weights.edges[e].distance_evaluations,
                expected.weights.edges[e].distance_evaluations);
    }
    const auto& s = r.update.stats;
    EXPECT_EQ(s.edges_before, expected.stats.edges_before);
    EXPECT_EQ(s.edges_invalidated, expected.stats.edges_invalidated);
    EXPECT_EQ(s.nodes_isolated, expected.stats.nodes_isolated);
    EXPECT_EQ(s.edges_reweighed, expected.stats.edges_reweighed);
    EXPECT_EQ(s.edges_reused, expected.stats.edges_reused);
    for (int k = 0; k < 200; ++k) {
      const Vector3d p(2 * u(rng), 2 * u(rng), u(rng));
      ASSERT_EQ(r.boundary.visible(p, 0), boundary.visible(p, 0)) << p.transpose();
      ASSERT_EQ(r.boundary.distance(p, 0), boundary.distance(p, 0)) << p.transpose();
    }
    EXPECT_NO_THROW(check_scene(r.update.roadmap, robot_, now, SceneMatch::same, "r"));
    invalidated += s.edges_invalidated;
    reweighed += s.edges_reweighed;
    rebuilt += built;
  }
  // The cases did real work of every kind.
  EXPECT_GT(invalidated, 0u);
  EXPECT_GT(reweighed, 0u);
  EXPECT_GT(rebuilt, 0u);
}

TEST_F(ReplanningTest, ChangedOccludersNowAreTheAfterSideOfTheChange) {
  auto after = with(without(occluders_, "b"), box("d", {0, 0, 1}, {0.1, 0.1, 0.1}));
  after = with(after, box("a", {-0.7, 0.0, 1.2}, {0.2, 0.2, 0.05}));
  const auto c = compare_occluders(occluders_, after);
  const auto now = changed_occluders_now(after, c);
  const auto both = changed_occluders(occluders_, after, c);
  ASSERT_EQ(now.size(), 2u);
  ASSERT_EQ(both.size(), 4u);
  for (std::size_t i = 0; i < now.size(); ++i) {
    EXPECT_EQ(now[i].id, both[2 + i].id);
    EXPECT_EQ(now[i].mesh.vertices, both[2 + i].mesh.vertices);
  }
  EXPECT_EQ(now[0].id, "after:d");
  EXPECT_EQ(now[1].id, "after:a");
}

TEST_F(ReplanningTest, RefusesWeightsOfAnotherRoadmapOrOptions) {
  const geometry::OcclusionBoundary boundary(occluders_, {target_}, {});
  const auto other = without_edges(roadmap_, std::vector<bool>(roadmap_.edges().size(), false));
  auto shrunk = roadmap_;
  std::vector<bool> remove(roadmap_.edges().size(), false);
  remove[0] = true;
  shrunk = without_edges(roadmap_, remove);
  EXPECT_EQ(roadmap_digest(other), roadmap_digest(roadmap_));
  EXPECT_THROWS_MESSAGE(
      (void)update_for_scene_change(shrunk, weights_, robot_, occluders_, boundary, nullptr, {}),
      InputError, "another roadmap");
  WeighOptions eps;
  eps.motion.epsilon = 0.02;
  EXPECT_THROWS_MESSAGE(
      (void)update_for_scene_change(roadmap_, weights_, robot_, occluders_, boundary, nullptr, eps),
      InputError, "other visibility options");
}

TEST_F(ReplanningTest, WeightsFileRoundTripAndCorruption) {
  test::TempDir dir;
  const auto path = dir.path() / "r.weights";
  save_edge_weights(path, weights_);
  const auto back = load_edge_weights(path);
  EXPECT_TRUE(weights_match(back, roadmap_, occluders_, target_, {}));
  ASSERT_EQ(back.edges.size(), weights_.edges.size());
  for (std::size_t e = 0; e < back.edges.size(); ++e) {
    expect_same(back.edges[e], weights_.edges[e], e);
    EXPECT_EQ(back.edges[e].distance_evaluations, weights_.edges[e].distance_evaluations);
  }
  EXPECT_FALSE(weights_match(back, roadmap_, without(occluders_, "a"), target_, {}));
  EXPECT_FALSE(weights_match(back, roadmap_, occluders_, target_ + Vector3d(0, 0, 0.01), {}));
  EXPECT_FALSE(weights_match(back, roadmap_, occluders_, target_, {.lambda = 0.5}));

  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& data) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << data;
  };
  std::string flipped = bytes;
  flipped[bytes.size() / 2] = static_cast<char>(flipped[bytes.size() / 2] ^ 0x10);
  write(flipped);
  EXPECT_THROWS_MESSAGE((void)load_edge_weights(path), InputError, "checksum");
  write(bytes.substr(0, bytes.size() / 3));
  EXPECT_THROWS_MESSAGE((void)load_edge_weights(path), InputError, "r.weights");
  write("SLROADMP");
  EXPECT_THROWS_MESSAGE((void)load_edge_weights(path), InputError,
                        "not a sightline edge weights file");
  EXPECT_THROWS_MESSAGE((void)load_edge_weights(dir.path() / "none.weights"), FileError,
                        "no such file");
}

}  // namespace
}  // namespace sightline::planning
