#include "machine.hpp"

#include <fstream>

#include "sphns/core/text.hpp"

namespace sphns::cli {

std::string proc_value(const char* path, const std::string& key) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    const auto colon = line.find(':');
    if (line.rfind(key, 0) == 0 && colon != std::string::npos) {
      const auto value = line.find_first_not_of(" \t", colon + 1);
      return value == std::string::npos ? std::string("unknown") : line.substr(value);
    }
  }
  return "unknown";
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  double a = 0, b = 0, c = 0;
  if (!(in >> a >> b >> c))
    return "unknown";
  return significant(a, 3) + ", " + significant(b, 3) + ", " + significant(c, 3);
}

std::size_t peak_rss_bytes() {
  const std::string kb = proc_value("/proc/self/status", "VmHWM");  // "123456 kB"
  const auto end = kb.find_first_not_of("0123456789");
  return end == 0 ? 0 : std::stoull(kb.substr(0, end)) * 1024;
}

}  // namespace sphns::cli
