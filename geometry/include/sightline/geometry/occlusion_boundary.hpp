#pragma once
/// @file
/// The occlusion boundary L_v of a set of targets among occluder meshes, and the exact queries
/// the planners ask of it.
///
/// M. A. Baumann, "Path Planning for Improved Target Visibility", MSc thesis, UBC 2009:
/// section 3.5 (Algorithms 1-3) for the construction, section 4.2 for the queries; after
/// Tarabanis et al.'s boundary-based visibility algorithm.
///
/// For each target t and each occluder: the front faces L_v1(t) (faces whose plane has t
/// strictly on its positive side) are split into edge-connected components; every exterior edge
/// (a, b) of a component (an edge of exactly one of its faces) gives a separating face, the quad
/// a, b, b + R(b-t)/|b-t|, a + R(a-t)/|a-t|; optionally a cap (the front faces pushed out by R
/// along the rays from t) closes the component's shadow volume. Components stay separate (no
/// boolean union), so replacing one occluder rebuilds only its own components.
///
/// Visibility is exact. The thesis's valence test takes the parity of the crossings of the
/// segment p-t with L_v. With the target as the safe point every crossing is a front face
/// entered from the target's side (a segment from t never crosses a separating face, which is
/// ruled by rays from t), so the crossing count is the number of shadow volumes that contain p.
/// Parity is wrong where that number is even -- two overlapping shadows, or a non-convex
/// component whose shadow covers itself -- so p is visible iff the count is zero.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "sightline/geometry/cancellation.hpp"
#include "sightline/geometry/mesh.hpp"
#include "sightline/geometry/scene.hpp"

namespace sightline::geometry {

class OcclusionBoundary {
 public:
  struct Options {
    /// How far separating faces (and caps) reach beyond the occluder along the rays from the
    /// target [m]. Choose it far outside the workspace: the boundary describes visibility
    /// inside the ball of this radius around each target.
    double radius = 5.0;
    /// Close each component's shadow volume with a cap (for pictures and closed shadow
    /// volumes; the queries do not need it).
    bool caps = false;
    /// Polled while building (every few thousand faces); when it returns true the constructor
    /// or set_occluder throws Cancelled. May be empty.
    CancelHook cancelled = {};
  };

  enum class FaceKind : std::uint8_t { front, separating, cap };

  /// One component: the front faces of one edge-connected piece of one occluder seen from
  /// one target, with its separating faces (and cap).
  struct Component {
    std::string occluder_id;
    std::size_t target = 0;
    std::size_t front_faces = 0;       ///< triangles
    std::size_t separating_faces = 0;  ///< quads (two triangles each)
    std::size_t cap_faces = 0;         ///< triangles
  };

  struct Stats {
    std::size_t occluders = 0;
    std::size_t targets = 0;
    std::size_t components = 0;
    std::size_t front_faces = 0;       ///< triangles
    std::size_t separating_faces = 0;  ///< quads
    std::size_t cap_faces = 0;         ///< triangles
    std::size_t triangles = 0;         ///< front + 2 * separating + cap
    /// Polygons as the thesis counts them: front triangles plus separating quads (plus caps).
    [[nodiscard]] std::size_t polygons() const {
      return front_faces + separating_faces + cap_faces;
    }
  };

  struct Closest {
    Eigen::Vector3d point_W;
    double distance = 0.0;      ///< [m]
    std::size_t component = 0;  ///< index into components()
    std::size_t triangle = 0;   ///< index into surface().mesh.triangles
  };

  /// Where a segment crosses a boundary triangle.
  struct Crossing {
    double s = 0.0;  ///< parameter along the segment, in [0, 1]
    Eigen::Vector3d point_W;
    std::size_t component = 0;
    FaceKind kind = FaceKind::front;
  };

  /// The boundary as one triangle soup, for writing and pictures.
  struct Surface {
    TriangleMesh mesh;
    std::vector<FaceKind> kinds;            ///< per triangle
    std::vector<std::uint32_t> components;  ///< per triangle
  };

  /// Builds the boundary of every target among the occluders. Occluder meshes must be
  /// outward-oriented (see validate_mesh). Throws InputError for an empty id or a duplicate
  /// id, a non-finite target, a non-positive radius, or a target inside or on an occluder.
  OcclusionBoundary(std::vector<Occluder> occluders, std::vector<Eigen::Vector3d> targets_W,
                    const Options& options);
  ~OcclusionBoundary();
  OcclusionBoundary(OcclusionBoundary&&) noexcept;
  OcclusionBoundary& operator=(OcclusionBoundary&&) noexcept;

  /// Adds an occluder, or replaces the one with the same id; rebuilds only its components
  /// (and the search structures). Returns the number of components built for it.
  std::size_t set_occluder(Occluder occluder);
  /// Removes an occluder and its components; false if there is none with this id.
  bool remove_occluder(std::string_view id);

  // Queries: thread-safe on a const boundary. Valid inside the ball of radius
  // Options::radius around the targets.

  /// Distance from p to the nearest boundary triangle of any target [m].
  [[nodiscard]] double distance(const Eigen::Vector3d& p_W) const;
  /// The nearest boundary point of any target.
  [[nodiscard]] Closest closest(const Eigen::Vector3d& p_W) const;
  /// As closest(p), starting the search from `hint` (e.g. the previous answer along a
  /// trajectory); same distance, usually faster.
  [[nodiscard]] Closest closest(const Eigen::Vector3d& p_W, const Closest& hint) const;
  /// Distance from p to the boundary of one target [m].
  [[nodiscard]] double distance(const Eigen::Vector3d& p_W, std::size_t target) const;

  /// p sees the target: the segment p-target crosses no front face of that target.
  [[nodiscard]] bool visible(const Eigen::Vector3d& p_W, std::size_t target) const;
  /// Number of front faces the segment p-target crosses (the number of shadow volumes
  /// containing p; faces meeting at a crossed edge each count).
  [[nodiscard]] std::size_t shadow_depth(const Eigen::Vector3d& p_W, std::size_t target) const;

  /// Every crossing of the segment a-b with the boundary (all targets), sorted by s.
  [[nodiscard]] std::vector<Crossing> crossings(const Eigen::Vector3d& a_W,
                                                const Eigen::Vector3d& b_W) const;

  [[nodiscard]] Stats stats() const;
  [[nodiscard]] const std::vector<Component>& components() const;
  [[nodiscard]] const std::vector<Eigen::Vector3d>& targets() const;
  [[nodiscard]] const Options& options() const;
  [[nodiscard]] Surface surface() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline::geometry
