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
#include "sightline/planning/distance_field.hpp"
#include "sightline/planning/sphere_model.hpp"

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
  // Covering spheres (CollisionMethod::field): [first_sphere, first_sphere + spheres.size())
  // in a state's sphere arrays; reach: each centre's distance from the link origin.
  std::vector<Sphere> spheres;
  std::vector<double> reach;
  double max_reach = 0.0;
  double sphere_reach = 0.0;  // every sphere lies within this distance of the link origin
  std::size_t first_sphere = 0;
  // Rigidly attached to the base (no joint moves it), CollisionMethod::field: its contact with
  // the environment is the same in every state, found once by the constructor.
  bool still = false;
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

// The shape as FCL geometry and its bounding radius about the shape's own origin; a mesh shape's
// mesh as read goes to `mesh` (for the spheres).
std::pair<Geometry, double> make_shape(const CollisionShape& shape, const std::string& link,
                                       geometry::TriangleMesh& mesh) {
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
      mesh = geometry::read_mesh(shape.mesh_file).mesh;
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

std::shared_ptr<const octomap::OcTree> checked_octree(const Environment& environment) {
  if (!environment.octree || environment.unknown != Environment::Unknown::occupied)
    return environment.octree;
  if (environment.unknown_region.isEmpty()) {
    throw InputError(
        "collision environment: unknown space counts as occupied but no region is given");
  }
  return fill_unknown(*environment.octree, environment.unknown_region);
}

FieldObstacles field_obstacles(const Environment& environment,
                               const std::shared_ptr<const octomap::OcTree>& checked) {
  FieldObstacles obstacles;
  for (const auto& mesh : environment.meshes) obstacles.meshes.push_back(&mesh.mesh);
  if (!checked) return obstacles;
  for (auto it = checked->begin_leafs(), end = checked->end_leafs(); it != end; ++it) {
    if (!checked->isNodeOccupied(*it)) continue;
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * it.getSize());
    obstacles.boxes.emplace_back(c - half, c + half);
  }
  return obstacles;
}

struct CollisionChecker::Impl {
  RobotModel robot;
  Options options;
  std::vector<LinkGeometry> links;
  std::vector<EnvObject> env;
  std::vector<std::pair<std::size_t, std::size_t>> self_pairs;  // indices into links
  std::shared_ptr<const DistanceField> field;                   // null: FCL only
  bool field_reused = false;
  std::shared_ptr<const SphereModel> spheres;
  std::size_t sphere_count = 0;
  Contact still_contact;  // the first contact of a still link with the environment, if any
  bool spheres_reused = false;
  [[nodiscard]] bool use_field() const { return field != nullptr; }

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

  // One configuration: the link poses, the sphere centres and their field clearances, the
  // placed FCL objects (all of them for CollisionMethod::fcl, else made when first needed),
  // whether it collides, and the clearances the motion check asks for, computed lazily: cheap
  // lower bounds first, the exact FCL distance only when the bounds do not suffice.
  struct State {
    Contact contact;
    std::size_t fcl_queries = 0;          // FCL collide and distance calls made for this state
    std::vector<Eigen::Isometry3d> X_WL;  // per entry of links
    std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;  // null until made
    std::vector<std::size_t> first;       // objects of links[l]: [first[l], first[l + 1])
    std::vector<Eigen::Vector3d> origin;  // per entry of links: the link frame's origin
    std::vector<Eigen::Vector3d> centre;  // per sphere: its centre in W
    std::vector<double> gap;              // per sphere: field lower bound minus radius
    std::vector<double>
        env_exact;  // per (link, environment object): links[l] x env[e]; NaN until computed
    std::vector<double> pair_exact;  // per self pair; NaN until computed
    std::vector<double> pair_gap;  // per self pair: smallest sphere-sphere gap; NaN until computed
  };

  double cached_pair_gap(State& s, std::size_t p) const {
    if (std::isnan(s.pair_gap[p])) s.pair_gap[p] = pair_sphere_gap(s, p);
    return s.pair_gap[p];
  }

  const fcl::CollisionObjectd& object(State& s, std::size_t l, std::size_t i) const {
    auto& o = s.objects[i];
    if (!o) {
      const auto& part = links[l].parts[i - s.first[l]];
      o = std::make_unique<fcl::CollisionObjectd>(part.geometry, s.X_WL[l] * part.X_LG);
    }
    return *o;
  }

