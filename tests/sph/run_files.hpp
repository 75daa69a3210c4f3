#pragma once
// Shared by the run driver's tests: a tiny dam break and reading the files a run leaves.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sphns/run/run_config.hpp"

namespace sphns_test {

inline std::string read(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    out.push_back(l);
  return out;
}

/// 200 fluid particles, 200 steps of 1e-4 s to t = 0.02, a row every 0.005 s, in
/// temp/`name` (`extra` overrides applied last).
inline sphns::RunConfig tiny(const std::string& name, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> sets = {
      "case.column_width=0.4",
      "case.column_height=0.8",
      "case.channel_length=1.6",
      "case.wall_height=1.0",
      "case.spacing=0.04",
      "time.end=0.02",
      "output.interval=0.005",
      "output.progress=lines",
      "output.checkpoint=true",
      "output.directory=\"" + (std::filesystem::temp_directory_path() / name).string() + "\""};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return sphns::load_run_config(std::nullopt, sets);
}

}  // namespace sphns_test
