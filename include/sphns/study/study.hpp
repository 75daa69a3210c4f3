#pragma once
/// \file
/// The paper's sensitivity study (Section 4, Figs. 13 and 14) as a program: search time
/// tau_s and total time tau_tot of the dam break against the cell size L_c and the Verlet ratio
/// alpha = rv / rc, normalised by brute force measured in the same run on the same steps.
///
/// Design (docs/study.md):
///  - The flow is advanced once with a fast exact method to the start of each measuring window
///    (several moments of the flow: the search cost grows as the water fills new cells) and the
///    states are kept in memory (Solver::save_state). Every configuration restores the same
///    state, runs `warmup_steps` unmeasured steps (a restored Verlet or cell structure is built
///    from scratch on its first search, which a real run pays once, not once per window) and
///    then `window_steps` measured steps. Brute force keeps no structure: it restores the state
///    saved after the warm-up instead, so that it measures the very same steps without paying
///    the warm-up (brute force is what makes the study expensive).
///  - The measurements are repeated `repeats` times, interleaved (for each repeat, for each
///    window, the configurations in a shuffled order with a fixed seed) so that drift of the
///    shared machine hits all configurations alike; the CSV holds medians.
///  - Audit: in the first repeat every search of the measured steps is compared with an exact
///    list (sorted-cells, itself tested equal to brute force) at the same positions and the
///    pairs missing from the solver's list are counted. The audit's time is excluded from the
///    solver's timers (Solver::set_search_observer).
///  - Resumable (journal.hpp): every finished measurement is appended to a journal in the output
///    directory and the window states are stored once advanced, so that an interrupted study
///    continues where it stopped. The library touches no global state: threads go through the
///    run configuration's parameters, and the program supplies the machine description, the
///    figures and the stop request (StudyContext).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sphns/core/statistics.hpp"
#include "sphns/core/stop_request.hpp"
#include "sphns/run/run_config.hpp"
#include "sphns/run/study_options.hpp"
#include "sphns/search/params.hpp"

