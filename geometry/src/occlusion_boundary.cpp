// Occlusion boundary construction (thesis section 3.5, Algorithms 1-3) and its queries
// (section 4.2). See the header for the exactness argument.

#include "sightline/geometry/occlusion_boundary.hpp"

#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "aabb_internal.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::geometry {
namespace {

using internal::Point3;
using internal::Triangle3;
using FaceKind = OcclusionBoundary::FaceKind;

struct BuiltComponent {
  OcclusionBoundary::Component info;
  std::vector<Triangle3> triangles;  // front faces first, then separating faces, then caps
  std::vector<FaceKind> kinds;
};

struct OccluderEntry {
  Occluder occluder;
  std::vector<BuiltComponent> components;  // for every target, in target order
};

std::string format_point(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s << '(' << p.x() << ", " << p.y() << ", " << p.z() << ')';
  return s.str();
}

// Refuses a target inside or on an occluder: it would have no line of sight at all, and the
// boundary (whose rays start at the target) would be meaningless.
void check_target_outside(const Occluder& occluder, const Eigen::Vector3d& t, std::size_t index) {
  const std::string where = "target " + std::to_string(index) + " " + format_point(t);
  std::vector<Triangle3> triangles;
  for (std::size_t f = 0; f < occluder.mesh.triangles.size(); ++f) {
    triangles.emplace_back(internal::to_cgal(occluder.mesh.corner(f, 0)),
                           internal::to_cgal(occluder.mesh.corner(f, 1)),
                           internal::to_cgal(occluder.mesh.corner(f, 2)));
  }
  internal::TriangleTree tree;
  tree.assign(std::move(triangles));
  if (tree.tree().squared_distance(internal::to_cgal(t)) <= 1e-18) {
    throw InputError(where + " lies on occluder '" + occluder.id + "'");
  }
  if (!is_closed(occluder.mesh)) return;
  CGAL::Surface_mesh<Point3> mesh;
  std::vector<Point3> points;
  for (const auto& v : occluder.mesh.vertices) points.push_back(internal::to_cgal(v));
  std::vector<std::vector<std::size_t>> polygons;
  for (const auto& tri : occluder.mesh.triangles) polygons.push_back({tri[0], tri[1], tri[2]});
  CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, polygons, mesh);
  const CGAL::Side_of_triangle_mesh<CGAL::Surface_mesh<Point3>, internal::Kernel> side(mesh);
  if (side(internal::to_cgal(t)) != CGAL::ON_UNBOUNDED_SIDE) {
    throw InputError(where + " lies inside occluder '" + occluder.id + "'");
  }
}

