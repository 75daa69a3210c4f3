#pragma once
// What the program reads about the machine and the process from /proc (Linux), for the
// reports: the library reads no /proc itself.

#include <cstddef>
#include <string>

namespace sphns::cli {

/// The value of the first "KEY : value" line of the /proc file `path` (e.g. "model name" of
/// /proc/cpuinfo), blanks after the colon skipped; "unknown" where there is none.
[[nodiscard]] std::string proc_value(const char* path, const std::string& key);
/// The 1, 5 and 15 minute load averages of /proc/loadavg ("0.52, 0.61, 0.7"), or "unknown".
[[nodiscard]] std::string load_average();
/// The process's peak resident set size (VmHWM of /proc/self/status) in bytes; 0 where missing.
[[nodiscard]] std::size_t peak_rss_bytes();

}  // namespace sphns::cli
