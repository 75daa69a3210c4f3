// `sphns study`: the driver of the stages (stages.hpp) and of the study's files: config.toml,
// the journal, the window states, study.csv, the figures and study.md.
#include <filesystem>
#include <fstream>
#include <memory>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "sphns/core/atomic_file.hpp"
#include "sphns/core/dispatch.hpp"
#include "sphns/core/error.hpp"
#include "sphns/core/stopwatch.hpp"
#include "sphns/core/text.hpp"
#include "stages.hpp"

namespace sphns::study {

namespace {

namespace fs = std::filesystem;

const std::string journal_name = journal_file_name;
const std::string windows_name = windows_file_name;
const std::string nothing_to_resume = ": no interrupted study to resume in this directory";

std::vector<std::string> labels_of(const std::vector<StudyConfiguration>& grid) {
  std::vector<std::string> labels;
  for (const auto& c : grid)
    labels.push_back(c.label());
  return labels;
}

// The journal of this study: its appender and the measurements an earlier call finished.
struct Journal {
  std::unique_ptr<LineAppender> appender;
  JournalContents contents;
};

// A new study: the journal's header, and no stale window states of an earlier study.
Journal start_journal(const StudySetup& setup, const StudyContext& context,
                      const std::string& fingerprint) {
  const fs::path dir = setup.run.output.directory;
  std::error_code ec;
  fs::remove(dir / windows_name, ec);
  Journal j;
  j.contents.header = {fingerprint, context.command};
  j.appender = std::make_unique<LineAppender>(dir / journal_name);
  j.appender->append(journal_header_text(j.contents.header));
  return j;
}

// A resumed study: the journal read back, checked against this setup, reopened for appending.
Journal reopen_journal(const StudySetup& setup, const std::vector<StudyConfiguration>& grid,
                       const std::string& fingerprint) {
  const fs::path path = fs::path(setup.run.output.directory) / journal_name;
  const std::string text = read_study_file(path, nothing_to_resume);
  Journal j;
  j.contents = parse_journal(text, path.string(), labels_of(grid), setup.options.windows.size(),
                             setup.options.repeats);
  if (j.contents.header.fingerprint != fingerprint) {
    throw InvalidInput(path.string() +
                       ": written by a study with another configuration "
                       "(fingerprint " +
                       j.contents.header.fingerprint + ", this one " + fingerprint +
                       "): resume without changing keys, or start a new study "
                       "in another directory");
  }
  remove_stale_temporaries(path.parent_path());  // of a study killed while writing
  j.appender = std::make_unique<LineAppender>(path, text.size());
  return j;
}

// The flow at the windows: windows.bin of an interrupted study, or advanced and stored.
template <int Dim>
std::optional<AdvancedFlow> flow_at_windows(const StudySetup& setup, std::ostream& log,
                                            const StudyContext& context,
                                            const std::string& fingerprint) {
  const fs::path path = fs::path(setup.run.output.directory) / windows_name;
  if (context.resume && fs::exists(path)) {
    AdvancedFlow flow = decode_windows(read_study_file(path), path.string(), fingerprint);
    log << "sphns study: reloaded the states of " << flow.windows.size() << " window(s) from "
        << path.string() << "\n"
        << std::flush;
    return flow;
  }
  auto flow = detail::advance_to_windows<Dim>(setup, log, context.stop);
  if (flow)
    write_file_atomically(path, encode_windows(*flow, fingerprint));
  return flow;
}

// The progress line of one measurement.
struct Progress {
  std::size_t total = 0, done = 0, this_call = 0;
  Stopwatch clock;
  void line(std::ostream& log, const Measurement& x, const StudyConfiguration& c,
            const WindowState& window, int repeats) {
    ++done;
    ++this_call;
    const double elapsed = clock.seconds();
    const double eta = elapsed / double(this_call) * double(total - done);
    log << "sphns study: [" << done << "/" << total << "] rep " << x.key.repeat + 1 << "/"
        << repeats << " window " << x.key.window << " (t = " << fixed(window.measured, 4) << " s) "
        << c.label() << ": tau_s " << significant(x.tau_s, 4) << " s, tau_tot "
        << significant(x.tau_tot, 4) << " s";
    if (x.missed_pairs)
      log << ", missed " << *x.missed_pairs;
    log << "  [" << duration(elapsed) << ", ETA " << duration(eta) << "]\n" << std::flush;
  }
};

// Stage 2 over the interleaved order: every measurement the table lacks, each appended to the
// journal as soon as it is taken. False when stopped (between two measurements).
template <int Dim>
bool measure_missing(const StudySetup& setup, const std::vector<StudyConfiguration>& grid,
                     const AdvancedFlow& flow, detail::MeasurementTable& table, Journal& journal,
                     std::ostream& log, const StudyContext& context, Progress& progress) {
  const StudyOptions& opt = setup.options;
  for (const MeasurementKey& key :
       measurement_order(flow.windows.size(), grid.size(), opt.repeats, opt.seed)) {
    if (table.has(key))
      continue;
    if (context.stop != nullptr && context.stop->requested())
      return false;
    const StudyConfiguration& c = grid[key.configuration];
    const Measurement x = detail::measure<Dim>(setup, c, flow.windows[key.window], key);
    journal.appender->append(journal_line(x, c.label()));
    table.add(x);
    progress.line(log, x, c, flow.windows[key.window], opt.repeats);
  }
  return true;
}

// Stages 3-5 once every measurement is in: study.csv, the figures, study.md.
void write_outputs(const StudySetup& setup, const std::vector<StudyConfiguration>& grid,
                   const detail::MeasurementTable& table, detail::ReportFacts& facts,
                   const StudyContext& context, StudyReport& report, const Stopwatch& wall) {
  const fs::path dir = setup.run.output.directory;
  report.rows = detail::aggregate(table, grid, *facts.flow, setup.options);
  report.wall_seconds = wall.seconds();
  std::ostringstream csv;
  write_csv(csv, report.rows);
  write_file_atomically(dir / "study.csv", csv.str());
  facts.figures = context.figures
                      ? context.figures(dir)
                      : FigureOutcome{false, "the program that ran the study makes no figures"};
  report.figures_made = facts.figures.made;
  facts.load_after = context.machine.load_average ? context.machine.load_average() : "unknown";
  std::string kept;
  if (fs::exists(dir / "study.md"))
    kept = detail::kept_discussion(read_study_file(dir / "study.md"));
  facts.wall_seconds = report.wall_seconds;
  write_file_atomically(dir / "study.md",
                        detail::study_markdown(setup, grid, report.rows, facts, kept));
}

template <int Dim>
StudyReport run_dim(const StudySetup& setup, std::ostream& log, const StudyContext& context) {
  const Stopwatch wall;
  const StudyOptions& opt = setup.options;
  const fs::path dir = setup.run.output.directory;
  const auto grid = make_grid(opt, 2 * setup.run.smoothing_length());
  const std::string fingerprint = setup_fingerprint(setup);
  detail::ReportFacts facts;
  facts.load_before = context.machine.load_average ? context.machine.load_average() : "unknown";
  if (!context.resume) {
    create_output_directory(dir, "output.directory");
    write_file_atomically(dir / "config.toml", setup.to_toml());
  }
  Journal journal = context.resume ? reopen_journal(setup, grid, fingerprint)
                                   : start_journal(setup, context, fingerprint);
  detail::MeasurementTable table(opt.windows.size(), grid.size(), opt.repeats);
  for (const Measurement& m : journal.contents.measurements)
    table.add(m);
  StudyReport report;
  report.resumed = journal.contents.measurements.size();
  log << "sphns study: " << grid.size() << " configurations x " << opt.windows.size()
      << " windows x " << opt.repeats << " repeats (" << opt.warmup_steps << " warm-up + "
      << opt.window_steps << " measured steps each), threads " << setup.run.threads
      << "; output in " << dir.string();
  if (context.resume)
    log << "; resuming: " << report.resumed << " measurement(s) in " << journal_name;
  log << "\n" << std::flush;
  const auto flow = flow_at_windows<Dim>(setup, log, context, fingerprint);
  Progress progress;
  progress.total = table.windows() * table.configurations() * std::size_t(opt.repeats);
  progress.done = report.resumed;
  const bool complete =
      flow && measure_missing<Dim>(setup, grid, *flow, table, journal, log, context, progress);
  journal.appender->sync();
  report.measurements = progress.this_call;
  if (flow)
    report.advance_seconds = flow->advance_seconds;
  if (!complete) {
    report.interrupted = true;
    log << "sphns study: stopped after " << progress.done << " of " << progress.total
        << " measurements; " << (dir / journal_name).string() << " keeps them\n"
        << std::flush;
    return report;
  }
  facts.dimension = Dim;
  facts.command = journal.contents.header.command;
  facts.quick = setup.options.quick;
  facts.machine = context.machine;
  facts.flow = &*flow;
  facts.measurements = progress.total;
  facts.resumed = report.resumed;
  facts.measure_seconds = progress.clock.seconds();
  write_outputs(setup, grid, table, facts, context, report, wall);
  log << "sphns study: done in " << duration(wall.seconds()) << "; wrote "
      << (dir / "study.csv").string() << " and " << (dir / "study.md").string() << "\n";
  return report;
}

}  // namespace

StudyReport run_study(const StudySetup& setup, std::ostream& log, const StudyContext& context) {
  setup.validate();
  return visit_dim(setup.run.dimension,
                   [&]<int Dim>() { return run_dim<Dim>(setup, log, context); });
}

}  // namespace sphns::study
