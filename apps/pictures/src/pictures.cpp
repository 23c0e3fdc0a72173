// The rasteriser is hand-written on purpose: Debian has no well-kept small C++ raster library
// worth the dependency (Cairo/Skia/AGG are far larger than lines, triangles, dots and a bitmap
// font). Frames are ray-cast with geometry::RayCaster; libpng does the encoding.

#include "sightline/pictures/pictures.hpp"

#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <numeric>
#include <optional>
#include <ostream>
#include <stdexcept>

#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/geometry/frustum.hpp"
#include "sightline/geometry/ray_caster.hpp"

namespace sightline::apps {
namespace {

// ---------------------------------------------------------------------------------------------
// Pixels

std::uint8_t to_byte(double value) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
}

Rgb scaled(Rgb c, double factor) {
  return {to_byte(c.r * factor), to_byte(c.g * factor), to_byte(c.b * factor)};
}

Rgb mixed(Rgb a, Rgb b, double t) {  // (1 - t) a + t b
  return {to_byte(a.r + (b.r - a.r) * t), to_byte(a.g + (b.g - a.g) * t),
          to_byte(a.b + (b.b - a.b) * t)};
}

// A half-open pixel rectangle [x0, x1) x [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  [[nodiscard]] PixelRect intersected(const PixelRect& o) const {
    return {std::max(x0, o.x0), std::max(y0, o.y0), std::min(x1, o.x1), std::min(y1, o.y1)};
  }
};

PixelRect whole(const Image& image) { return {0, 0, image.width, image.height}; }

// The pixels whose centres may lie within [lo, hi] (pixel coordinates), clipped.
PixelRect covering(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, const PixelRect& clip) {
  const PixelRect r{static_cast<int>(std::floor(std::max(lo.x(), -1e9))),
                    static_cast<int>(std::floor(std::max(lo.y(), -1e9))),
                    static_cast<int>(std::ceil(std::min(hi.x(), 1e9))) + 1,
                    static_cast<int>(std::ceil(std::min(hi.y(), 1e9))) + 1};
  return r.intersected(clip);
}

Eigen::Vector2d centre_of(int x, int y) { return {x + 0.5, y + 0.5}; }

// Calls visit(x, y) for every pixel of `clip` whose centre is within `radius` of segment a-b.
template <typename Visit>
void for_each_pixel_near_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius,
                                 const PixelRect& clip, Visit&& visit) {
  const Eigen::Vector2d pad(radius, radius);
  const PixelRect box = covering(a.cwiseMin(b) - pad, a.cwiseMax(b) + pad, clip);
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  for (int y = box.y0; y < box.y1; ++y) {
    for (int x = box.x0; x < box.x1; ++x) {
      const Eigen::Vector2d ap = centre_of(x, y) - a;
      const double t = length2 > 0.0 ? std::clamp(ap.dot(ab) / length2, 0.0, 1.0) : 0.0;
      if ((ap - t * ab).squaredNorm() <= radius * radius) visit(x, y);
    }
  }
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Calls visit(x, y) for every pixel of `clip` whose centre is inside or on triangle abc (either
// orientation; nothing for a degenerate triangle).
template <typename Visit>
void for_each_pixel_in_triangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                const Eigen::Vector2d& c, const PixelRect& clip, Visit&& visit) {
  const double area = cross2(b - a, c - a);
  if (area == 0.0 || !std::isfinite(area)) return;
  const PixelRect box = covering(a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c), clip);
  const double sign = area > 0.0 ? 1.0 : -1.0;
  for (int y = box.y0; y < box.y1; ++y) {
    for (int x = box.x0; x < box.x1; ++x) {
      const Eigen::Vector2d p = centre_of(x, y);
      if (sign * cross2(b - a, p - a) >= 0.0 && sign * cross2(c - b, p - b) >= 0.0 &&
          sign * cross2(a - c, p - c) >= 0.0) {
        visit(x, y);
      }
    }
  }
}

void draw_line(Image& image, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double width,
               Rgb colour) {
  for_each_pixel_near_segment(a, b, width / 2.0, whole(image),
                              [&](int x, int y) { image.set(x, y, colour); });
}

void fill_disc(Image& image, const Eigen::Vector2d& centre, double radius, Rgb colour) {
  draw_line(image, centre, centre, 2.0 * radius, colour);
}

void draw_ring(Image& image, const Eigen::Vector2d& centre, double radius, double width,
               Rgb colour) {
  const double outer = radius + width / 2.0, inner = std::max(0.0, radius - width / 2.0);
  for_each_pixel_near_segment(centre, centre, outer, whole(image), [&](int x, int y) {
    if ((centre_of(x, y) - centre).squaredNorm() >= inner * inner) image.set(x, y, colour);
  });
}

void fill_rect(Image& image, const PixelRect& rect, Rgb colour) {
  const PixelRect r = rect.intersected(whole(image));
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) image.set(x, y, colour);
  }
}

// The `width`-pixel band just inside `rect`.
void draw_rect_outline(Image& image, const PixelRect& rect, int width, Rgb colour) {
  fill_rect(image, {rect.x0, rect.y0, rect.x1, rect.y0 + width}, colour);
  fill_rect(image, {rect.x0, rect.y1 - width, rect.x1, rect.y1}, colour);
  fill_rect(image, {rect.x0, rect.y0, rect.x0 + width, rect.y1}, colour);
  fill_rect(image, {rect.x1 - width, rect.y0, rect.x1, rect.y1}, colour);
}

