// Images and PNG files, and the bitmap font.

#include "sightline/pictures/image.hpp"

#include <gtest/gtest.h>

#include <random>

#include "../support/expect_throws.hpp"
#include "../support/temp_dir.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/pictures/text.hpp"

namespace sightline::apps {
namespace {

constexpr Rgb kWhite{255, 255, 255};

// ---------------------------------------------------------------------------------------------
// Image and PNG

TEST(Image, SetIgnoresOutsideAndAtChecks) {
  Image image(3, 2, Rgb{1, 2, 3});
  EXPECT_EQ(image.pixels.size(), 18u);
  image.set(2, 1, Rgb{9, 8, 7});
  image.set(3, 1, Rgb{9, 8, 7});
  image.set(-1, 0, Rgb{9, 8, 7});
  EXPECT_EQ(image.at(2, 1), (Rgb{9, 8, 7}));
  EXPECT_EQ(image.at(0, 0), (Rgb{1, 2, 3}));
  EXPECT_THROW(static_cast<void>(image.at(3, 0)), std::out_of_range);
  EXPECT_THROW(Image(-1, 2, Rgb{}), InputError);
}

TEST(Png, RoundTripIsPixelExact) {
  test::TempDir dir;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  Image image(37, 23, Rgb{});
  for (auto& p : image.pixels) p = static_cast<std::uint8_t>(byte(rng));
  write_png(dir.file("a.png"), image);
  const Image back = read_png(dir.file("a.png"));
  EXPECT_EQ(back.width, 37);
  EXPECT_EQ(back.height, 23);
  EXPECT_EQ(back.pixels, image.pixels);
  EXPECT_EQ(dir.file_count(), 1u);  // no temporary file left
}

TEST(Png, UnwritablePathThrowsFileErrorAndLeavesNoFile) {
  test::TempDir dir;
  const auto path = dir.path() / "missing-folder" / "a.png";
  EXPECT_THROWS_MESSAGE(write_png(path, Image(4, 4, kWhite)), FileError, path.string());
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_EQ(dir.file_count(), 0u);
  EXPECT_THROWS_MESSAGE(write_png(dir.file("empty.png"), Image()), InputError, "empty.png");
  EXPECT_EQ(dir.file_count(), 0u);
}

TEST(Png, ReadingANonPngThrowsInputErrorNamingTheFile) {
  test::TempDir dir;
  const auto path = dir.write("fake.png", "this is not a PNG file\n");
  EXPECT_THROWS_MESSAGE(static_cast<void>(read_png(path)), InputError, path.string());
  const auto missing = dir.file("missing.png");
  EXPECT_THROWS_MESSAGE(static_cast<void>(read_png(missing)), FileError, missing.string());
}

// ---------------------------------------------------------------------------------------------
// Text

TEST(Text, GlyphsCoverTheirBitsScaled) {
  EXPECT_EQ(text_width("abc"), 17);
  EXPECT_EQ(text_width("abc", 2), 34);
  EXPECT_EQ(text_width("ab\nabcd"), 23);
  Image image(20, 20, kWhite);
  draw_text(image, 3, 4, "I", Rgb{0, 0, 0}, 2);  // columns 0x00 0x41 0x7F 0x41 0x00: 11 dots
  int black = 0;
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 20; ++x) {
      if (image.at(x, y) == Rgb{0, 0, 0}) {
        ++black;
        EXPECT_TRUE(x >= 3 && x < 13 && y >= 4 && y < 18) << x << ", " << y;
      }
    }
  }
  EXPECT_EQ(black, 11 * 4);
  EXPECT_THROW(draw_text(image, 0, 0, "x", Rgb{}, 0), InputError);
}
}  // namespace
}  // namespace sightline::apps
