#include "sightline/geometry/ray_caster.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_builders.hpp"

namespace sightline::geometry {
namespace {

using Eigen::Vector3d;
using Vector3l = Eigen::Matrix<long double, 3, 1>;

// The reference: every triangle of every mesh, each tested on its own in long double with the
// signs of the three edge volumes d . ((v_i - o) x (v_j - o)) (the ray's line passes through the
// triangle when they agree) and the plane's ray parameter; a ray exactly parallel to a face misses
// it. A case within `margin` of a decision (an edge, the plane, an end of the range, two faces at
// the same t) is ambiguous: a random ray meets one with probability ~margin, and the test skips it
// rather than guess.
struct Reference {
  std::optional<RayHit> first;
  bool hit_any = false;
  bool hit_accepted = false;  // by the test's filter
  bool ambiguous = false;
};

Reference brute_force(const std::vector<TriangleMesh>& meshes, const Ray& ray,
                      const RayCaster::HitFilter& accept) {
  constexpr long double kMargin = 1e-9L;
  Reference out;
  const Vector3l o = ray.origin.cast<long double>(), d = ray.direction.cast<long double>();
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    for (std::size_t f = 0; f < meshes[m].triangles.size(); ++f) {
      const Vector3l v[3] = {meshes[m].corner(f, 0).cast<long double>(),
                             meshes[m].corner(f, 1).cast<long double>(),
                             meshes[m].corner(f, 2).cast<long double>()};
      const Vector3l n = (v[1] - v[0]).cross(v[2] - v[0]);
      if (n.dot(d) == 0) continue;  // parallel (or degenerate): never a hit
      const long double cosine = n.dot(d) / (n.norm() * d.norm());
      const long double scale = d.norm() * (v[1] - v[0]).norm() * (v[2] - v[0]).norm();
      long double s[3];
      for (int i = 0; i < 3; ++i) s[i] = d.dot((v[i] - o).cross(v[(i + 1) % 3] - o)) / scale;
      const bool inside = (s[0] > 0 && s[1] > 0 && s[2] > 0) || (s[0] < 0 && s[1] < 0 && s[2] < 0);
      if (std::min({std::abs(s[0]), std::abs(s[1]), std::abs(s[2])}) < kMargin ||
          std::abs(cosine) < kMargin) {
        out.ambiguous = true;
        continue;
      }
      if (!inside) continue;
      const long double t = n.dot(v[0] - o) / n.dot(d);
      const long double tolerance = kMargin * (1 + std::abs(t));
      if (std::abs(t - ray.t_min) < tolerance || std::abs(t - ray.t_max) < tolerance) {
        out.ambiguous = true;
        continue;
      }
      if (t < ray.t_min || t > ray.t_max) continue;
      const RayHit hit{static_cast<double>(t), m, f};
      out.hit_any = true;
      out.hit_accepted = out.hit_accepted || accept(hit);
      if (out.first && std::abs(out.first->distance - hit.distance) < tolerance) {
        out.ambiguous = true;
      }
      if (!out.first || hit.distance < out.first->distance) out.first = hit;
    }
  }
  return out;
}

// A soup of triangles of random sizes in [-1, 1]^3, split into `meshes` meshes; some faces are
// axis-aligned (flat tree boxes) and some degenerate.
std::vector<TriangleMesh> random_soup(std::mt19937_64& rng, std::size_t triangles,
                                      std::size_t meshes) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0), size(0.01, 0.6);
  std::vector<TriangleMesh> out(meshes);
  for (std::size_t f = 0; f < triangles; ++f) {
    TriangleMesh& mesh = out[f % meshes];
    const Vector3d centre(unit(rng), unit(rng), unit(rng));
    const double r = size(rng);
    Vector3d corner[3];
    for (auto& c : corner) c = centre + r * Vector3d(unit(rng), unit(rng), unit(rng));
    if (f % 7 == 3) {  // in a plane z = const
      for (auto& c : corner) c.z() = centre.z();
    }
    if (f % 29 == 11) corner[2] = corner[1];  // degenerate
    const auto first = static_cast<std::uint32_t>(mesh.vertices.size());
    for (const auto& c : corner) mesh.vertices.push_back(c);
    mesh.triangles.push_back({first, first + 1, first + 2});
  }
  return out;
}

Ray random_ray(std::mt19937_64& rng, std::size_t i) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0), length(0.1, 4.0);
  Ray ray;
  ray.origin = 2.0 * Vector3d(unit(rng), unit(rng), unit(rng));
  ray.direction = Vector3d(unit(rng), unit(rng), unit(rng)) * length(rng);
  if (i % 5 == 1) ray.direction = Vector3d::Unit(static_cast<int>(i / 5 % 3)) * length(rng);
  if (i % 3 == 2) ray.direction.z() = 0.0;  // parallel to the flat faces' planes
  if (i % 4 == 0) {                         // a segment
    ray = Ray::segment(ray.origin, 1.5 * Vector3d(unit(rng), unit(rng), unit(rng)));
  } else if (i % 4 == 1) {
    ray.t_min = 0.5;
    ray.t_max = 1.5;
  }
  return ray;
}

