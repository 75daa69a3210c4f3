#pragma once
// Shared by the study tests: one CSV line split at its commas.

#include <sstream>
#include <string>
#include <vector>

namespace sphns::study {

/// The fields of one CSV line (no quoting in the study's CSV); a trailing comma gives a last
/// empty field.
inline std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(line);
  while (std::getline(in, item, ','))
    out.push_back(item);
  if (!line.empty() && line.back() == ',')
    out.emplace_back();
  return out;
}

}  // namespace sphns::study
