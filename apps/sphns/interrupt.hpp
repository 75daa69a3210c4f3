#pragma once
// SIGINT and SIGTERM for the long commands (run, study): the first signal asks the computation
// to stop at its next safe point, where it writes a checkpoint and its outputs so far; a second
// signal ends the process at once with status 128 + signal. Every file is replaced by rename
// (sphns/core/atomic_file.hpp), so the last checkpoint on disk is whole either way.

#include "sphns/core/stop_request.hpp"

namespace sphns::cli {

/// Installs the handlers for its lifetime (one at a time) and restores the previous ones.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  /// Set by the first signal; pass it to run_simulation / run_study.
  [[nodiscard]] const StopRequest& stop() const noexcept;
};

/// The exit status of a command stopped by `stop`: 128 + signal (130 for SIGINT, 143 for
/// SIGTERM), 130 for a request without a signal.
[[nodiscard]] int interrupted_exit_status(const StopRequest& stop) noexcept;

}  // namespace sphns::cli