// Algorithms 1-3 for one occluder and one target.
std::vector<BuiltComponent> build_components(const Occluder& occluder, const Eigen::Vector3d& t_W,
                                             std::size_t target,
                                             const OcclusionBoundary::Options& options) {
  const TriangleMesh& mesh = occluder.mesh;
  const std::size_t face_count = mesh.triangles.size();
  const Point3 t = internal::to_cgal(t_W);
  // Polled every few thousand faces: a large mesh takes seconds.
  auto poll = [&](std::size_t i) {
    if (i % 4096 == 0) throw_if_cancelled(options.cancelled);
  };

  // Front faces (Alg. 2): t strictly on the positive side of the face's plane.
  std::vector<bool> front(face_count);
  for (std::size_t f = 0; f < face_count; ++f) {
    poll(f);
    front[f] = CGAL::orientation(internal::to_cgal(mesh.corner(f, 0)),
                                 internal::to_cgal(mesh.corner(f, 1)),
                                 internal::to_cgal(mesh.corner(f, 2)), t) == CGAL::POSITIVE;
  }

  // Undirected edge -> faces. Faces connect only across edges shared by exactly two faces.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::size_t>> edge_faces;
  auto edge_key = [](std::uint32_t a, std::uint32_t b) {
    return std::pair<std::uint32_t, std::uint32_t>(std::min(a, b), std::max(a, b));
  };
  for (std::size_t f = 0; f < face_count; ++f) {
    poll(f);
    for (int k = 0; k < 3; ++k) {
      const auto& tri = mesh.triangles[f];
      edge_faces[edge_key(tri[static_cast<std::size_t>(k)],
                          tri[static_cast<std::size_t>((k + 1) % 3)])]
          .push_back(f);
    }
  }
  auto neighbour = [&](std::size_t f, std::uint32_t a, std::uint32_t b) -> std::ptrdiff_t {
    const auto& faces = edge_faces.at(edge_key(a, b));
    if (faces.size() != 2) return -1;
    return static_cast<std::ptrdiff_t>(faces[0] == f ? faces[1] : faces[0]);
  };

  // Edge-connected components of the front faces (Alg. 3), in order of their first face.
  std::vector<std::ptrdiff_t> label(face_count, -1);
  std::vector<std::vector<std::size_t>> members;
  for (std::size_t seed = 0; seed < face_count; ++seed) {
    poll(seed);
    if (!front[seed] || label[seed] >= 0) continue;
    const auto id = static_cast<std::ptrdiff_t>(members.size());
    members.emplace_back();
    std::vector<std::size_t> stack{seed};
    label[seed] = id;
    while (!stack.empty()) {
      const std::size_t f = stack.back();
      stack.pop_back();
      members.back().push_back(f);
      const auto& tri = mesh.triangles[f];
      for (int k = 0; k < 3; ++k) {
        const std::ptrdiff_t n = neighbour(f, tri[static_cast<std::size_t>(k)],
                                           tri[static_cast<std::size_t>((k + 1) % 3)]);
        if (n >= 0 && front[static_cast<std::size_t>(n)] &&
            label[static_cast<std::size_t>(n)] < 0) {
          label[static_cast<std::size_t>(n)] = id;
          stack.push_back(static_cast<std::size_t>(n));
        }
      }
    }
    std::sort(members.back().begin(), members.back().end());
  }

  const double R = options.radius;
  auto push_out = [&](const Eigen::Vector3d& x) -> Point3 {
    const Eigen::Vector3d ray = x - t_W;
    return internal::to_cgal(x + R * ray / ray.norm());
  };

  std::vector<BuiltComponent> out;
  for (std::size_t c = 0; c < members.size(); ++c) {
    throw_if_cancelled(options.cancelled);
    BuiltComponent comp;
    comp.info.occluder_id = occluder.id;
    comp.info.target = target;
    for (std::size_t f : members[c]) {
      comp.triangles.emplace_back(internal::to_cgal(mesh.corner(f, 0)),
                                  internal::to_cgal(mesh.corner(f, 1)),
                                  internal::to_cgal(mesh.corner(f, 2)));
      comp.kinds.push_back(FaceKind::front);
    }
    comp.info.front_faces = members[c].size();
    // Exterior edges (edges of exactly one face of the component) give separating faces. The
    // quad runs b -> a so that it is oriented consistently with the front face (outward of the
    // shadow volume).
    for (std::size_t f : members[c]) {
      const auto& tri = mesh.triangles[f];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t ia = tri[static_cast<std::size_t>(k)];
        const std::uint32_t ib = tri[static_cast<std::size_t>((k + 1) % 3)];
        const std::ptrdiff_t n = neighbour(f, ia, ib);
        if (n >= 0 && label[static_cast<std::size_t>(n)] == static_cast<std::ptrdiff_t>(c))
          continue;
        const Eigen::Vector3d& a = mesh.vertices[ia];
        const Eigen::Vector3d& b = mesh.vertices[ib];
        const Point3 a_far = push_out(a), b_far = push_out(b);
        comp.triangles.emplace_back(internal::to_cgal(b), internal::to_cgal(a), a_far);
        comp.triangles.emplace_back(internal::to_cgal(b), a_far, b_far);
        comp.kinds.insert(comp.kinds.end(), 2, FaceKind::separating);
        ++comp.info.separating_faces;
      }
    }
    if (options.caps) {
      for (std::size_t f : members[c]) {
        comp.triangles.emplace_back(push_out(mesh.corner(f, 0)), push_out(mesh.corner(f, 2)),
                                    push_out(mesh.corner(f, 1)));
        comp.kinds.push_back(FaceKind::cap);
      }
      comp.info.cap_faces = members[c].size();
    }
    out.push_back(std::move(comp));
  }
  return out;
}

}  // namespace

