// Images and PNG files; libpng's simplified API does the encoding.

#include "sightline/pictures/image.hpp"

#include <png.h>

#include <fstream>
#include <iterator>
#include <ostream>
#include <stdexcept>
#include <string>

#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/error.hpp"

namespace sightline::apps {

Image::Image(int w, int h, Rgb fill) : width(w), height(h) {
  if (w < 0 || h < 0) {
    throw InputError("image size " + std::to_string(w) + " x " + std::to_string(h) +
                     " must not be negative");
  }
  pixels.resize(3 * static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (std::size_t i = 0; i < pixels.size(); i += 3) {
    pixels[i] = fill.r;
    pixels[i + 1] = fill.g;
    pixels[i + 2] = fill.b;
  }
}

Rgb Image::at(int x, int y) const {
  if (!contains(x, y)) {
    throw std::out_of_range("Image::at(" + std::to_string(x) + ", " + std::to_string(y) +
                            ") outside the " + std::to_string(width) + " x " +
                            std::to_string(height) + " image");
  }
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                             static_cast<std::size_t>(x));
  return {pixels[i], pixels[i + 1], pixels[i + 2]};
}

void Image::set(int x, int y, Rgb colour) {
  if (!contains(x, y)) return;
  const std::size_t i = 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                             static_cast<std::size_t>(x));
  pixels[i] = colour.r;
  pixels[i + 1] = colour.g;
  pixels[i + 2] = colour.b;
}

void write_png(const std::filesystem::path& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() !=
          3 * static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height)) {
    throw InputError(path.string() + ": cannot write an empty or inconsistent " +
                     std::to_string(image.width) + " x " + std::to_string(image.height) + " image");
  }
  // libpng's simplified API reports errors by return value, so no setjmp/longjmp crosses C++.
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  png_alloc_size_t size = 0;
  const auto stride = static_cast<png_int_32>(3 * image.width);
  std::vector<std::uint8_t> encoded;
  if (png_image_write_get_memory_size(png, size, 0, image.pixels.data(), stride, nullptr)) {
    encoded.resize(size);
    if (!png_image_write_to_memory(&png, encoded.data(), &size, 0, image.pixels.data(), stride,
                                   nullptr)) {
      encoded.clear();
    }
  }
  if (encoded.empty()) throw FileError(path.string() + ": PNG encoding failed: " + png.message);
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(encoded.data()), static_cast<std::streamsize>(size));
  });
}

Image read_png(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string() + ": cannot open for reading");
  const std::vector<char> bytes{std::istreambuf_iterator<char>(in),
                                std::istreambuf_iterator<char>()};
  if (in.bad()) throw FileError(path.string() + ": read failed");
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size())) {
    throw InputError(path.string() + ": not a readable PNG file: " + png.message);
  }
  if (static_cast<double>(png.width) * png.height > 1e9 || png.width > 1u << 30 ||
      png.height > 1u << 30) {
    png_image_free(&png);
    throw InputError(path.string() + ": PNG of " + std::to_string(png.width) + " x " +
                     std::to_string(png.height) + " pixels is too large");
  }
  png.format = PNG_FORMAT_RGB;
  Image image(static_cast<int>(png.width), static_cast<int>(png.height), Rgb{});
  if (!png_image_finish_read(&png, nullptr, image.pixels.data(), 0, nullptr)) {
    throw InputError(path.string() + ": corrupt PNG file: " + png.message);
  }
  return image;
}

}  // namespace sightline::apps
