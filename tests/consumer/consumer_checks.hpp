#pragma once
// Shared by the consumer programs: counted checks and the main() around them.
#include <cstdio>
#include <exception>
#include <string>

namespace consumer {

inline int failures = 0;

/// Prints "ok" or "FAIL" and the description; a failure makes run() return 1.
inline void check(bool ok, const std::string& what) {
  std::printf("%s %s\n", ok ? "ok  " : "FAIL", what.c_str());
  if (!ok)
    ++failures;
}

/// Runs `checks`; the exit status is 0 only when no check failed and nothing was thrown.
template <class Checks>
int run(const char* program, Checks checks) {
  try {
    checks();
  } catch (const std::exception& e) {
    std::printf("FAIL unexpected exception: %s\n", e.what());
    return 1;
  }
  if (failures != 0) {
    std::printf("%s: %d check(s) failed\n", program, failures);
    return 1;
  }
  std::printf("%s: all checks passed\n", program);
  return 0;
}

}  // namespace consumer