// A set of pixels within a rectangle, for shapes that are filled or blended once as a whole.
struct PixelMask {
  PixelRect rect;
  std::vector<std::uint8_t> bits;

  explicit PixelMask(const PixelRect& r)
      : rect(r),
        bits(static_cast<std::size_t>(std::max(0, r.x1 - r.x0)) *
             static_cast<std::size_t>(std::max(0, r.y1 - r.y0))) {}
  [[nodiscard]] bool get(int x, int y) const {
    return x >= rect.x0 && y >= rect.y0 && x < rect.x1 && y < rect.y1 && bits[index(x, y)] != 0;
  }
  void set(int x, int y) { bits[index(x, y)] = 1; }
  [[nodiscard]] std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y - rect.y0) * static_cast<std::size_t>(rect.x1 - rect.x0) +
           static_cast<std::size_t>(x - rect.x0);
  }
};

// Fills the mask's pixels with `fill` at opacity `alpha`, and those within `outline_width` pixels
// (Chebyshev) of the mask's edge with `outline`.
void paint_mask(Image& image, const PixelMask& mask, Rgb fill, double alpha, Rgb outline,
                int outline_width) {
  const PixelRect r = mask.rect.intersected(whole(image));
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) {
      if (!mask.get(x, y)) continue;
      bool edge = false;
      for (int dy = -outline_width; dy <= outline_width && !edge; ++dy) {
        for (int dx = -outline_width; dx <= outline_width && !edge; ++dx) {
          edge = !mask.get(x + dx, y + dy);
        }
      }
      image.set(x, y, edge ? outline : mixed(image.at(x, y), fill, alpha));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The 5x7 font: ASCII 32..126, five columns per glyph, bit 0 the top row (after the classic
// HD44780-style table; g, j, p, q, y descend into the cell's eighth row).

constexpr std::array<std::array<std::uint8_t, 5>, 95> kFont = {{
    {0x00, 0x00, 0x00, 0x00, 0x00}, {0x00, 0x00, 0x5F, 0x00, 0x00},  // space !
    {0x00, 0x07, 0x00, 0x07, 0x00}, {0x14, 0x7F, 0x14, 0x7F, 0x14},  // " #
    {0x24, 0x2A, 0x7F, 0x2A, 0x12}, {0x23, 0x13, 0x08, 0x64, 0x62},  // $ %
    {0x36, 0x49, 0x55, 0x22, 0x50}, {0x00, 0x05, 0x03, 0x00, 0x00},  // & '
    {0x00, 0x1C, 0x22, 0x41, 0x00}, {0x00, 0x41, 0x22, 0x1C, 0x00},  // ( )
    {0x14, 0x08, 0x3E, 0x08, 0x14}, {0x08, 0x08, 0x3E, 0x08, 0x08},  // * +
    {0x00, 0x50, 0x30, 0x00, 0x00}, {0x08, 0x08, 0x08, 0x08, 0x08},  // , -
    {0x00, 0x60, 0x60, 0x00, 0x00}, {0x20, 0x10, 0x08, 0x04, 0x02},  // . /
    {0x3E, 0x51, 0x49, 0x45, 0x3E}, {0x00, 0x42, 0x7F, 0x40, 0x00},  // 0 1
    {0x42, 0x61, 0x51, 0x49, 0x46}, {0x21, 0x41, 0x45, 0x4B, 0x31},  // 2 3
    {0x18, 0x14, 0x12, 0x7F, 0x10}, {0x27, 0x45, 0x45, 0x45, 0x39},  // 4 5
    {0x3C, 0x4A, 0x49, 0x49, 0x30}, {0x01, 0x71, 0x09, 0x05, 0x03},  // 6 7
    {0x36, 0x49, 0x49, 0x49, 0x36}, {0x06, 0x49, 0x49, 0x29, 0x1E},  // 8 9
    {0x00, 0x36, 0x36, 0x00, 0x00}, {0x00, 0x56, 0x36, 0x00, 0x00},  // : ;
    {0x08, 0x14, 0x22, 0x41, 0x00}, {0x14, 0x14, 0x14, 0x14, 0x14},  // < =
    {0x00, 0x41, 0x22, 0x14, 0x08}, {0x02, 0x01, 0x51, 0x09, 0x06},  // > ?
    {0x32, 0x49, 0x79, 0x41, 0x3E}, {0x7E, 0x11, 0x11, 0x11, 0x7E},  // @ A
    {0x7F, 0x49, 0x49, 0x49, 0x36}, {0x3E, 0x41, 0x41, 0x41, 0x22},  // B C
    {0x7F, 0x41, 0x41, 0x22, 0x1C}, {0x7F, 0x49, 0x49, 0x49, 0x41},  // D E
    {0x7F, 0x09, 0x09, 0x09, 0x01}, {0x3E, 0x41, 0x49, 0x49, 0x7A},  // F G
    {0x7F, 0x08, 0x08, 0x08, 0x7F}, {0x00, 0x41, 0x7F, 0x41, 0x00},  // H I
    {0x20, 0x40, 0x41, 0x3F, 0x01}, {0x7F, 0x08, 0x14, 0x22, 0x41},  // J K
    {0x7F, 0x40, 0x40, 0x40, 0x40}, {0x7F, 0x02, 0x0C, 0x02, 0x7F},  // L M
    {0x7F, 0x04, 0x08, 0x10, 0x7F}, {0x3E, 0x41, 0x41, 0x41, 0x3E},  // N O
    {0x7F, 0x09, 0x09, 0x09, 0x06}, {0x3E, 0x41, 0x51, 0x21, 0x5E},  // P Q
    {0x7F, 0x09, 0x19, 0x29, 0x46}, {0x46, 0x49, 0x49, 0x49, 0x31},  // R S
    {0x01, 0x01, 0x7F, 0x01, 0x01}, {0x3F, 0x40, 0x40, 0x40, 0x3F},  // T U
    {0x1F, 0x20, 0x40, 0x20, 0x1F}, {0x3F, 0x40, 0x38, 0x40, 0x3F},  // V W
    {0x63, 0x14, 0x08, 0x14, 0x63}, {0x07, 0x08, 0x70, 0x08, 0x07},  // X Y
    {0x61, 0x51, 0x49, 0x45, 0x43}, {0x00, 0x7F, 0x41, 0x41, 0x00},  // Z [
    {0x02, 0x04, 0x08, 0x10, 0x20}, {0x00, 0x41, 0x41, 0x7F, 0x00},  // backslash ]
    {0x04, 0x02, 0x01, 0x02, 0x04}, {0x40, 0x40, 0x40, 0x40, 0x40},  // ^ _
    {0x00, 0x01, 0x02, 0x04, 0x00}, {0x20, 0x54, 0x54, 0x54, 0x78},  // ` a
    {0x7F, 0x48, 0x44, 0x44, 0x38}, {0x38, 0x44, 0x44, 0x44, 0x20},  // b c
    {0x38, 0x44, 0x44, 0x48, 0x7F}, {0x38, 0x54, 0x54, 0x54, 0x18},  // d e
    {0x08, 0x7E, 0x09, 0x01, 0x02}, {0x18, 0xA4, 0xA4, 0xA4, 0x7C},  // f g
    {0x7F, 0x08, 0x04, 0x04, 0x78}, {0x00, 0x44, 0x7D, 0x40, 0x00},  // h i
    {0x40, 0x80, 0x80, 0x7D, 0x00}, {0x7F, 0x10, 0x28, 0x44, 0x00},  // j k
    {0x00, 0x41, 0x7F, 0x40, 0x00}, {0x7C, 0x04, 0x18, 0x04, 0x78},  // l m
    {0x7C, 0x08, 0x04, 0x04, 0x78}, {0x38, 0x44, 0x44, 0x44, 0x38},  // n o
    {0xFC, 0x24, 0x24, 0x24, 0x18}, {0x18, 0x24, 0x24, 0x24, 0xFC},  // p q
    {0x7C, 0x08, 0x04, 0x04, 0x08}, {0x48, 0x54, 0x54, 0x54, 0x20},  // r s
    {0x04, 0x3F, 0x44, 0x40, 0x20}, {0x3C, 0x40, 0x40, 0x20, 0x7C},  // t u
    {0x1C, 0x20, 0x40, 0x20, 0x1C}, {0x3C, 0x40, 0x30, 0x40, 0x3C},  // v w
    {0x44, 0x28, 0x10, 0x28, 0x44}, {0x1C, 0xA0, 0xA0, 0xA0, 0x7C},  // x y
    {0x44, 0x64, 0x54, 0x4C, 0x44}, {0x00, 0x08, 0x36, 0x41, 0x00},  // z {
    {0x00, 0x00, 0x7F, 0x00, 0x00}, {0x00, 0x41, 0x36, 0x08, 0x00},  // | }
    {0x08, 0x04, 0x08, 0x10, 0x08},                                  // ~
}};

constexpr int kGlyphAdvance = 6;  // 5 columns and a blank one

const std::array<std::uint8_t, 5>& glyph(char c) {
  const auto code = static_cast<unsigned char>(c);
  return code >= 32 && code <= 126 ? kFont[code - 32] : kFont['?' - 32];
}

void check_text_scale(int scale) {
  if (scale < 1) throw InputError("draw_text: scale " + std::to_string(scale) + " must be >= 1");
}

// ---------------------------------------------------------------------------------------------
// The top-down plot's layout: bands for title and legend, the plot area, the world-to-pixel map.

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kGridColour{228, 228, 228};
constexpr Rgb kRoadmapColour{150, 150, 150};
constexpr Rgb kObstacleFill{175, 175, 175};
constexpr Rgb kObstacleOutline{105, 105, 105};
constexpr Rgb kOccluderFill{235, 60, 45};
constexpr double kOccluderAlpha = 0.4;
constexpr Rgb kOccluderOutline{165, 20, 10};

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

void check_finite(const Eigen::Vector3d& p, const std::string& what) {
  if (!p.allFinite()) throw InputError("plot_top_down: " + what + " has a non-finite coordinate");
}

void check_plot(const TopDownPlot& plot) {
  if (plot.size < 200 || plot.size > 20000) {
    throw InputError("plot_top_down: size " + std::to_string(plot.size) +
                     " px is outside [200, 20000]");
  }
  check_finite(plot.target_W, "target_W");
  for (const auto& p : plot.roadmap_W) check_finite(p, "a roadmap point");
  for (const auto& path : plot.paths) {
    if (path.seen.size() != path.sensor_W.size()) {
      throw InputError("plot_top_down: path '" + path.label + "' has " +
                       std::to_string(path.sensor_W.size()) + " positions but " +
                       std::to_string(path.seen.size()) + " seen flags");
    }
    for (const auto& p : path.sensor_W) check_finite(p, "path '" + path.label + "'");
  }
  for (const auto* group : {&plot.occluders, &plot.obstacles}) {
    for (const auto& o : *group) {
      for (const auto& v : o.mesh.vertices) check_finite(v, "mesh '" + o.id + "'");
    }
  }
}

Eigen::AlignedBox2d fitted_region(const TopDownPlot& plot) {
  Eigen::AlignedBox2d box;
  auto add = [&](const Eigen::Vector3d& p) { box.extend(p.head<2>()); };
  add(plot.target_W);
  for (const auto& p : plot.roadmap_W) add(p);
  for (const auto& path : plot.paths)
    std::for_each(path.sensor_W.begin(), path.sensor_W.end(), add);
  for (const auto& o : plot.occluders) {
    std::for_each(o.mesh.vertices.begin(), o.mesh.vertices.end(), add);
  }
  const double extent = box.sizes().maxCoeff();
  const double margin = extent > 0.0 ? 0.05 * extent : 0.5;
  return {box.min().array() - margin, box.max().array() + margin};
}

// The largest 1, 2 or 5 times a power of ten [m] that is at most max_pixels long.
double nice_length(double pixels_per_metre, double max_pixels) {
  const double max_metres = max_pixels / pixels_per_metre;
  double power = std::pow(10.0, std::floor(std::log10(max_metres)));
  for (const double step : {5.0, 2.0, 1.0}) {
    if (step * power <= max_metres) return step * power;
  }
  return power;
}

std::string metres_label(double metres) {
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%g m", metres);
  return text.data();
}

PlotLayout layout_plot(const TopDownPlot& plot) {
  check_plot(plot);
  PlotLayout layout;
  layout.size = plot.size;
  const int s = layout.text_scale = std::max(1, plot.size / 400);
  layout.margin = std::max(8, plot.size / 40);
  const int m = layout.margin;
  layout.title_height = plot.title.empty() ? 0 : kTextLineHeight * s + m / 2;
  layout.swatch_width = 14 * s;
  layout.line_height = 12 * s;
  layout.scale_bar_slot = plot.size / 5;

  // Legend entries, flowed left to right into lines below the plot area.
  std::vector<LegendEntry>& legend = layout.legend;
  legend.push_back({LegendSymbol::scale_bar, kBlack, "0.000001 m"});  // text set below
  for (std::size_t i = 0; i < plot.paths.size(); ++i) {
    const auto& path = plot.paths[i];
    legend.push_back({LegendSymbol::path, path.colour,
                      path.label.empty() ? "path " + std::to_string(i + 1) : path.label});
  }
  if (!plot.paths.empty())
    legend.push_back({LegendSymbol::not_seen, kNotSeenColour, "target not seen"});
  if (!plot.occluders.empty())
    legend.push_back({LegendSymbol::occluder, kOccluderFill, "occluder"});
  if (!plot.obstacles.empty())
    legend.push_back({LegendSymbol::obstacle, kObstacleFill, "obstacle"});
  if (!plot.roadmap_W.empty())
    legend.push_back({LegendSymbol::roadmap, kRoadmapColour, "roadmap node"});
  legend.push_back({LegendSymbol::target, kBlack, "target"});
  if (!plot.paths.empty())
    legend.push_back({LegendSymbol::ends, kBlack, "S, D: start, destination"});

  auto entry_width = [&](const LegendEntry& e) {
    const int swatch = e.symbol == LegendSymbol::scale_bar ? layout.scale_bar_slot
                       : e.symbol == LegendSymbol::ends    ? 0
                                                           : layout.swatch_width + 3 * s;
    return swatch + text_width(e.text, s) + 10 * s;
  };
  int x = m, line = 0;
  for (auto& e : legend) {
    const int w = entry_width(e);
    if (x > m && x + w > plot.size - m) {
      x = m;
      ++line;
    }
    e.x = x;
    e.y = line;  // line index for now
    x += w;
  }
  const int legend_height = (line + 1) * layout.line_height + m / 2;
  const int legend_top = plot.size - m - legend_height + m / 2;
  for (auto& e : legend) e.y = legend_top + e.y * layout.line_height;

  layout.area = {m, m + layout.title_height, plot.size - m, plot.size - m - legend_height};
  const double area_w = layout.area.x1 - layout.area.x0, area_h = layout.area.y1 - layout.area.y0;
  layout.area_centre = {layout.area.x0 + area_w / 2.0, layout.area.y0 + area_h / 2.0};

  const Eigen::AlignedBox2d region = plot.region.isEmpty() ? fitted_region(plot) : plot.region;
  if (!region.min().allFinite() || !region.max().allFinite() || region.sizes().maxCoeff() <= 0.0) {
    throw InputError("plot_top_down: region has zero size or is not finite");
  }
  layout.region_centre = region.center();
  const Eigen::Vector2d extent = region.sizes();
  layout.pixels_per_metre = std::min(extent.x() > 0.0 ? area_w / extent.x() : area_h / extent.y(),
                                     extent.y() > 0.0 ? area_h / extent.y() : area_w / extent.x());
  layout.scale_bar = nice_length(layout.pixels_per_metre, layout.scale_bar_slot - 4.0 * s);
  legend.front().text = metres_label(layout.scale_bar);
  return layout;
}

// ---------------------------------------------------------------------------------------------
// Plot pieces

// The pixels a mesh covers seen from above: its projected faces, and its projected edges so that
// vertical walls (whose faces project to lines) show too.
PixelMask footprint(const geometry::TriangleMesh& mesh, const PlotLayout& layout,
                    const PixelRect& clip) {
  std::vector<Eigen::Vector2d> px;
  px.reserve(mesh.vertices.size());
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const auto& v : mesh.vertices) {
    px.push_back(layout.to_pixel(v));
    lo = lo.cwiseMin(px.back());
    hi = hi.cwiseMax(px.back());
  }
  PixelMask mask(mesh.vertices.empty() ? PixelRect{} : covering(lo, hi, clip));
  auto mark = [&](int x, int y) { mask.set(x, y); };
  for (const auto& t : mesh.triangles) {
    const auto &a = px.at(t[0]), &b = px.at(t[1]), &c = px.at(t[2]);
    for_each_pixel_in_triangle(a, b, c, mask.rect, mark);
    for_each_pixel_near_segment(a, b, 0.75, mask.rect, mark);
    for_each_pixel_near_segment(b, c, 0.75, mask.rect, mark);
    for_each_pixel_near_segment(c, a, 0.75, mask.rect, mark);
  }
  return mask;
}

// Light lines at the multiples of the scale bar's length.
void draw_grid(Image& image, const PlotLayout& layout) {
  const double step = layout.scale_bar, ppm = layout.pixels_per_metre;
  const PixelRect& area = layout.area;
  // World coordinates of the plot area's edges, in steps.
  const double x_lo = (layout.region_centre.x() + (area.x0 - layout.area_centre.x()) / ppm) / step;
  const double x_hi = (layout.region_centre.x() + (area.x1 - layout.area_centre.x()) / ppm) / step;
  const double y_lo = (layout.region_centre.y() - (area.y1 - layout.area_centre.y()) / ppm) / step;
  const double y_hi = (layout.region_centre.y() - (area.y0 - layout.area_centre.y()) / ppm) / step;
  for (auto k = std::lround(std::ceil(x_lo)); k <= std::lround(std::floor(x_hi)); ++k) {
    const double px = layout.to_pixel({static_cast<double>(k) * step, 0.0, 0.0}).x();
    draw_line(image, {px, double(area.y0)}, {px, double(area.y1)}, 1.0, kGridColour);
  }
  for (auto k = std::lround(std::ceil(y_lo)); k <= std::lround(std::floor(y_hi)); ++k) {
    const double py = layout.to_pixel({0.0, static_cast<double>(k) * step, 0.0}).y();
    draw_line(image, {double(area.x0), py}, {double(area.x1), py}, 1.0, kGridColour);
  }
}

void draw_target_marker(Image& image, const Eigen::Vector2d& at, int s) {
  draw_ring(image, at, 5.0 * s, s, kBlack);
  const Eigen::Vector2d dx(7.0 * s, 0.0), dy(0.0, 7.0 * s);
  draw_line(image, at - dx, at + dx, s, kBlack);
  draw_line(image, at - dy, at + dy, s, kBlack);
}

void draw_end_marker(Image& image, const Eigen::Vector2d& at, char letter, Rgb colour, int s) {
  fill_disc(image, at, 6.0 * s, kWhite);
  draw_ring(image, at, 5.5 * s, s, colour);
  draw_text(image, static_cast<int>(std::lround(at.x() - 2.5 * s)),
            static_cast<int>(std::lround(at.y() - 3.5 * s)), std::string_view(&letter, 1), colour,
            s);
}

void draw_legend(Image& image, const PlotLayout& layout) {
  const int s = layout.text_scale;
  const double mid = 3.5 * s;  // swatch centre below the entry's top, level with the text
  for (const auto& e : layout.legend) {
    const Eigen::Vector2d left(static_cast<double>(e.x), e.y + mid);
    const Eigen::Vector2d right(static_cast<double>(e.x + layout.swatch_width), e.y + mid);
    const Eigen::Vector2d centre = (left + right) / 2.0;
    int text_x = e.x + layout.swatch_width + 3 * s;
    switch (e.symbol) {
      case LegendSymbol::scale_bar: {
        const double length = layout.scale_bar * layout.pixels_per_metre;
        const Eigen::Vector2d end = left + Eigen::Vector2d(length, 0.0);
        const Eigen::Vector2d tick(0.0, 3.0 * s);
        draw_line(image, left, end, s, kBlack);
        draw_line(image, left - tick, left + tick, s, kBlack);
        draw_line(image, end - tick, end + tick, s, kBlack);
        text_x = e.x + static_cast<int>(std::lround(length)) + 4 * s;
        break;
      }
      case LegendSymbol::path:
      case LegendSymbol::not_seen:
        draw_line(image, left, right, 1.5 * s, e.colour);
        break;
      case LegendSymbol::occluder:
      case LegendSymbol::obstacle: {
        PixelMask mask({e.x + 2 * s, e.y, e.x + layout.swatch_width - 2 * s, e.y + 7 * s});
        std::fill(mask.bits.begin(), mask.bits.end(), std::uint8_t{1});
        const bool occluder = e.symbol == LegendSymbol::occluder;
        paint_mask(image, mask, e.colour, occluder ? kOccluderAlpha : 1.0,
                   occluder ? kOccluderOutline : kObstacleOutline, std::max(1, s / 2));
        break;
      }
      case LegendSymbol::roadmap:
        fill_disc(image, centre, 0.75 * s + 0.25, e.colour);
        break;
      case LegendSymbol::target:
        draw_target_marker(image, centre, std::max(1, s / 2));
        break;
      case LegendSymbol::ends:
        text_x = e.x;
        break;
    }
    draw_text(image, text_x, e.y, e.text, kBlack, s);
  }
}

// ---------------------------------------------------------------------------------------------
// Ray casting

// Unit (b - a) x (c - a) of a face; zero when degenerate.
Eigen::Vector3d unit_normal(const geometry::TriangleMesh& mesh, std::size_t f) {
  const Eigen::Vector3d& a = mesh.corner(f, 0);
  const Eigen::Vector3d n = (mesh.corner(f, 1) - a).cross(mesh.corner(f, 2) - a);
  const double length = n.norm();
  return length > 0.0 ? Eigen::Vector3d(n / length) : Eigen::Vector3d::Zero();
}

// The smallest t >= 0 with |origin + t dir - centre| = radius, if any.
std::optional<double> intersect_ball(const Eigen::Vector3d& centre, double radius,
                                     const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  const Eigen::Vector3d oc = origin - centre;
  const double a = dir.squaredNorm(), b = oc.dot(dir), c = oc.squaredNorm() - radius * radius;
  const double discriminant = b * b - a * c;
  if (discriminant < 0.0) return std::nullopt;
  const double root = std::sqrt(discriminant);
  for (const double t : {(-b - root) / a, (-b + root) / a}) {
    if (t >= 0.0) return t;
  }
  return std::nullopt;
}

constexpr Rgb kSkyLow{226, 233, 240}, kSkyHigh{118, 168, 226};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Image and PNG

Image::Image(int w, int h, Rgb fill) : width(w), height(h) {
  if (w < 0 || h < 0) {
    throw InputError("image size " + std::to_string(w) + " x " + std::to_string(h) +
                     " must not be negative");
  }
  pixels.resize(3 * static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (std::size_t i = 0; i < pixels.size(); i += 3) {
    pixels[i] = fill.r;
    pixels[i + 1] = fill.g;
    pixels[i + 2] = fill.b;
  }
}

Rgb Image::at(int x, int y) const {
  if (!contains(x, y)) {
    throw std::out_of_range("Image::at(" + std::to_string(x) + ", " + std::to_string(y) +
                            ") outside the " + std::to_string(width) + " x " +
                            std::to_string(height) + " image");
  }
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                             static_cast<std::size_t>(x));
  return {pixels[i], pixels[i + 1], pixels[i + 2]};
}

void Image::set(int x, int y, Rgb colour) {
  if (!contains(x, y)) return;
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                             static_cast<std::size_t>(x));
  pixels[i] = colour.r;
  pixels[i + 1] = colour.g;
  pixels[i + 2] = colour.b;
}

