#include "sightline/geometry/ray_caster.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "aabb_internal.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::geometry {
namespace {

struct Corners {
  Eigen::Vector3d a, e1, e2;  // corner a, edges b - a and c - a
};

// Möller–Trumbore on the closed triangle: the ray parameter of the hit, if any in
// [ray.t_min, t_max]. det == 0 is a ray parallel to the face (or a degenerate face).
std::optional<double> intersect(const Corners& tri, const Ray& ray, double t_max) {
  const Eigen::Vector3d p = ray.direction.cross(tri.e2);
  const double det = tri.e1.dot(p);
  if (det == 0.0) return std::nullopt;
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = ray.origin - tri.a;
  const double u = s.dot(p) * inv;
  if (u < 0.0 || u > 1.0) return std::nullopt;
  const Eigen::Vector3d q = s.cross(tri.e1);
  const double v = ray.direction.dot(q) * inv;
  if (v < 0.0 || u + v > 1.0) return std::nullopt;
  const double t = tri.e2.dot(q) * inv;
  if (t < ray.t_min || t > t_max) return std::nullopt;
  return t;
}

// The ray's entry parameter into the box padded by a little more than rounding, if the ray meets
// it within [ray.t_min, t_max]. Padded so that flat boxes (an axis-aligned wall) and rounding
// never lose a hit the exact test would find: the box only prunes.
std::optional<double> entry(const CGAL::Bbox_3& box, const Ray& ray, const Eigen::Vector3d& inv,
                            double t_max) {
  double t0 = ray.t_min, t1 = t_max;
  for (int k = 0; k < 3; ++k) {
    const double pad = 1e-9 * (1.0 + std::abs(box.min(k)) + std::abs(box.max(k)));
    const double lo = box.min(k) - pad, hi = box.max(k) + pad;
    double near = (lo - ray.origin[k]) * inv[k], far = (hi - ray.origin[k]) * inv[k];
    if (std::isnan(near) || std::isnan(far)) {  // parallel to the slab, origin on its plane
      if (ray.origin[k] < lo || ray.origin[k] > hi) return std::nullopt;
      continue;
    }
    if (near > far) std::swap(near, far);
    t0 = std::max(t0, near);
    t1 = std::min(t1, far);
    if (t0 > t1) return std::nullopt;
  }
  return t0;
}

using Primitive = internal::TriangleTree::Primitive;

// CGAL AABB-tree traversal traits shared by both queries: the Möller–Trumbore test on the
// primitives, the padded slab test on the nodes (nearer child first), the search bounded by the
// best hit so far.
class Search {
 public:
  using Priority = double;  // larger is visited first: minus the entry parameter

  Search(const Ray& ray, const std::vector<Corners>& corners, const internal::TriangleTree& tree,
         const std::vector<std::size_t>& offsets, const RayCaster::HitFilter* any)
      : ray_(ray),
        inv_(ray.direction.cwiseInverse()),
        corners_(corners),
        tree_(tree),
        offsets_(offsets),
        any_(any) {}

  [[nodiscard]] bool go_further() const { return !(any_ != nullptr && best_); }

  void intersection(const Ray& ray, const Primitive& primitive) {
    const std::size_t index = tree_.index(primitive.id());
    const auto t = intersect(corners_[index], ray, bound());
    if (!t) return;
    if (best_ && (*t > best_->distance || (*t == best_->distance && index > best_index_))) return;
    const auto mesh = static_cast<std::size_t>(
        std::upper_bound(offsets_.begin(), offsets_.end(), index) - offsets_.begin() - 1);
    const RayHit hit{.distance = *t, .mesh = mesh, .triangle = index - offsets_[mesh]};
    if (any_ != nullptr && *any_ && !(*any_)(hit)) return;
    best_ = hit;
    best_index_ = index;
  }

  template <typename Node>
  [[nodiscard]] bool do_intersect(const Ray& ray, const Node& node) const {
    return entry(node.bbox(), ray, inv_, bound()).has_value();
  }

  template <typename Node>
  [[nodiscard]] std::pair<bool, Priority> do_intersect_with_priority(const Ray& ray,
                                                                     const Node& node) const {
    const auto t = entry(node.bbox(), ray, inv_, bound());
    return {t.has_value(), t ? -*t : 0.0};
  }

  [[nodiscard]] const std::optional<RayHit>& best() const { return best_; }

 private:
  // A later hit must be no farther than the best so far (ties are decided by index). An any-hit
  // search with a filter keeps the whole range: a nearer rejected face must not hide a farther
  // accepted one.
  [[nodiscard]] double bound() const { return best_ ? best_->distance : ray_.t_max; }

  const Ray& ray_;
  Eigen::Vector3d inv_;
  const std::vector<Corners>& corners_;
  const internal::TriangleTree& tree_;
  const std::vector<std::size_t>& offsets_;
  const RayCaster::HitFilter* any_;  // null: first hit
  std::optional<RayHit> best_;
  std::size_t best_index_ = 0;
};

void check_ray(const Ray& ray) {
  if (!ray.origin.allFinite() || !ray.direction.allFinite()) {
    throw InputError("RayCaster: the ray's origin and direction must be finite");
  }
}

}  // namespace

struct RayCaster::Impl {
  internal::TriangleTree tree;
  std::vector<Corners> corners;      // per triangle, in the tree's order
  std::vector<std::size_t> offsets;  // index of each mesh's first triangle
};

RayCaster::RayCaster(std::span<const TriangleMesh> meshes) : impl_(std::make_unique<Impl>()) {
  std::vector<internal::Triangle3> triangles;
  for (const auto& mesh : meshes) {
    impl_->offsets.push_back(triangles.size());
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
      const Eigen::Vector3d& a = mesh.corner(f, 0);
      const Eigen::Vector3d& b = mesh.corner(f, 1);
      const Eigen::Vector3d& c = mesh.corner(f, 2);
      triangles.emplace_back(internal::to_cgal(a), internal::to_cgal(b), internal::to_cgal(c));
      impl_->corners.push_back({a, b - a, c - a});
    }
  }
  impl_->tree.assign(std::move(triangles));
}

RayCaster::~RayCaster() = default;
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;

std::optional<RayHit> RayCaster::first_hit(const Ray& ray) const {
  check_ray(ray);
  Search search(ray, impl_->corners, impl_->tree, impl_->offsets, nullptr);
  impl_->tree.tree().traversal_with_priority(ray, search);
  return search.best();
}

bool RayCaster::any_hit(const Ray& ray, const HitFilter& accept) const {
  check_ray(ray);
  Search search(ray, impl_->corners, impl_->tree, impl_->offsets, &accept);
  impl_->tree.tree().traversal(ray, search);
  return search.best().has_value();
}

std::size_t RayCaster::size() const { return impl_->corners.size(); }

}  // namespace sightline::geometry
