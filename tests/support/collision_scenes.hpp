#pragma once
// The scenes the collision tests and benchmarks share: experiment 3's workcell (CRS A465), the
// same with its occluders and obstacles as an OctoMap octree of their surfaces, and experiment
// 1's car body (IRB 6600); random motions with free ends, and the dense exact oracle.

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "robots.hpp"
#include "sightline/geometry/mesh_io.hpp"
#include "sightline/planning/collision.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::test {

// Brute-force distance oracle, by a different route than the field's own (Ericson's Voronoi
// regions): the projection onto the plane when it falls inside, else the nearest of the three
// edges.
inline double segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

inline double triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  if (n.squaredNorm() > 1e-24) {
    const Eigen::Vector3d u = n.normalized();
    const Eigen::Vector3d q = p - u.dot(p - a) * u;
    const bool inside = (b - a).cross(q - a).dot(n) >= 0 && (c - b).cross(q - b).dot(n) >= 0 &&
                        (a - c).cross(q - c).dot(n) >= 0;
    if (inside) return std::abs(u.dot(p - a));
  }
  return std::min(
      {segment_distance(p, a, b), segment_distance(p, b, c), segment_distance(p, c, a)});
}

struct CollisionScene {
  std::string name;
  planning::RobotModel robot;
  planning::Environment env;
  double max_step = 1.0;  // [rad] largest joint change of a random motion
};

inline std::filesystem::path dataset(const std::string& relative) {
  return std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets" / relative;
}

inline std::vector<geometry::Occluder> dataset_meshes(const std::string& folder,
                                                      const std::vector<std::string>& ids) {
  std::vector<geometry::Occluder> out;
  for (const auto& id : ids)
    out.push_back({id, geometry::read_mesh(dataset(folder + "/scene/" + id + ".ply")).mesh});
  return out;
}

// An octree marking every cell that holds a point of the meshes' surfaces (sampled at a quarter
// of the resolution), as a scan of them would.
inline std::shared_ptr<octomap::OcTree> surface_octree(
    const std::vector<geometry::Occluder>& meshes, double res) {
  auto tree = std::make_shared<octomap::OcTree>(res);
  const double step = res / 4;
  for (const auto& o : meshes) {
    const auto& m = o.mesh;
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
      const Eigen::Vector3d a = m.corner(f, 0), ab = m.corner(f, 1) - a, ac = m.corner(f, 2) - a;
      const int n = std::max(1, static_cast<int>(std::ceil(std::max(ab.norm(), ac.norm()) / step)));
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; i + j <= n; ++j) {
          const Eigen::Vector3d p = a + (double(i) / n) * ab + (double(j) / n) * ac;
          tree->updateNode(octomap::point3d(float(p.x()), float(p.y()), float(p.z())), true, true);
        }
      }
    }
  }
  tree->updateInnerOccupancy();
  return tree;
}

inline CollisionScene exp3_workcell() {
  CollisionScene s{"exp3 workcell",
                   planning::RobotModel::from_urdf_file(dataset("robots/crs_a465/crs_a465.urdf"),
                                                        mount_on("tool0")),
                   {}};
  s.env.meshes = dataset_meshes("exp3_s_channel", {"pillar", "floor", "frame", "panel"});
  return s;
}

// The panel, pillar and frame as an octree (2 cm cells) as scans would give; the floor a mesh.
inline CollisionScene exp3_octree() {
  CollisionScene s = exp3_workcell();
  s.name = "exp3 octree";
  const auto scanned = dataset_meshes("exp3_s_channel", {"pillar", "frame", "panel"});
  s.env.meshes = dataset_meshes("exp3_s_channel", {"floor"});
  s.env.octree = surface_octree(scanned, 0.02);
  return s;
}

inline CollisionScene exp1_car_body() {
  CollisionScene s{"exp1 car body",
                   planning::RobotModel::from_urdf_file(dataset("robots/abb_irb6600/irb6600.urdf"),
                                                        mount_on("tool0")),
                   {}};
  s.env.meshes = dataset_meshes("exp1_car_body",
                                {"shop_floor", "floor", "roof", "left", "right", "front", "back"});
  s.max_step = 0.5;
  return s;
}

inline Eigen::VectorXd random_configuration(const planning::RobotModel& robot, std::mt19937& rng) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(robot.dof()));
  for (std::size_t j = 0; j < robot.dof(); ++j) {
    const auto& joint = robot.joints()[j];
    q[static_cast<Eigen::Index>(j)] =
        std::uniform_real_distribution<double>(joint.lower, joint.upper)(rng);
  }
  return q;
}

// q with every joint clamped into its limits.
inline Eigen::VectorXd within_limits(const planning::RobotModel& robot, Eigen::VectorXd q) {
  for (std::size_t j = 0; j < robot.dof(); ++j) {
    const auto& joint = robot.joints()[j];
    auto& v = q[static_cast<Eigen::Index>(j)];
    v = std::clamp(v, joint.lower, joint.upper);
  }
  return q;
}

