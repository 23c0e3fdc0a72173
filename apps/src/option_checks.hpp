#pragma once
// Internal: checks of CLI option text, shared by main.cpp and perception_commands.cpp.

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <string>

namespace sightline::apps::internal {

// Checks of option text before CLI11 converts it: CLI11's own number checks let NaN through and
// print DBL_MAX in their messages, and its unsigned conversions wrap "-1" around.
inline CLI::Validator number_check(const std::string& wanted, bool (*ok)(double)) {
  return CLI::Validator(
      [wanted, ok](std::string& text) -> std::string {
        double value = 0.0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (text.empty() || ec != std::errc() || end != text.data() + text.size() ||
            !std::isfinite(value) || !ok(value)) {
          return "'" + text + "' is not " + wanted;
        }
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

// A whole number of at least `minimum` (digits only, so "-1" and "1e3" are refused).
inline CLI::Validator whole_number(unsigned long long minimum) {
  const std::string wanted =
      minimum == 0 ? "a whole number >= 0" : "a whole number >= " + std::to_string(minimum);
  return CLI::Validator(
      [wanted, minimum](std::string& text) -> std::string {
        unsigned long long value = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (text.empty() || end != text.data() + text.size() ||
            (ec != std::errc() && ec != std::errc::result_out_of_range)) {
          return "'" + text + "' is not " + wanted;
        }
        if (ec == std::errc::result_out_of_range) return "'" + text + "' is too large";
        if (value < minimum) return "'" + text + "' is not " + wanted;
        return {};
      },
      wanted);
}

}  // namespace sightline::apps::internal
