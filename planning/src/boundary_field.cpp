// BoundaryDistanceField (motion_visibility.hpp): a DistanceField of one target's occlusion
// boundary, clipped to the workspace grown by the clamp.

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "boundary_field_internal.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/planning/motion_visibility.hpp"

namespace sightline::planning {
namespace {

using Polygon = std::vector<Eigen::Vector3d>;

// The hierarchy's pieces: the clipped triangles, split only where longer than this [m] (measured
// fastest against 0.1, 0.3 and 1 m on the benchmark's edges: small pieces make more, deeper
// leaves, and clipping alone already keeps the boxes small).
constexpr double kTreePieceEdge = 3.0;

// Sutherland-Hodgman: the part of the convex polygon `poly` inside the box (empty if none). The
// new corners lie on the polygon's edges, their clipped coordinate set to the plane exactly.
Polygon clip(Polygon poly, const Eigen::AlignedBox3d& box) {
  Polygon out;
  for (int axis = 0; axis < 3 && !poly.empty(); ++axis) {
    for (const bool upper : {false, true}) {
      const double plane = upper ? box.max()[axis] : box.min()[axis];
      auto inside = [&](const Eigen::Vector3d& v) {
        return upper ? v[axis] <= plane : v[axis] >= plane;
      };
      out.clear();
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Eigen::Vector3d& a = poly[i];
        const Eigen::Vector3d& b = poly[(i + 1) % poly.size()];
        if (inside(a)) out.push_back(a);
        if (inside(a) != inside(b)) {
          const double t = (plane - a[axis]) / (b[axis] - a[axis]);
          Eigen::Vector3d x = a + t * (b - a);
          x[axis] = plane;
          out.push_back(x);
        }
      }
      std::swap(poly, out);
      if (poly.empty()) break;
    }
  }
  return poly;
}

// Halvings of every edge that bring a triangle's longest edge to at most `edge`.
int splits(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
           double edge) {
  const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  int k = 0;
  for (double e = longest; e > edge && k < 30; e *= 0.5) ++k;
  return k;
}

// The triangle (a, b, c) split k times into four (midpoints), appended as pieces.
void subdivide(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, int k,
               geometry::TriangleMesh& out) {
  if (k == 0) {
    const auto n = static_cast<std::uint32_t>(out.vertices.size());
    out.vertices.insert(out.vertices.end(), {a, b, c});
    out.triangles.push_back({n, n + 1, n + 2});
    return;
  }
  const Eigen::Vector3d ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
  subdivide(a, ab, ca, k - 1, out);
  subdivide(ab, b, bc, k - 1, out);
  subdivide(ca, bc, c, k - 1, out);
  subdivide(ab, bc, ca, k - 1, out);
}

}  // namespace

BoundaryDistanceField::BoundaryDistanceField(const geometry::OcclusionBoundary& boundary,
                                             std::size_t target, const Options& options)
    : target_(target),
      workspace_(options.workspace),
      max_distance_(options.max_distance),
      resolution_(options.resolution) {
  const Eigen::AlignedBox3d& w = options.workspace;
  if (w.isEmpty() || !w.min().allFinite() || !w.max().allFinite()) {
    throw InputError("boundary distance field: the workspace box must be finite and not empty");
  }
  if (target >= boundary.targets().size()) {
    throw InputError("boundary distance field: target " + std::to_string(target) +
                     " of a boundary of " + std::to_string(boundary.targets().size()) + " targets");
  }
  DistanceField::Options field_options;
  field_options.resolution = options.resolution;
  field_options.padding = 0.0;  // one cell (DistanceField's minimum)
  field_options.max_distance = options.max_distance;
  field_options.max_bytes = options.max_bytes;
  if (!std::isfinite(options.max_distance)) {
    throw InputError(
        "boundary distance field: max_distance must be finite (it is the clip margin)");
  }
  // DistanceField's own checks of the options, and of the largest grid the clipped pieces can
  // need (the clip box grown by one cell), before anything is allocated.
  const Eigen::AlignedBox3d clip_box(w.min() - Eigen::Vector3d::Constant(options.max_distance),
                                     w.max() + Eigen::Vector3d::Constant(options.max_distance));
  geometry::TriangleMesh corners;
  corners.vertices = {clip_box.min(), clip_box.max(), clip_box.max()};
  corners.triangles = {{0, 1, 2}};
  const std::uint64_t grid_bytes =
      options.grid ? DistanceField::grid_bytes({{&corners}, {}}, field_options) : 0;

  // The target's triangles, clipped; the pieces counted before they are made.
  const geometry::OcclusionBoundary::Surface surface = boundary.surface();
  const auto& components = boundary.components();
  const double piece_edge = 3.0 * options.resolution;
  std::vector<Polygon> clipped;
  std::uint64_t pieces = 0;
  for (std::size_t f = 0; f < surface.mesh.triangles.size(); ++f) {
    if (components[surface.components[f]].target != target) continue;
    Polygon poly =
        clip({surface.mesh.corner(f, 0), surface.mesh.corner(f, 1), surface.mesh.corner(f, 2)},
             clip_box);
    if (poly.size() < 3) continue;
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      pieces += options.grid
                    ? std::uint64_t{1} << (2 * splits(poly[0], poly[k], poly[k + 1], piece_edge))
                    : 0;
      pieces += std::uint64_t{1} << (2 * splits(poly[0], poly[k], poly[k + 1], kTreePieceEdge));
    }
    clipped.push_back(std::move(poly));
  }
  constexpr std::uint64_t kPieceBytes = 3 * sizeof(Eigen::Vector3d) + 3 * sizeof(std::uint32_t);
  if (grid_bytes + pieces * kPieceBytes > options.max_bytes) {
    std::ostringstream m;
    m << "boundary distance field: " << pieces << " pieces at resolution " << options.resolution
      << " m and a grid of " << grid_bytes / (1 << 20) << " MiB need more than the limit of "
      << options.max_bytes / (1 << 20)
      << " MiB: choose a coarser resolution or a smaller workspace";
    throw InputError(m.str());
  }
  if (options.grid) {
    geometry::TriangleMesh mesh;
    for (const Polygon& poly : clipped) {
      for (std::size_t k = 1; k + 1 < poly.size(); ++k)
        subdivide(poly[0], poly[k], poly[k + 1], splits(poly[0], poly[k], poly[k + 1], piece_edge),
                  mesh);
    }
    pieces_ = mesh.triangles.size();
    field_ = DistanceField({{&mesh}, {}}, field_options);
    grid_ = true;
  }
  geometry::TriangleMesh coarse;
  for (const Polygon& poly : clipped) {
    for (std::size_t k = 1; k + 1 < poly.size(); ++k)
      subdivide(poly[0], poly[k], poly[k + 1],
                splits(poly[0], poly[k], poly[k + 1], kTreePieceEdge), coarse);
  }
  build_hierarchy(coarse);
  if (!field_.empty()) {
    origin_ = field_.grid_box().min();
    const auto& n = field_.size();
    cells_ = Eigen::Vector3d(static_cast<double>(n[0]), static_cast<double>(n[1]),
                             static_cast<double>(n[2]));
  }
  const double h = 0.5 * std::sqrt(3.0) * options.resolution;
  // DistanceField stores round_down(min(D, M) - h - 1e-6) as a float: below M - h - 1e-5, D < M
  // and D <= value + h + 1e-5 (float rounding of values under a few metres is below 1e-6).
  unclamped_below_ = options.max_distance - h - 1e-5;
  upper_slack_ = 2.0 * h + 1e-5;
}

