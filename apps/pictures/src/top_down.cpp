// The top-down plot as an SVG document. Every number is written with two decimals (trailing
// zeros dropped), every element on its own line, so that two runs give the same bytes and a
// change to the plot shows as a readable diff.

#include "sightline/pictures/top_down.hpp"

#include <array>
#include <cstdio>
#include <locale>
#include <ostream>
#include <sstream>
#include <string_view>

#include "sightline/geometry/atomic_file.hpp"
#include "top_down_layout_internal.hpp"

namespace sightline::apps {
namespace {

using internal::LegendSymbol;
using internal::PlotLayout;

// A coordinate or length: two decimals, no trailing zeros, never "-0".
std::string num(double v) {
  std::array<char, 64> text{};
  std::snprintf(text.data(), text.size(), "%.2f", v);
  std::string s = text.data();
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  return s == "-0" ? "0" : s;
}

std::string colour(Rgb c) {
  std::array<char, 8> text{};
  std::snprintf(text.data(), text.size(), "#%02x%02x%02x", c.r, c.g, c.b);
  return text.data();
}

// The length of the UTF-8 sequence starting at s[i], or 0 when it is not one.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char lead = byte(i);
  const std::size_t n = lead < 0x80                   ? 1
                        : lead >= 0xC2 && lead < 0xE0 ? 2
                        : lead >= 0xE0 && lead < 0xF0 ? 3
                        : lead >= 0xF0 && lead < 0xF5 ? 4
                                                      : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
  }
  return n;
}

// Text content or an attribute value: markup characters escaped; control characters and bytes
// that are not UTF-8 (which XML does not allow) replaced by '?'.
std::string escaped(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    const std::size_t n = utf8_length(text, i);
    if (n > 1) {
      out.append(text.substr(i, n));
      i += n;
      continue;
    }
    ++i;
    if (n == 0 || (static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7F) {
      out += '?';
    } else if (c == '&') {
      out += "&amp;";
    } else if (c == '<') {
      out += "&lt;";
    } else if (c == '>') {
      out += "&gt;";
    } else if (c == '"') {
      out += "&quot;";
    } else if (c == '\'') {
      out += "&apos;";
    } else {
      out += c;
    }
  }
  return out;
}

std::string xy(const char* x, const char* y, const Eigen::Vector2d& p) {
  return std::string(" ") + x + "=\"" + num(p.x()) + "\" " + y + "=\"" + num(p.y()) + "\"";
}

std::string line(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return "<line" + xy("x1", "y1", a) + xy("x2", "y2", b) + "/>\n";
}

std::string circle(const Eigen::Vector2d& centre, double radius, const std::string& attributes) {
  return "<circle" + xy("cx", "cy", centre) + " r=\"" + num(radius) + "\"" + attributes + "/>\n";
}

std::string text(const Eigen::Vector2d& baseline_start, std::string_view content,
                 const std::string& attributes = "") {
  return "<text" + xy("x", "y", baseline_start) + attributes + ">" + escaped(content) + "</text>\n";
}

// The faces of a mesh seen from above as path data, each triangle a closed subpath turned
// the same way, so that the nonzero rule fills their union once.
std::string footprint_path(const geometry::TriangleMesh& mesh, const PlotLayout& layout) {
  std::string d;
  for (const auto& t : mesh.triangles) {
    Eigen::Vector2d a = layout.to_pixel(mesh.vertices.at(t[0]));
    Eigen::Vector2d b = layout.to_pixel(mesh.vertices.at(t[1]));
    const Eigen::Vector2d c = layout.to_pixel(mesh.vertices.at(t[2]));
    if ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x() < 0.0) std::swap(a, b);
    if (!d.empty()) d += ' ';
    d += "M" + num(a.x()) + " " + num(a.y()) + "L" + num(b.x()) + " " + num(b.y()) + "L" +
         num(c.x()) + " " + num(c.y()) + "Z";
  }
  return d;
}

// A mesh's footprint: its union filled (translucent for occluders), outlined just outside the
// union (the stroke of every face edge, masked by the union) so that vertical walls, whose faces
// project to lines, show as outline-coloured lines.
struct Footprint {
  std::string id;  // of the path in <defs>
  std::string name;
  Rgb fill, outline;
  double opacity = 1.0, outline_width = 1.0;
};

