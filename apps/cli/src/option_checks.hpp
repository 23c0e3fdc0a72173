#pragma once
// Internal: checks of CLI option text and choice options (text to enum at the edge), shared by
// the subcommands.

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "sightline/geometry/enum_names.hpp"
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

/// An option whose text is one of `choices` (listed in this order in the help and in the
/// message that refuses other text), stored as the mapped value; the help shows the text of
/// the value `value` holds now (the default). A callback sets `value`, not add_option on the
/// variable: CLI11's default-string code would find our to_string(enum) by ADL.
template <typename T>
CLI::Option* add_choice(CLI::App& command, const std::string& name, T& value,
                        const std::vector<std::pair<std::string, T>>& choices,
                        const std::string& description) {
  std::vector<std::string> texts;
  for (const auto& [text, choice] : choices) texts.push_back(text);
  auto* option =
      command
          .add_option_function<T>(
              name, [&value](const T& chosen) { value = chosen; }, description)
          // Transforms run in the reverse order of adding: IsMember refuses other text (with
          // CLI11's usual "X not in {...}"), then the transformer maps the text to the value.
          ->transform(
              CLI::CheckedTransformer(std::map<std::string, T>(choices.begin(), choices.end()))
                  .description(""))
          ->transform(CLI::IsMember(texts))
          ->type_name("TEXT");
  for (const auto& [text, choice] : choices) {
    if (choice == value) option->default_str(text);
  }
  return option;
}

/// A choice among an enum's named values (sightline/geometry/enum_names.hpp), in the table's
/// order.
template <typename E>
CLI::Option* add_choice(CLI::App& command, const std::string& name, E& value,
                        const std::string& description) {
  std::vector<std::pair<std::string, E>> choices;
  for (const auto& [v, text] : enum_names(E{})) choices.emplace_back(text, v);
  return add_choice(command, name, value, choices, description);
}

}  // namespace sightline::apps::internal