struct OcclusionBoundary::Impl {
  Options options;
  std::vector<Eigen::Vector3d> targets;
  std::vector<OccluderEntry> occluders;

  // Flattened over all occluders, rebuilt after every change.
  std::vector<Component> components;
  std::vector<std::uint32_t> triangle_component;  // of all_triangles
  std::vector<FaceKind> triangle_kind;
  internal::TriangleTree all_triangles;
  std::vector<internal::TriangleTree> target_triangles;  // per target, all kinds
  std::vector<internal::TriangleTree> target_front;      // per target, front faces only

  OccluderEntry build(Occluder occluder) const {
    if (occluder.id.empty()) throw InputError("occlusion boundary: an occluder has an empty id");
    throw_if_cancelled(options.cancelled);
    for (std::size_t i = 0; i < targets.size(); ++i) check_target_outside(occluder, targets[i], i);
    OccluderEntry entry;
    for (std::size_t i = 0; i < targets.size(); ++i) {
      throw_if_cancelled(options.cancelled);
      auto built = build_components(occluder, targets[i], i, options);
      std::move(built.begin(), built.end(), std::back_inserter(entry.components));
    }
    entry.occluder = std::move(occluder);
    return entry;
  }

  void flatten() {
    components.clear();
    triangle_component.clear();
    triangle_kind.clear();
    std::vector<Triangle3> all;
    std::vector<std::vector<Triangle3>> per_target(targets.size()), front(targets.size());
    for (const auto& entry : occluders) {
      for (const auto& comp : entry.components) {
        const auto index = static_cast<std::uint32_t>(components.size());
        components.push_back(comp.info);
        for (std::size_t i = 0; i < comp.triangles.size(); ++i) {
          all.push_back(comp.triangles[i]);
          triangle_component.push_back(index);
          triangle_kind.push_back(comp.kinds[i]);
          per_target[comp.info.target].push_back(comp.triangles[i]);
          if (comp.kinds[i] == FaceKind::front)
            front[comp.info.target].push_back(comp.triangles[i]);
        }
      }
    }
    all_triangles.assign(std::move(all));
    target_triangles = std::vector<internal::TriangleTree>(targets.size());
    target_front = std::vector<internal::TriangleTree>(targets.size());
    for (std::size_t i = 0; i < targets.size(); ++i) {
      target_triangles[i].assign(std::move(per_target[i]));
      target_front[i].assign(std::move(front[i]));
    }
  }

  void check_target(std::size_t target) const {
    if (target >= targets.size()) {
      throw InputError("occlusion boundary: target " + std::to_string(target) + " of " +
                       std::to_string(targets.size()));
    }
  }

  Closest closest_result(const internal::TriangleTree::Tree::Point_and_primitive_id& hit,
                         const Eigen::Vector3d& p) const {
    Closest c;
    c.point_W = internal::to_eigen(hit.first);
    c.distance = (c.point_W - p).norm();
    c.triangle = all_triangles.index(hit.second);
    c.component = triangle_component[c.triangle];
    return c;
  }
};

