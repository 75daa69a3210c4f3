// sphns: command-line entry point. Dispatches to the subcommands of commands.hpp.
#include <exception>
#include <iostream>
#include <map>
#include <string>

#include "commands.hpp"
#include "sphns/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sphns: exact neighbour search and weakly compressible SPH"};
  app.require_subcommand(1);
  std::map<std::string, sphns::cli::Action> actions;
  actions["neighbours"] = sphns::cli::add_neighbours_command(app);
  actions["run"] = sphns::cli::add_run_command(app);
  actions["study"] = sphns::cli::add_study_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // Unknown options, missing or malformed values: exit status 2 with CLI11's message.
    std::cerr << "sphns: error: " << e.what() << "\n";
    return 2;
  }
  try {
    for (auto& [name, action] : actions) {
      if (app.got_subcommand(name))
        return action();
    }
  } catch (const sphns::Error& e) {
    std::cerr << "sphns: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "sphns: internal error: " << e.what() << "\n";
    return 3;
  }
  return 2;
}
