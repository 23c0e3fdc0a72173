#include "sightline/planning/sphere_model.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>
#include <sstream>

#include "../support/collision_scenes.hpp"
#include "../support/expect_throws.hpp"
#include "../support/robots.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline::planning {
namespace {

using Eigen::Vector3d;

bool covered(const Vector3d& p, const LinkSpheres& s) {
  for (const auto& sphere : s.spheres) {
    if ((p - sphere.p_LC).norm() <= sphere.radius) return true;
  }
  return false;
}

// Uniform random points of a shape (solid primitives; mesh surfaces), in the link frame.
Vector3d random_point(const CollisionShape& shape, const geometry::TriangleMesh& mesh_L,
                      std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  switch (shape.kind) {
    case CollisionShape::Kind::box:
      return shape.X_LG *
             (shape.size.cwiseProduct(Vector3d(u(rng), u(rng), u(rng))) - 0.5 * shape.size);
    case CollisionShape::Kind::cylinder: {
      const double r = shape.size.x() * std::sqrt(u(rng)), a = 2 * std::numbers::pi * u(rng);
      return shape.X_LG *
             Vector3d(r * std::cos(a), r * std::sin(a), shape.size.y() * (u(rng) - 0.5));
    }
    case CollisionShape::Kind::sphere: {
      Vector3d d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
      return shape.X_LG * (d.normalized() * shape.size.x() * std::cbrt(u(rng)));
    }
    case CollisionShape::Kind::mesh: {
      std::uniform_int_distribution<std::size_t> f(0, mesh_L.triangles.size() - 1);
      const std::size_t t = f(rng);
      double a = u(rng), b = u(rng);
      if (a + b > 1) a = 1 - a, b = 1 - b;
      return mesh_L.corner(t, 0) + a * (mesh_L.corner(t, 1) - mesh_L.corner(t, 0)) +
             b * (mesh_L.corner(t, 2) - mesh_L.corner(t, 0));
    }
  }
  return {};
}

CollisionShape primitive(CollisionShape::Kind kind, const Vector3d& size, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  CollisionShape s;
  s.kind = kind;
  s.size = size;
  s.X_LG = Eigen::Translation3d(0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng)) *
           Eigen::AngleAxisd(3 * u(rng), Vector3d(u(rng), u(rng), u(rng) + 2).normalized());
  return s;
}

TEST(SphereModel, PrimitivesAreCovered) {
  std::mt19937 rng(11);
  const geometry::TriangleMesh none;
  const std::vector<CollisionShape> shapes{
      primitive(CollisionShape::Kind::box, {0.3, 0.1, 0.05}, rng),
      primitive(CollisionShape::Kind::box, {0.8, 0.8, 0.3}, rng),
      primitive(CollisionShape::Kind::cylinder, {0.12, 0.2, 0}, rng),
      primitive(CollisionShape::Kind::cylinder, {0.03, 0.5, 0}, rng),
      primitive(CollisionShape::Kind::sphere, {0.07, 0, 0}, rng)};
  for (const auto& shape : shapes) {
    const LinkSpheres s = cover_link({shape}, {none}, {.cell = 0.03, .max_spheres = 40});
    EXPECT_LE(s.spheres.size(), 40u);
    EXPECT_GE(s.inflation, 0.0);
    for (int i = 0; i < 4000; ++i) {
      const Vector3d p = random_point(shape, none, rng);
      ASSERT_TRUE(covered(p, s)) << static_cast<int>(shape.kind) << ": " << p.transpose();
    }
  }
  // All shapes as one link: still covered, still at most the limit.
  const LinkSpheres all =
      cover_link(shapes, std::vector<geometry::TriangleMesh>(shapes.size()), {.max_spheres = 48});
  EXPECT_LE(all.spheres.size(), 48u);
  for (const auto& shape : shapes) {
    for (int i = 0; i < 1000; ++i) ASSERT_TRUE(covered(random_point(shape, none, rng), all));
  }
}

