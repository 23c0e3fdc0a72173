#pragma once
/// @file
/// 8-bit RGB images and their PNG files (libpng only encodes and decodes).

#include <cstdint>
#include <filesystem>
#include <vector>

namespace sightline::apps {

/// An 8-bit sRGB colour.
struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

/// An 8-bit RGB image, row-major, origin top-left.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  ///< r, g, b of each pixel, 3 * width * height

  Image() = default;
  /// Throws InputError for a negative width or height.
  Image(int width, int height, Rgb fill);

  /// The pixel in column x, row y; throws std::out_of_range outside the image.
  [[nodiscard]] Rgb at(int x, int y) const;
  /// Sets the pixel in column x, row y; does nothing outside the image (so drawing clips).
  void set(int x, int y, Rgb colour);
  [[nodiscard]] bool contains(int x, int y) const {
    return x >= 0 && y >= 0 && x < width && y < height;
  }
};

/// Writes `image` as an 8-bit RGB PNG (libpng) atomically: on failure no file, and no partial
/// file, is left at `path`. Throws FileError naming the file, InputError for an empty image.
void write_png(const std::filesystem::path& path, const Image& image);

/// Reads a PNG (any PNG libpng reads, converted to 8-bit RGB; written by write_png, it reads back
/// pixel-exact). Throws FileError when the file cannot be read, InputError naming the file when
/// it is not a PNG.
[[nodiscard]] Image read_png(const std::filesystem::path& path);

}  // namespace sightline::apps
