// Collision checking with FCL: robot links (URDF primitives and meshes) against obstacle
// meshes, an OctoMap octree, and each other.

#include "sightline/planning/collision.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline::planning {
namespace {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

struct Part {
  Geometry geometry;
  Eigen::Isometry3d X_LG;
};

struct LinkGeometry {
  std::size_t link = 0;  // index into RobotModel::links()
  std::vector<Part> parts;
  double radius = 0.0;  // every point of the parts lies within this distance of the link origin
};

struct EnvObject {
  std::string name;
  std::unique_ptr<fcl::CollisionObjectd> object;
};

Geometry bvh_of(const geometry::TriangleMesh& mesh, const Eigen::Vector3d& scale) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  model->beginModel(static_cast<int>(mesh.triangles.size()),
                    static_cast<int>(mesh.vertices.size()));
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    model->addTriangle(scale.cwiseProduct(mesh.corner(f, 0)), scale.cwiseProduct(mesh.corner(f, 1)),
                       scale.cwiseProduct(mesh.corner(f, 2)));
  }
  model->endModel();
  return model;
}

// The shape as FCL geometry and its bounding radius about the shape's own origin.
std::pair<Geometry, double> make_shape(const CollisionShape& shape, const std::string& link) {
  switch (shape.kind) {
    case CollisionShape::Kind::box:
      return {std::make_shared<fcl::Boxd>(shape.size), 0.5 * shape.size.norm()};
    case CollisionShape::Kind::cylinder:
      return {std::make_shared<fcl::Cylinderd>(shape.size.x(), shape.size.y()),
              std::hypot(shape.size.x(), 0.5 * shape.size.y())};
    case CollisionShape::Kind::sphere:
      return {std::make_shared<fcl::Sphered>(shape.size.x()), shape.size.x()};
    case CollisionShape::Kind::mesh: {
      const std::string ext = shape.mesh_file.extension().string();
      if (ext == ".dae" || ext == ".DAE") {
        throw InputError("link '" + link + "': collision mesh " + shape.mesh_file.string() +
                         ": COLLADA (.dae) meshes are not supported; convert it to STL or OBJ");
      }
      const auto mesh = geometry::read_mesh(shape.mesh_file).mesh;
      double radius = 0.0;
      for (const auto& v : mesh.vertices)
        radius = std::max(radius, shape.mesh_scale.cwiseProduct(v).norm());
      return {bvh_of(mesh, shape.mesh_scale), radius};
    }
  }
  return {};
}

// A copy of the octree with every unknown cell of `region` marked occupied.
std::shared_ptr<const octomap::OcTree> fill_unknown(const octomap::OcTree& tree,
                                                    const Eigen::AlignedBox3d& region) {
  auto filled = std::make_shared<octomap::OcTree>(tree);
  const double res = tree.getResolution();
  for (double x = region.min().x() + res / 2; x < region.max().x(); x += res) {
    for (double y = region.min().y() + res / 2; y < region.max().y(); y += res) {
      for (double z = region.min().z() + res / 2; z < region.max().z(); z += res) {
        octomap::OcTreeKey key;
        if (!filled->coordToKeyChecked(x, y, z, key)) continue;
        if (filled->search(key) == nullptr) filled->updateNode(key, true, true);
      }
    }
  }
  filled->updateInnerOccupancy();
  filled->prune();
  return filled;
}

}  // namespace

struct CollisionChecker::Impl {
  RobotModel robot;
  Options options;
  std::vector<LinkGeometry> links;
  std::vector<EnvObject> env;
  std::vector<std::pair<std::size_t, std::size_t>> self_pairs;  // indices into links

  // fcl::collide has no bounding-box test of its own between two objects (only its broad-phase
  // managers do), and fits a bounding volume to a primitive on every call: the box test first.
  static bool collide(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
    if (!a.getAABB().overlap(b.getAABB())) return false;
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    return fcl::collide(&a, &b, request, result) > 0;
  }

  static double distance(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
    fcl::DistanceRequestd request;
    fcl::DistanceResultd result;
    return std::max(fcl::distance(&a, &b, request, result), 0.0);
  }