void write_png(const std::filesystem::path& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() !=
          3 * static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height)) {
    throw InputError(path.string() + ": cannot write an empty or inconsistent " +
                     std::to_string(image.width) + " x " + std::to_string(image.height) + " image");
  }
  // libpng's simplified API reports errors by return value, so no setjmp/longjmp crosses C++.
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  png_alloc_size_t size = 0;
  const auto stride = static_cast<png_int_32>(3 * image.width);
  std::vector<std::uint8_t> encoded;
  if (png_image_write_get_memory_size(png, size, 0, image.pixels.data(), stride, nullptr)) {
    encoded.resize(size);
    if (!png_image_write_to_memory(&png, encoded.data(), &size, 0, image.pixels.data(), stride,
                                   nullptr)) {
      encoded.clear();
    }
  }
  if (encoded.empty()) throw FileError(path.string() + ": PNG encoding failed: " + png.message);
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(encoded.data()), static_cast<std::streamsize>(size));
  });
}

Image read_png(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string() + ": cannot open for reading");
  const std::vector<char> bytes{std::istreambuf_iterator<char>(in),
                                std::istreambuf_iterator<char>()};
  if (in.bad()) throw FileError(path.string() + ": read failed");
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size())) {
    throw InputError(path.string() + ": not a readable PNG file: " + png.message);
  }
  if (static_cast<double>(png.width) * png.height > 1e9 || png.width > 1u << 30 ||
      png.height > 1u << 30) {
    png_image_free(&png);
    throw InputError(path.string() + ": PNG of " + std::to_string(png.width) + " x " +
                     std::to_string(png.height) + " pixels is too large");
  }
  png.format = PNG_FORMAT_RGB;
  Image image(static_cast<int>(png.width), static_cast<int>(png.height), Rgb{});
  if (!png_image_finish_read(&png, nullptr, image.pixels.data(), 0, nullptr)) {
    throw InputError(path.string() + ": corrupt PNG file: " + png.message);
  }
  return image;
}