// Motions whose two ends `exact` finds free, half of them random (each joint moved by up to
// max_step from a random start, clamped to its limits) and half through a colliding
// configuration (a random colliding state, the ends up to max_step away on either side along a
// random direction), so that the oracle has contacts to find, some of them grazing.
inline std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> free_ended_motions(
    const CollisionScene& scene, const planning::CollisionChecker& exact, std::size_t count,
    unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> step(-scene.max_step, scene.max_step), unit(0, 1);
  auto clamp = [&](Eigen::VectorXd q) { return within_limits(scene.robot, std::move(q)); };
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> out;
  while (out.size() < count) {
    const Eigen::VectorXd q = random_configuration(scene.robot, rng);
    Eigen::VectorXd d(q.size());
    for (Eigen::Index j = 0; j < d.size(); ++j) d[j] = step(rng);
    Eigen::VectorXd qa = q, qb = clamp(q + d);
    if (out.size() % 2 == 1) {
      if (!exact.check(q).collision) continue;
      const double t = unit(rng);
      qa = clamp(q - t * d);
      qb = clamp(q + (1 - t) * d);
    }
    if (exact.check(qa).collision || exact.check(qb).collision) continue;
    out.emplace_back(qa, qb);
  }
  return out;
}

// Motions that graze a contact, where a bound that is too loose would miss: from a random free
// state towards a random colliding one, bisected (30 steps) to the free edge q* of the contact;
// then a motion through q* along a random direction (each joint by up to `reach` rad either
// way), its ends free. Some touch, barely; some pass by.
inline std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> grazing_motions(
    const CollisionScene& scene, const planning::CollisionChecker& exact, std::size_t count,
    unsigned seed, double reach = 0.15) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> step(-reach, reach);
  auto clamp = [&](Eigen::VectorXd q) { return within_limits(scene.robot, std::move(q)); };
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> out;
  Eigen::VectorXd free_q, hit_q;
  while (out.size() < count) {
    const Eigen::VectorXd q = random_configuration(scene.robot, rng);
    const bool hit = exact.check(q).collision;
    (hit ? hit_q : free_q) = q;
    if (free_q.size() == 0 || hit_q.size() == 0 || !hit) continue;
    double lo = 0.0, hi = 1.0;  // free at lo, colliding at hi
    for (int i = 0; i < 30; ++i) {
      const double mid = 0.5 * (lo + hi);
      (exact.check((1 - mid) * free_q + mid * hit_q).collision ? hi : lo) = mid;
    }
    const Eigen::VectorXd edge = (1 - lo) * free_q + lo * hit_q;
    Eigen::VectorXd d(edge.size());
    for (Eigen::Index j = 0; j < d.size(); ++j) d[j] = step(rng);
    const Eigen::VectorXd qa = clamp(edge - d), qb = clamp(edge + d);
    if (exact.check(qa).collision || exact.check(qb).collision) continue;
    out.emplace_back(qa, qb);
  }
  return out;
}

// Every link's bounding radius about its own origin, from its collision shapes (the meshes read
// here, independently of the checker): what the dense oracle's spacing is computed from.
inline std::vector<double> link_radii(const planning::RobotModel& robot) {
  std::vector<double> out;
  for (const auto& link : robot.links()) {
    double r = 0.0;
    for (const auto& shape : link.collision) {
      using Kind = planning::CollisionShape::Kind;
      double own = 0.0;  // about the shape's origin
      if (shape.kind == Kind::box) own = 0.5 * shape.size.norm();
      if (shape.kind == Kind::cylinder) own = std::hypot(shape.size.x(), 0.5 * shape.size.y());
      if (shape.kind == Kind::sphere) own = shape.size.x();
      if (shape.kind == Kind::mesh) {
        for (const auto& v : geometry::read_mesh(shape.mesh_file).mesh.vertices)
          own = std::max(own, shape.mesh_scale.cwiseProduct(v).norm());
      }
      r = std::max(r, shape.X_LG.translation().norm() + own);
    }
    out.push_back(r);
  }
  return out;
}

// Dense exact sampling: states spaced so that no point of any link moves more than `spacing`
// between two of them (link_displacement_bound at the link's radius from link_radii), each
// checked by `exact`.
inline bool dense_collides(const planning::CollisionChecker& exact,
                           const planning::RobotModel& robot, const std::vector<double>& radii,
                           const Eigen::VectorXd& qa, const Eigen::VectorXd& qb, double spacing) {
  double moved = 0.0;
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    if (!robot.links()[l].collision.empty())
      moved = std::max(moved, robot.link_displacement_bound(l, radii[l], qa, qb));
  }
  const int n = std::max(2, static_cast<int>(std::ceil(moved / spacing)));
  for (int i = 0; i <= n; ++i) {
    const double t = double(i) / n;
    if (exact.check((1 - t) * qa + t * qb).collision) return true;
  }
  return false;
}

}  // namespace sightline::test
