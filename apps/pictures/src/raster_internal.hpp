#pragma once
// Internal to sightline::pictures: the pixel primitives of the raster pictures (frames and
// contact sheets).
//
// The rasteriser is hand-written on purpose: Debian has no well-kept small C++ raster library
// worth the dependency (Cairo/Skia/AGG are far larger than lines, dots and a bitmap font).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "sightline/pictures/image.hpp"

namespace sightline::apps::internal {

// (1 - t) a + t b, and c scaled by `factor`, each channel rounded and clamped to [0, 255].
[[nodiscard]] Rgb mixed(Rgb a, Rgb b, double t);
[[nodiscard]] Rgb scaled(Rgb c, double factor);

// A half-open pixel rectangle [x0, x1) x [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  [[nodiscard]] PixelRect intersected(const PixelRect& o) const {
    return {std::max(x0, o.x0), std::max(y0, o.y0), std::min(x1, o.x1), std::min(y1, o.y1)};
  }
};

[[nodiscard]] inline PixelRect whole(const Image& image) {
  return {0, 0, image.width, image.height};
}

// The pixels whose centres may lie within [lo, hi] (pixel coordinates), clipped.
[[nodiscard]] inline PixelRect covering(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                                        const PixelRect& clip) {
  const PixelRect r{static_cast<int>(std::floor(std::max(lo.x(), -1e9))),
                    static_cast<int>(std::floor(std::max(lo.y(), -1e9))),
                    static_cast<int>(std::ceil(std::min(hi.x(), 1e9))) + 1,
                    static_cast<int>(std::ceil(std::min(hi.y(), 1e9))) + 1};
  return r.intersected(clip);
}

[[nodiscard]] inline Eigen::Vector2d centre_of(int x, int y) { return {x + 0.5, y + 0.5}; }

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

void fill_rect(Image& image, const PixelRect& rect, Rgb colour);
// The `width`-pixel band just inside `rect`.
void draw_rect_outline(Image& image, const PixelRect& rect, int width, Rgb colour);
// The pixels whose centres are within width / 2 of the circle of `radius` about `centre`.
void draw_ring(Image& image, const Eigen::Vector2d& centre, double radius, double width,
               Rgb colour);

}  // namespace sightline::apps::internal