// ---------------------------------------------------------------------------------------------
// Text

int text_width(std::string_view text, int scale) {
  check_text_scale(scale);
  std::size_t longest = 0, current = 0;
  for (const char c : text) {
    current = c == '\n' ? 0 : current + 1;
    longest = std::max(longest, current);
  }
  return longest == 0 ? 0 : static_cast<int>(longest * kGlyphAdvance - 1) * scale;
}

void draw_text(Image& image, int x, int y, std::string_view text, Rgb colour, int scale) {
  check_text_scale(scale);
  int pen_x = x, pen_y = y;
  for (const char c : text) {
    if (c == '\n') {
      pen_x = x;
      pen_y += kTextLineHeight * scale;
      continue;
    }
    const auto& columns = glyph(c);
    for (int col = 0; col < 5; ++col) {
      for (int row = 0; row < 8; ++row) {
        if ((columns[static_cast<std::size_t>(col)] >> row & 1) == 0) continue;
        fill_rect(image,
                  {pen_x + col * scale, pen_y + row * scale, pen_x + (col + 1) * scale,
                   pen_y + (row + 1) * scale},
                  colour);
      }
    }
    pen_x += kGlyphAdvance * scale;
  }
}

// ---------------------------------------------------------------------------------------------
// Top-down plot

