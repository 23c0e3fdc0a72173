#include "raster_internal.hpp"

namespace sightline::apps::internal {
namespace {

std::uint8_t to_byte(double value) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
}

}  // namespace

Rgb scaled(Rgb c, double factor) {
  return {to_byte(c.r * factor), to_byte(c.g * factor), to_byte(c.b * factor)};
}

Rgb mixed(Rgb a, Rgb b, double t) {
  return {to_byte(a.r + (b.r - a.r) * t), to_byte(a.g + (b.g - a.g) * t),
          to_byte(a.b + (b.b - a.b) * t)};
}

void fill_rect(Image& image, const PixelRect& rect, Rgb colour) {
  const PixelRect r = rect.intersected(whole(image));
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) image.set(x, y, colour);
  }
}

void draw_rect_outline(Image& image, const PixelRect& rect, int width, Rgb colour) {
  fill_rect(image, {rect.x0, rect.y0, rect.x1, rect.y0 + width}, colour);
  fill_rect(image, {rect.x0, rect.y1 - width, rect.x1, rect.y1}, colour);
  fill_rect(image, {rect.x0, rect.y0, rect.x0 + width, rect.y1}, colour);
  fill_rect(image, {rect.x1 - width, rect.y0, rect.x1, rect.y1}, colour);
}

void draw_ring(Image& image, const Eigen::Vector2d& centre, double radius, double width,
               Rgb colour) {
  const double outer = radius + width / 2.0, inner = std::max(0.0, radius - width / 2.0);
  for_each_pixel_near_segment(centre, centre, outer, whole(image), [&](int x, int y) {
    if ((centre_of(x, y) - centre).squaredNorm() >= inner * inner) image.set(x, y, colour);
  });
}

}  // namespace sightline::apps::internal
