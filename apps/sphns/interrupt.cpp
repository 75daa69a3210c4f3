#include "interrupt.hpp"

#include <unistd.h>

#include <csignal>

namespace sphns::cli {

namespace {

// Process-wide by nature: a signal handler can reach nothing else. Only the app touches it.
StopRequest g_stop;
struct sigaction g_previous_int {};
struct sigaction g_previous_term {};

extern "C" void on_signal(int signal) {
  if (g_stop.requested())
    _exit(128 + signal);  // the second signal: stop now (async-signal-safe)
  g_stop.request(signal);
  static constexpr char note[] =
      "\nsphns: stopping after the current step (a second signal stops at once)\n";
  [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, note, sizeof note - 1);
}

}  // namespace

InterruptGuard::InterruptGuard() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  // SA_RESTART: system calls in progress (a write of an output file) are resumed, not failed.
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, &g_previous_int);
  sigaction(SIGTERM, &action, &g_previous_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
}

const StopRequest& InterruptGuard::stop() const noexcept {
  return g_stop;
}

int interrupted_exit_status(const StopRequest& stop) noexcept {
  const int signal = stop.signal();
  return signal > 0 ? 128 + signal : 128 + SIGINT;
}

}  // namespace sphns::cli
