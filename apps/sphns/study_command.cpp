// `sphns study [CONFIG.toml] [--quick] [--set section.key=value ...]` and `sphns study --resume
// DIR`: the paper's sensitivity study (Section 4, Figs. 13 and 14). The keys of
// `sphns run` and the [study] keys (study_config_keys(), docs/cli.md) in one file.
// The program's share: the machine description (/proc), the signals, the figures.
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "interrupt.hpp"
#include "machine.hpp"
#include "plots.hpp"
#include "sphns/core/error.hpp"
#include "sphns/core/text.hpp"
#include "sphns/study/journal.hpp"
#include "sphns/study/study.hpp"

namespace sphns::cli {

namespace {

namespace fs = std::filesystem;

study::MachineDescription this_machine() {
  return {proc_value("/proc/cpuinfo", "model name"), std::thread::hardware_concurrency(),
          load_average};
}

// fig13.png and fig14.png by tools/sphns_tools/plot_study.py; the outcome's line on stderr.
study::FigureOutcome make_figures(const fs::path& dir) {
  const PlotOutcome plot = run_plot_script("plot_study.py", {dir.string()});
  std::cerr << "sphns study: " << plot.message << "\n";
  return {plot.made, plot.message};
}

// The setup of the interrupted study in `dir`: its config.toml (run sections and [study]), then
// the user's overrides (a changed key makes the fingerprints differ: refused), in `dir`.
study::StudySetup resumed_setup(const fs::path& dir, const std::vector<std::string>& overrides,
                                study::JournalHeader& header) {
  const fs::path journal = dir / study::journal_file_name;
  header = study::parse_journal_header(
      study::read_study_file(journal, ": no interrupted study to resume in this directory"),
      journal.string());
  const std::string config = (dir / "config.toml").string();
  study::StudySetup stored = study::load_study_setup(config, {}, false);
  study::StudySetup setup = study::load_study_setup(config, overrides, false);
  // The directory is where the study is now, whatever it was when it started (no --set text:
  // a path need not be valid TOML).
  stored.run.output.directory = setup.run.output.directory = dir.string();
  if (const auto changed = study::differing_keys(stored, setup); !changed.empty()) {
    throw InvalidParameter("--set " + changed.front() + ": cannot change on --resume (the study " +
                           "continues with " + config + " and the measurements in its journal)");
  }
  return setup;
}

std::string command_line(const std::string& config, bool quick,
                         const std::vector<std::string>& overrides) {
  std::string command = "sphns study";
  if (!config.empty())
    command += " " + config;
  if (quick)
    command += " --quick";
  for (const auto& o : overrides)
    command += " --set " + o;
  return command;
}

struct StudyCommandOptions {
  std::string config;
  std::vector<std::string> overrides;
  bool quick = false;
  bool print_config = false;
  std::string resume;
};

// The command once parsed: the setup (new, or the interrupted study's), then the study with the
// program's machine description, figures and signals. Returns the exit status.
int run_study_command(const StudyCommandOptions& opts) {
  study::StudyContext context;
  study::StudySetup setup;
  if (!opts.resume.empty()) {
    study::JournalHeader header;
    setup = resumed_setup(opts.resume, opts.overrides, header);
    context.command = header.command;
    context.resume = true;
  } else {
    std::optional<std::string> file;
    if (!opts.config.empty())
      file = opts.config;
    setup = study::load_study_setup(file, opts.overrides, opts.quick);
    context.command = command_line(opts.config, opts.quick, opts.overrides);
  }
  if (opts.print_config) {
    std::cout << setup.to_toml();
    return 0;
  }
  context.machine = this_machine();
  context.figures = make_figures;
  const InterruptGuard guard;
  context.stop = &guard.stop();
  const study::StudyReport report = study::run_study(setup, std::cerr, context);
  if (report.interrupted) {
    std::cerr << "sphns study: continue with: sphns study --resume " << setup.run.output.directory
              << "\n";
    return interrupted_exit_status(guard.stop());
  }
  return 0;
}

}  // namespace

Action add_study_command(CLI::App& app) {
  auto opts = std::make_shared<StudyCommandOptions>();
  auto* cmd = app.add_subcommand(
      "study",
      "The paper's sensitivity study: tau_s and tau_tot against cell size and alpha = rv/rc, "
      "normalised by brute force (writes study.csv, study.md, fig13.png and fig14.png)");
  auto* config =
      cmd->add_option("config", opts->config,
                      "TOML configuration (optional): the sections of sphns run and [study]")
          ->check(CLI::ExistingFile);
  cmd->add_option("--set", opts->overrides,
                  "Override one key: section.key=value (repeatable), run keys and study.* keys "
                  "(docs/cli.md lists them all), e.g. --set study.alphas=[1.0,1.3]")
      ->take_all();
  auto* quick = cmd->add_flag("--quick", opts->quick,
                              "A coarse case, few configurations and steps (seconds): checks the "
                              "outputs, for CI");
  cmd->add_flag("--print-config", opts->print_config,
                "Print the effective configuration (TOML, with [study]) and exit");
  cmd->add_option("--resume", opts->resume,
                  "Continue the study interrupted in DIR (SIGINT / SIGTERM): its configuration, "
                  "the measurements in its journal kept, the rest measured")
      ->check(CLI::ExistingDirectory)
      ->excludes(config)
      ->excludes(quick);
  return [opts] { return run_study_command(*opts); };
}

}  // namespace sphns::cli
