#include "sphns/core/text.hpp"

#include <fmt/format.h>

#include <cmath>

namespace sphns {

std::string shortest(double v) {
  return fmt::format("{}", v);
}

std::string toml_float(double v) {
  if (std::isnan(v))
    return "nan";
  if (std::isinf(v))
    return v > 0 ? "+inf" : "-inf";
  std::string t = fmt::format("{}", v);
  if (t.find_first_of(".e") == std::string::npos)
    t += ".0";
  return t;
}

std::string significant(double v, int digits, const std::string& missing) {
  if (!std::isfinite(v))
    return missing;
  return fmt::format("{:.{}g}", v, digits);
}

std::string fixed(double v, int decimals, const std::string& missing) {
  if (!std::isfinite(v))
    return missing;
  return fmt::format("{:.{}f}", v, decimals);
}

std::string duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0)
    return "?";
  const long long t = std::llround(seconds);
  if (t >= 3600)
    return fmt::format("{}h{:02}m{:02}s", t / 3600, (t / 60) % 60, t % 60);
  if (t >= 60)
    return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

}  // namespace sphns
