// libFuzzer target: PCD scans (ASCII, binary, binary_compressed) through perception's loader.
#include <algorithm>
#include <optional>
#include <string_view>

#include "fuzz_file_input.hpp"
#include "sightline/geometry/error.hpp"
#include "sightline/perception/scan.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = fuzz_file(data, size, ".pcd");
  try {
    (void)sightline::perception::load_pcd(path);
  } catch (const sightline::InputError&) {
  }
  // Without a VIEWPOINT line the loader stops at the header unless a pose is given.
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (text.find("VIEWPOINT") == std::string_view::npos) {
    try {
      (void)sightline::perception::load_pcd(path, Eigen::Isometry3d::Identity());
    } catch (const sightline::InputError&) {
    }
  }
  return 0;
}
