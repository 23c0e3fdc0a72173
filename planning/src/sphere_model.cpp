// Covering spheres of link geometry; the construction and its guarantee are in the header.

#include "sightline/planning/sphere_model.hpp"

#include <algorithm>
#include <cmath>
#include <istream>
#include <map>
#include <ostream>
#include <sstream>
#include <tuple>

#include "binary_io.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/mesh_io.hpp"

namespace sightline::planning {
namespace {

constexpr char kMagic[8] = {'S', 'L', 'S', 'P', 'H', 'E', 'R', 'E'};
constexpr std::uint32_t kVersion = 1;
constexpr double kMargin = 1e-9;  // [m] rounding margin on every radius

void check_options(const SphereCoverOptions& o) {
  if (!std::isfinite(o.cell) || o.cell <= 0) {
    std::ostringstream m;
    m << "sphere cover cell " << o.cell << " m: must be finite and positive";
    throw InputError(m.str());
  }
  if (o.max_spheres == 0) throw InputError("sphere cover: max_spheres must be at least 1");
}

struct Triangle {
  Eigen::Vector3d a, b, c;
};

// Splits at edge midpoints until no edge is longer than `edge` (the four pieces cover the
// triangle).
void split(const Triangle& t, double edge, std::vector<Triangle>& out, int depth = 0) {
  const double longest = std::max({(t.b - t.a).norm(), (t.c - t.b).norm(), (t.a - t.c).norm()});
  if (longest <= edge || depth >= 12) {
    out.push_back(t);
    return;
  }
  const Eigen::Vector3d ab = 0.5 * (t.a + t.b), bc = 0.5 * (t.b + t.c), ca = 0.5 * (t.c + t.a);
  split({t.a, ab, ca}, edge, out, depth + 1);
  split({ab, t.b, bc}, edge, out, depth + 1);
  split({ca, bc, t.c}, edge, out, depth + 1);
  split({ab, bc, ca}, edge, out, depth + 1);
}

// The smallest-box-centred sphere through a group of points, and its inflation figure.
void close_group(const std::vector<Eigen::Vector3d>& points, LinkSpheres& out) {
  Eigen::AlignedBox3d box;
  for (const auto& p : points) box.extend(p);
  const Eigen::Vector3d centre = box.center();
  double radius = 0.0, nearest = std::numeric_limits<double>::infinity();
  for (const auto& p : points) {
    const double d = (p - centre).norm();
    radius = std::max(radius, d);
    nearest = std::min(nearest, d);
  }
  out.spheres.push_back({centre, radius + kMargin});
  out.inflation = std::max(out.inflation, radius + kMargin + nearest);
}

void append(LinkSpheres& to, const LinkSpheres& from) {
  to.spheres.insert(to.spheres.end(), from.spheres.begin(), from.spheres.end());
  to.inflation = std::max(to.inflation, from.inflation);
}

// Boxes [lo, hi] in the shape frame G split into sub-boxes of edge <= cell; `keep` drops those
// holding no point of the shape. Spheres circumscribe the sub-boxes, placed by X_LG.
template <typename Keep>
LinkSpheres cover_box_cells(const Eigen::Isometry3d& X_LG, const Eigen::Vector3d& lo,
                            const Eigen::Vector3d& hi, double cell, const Keep& keep) {
  LinkSpheres out;
  const Eigen::Vector3d size = hi - lo;
  std::array<int, 3> n{};
  for (int a = 0; a < 3; ++a)
    n[static_cast<std::size_t>(a)] = std::max(1, static_cast<int>(std::ceil(size[a] / cell)));
  const Eigen::Vector3d step(size.x() / n[0], size.y() / n[1], size.z() / n[2]);
  const double radius = 0.5 * step.norm() + kMargin;
  for (int i = 0; i < n[0]; ++i) {
    for (int j = 0; j < n[1]; ++j) {
      for (int k = 0; k < n[2]; ++k) {
        const Eigen::Vector3d sub_lo = lo + step.cwiseProduct(Eigen::Vector3d(i, j, k));
        const Eigen::Vector3d sub_hi = sub_lo + step;
        if (!keep(sub_lo, sub_hi)) continue;
        out.spheres.push_back({X_LG * (0.5 * (sub_lo + sub_hi)), radius});
        // Every sub-box kept holds a point of the shape, at most the full diagonal away.
        out.inflation = std::max(out.inflation, 2 * radius);
      }
    }
  }
  return out;
}

LinkSpheres cover_with_cell(const CollisionShape& shape, const geometry::TriangleMesh& mesh_L,
                            double cell) {
  switch (shape.kind) {
    case CollisionShape::Kind::box: {
      const Eigen::Vector3d half = 0.5 * shape.size;
      return cover_box_cells(shape.X_LG, -half, half, cell,
                             [](const Eigen::Vector3d&, const Eigen::Vector3d&) { return true; });
    }
    case CollisionShape::Kind::cylinder: {
      const double r = shape.size.x(), half = 0.5 * shape.size.y();
      return cover_box_cells(shape.X_LG, Eigen::Vector3d(-r, -r, -half),
                             Eigen::Vector3d(r, r, half), cell,
                             [r](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
                               // The sub-box's nearest point to the axis, in the xy plane.
                               const double x = std::clamp(0.0, lo.x(), hi.x());
                               const double y = std::clamp(0.0, lo.y(), hi.y());
                               return std::hypot(x, y) <= r;
                             });
    }
    case CollisionShape::Kind::sphere: {
      LinkSpheres out;
      out.spheres.push_back({shape.X_LG.translation(), shape.size.x() + kMargin});
      return out;
    }
    case CollisionShape::Kind::mesh: {
      std::vector<Triangle> pieces;
      for (std::size_t f = 0; f < mesh_L.triangles.size(); ++f)
        split({mesh_L.corner(f, 0), mesh_L.corner(f, 1), mesh_L.corner(f, 2)}, cell, pieces);
      std::map<std::tuple<long, long, long>, std::vector<Eigen::Vector3d>> groups;
      for (const auto& t : pieces) {
        const Eigen::Vector3d g = (t.a + t.b + t.c) / (3 * cell);
        auto& group = groups[{std::lround(std::floor(g.x())), std::lround(std::floor(g.y())),
                              std::lround(std::floor(g.z()))}];
        group.insert(group.end(), {t.a, t.b, t.c});
      }
      LinkSpheres out;
      for (const auto& [key, points] : groups) close_group(points, out);
      return out;
    }
  }
  return {};
}

void hash_robot(detail::Hasher& h, const RobotModel& robot, const SphereCoverOptions& o,
                const std::vector<std::vector<geometry::TriangleMesh>>& meshes) {
  h.text("sightline sphere model");
  h.pod(kVersion);
  h.pod(o.cell);
  h.pod(o.max_spheres);
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    const auto& link = robot.links()[l];
    h.text(link.name);
    h.pod(link.collision.size());
    for (std::size_t s = 0; s < link.collision.size(); ++s) {
      const auto& shape = link.collision[s];
      h.pod(static_cast<int>(shape.kind));
      h.isometry(shape.X_LG);
      h.bytes(shape.size.data(), 3 * sizeof(double));
      const auto& mesh = meshes[l][s];
      h.pod(mesh.triangles.size());
      for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
        for (int k = 0; k < 3; ++k) h.bytes(mesh.corner(f, k).data(), 3 * sizeof(double));
      }
    }
  }
}

}  // namespace