namespace sphns::study {

/// The defaults of `sphns study --quick`: a coarse dam break (d0 = 0.2 m), two short windows,
/// three cell sizes, two alphas, two repeats. Seconds, not minutes; for CI.
[[nodiscard]] StudyOptions quick_options();
/// The run overrides --quick puts before the user's (case.spacing=0.2).
[[nodiscard]] std::vector<std::string> quick_run_overrides();

/// `c` as the paper measures a search: exact lists from every call (search.buffered_lists =
/// false, so the audit sees what the search returns and tau_s includes the exact filter) and no
/// particle reordering (sph.reorder_every = 0).
[[nodiscard]] RunConfig paper_measurement(RunConfig c);

/// One configuration of the grid.
struct StudyConfiguration {
  Method method = Method::brute_force;
  std::optional<double> cell_size;       ///< L_c [m]; nullopt: no cells.
  std::string cell_label = "none";       ///< As the user wrote it ("rc", "rc/2", "0.25", "none").
  double alpha = 1;                      ///< rv / rc.
  double skin = 0;                       ///< (alpha - 1) rc [m].
  std::optional<RefreshPolicy> refresh;  ///< For the Verlet methods.
  bool paper = true;  ///< One of the paper's methods (false: the sorted-cells comparison row).
  /// "cell-verlet Lc=0.25 alpha=1.3 safe".
  [[nodiscard]] std::string label() const;
  /// The run configuration with this search ([search] method, cell_size, alpha, refresh),
  /// measured as the paper does (paper_measurement).
  [[nodiscard]] RunConfig apply(const RunConfig& base) const;
};

/// The grid of the study (the lead's mapping): no cells & alpha = 1 -> brute-force; no cells &
/// alpha > 1 -> verlet-list; cells & alpha = 1 -> cell-list with cell_size L_c; cells & alpha >
/// 1 -> cell-verlet with cell_size L_c (stencil ceil(rv / L_c)); a Verlet configuration once per
/// refresh policy; plus sorted-cells (if `fast`). Brute force comes first. Cell sizes that
/// resolve to the same metres are kept once. Ordered by cell size (none first), alpha, policy.
[[nodiscard]] std::vector<StudyConfiguration> make_grid(const StudyOptions& options, double rc);

/// One line of study.csv.
struct StudyRow {
  std::string window;                  ///< Window index, or "all" for the sum over windows.
  std::optional<double> window_start;  ///< [s]; empty for "all".
  std::uint64_t steps = 0;             ///< Measured steps.
  StudyConfiguration config;
  double tau_s = 0, tau_tot = 0;  ///< Medians over the repeats [s].
  double tau_s_ratio = 0, tau_tot_ratio = 0;
  double tau_s_spread = 0;  ///< (max - min) / median of tau_s over the repeats.
  /// Verlet configurations: the window's times corrected to the refresh rate a long run has at
  /// this moment of the flow (see run_study); equal to tau_s / tau_tot for the others.
  double tau_s_amortized = 0, tau_tot_amortized = 0;
  double tau_s_amortized_ratio = 0, tau_tot_amortized_ratio = 0;  ///< Over brute force.
  double build_seconds = 0;       ///< Cost of one full build of the lists (warm-up step 1 - 2).
  double expected_refreshes = 0;  ///< Refreshes a long run has in the window (builds / particles).
  int repeats = 0;
  std::uint64_t searches = 0, refreshes = 0, refreshed_particles = 0;
  std::uint64_t distance_evaluations = 0, axis_tests = 0;
  std::size_t filled_cells = 0, grid_cells = 0;
  std::uint64_t pairs = 0;                     ///< Neighbour entries of the last search.
  std::optional<std::uint64_t> missed_pairs;   ///< Empty: not audited.
  std::optional<std::uint64_t> audited_pairs;  ///< Exact entries compared.
};

/// The CSV header (column names, comma-separated, no newline).
[[nodiscard]] std::string csv_header();
/// One row as CSV (no newline).
[[nodiscard]] std::string csv_line(const StudyRow& row);
/// Header and rows.
void write_csv(std::ostream& out, std::span<const StudyRow> rows);

/// A local minimum of a grid of values v[i][j] (NaN: missing): strictly below its 4 neighbours
/// (those present), with the smallest relative margin over them.
struct LocalMinimum {
  std::size_t i = 0, j = 0;
  double value = 0;
  double margin = 0;  ///< min over neighbours of (v_nb - v) / v.
};
[[nodiscard]] std::vector<LocalMinimum> local_minima(
    const std::vector<std::vector<double>>& values);

/// What the study did.
struct StudyReport {
  /// Window rows (window by window, the grid's order) then the "all" rows; empty when
  /// interrupted.
  std::vector<StudyRow> rows;
  double wall_seconds = 0;
  double advance_seconds = 0;    ///< Advancing the flow to the windows (by the run that did it).
  std::size_t measurements = 0;  ///< Measured by this call.
  std::size_t resumed = 0;       ///< Taken from the journal of an earlier, interrupted call.
  bool interrupted = false;      ///< Stopped by StudyContext::stop; no study.csv / study.md.
  bool figures_made = false;     ///< The figure maker made fig13.png and fig14.png.
};

/// The machine that measured, as the program found it (the library reads no /proc): recorded on
/// study.md's "Machine" line.
struct MachineDescription {
  std::string cpu_model = "unknown";
  unsigned logical_cores = 0;  ///< 0: unknown.
  /// The 1, 5 and 15-minute load averages as text ("0.52, 0.61, 0.7"), asked for before and
  /// after the measurements; empty: "unknown".
  std::function<std::string()> load_average;
};

/// What became of the figures: `message` is one line, what was written or why nothing was and
/// the command that makes the figures later.
struct FigureOutcome {
  bool made = false;
  std::string message;
};
/// Makes fig13.png and fig14.png in `dir` from its study.csv (the program runs
/// tools/sphns_tools/plot_study.py); never throws for a missing interpreter or plotting library.
using FigureMaker = std::function<FigureOutcome(const std::filesystem::path& dir)>;

/// What run_study needs from the program that runs it.
struct StudyContext {
  std::string command = "sphns study";  ///< Recorded in study.md and in the journal.
  MachineDescription machine;
  /// Called after study.csv is written and before study.md, which links the figures only when
  /// they were made. Empty: no figures; study.md says how to make them.
  FigureMaker figures;
  /// Polled between measurements (and between the steps that advance the flow): once
  /// requested, the study returns with StudyReport::interrupted after the measurement in
  /// progress. Null: never stops.
  const StopRequest* stop = nullptr;
  /// Continue the study whose journal is in run.output.directory (docs/study.md, "Interrupt
  /// and resume") instead of starting a new one.
  bool resume = false;
};

/// The whole configuration of `sphns study`: the run configuration and the [study] keys.
struct StudySetup {
  RunConfig run;
  StudyOptions options;
  /// run.validate(), options.validate(), a fixed time step (every configuration must take the
  /// same steps) and windows that do not overlap (each takes (warmup_steps + window_steps)
  /// time.step). Throws InvalidParameter naming the key.
  void validate() const;
  /// The run configuration (RunConfig::to_toml()) and a [study] section with every study key:
  /// what `sphns study --print-config` prints and the study writes as config.toml. Loading it
  /// with load_study_setup (quick = false) gives the same setup (the same to_toml() and
  /// config_value() of every key); `sphns run` reads it too and ignores [study].
  [[nodiscard]] std::string to_toml() const;
};

/// Loads the study's configuration: `file` (if given; [study] and the run's sections), then
/// `overrides` (study.* and run keys alike), through the same key tables, parser and messages
/// as load_run_config. With `quick`, the --quick defaults (quick_options(),
/// quick_run_overrides()) come first so that the file's and the user's keys win. Defaults that
/// differ from `sphns run`, unless set: threads = 1 (the paper's code was serial and the
/// machine is shared), output.directory = "sphns-study", output.vtk = false. Validates
/// (StudySetup::validate). Throws InvalidParameter / InvalidInput naming the key and where.
[[nodiscard]] StudySetup load_study_setup(const std::optional<std::string>& file,
                                          std::span<const std::string> overrides, bool quick);

/// The value of `key` (a run key or a study.* key) as to_toml() writes it; nullopt for an unset
/// optional key. Throws InvalidParameter for an unknown key.
[[nodiscard]] std::optional<std::string> config_value(const StudySetup& setup,
                                                      std::string_view key);
/// The keys (run keys, then study keys) whose values differ between `a` and `b`.
[[nodiscard]] std::vector<std::string> differing_keys(const StudySetup& a, const StudySetup& b);

/// Runs the study into run.output.directory. Writes config.toml (the whole setup) first, the
/// journal measurements.csv (one line per finished measurement, appended as it goes) and
/// windows.bin (the flow's states at the windows, once advanced), and at the end study.csv,
/// the figures (context.figures) and study.md, every file replaced atomically. Progress lines go
/// to `log`.
///
/// Interrupted (context.stop), it returns after the measurement in progress with
/// `interrupted` set; the journal then holds every finished measurement and nothing else is
/// half written. With context.resume it reopens the journal, checks that it was written for
/// this setup (setup_fingerprint), reloads windows.bin instead of advancing again, measures
/// only what the journal lacks, in the same interleaved order, and writes the outputs from all
/// measurements. Throws InvalidInput naming the file when the journal or windows.bin is
/// missing, corrupt, truncated or written for another setup; OutputError when a file cannot be
/// written.
StudyReport run_study(const StudySetup& setup, std::ostream& log, const StudyContext& context);

}  // namespace sphns::study
