#pragma once
/// @file
/// Contact sheets: rows of images (frames seen from the sensor) on one image.

#include <string>
#include <vector>

#include "sightline/pictures/image.hpp"

namespace sightline::apps {

/// Lays images out in rows, each row left to right, top-aligned, on white, with `gap` pixels
/// around and between all images and rows. A row with a non-empty caption gets a text line
/// (kTextLineHeight px) plus `gap` above its images. The sheet is as wide as the widest row
/// (its images and gaps, or its caption if that is wider) plus the outer gaps. `row_captions` is
/// empty or has one entry per row. Throws InputError otherwise or for a negative gap.
[[nodiscard]] Image contact_sheet(const std::vector<std::vector<Image>>& rows,
                                  const std::vector<std::string>& row_captions, int gap = 6);

}  // namespace sightline::apps
