#pragma once
// The project's plotting and validation tools (tools/sphns_tools), run by the commands that write
// the reports (`sphns study`: fig13.png, fig14.png; `sphns run`: the surge-front plot) through
// Debian's python3 with matplotlib. The library writes the numbers; pictures are the app's.

#include <filesystem>
#include <string>
#include <vector>

namespace sphns::cli {

/// Where the tools are (the folder sphns_tools): $SPHNS_TOOLS_DIR if set; else
/// <bindir>/../share/sphns/tools/sphns_tools next to the installed program; else the source
/// tree's tools/sphns_tools (a build-tree program).
[[nodiscard]] std::filesystem::path tools_directory();

/// The interpreter: $SPHNS_PYTHON if set, else /usr/bin/python3 (Debian's, which has
/// python3-matplotlib; a python3 earlier on PATH may be another interpreter without it).
[[nodiscard]] std::string python_interpreter();

/// What became of a plot.
struct PlotOutcome {
  bool made = false;
  /// One line: what was written, or why not and the command that makes the plot later.
  std::string message;
};

/// Runs `python_interpreter() tools_directory()/script args...` (no shell) after checking
/// that the interpreter can import matplotlib. Never throws for a missing interpreter, a
/// missing matplotlib or a failing script: the outcome says which, in one line.
[[nodiscard]] PlotOutcome run_plot_script(const std::string& script,
                                          const std::vector<std::string>& args);

}  // namespace sphns::cli
