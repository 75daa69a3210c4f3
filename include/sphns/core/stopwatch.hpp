#pragma once
/// \file
/// Wall-clock intervals on the monotonic clock, for timers, progress lines and benchmarks.

#include <chrono>

namespace sphns {

/// Seconds since construction (or the last restart()) on std::chrono::steady_clock, which never
/// jumps with the system clock.
class Stopwatch {
 public:
  using Clock = std::chrono::steady_clock;
  Stopwatch() noexcept : start_(Clock::now()) {}
  void restart() noexcept { start_ = Clock::now(); }
  [[nodiscard]] double seconds() const noexcept {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }

 private:
  Clock::time_point start_;
};

}  // namespace sphns