Eigen::Vector2d top_down_pixel(const TopDownPlot& plot, const Eigen::Vector3d& p_W) {
  return layout_plot(plot).to_pixel(p_W);
}

Image plot_top_down(const TopDownPlot& plot) {
  const PlotLayout layout = layout_plot(plot);
  const int s = layout.text_scale;
  Image image(plot.size, plot.size, kWhite);
  draw_grid(image, layout);

  const PixelRect clip = layout.area;
  for (const auto& o : plot.obstacles) {
    throw_if_cancelled(plot.cancelled);  // a large mesh takes long to rasterise
    paint_mask(image, footprint(o.mesh, layout, clip), kObstacleFill, 1.0, kObstacleOutline,
               std::max(1, s / 2));
  }
  for (const auto& o : plot.occluders) {
    throw_if_cancelled(plot.cancelled);
    paint_mask(image, footprint(o.mesh, layout, clip), kOccluderFill, kOccluderAlpha,
               kOccluderOutline, s);
  }
  for (const auto& p : plot.roadmap_W) {
    fill_disc(image, layout.to_pixel(p), 0.75 * s + 0.25, kRoadmapColour);
  }

  // Each sample colours the halves of the segments next to it: the path colour where the target
  // is seen, the warning colour where not.
  const double path_width = 1.5 * s;
  for (const auto& path : plot.paths) {
    throw_if_cancelled(plot.cancelled);
    auto colour_at = [&](std::size_t i) { return path.seen[i] ? path.colour : kNotSeenColour; };
    for (std::size_t i = 0; i + 1 < path.sensor_W.size(); ++i) {
      const Eigen::Vector2d a = layout.to_pixel(path.sensor_W[i]);
      const Eigen::Vector2d b = layout.to_pixel(path.sensor_W[i + 1]);
      const Eigen::Vector2d mid = (a + b) / 2.0;
      draw_line(image, a, mid, path_width, colour_at(i));
      draw_line(image, mid, b, path_width, colour_at(i + 1));
    }
    if (path.sensor_W.size() == 1) {
      fill_disc(image, layout.to_pixel(path.sensor_W[0]), path_width, colour_at(0));
    }
  }
  draw_target_marker(image, layout.to_pixel(plot.target_W), s);
  for (const auto& path : plot.paths) {
    if (path.sensor_W.empty()) continue;
    draw_end_marker(image, layout.to_pixel(path.sensor_W.front()), 'S', path.colour, s);
    draw_end_marker(image, layout.to_pixel(path.sensor_W.back()), 'D', path.colour, s);
  }

  // Whatever spilled over the plot area's edge is cut off by the bands around it.
  fill_rect(image, {0, 0, plot.size, layout.area.y0}, kWhite);
  fill_rect(image, {0, layout.area.y1, plot.size, plot.size}, kWhite);
  fill_rect(image, {0, layout.area.y0, layout.area.x0, layout.area.y1}, kWhite);
  fill_rect(image, {layout.area.x1, layout.area.y0, plot.size, layout.area.y1}, kWhite);
  draw_rect_outline(
      image, {layout.area.x0 - 1, layout.area.y0 - 1, layout.area.x1 + 1, layout.area.y1 + 1}, 1,
      kBlack);
  if (!plot.title.empty()) {
    draw_text(image, (plot.size - text_width(plot.title, s)) / 2, layout.margin / 2, plot.title,
              kBlack, s);
  }
  draw_legend(image, layout);
  return image;
}

