// Batch PRM construction, connection of query configurations, and the roadmap file format.

#include "sightline/planning/roadmap.hpp"

#include <octomap/OcTree.h>
#include <ompl/datastructures/NearestNeighborsGNATNoThreadSafety.h>
#include <ompl/util/RandomNumbers.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "binary_io.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::planning {
namespace {

using detail::Hasher;
using detail::Reader;
using detail::Writer;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The k-nearest-neighbour structure over node indices under the roadmap metric.
class NodeIndex {
 public:
  NodeIndex(const RobotModel& robot, const RoadmapParameters& p,
            const std::vector<RoadmapNode>& nodes)
      : nodes_(nodes) {
    index_.setDistanceFunction([&robot, p, this](const std::uint32_t& a, const std::uint32_t& b) {
      return node_distance(robot, p.metric, p.orientation_weight, node(a), node(b));
    });
  }
  void add_all() {
    std::vector<std::uint32_t> all(nodes_.size());
    std::iota(all.begin(), all.end(), 0u);
    index_.add(all);
  }
  // The k nearest nodes to `query` (not itself), nearest first, ties by index.
  std::vector<std::uint32_t> nearest(const RoadmapNode& query, std::uint32_t self, std::size_t k,
                                     const std::function<double(std::uint32_t)>& distance) {
    query_ = &query;
    std::vector<std::uint32_t> found;
    index_.nearestK(kQuery, k + 1, found);
    std::vector<std::pair<double, std::uint32_t>> ranked;
    for (std::uint32_t j : found) {
      if (j != self) ranked.emplace_back(distance(j), j);
    }
    std::sort(ranked.begin(), ranked.end());
    if (ranked.size() > k) ranked.resize(k);
    std::vector<std::uint32_t> out;
    for (const auto& [d, j] : ranked) out.push_back(j);
    return out;
  }

 private:
  static constexpr std::uint32_t kQuery = 0xffffffffu;  // stands for query_ in distance calls
  const RoadmapNode& node(std::uint32_t i) const { return i == kQuery ? *query_ : nodes_[i]; }

  const std::vector<RoadmapNode>& nodes_;
  const RoadmapNode* query_ = nullptr;
  ompl::NearestNeighborsGNATNoThreadSafety<std::uint32_t> index_;
};

constexpr char kMagic[8] = {'S', 'L', 'R', 'O', 'A', 'D', 'M', 'P'};
// Version 2 records the robot and each obstacle checked against (RoadmapProvenance); version 1
// held one fingerprint of all of it, which cannot tell which obstacle changed. Version 3 adds
// the LocalEdgeOptions after the screen; it is written only for NeighbourMetric::local, so the
// other rules' files stay what they were. Version 4 is version 3's layout for joint_local, so
// that readers of version 3 refuse it as newer instead of misreading its metric.
constexpr std::uint32_t kVersion = 4;
constexpr std::uint32_t kVersionLocal = 3;
constexpr std::uint32_t kVersionWithoutLocal = 2;
constexpr std::uint32_t kOldestVersion = 1;
constexpr std::uint32_t kMaxDof = 1024;  // a sanity bound on the joints of a stored roadmap
constexpr double kPoseTolerance = 1e-6;  // [m or 1] stored sensor pose vs forward kinematics

std::uint64_t mesh_digest(const geometry::TriangleMesh& mesh) {
  Hasher h;
  h.pod(mesh.vertices.size());
  for (const auto& v : mesh.vertices) h.bytes(v.data(), sizeof(double) * 3);
  h.pod(mesh.triangles.size());
  for (const auto& t : mesh.triangles) h.bytes(t.data(), sizeof(std::uint32_t) * 3);
  return h.value();
}

std::uint64_t octree_digest(const Environment& environment) {
  // The leaves, not writeBinary: OctoMap's writer prints to stderr, and library code is quiet.
  Hasher h;
  const octomap::OcTree& tree = *environment.octree;
  h.pod(tree.getResolution());
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey key = it.getKey();
    h.pod(key[0]);
    h.pod(key[1]);
    h.pod(key[2]);
    h.pod(it.getDepth());
    h.pod(it->getLogOdds());
  }
  h.pod(environment.unknown);
  if (environment.unknown == Environment::Unknown::occupied) {
    h.bytes(environment.unknown_region.min().data(), sizeof(double) * 3);
    h.bytes(environment.unknown_region.max().data(), sizeof(double) * 3);
  }
  return h.value();
}

constexpr const char* kOctreeId = "octree";

bool recorded(const RoadmapProvenance& p, std::uint64_t digest) {
  return std::any_of(p.obstacles.begin(), p.obstacles.end(),
                     [digest](const ObstacleDigest& o) { return o.digest == digest; });
}

}  // namespace

NeighbourMetric parse_neighbour_metric(std::string_view text) {
  if (const auto metric = enum_value<NeighbourMetric>(text)) return *metric;
  throw InputError("neighbour metric '" + std::string(text) +
                   "': expected local, joint-local, task, pose or joint");
}

NodeScreen target_in_view(const RobotModel& robot, const Eigen::Vector3d& target_W) {
  return [frustum = geometry::CameraFrustum(robot.mount().field_of_view), target_W](
             const Eigen::VectorXd&, const Eigen::Isometry3d& X_WS) {
    return frustum.contains(X_WS.inverse() * target_W);
  };
}

NodeScreen target_seen(const RobotModel& robot, const geometry::OcclusionBoundary& boundary,
                       std::size_t target) {
  const Eigen::Vector3d target_W = boundary.targets().at(target);
  return [in_view = target_in_view(robot, target_W), &boundary, target](
             const Eigen::VectorXd& q, const Eigen::Isometry3d& X_WS) {
    return in_view(q, X_WS) && boundary.visible(X_WS.translation(), target);
  };
}

