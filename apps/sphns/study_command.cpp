// `sphns study [CONFIG.toml] [--quick] [--set section.key=value ...]`: the paper's sensitivity
// study (Section 4, Figs. 13 and 14; issue 4). Run keys as for `sphns run`; study keys
// (study.windows, study.alphas, ...) are listed in sphns/study/study.hpp.
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "sphns/study/study.hpp"

namespace sphns::cli {

Action add_study_command(CLI::App& app) {
  struct Options {
    std::string config;
    std::vector<std::string> overrides;
    bool quick = false;
    bool print_config = false;
  };
  auto opts = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "study",
      "The paper's sensitivity study: tau_s and tau_tot against cell size and alpha = rv/rc, "
      "normalised by brute force (writes study.csv and study.md)");
  cmd->add_option("config", opts->config, "TOML run configuration (optional; as for sphns run)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", opts->overrides,
                  "Override one key: section.key=value (repeatable); run keys as for sphns run, "
                  "study keys study.windows, study.window_steps, study.warmup_steps, "
                  "study.repeats, study.cell_sizes, study.alphas, study.refresh, study.audit, "
                  "study.audit_steps, "
                  "study.fast, study.seed, study.advance_method, study.advance_threads")
      ->take_all();
  cmd->add_flag("--quick", opts->quick,
                "A coarse case, few configurations and steps (seconds): checks the outputs, for "
                "CI");
  cmd->add_flag("--print-config", opts->print_config,
                "Print the effective run configuration (TOML) and exit");
  return [opts] {
    std::optional<std::string> file;
    if (!opts->config.empty())
      file = opts->config;
    const study::StudySetup setup = study::load_study_setup(file, opts->overrides, opts->quick);
    if (opts->print_config) {
      std::cout << setup.to_toml();
      return 0;
    }
    std::string command = "sphns study";
    if (!opts->config.empty())
      command += " " + opts->config;
    if (opts->quick)
      command += " --quick";
    for (const auto& o : opts->overrides)
      command += " --set " + o;
    study::run_study(setup, std::cerr, command);
    return 0;
  };
}

}  // namespace sphns::cli