// ---------------------------------------------------------------------------------------------
// Camera view

View render_view(const ViewScene& scene, const ViewCamera& camera) {
  const geometry::CameraFrustum frustum(
      {.horizontal_fov = camera.horizontal_fov, .vertical_fov = camera.vertical_fov});
  if (camera.width <= 0 || camera.height <= 0 || camera.width > 16384 || camera.height > 16384) {
    throw InputError("render_view: camera size " + std::to_string(camera.width) + " x " +
                     std::to_string(camera.height) + " px is outside [1, 16384]");
  }
  if (!(scene.target_radius > 0.0) || !std::isfinite(scene.target_radius)) {
    throw InputError("render_view: target_radius " + std::to_string(scene.target_radius) +
                     " m must be positive");
  }
  // The caster's meshes: the occluders, then the obstacles.
  std::vector<geometry::TriangleMesh> meshes = scene.occluders;
  meshes.insert(meshes.end(), scene.obstacles.begin(), scene.obstacles.end());
  const geometry::RayCaster caster(meshes);
  auto is_occluder = [&](const geometry::RayHit& hit) { return hit.mesh < scene.occluders.size(); };
  std::vector<bool> one_sided;  // per occluder: open, it hides only what its front side faces
  for (const auto& mesh : scene.occluders) one_sided.push_back(!geometry::is_closed(mesh));

  const Eigen::Vector3d origin = camera.X_WC.translation();
  const Eigen::Matrix3d R_WC = camera.X_WC.rotation();
  const Eigen::Vector3d p_C = camera.X_WC.inverse() * scene.target_W;

  View view;
  // As geometry::LineOfSightOracle: any face of a closed occluder on the closed segment hides the
  // target; a face of an open one only if the target is on its front side.
  auto hides_target = [&](const geometry::RayHit& hit) {
    if (!is_occluder(hit)) return false;
    const geometry::TriangleMesh& mesh = meshes[hit.mesh];
    const Eigen::Vector3d to_target = scene.target_W - mesh.corner(hit.triangle, 0);
    return !one_sided[hit.mesh] || unit_normal(mesh, hit.triangle).dot(to_target) > 0.0;
  };
  const bool blocked = caster.any_hit(geometry::Ray::segment(origin, scene.target_W), hides_target);
  const bool in_view = frustum.contains(p_C);
  view.target_seen = in_view && !blocked && origin != scene.target_W;

  const double fx = camera.width / 2.0 / std::tan(camera.horizontal_fov / 2.0);
  const double fy = camera.height / 2.0 / std::tan(camera.vertical_fov / 2.0);
  view.image = Image(camera.width, camera.height, Rgb{});
  for (int y = 0; y < camera.height; ++y) {
    throw_if_cancelled(scene.cancelled);  // per row: a large image or scene takes seconds
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Vector3d d_C((x + 0.5 - camera.width / 2.0) / fx,
                                (y + 0.5 - camera.height / 2.0) / fy, 1.0);
      const Eigen::Vector3d d_W = R_WC * d_C.normalized();
      const auto hit = caster.first_hit({.origin = origin, .direction = d_W, .t_min = 1e-9});
      const auto ball = intersect_ball(scene.target_W, scene.target_radius, origin, d_W);
      Rgb colour;
      if (ball && (!hit || *ball <= hit->distance)) {
        colour = kTargetColour;
      } else if (hit) {
        const Rgb base = is_occluder(*hit) ? kOccluderColour : kObstacleColour;
        const Eigen::Vector3d normal = unit_normal(meshes[hit->mesh], hit->triangle);
        colour = scaled(base, 0.35 + 0.65 * std::abs(normal.dot(d_W)));
      } else {
        colour = mixed(kSkyLow, kSkyHigh, (d_W.z() + 1.0) / 2.0);
      }
      view.image.set(x, y, colour);
    }
  }

  const Rgb status = view.target_seen ? kSeenBorderColour : kHiddenBorderColour;
  const int border = std::max(1, std::min(camera.width, camera.height) / 60);
  if (in_view && p_C.z() > 0.0) {
    const Eigen::Vector2d at(camera.width / 2.0 + fx * p_C.x() / p_C.z(),
                             camera.height / 2.0 + fy * p_C.y() / p_C.z());
    draw_ring(view.image, at, std::max(4.0, std::min(camera.width, camera.height) / 20.0), 1.0,
              status);
  }
  draw_rect_outline(view.image, whole(view.image), border, status);
  return view;
}