void define_footprint(std::ostream& out, const Footprint& f, const std::string& d, int size) {
  out << "<path id=\"" << f.id << "\" d=\"" << d << "\"/>\n"
      << "<mask id=\"" << f.id << "-outside\" maskUnits=\"userSpaceOnUse\" x=\"0\" y=\"0\" width=\""
      << size << "\" height=\"" << size << "\">"
      << "<rect width=\"" << size << "\" height=\"" << size << "\" fill=\"#ffffff\"/>"
      << "<use xlink:href=\"#" << f.id << "\" fill=\"#000000\"/></mask>\n";
}

void draw_footprint(std::ostream& out, const Footprint& f) {
  out << "<g>\n<title>" << escaped(f.name) << "</title>\n"
      << "<use xlink:href=\"#" << f.id << "\" fill=\"none\" stroke=\"" << colour(f.outline)
      << "\" stroke-width=\"" << num(2.0 * f.outline_width)
      << "\" stroke-linejoin=\"round\" stroke-linecap=\"round\" mask=\"url(#" << f.id
      << "-outside)\"/>\n"
      << "<use xlink:href=\"#" << f.id << "\" fill=\"" << colour(f.fill) << "\"";
  if (f.opacity < 1.0) out << " fill-opacity=\"" << num(f.opacity) << "\"";
  out << "/>\n</g>\n";
}

std::vector<Footprint> footprints(const TopDownPlot& plot, int s) {
  std::vector<Footprint> out;
  for (std::size_t i = 0; i < plot.obstacles.size(); ++i) {
    out.push_back({"obstacle-" + std::to_string(i + 1), plot.obstacles[i].id,
                   internal::kObstacleFill, internal::kObstacleOutline, 1.0,
                   static_cast<double>(std::max(1, s / 2))});
  }
  for (std::size_t i = 0; i < plot.occluders.size(); ++i) {
    out.push_back({"occluder-" + std::to_string(i + 1), plot.occluders[i].id,
                   internal::kOccluderFill, internal::kOccluderOutline, internal::kOccluderAlpha,
                   static_cast<double>(s)});
  }
  return out;
}

// Light lines at the multiples of the scale bar's length.
void draw_grid(std::ostream& out, const PlotLayout& layout) {
  const double step = layout.scale_bar, ppm = layout.pixels_per_metre;
  const internal::PixelRect& area = layout.area;
  // World coordinates of the plot area's edges, in steps.
  const double x_lo = (layout.region_centre.x() + (area.x0 - layout.area_centre.x()) / ppm) / step;
  const double x_hi = (layout.region_centre.x() + (area.x1 - layout.area_centre.x()) / ppm) / step;
  const double y_lo = (layout.region_centre.y() - (area.y1 - layout.area_centre.y()) / ppm) / step;
  const double y_hi = (layout.region_centre.y() - (area.y0 - layout.area_centre.y()) / ppm) / step;
  out << "<g id=\"grid\" stroke=\"" << colour(internal::kGridColour) << "\" stroke-width=\"1\">\n";
  for (auto k = std::lround(std::ceil(x_lo)); k <= std::lround(std::floor(x_hi)); ++k) {
    const double px = layout.to_pixel({static_cast<double>(k) * step, 0.0, 0.0}).x();
    out << line({px, double(area.y0)}, {px, double(area.y1)});
  }
  for (auto k = std::lround(std::ceil(y_lo)); k <= std::lround(std::floor(y_hi)); ++k) {
    const double py = layout.to_pixel({0.0, static_cast<double>(k) * step, 0.0}).y();
    out << line({double(area.x0), py}, {double(area.x1), py});
  }
  out << "</g>\n";
}

// A cross in a circle, `s` the scale of its lines.
void draw_target_marker(std::ostream& out, const Eigen::Vector2d& at, int s,
                        const std::string& id) {
  const Eigen::Vector2d dx(7.0 * s, 0.0), dy(0.0, 7.0 * s);
  out << "<g" << (id.empty() ? "" : " id=\"" + id + "\"") << " fill=\"none\" stroke=\""
      << colour(internal::kBlack) << "\" stroke-width=\"" << s << "\" stroke-linecap=\"round\">\n"
      << circle(at, 5.0 * s, "") << line(at - dx, at + dx) << line(at - dy, at + dy) << "</g>\n";
}

void draw_end_marker(std::ostream& out, const Eigen::Vector2d& at, char letter, Rgb c, int s) {
  out << circle(at, 6.0 * s, " fill=\"#ffffff\"")
      << circle(at, 5.5 * s,
                " fill=\"none\" stroke=\"" + colour(c) + "\" stroke-width=\"" + num(s) + "\"")
      << text(at + Eigen::Vector2d(0.0, 3.5 * s), std::string_view(&letter, 1),
              " text-anchor=\"middle\" fill=\"" + colour(c) + "\"");
}