ScreenKind parse_screen_kind(std::string_view text) {
  if (const auto kind = enum_value<ScreenKind>(text)) return *kind;
  throw InputError("node screen '" + std::string(text) + "': expected fov, visible or none");
}

NodeScreen node_screen(ScreenKind kind, const RobotModel& robot,
                       const std::vector<geometry::Occluder>& occluders,
                       const Eigen::Vector3d& target_W,
                       const geometry::OcclusionBoundary::Options& boundary) {
  switch (kind) {
    case ScreenKind::none:
      return {};
    case ScreenKind::field_of_view:
      return target_in_view(robot, target_W);
    case ScreenKind::visible: {
      // Shared, not unique: a NodeScreen is a copyable std::function, and its copies all use
      // this one boundary.
      auto seen_from = std::make_shared<const geometry::OcclusionBoundary>(
          occluders, std::vector<Eigen::Vector3d>{target_W}, boundary);
      return [seen = target_seen(robot, *seen_from, 0), seen_from](
                 const Eigen::VectorXd& q, const Eigen::Isometry3d& X_WS) { return seen(q, X_WS); };
    }
  }
  throw InputError("node screen: unknown kind");
}

double node_distance(const RobotModel& robot, NeighbourMetric metric, double orientation_weight,
                     const RoadmapNode& a, const RoadmapNode& b) {
  switch (metric) {
    case NeighbourMetric::task_space:
    case NeighbourMetric::local:
      return (a.X_WS.translation() - b.X_WS.translation()).norm();
    case NeighbourMetric::sensor_pose: {
      const double angle = Eigen::AngleAxisd(a.X_WS.linear().transpose() * b.X_WS.linear()).angle();
      return (a.X_WS.translation() - b.X_WS.translation()).norm() +
             orientation_weight * std::abs(angle);
    }
    case NeighbourMetric::joint_space:
    case NeighbourMetric::joint_local:
      return robot.joint_distance(a.q, b.q);
  }
  return 0.0;
}

double sensor_arc_length(const RobotModel& robot, const Eigen::Ref<const Eigen::VectorXd>& qa,
                         const Eigen::Ref<const Eigen::VectorXd>& qb, double max_step) {
  if (!(max_step > 0.0) || !std::isfinite(max_step))
    throw InputError("sensor arc length: max_step must be a positive number");
  const double largest = (qb - qa).cwiseAbs().maxCoeff();
  const auto steps = std::max<long>(1, static_cast<long>(std::ceil(largest / max_step)));
  double arc = 0.0;
  Eigen::Vector3d previous = robot.sensor_pose(qa).translation();
  Eigen::VectorXd q(qa.size());
  for (long i = 1; i <= steps; ++i) {
    const double tau = static_cast<double>(i) / static_cast<double>(steps);
    q = (1.0 - tau) * qa + tau * qb;
    const Eigen::Vector3d p = robot.sensor_pose(q).translation();
    arc += (p - previous).norm();
    previous = p;
  }
  return arc;
}

EdgeQuality edge_quality(const Roadmap& roadmap, const RobotModel& robot, std::size_t max_edges,
                         std::size_t threads) {
  constexpr double kShortChord = 1e-3;  // [m] below it a ratio says nothing
  const std::size_t total = roadmap.edges().size();
  const std::size_t count = std::min(total, max_edges);
  std::vector<double> length(count), arc(count), chord(count);
  const int workers =
      threads == 0 ? tbb::this_task_arena::max_concurrency() : static_cast<int>(threads);
  tbb::task_arena arena(workers);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 8), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const auto& e = roadmap.edges()[i * total / count];
        const auto& a = roadmap.nodes()[e.a];
        const auto& b = roadmap.nodes()[e.b];
        length[i] = robot.joint_distance(a.q, b.q);
        arc[i] = sensor_arc_length(robot, a.q, robot.nearest_equivalent(a.q, b.q), 0.01);
        chord[i] = (b.X_WS.translation() - a.X_WS.translation()).norm();
      }
    });
  });
  EdgeQuality q;
  q.measured = count;
  std::size_t ratios = 0;
  for (std::size_t i = 0; i < count; ++i) {
    q.joint_length += length[i];
    q.sensor_arc += arc[i];
    q.sensor_chord += chord[i];
    if (chord[i] < kShortChord) {
      ++q.short_chords;
      continue;
    }
    ++ratios;
    q.arc_ratio += arc[i] / chord[i];
    q.max_arc_ratio = std::max(q.max_arc_ratio, arc[i] / chord[i]);
  }
  if (count > 0) {
    const auto n = static_cast<double>(count);
    q.joint_length /= n;
    q.sensor_arc /= n;
    q.sensor_chord /= n;
  }
  if (ratios > 0) q.arc_ratio /= static_cast<double>(ratios);
  return q;
}

bool is_local_motion(const RobotModel& robot, const LocalEdgeOptions& options,
                     const Eigen::Ref<const Eigen::VectorXd>& qa,
                     const Eigen::Ref<const Eigen::VectorXd>& qb) {
  // The joint cap first: it is cheap and rejects most of the thesis's branch-switching pairs.
  if (!((qb - qa).norm() <= options.max_joint_distance)) return false;
  const double chord =
      (robot.sensor_pose(qb).translation() - robot.sensor_pose(qa).translation()).norm();
  // Steps of 0.02 rad keep the sampled arc within a fraction of a millimetre of the true one
  // for arms of about a metre's reach (the chord error per step is quadratic in the step).
  return sensor_arc_length(robot, qa, qb, 0.02) <=
         options.max_arc_ratio * chord + options.arc_slack;
}

