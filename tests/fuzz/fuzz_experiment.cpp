// libFuzzer target: experiment.yaml files (the loader only names the files they refer to).
#include "fuzz_file_input.hpp"
#include "sightline/files/experiment.hpp"
#include "sightline/geometry/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = fuzz_file(data, size, ".yaml");
  try {
    (void)sightline::apps::read_experiment(path);
  } catch (const sightline::InputError&) {
  }
  return 0;
}
