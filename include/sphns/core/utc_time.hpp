#pragma once
/// \file
/// The current date and time as text, for the provenance lines of reports.

#include <ctime>
#include <string>

namespace sphns {

/// The current UTC date and time, "YYYY-MM-DD HH:MM UTC".
inline std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M UTC", &tm);
  return text;
}

}  // namespace sphns
