// `sphns neighbours`: placeholder, replaced by the real command (issue 2).
#include <iostream>

#include "commands.hpp"

namespace sphns::cli {

Action add_neighbours_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("neighbours", "Find neighbours of points in a CSV file");
  cmd->allow_extras();
  return [] {
    std::cerr << "sphns: error: 'sphns neighbours' is not implemented yet\n";
    return 2;
  };
}

}  // namespace sphns::cli