  // Smallest sphere-sphere gap of self pair p (a lower bound of the pair's distance).
  double pair_sphere_gap(const State& s, std::size_t p) const {
    const auto& la = links[self_pairs[p].first];
    const auto& lb = links[self_pairs[p].second];
    double gap = std::numeric_limits<double>::infinity();
    const Eigen::Vector3d& ob = s.origin[self_pairs[p].second];
    for (std::size_t i = 0; i < la.spheres.size(); ++i) {
      const Eigen::Vector3d& ca = s.centre[la.first_sphere + i];
      // All of b's spheres lie within sphere_reach of its origin: one test for them all.
      const double far = (ca - ob).norm() - la.spheres[i].radius - lb.sphere_reach;
      if (far > gap) continue;
      if (far > 0) {
        gap = std::min(gap, far);
        continue;
      }
      for (std::size_t j = 0; j < lb.spheres.size(); ++j) {
        gap = std::min(gap, (ca - s.centre[lb.first_sphere + j]).norm() - la.spheres[i].radius -
                                lb.spheres[j].radius);
      }
    }
    return gap;
  }

  bool pair_collides(State& s, std::size_t p) const {
    const auto [a, b] = self_pairs[p];
    if (use_field() && (pair_lower_bound(s, p) > 0 || cached_pair_gap(s, p) > 0)) return false;
    for (std::size_t i = s.first[a]; i < s.first[a + 1]; ++i) {
      for (std::size_t j = s.first[b]; j < s.first[b + 1]; ++j) {
        ++s.fcl_queries;
        if (collide(object(s, a, i), object(s, b, j))) return true;
      }
    }
    return false;
  }

  // The smallest clearance bound of link l's spheres (infinity without spheres).
  double link_sphere_gap(const State& s, std::size_t l) const {
    double gap = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < links[l].spheres.size(); ++i)
      gap = std::min(gap, s.gap[links[l].first_sphere + i]);
    return gap;
  }

  State evaluate(const Eigen::Ref<const Eigen::VectorXd>& q) const {
    State s;
    std::vector<Eigen::Isometry3d> X_WL(robot.links().size());
    robot.link_poses(q, X_WL);
    s.centre.reserve(sphere_count);
    for (const auto& link : links) {
      const Eigen::Isometry3d& X = X_WL[link.link];
      s.first.push_back(s.objects.size());
      s.X_WL.push_back(X);
      s.origin.push_back(X.translation());
      s.objects.resize(s.objects.size() + link.parts.size());
      for (const auto& sphere : link.spheres) {
        s.centre.push_back(X * sphere.p_LC);
        s.gap.push_back(field ? field->lower_bound(s.centre.back()) - sphere.radius : 0.0);
      }
    }
    s.first.push_back(s.objects.size());
    if (!use_field()) {
      for (std::size_t l = 0; l < links.size(); ++l) {
        for (std::size_t i = s.first[l]; i < s.first[l + 1]; ++i) (void)object(s, l, i);
      }
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.env_exact.assign(links.size() * env.size(), nan);
    s.pair_exact.assign(self_pairs.size(), nan);
    s.pair_gap.assign(self_pairs.size(), nan);
    for (std::size_t p = 0; p < self_pairs.size(); ++p) {
      if (pair_collides(s, p)) {
        s.contact = {true, robot.links()[links[self_pairs[p].first].link].name,
                     robot.links()[links[self_pairs[p].second].link].name};
        return s;
      }
    }
    if (env.empty()) return s;
    for (std::size_t l = 0; l < links.size(); ++l) {
      if (use_field() && links[l].still) {
        if (!still_contact.collision) continue;
        s.contact = still_contact;
        return s;
      }
      if (use_field() && link_sphere_gap(s, l) > 0) continue;
      for (std::size_t i = s.first[l]; i < s.first[l + 1]; ++i) {
        for (const auto& e : env) {
          ++s.fcl_queries;
          if (collide(object(s, l, i), *e.object)) {
            s.contact = {true, robot.links()[links[l].link].name, e.name};
            return s;
          }
        }
      }
    }
    return s;
  }

  // Whether every sphere of link l keeps clear of the environment between states s1 and s2
  // (a ball's clearance changes by at most its centre's motion): clear; not settled, but every
  // sphere is clear at both ends, so halving the interval will settle it (split); or a sphere
  // touches the field's obstacles at an end, a case for the exact test (exact).
  enum class SphereVerdict { clear, split, exact };
  SphereVerdict spheres_clear(const State& s1, const State& s2, std::size_t l,
                              const Eigen::Ref<const Eigen::VectorXd>& q1,
                              const Eigen::Ref<const Eigen::VectorXd>& q2) const {
    const auto& link = links[l];
    if (link.spheres.empty()) return SphereVerdict::exact;
    double coarse = -1.0;  // the bound at the largest reach, computed once
    SphereVerdict verdict = SphereVerdict::clear;
    for (std::size_t i = 0; i < link.spheres.size(); ++i) {
      const double g1 = s1.gap[link.first_sphere + i], g2 = s2.gap[link.first_sphere + i];
      if (g1 <= 0 || g2 <= 0) return SphereVerdict::exact;
      if (coarse < 0) coarse = robot.link_displacement_bound(link.link, link.max_reach, q1, q2);
      if (g1 + g2 > coarse) continue;
      if (g1 + g2 <= robot.link_displacement_bound(link.link, link.reach[i], q1, q2))
        verdict = SphereVerdict::split;
    }
    return verdict;
  }

  // Whether self pair p keeps apart between s1 and s2, by sphere-sphere gaps.
  // The same verdicts as spheres_clear, for self pair p.
  SphereVerdict pair_spheres_clear(State& s1, State& s2, std::size_t p,
                                   const Eigen::Ref<const Eigen::VectorXd>& q1,
                                   const Eigen::Ref<const Eigen::VectorXd>& q2) const {
    const auto& la = links[self_pairs[p].first];
    const auto& lb = links[self_pairs[p].second];
    if (la.spheres.empty() || lb.spheres.empty()) return SphereVerdict::exact;
    if (cached_pair_gap(s1, p) <= 0 || cached_pair_gap(s2, p) <= 0) return SphereVerdict::exact;
    const double both =
        robot.relative_displacement_bound(la.link, la.max_reach, lb.link, lb.max_reach, q1, q2);
    const Eigen::Vector3d &ob1 = s1.origin[self_pairs[p].second],
                          &ob2 = s2.origin[self_pairs[p].second];
    for (std::size_t i = 0; i < la.spheres.size(); ++i) {
      const Eigen::Vector3d &a1 = s1.centre[la.first_sphere + i],
                            &a2 = s2.centre[la.first_sphere + i];
      // Against all of b's spheres at once first (each within sphere_reach of b's origin).
      if ((a1 - ob1).norm() + (a2 - ob2).norm() - 2 * (la.spheres[i].radius + lb.sphere_reach) >
          both)
        continue;
      for (std::size_t j = 0; j < lb.spheres.size(); ++j) {
        const double radii = 2 * (la.spheres[i].radius + lb.spheres[j].radius);
        const double sum = (a1 - s1.centre[lb.first_sphere + j]).norm() +
                           (a2 - s2.centre[lb.first_sphere + j]).norm() - radii;
        if (sum <= both) return SphereVerdict::split;
      }
    }
    return SphereVerdict::clear;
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
      for (std::size_t i = s.first[l]; i < s.first[l + 1]; ++i) {
        ++s.fcl_queries;
        d = std::min(d, distance(object(s, l, i), *env[e].object));
      }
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
        for (std::size_t j = s.first[b]; j < s.first[b + 1]; ++j) {
          ++s.fcl_queries;
          d = std::min(d, distance(object(s, a, i), object(s, b, j)));
        }
      }
      s.pair_exact[p] = d;
    }
    return s.pair_exact[p];
  }
};

