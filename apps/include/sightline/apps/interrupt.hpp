#pragma once
/// @file
/// Clean stops on SIGINT / SIGTERM: the handler only sets a flag; long loops (roadmap edge
/// checks, edge weighting, evaluation queries) poll it through their progress callbacks and
/// throw Interrupted, which main() turns into exit code 130. Output files are written
/// atomically, so an interrupted run leaves the previous file or none; what `sightline eval`
/// completed before (cached roadmaps and weights) stays and is reused by the next run.

#include <stdexcept>

namespace sightline::apps {

struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

/// Installs the handlers (a second signal ends the process at once).
void install_interrupt_handlers();
/// Throws Interrupted once a signal has arrived. Thread-safe.
void throw_if_interrupted();

}  // namespace sightline::apps
