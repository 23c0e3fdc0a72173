#pragma once
/// @file
/// The evaluation's pictures: a top-down plot of roadmap, occluders and paths (thesis Fig. 6.12),
/// frames seen from the sensor along a path (Figs. 6.3, 6.4, 6.10), contact sheets of such frames,
/// and PNG output.
///
/// Everything is drawn by a small hand-written rasteriser (lines with thickness, filled
/// triangles, dots, a 5x7 bitmap font); frames are ray-cast with geometry::RayCaster; libpng only
/// encodes and decodes.
/// Output is deterministic: the same input gives the same pixels.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "sightline/geometry/cancellation.hpp"
#include "sightline/geometry/mesh.hpp"
#include "sightline/geometry/scene.hpp"

namespace sightline::apps {

/// An 8-bit sRGB colour.
struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

/// An 8-bit RGB image, row-major, origin top-left.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  ///< r, g, b of each pixel, 3 * width * height

  Image() = default;
  /// Throws InputError for a negative width or height.
  Image(int width, int height, Rgb fill);

  /// The pixel in column x, row y; throws std::out_of_range outside the image.
  [[nodiscard]] Rgb at(int x, int y) const;
  /// Sets the pixel in column x, row y; does nothing outside the image (so drawing clips).
  void set(int x, int y, Rgb colour);
  [[nodiscard]] bool contains(int x, int y) const {
    return x >= 0 && y >= 0 && x < width && y < height;
  }
};

/// Writes `image` as an 8-bit RGB PNG (libpng) atomically: on failure no file, and no partial
/// file, is left at `path`. Throws FileError naming the file, InputError for an empty image.
void write_png(const std::filesystem::path& path, const Image& image);

/// Reads a PNG (any PNG libpng reads, converted to 8-bit RGB; written by write_png, it reads back
/// pixel-exact). Throws FileError when the file cannot be read, InputError naming the file when
/// it is not a PNG.
[[nodiscard]] Image read_png(const std::filesystem::path& path);

/// Height [px] of a line of draw_text at scale 1 (glyphs are 5x7 in 6x8 cells, descenders of
/// g, j, p, q, y in the eighth row).
inline constexpr int kTextLineHeight = 8;
/// Width [px] of `text` drawn by draw_text at `scale`.
[[nodiscard]] int text_width(std::string_view text, int scale = 1);

/// Draws `text` with its top-left corner at (x, y) in a built-in 5x7 bitmap font (ASCII 32..126;
/// other bytes are drawn as '?'), each font pixel a `scale` x `scale` block. Clips at the image
/// edges. Throws InputError for scale < 1.
void draw_text(Image& image, int x, int y, std::string_view text, Rgb colour, int scale = 1);

/// One path in the top-down plot: the sensor's positions along it (densely sampled, in order)
/// and whether the target was seen at each.
struct PlotPath {
  std::string label;                      ///< for the legend
  Rgb colour{0, 90, 200};                 ///< where the target is seen
  std::vector<Eigen::Vector3d> sensor_W;  ///< [m]
  /// Same size as sensor_W. Each sample colours the halves of the segments next to it: `colour`
  /// where the target is seen, the warning colour kNotSeenColour where not.
  std::vector<bool> seen;
};

/// The colour of path stretches where the target is not seen.
inline constexpr Rgb kNotSeenColour{220, 0, 0};

/// What plot_top_down draws, seen from above (looking down -z of the world frame, as in the
/// thesis's Fig. 6.12): x to the right, y up.
struct TopDownPlot {
  std::vector<geometry::Occluder> occluders;  ///< footprints filled translucent red, outlined
  std::vector<geometry::Occluder> obstacles;  ///< footprints filled grey
  std::vector<Eigen::Vector3d> roadmap_W;     ///< grey dots (sensor positions of roadmap nodes)
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();  ///< marked by a black cross in a circle
  std::vector<PlotPath> paths;                         ///< drawn in order, later ones on top
  std::string title;                                   ///< above the plot; may be empty
  int size = 800;  ///< image width and height [px], at least 200
  /// Region shown (x, y [m] in the world frame); it is centred in the plot area at equal scale.
  /// Empty: fit to the roadmap points, paths, target and occluders with a 5 % margin.
  Eigen::AlignedBox2d region;
  CancelHook cancelled;  ///< polled per mesh; throws sightline::Cancelled
};

/// Where plot_top_down draws the world point p_W: (column, row) in pixels, fractional (the
/// centre of pixel (x, y) is (x + 0.5, y + 0.5)). Throws as plot_top_down.
[[nodiscard]] Eigen::Vector2d top_down_pixel(const TopDownPlot& plot, const Eigen::Vector3d& p_W);

/// The plot as in Fig. 6.12: x right, y up, equal scale, a light grid, a legend (path labels and
/// colours, what red means, the other symbols), a scale bar in metres, start (S) and destination
/// (D) markers of each path. Throws InputError for size < 200, a path whose `seen` differs in
/// size from its `sensor_W`, or non-finite coordinates.
[[nodiscard]] Image plot_top_down(const TopDownPlot& plot);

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

/// Lays images out in rows, each row left to right, top-aligned, on white, with `gap` pixels
/// around and between all images and rows. A row with a non-empty caption gets a text line
/// (kTextLineHeight px) plus `gap` above its images. The sheet is as wide as the widest row
/// (its images and gaps, or its caption if that is wider) plus the outer gaps. `row_captions` is
/// empty or has one entry per row. Throws InputError otherwise or for a negative gap.
[[nodiscard]] Image contact_sheet(const std::vector<std::vector<Image>>& rows,
                                  const std::vector<std::string>& row_captions, int gap = 6);

}  // namespace sightline::apps
