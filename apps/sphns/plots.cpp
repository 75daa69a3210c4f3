#include "plots.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <system_error>

#ifndef SPHNS_SOURCE_TOOLS_DIR
#error "SPHNS_SOURCE_TOOLS_DIR (the source tree's tools/sphns_tools) must be defined by the build"
#endif

extern char** environ;

namespace sphns::cli {

namespace fs = std::filesystem;

namespace {

// Runs argv[0] with `argv` (no shell, the environment inherited) and waits: its exit status,
// or -1 when it could not be started or did not exit normally.
int run_and_wait(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0)
    return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string command_line(const std::vector<std::string>& argv) {
  std::string line;
  for (const auto& a : argv)
    line += (line.empty() ? "" : " ") + a;
  return line;
}

}  // namespace

fs::path tools_directory() {
  if (const char* dir = std::getenv("SPHNS_TOOLS_DIR"); dir != nullptr && *dir != '\0')
    return dir;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed =
        exe.parent_path().parent_path() / "share" / "sphns" / "tools" / "sphns_tools";
    if (fs::is_directory(installed, ec))
      return installed;
  }
  return SPHNS_SOURCE_TOOLS_DIR;
}

std::string python_interpreter() {
  if (const char* py = std::getenv("SPHNS_PYTHON"); py != nullptr && *py != '\0')
    return py;
  return "/usr/bin/python3";
}

PlotOutcome run_plot_script(const std::string& script, const std::vector<std::string>& args) {
  const std::string python = python_interpreter();
  std::vector<std::string> argv{python, (tools_directory() / script).string()};
  argv.insert(argv.end(), args.begin(), args.end());
  const std::string later = "make it later with: " + command_line(argv);
  if (run_and_wait({python, "-c", "import matplotlib"}) != 0) {
    return {false, "no plot: " + python +
                       " cannot import matplotlib (Debian: apt-get install python3-matplotlib); " +
                       later};
  }
  if (const int status = run_and_wait(argv); status != 0) {
    return {false, "no plot: " + script + " failed (exit status " + std::to_string(status) + "); " +
                       later};
  }
  return {true, "plotted with " + script};
}

}  // namespace sphns::cli