OcclusionBoundary::OcclusionBoundary(std::vector<Occluder> occluders,
                                     std::vector<Eigen::Vector3d> targets_W, const Options& options)
    : impl_(std::make_unique<Impl>()) {
  if (!(options.radius > 0.0) || !std::isfinite(options.radius)) {
    throw InputError("occlusion boundary: radius " + std::to_string(options.radius) +
                     " m must be positive and finite");
  }
  for (std::size_t i = 0; i < targets_W.size(); ++i) {
    if (!targets_W[i].allFinite()) {
      throw InputError("occlusion boundary: target " + std::to_string(i) + " is not finite");
    }
  }
  impl_->options = options;
  impl_->targets = std::move(targets_W);
  for (auto& occluder : occluders) {
    for (const auto& existing : impl_->occluders) {
      if (existing.occluder.id == occluder.id) {
        throw InputError("occlusion boundary: duplicate occluder id '" + occluder.id + "'");
      }
    }
    impl_->occluders.push_back(impl_->build(std::move(occluder)));
  }
  impl_->flatten();
}

OcclusionBoundary::~OcclusionBoundary() = default;
OcclusionBoundary::OcclusionBoundary(OcclusionBoundary&&) noexcept = default;
OcclusionBoundary& OcclusionBoundary::operator=(OcclusionBoundary&&) noexcept = default;

std::size_t OcclusionBoundary::set_occluder(Occluder occluder) {
  OccluderEntry entry = impl_->build(std::move(occluder));
  const std::size_t built = entry.components.size();
  auto it = std::find_if(impl_->occluders.begin(), impl_->occluders.end(),
                         [&](const auto& e) { return e.occluder.id == entry.occluder.id; });
  if (it != impl_->occluders.end()) {
    *it = std::move(entry);
  } else {
    impl_->occluders.push_back(std::move(entry));
  }
  impl_->flatten();
  return built;
}

bool OcclusionBoundary::remove_occluder(std::string_view id) {
  const auto removed =
      std::erase_if(impl_->occluders, [&](const auto& e) { return e.occluder.id == id; });
  if (removed == 0) return false;
  impl_->flatten();
  return true;
}

double OcclusionBoundary::distance(const Eigen::Vector3d& p_W) const {
  // The nearest of the targets' own trees rather than the tree of all: the targets' separating
  // faces (metres long) overlap one another's boxes, so one search over all of them costs more
  // than a search per target (superlinear in the targets; geometry_bench's Classify).
  double squared = std::numeric_limits<double>::infinity();
  for (const auto& tree : impl_->target_triangles) {
    if (!tree.empty())
      squared = std::min(squared, tree.tree().squared_distance(internal::to_cgal(p_W)));
  }
  return std::sqrt(squared);
}

double OcclusionBoundary::distance(const Eigen::Vector3d& p_W, std::size_t target) const {
  impl_->check_target(target);
  const auto& tree = impl_->target_triangles[target];
  if (tree.empty()) return std::numeric_limits<double>::infinity();
  return std::sqrt(tree.tree().squared_distance(internal::to_cgal(p_W)));
}

OcclusionBoundary::Closest OcclusionBoundary::closest(const Eigen::Vector3d& p_W) const {
  if (impl_->all_triangles.empty()) {
    throw InputError("occlusion boundary: closest point asked of an empty boundary");
  }
  return impl_->closest_result(
      impl_->all_triangles.tree().closest_point_and_primitive(internal::to_cgal(p_W)), p_W);
}

OcclusionBoundary::Closest OcclusionBoundary::closest(const Eigen::Vector3d& p_W,
                                                      const Closest& hint) const {
  if (impl_->all_triangles.empty() || hint.triangle >= impl_->all_triangles.triangles().size()) {
    return closest(p_W);
  }
  const internal::TriangleTree::Tree::Point_and_primitive_id start(
      internal::to_cgal(hint.point_W), impl_->all_triangles.iterator(hint.triangle));
  return impl_->closest_result(
      impl_->all_triangles.tree().closest_point_and_primitive(internal::to_cgal(p_W), start), p_W);
}

