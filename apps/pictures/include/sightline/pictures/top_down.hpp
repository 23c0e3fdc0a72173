#pragma once
/// @file
/// The top-down plot of roadmap, occluders and paths (thesis Fig. 6.12) as an SVG drawing.
///
/// The SVG is deterministic and diffable: the same input gives the same bytes (coordinates with
/// two decimals, no timestamps or generated ids), one element per line, grouped by layer.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "sightline/geometry/cancellation.hpp"
#include "sightline/geometry/scene.hpp"
#include "sightline/pictures/image.hpp"

namespace sightline::apps {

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

/// What top_down_svg draws, seen from above (looking down -z of the world frame, as in the
/// thesis's Fig. 6.12): x to the right, y up.
struct TopDownPlot {
  std::vector<geometry::Occluder> occluders;  ///< footprints filled translucent red, outlined
  std::vector<geometry::Occluder> obstacles;  ///< footprints filled grey, outlined
  std::vector<Eigen::Vector3d> roadmap_W;     ///< grey dots (sensor positions of roadmap nodes)
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();  ///< marked by a black cross in a circle
  std::vector<PlotPath> paths;                         ///< drawn in order, later ones on top
  std::string title;                                   ///< above the plot; may be empty
  int size = 800;  ///< drawing width and height [px, SVG user units], in [200, 20000]
  /// Region shown (x, y [m] in the world frame); it is centred in the plot area at equal scale.
  /// Empty: fit to the roadmap points, paths, target and occluders with a 5 % margin.
  Eigen::AlignedBox2d region;
  CancelHook cancelled;  ///< polled per mesh and path; throws sightline::Cancelled
};

/// Where top_down_svg draws the world point p_W: (x, y) in SVG user units (pixels of a
/// `size` x `size` rendering, y down). Throws as top_down_svg.
[[nodiscard]] Eigen::Vector2d top_down_pixel(const TopDownPlot& plot, const Eigen::Vector3d& p_W);

/// The plot as in Fig. 6.12, a standalone SVG 1.1 document: x right, y up, equal scale, a light
/// grid at multiples of the scale bar's length, occluder and obstacle footprints (the union of
/// their faces and edges seen from above), roadmap dots, the paths (in their colour where the
/// target is seen, kNotSeenColour where not), start (S) and destination (D) markers of each
/// path, the target marker, a legend (path labels and colours, what red means, the other
/// symbols), a scale bar in metres and the title. Everything inside the plot area is clipped to
/// it. Throws InputError for a size outside [200, 20000], a path whose `seen` differs in size
/// from its `sensor_W`, or non-finite coordinates.
[[nodiscard]] std::string top_down_svg(const TopDownPlot& plot);

/// Writes an SVG document (as top_down_svg returns) atomically: on failure no file, and no
/// partial file, is left at `path`. Throws FileError naming the file.
void write_svg(const std::filesystem::path& path, const std::string& svg);

}  // namespace sightline::apps
