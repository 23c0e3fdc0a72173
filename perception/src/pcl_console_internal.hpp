#pragma once
// Silences PCL's console output for a scope: library code does not print, and the problems PCL
// would print are reported in our exceptions instead. Not installed.

#include <pcl/console/print.h>

namespace sightline::perception::internal {

class QuietPcl {
 public:
  QuietPcl() : previous_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~QuietPcl() { pcl::console::setVerbosityLevel(previous_); }
  QuietPcl(const QuietPcl&) = delete;
  QuietPcl& operator=(const QuietPcl&) = delete;

 private:
  pcl::console::VERBOSITY_LEVEL previous_;
};

}  // namespace sightline::perception::internal
