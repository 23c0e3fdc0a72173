// libFuzzer target: edge-weights files (the checksum is fixed up; see fuzz_checksum.hpp).
#include "fuzz_checksum.hpp"
#include "fuzz_file_input.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/planning/edge_weights.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto bytes = with_valid_checksum(data, size);
  const auto path = fuzz_file(bytes.data(), bytes.size(), ".slw");
  try {
    (void)sightline::planning::load_edge_weights(path);
  } catch (const sightline::InputError&) {
  }
  return 0;
}
