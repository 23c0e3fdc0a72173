// libFuzzer target: roadmap files (the checksum is fixed up; see fuzz_checksum.hpp).
#include "fuzz_checksum.hpp"
#include "fuzz_file_input.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/planning/roadmap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto bytes = with_valid_checksum(data, size);
  const auto path = fuzz_file(bytes.data(), bytes.size(), ".slr");
  try {
    const auto roadmap = sightline::planning::load_roadmap(path);
    (void)roadmap.structure();
  } catch (const sightline::InputError&) {
  }
  return 0;
}
