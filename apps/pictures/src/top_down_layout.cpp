// The top-down plot's layout (top_down_layout_internal.hpp).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "sightline/geometry/error.hpp"
#include "sightline/pictures/text.hpp"
#include "top_down_layout_internal.hpp"

namespace sightline::apps::internal {
namespace {

void check_finite(const Eigen::Vector3d& p, const std::string& what) {
  if (!p.allFinite()) throw InputError("top_down_svg: " + what + " has a non-finite coordinate");
}

void check_plot(const TopDownPlot& plot) {
  if (plot.size < 200 || plot.size > 20000) {
    throw InputError("top_down_svg: size " + std::to_string(plot.size) +
                     " px is outside [200, 20000]");
  }
  check_finite(plot.target_W, "target_W");
  for (const auto& p : plot.roadmap_W) check_finite(p, "a roadmap point");
  for (const auto& path : plot.paths) {
    if (path.seen.size() != path.sensor_W.size()) {
      throw InputError("top_down_svg: path '" + path.label + "' has " +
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

}  // namespace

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
    throw InputError("top_down_svg: region has zero size or is not finite");
  }
  layout.region_centre = region.center();
  const Eigen::Vector2d extent = region.sizes();
  layout.pixels_per_metre = std::min(extent.x() > 0.0 ? area_w / extent.x() : area_h / extent.y(),
                                     extent.y() > 0.0 ? area_h / extent.y() : area_w / extent.x());
  layout.scale_bar = nice_length(layout.pixels_per_metre, layout.scale_bar_slot - 4.0 * s);
  legend.front().text = metres_label(layout.scale_bar);
  return layout;
}

}  // namespace sightline::apps::internal
