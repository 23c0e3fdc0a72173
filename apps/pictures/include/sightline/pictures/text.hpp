#pragma once
/// @file
/// Text on images in a built-in 5x7 bitmap font (captions of frames and contact sheets), and the
/// font's metrics, which the top-down plot's layout also uses.

#include <string_view>

#include "sightline/pictures/image.hpp"

namespace sightline::apps {

/// Height [px] of a line of draw_text at scale 1 (glyphs are 5x7 in 6x8 cells, descenders of
/// g, j, p, q, y in the eighth row).
inline constexpr int kTextLineHeight = 8;
/// Width [px] of `text` drawn by draw_text at `scale`. Throws InputError for scale < 1.
[[nodiscard]] int text_width(std::string_view text, int scale = 1);

/// Draws `text` with its top-left corner at (x, y) in a built-in 5x7 bitmap font (ASCII 32..126;
/// other bytes are drawn as '?'), each font pixel a `scale` x `scale` block. Clips at the image
/// edges. Throws InputError for scale < 1.
void draw_text(Image& image, int x, int y, std::string_view text, Rgb colour, int scale = 1);

}  // namespace sightline::apps