// ---------------------------------------------------------------------------------------------
// Contact sheet

Image contact_sheet(const std::vector<std::vector<Image>>& rows,
                    const std::vector<std::string>& row_captions, int gap) {
  if (gap < 0) throw InputError("contact_sheet: gap " + std::to_string(gap) + " must be >= 0");
  if (!row_captions.empty() && row_captions.size() != rows.size()) {
    throw InputError("contact_sheet: " + std::to_string(row_captions.size()) + " captions for " +
                     std::to_string(rows.size()) + " rows");
  }
  auto caption = [&](std::size_t r) {
    return row_captions.empty() ? std::string() : row_captions[r];
  };
  int width = 0, height = gap;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    int row_width = 0, row_height = 0;
    for (std::size_t i = 0; i < rows[r].size(); ++i) {
      row_width += rows[r][i].width + (i > 0 ? gap : 0);
      row_height = std::max(row_height, rows[r][i].height);
    }
    width = std::max({width, row_width, text_width(caption(r))});
    height += (caption(r).empty() ? 0 : kTextLineHeight + gap) + row_height + gap;
  }
  Image sheet(width + 2 * gap, height, kWhite);
  int y = gap;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (!caption(r).empty()) {
      draw_text(sheet, gap, y, caption(r), kBlack);
      y += kTextLineHeight + gap;
    }
    int x = gap, row_height = 0;
    for (const auto& image : rows[r]) {
      for (int iy = 0; iy < image.height; ++iy) {
        for (int ix = 0; ix < image.width; ++ix) sheet.set(x + ix, y + iy, image.at(ix, iy));
      }
      x += image.width + gap;
      row_height = std::max(row_height, image.height);
    }
    y += row_height + gap;
  }
  return sheet;
}

}  // namespace sightline::apps
