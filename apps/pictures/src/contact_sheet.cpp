// Contact sheets of frames.

#include "sightline/pictures/contact_sheet.hpp"

#include <algorithm>
#include <string>

#include "sightline/geometry/error.hpp"
#include "sightline/pictures/text.hpp"

namespace sightline::apps {

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kBlack{0, 0, 0};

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
