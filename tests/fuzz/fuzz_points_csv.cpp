// libFuzzer target: CSV points and --target style points.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "sightline/files/text_input.hpp"
#include "sightline/geometry/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream in(text);
  try {
    (void)sightline::apps::read_points_csv(in, "fuzz.csv");
  } catch (const sightline::InputError&) {
  }
  try {
    (void)sightline::apps::parse_point(text, "--target");
  } catch (const sightline::InputError&) {
  }
  try {
    (void)sightline::apps::parse_vector(text, "--q");
  } catch (const sightline::InputError&) {
  }
  return 0;
}