namespace {

// Union-find over node indices (path halving), for components and the local rule's bridges.
class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), 0u);
  }
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  // Whether a and b were apart (and now are joined).
  bool join(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    parent_[a] = b;
    return true;
  }

 private:
  std::vector<std::uint32_t> parent_;
};

}  // namespace

Roadmap::Roadmap(RoadmapParameters parameters, RoadmapProvenance provenance,
                 std::vector<RoadmapNode> nodes, std::vector<RoadmapEdge> edges)
    : parameters_(std::move(parameters)),
      provenance_(std::move(provenance)),
      nodes_(std::move(nodes)),
      edges_(std::move(edges)) {
  adjacency_.assign(nodes_.size(), {});
  for (std::size_t e = 0; e < edges_.size(); ++e) {
    adjacency_[edges_[e].a].push_back(static_cast<std::uint32_t>(e));
    adjacency_[edges_[e].b].push_back(static_cast<std::uint32_t>(e));
  }
}

std::uint64_t Roadmap::fingerprint() const {
  Hasher h;
  h.pod(provenance_.robot);
  for (const auto& o : provenance_.obstacles) {
    h.text(o.id);
    h.pod(o.digest);
  }
  return h.value();
}

std::vector<std::vector<std::uint32_t>> Roadmap::components() const {
  DisjointSets sets(nodes_.size());
  for (const auto& e : edges_) sets.join(e.a, e.b);
  constexpr auto kNone = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> part_of_root(nodes_.size(), kNone);
  std::vector<std::vector<std::uint32_t>> parts;
  for (std::uint32_t i = 0; i < nodes_.size(); ++i) {
    std::size_t& part = part_of_root[sets.find(i)];
    if (part == kNone) {
      part = parts.size();
      parts.emplace_back();
    }
    parts[part].push_back(i);
  }
  return parts;
}

RoadmapStats Roadmap::structure() const {
  RoadmapStats s;
  s.nodes = nodes_.size();
  s.edges = edges_.size();
  const auto parts = components();
  s.components = parts.size();
  for (const auto& part : parts) s.largest_component = std::max(s.largest_component, part.size());
  if (nodes_.empty()) return s;
  s.min_degree = std::numeric_limits<std::size_t>::max();
  for (const auto& a : adjacency_) {
    s.min_degree = std::min(s.min_degree, a.size());
    s.max_degree = std::max(s.max_degree, a.size());
  }
  s.degree_histogram.assign(s.max_degree + 1, 0);
  for (const auto& a : adjacency_) ++s.degree_histogram[a.size()];
  s.mean_degree = 2.0 * static_cast<double>(edges_.size()) / static_cast<double>(nodes_.size());
  return s;
}

bool operator==(const Roadmap& a, const Roadmap& b) {
  const auto& pa = a.parameters_;
  const auto& pb = b.parameters_;
  if (pa.nodes != pb.nodes || pa.k != pb.k || pa.metric != pb.metric ||
      pa.orientation_weight != pb.orientation_weight || pa.seed != pb.seed ||
      pa.screen != pb.screen || a.provenance_ != b.provenance_ ||
      a.nodes_.size() != b.nodes_.size() || a.edges_.size() != b.edges_.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.nodes_.size(); ++i) {
    if (a.nodes_[i].q != b.nodes_[i].q || !(a.nodes_[i].X_WS.matrix() == b.nodes_[i].X_WS.matrix()))
      return false;
  }
  for (std::size_t e = 0; e < a.edges_.size(); ++e) {
    if (a.edges_[e].a != b.edges_[e].a || a.edges_[e].b != b.edges_[e].b ||
        a.edges_[e].joint_length != b.edges_[e].joint_length) {
      return false;
    }
  }
  return true;
}

