#pragma once
// Internal to sightline::pictures: where the top-down plot puts things -- bands for title and
// legend, the plot area, the world-to-pixel map, the legend's entries.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "raster_internal.hpp"
#include "sightline/pictures/top_down.hpp"

namespace sightline::apps::internal {

// The plot's colours.
inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kBlack{0, 0, 0};
inline constexpr Rgb kGridColour{228, 228, 228};
inline constexpr Rgb kRoadmapColour{150, 150, 150};
inline constexpr Rgb kObstacleFill{175, 175, 175};
inline constexpr Rgb kObstacleOutline{105, 105, 105};
inline constexpr Rgb kOccluderFill{235, 60, 45};
inline constexpr double kOccluderAlpha = 0.4;
inline constexpr Rgb kOccluderOutline{165, 20, 10};

enum class LegendSymbol { scale_bar, path, not_seen, occluder, obstacle, roadmap, target, ends };

struct LegendEntry {
  LegendSymbol symbol;
  Rgb colour;
  std::string text;
  int x = 0, y = 0;  // top-left of the swatch
};

struct PlotLayout {
  int size = 0;
  int text_scale = 1;
  int margin = 0;
  int title_height = 0;
  PixelRect area;                 // the plot area
  Eigen::Vector2d region_centre;  // [m]
  Eigen::Vector2d area_centre;    // [px]
  double pixels_per_metre = 1.0;
  double scale_bar = 1.0;  // [m]
  int swatch_width = 0, line_height = 0, scale_bar_slot = 0;
  std::vector<LegendEntry> legend;

  [[nodiscard]] Eigen::Vector2d to_pixel(const Eigen::Vector3d& p_W) const {
    return {area_centre.x() + (p_W.x() - region_centre.x()) * pixels_per_metre,
            area_centre.y() - (p_W.y() - region_centre.y()) * pixels_per_metre};
  }
};

// Checks the plot (throws as top_down_svg) and lays it out. Lengths in pixels of the
// `plot.size` square; text lengths are those of the bitmap font (text_width), which a monospaced
// font of 10 px per scale unit matches.
[[nodiscard]] PlotLayout layout_plot(const TopDownPlot& plot);

}  // namespace sightline::apps::internal