std::vector<std::vector<geometry::TriangleMesh>> read_link_meshes(const RobotModel& robot) {
  std::vector<std::vector<geometry::TriangleMesh>> out(robot.links().size());
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    for (const auto& shape : robot.links()[l].collision) {
      geometry::TriangleMesh mesh;
      if (shape.kind == CollisionShape::Kind::mesh) {
        mesh = geometry::read_mesh(shape.mesh_file).mesh;
        for (auto& v : mesh.vertices) v = shape.X_LG * shape.mesh_scale.cwiseProduct(v);
      }
      out[l].push_back(std::move(mesh));
    }
  }
  return out;
}

LinkSpheres cover_shape(const CollisionShape& shape, const geometry::TriangleMesh& mesh_L,
                        const SphereCoverOptions& options) {
  check_options(options);
  return cover_with_cell(shape, mesh_L, options.cell);
}

LinkSpheres cover_mesh(const geometry::TriangleMesh& mesh_L, const SphereCoverOptions& options) {
  CollisionShape shape;
  shape.kind = CollisionShape::Kind::mesh;
  return cover_shape(shape, mesh_L, options);
}

LinkSpheres cover_link(const std::vector<CollisionShape>& shapes,
                       const std::vector<geometry::TriangleMesh>& meshes_L,
                       const SphereCoverOptions& options) {
  check_options(options);
  if (meshes_L.size() != shapes.size())
    throw InputError("sphere cover: one mesh (possibly empty) per collision shape is needed");
  LinkSpheres out;
  for (double cell = options.cell;; cell *= 1.25) {
    out = {};
    for (std::size_t s = 0; s < shapes.size(); ++s)
      append(out, cover_with_cell(shapes[s], meshes_L[s], cell));
    // Spheres of the shapes themselves cannot be merged: a link of more sphere shapes than the
    // limit keeps them all.
    std::size_t floor_count = 0;
    for (const auto& shape : shapes) floor_count += shape.kind == CollisionShape::Kind::sphere;
    if (out.spheres.size() <= std::max(options.max_spheres, floor_count) || cell > 1e3) break;
  }
  return out;
}

