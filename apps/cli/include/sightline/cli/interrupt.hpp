#pragma once
/// @file
/// Clean stops on SIGINT / SIGTERM: the handler only sets a flag. The libraries' long loops
/// (sampling, neighbour search and edge checks of a roadmap, edge weighting, the dynamic
/// planner, boundary and scene builds, scene-change updates) poll it through the `cancelled`
/// hook of their Options, which apps sets to interrupted(), and throw sightline::Cancelled;
/// apps' own loops (evaluation queries, pictures) call throw_if_interrupted(). main() turns
/// Cancelled into exit code 130 and the message "interrupted". Each poll is at most a few
/// milliseconds of work apart, so a run stops well within a second of the signal and before it
/// commits any output: the previous outputs stay as they were. What `sightline eval` completed
/// before (cached roadmaps and weights) stays and is reused by the next run.

#include "sightline/geometry/cancellation.hpp"

namespace sightline::apps {

/// What an interrupted command throws (the libraries' Cancelled: one type for both).
using Interrupted = Cancelled;

/// Installs the handlers (a second signal ends the process at once).
void install_interrupt_handlers();
/// Whether a signal has arrived: the `cancelled` hook for the libraries' Options.
/// Thread-safe and async-signal-safe (a lock-free atomic load).
[[nodiscard]] bool interrupted();
/// Throws Interrupted once a signal has arrived. Thread-safe.
void throw_if_interrupted();

}  // namespace sightline::apps
