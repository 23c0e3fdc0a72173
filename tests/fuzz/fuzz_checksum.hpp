#pragma once
// For planning's checksummed files (roadmaps, edge weights): a mutated input almost never has a
// matching checksum, so the parser behind the check would go unfuzzed. The target recomputes the
// checksum over the fuzzed bytes before loading them, with the library's own hash (an internal
// header of planning, used here rather than copied so the two cannot drift apart).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "../../planning/src/binary_io.hpp"

/// The input with its last 8 bytes replaced by the FNV-1a checksum of the bytes before them;
/// inputs too short to hold a checksum are returned as they are.
inline std::vector<std::uint8_t> with_valid_checksum(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> out(data, data + size);
  if (size < sizeof(std::uint64_t)) return out;
  const std::size_t body = size - sizeof(std::uint64_t);
  sightline::planning::detail::Hasher h;
  h.bytes(data, body);
  const std::uint64_t checksum = h.value();
  std::memcpy(out.data() + body, &checksum, sizeof checksum);
  return out;
}
