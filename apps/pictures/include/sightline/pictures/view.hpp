#pragma once
/// @file
/// Frames seen from the sensor (thesis Figs. 6.3, 6.4, 6.10), ray-cast with geometry::RayCaster.
/// Output is deterministic: the same input gives the same pixels.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "sightline/geometry/cancellation.hpp"
#include "sightline/geometry/mesh.hpp"
#include "sightline/pictures/image.hpp"

namespace sightline::apps {

/// What the camera sees.
struct ViewScene {
  /// Drawn in reds, flat-shaded by the angle between face normal and view ray. They hide the
  /// target (target_seen); closed meshes with every face, open ones only with faces whose front
  /// side faces the target, as geometry::LineOfSightOracle.
  std::vector<geometry::TriangleMesh> occluders;
  /// Drawn in blue-greys, flat-shaded. They hide what is behind them in the image but do not
  /// count for target_seen (the planner's visibility is about occluders only).
  std::vector<geometry::TriangleMesh> obstacles;
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();
  double target_radius = 0.02;  ///< the target is drawn as a black ball of this radius [m]
  CancelHook cancelled;         ///< polled per image row; throws sightline::Cancelled
};

/// Colours of render_view, for callers' legends and tests. Faces are drawn in their base colour
/// scaled by 0.35 + 0.65 |cos| of the angle between face normal and view ray (so exactly the base
/// colour when seen head-on).
inline constexpr Rgb kOccluderColour{215, 75, 55};
inline constexpr Rgb kObstacleColour{125, 145, 170};
inline constexpr Rgb kTargetColour{0, 0, 0};
inline constexpr Rgb kSeenBorderColour{0, 190, 0};
inline constexpr Rgb kHiddenBorderColour{220, 0, 0};

/// A pinhole camera.
struct ViewCamera {
  /// Camera pose in the world: the camera looks along its +z, x right, y down (optical frame).
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  double horizontal_fov = 1.081;  ///< full angle [rad], in (0, pi)
  double vertical_fov = 0.846;    ///< full angle [rad], in (0, pi)
  int width = 160, height = 120;  ///< [px], positive
};

/// One rendered frame.
struct View {
  Image image;
  /// The target's centre is inside the field of view (geometry::CameraFrustum of the camera's
  /// angles) and the segment from the camera origin to it hits no occluder face.
  bool target_seen = false;
};

/// Ray-casts one frame: one ray per pixel centre, the first hit among all triangles and the
/// target ball (a geometry::RayCaster over the triangles, built per call; among faces at the same
/// distance the first occluder, then obstacle, face counts). Background: a sky gradient by the
/// ray's world elevation. A thin frame border is green when the target is seen, red when not;
/// when the target's centre is in the field of view, a ring around it in the same colour marks it
/// (also when it is hidden). Throws InputError for a bad camera (angles,
/// size) or a non-positive target radius.
[[nodiscard]] View render_view(const ViewScene& scene, const ViewCamera& camera);

}  // namespace sightline::apps
