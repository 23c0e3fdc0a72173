#pragma once
/// @file
/// The text names of an enum's values, in one table per enum, for files, messages and the CLI's
/// choices. Beside the enum, in its namespace, a function found by argument-dependent lookup
/// returns the table:
///
///     inline constexpr std::pair<PlanStatus, const char*> kPlanStatusNames[] = {
///         {PlanStatus::success, "success"}, ...};
///     constexpr const auto& enum_names(PlanStatus) { return kPlanStatusNames; }
///
/// and to_string, parsing and the list of choices come from it.

#include <cstddef>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace sightline {

/// The name of `value`; "?" for a value the table does not list.
template <typename E>
[[nodiscard]] constexpr const char* enum_name(E value) {
  for (const auto& [v, name] : enum_names(E{})) {
    if (v == value) return name;
  }
  return "?";
}

/// The value named `name`, nullopt for another text.
template <typename E>
[[nodiscard]] constexpr std::optional<E> enum_value(std::string_view name) {
  for (const auto& [v, n] : enum_names(E{})) {
    if (n == name) return v;
  }
  return std::nullopt;
}

/// The names as a phrase for messages: "a, b or c".
template <typename E>
[[nodiscard]] std::string enum_choices() {
  const auto& names = enum_names(E{});
  const std::size_t count = std::size(names);
  std::string text;
  for (std::size_t i = 0; i < count; ++i) {
    text += (i == 0 ? "" : i + 1 == count ? " or " : ", ");
    text += names[i].second;
  }
  return text;
}

}  // namespace sightline
