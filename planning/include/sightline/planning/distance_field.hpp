#pragma once
/// @file
/// A conservative distance field of the environment: a dense voxel grid whose every query
/// returns a LOWER BOUND of the Euclidean distance from a point to the nearest obstacle (mesh
/// triangles and axis-aligned boxes such as an octree's occupied leaves). The collision checker
/// (collision.hpp) tests the robot's covering spheres (sphere_model.hpp) against it, so that
/// most states and motions are settled without FCL.
///
/// Construction (P. F. Felzenszwalb and D. P. Huttenlocher, "Distance Transforms of Sampled
/// Functions", Theory of Computing 8, 2012, for the exact transform):
/// 1. The grid: cubic cells of edge s over the obstacles' bounding box B grown by the padding
///    (at least one cell), its corners on the lattice of multiples of s (so that the grids of two
///    scenes share their cells where they overlap), centres c_i = s (n_i + 1/2) for the lattice
///    index n_i; h = s sqrt(3) / 2 is half the cell diagonal.
/// 2. Marking: cell i is marked when d(c_i, O) <= h, with the exact point-triangle or point-box
///    distance, visiting only the cells of each primitive's bounding box grown by h.
/// 3. D(c) = min over marked centres m of |c - m|: the exact Euclidean distance transform
///    between cell centres (squared distances in cell units are integers, computed exactly).
/// 4. Stored per cell: L(c) = min(D(c), M) - h - eps (eps = 1e-6 m covers rounding to float;
///    M = Options::max_distance, 0.4 m by default). Clamping only lowers the bound.
/// 5. Query: lb(p) = max(0, L(c) - |p - c|) for c the centre of the cell holding p; outside the
///    grid lb(p) = the distance from p to B.
///
/// Proof that lb(p) <= d(p, O) for every point p. Take any obstacle point x. It lies in B, so
/// in some cell j (the grid covers B), and |x - c_j| <= h; hence d(c_j, O) <= h and j is marked.
/// Then |p - x| >= |p - c_j| - |c_j - x| >= (|c - c_j| - |p - c|) - h >= D(c) - |p - c| - h,
/// using the triangle inequality twice and D(c) <= |c - c_j| (j marked). Minimising over x gives
/// d(p, O) >= D(c) - h - |p - c| >= lb(p). Outside the grid, p is outside B, and every obstacle
/// point is inside B, so d(p, O) >= d(p, B). The bound is loose by at most 4 h near obstacles
/// (since d(c_m, O) <= h for marked m, D(c) >= d(c, O) - h, so lb(p) >= d(p, O) - 2 h - 2|p - c|):
/// about 7 cm at the default 2 cm cells, which the checker's exact fallback absorbs.
///
/// Obstacles are surfaces (triangles) and solid boxes, as FCL sees them: FCL reports a mesh
/// collision when surfaces intersect, so the distance to the surface is what matters.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

#include "sightline/geometry/mesh.hpp"

namespace sightline::planning {

/// What a distance field is built from, in the world frame W.
struct FieldObstacles {
  std::vector<const geometry::TriangleMesh*> meshes;  ///< not owned; non-null
  std::vector<Eigen::AlignedBox3d> boxes;             ///< solid boxes (octree occupied leaves)
};

class DistanceField {
 public:
  /// The default clamp [m]: no sphere clearance the motion checks use exceeds it by much, and
  /// a change recomputes a few metres around it at most.
  static constexpr double kDefaultMaxDistance = 0.4;

  struct Options {
    double resolution = 0.02;  ///< [m] cell edge; finite and > 0
    double padding = 0.25;     ///< [m] grid margin around the obstacles (at least one cell)
    /// Refuse to build a grid needing more memory than this [bytes] (4 bytes per cell, during
    /// the build and after).
    std::uint64_t max_bytes = std::uint64_t{2} << 30;
    /// [m] D(c) is clamped to this (stored: min(D(c), max_distance) - h - eps, still a lower
    /// bound). A finite value (at least the resolution) makes local updates possible
    /// (updated()): a change then affects only the cells within max_distance of it. Infinity
    /// keeps every distance (session 7's field). The default, kDefaultMaxDistance, was chosen by
    /// measuring roadmap builds (bench/RESULTS.md, issue 16).
    double max_distance = kDefaultMaxDistance;
  };