std::uint64_t robot_fingerprint(const RobotModel& robot) {
  Hasher h;
  h.text(robot.name());
  for (const auto& j : robot.joints()) {
    h.text(j.name);
    h.pod(j.type);
    h.pod(j.lower);
    h.pod(j.upper);
  }
  for (const auto& l : robot.links()) {
    h.text(l.name);
    h.pod(l.parent);
    h.isometry(l.X_PJ);
    h.pod(l.motion);
    h.bytes(l.axis_J.data(), sizeof(double) * 3);
    h.pod(l.dof);
    h.pod(l.multiplier);
    h.pod(l.offset);
    for (const auto& c : l.collision) {
      h.pod(c.kind);
      h.isometry(c.X_LG);
      h.bytes(c.size.data(), sizeof(double) * 3);
      h.bytes(c.mesh_scale.data(), sizeof(double) * 3);
      if (c.kind == CollisionShape::Kind::mesh) {
        std::ifstream in(c.mesh_file, std::ios::binary);
        const std::string content((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
        h.text(content);
      }
    }
  }
  const auto& m = robot.mount();
  h.text(m.base_link);
  h.text(m.sensor_link);
  h.isometry(m.X_LC);
  h.pod(m.field_of_view.horizontal_fov);
  h.pod(m.field_of_view.vertical_fov);
  h.pod(m.field_of_view.near);
  h.pod(m.field_of_view.far);
  const std::uint64_t value = h.value();
  return value == 0 ? 1 : value;  // 0 means "not recorded"
}

std::vector<ObstacleDigest> obstacle_digests(const Environment& environment) {
  std::vector<ObstacleDigest> out;
  out.reserve(environment.meshes.size() + 1);
  for (const auto& mesh : environment.meshes) out.push_back({mesh.id, mesh_digest(mesh.mesh)});
  if (environment.octree) out.push_back({kOctreeId, octree_digest(environment)});
  return out;
}

RoadmapProvenance roadmap_provenance(const RobotModel& robot, const Environment& environment) {
  return {robot_fingerprint(robot), obstacle_digests(environment)};
}

std::uint64_t roadmap_fingerprint(const RobotModel& robot, const Environment& environment) {
  return Roadmap({}, roadmap_provenance(robot, environment), {}, {}).fingerprint();
}

Environment unchecked_obstacles(const Roadmap& roadmap, const Environment& environment) {
  Environment out;
  for (const auto& mesh : environment.meshes) {
    if (!recorded(roadmap.provenance(), mesh_digest(mesh.mesh))) out.meshes.push_back(mesh);
  }
  if (environment.octree && !recorded(roadmap.provenance(), octree_digest(environment))) {
    out.octree = environment.octree;
    out.unknown = environment.unknown;
    out.unknown_region = environment.unknown_region;
  }
  return out;
}

void check_robot(const Roadmap& roadmap, const RobotModel& robot, const std::string& source) {
  if (roadmap.provenance().robot == 0) {
    throw InputError(
        source +
        ": roadmap file of an older format, which does not record what each obstacle was "
        "checked against; rebuild it (sightline roadmap build)");
  }
  if (roadmap.provenance().robot != robot_fingerprint(robot)) {
    throw InputError(
        source +
        ": roadmap was built for another robot, mount or scene (the robot or mount differs)");
  }
  const std::string prefix = source + ": roadmap built for another robot, mount or scene: ";
  for (std::size_t i = 0; i < roadmap.nodes().size(); ++i) {
    const auto& n = roadmap.nodes()[i];
    const std::string what = source + ": node " + std::to_string(i);
    if (static_cast<std::size_t>(n.q.size()) != robot.dof()) {
      throw InputError(prefix + "nodes have " + std::to_string(n.q.size()) + " joints, the robot " +
                       std::to_string(robot.dof()));
    }
    robot.check_configuration(n.q, what);
    const Eigen::Isometry3d X_WS = robot.sensor_pose(n.q);
    if (!((X_WS.matrix() - n.X_WS.matrix()).cwiseAbs().maxCoeff() <= kPoseTolerance)) {
      throw InputError(
          what +
          ": the stored sensor pose is not the robot's at its joint values (corrupted file)");
    }
  }
  for (std::size_t e = 0; e < roadmap.edges().size(); ++e) {
    const auto& edge = roadmap.edges()[e];
    const double length =
        robot.joint_distance(roadmap.nodes()[edge.a].q, roadmap.nodes()[edge.b].q);
    if (!(std::abs(edge.joint_length - length) <= 1e-9 * (1.0 + length))) {
      throw InputError(source + ": edge " + std::to_string(e) + ": stored length " +
                       std::to_string(edge.joint_length) +
                       " is not the joint distance of its nodes (" + std::to_string(length) +
                       "; corrupted file)");
    }
  }
}

void check_scene(const Roadmap& roadmap, const RobotModel& robot, const Environment& environment,
                 SceneMatch match, const std::string& source) {
  check_robot(roadmap, robot, source);
  const std::string prefix = source + ": roadmap was built for another robot, mount or scene: ";
  const auto now = obstacle_digests(environment);
  for (const auto& o : now) {
    if (!recorded(roadmap.provenance(), o.digest)) {
      throw InputError(prefix + "obstacle '" + o.id +
                       "' is not one it was checked against (added or changed since; " +
                       "replan with it in --env, or rebuild)");
    }
  }
  if (match == SceneMatch::obstacles_may_be_gone) return;
  for (const auto& o : roadmap.provenance().obstacles) {
    const bool present = std::any_of(now.begin(), now.end(),
                                     [&](const ObstacleDigest& d) { return d.digest == o.digest; });
    if (!present) {
      throw InputError(prefix + "obstacle '" + o.id +
                       "' it was checked against is not in the scene now " +
                       "(give it with --env or --scene, or replan without it)");
    }
  }
}

Roadmap rechecked(const Roadmap& roadmap, const Environment& now, const Environment& checked) {
  const auto fresh = obstacle_digests(checked);
  RoadmapProvenance provenance{roadmap.provenance().robot, {}};
  for (const auto& o : obstacle_digests(now)) {
    const bool was_checked = recorded(roadmap.provenance(), o.digest) ||
                             std::any_of(fresh.begin(), fresh.end(), [&](const ObstacleDigest& d) {
                               return d.digest == o.digest;
                             });
    if (was_checked) provenance.obstacles.push_back(o);
  }
  return Roadmap(roadmap.parameters(), std::move(provenance), roadmap.nodes(), roadmap.edges());
}

namespace {

void check_local_options(const LocalEdgeOptions& o) {
  if (o.candidates == 0) throw InputError("roadmap: local candidates must be at least 1");
  if (!(o.max_arc_ratio >= 1.0) || !std::isfinite(o.max_arc_ratio))
    throw InputError("roadmap: local max_arc_ratio must be a number >= 1");
  if (!(o.max_joint_distance > 0.0) || !std::isfinite(o.max_joint_distance))
    throw InputError("roadmap: local max_joint_distance must be a positive number");
  if (!(o.arc_slack >= 0.0) || !std::isfinite(o.arc_slack))
    throw InputError("roadmap: local arc_slack must be a number >= 0");
}

// The local rules' candidate edges: per node, of its candidates * k nearest under the rule's
// ranking (sensor position for local, joint distance for joint_local), the k nearest whose
// motion is local. The locality test is the expensive part (dense forward kinematics), so the
// nodes' neighbour lists are found serially (GNAT is not thread-safe) and tested in parallel,
// each node into its own slot, so the result is independent of the threads.
template <typename Report>
void local_neighbours(const RobotModel& robot, const RoadmapParameters& p,
                      const std::vector<RoadmapNode>& nodes, NodeIndex& index,
                      const RoadmapBuildOptions& options, Report& report,
                      std::set<std::pair<std::uint32_t, std::uint32_t>>& candidates,
                      std::vector<std::pair<std::uint32_t, std::uint32_t>>& others,
                      RoadmapStats& stats) {
  check_local_options(p.local);
  const std::size_t wanted = p.k * p.local.candidates;
  std::vector<std::vector<std::uint32_t>> near(nodes.size());
  for (std::uint32_t i = 0; i < nodes.size(); ++i) {
    throw_if_cancelled(options.cancelled);
    if (i % 100 == 0) report("neighbours", i, nodes.size());
    near[i] = index.nearest(nodes[i], i, wanted, [&](std::uint32_t j) {
      return node_distance(robot, p.metric, p.orientation_weight, nodes[i], nodes[j]);
    });
  }
  std::vector<std::vector<std::uint32_t>> kept(nodes.size());
  std::vector<std::size_t> rejected(nodes.size(), 0);
  const int threads = options.threads == 0 ? tbb::this_task_arena::max_concurrency()
                                           : static_cast<int>(options.threads);
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nodes.size(), 16), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        throw_if_cancelled(options.cancelled);
        for (std::uint32_t j : near[i]) {
          if (kept[i].size() == p.k) break;
          // From the lower index, so both ends of a pair reach the same verdict.
          const auto& qa = nodes[std::min<std::size_t>(i, j)].q;
          const auto qb = robot.nearest_equivalent(qa, nodes[std::max<std::size_t>(i, j)].q);
          if (is_local_motion(robot, p.local, qa, qb)) {
            kept[i].push_back(j);
          } else {
            ++rejected[i];
          }
        }
      }
    });
  });
  for (std::uint32_t i = 0; i < nodes.size(); ++i) {
    for (std::uint32_t j : kept[i]) candidates.emplace(std::min(i, j), std::max(i, j));
    stats.rejected_nonlocal += rejected[i];
  }
  for (std::uint32_t i = 0; i < nodes.size(); ++i) {
    for (std::uint32_t j : near[i]) {
      const std::pair pair{std::min(i, j), std::max(i, j)};
      if (!candidates.contains(pair)) others.push_back(pair);
    }
  }
}