  // One configuration: the placed collision objects, whether they collide, and the clearances
  // the motion check asks for, computed lazily: a cheap lower bound first (bounding spheres
  // against bounding boxes), the exact FCL distance only when the bound does not suffice.
  struct State {
    Contact contact;
    std::vector<fcl::CollisionObjectd> objects;
    std::vector<std::size_t> first;       // objects of links[l]: [first[l], first[l + 1])
    std::vector<Eigen::Vector3d> origin;  // per entry of links: the link frame's origin
    std::vector<double>
        env_exact;  // per (link, environment object): links[l] x env[e]; NaN until computed
    std::vector<double> pair_exact;  // per self pair; NaN until computed
  };

  State evaluate(const Eigen::Ref<const Eigen::VectorXd>& q) const {
    State s;
    std::vector<Eigen::Isometry3d> X_WL(robot.links().size());
    robot.link_poses(q, X_WL);
    for (const auto& link : links) {
      s.first.push_back(s.objects.size());
      s.origin.push_back(X_WL[link.link].translation());
      for (const auto& part : link.parts)
        s.objects.emplace_back(part.geometry, X_WL[link.link] * part.X_LG);
    }
    s.first.push_back(s.objects.size());
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.env_exact.assign(links.size() * env.size(), nan);
    s.pair_exact.assign(self_pairs.size(), nan);
    for (std::size_t p = 0; p < self_pairs.size() && !s.contact.collision; ++p) {
      const auto [a, b] = self_pairs[p];
      for (std::size_t i = s.first[a]; i < s.first[a + 1] && !s.contact.collision; ++i) {
        for (std::size_t j = s.first[b]; j < s.first[b + 1]; ++j) {
          if (collide(s.objects[i], s.objects[j])) {
            s.contact = {true, robot.links()[links[a].link].name,
                         robot.links()[links[b].link].name};
            break;
          }
        }
      }
    }
    for (std::size_t l = 0; l < links.size() && !s.contact.collision; ++l) {
      for (std::size_t i = s.first[l]; i < s.first[l + 1] && !s.contact.collision; ++i) {
        for (const auto& e : env) {
          if (collide(s.objects[i], *e.object)) {
            s.contact = {true, robot.links()[links[l].link].name, e.name};
            break;
          }
        }
      }
    }
    return s;
  }

  // Link l's bounding sphere against environment object e's bounding box.
  double env_lower_bound(const State& s, std::size_t l, std::size_t e) const {
    const auto& box = env[e].object->getAABB();
    const Eigen::Vector3d gap =
        (box.min_ - s.origin[l]).cwiseMax(s.origin[l] - box.max_).cwiseMax(0.0);
    return std::max(0.0, gap.norm() - links[l].radius);
  }

  double env_clearance(State& s, std::size_t l, std::size_t e) const {
    double& d = s.env_exact[l * env.size() + e];
    if (std::isnan(d)) {
      d = std::numeric_limits<double>::infinity();
      for (std::size_t i = s.first[l]; i < s.first[l + 1]; ++i)
        d = std::min(d, distance(s.objects[i], *env[e].object));
    }
    return d;
  }

  // Whether link l keeps clear of every environment object while each of its points moves by at
  // most `moved` between states s1 and s2. Per object: touching object e somewhere in between
  // needs the link to cover its distance to e from both ends, d_e(s1) + d_e(s2) <= moved. That
  // test is sharper than one on the clearances (the minimum over the objects, possibly two
  // different ones at the two ends), and the bounding-box bound spares the exact distance to
  // objects far away.
  bool env_clear(State& s1, State& s2, std::size_t l, double moved) const {
    for (std::size_t e = 0; e < env.size(); ++e) {
      if (env_lower_bound(s1, l, e) + env_lower_bound(s2, l, e) > moved) continue;
      if (env_clearance(s1, l, e) + env_clearance(s2, l, e) > moved) continue;
      return false;
    }
    return true;
  }