  /// A group of obstacle primitives and what the field records of it, so that a later scene's
  /// obstacles can be diffed against the ones a field was built from (updated(now, options)):
  /// one per mesh, and one per chunk of kPartChunk metres of the solid boxes (the octree's
  /// occupied leaves, grouped by the chunk holding their centre).
  struct Part {
    std::uint64_t digest = 0;  ///< of the primitives (triangle corners, box corners)
    Eigen::AlignedBox3d box;   ///< their bounding box
  };
  static constexpr double kPartChunk = 0.25;  ///< [m]

  /// What updated() did.
  struct UpdateStats {
    bool local = false;                ///< false: built anew (see updated())
    std::uint64_t cells_computed = 0;  ///< cells of the transforms' windows
    std::uint64_t cells_written = 0;   ///< cells whose value was replaced
  };

  /// An empty field: no obstacles, every lower bound infinite.
  DistanceField() = default;

  /// Builds the field (see the file comment). Throws InputError naming the option when the
  /// resolution is not finite and positive, the padding negative or not finite, or the grid
  /// would need more than Options::max_bytes (before allocating; the message gives the size).
  DistanceField(const FieldObstacles& obstacles, const Options& options);

  /// The field of the obstacles `now`, made from this one by recomputing only the cells a change
  /// can affect. `changed` must hold the bounding box of every primitive (mesh triangle, box)
  /// that was removed from or added to the obstacles since this field was built (a moved one is
  /// both). Equal bit for bit to DistanceField(now, options) (tested), because with a finite
  /// max_distance M a cell farther than M from every changed cell keeps its clamped value, and
  /// the value of a cell within M of a change depends only on the marked cells within M of it:
  /// per changed box, the cells within h of it (R) are marked anew, the transform runs over R
  /// grown by 2M (marks outside R read back from the field: a cell is marked exactly when its
  /// stored value is negative, as D is 0 there and at least one cell edge elsewhere), and only R
  /// grown by M is written back. When the obstacles' bounding box changed, the new grid is
  /// another one of the same lattice: the cells both grids share are kept, and the new grid's
  /// others are one more changed region (unmarked until marked anew). The changed regions are
  /// first merged where that shrinks the work (a merged region is larger, and still exact).
  /// Built anew (stats->local false) when no local update is possible or worth it: an infinite
  /// max_distance, other options than this field's, grids that do not overlap, or more cells
  /// to transform than a full build. Throws as the constructor does.
  [[nodiscard]] DistanceField updated(const FieldObstacles& now,
                                      const std::vector<Eigen::AlignedBox3d>& changed,
                                      const Options& options, UpdateStats* stats = nullptr) const;

  /// The same, with the changes found by diffing the parts of `now` (parts()) against the
  /// parts this field recorded: the boxes of every recorded part not in `now` (removed) and of
  /// every part of `now` not recorded (added). Equal bit for bit to DistanceField(now, options).
  [[nodiscard]] DistanceField updated(const FieldObstacles& now, const Options& options,
                                      UpdateStats* stats = nullptr) const;

  /// The parts of these obstacles (see Part), in a canonical order.
  [[nodiscard]] static std::vector<Part> parts(const FieldObstacles& obstacles);
  /// The parts of the obstacles this field was built from.
  [[nodiscard]] const std::vector<Part>& parts() const { return parts_; }
  /// The boxes of the parts in `a` and not in `b` and those in `b` and not in `a` (by digest
  /// and box, counting repeats).
  [[nodiscard]] static std::vector<Eigen::AlignedBox3d> changed_boxes(const std::vector<Part>& a,
                                                                      const std::vector<Part>& b);