CollisionChecker::CollisionChecker(const RobotModel& robot, Environment environment,
                                   const Options& options)
    : impl_(std::make_unique<Impl>(Impl{robot, options, {}, {}, {}, {}, false, {}, 0, {}, false})) {
  const auto& all = robot.links();
  // Every mesh is read once, for FCL and for the spheres (placed in the link frame below).
  LinkMeshes meshes_L(all.size());
  for (std::size_t k = 0; k < all.size(); ++k) {
    meshes_L[k].resize(all[k].collision.size());
    if (all[k].collision.empty()) continue;
    LinkGeometry g;
    g.link = k;
    for (std::size_t i = 0; i < all[k].collision.size(); ++i) {
      const auto& shape = all[k].collision[i];
      auto [geometry, radius] = make_shape(shape, all[k].name, meshes_L[k][i]);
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
  const std::shared_ptr<const octomap::OcTree> filled = checked_octree(environment);
  if (filled) {
    impl_->env.push_back(
        {"env:octree", std::make_unique<fcl::CollisionObjectd>(
                           std::make_shared<fcl::OcTreed>(filled), Eigen::Isometry3d::Identity())});
  }
  if (options.method == CollisionMethod::fcl) return;

  // The spheres: the given model when it is this robot's, else made now.
  for (std::size_t k = 0; k < all.size(); ++k) {
    for (std::size_t i = 0; i < all[k].collision.size(); ++i) {
      const auto& shape = all[k].collision[i];
      for (auto& v : meshes_L[k][i].vertices) v = shape.X_LG * shape.mesh_scale.cwiseProduct(v);
    }
  }
  if (options.sphere_model &&
      options.sphere_model->fingerprint ==
          sphere_model_fingerprint(robot, meshes_L, options.spheres) &&
      options.sphere_model->links.size() == all.size()) {
    impl_->spheres = options.sphere_model;
    impl_->spheres_reused = true;
  } else {
    impl_->spheres =
        std::make_shared<const SphereModel>(make_sphere_model(robot, meshes_L, options.spheres));
  }
  for (auto& g : impl_->links) {
    g.spheres = impl_->spheres->links[g.link].spheres;
    g.first_sphere = impl_->sphere_count;
    impl_->sphere_count += g.spheres.size();
    for (const auto& sphere : g.spheres) {
      g.reach.push_back(sphere.p_LC.norm());
      g.max_reach = std::max(g.max_reach, g.reach.back());
      g.sphere_reach = std::max(g.sphere_reach, g.reach.back() + sphere.radius);
    }
  }

  // The field: the given one when it is of these obstacles and options, else built now.
  const FieldObstacles obstacles = field_obstacles(environment, filled);
  if (environment.field &&
      environment.field->fingerprint() == DistanceField::fingerprint(obstacles, options.field)) {
    impl_->field = environment.field;
    impl_->field_reused = true;
  } else {
    impl_->field = std::make_shared<const DistanceField>(obstacles, options.field);
  }

  // Links no joint moves (the base and what is fixed to it, such as a pedestal standing on the
  // floor, whose spheres would send every state to FCL): their contact with the environment
  // is found here once, at any configuration.
  Eigen::VectorXd q0(static_cast<Eigen::Index>(robot.dof()));
  for (std::size_t j = 0; j < robot.dof(); ++j)
    q0[static_cast<Eigen::Index>(j)] = 0.5 * (robot.joints()[j].lower + robot.joints()[j].upper);
  std::vector<Eigen::Isometry3d> X_WL(all.size());
  robot.link_poses(q0, X_WL);
  for (auto& g : impl_->links) {
    g.still = body(static_cast<int>(g.link)) == 0;
    if (!g.still || impl_->still_contact.collision) continue;
    for (const auto& part : g.parts) {
      const fcl::CollisionObjectd placed(part.geometry, X_WL[g.link] * part.X_LG);
      for (const auto& e : impl_->env) {
        if (Impl::collide(placed, *e.object)) {
          impl_->still_contact = {true, all[g.link].name, e.name};
          break;
        }
      }
      if (impl_->still_contact.collision) break;
    }
  }
}

std::shared_ptr<const DistanceField> CollisionChecker::field() const { return impl_->field; }
bool CollisionChecker::field_reused() const { return impl_->field_reused; }
std::shared_ptr<const SphereModel> CollisionChecker::sphere_model() const { return impl_->spheres; }
bool CollisionChecker::sphere_model_reused() const { return impl_->spheres_reused; }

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
  auto finish = [&] {
    for (const auto& s : samples) result.fcl_queries += s.state.fcl_queries;
    return result;
  };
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
  if (!sample(0.0) || !sample(1.0)) return finish();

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
        // A still link is where it was at the two free ends.
        if (m.use_field() && m.links[l].still) continue;
        const auto verdict =
            m.use_field() ? m.spheres_clear(s1, s2, l, q1, q2) : Impl::SphereVerdict::exact;
        if (verdict == Impl::SphereVerdict::clear) continue;
        const double moved =
            m.robot.link_displacement_bound(m.links[l].link, m.links[l].radius, q1, q2);
        // Clear spheres at both ends: cheaper to halve the interval than to ask FCL.
        if (verdict == Impl::SphereVerdict::exact && m.env_clear(s1, s2, l, moved)) continue;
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
      const auto verdict =
          m.use_field() ? m.pair_spheres_clear(s1, s2, p, q1, q2) : Impl::SphereVerdict::exact;
      if (verdict == Impl::SphereVerdict::clear) continue;
      // Unlike the environment's, halving here costs more than FCL's distance between the
      // links' primitives (measured on the experiment 3 roadmap): ask FCL either way.
      if (m.pair_clearance(s1, p) + m.pair_clearance(s2, p) > both) continue;
      free = false;
      largest = std::max(largest, both);
    }
    if (free || largest < m.options.motion_tolerance || iv.depth >= m.options.max_depth) continue;
    const double mid = 0.5 * (samples[iv.a].tau + samples[iv.b].tau);
    if (!sample(mid)) return finish();
    const std::size_t c = samples.size() - 1;
    stack.push_back({c, iv.b, iv.depth + 1});
    stack.push_back({iv.a, c, iv.depth + 1});
  }
  return finish();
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