// Each sample colours the halves of the segments next to it: the path's colour where the target
// is seen, the warning colour where not. One polyline per run of samples of the same colour.
void draw_path(std::ostream& out, const PlotPath& path, const PlotLayout& layout, std::size_t n,
               int s) {
  const double width = 1.5 * s;
  auto colour_at = [&](std::size_t i) { return path.seen[i] ? path.colour : kNotSeenColour; };
  out << "<g id=\"path-" << n << "\" fill=\"none\" stroke-width=\"" << num(width)
      << "\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n<title>" << escaped(path.label)
      << "</title>\n";
  std::vector<Eigen::Vector2d> px;
  for (const auto& p : path.sensor_W) px.push_back(layout.to_pixel(p));
  if (px.size() == 1) {
    out << circle(px[0], width, " fill=\"" + colour(colour_at(0)) + "\" stroke=\"none\"");
  }
  for (std::size_t a = 0; px.size() > 1 && a < px.size();) {
    std::size_t b = a;
    while (b + 1 < px.size() && colour_at(b + 1) == colour_at(a)) ++b;
    std::string points;
    auto add = [&](const Eigen::Vector2d& p) {
      points += (points.empty() ? "" : " ") + num(p.x()) + "," + num(p.y());
    };
    if (a > 0) add((px[a - 1] + px[a]) / 2.0);
    for (std::size_t i = a; i <= b; ++i) add(px[i]);
    if (b + 1 < px.size()) add((px[b] + px[b + 1]) / 2.0);
    out << "<polyline stroke=\"" << colour(colour_at(a)) << "\" points=\"" << points << "\"/>\n";
    a = b + 1;
  }
  out << "</g>\n";
}

void draw_legend(std::ostream& out, const PlotLayout& layout) {
  const int s = layout.text_scale;
  const double mid = 3.5 * s;  // swatch centre below the entry's top, level with the text
  out << "<g id=\"legend\">\n";
  for (const auto& e : layout.legend) {
    const Eigen::Vector2d left(static_cast<double>(e.x), e.y + mid);
    const Eigen::Vector2d right(static_cast<double>(e.x + layout.swatch_width), e.y + mid);
    const Eigen::Vector2d centre = (left + right) / 2.0;
    int text_x = e.x + layout.swatch_width + 3 * s;
    const std::string black = colour(internal::kBlack);
    switch (e.symbol) {
      case LegendSymbol::scale_bar: {
        const double length = layout.scale_bar * layout.pixels_per_metre;
        const Eigen::Vector2d end = left + Eigen::Vector2d(length, 0.0);
        const Eigen::Vector2d tick(0.0, 3.0 * s);
        out << "<g id=\"scale-bar\" stroke=\"" << black << "\" stroke-width=\"" << s
            << "\" stroke-linecap=\"round\">\n"
            << line(left, end) << line(left - tick, left + tick) << line(end - tick, end + tick)
            << "</g>\n";
        text_x = e.x + static_cast<int>(std::lround(length)) + 4 * s;
        break;
      }
      case LegendSymbol::path:
      case LegendSymbol::not_seen:
        out << "<line" << xy("x1", "y1", left) << xy("x2", "y2", right) << " stroke=\""
            << colour(e.colour) << "\" stroke-width=\"" << num(1.5 * s)
            << "\" stroke-linecap=\"round\"/>\n";
        break;
      case LegendSymbol::occluder:
      case LegendSymbol::obstacle: {
        const bool occluder = e.symbol == LegendSymbol::occluder;
        const double w = std::max(1, s / 2);  // the stroke lies inside the swatch
        const Eigen::Vector2d corner(e.x + 2 * s + w / 2.0, e.y + w / 2.0);
        out << "<rect" << xy("x", "y", corner) << " width=\""
            << num(layout.swatch_width - 4.0 * s - w) << "\" height=\"" << num(7.0 * s - w)
            << "\" fill=\"" << colour(e.colour) << "\""
            << (occluder ? " fill-opacity=\"" + num(internal::kOccluderAlpha) + "\"" : "")
            << " stroke=\""
            << colour(occluder ? internal::kOccluderOutline : internal::kObstacleOutline)
            << "\" stroke-width=\"" << num(w) << "\"/>\n";
        break;
      }
      case LegendSymbol::roadmap:
        out << circle(centre, 0.75 * s + 0.25, " fill=\"" + colour(e.colour) + "\"");
        break;
      case LegendSymbol::target:
        draw_target_marker(out, centre, std::max(1, s / 2), "");
        break;
      case LegendSymbol::ends:
        text_x = e.x;
        break;
    }
    out << text({static_cast<double>(text_x), e.y + 7.0 * s}, e.text);
  }
  out << "</g>\n";
}

}  // namespace

