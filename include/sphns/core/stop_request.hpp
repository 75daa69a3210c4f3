#pragma once
/// \file
/// A request, made from outside, that a long computation stop at its next safe point.

#include <atomic>

namespace sphns {

/// Set by whoever wants a run to stop (the program's SIGINT / SIGTERM handler, another thread,
/// a test) and polled by the run between steps. Lock-free, so a signal handler may set it. The
/// library never installs signal handlers itself: the program owns the process's signals.
class StopRequest {
 public:
  /// Asks for a stop; `signal` (e.g. SIGINT) is recorded for the exit status (128 + signal).
  /// Async-signal-safe. The first request wins.
  void request(int signal) noexcept {
    int none = 0;
    signal_.compare_exchange_strong(none, signal > 0 ? signal : -1);
  }
  [[nodiscard]] bool requested() const noexcept { return signal_.load() != 0; }
  /// The signal of the first request (0: none; -1: a request without a signal).
  [[nodiscard]] int signal() const noexcept { return signal_.load(); }

 private:
  std::atomic<int> signal_{0};
  static_assert(std::atomic<int>::is_always_lock_free);
};

}  // namespace sphns