  double pair_lower_bound(const State& s, std::size_t p) const {
    const auto [a, b] = self_pairs[p];
    return std::max(0.0, (s.origin[a] - s.origin[b]).norm() - links[a].radius - links[b].radius);
  }

  double pair_clearance(State& s, std::size_t p) const {
    if (std::isnan(s.pair_exact[p])) {
      const auto [a, b] = self_pairs[p];
      double d = std::numeric_limits<double>::infinity();
      for (std::size_t i = s.first[a]; i < s.first[a + 1]; ++i) {
        for (std::size_t j = s.first[b]; j < s.first[b + 1]; ++j)
          d = std::min(d, distance(s.objects[i], s.objects[j]));
      }
      s.pair_exact[p] = d;
    }
    return s.pair_exact[p];
  }
};

CollisionChecker::CollisionChecker(const RobotModel& robot, Environment environment,
                                   const Options& options)
    : impl_(std::make_unique<Impl>(Impl{robot, options, {}, {}, {}})) {
  const auto& all = robot.links();
  for (std::size_t k = 0; k < all.size(); ++k) {
    if (all[k].collision.empty()) continue;
    LinkGeometry g;
    g.link = k;
    for (const auto& shape : all[k].collision) {
      auto [geometry, radius] = make_shape(shape, all[k].name);
      g.radius = std::max(g.radius, shape.X_LG.translation().norm() + radius);
      g.parts.push_back({std::move(geometry), shape.X_LG});
    }
    impl_->links.push_back(std::move(g));
  }

  // Adjacent links (one joint apart once fixed joints are folded) are never checked.
  auto body = [&](int k) {
    while (k > 0 && all[static_cast<std::size_t>(k)].motion == Link::Motion::fixed)
      k = all[static_cast<std::size_t>(k)].parent;
    return k;
  };
  auto adjacent = [&](std::size_t a, std::size_t b) {
    const int ba = body(static_cast<int>(a)), bb = body(static_cast<int>(b));
    if (ba == bb) return true;
    const int pa = ba > 0 ? body(all[static_cast<std::size_t>(ba)].parent) : -1;
    const int pb = bb > 0 ? body(all[static_cast<std::size_t>(bb)].parent) : -1;
    return pa == bb || pb == ba;
  };
  std::map<std::string, int> index;
  for (std::size_t k = 0; k < all.size(); ++k) index[all[k].name] = static_cast<int>(k);
  std::vector<std::pair<int, int>> allowed;
  for (const auto& [a, b] : options.allowed_pairs) {
    for (const auto& name : {a, b}) {
      if (!index.count(name))
        throw InputError("allowed collision pair names unknown link '" + name + "'");
    }
    allowed.emplace_back(index[a], index[b]);
  }
  for (std::size_t i = 0; i < impl_->links.size(); ++i) {
    for (std::size_t j = i + 1; j < impl_->links.size(); ++j) {
      const auto a = static_cast<int>(impl_->links[i].link),
                 b = static_cast<int>(impl_->links[j].link);
      const bool is_allowed = std::any_of(allowed.begin(), allowed.end(), [&](const auto& p) {
        return (p.first == a && p.second == b) || (p.first == b && p.second == a);
      });
      if (options.self_collision && !is_allowed &&
          !adjacent(impl_->links[i].link, impl_->links[j].link)) {
        impl_->self_pairs.emplace_back(i, j);
      }
    }
  }

  // One FCL object per connected piece of each mesh: a frame of posts and rails in one file
  // would otherwise have one bounding box around the whole workcell, defeating the cheap
  // bounding-box lower bound of the motion check.
  for (const auto& mesh : environment.meshes) {
    for (const auto& part : geometry::connected_parts(mesh.mesh)) {
      impl_->env.push_back({"env:" + mesh.id, std::make_unique<fcl::CollisionObjectd>(
                                                  bvh_of(part, Eigen::Vector3d::Ones()),
                                                  Eigen::Isometry3d::Identity())});
    }
  }
  if (environment.octree) {
    auto tree = environment.octree;
    if (environment.unknown == Environment::Unknown::occupied) {
      if (environment.unknown_region.isEmpty()) {
        throw InputError(
            "collision environment: unknown space counts as occupied but no region is given");
      }
      tree = fill_unknown(*tree, environment.unknown_region);
    }
    impl_->env.push_back(
        {"env:octree", std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::OcTreed>(tree),
                                                               Eigen::Isometry3d::Identity())});
  }
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

