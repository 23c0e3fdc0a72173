// Contact sheets: layout and sizes.

#include "sightline/pictures/contact_sheet.hpp"

#include <gtest/gtest.h>

#include "sightline/geometry/error.hpp"

namespace sightline::apps {
namespace {

constexpr Rgb kWhite{255, 255, 255};

TEST(ContactSheet, SizesAddUpWithTheGaps) {
  const Rgb red{255, 0, 0}, green{0, 255, 0}, blue{0, 0, 255};
  const std::vector<std::vector<Image>> rows = {{Image(20, 10, red), Image(30, 15, green)},
                                                {Image(40, 5, blue)}};
  const Image sheet = contact_sheet(rows, {"row one", ""}, 6);
  // Widest row 20 + 6 + 30 = 56 (wider than "row one", 41 px); one caption line of 8 + 6.
  EXPECT_EQ(sheet.width, 6 + 56 + 6);
  EXPECT_EQ(sheet.height, 6 + (8 + 6) + 15 + 6 + 5 + 6);
  EXPECT_EQ(sheet.at(6, 20), red);
  EXPECT_EQ(sheet.at(6 + 19, 20 + 9), red);
  EXPECT_EQ(sheet.at(6 + 20 + 6, 20), green);
  EXPECT_EQ(sheet.at(6 + 20 + 6 + 29, 20 + 14), green);
  EXPECT_EQ(sheet.at(6, 20 + 15 + 6), blue);
  EXPECT_EQ(sheet.at(6 + 20, 20), kWhite);  // the gap
  const Image no_captions = contact_sheet(rows, {}, 0);
  EXPECT_EQ(no_captions.width, 50);
  EXPECT_EQ(no_captions.height, 20);
  EXPECT_THROW(static_cast<void>(contact_sheet(rows, {"one"}, 6)), InputError);
  EXPECT_THROW(static_cast<void>(contact_sheet(rows, {}, -1)), InputError);
}

}  // namespace
}  // namespace sightline::apps
