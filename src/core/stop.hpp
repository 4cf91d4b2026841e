#pragma once
/// \file A process-wide request to stop long runs early (Ctrl-C in the Python API): lanes check
/// it between steps and end with StopRequested; nothing else changes while it is not set.
#include <atomic>
#include <stdexcept>

namespace breaksim {

/// The run was stopped on request (not an error of the input or the environment).
class StopRequested : public std::runtime_error {
public:
  StopRequested() : std::runtime_error("stopped on request") {}
};

namespace detail {
inline std::atomic<bool>& stop_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}
}  // namespace detail

/// Asks every running lane to stop at its next step (thread-safe, async-signal-safe).
inline void request_stop() { detail::stop_flag().store(true, std::memory_order_relaxed); }
/// Clears the request (before the next run).
inline void clear_stop() { detail::stop_flag().store(false, std::memory_order_relaxed); }
/// Whether a stop was requested.
inline bool stop_requested() { return detail::stop_flag().load(std::memory_order_relaxed); }

}  // namespace breaksim
