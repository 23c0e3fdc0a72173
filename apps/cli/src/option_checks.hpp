#pragma once
// Internal: checks of CLI option text, shared by main.cpp and perception_commands.cpp.

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "sightline/geometry/limits.hpp"

namespace sightline::apps::internal {

// Checks of option text before CLI11 converts it: CLI11's own number checks let NaN through and
// print DBL_MAX in their messages, and its unsigned conversions wrap "-1" around. Numbers are
// also held to the workspace bound (geometry::kMaxAbsCoordinate), counts to their limits.
inline CLI::Validator number_check(const std::string& wanted, bool (*ok)(double)) {
  return CLI::Validator(
      [wanted, ok](std::string& text) -> std::string {
        double value = 0.0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (text.empty() || ec != std::errc() || end != text.data() + text.size() ||
            !std::isfinite(value) || !ok(value)) {
          return "'" + text + "' is not " + wanted;
        }
        if (!geometry::within_workspace(value))
          return geometry::workspace_problem("'" + text + "'");
        return {};
      },
      wanted);
}

inline const CLI::Validator kPositive =
    number_check("a positive number", [](double v) { return v > 0.0; });
inline const CLI::Validator kNonNegative =
    number_check("a number >= 0", [](double v) { return v >= 0.0; });
inline const CLI::Validator kBelowOne =
    number_check("a number in [0, 1)", [](double v) { return v >= 0.0 && v < 1.0; });
inline const CLI::Validator kProbability =
    number_check("a number in [0, 1]", [](double v) { return v >= 0.0 && v <= 1.0; });

// A whole number in [minimum, maximum] (digits only, so "-1" and "1e3" are refused); above
// `maximum` is "too large (at most ...)".
inline CLI::Validator whole_number(unsigned long long minimum, unsigned long long maximum) {
  const std::string wanted = "a whole number >= " + std::to_string(minimum);
  return CLI::Validator(
      [wanted, minimum, maximum](std::string& text) -> std::string {
        unsigned long long value = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (text.empty() || end != text.data() + text.size() ||
            (ec != std::errc() && ec != std::errc::result_out_of_range)) {
          return "'" + text + "' is not " + wanted;
        }
        if (ec == std::errc::result_out_of_range || value > maximum)
          return "'" + text + "' is too large (at most " + std::to_string(maximum) + ")";
        if (value < minimum) return "'" + text + "' is not " + wanted;
        return {};
      },
      wanted);
}

// Counts given on the command line (nodes, k, queries, iterations) are held to
// geometry::kMaxCount, as those of the experiment files; threads to this.
inline constexpr unsigned long long kMaxThreads = 1024;
inline constexpr unsigned long long kMaxSeed = std::numeric_limits<std::uint64_t>::max();

}  // namespace sightline::apps::internal
