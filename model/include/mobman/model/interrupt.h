// Cooperative interruption of long computations: the integrators and the
// roadmap's learning call CheckInterrupt() as they go, and a host that wants
// a long call to stop on a signal installs the check that says so (the
// Python module: Ctrl-C raises KeyboardInterrupt within a fraction of a
// second instead of when the call returns; docs/reliability.md).
#ifndef MOBMAN_MODEL_INTERRUPT_H_
#define MOBMAN_MODEL_INTERRUPT_H_

#include <functional>
#include <stdexcept>

namespace mobman {

/// Thrown by CheckInterrupt() once an interruption was requested.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

/// Installs `check` (empty: none), called by CheckInterrupt() at most every
/// 0.1 s per thread; it throws to interrupt (anything it throws propagates,
/// and every later CheckInterrupt() in any thread throws Interrupted until
/// ClearInterrupt()).
void SetInterruptCheck(std::function<void()> check);

/// Forgets an earlier interruption (a host calls it before a long call).
void ClearInterrupt();

/// True once an interruption was requested and not cleared.
bool InterruptRequested();

/// Throws Interrupted if an interruption was requested; else runs the
/// installed check if 0.1 s passed since this thread last ran it.
void CheckInterrupt();

}  // namespace mobman

#endif  // MOBMAN_MODEL_INTERRUPT_H_
