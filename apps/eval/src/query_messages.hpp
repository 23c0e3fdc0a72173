#pragma once
// Internal to sightline eval: query records as bytes between the ranks of a job.

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sightline/eval/evaluation.hpp"

namespace sightline::apps {

/// Records with their query indices, every field bit for bit.
[[nodiscard]] std::string encode_queries(
    const std::vector<std::pair<std::size_t, QueryRecord>>& records);
[[nodiscard]] std::vector<std::pair<std::size_t, QueryRecord>> decode_queries(
    std::string_view bytes);

}  // namespace sightline::apps