  /// A lower bound of the distance from p_W to the nearest obstacle [m] (infinity without
  /// obstacles). Thread-safe, allocation-free.
  [[nodiscard]] double lower_bound(const Eigen::Vector3d& p_W) const {
    if (cells_.empty()) return kInfinity;
    const Eigen::Vector3d u = (p_W - origin_) / resolution_;
    const double fx = std::floor(u.x()), fy = std::floor(u.y()), fz = std::floor(u.z());
    if (fx < 0 || fy < 0 || fz < 0 || fx >= static_cast<double>(size_[0]) ||
        fy >= static_cast<double>(size_[1]) || fz >= static_cast<double>(size_[2])) {
      return outside_bound(p_W);
    }
    const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy),
               k = static_cast<std::int64_t>(fz);
    const Eigen::Vector3d c = origin_ + resolution_ * Eigen::Vector3d(fx + 0.5, fy + 0.5, fz + 0.5);
    const double stored = cells_[static_cast<std::size_t>((k * size_[1] + j) * size_[0] + i)];
    return std::max(0.0, stored - (p_W - c).norm());
  }

  [[nodiscard]] bool empty() const { return cells_.empty(); }
  [[nodiscard]] double resolution() const { return resolution_; }
  [[nodiscard]] double max_distance() const { return max_distance_; }
  /// Cells along x, y, z.
  [[nodiscard]] const std::array<std::int64_t, 3>& size() const { return size_; }
  /// The grid's extent (the obstacles' bounding box grown by the padding).
  [[nodiscard]] Eigen::AlignedBox3d grid_box() const;
  /// The obstacles' bounding box.
  [[nodiscard]] const Eigen::AlignedBox3d& obstacle_box() const { return obstacles_box_; }
  /// Memory the grid of these obstacles would take [bytes], or throws as the constructor does.
  [[nodiscard]] static std::uint64_t grid_bytes(const FieldObstacles& obstacles,
                                                const Options& options);

  /// A digest of the obstacles and the options: what a saved field is checked against.
  [[nodiscard]] static std::uint64_t fingerprint(const FieldObstacles& obstacles,
                                                 const Options& options);
  [[nodiscard]] std::uint64_t fingerprint() const { return fingerprint_; }

  /// Writes the field (magic, format version 3, fingerprint, options, grid, parts, checksum).
  /// A file of another version is refused by read() (and so rebuilt by a cache).
  void write(std::ostream& out) const;
  /// Reads a field written by write(). Throws InputError naming `source` when the magic, the
  /// version, the sizes or the checksum are wrong, or when its fingerprint is not `expected`
  /// (a stale field is never used).
  [[nodiscard]] static DistanceField read(std::istream& in, const std::string& source,
                                          std::uint64_t expected);

  static constexpr double kInfinity = std::numeric_limits<double>::infinity();

 private:
  // updated(now, changed, options, stats) given the parts of `now`.
  [[nodiscard]] DistanceField updated_with(const FieldObstacles& now,
                                           const std::vector<Eigen::AlignedBox3d>& changed,
                                           const Options& options, UpdateStats* stats,
                                           std::vector<Part> now_parts) const;

  [[nodiscard]] double outside_bound(const Eigen::Vector3d& p_W) const {
    const Eigen::Vector3d gap =
        (obstacles_box_.min() - p_W).cwiseMax(p_W - obstacles_box_.max()).cwiseMax(0.0);
    return gap.norm();
  }

  double resolution_ = 0.0;
  double padding_ = 0.0;
  double max_distance_ = kInfinity;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();  // the grid's min corner
  std::array<std::int64_t, 3> size_{0, 0, 0};
  Eigen::AlignedBox3d obstacles_box_;
  std::vector<float> cells_;  // L(c) [m], x fastest
  std::vector<Part> parts_;   // of the obstacles it was built from
  std::uint64_t fingerprint_ = 0;
};

}  // namespace sightline::planning