// Collision verdicts (1: free) of `count` independent motions, `is_free(i)` on the arena's
// threads, in blocks shared by options.share; progress is reported as `stage` (none when empty),
// counting this process's block.
template <typename Report>
std::vector<char> shared_verdicts(const RoadmapBuildOptions& options, tbb::task_arena& arena,
                                  std::size_t count,
                                  const std::function<bool(std::size_t)>& is_free, Report& report,
                                  std::string_view stage) {
  std::atomic<std::size_t> done{0};
  const auto run = [&](std::size_t begin, std::size_t end) {
    std::string verdicts(end - begin, '\0');
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(begin, end, 16), [&](const auto& r) {
        for (std::size_t e = r.begin(); e != r.end(); ++e) {
          throw_if_cancelled(options.cancelled);  // per check: a range can hold thousands
          verdicts[e - begin] = is_free(e) ? 1 : 0;
        }
        if (!stage.empty()) report(stage, done += r.size(), end - begin);
      });
    });
    return verdicts;
  };
  std::vector<char> all;
  all.reserve(count);
  for (const auto& block :
       options.share ? options.share(count, run) : std::vector<std::string>{run(0, count)})
    all.insert(all.end(), block.begin(), block.end());
  if (all.size() != count) throw std::logic_error("roadmap: shared checks returned wrong counts");
  return all;
}

// The local rules can leave parts of a roadmap that only longer motions join (another inverse
// kinematics branch, a sparsely sampled region). Bridges join them: the other candidates in
// order of joint-space length, each kept when it joins two components and its motion is free
// (Kruskal's rule), so the roadmap is as connected as all its candidates (a superset of the
// task or joint rule's) would make it, with the shortest joining motions. Checked in
// parallel in batches of a fixed size and applied in order: the result is independent of the
// thread count.
void add_bridges(const RobotModel& robot, const CollisionChecker& checker,
                 const std::vector<RoadmapNode>& nodes,
                 std::vector<std::pair<std::uint32_t, std::uint32_t>> others,
                 const RoadmapBuildOptions& options, tbb::task_arena& arena,
                 std::vector<RoadmapEdge>& edges, RoadmapStats& stats) {
  DisjointSets sets(nodes.size());
  std::size_t parts = nodes.size();
  for (const auto& e : edges) parts -= sets.join(e.a, e.b) ? 1 : 0;
  std::sort(others.begin(), others.end());
  others.erase(std::unique(others.begin(), others.end()), others.end());
  std::vector<RoadmapEdge> pool;
  for (const auto& [a, b] : others) {
    if (sets.find(a) != sets.find(b))
      pool.push_back({a, b, robot.joint_distance(nodes[a].q, nodes[b].q)});
  }
  std::sort(pool.begin(), pool.end(), [](const RoadmapEdge& x, const RoadmapEdge& y) {
    return std::tie(x.joint_length, x.a, x.b) < std::tie(y.joint_length, y.a, y.b);
  });
  constexpr std::size_t kBatch = 256;
  std::vector<const RoadmapEdge*> batch;
  for (std::size_t next = 0; parts > 1 && next < pool.size();) {
    batch.clear();
    for (; batch.size() < kBatch && next < pool.size(); ++next) {
      if (sets.find(pool[next].a) != sets.find(pool[next].b)) batch.push_back(&pool[next]);
    }
    const auto no_report = [](std::string_view, std::size_t, std::size_t) {};
    const std::vector<char> free = shared_verdicts(
        options, arena, batch.size(),
        [&](std::size_t i) {
          const auto& qa = nodes[batch[i]->a].q;
          return !checker.check_motion(qa, robot.nearest_equivalent(qa, nodes[batch[i]->b].q))
                      .collision;
        },
        no_report, {});
    stats.bridge_checks += batch.size();
    for (std::size_t i = 0; i < batch.size(); ++i) {
      if (free[i] && sets.join(batch[i]->a, batch[i]->b)) {
        edges.push_back(*batch[i]);
        ++stats.bridge_edges;
        --parts;
      }
    }
  }
  std::sort(edges.begin(), edges.end(), [](const RoadmapEdge& x, const RoadmapEdge& y) {
    return std::tie(x.a, x.b) < std::tie(y.a, y.b);
  });
}

}  // namespace