namespace {
void check_meshes(const RobotModel& robot, const LinkMeshes& meshes_L) {
  bool ok = meshes_L.size() == robot.links().size();
  for (std::size_t l = 0; ok && l < meshes_L.size(); ++l)
    ok = meshes_L[l].size() == robot.links()[l].collision.size();
  if (!ok)
    throw InputError("sphere model: one mesh (possibly empty) per collision shape is needed");
}
}  // namespace

SphereModel make_sphere_model(const RobotModel& robot, const LinkMeshes& meshes_L,
                              const SphereCoverOptions& options) {
  check_options(options);
  check_meshes(robot, meshes_L);
  SphereModel model;
  model.fingerprint = sphere_model_fingerprint(robot, meshes_L, options);
  for (std::size_t l = 0; l < robot.links().size(); ++l)
    model.links.push_back(cover_link(robot.links()[l].collision, meshes_L[l], options));
  return model;
}

SphereModel make_sphere_model(const RobotModel& robot, const SphereCoverOptions& options) {
  check_options(options);
  return make_sphere_model(robot, read_link_meshes(robot), options);
}

std::uint64_t sphere_model_fingerprint(const RobotModel& robot, const LinkMeshes& meshes_L,
                                       const SphereCoverOptions& options) {
  check_options(options);
  check_meshes(robot, meshes_L);
  detail::Hasher h;
  hash_robot(h, robot, options, meshes_L);
  return h.value();
}

std::uint64_t sphere_model_fingerprint(const RobotModel& robot, const SphereCoverOptions& options) {
  check_options(options);
  return sphere_model_fingerprint(robot, read_link_meshes(robot), options);
}

void write_sphere_model(std::ostream& out, const SphereModel& model) {
  detail::CheckedWriter w(out, kMagic, kVersion, model.fingerprint);
  w.pod(static_cast<std::uint64_t>(model.links.size()));
  for (const auto& link : model.links) {
    w.pod(link.inflation);
    w.pod(static_cast<std::uint64_t>(link.spheres.size()));
    for (const auto& s : link.spheres) {
      for (int a = 0; a < 3; ++a) w.pod(s.p_LC[a]);
      w.pod(s.radius);
    }
  }
  w.finish();
}

SphereModel read_sphere_model(std::istream& in, const std::string& source, std::uint64_t expected) {
  detail::CheckedReader r(in, source, "sphere model", kMagic, kVersion, expected);
  SphereModel model;
  model.fingerprint = r.fingerprint();
  const auto links = r.pod<std::uint64_t>();
  // Each link takes at least 16 bytes, each sphere 32: the counts are checked against the file
  // before anything is allocated for them.
  if (links > r.body_left() / 16) throw r.fail("has an impossible link count");
  for (std::uint64_t l = 0; l < links; ++l) {
    LinkSpheres link;
    r.get(link.inflation);
    const auto n = r.pod<std::uint64_t>();
    if (n > r.body_left() / 32) throw r.fail("has an impossible sphere count");
    if (!std::isfinite(link.inflation) || link.inflation < 0)
      throw r.fail("has an inflation that is not finite and non-negative");
    link.spheres.reserve(n);
    for (std::uint64_t i = 0; i < n; ++i) {
      Sphere s;
      for (int a = 0; a < 3; ++a) r.get(s.p_LC[a]);
      r.get(s.radius);
      if (!s.p_LC.allFinite() || !std::isfinite(s.radius) || s.radius < 0)
        throw r.fail("has a sphere that is not finite");
      link.spheres.push_back(s);
    }
    model.links.push_back(std::move(link));
  }
  r.finish();
  return model;
}

}  // namespace sightline::planning
