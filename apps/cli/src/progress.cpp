#include "progress.hpp"

#include <algorithm>
#include <cmath>
#include <ostream>

namespace sightline::apps::internal {

void ProgressLine::update(std::string_view label, std::size_t done, std::size_t total) {
  const int percent = total == 0 ? 100 : static_cast<int>(100 * std::min(done, total) / total);
  show(label,
       std::string(label) + ": " + std::to_string(done) + "/" + std::to_string(total) + " (" +
           std::to_string(percent) + "%)",
       percent, done >= total);
}

void ProgressLine::update(std::string_view label, double fraction) {
  const int percent = static_cast<int>(std::lround(100.0 * std::clamp(fraction, 0.0, 1.0)));
  show(label, std::string(label) + " (" + std::to_string(percent) + "%)", percent, fraction >= 1.0);
}

void ProgressLine::show(std::string_view label, const std::string& line, int percent, bool done) {
  if (label == label_) {
    if (width_ == 0 && done) return;  // the stage's last line was shown already
    // Nothing new (counts from several threads may arrive out of order).
    if (width_ != 0 && (percent < percent_ || (percent == percent_ && !done))) return;
  }
  *out_ << '\r' << line;
  if (width_ > line.size()) *out_ << std::string(width_ - line.size(), ' ');  // clear a longer line
  label_ = std::string(label);
  percent_ = percent;
  if (done) {
    *out_ << '\n';
    width_ = 0;
  } else {
    width_ = line.size();
  }
  *out_ << std::flush;
}

}  // namespace sightline::apps::internal