RoadmapBuildResult build_roadmap(const RobotModel& robot, const CollisionChecker& checker,
                                 const Environment& environment, const NodeScreen& screen,
                                 const RoadmapBuildOptions& options) {
  const RoadmapParameters& p = options.parameters;
  if (p.k == 0) throw InputError("roadmap: k must be at least 1");
  if (p.nodes < options.required.size()) {
    throw InputError("roadmap: " + std::to_string(p.nodes) + " nodes requested but " +
                     std::to_string(options.required.size()) + " are required");
  }
  const auto start = Clock::now();
  std::mutex progress_mutex;  // the callback is called from one thread at a time
  auto report = [&](std::string_view stage, std::size_t done, std::size_t total) {
    if (!options.progress) return;
    const std::lock_guard lock(progress_mutex);
    options.progress(stage, done, total);
  };
  RoadmapStats stats;
  std::vector<RoadmapNode> nodes;
  nodes.reserve(p.nodes);
  for (std::size_t i = 0; i < options.required.size(); ++i) {
    const Eigen::VectorXd& q = options.required[i];
    const std::string what = "roadmap: required node " + std::to_string(i);
    robot.check_configuration(q, what);
    const auto contact = checker.check(q);
    if (contact.collision)
      throw InputError(what + " is in collision: " + contact.first + " touches " + contact.second);
    nodes.push_back({q, robot.sensor_pose(q)});
  }

  // Sampling: serial and seeded, so the nodes do not depend on the thread count.
  ompl::RNG rng(static_cast<std::uint_fast32_t>(p.seed));
  std::size_t attempts = 0;
  while (nodes.size() < p.nodes) {
    Eigen::VectorXd q(static_cast<Eigen::Index>(robot.dof()));
    for (std::size_t i = 0; i < robot.dof(); ++i) {
      const Joint& j = robot.joints()[i];
      q[static_cast<Eigen::Index>(i)] = rng.uniformReal(j.lower, j.upper);
    }
    ++stats.samples;
    throw_if_cancelled(options.cancelled);
    if (++attempts > options.max_attempts_per_node) {
      throw InputError("roadmap: no valid node found in " +
                       std::to_string(options.max_attempts_per_node) + " samples after " +
                       std::to_string(nodes.size()) + " nodes (" +
                       std::to_string(stats.rejected_collision) + " in collision, " +
                       std::to_string(stats.rejected_screen) + " screened out)");
    }
    const Eigen::Isometry3d X_WS = robot.sensor_pose(q);
    if (screen && !screen(q, X_WS)) {
      ++stats.rejected_screen;
      continue;
    }
    if (checker.check(q).collision) {
      ++stats.rejected_collision;
      continue;
    }
    attempts = 0;
    nodes.push_back({std::move(q), X_WS});
    if (nodes.size() % 100 == 0) report("sampling", nodes.size(), p.nodes);
  }
  report("sampling", nodes.size(), p.nodes);
  stats.sampling_s = seconds_since(start);

  // Candidate edges: each node's k nearest neighbours.
  const auto neighbours_start = Clock::now();
  NodeIndex index(robot, p, nodes);
  index.add_all();
  std::set<std::pair<std::uint32_t, std::uint32_t>> candidates;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> others;  // the local rule's other candidates
  if (is_local_rule(p.metric)) {
    local_neighbours(robot, p, nodes, index, options, report, candidates, others, stats);
  } else {
    for (std::uint32_t i = 0; i < nodes.size(); ++i) {
      throw_if_cancelled(options.cancelled);
      if (i % 100 == 0) report("neighbours", i, nodes.size());
      const auto near = index.nearest(nodes[i], i, p.k, [&](std::uint32_t j) {
        return node_distance(robot, p.metric, p.orientation_weight, nodes[i], nodes[j]);
      });
      for (std::uint32_t j : near) candidates.emplace(std::min(i, j), std::max(i, j));
    }
  }
  report("neighbours", nodes.size(), nodes.size());
  stats.neighbours_s = seconds_since(neighbours_start);
  stats.candidate_edges = candidates.size();

  // Collision checks of the candidates in parallel, each into its own slot.
  const auto collision_start = Clock::now();
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> list(candidates.begin(),
                                                                  candidates.end());
  const int threads = options.threads == 0 ? tbb::this_task_arena::max_concurrency()
                                           : static_cast<int>(options.threads);
  tbb::task_arena arena(threads);
  const std::vector<char> valid = shared_verdicts(
      options, arena, list.size(),
      [&](std::size_t e) {
        const auto& qa = nodes[list[e].first].q;
        return !checker.check_motion(qa, robot.nearest_equivalent(qa, nodes[list[e].second].q))
                    .collision;
      },
      report, "edges");

  std::vector<RoadmapEdge> edges;
  for (std::size_t e = 0; e < list.size(); ++e) {
    if (!valid[e]) {
      ++stats.rejected_edges;
      continue;
    }
    const auto [a, b] = list[e];
    edges.push_back({a, b, robot.joint_distance(nodes[a].q, nodes[b].q)});
  }
  if (is_local_rule(p.metric)) {
    add_bridges(robot, checker, nodes, std::move(others), options, arena, edges, stats);
  }
  stats.collision_s = seconds_since(collision_start);
  RoadmapParameters stored = p;
  Roadmap roadmap(stored, roadmap_provenance(robot, environment), std::move(nodes),
                  std::move(edges));
  const RoadmapStats structure = roadmap.structure();
  stats.nodes = structure.nodes;
  stats.edges = structure.edges;
  stats.components = structure.components;
  stats.largest_component = structure.largest_component;
  stats.min_degree = structure.min_degree;
  stats.max_degree = structure.max_degree;
  stats.mean_degree = structure.mean_degree;
  stats.degree_histogram = structure.degree_histogram;
  stats.total_s = seconds_since(start);
  return {std::move(roadmap), stats};
}

