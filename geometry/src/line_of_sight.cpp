#include "sightline/geometry/line_of_sight.hpp"

#include "aabb_internal.hpp"

namespace sightline::geometry {

struct LineOfSightOracle::Impl {
  internal::TriangleTree two_sided;  // faces of closed occluders: any hit blocks
  internal::TriangleTree one_sided;  // faces of open occluders: only front-facing hits block
};

LineOfSightOracle::LineOfSightOracle(const std::vector<Occluder>& occluders)
    : impl_(std::make_unique<Impl>()) {
  std::vector<internal::Triangle3> two_sided, one_sided;
  for (const auto& occluder : occluders) {
    auto& out = is_closed(occluder.mesh) ? two_sided : one_sided;
    for (std::size_t f = 0; f < occluder.mesh.triangles.size(); ++f) {
      out.emplace_back(internal::to_cgal(occluder.mesh.corner(f, 0)),
                       internal::to_cgal(occluder.mesh.corner(f, 1)),
                       internal::to_cgal(occluder.mesh.corner(f, 2)));
    }
  }
  impl_->two_sided.assign(std::move(two_sided));
  impl_->one_sided.assign(std::move(one_sided));
}

LineOfSightOracle::~LineOfSightOracle() = default;
LineOfSightOracle::LineOfSightOracle(LineOfSightOracle&&) noexcept = default;
LineOfSightOracle& LineOfSightOracle::operator=(LineOfSightOracle&&) noexcept = default;

bool LineOfSightOracle::occluded(const Eigen::Vector3d& p_W,
                                 const Eigen::Vector3d& target_W) const {
  if (p_W == target_W) return false;
  const internal::Segment3 segment(internal::to_cgal(p_W), internal::to_cgal(target_W));
  if (!impl_->two_sided.empty() && impl_->two_sided.tree().do_intersect(segment)) return true;
  if (impl_->one_sided.empty()) return false;
  std::vector<internal::TriangleTree::Iterator> hits;
  impl_->one_sided.tree().all_intersected_primitives(segment, std::back_inserter(hits));
  const internal::Point3 t = internal::to_cgal(target_W);
  for (const auto& it : hits) {
    if (CGAL::orientation(it->vertex(0), it->vertex(1), it->vertex(2), t) == CGAL::POSITIVE) {
      return true;
    }
  }
  return false;
}

}  // namespace sightline::geometry
