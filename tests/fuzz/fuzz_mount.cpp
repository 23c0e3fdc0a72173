// libFuzzer target: sensor mount YAML files.
#include "fuzz_file_input.hpp"
#include "sightline/files/robot_files.hpp"
#include "sightline/geometry/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = fuzz_file(data, size, ".yaml");
  try {
    (void)sightline::apps::read_mount_file(path);
  } catch (const sightline::InputError&) {
  }
  return 0;
}