std::vector<Connection> connect_configuration(const Roadmap& roadmap, const RobotModel& robot,
                                              const CollisionChecker& checker,
                                              const Eigen::VectorXd& q, std::size_t k) {
  const RoadmapParameters& p = roadmap.parameters();
  const RoadmapNode query{q, robot.sensor_pose(q)};
  NodeIndex index(robot, p, roadmap.nodes());
  index.add_all();
  const auto distance = [&](std::uint32_t j) {
    return node_distance(robot, p.metric, p.orientation_weight, query, roadmap.nodes()[j]);
  };
  const bool local = is_local_rule(p.metric);
  const std::size_t wanted = local ? k * std::max<std::size_t>(p.local.candidates, 1) : k;
  const auto near =
      index.nearest(query, std::numeric_limits<std::uint32_t>::max() - 1, wanted, distance);
  auto connect = [&](bool local_only) {
    std::vector<Connection> out;
    for (std::uint32_t j : near) {
      if (out.size() == k) break;
      const auto target = robot.nearest_equivalent(q, roadmap.nodes()[j].q);
      if (local_only && !is_local_motion(robot, p.local, q, target)) continue;
      if (!checker.check_motion(q, target).collision)
        out.push_back({j, robot.joint_distance(q, roadmap.nodes()[j].q)});
    }
    return out;
  };
  if (!local) return connect(false);
  auto out = connect(true);
  if (out.empty()) {
    out = connect(false);  // no local motion is free: the thesis's rule, so the query connects
  }
  return out;
}

Roadmap with_node(const Roadmap& roadmap, const RobotModel& robot, const Eigen::VectorXd& q,
                  const std::vector<Connection>& connections) {
  std::vector<RoadmapNode> nodes = roadmap.nodes();
  std::vector<RoadmapEdge> edges = roadmap.edges();
  const auto index = static_cast<std::uint32_t>(nodes.size());
  nodes.push_back({q, robot.sensor_pose(q)});
  for (const auto& c : connections) edges.push_back({c.node, index, c.joint_length});
  return Roadmap(roadmap.parameters(), roadmap.provenance(), std::move(nodes), std::move(edges));
}

namespace {

// The file's bytes before the checksum.
Writer serialise(const Roadmap& roadmap) {
  Writer w;
  for (char c : kMagic) w.pod(c);
  const auto& p = roadmap.parameters();
  const bool local = is_local_rule(p.metric);
  w.pod(p.metric == NeighbourMetric::joint_local ? kVersion
        : local                                  ? kVersionLocal
                                                 : kVersionWithoutLocal);
  w.pod(roadmap.provenance().robot);
  w.pod(static_cast<std::uint64_t>(roadmap.provenance().obstacles.size()));
  for (const auto& o : roadmap.provenance().obstacles) {
    w.text(o.id);
    w.pod(o.digest);
  }
  w.pod(static_cast<std::uint64_t>(p.nodes));
  w.pod(static_cast<std::uint64_t>(p.k));
  w.pod(static_cast<std::uint32_t>(p.metric));
  w.pod(p.orientation_weight);
  w.pod(p.seed);
  w.text(p.screen);
  if (local) {
    w.pod(static_cast<std::uint64_t>(p.local.candidates));
    w.pod(p.local.max_arc_ratio);
    w.pod(p.local.max_joint_distance);
    w.pod(p.local.arc_slack);
  }
  const std::uint32_t dof =
      roadmap.nodes().empty() ? 0 : static_cast<std::uint32_t>(roadmap.nodes()[0].q.size());
  w.pod(dof);
  w.pod(static_cast<std::uint64_t>(roadmap.nodes().size()));
  for (const auto& n : roadmap.nodes()) {
    for (Eigen::Index i = 0; i < n.q.size(); ++i) w.pod(n.q[i]);
    for (int i = 0; i < 16; ++i) w.pod(n.X_WS.matrix().data()[i]);
  }
  w.pod(static_cast<std::uint64_t>(roadmap.edges().size()));
  for (const auto& e : roadmap.edges()) {
    w.pod(e.a);
    w.pod(e.b);
    w.pod(e.joint_length);
  }
  return w;
}

}  // namespace

std::uint64_t roadmap_digest(const Roadmap& roadmap) {
  const Writer w = serialise(roadmap);
  Hasher h;
  h.bytes(w.buffer().data(), w.buffer().size());
  return h.value();
}

Roadmap without_edges(const Roadmap& roadmap, const std::vector<bool>& remove,
                      std::vector<std::uint32_t>* kept) {
  if (remove.size() != roadmap.edges().size())
    throw std::invalid_argument("without_edges: one flag per edge");
  std::vector<RoadmapEdge> edges;
  if (kept) kept->clear();
  for (std::size_t e = 0; e < remove.size(); ++e) {
    if (remove[e]) continue;
    edges.push_back(roadmap.edges()[e]);
    if (kept) kept->push_back(static_cast<std::uint32_t>(e));
  }
  return Roadmap(roadmap.parameters(), roadmap.provenance(), roadmap.nodes(), std::move(edges));
}

void save_roadmap(const std::filesystem::path& path, const Roadmap& roadmap) {
  detail::write_checksummed(path, serialise(roadmap).buffer());
}