CollisionChecker::Contact CollisionChecker::check(
    const Eigen::Ref<const Eigen::VectorXd>& q) const {
  return impl_->evaluate(q).contact;
}

double CollisionChecker::clearance(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  auto s = impl_->evaluate(q);
  if (s.contact.collision) return 0.0;
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t l = 0; l < impl_->links.size(); ++l) {
    for (std::size_t e = 0; e < impl_->env.size(); ++e) {
      // Branch and bound: an object whose box is farther than the nearest found cannot be nearer.
      if (impl_->env_lower_bound(s, l, e) < d) d = std::min(d, impl_->env_clearance(s, l, e));
    }
  }
  return d;
}

CollisionChecker::MotionResult CollisionChecker::check_motion(
    const Eigen::Ref<const Eigen::VectorXd>& qa,
    const Eigen::Ref<const Eigen::VectorXd>& qb) const {
  const Impl& m = *impl_;
  MotionResult result;
  auto at = [&](double tau) -> Eigen::VectorXd { return (1.0 - tau) * qa + tau * qb; };
  struct Sample {
    double tau;
    Impl::State state;
  };
  std::vector<Sample> samples;
  auto sample = [&](double tau) -> bool {
    samples.push_back({tau, m.evaluate(at(tau))});
    ++result.states_checked;
    if (samples.back().state.contact.collision) {
      result.collision = true;
      result.tau = tau;
      result.contact = samples.back().state.contact;
      return false;
    }
    return true;
  };
  if (!sample(0.0) || !sample(1.0)) return result;

  struct Interval {
    std::size_t a, b;
    int depth;
  };
  std::vector<Interval> stack{{0, 1, 0}};
  while (!stack.empty()) {
    const Interval iv = stack.back();
    stack.pop_back();
    const Eigen::VectorXd q1 = at(samples[iv.a].tau), q2 = at(samples[iv.b].tau);
    auto& s1 = samples[iv.a].state;
    auto& s2 = samples[iv.b].state;
    bool free = true;
    double largest = 0.0;
    if (!m.env.empty()) {
      for (std::size_t l = 0; l < m.links.size(); ++l) {
        const double moved =
            m.robot.link_displacement_bound(m.links[l].link, m.links[l].radius, q1, q2);
        if (m.env_clear(s1, s2, l, moved)) continue;
        free = false;
        largest = std::max(largest, moved);
      }
    }
    for (std::size_t p = 0; p < m.self_pairs.size(); ++p) {
      const auto& la = m.links[m.self_pairs[p].first];
      const auto& lb = m.links[m.self_pairs[p].second];
      const double both =
          m.robot.relative_displacement_bound(la.link, la.radius, lb.link, lb.radius, q1, q2);
      if (m.pair_lower_bound(s1, p) + m.pair_lower_bound(s2, p) > both) continue;
      if (m.pair_clearance(s1, p) + m.pair_clearance(s2, p) > both) continue;
      free = false;
      largest = std::max(largest, both);
    }
    if (free || largest < m.options.motion_tolerance || iv.depth >= m.options.max_depth) continue;
    const double mid = 0.5 * (samples[iv.a].tau + samples[iv.b].tau);
    if (!sample(mid)) return result;
    const std::size_t c = samples.size() - 1;
    stack.push_back({c, iv.b, iv.depth + 1});
    stack.push_back({iv.a, c, iv.depth + 1});
  }
  return result;
}

std::vector<std::pair<std::string, std::string>> CollisionChecker::self_collision_pairs() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [a, b] : impl_->self_pairs) {
    out.emplace_back(impl_->robot.links()[impl_->links[a].link].name,
                     impl_->robot.links()[impl_->links[b].link].name);
  }
  return out;
}

}  // namespace sightline::planning