bool OcclusionBoundary::visible(const Eigen::Vector3d& p_W, std::size_t target) const {
  impl_->check_target(target);
  const auto& tree = impl_->target_front[target];
  const Eigen::Vector3d& t = impl_->targets[target];
  if (tree.empty() || p_W == t) return true;
  return !tree.tree().do_intersect(
      internal::Segment3(internal::to_cgal(p_W), internal::to_cgal(t)));
}

std::size_t OcclusionBoundary::shadow_depth(const Eigen::Vector3d& p_W, std::size_t target) const {
  impl_->check_target(target);
  const auto& tree = impl_->target_front[target];
  const Eigen::Vector3d& t = impl_->targets[target];
  if (tree.empty() || p_W == t) return 0;
  return tree.tree().number_of_intersected_primitives(
      internal::Segment3(internal::to_cgal(p_W), internal::to_cgal(t)));
}

std::vector<OcclusionBoundary::Crossing> OcclusionBoundary::crossings(
    const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W) const {
  std::vector<Crossing> out;
  if (impl_->all_triangles.empty() || a_W == b_W) return out;
  using Tree = internal::TriangleTree::Tree;
  std::vector<Tree::Intersection_and_primitive_id<internal::Segment3>::Type> hits;
  impl_->all_triangles.tree().all_intersections(
      internal::Segment3(internal::to_cgal(a_W), internal::to_cgal(b_W)), std::back_inserter(hits));
  const Eigen::Vector3d ab = b_W - a_W;
  for (const auto& [object, id] : hits) {
    Eigen::Vector3d x;
    if (const auto* point = boost::get<Point3>(&object)) {
      x = internal::to_eigen(*point);
    } else if (const auto* seg = boost::get<internal::Segment3>(&object)) {
      // The segment lies in the triangle's plane: report where it first touches it.
      const Eigen::Vector3d s0 = internal::to_eigen(seg->source()),
                            s1 = internal::to_eigen(seg->target());
      x = (s0 - a_W).dot(ab) <= (s1 - a_W).dot(ab) ? s0 : s1;
    } else {
      continue;
    }
    const std::size_t triangle = impl_->all_triangles.index(id);
    Crossing c;
    c.s = std::clamp((x - a_W).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    c.point_W = x;
    c.component = impl_->triangle_component[triangle];
    c.kind = impl_->triangle_kind[triangle];
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(), [](const Crossing& l, const Crossing& r) {
    return l.s != r.s ? l.s < r.s : l.component < r.component;
  });
  return out;
}

OcclusionBoundary::Stats OcclusionBoundary::stats() const {
  Stats s;
  s.occluders = impl_->occluders.size();
  s.targets = impl_->targets.size();
  s.components = impl_->components.size();
  for (const auto& c : impl_->components) {
    s.front_faces += c.front_faces;
    s.separating_faces += c.separating_faces;
    s.cap_faces += c.cap_faces;
  }
  s.triangles = s.front_faces + 2 * s.separating_faces + s.cap_faces;
  return s;
}

const std::vector<OcclusionBoundary::Component>& OcclusionBoundary::components() const {
  return impl_->components;
}
const std::vector<Eigen::Vector3d>& OcclusionBoundary::targets() const { return impl_->targets; }
const OcclusionBoundary::Options& OcclusionBoundary::options() const { return impl_->options; }

OcclusionBoundary::Surface OcclusionBoundary::surface() const {
  Surface out;
  const auto& triangles = impl_->all_triangles.triangles();
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const auto base = static_cast<std::uint32_t>(out.mesh.vertices.size());
    for (int k = 0; k < 3; ++k)
      out.mesh.vertices.push_back(internal::to_eigen(triangles[f].vertex(k)));
    out.mesh.triangles.push_back({base, base + 1, base + 2});
  }
  out.kinds = impl_->triangle_kind;
  out.components = impl_->triangle_component;
  return out;
}

}  // namespace sightline::geometry