Roadmap load_roadmap(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string data =
      detail::read_checksummed(path, kMagic, kOldestVersion, kVersion, "roadmap file");
  Reader r(data, data.size(), source, "roadmap file");
  const auto corrupted = [&](const std::string& what) {
    return InputError(source + ": corrupted roadmap file (" + what + ")");
  };
  for (std::size_t i = 0; i < sizeof kMagic; ++i) (void)r.pod<char>();
  const auto version = r.pod<std::uint32_t>();
  RoadmapProvenance provenance;
  if (version == 1) {
    (void)r.pod<std::uint64_t>();  // one fingerprint of robot and scene: nothing to check against
  } else {
    provenance.robot = r.pod<std::uint64_t>();
    const auto obstacles = r.pod<std::uint64_t>();
    if (obstacles > r.remaining() / 12) throw InputError(source + ": truncated roadmap file");
    provenance.obstacles.resize(obstacles);
    for (auto& o : provenance.obstacles) {
      o.id = r.text();
      o.digest = r.pod<std::uint64_t>();
    }
    if (provenance.robot == 0) throw corrupted("no robot fingerprint");
  }
  RoadmapParameters p;
  p.nodes = r.pod<std::uint64_t>();
  p.k = r.pod<std::uint64_t>();
  const auto metric = r.pod<std::uint32_t>();
  if (metric > 4 || (metric == 3 && version < 3) || (metric == 4 && version < 4))
    throw corrupted("metric " + std::to_string(metric));
  p.metric = static_cast<NeighbourMetric>(metric);
  p.orientation_weight = r.pod<double>();
  if (!(std::isfinite(p.orientation_weight) && p.orientation_weight >= 0.0))
    throw corrupted("orientation weight");
  p.seed = r.pod<std::uint64_t>();
  p.screen = r.text();
  if (version >= 3) {
    p.local.candidates = r.pod<std::uint64_t>();
    p.local.max_arc_ratio = r.pod<double>();
    p.local.max_joint_distance = r.pod<double>();
    p.local.arc_slack = r.pod<double>();
    try {
      check_local_options(p.local);
    } catch (const InputError& e) {
      throw corrupted(e.what());
    }
  }
  // (Metric 4, joint_local, in a version-3 file was refused above.)
  if (version >= 3 && !is_local_rule(p.metric))
    throw corrupted("a version-" + std::to_string(version) +
                    " file of a rule other than local or joint-local");
  const auto dof = r.pod<std::uint32_t>();
  const auto node_count = r.pod<std::uint64_t>();
  if (dof == 0 || dof > kMaxDof) throw corrupted(std::to_string(dof) + " joints");
  if (node_count > r.remaining() / (sizeof(double) * (std::size_t{dof} + 16)))
    throw InputError(source + ": truncated roadmap file");
  if (node_count > std::numeric_limits<std::uint32_t>::max()) throw corrupted("node count");
  std::vector<RoadmapNode> nodes(node_count);
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    auto& n = nodes[k];
    const std::string node = "node " + std::to_string(k);
    n.q.resize(dof);
    for (std::uint32_t i = 0; i < dof; ++i) {
      n.q[i] = r.pod<double>();
      if (!(std::abs(n.q[i]) <= kRoadmapCoordinateBound)) {
        throw corrupted(node + ": joint " + std::to_string(i) +
                        " value is not finite or beyond 1e6");
      }
    }
    for (int i = 0; i < 16; ++i) n.X_WS.matrix().data()[i] = r.pod<double>();
    const Eigen::Matrix4d& X = n.X_WS.matrix();
    if (!(X.cwiseAbs().maxCoeff() <= kRoadmapCoordinateBound)) {
      throw corrupted(node + ": sensor pose is not finite or beyond 1e6 m");
    }
    const Eigen::Matrix3d R = X.topLeftCorner<3, 3>();
    if (X(3, 0) != 0.0 || X(3, 1) != 0.0 || X(3, 2) != 0.0 || X(3, 3) != 1.0 ||
        !((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <=
          kPoseTolerance)) {
      throw corrupted(node + ": sensor pose is not a rigid transform");
    }
  }
  const auto edge_count = r.pod<std::uint64_t>();
  if (edge_count > r.remaining() / 16) throw InputError(source + ": truncated roadmap file");
  std::vector<RoadmapEdge> edges(edge_count);
  for (std::size_t k = 0; k < edges.size(); ++k) {
    auto& e = edges[k];
    const std::string edge = "edge " + std::to_string(k);
    e.a = r.pod<std::uint32_t>();
    e.b = r.pod<std::uint32_t>();
    e.joint_length = r.pod<double>();
    if (e.a >= node_count || e.b >= node_count) throw corrupted(edge + " to no node");
    if (e.a >= e.b) throw corrupted(edge + ": node indices not in increasing order");
    if (!(e.joint_length >= 0.0 && e.joint_length <= kRoadmapCoordinateBound)) {
      throw corrupted(edge + ": length " + std::to_string(e.joint_length) +
                      " is negative or not finite");
    }
  }
  if (r.remaining() != 0) throw corrupted("trailing bytes");
  return Roadmap(std::move(p), std::move(provenance), std::move(nodes), std::move(edges));
}

Roadmap load_roadmap(const std::filesystem::path& path, const RobotModel& robot) {
  Roadmap roadmap = load_roadmap(path);
  check_robot(roadmap, robot, path.string());
  return roadmap;
}

Roadmap load_roadmap(const std::filesystem::path& path, const RobotModel& robot,
                     const Environment& environment, SceneMatch match) {
  Roadmap roadmap = load_roadmap(path);
  check_scene(roadmap, robot, environment, match, path.string());
  return roadmap;
}

}  // namespace sightline::planning
