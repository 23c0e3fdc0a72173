// BoundaryDistanceGrid (motion_visibility.hpp): exact distances to one target's occlusion
// boundary at cell centres, filled on first use.

#include <atomic>
#include <cmath>
#include <limits>
#include <string>

#include "sightline/geometry/error.hpp"
#include "sightline/planning/motion_visibility.hpp"

namespace sightline::planning {

struct BoundaryDistanceGrid::Cells {
  explicit Cells(std::size_t n) : value(n) {
    for (auto& v : value) v.store(-1.0, std::memory_order_relaxed);
  }
  std::vector<std::atomic<double>> value;  // d(c) [m]; -1: not computed yet
};

BoundaryDistanceGrid::BoundaryDistanceGrid(const geometry::OcclusionBoundary& boundary,
                                           std::size_t target, const Options& options)
    : boundary_(boundary), target_(target), resolution_(options.resolution) {
  const Eigen::AlignedBox3d& box = options.box;
  if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite()) {
    throw InputError("boundary distance grid: the box must be finite and not empty");
  }
  if (!(resolution_ > 0.0) || !std::isfinite(resolution_)) {
    throw InputError("boundary distance grid: resolution " + std::to_string(resolution_) +
                     " must be positive");
  }
  origin_ = box.min();
  double cells = 1.0;
  for (int k = 0; k < 3; ++k) {
    size_[static_cast<std::size_t>(k)] = std::max<std::int64_t>(
        1, static_cast<std::int64_t>(std::ceil((box.max()[k] - box.min()[k]) / resolution_)));
    cells *= static_cast<double>(size_[static_cast<std::size_t>(k)]);
  }
  if (cells > static_cast<double>(std::int64_t{1} << 27)) {
    throw InputError("boundary distance grid: " + std::to_string(cells) +
                     " cells are too many (at most 2^27); use a coarser resolution");
  }
  cells_ = std::make_unique<Cells>(static_cast<std::size_t>(cells));
}

BoundaryDistanceGrid::~BoundaryDistanceGrid() = default;

bool BoundaryDistanceGrid::bounds(const Eigen::Vector3d& p_W, Bounds& out) const {
  const Eigen::Vector3d u = (p_W - origin_) / resolution_;
  const double fx = std::floor(u.x()), fy = std::floor(u.y()), fz = std::floor(u.z());
  if (!(fx >= 0 && fy >= 0 && fz >= 0 && fx < static_cast<double>(size_[0]) &&
        fy < static_cast<double>(size_[1]) && fz < static_cast<double>(size_[2]))) {
    return false;
  }
  const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy),
             k = static_cast<std::int64_t>(fz);
  const Eigen::Vector3d c = origin_ + resolution_ * Eigen::Vector3d(fx + 0.5, fy + 0.5, fz + 0.5);
  auto& cell = cells_->value[static_cast<std::size_t>((k * size_[1] + j) * size_[0] + i)];
  double d = cell.load(std::memory_order_relaxed);
  if (d < 0.0) {
    d = boundary_.distance(c, target_);
    cell.store(d, std::memory_order_relaxed);
  }
  // 1e-9 m of slack for the rounding of |p - c| and of the distances themselves.
  const double r = (p_W - c).norm() + 1e-9;
  out.lower = std::max(0.0, d - r);
  out.upper = d + r;
  return true;
}

std::size_t BoundaryDistanceGrid::filled() const {
  std::size_t n = 0;
  for (const auto& v : cells_->value) n += v.load(std::memory_order_relaxed) >= 0.0 ? 1u : 0u;
  return n;
}

}  // namespace sightline::planning
