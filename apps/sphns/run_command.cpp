// `sphns run`: placeholder until the solver lands (issue 3); it fails loudly, it does not pretend.
#include <iostream>

#include "commands.hpp"

namespace sphns::cli {

Action add_run_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "Run an SPH simulation (not built yet: issue 3)");
  cmd->allow_extras();
  return [] {
    std::cerr << "sphns: error: 'sphns run' is not implemented yet (issue 3)\n";
    return 2;
  };
}

}  // namespace sphns::cli