TEST(SphereModel, MeshSurfacesAreCoveredAndTheCoverIsTight) {
  std::mt19937 rng(3);
  CollisionShape mesh_shape;
  mesh_shape.kind = CollisionShape::Kind::mesh;
  // A long box with a few large triangles (split by the cover) and a random triangle soup.
  geometry::TriangleMesh soup = geometry::make_box({-0.4, -0.05, -0.05}, {0.4, 0.05, 0.05});
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (int i = 0; i < 50; ++i) {
    const auto base = static_cast<std::uint32_t>(soup.vertices.size());
    for (int k = 0; k < 3; ++k) soup.vertices.emplace_back(u(rng), u(rng), 0.3 + u(rng));
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  const LinkSpheres s = cover_mesh(soup, {.cell = 0.05});
  for (int i = 0; i < 20000; ++i) {
    const Vector3d p = random_point(mesh_shape, soup, rng);
    ASSERT_TRUE(covered(p, s)) << p.transpose();
  }
  // Every point of a sphere lies within `inflation` of the surface: radius plus the centre's
  // exact distance to the surface is at most the inflation.
  double largest = 0.0;
  for (const auto& sphere : s.spheres) {
    double nearest = 1e9;
    for (std::size_t f = 0; f < soup.triangles.size(); ++f) {
      nearest = std::min(nearest, test::triangle_distance(sphere.p_LC, soup.corner(f, 0),
                                                          soup.corner(f, 1), soup.corner(f, 2)));
    }
    EXPECT_LE(sphere.radius + nearest, s.inflation + 1e-12);
    largest = std::max(largest, sphere.radius);
  }
  EXPECT_LE(s.inflation, 2 * largest + 1e-9);
}

TEST(SphereModel, SharedRobotMeshesAreCovered) {
  const auto robots = test::shared_robots();
  if (robots.empty()) GTEST_SKIP() << "../shared/data is absent";
  std::mt19937 rng(5);
  for (const auto& r : robots) {
    SCOPED_TRACE(r.name);
    const auto robot =
        RobotModel::from_urdf_file(r.urdf, test::mount_on(r.sensor_link), r.packages);
    const SphereModel model = make_sphere_model(robot, {});
    ASSERT_EQ(model.links.size(), robot.links().size());
    for (std::size_t l = 0; l < robot.links().size(); ++l) {
      for (const auto& shape : robot.links()[l].collision) {
        geometry::TriangleMesh mesh;
        if (shape.kind == CollisionShape::Kind::mesh) {
          mesh = geometry::read_mesh(shape.mesh_file).mesh;
          for (auto& v : mesh.vertices) v = shape.X_LG * shape.mesh_scale.cwiseProduct(v);
        }
        EXPECT_LE(model.links[l].spheres.size(), 48u);
        for (int i = 0; i < 2000; ++i) {
          const Vector3d p = random_point(shape, mesh, rng);
          ASSERT_TRUE(covered(p, model.links[l])) << robot.links()[l].name << ": " << p.transpose();
        }
      }
    }
  }
}

TEST(SphereModel, RoundTripStaleAndBadOptions) {
  const auto urdf = std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "datasets" / "robots" /
                    "crs_a465/crs_a465.urdf";
  const auto robot = RobotModel::from_urdf_file(urdf, test::mount_on("tool0"));
  const SphereModel model = make_sphere_model(robot, {});
  EXPECT_EQ(model.fingerprint, sphere_model_fingerprint(robot, {}));
  EXPECT_NE(model.fingerprint, sphere_model_fingerprint(robot, {.cell = 0.04}));
  std::stringstream file;
  write_sphere_model(file, model);
  const std::string bytes = file.str();
  {
    std::istringstream in(bytes);
    const auto back = read_sphere_model(in, "robot.spheres", model.fingerprint);
    ASSERT_EQ(back.links.size(), model.links.size());
    for (std::size_t l = 0; l < back.links.size(); ++l) {
      ASSERT_EQ(back.links[l].spheres.size(), model.links[l].spheres.size());
      for (std::size_t i = 0; i < back.links[l].spheres.size(); ++i)
        EXPECT_EQ(back.links[l].spheres[i].p_LC, model.links[l].spheres[i].p_LC);
    }
  }
  {
    std::istringstream in(bytes);
    EXPECT_THROWS_MESSAGE((void)read_sphere_model(in, "robot.spheres", model.fingerprint + 1),
                          InputError, "stale");
  }
  {
    std::string damaged = bytes;
    damaged[40] = static_cast<char>(damaged[40] ^ 1);
    std::istringstream in(damaged);
    EXPECT_THROWS_MESSAGE((void)read_sphere_model(in, "robot.spheres", model.fingerprint),
                          InputError, "robot.spheres");
  }
  EXPECT_THROWS_MESSAGE((void)make_sphere_model(robot, {.cell = 0}), InputError, "cell");
  EXPECT_THROWS_MESSAGE(
      (void)make_sphere_model(robot, {.cell = std::numeric_limits<double>::quiet_NaN()}),
      InputError, "cell");
  EXPECT_THROWS_MESSAGE((void)make_sphere_model(robot, {.cell = 0.03, .max_spheres = 0}),
                        InputError, "max_spheres");
}

}  // namespace
}  // namespace sightline::planning