Eigen::Vector2d top_down_pixel(const TopDownPlot& plot, const Eigen::Vector3d& p_W) {
  return internal::layout_plot(plot).to_pixel(p_W);
}

std::string top_down_svg(const TopDownPlot& plot) {
  const PlotLayout layout = internal::layout_plot(plot);
  const int s = layout.text_scale, size = plot.size;
  const internal::PixelRect& area = layout.area;
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" "
         "version=\"1.1\" width=\""
      << size << "\" height=\"" << size << "\" viewBox=\"0 0 " << size << " " << size
      << "\" font-family=\"DejaVu Sans Mono, Menlo, Consolas, monospace\" font-size=\"" << 10 * s
      << "\">\n";
  if (!plot.title.empty()) out << "<title>" << escaped(plot.title) << "</title>\n";

  // The footprints are defined once and used twice: filled, and outlined outside themselves.
  const std::vector<Footprint> meshes = footprints(plot, s);
  out << "<defs>\n<clipPath id=\"plot-area\"><rect x=\"" << area.x0 << "\" y=\"" << area.y0
      << "\" width=\"" << area.x1 - area.x0 << "\" height=\"" << area.y1 - area.y0
      << "\"/></clipPath>\n";
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    throw_if_cancelled(plot.cancelled);
    const auto& mesh = i < plot.obstacles.size() ? plot.obstacles[i].mesh
                                                 : plot.occluders[i - plot.obstacles.size()].mesh;
    define_footprint(out, meshes[i], footprint_path(mesh, layout), size);
  }
  out << "</defs>\n"
      << "<rect width=\"" << size << "\" height=\"" << size << "\" fill=\"#ffffff\"/>\n"
      << "<g clip-path=\"url(#plot-area)\">\n";
  draw_grid(out, layout);
  out << "<g id=\"obstacles\">\n";
  for (std::size_t i = 0; i < plot.obstacles.size(); ++i) draw_footprint(out, meshes[i]);
  out << "</g>\n<g id=\"occluders\">\n";
  for (std::size_t i = plot.obstacles.size(); i < meshes.size(); ++i) {
    draw_footprint(out, meshes[i]);
  }
  out << "</g>\n<g id=\"roadmap\" fill=\"" << colour(internal::kRoadmapColour) << "\">\n";
  for (const auto& p : plot.roadmap_W) out << circle(layout.to_pixel(p), 0.75 * s + 0.25, "");
  out << "</g>\n<g id=\"paths\">\n";
  for (std::size_t i = 0; i < plot.paths.size(); ++i) {
    throw_if_cancelled(plot.cancelled);
    draw_path(out, plot.paths[i], layout, i + 1, s);
  }
  out << "</g>\n";
  draw_target_marker(out, layout.to_pixel(plot.target_W), s, "target");
  out << "<g id=\"ends\">\n";
  for (const auto& path : plot.paths) {
    if (path.sensor_W.empty()) continue;
    draw_end_marker(out, layout.to_pixel(path.sensor_W.front()), 'S', path.colour, s);
    draw_end_marker(out, layout.to_pixel(path.sensor_W.back()), 'D', path.colour, s);
  }
  out << "</g>\n</g>\n";

  // The plot area's frame: the pixel band just outside it.
  out << "<rect x=\"" << num(area.x0 - 0.5) << "\" y=\"" << num(area.y0 - 0.5) << "\" width=\""
      << area.x1 - area.x0 + 1 << "\" height=\"" << area.y1 - area.y0 + 1
      << "\" fill=\"none\" stroke=\"#000000\" stroke-width=\"1\"/>\n";
  if (!plot.title.empty()) {
    out << text({size / 2.0, layout.margin / 2 + 7.0 * s}, plot.title,
                " id=\"title\" text-anchor=\"middle\"");
  }
  draw_legend(out, layout);
  out << "</svg>\n";
  return out.str();
}

void write_svg(const std::filesystem::path& path, const std::string& svg) {
  write_file_atomically(path, [&](std::ostream& out) { out << svg; });
}

}  // namespace sightline::apps
