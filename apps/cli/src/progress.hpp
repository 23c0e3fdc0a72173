#pragma once
// Internal: the progress line of long CLI commands on a terminal, rewritten in place.

#include <cstddef>
#include <iosfwd>
#include <string>
#include <string_view>

namespace sightline::apps::internal {

/// Shows "LABEL: DONE/TOTAL (P%)" (or "LABEL (P%)") on one line, rewritten with '\r' and ended
/// with a newline when the stage is done. Within a stage the line is rewritten only when the
/// percentage changes, so that millions of updates cost a hundred writes.
class ProgressLine {
 public:
  explicit ProgressLine(std::ostream& out) : out_(&out) {}

  void update(std::string_view label, std::size_t done, std::size_t total);
  /// For a fraction in [0, 1]; done at 1.
  void update(std::string_view label, double fraction);

 private:
  void show(std::string_view label, const std::string& line, int percent, bool done);

  std::ostream* out_;
  std::string label_;  // of the line shown last
  int percent_ = -1;
  std::size_t width_ = 0;  // of the line shown last, 0 after a newline
};

}  // namespace sightline::apps::internal
