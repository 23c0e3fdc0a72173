#pragma once
/// @file
/// Cancellation of long computations. An algorithm's Options carry a `cancelled` hook that the
/// caller sets (the CLI wires it to its SIGINT/SIGTERM flag); the algorithm polls it often
/// enough to stop within a fraction of a second and throws Cancelled, leaving its inputs
/// untouched and returning nothing.

#include <functional>
#include <stdexcept>

namespace sightline {

/// A computation stopped because its `cancelled` hook returned true. Not an InputError: nothing
/// was wrong with the input, and handlers that recover from bad input must let it through.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

/// Returns true once the caller wants the computation stopped. Called from any thread, also
/// concurrently, many times a second: it must be cheap and thread-safe. Empty: never.
using CancelHook = std::function<bool()>;

/// Throws Cancelled when the hook is set and returns true.
inline void throw_if_cancelled(const CancelHook& cancelled) {
  if (cancelled && cancelled()) throw Cancelled();
}

}  // namespace sightline