TEST(RayCaster, AgreesWithBruteForceOnRandomSoups) {
  std::mt19937_64 rng(1414);
  std::size_t checked = 0, hits = 0, skipped = 0;
  for (int soup = 0; soup < 30; ++soup) {
    const std::size_t triangles = 1 + static_cast<std::size_t>(soup) * 13;
    const auto meshes = random_soup(rng, triangles, 1 + static_cast<std::size_t>(soup) % 4);
    const RayCaster caster(meshes);
    ASSERT_EQ(caster.size(), triangles);
    const RayCaster::HitFilter accept = [](const RayHit& h) {
      return (h.mesh + h.triangle) % 3 == 0;
    };
    for (std::size_t i = 0; i < 2000; ++i) {
      const Ray ray = random_ray(rng, i);
      const Reference expected = brute_force(meshes, ray, accept);
      if (expected.ambiguous) {
        ++skipped;
        continue;
      }
      ++checked;
      const auto hit = caster.first_hit(ray);
      ASSERT_EQ(hit.has_value(), expected.first.has_value()) << "soup " << soup << " ray " << i;
      EXPECT_EQ(caster.any_hit(ray), expected.hit_any) << "soup " << soup << " ray " << i;
      EXPECT_EQ(caster.any_hit(ray, accept), expected.hit_accepted)
          << "soup " << soup << " ray " << i;
      if (!hit) continue;
      ++hits;
      EXPECT_NEAR(hit->distance, expected.first->distance, 1e-9 * (1.0 + expected.first->distance));
      EXPECT_EQ(hit->mesh, expected.first->mesh) << "soup " << soup << " ray " << i;
      EXPECT_EQ(hit->triangle, expected.first->triangle) << "soup " << soup << " ray " << i;
    }
  }

  // The oracle is meaningful: most rays are decided, and many of them hit.
  EXPECT_GT(checked, 50000u);
  EXPECT_GT(hits, 8000u);
  EXPECT_LT(skipped, checked / 20);
}

TEST(RayCaster, HitsAnAxisAlignedWallAlongAndAcrossItsAxes) {
  // The unit square z = 0 (two triangles): its tree box is flat.
  const TriangleMesh wall{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}}};
  const RayCaster caster(std::vector<TriangleMesh>{wall});
  const auto hit = caster.first_hit({.origin = {0.25, 0.75, 2}, .direction = {0, 0, -4}});
  ASSERT_TRUE(hit);
  EXPECT_DOUBLE_EQ(hit->distance, 0.5);
  EXPECT_EQ(hit->triangle, 1u);
  // Both sides; in the plane, never.
  EXPECT_TRUE(caster.first_hit({.origin = {0.75, 0.25, -1}, .direction = {0, 0, 1}}));
  EXPECT_FALSE(caster.first_hit({.origin = {-1, 0.5, 0}, .direction = {1, 0, 0}}));
  // The range: behind the origin, beyond t_max, an end on the face.
  EXPECT_FALSE(caster.first_hit({.origin = {0.5, 0.5, -1}, .direction = {0, 0, -1}}));
  EXPECT_FALSE(caster.any_hit(Ray::segment({0.5, 0.5, 2}, {0.5, 0.5, 0.001})));
  EXPECT_TRUE(caster.any_hit(Ray::segment({0.5, 0.5, 2}, {0.5, 0.5, 0})));
  EXPECT_FALSE(caster.any_hit({.origin = {0.5, 0.5, 1}, .direction = {0, 0, -1}, .t_min = 1.5}));
}

TEST(RayCaster, TiesGoToTheFirstMeshAndTriangle) {
  const TriangleMesh box = make_box({-1, -1, -1}, {1, 1, 1});
  const RayCaster caster(std::vector<TriangleMesh>{TriangleMesh{}, box, box});
  const auto hit = caster.first_hit({.origin = {0.1, 0.2, -3}, .direction = {0, 0, 1}});
  ASSERT_TRUE(hit);
  EXPECT_DOUBLE_EQ(hit->distance, 2.0);
  EXPECT_EQ(hit->mesh, 1u);  // the empty mesh 0 has no faces; mesh 2 is the same box
  EXPECT_DOUBLE_EQ(box.corner(hit->triangle, 0).z(), -1.0);
}

TEST(RayCaster, FilterDoesNotLetARejectedFaceHideAnAcceptedOne) {
  const TriangleMesh near_wall{{{-1, -1, 1}, {1, -1, 1}, {0, 1, 1}}, {{0, 1, 2}}};
  const TriangleMesh far_wall{{{-1, -1, 2}, {1, -1, 2}, {0, 1, 2}}, {{0, 1, 2}}};
  const RayCaster caster(std::vector<TriangleMesh>{near_wall, far_wall});
  const Ray ray = Ray::segment({0, 0, 0}, {0, 0, 3});
  EXPECT_TRUE(caster.any_hit(ray, [](const RayHit& h) { return h.mesh == 1; }));
  EXPECT_FALSE(caster.any_hit(ray, [](const RayHit& h) { return h.mesh == 2; }));
  EXPECT_EQ(caster.first_hit(ray)->mesh, 0u);
}

TEST(RayCaster, EmptyDegenerateAndNonFinite) {
  const RayCaster empty(std::vector<TriangleMesh>{});
  EXPECT_EQ(empty.size(), 0u);
  EXPECT_FALSE(empty.first_hit({}));
  EXPECT_FALSE(empty.any_hit({}));
  const TriangleMesh sliver{{{0, 0, 1}, {1, 0, 1}, {2, 0, 1}}, {{0, 1, 2}}};
  const RayCaster degenerate(std::vector<TriangleMesh>{sliver});
  EXPECT_FALSE(degenerate.first_hit({.origin = {1, 0, 0}, .direction = {0, 0, 1}}));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)empty.first_hit({.origin = {nan, 0, 0}}), InputError);
  EXPECT_THROW((void)empty.any_hit({.direction = {0, 0, INFINITY}}), InputError);
}

}  // namespace
}  // namespace sightline::geometry
