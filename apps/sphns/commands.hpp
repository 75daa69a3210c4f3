#pragma once
// The subcommands of the `sphns` program. Each add_*_command registers its options on `app` and
// returns the action to run once parsing succeeded; the action returns the exit status.
// Errors: sphns::Error (bad input, bad parameters) -> message on stderr, exit status 2.

#include <CLI/CLI.hpp>
#include <functional>

namespace sphns::cli {

using Action = std::function<int()>;

Action add_neighbours_command(CLI::App& app);  // neighbours_command.cpp
Action add_run_command(CLI::App& app);         // run_command.cpp
Action add_study_command(CLI::App& app);       // study_command.cpp

}  // namespace sphns::cli
