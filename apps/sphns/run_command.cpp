// `sphns run [CONFIG.toml] [--set section.key=value ...] [--print-config]`: the WCSPH solver on
// the paper's dam break (issue 3). The configuration keys are listed in sphns/sph/run_config.hpp.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "sphns/sph/run.hpp"
#include "sphns/sph/run_config.hpp"

namespace sphns::cli {

Action add_run_command(CLI::App& app) {
  struct Options {
    std::string config;
    std::vector<std::string> overrides;
    bool print_config = false;
  };
  auto opts = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "run", "Run the weakly compressible SPH dam break (the paper's case by default)");
  cmd->add_option("config", opts->config, "TOML configuration file (optional)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", opts->overrides,
                  "Override one key: section.key=value (repeatable), e.g. --set time.end=0.1")
      ->take_all();
  cmd->add_flag("--print-config", opts->print_config,
                "Print the effective configuration (TOML) and exit");
  return [opts] {
    std::optional<std::filesystem::path> file;
    if (!opts->config.empty())
      file = opts->config;
    const RunConfig config = load_run_config(file, opts->overrides);
    if (opts->print_config) {
      std::cout << config.to_toml();
      return 0;
    }
    const bool terminal = isatty(fileno(stderr)) != 0;
    run_simulation(config, std::cerr, terminal);
    return 0;
  };
}

}  // namespace sphns::cli