namespace {
Eigen::AlignedBox3d box_of(const std::array<Eigen::Vector3d, 3>& t) {
  Eigen::AlignedBox3d b(t[0]);
  b.extend(t[1]);
  b.extend(t[2]);
  return b;
}
}  // namespace

void BoundaryDistanceField::build_hierarchy(const geometry::TriangleMesh& mesh) {
  corners_.resize(mesh.triangles.size());
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    corners_[f] = {mesh.corner(f, 0), mesh.corner(f, 1), mesh.corner(f, 2)};
  if (corners_.empty()) return;
  nodes_.reserve(2 * corners_.size() / kLeafPieces + 2);
  // Median splits along the longest axis of the pieces' centres, depth first.
  auto centre = [&](std::uint32_t i) {
    return (corners_[i][0] + corners_[i][1] + corners_[i][2]) / 3.0;
  };
  std::vector<std::uint32_t> order(corners_.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  auto build = [&](auto&& self, std::uint32_t first, std::uint32_t count) -> void {
    const auto index = static_cast<std::uint32_t>(nodes_.size());
    nodes_.emplace_back();
    Eigen::AlignedBox3d box, centres;
    for (std::uint32_t k = first; k < first + count; ++k) {
      box.extend(box_of(corners_[order[k]]));
      centres.extend(centre(order[k]));
    }
    nodes_[index].box = box;
    if (count <= kLeafPieces) {
      nodes_[index].first = first;
      nodes_[index].count = count;
      return;
    }
    int axis = 0;
    centres.sizes().maxCoeff(&axis);
    const std::uint32_t half = count / 2;
    std::nth_element(
        order.begin() + first, order.begin() + first + half, order.begin() + first + count,
        [&](std::uint32_t a, std::uint32_t b) { return centre(a)[axis] < centre(b)[axis]; });
    self(self, first, half);
    nodes_[index].right = static_cast<std::uint32_t>(nodes_.size());
    self(self, first + half, count - half);
  };
  build(build, 0, static_cast<std::uint32_t>(order.size()));
  std::vector<std::array<Eigen::Vector3d, 3>> sorted(corners_.size());
  for (std::size_t k = 0; k < order.size(); ++k) sorted[k] = corners_[order[k]];
  corners_ = std::move(sorted);
}

bool BoundaryDistanceField::exact_distance(const Eigen::Vector3d& p_W, double below,
                                           double& out) const {
  if (nodes_.empty() || !workspace_.contains(p_W)) return false;
  // Beyond max_distance (less 1 nm for the clipping's rounding) the rest of the boundary may be
  // nearer than the pieces.
  const double limit = std::min(below, max_distance_ - 1e-9);
  double best = limit * limit;  // squared
  bool found = false;
  std::array<std::uint32_t, 64> stack{};
  std::size_t top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (n.box.squaredExteriorDistance(p_W) >= best) continue;
    if (n.count > 0) {
      for (std::uint32_t k = n.first; k < n.first + n.count; ++k) {
        const auto& t = corners_[k];
        const double d = internal::squared_distance_to_triangle(p_W, t[0], t[1], t[2]);
        if (d < best) {
          best = d;
          found = true;
        }
      }
      continue;
    }
    const std::uint32_t left = static_cast<std::uint32_t>(&n - nodes_.data()) + 1;
    const double dl = nodes_[left].box.squaredExteriorDistance(p_W);
    const double dr = nodes_[n.right].box.squaredExteriorDistance(p_W);
    // The nearer child is searched first (pushed last).
    if (dl < dr) {
      if (dr < best) stack[top++] = n.right;
      if (dl < best) stack[top++] = left;
    } else {
      if (dl < best) stack[top++] = left;
      if (dr < best) stack[top++] = n.right;
    }
  }
  if (!found) return false;
  out = std::sqrt(best);
  return true;
}

}  // namespace sightline::planning
