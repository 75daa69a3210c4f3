#pragma once
// The stages of run_study (src/study/run_study.cpp drives them): advance the flow to the windows
// (advance.cpp), measure one configuration in one window (measure.cpp), aggregate the
// measurements into rows (aggregate.cpp) and write the report (report.cpp).

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sphns/core/stop_request.hpp"
#include "sphns/study/journal.hpp"
#include "sphns/study/study.hpp"

namespace sphns::study::detail {

/// Stage 1: advances the flow once, with study.advance_method on study.advance_threads, to each
/// window's start and saves the states before and after the warm-up. Progress to `log` every
/// 10 s. nullopt when `stop` was requested between two steps.
template <int Dim>
[[nodiscard]] std::optional<AdvancedFlow> advance_to_windows(const StudySetup& setup,
                                                             std::ostream& log,
                                                             const StopRequest* stop);

/// Stage 2: one measurement of `config` in `window` (docs/study.md, "Windows, not the whole
/// run"): restore, warm up, measure the window's steps on run.threads, amortise the Verlet
/// refreshes and, in the first repeat, audit the lists against an exact search.
template <int Dim>
[[nodiscard]] Measurement measure(const StudySetup& setup, const StudyConfiguration& config,
                                  const WindowState& window, MeasurementKey key);

/// Every measurement of the study, found by its key.
class MeasurementTable {
 public:
  MeasurementTable(std::size_t windows, std::size_t configurations, int repeats);
  void add(const Measurement& m);
  [[nodiscard]] bool has(const MeasurementKey& key) const;
  /// The repeats of one configuration in one window, first repeat first (all present).
  [[nodiscard]] std::vector<const Measurement*> repeats(std::size_t window,
                                                        std::size_t configuration) const;
  [[nodiscard]] std::size_t windows() const noexcept { return windows_; }
  [[nodiscard]] std::size_t configurations() const noexcept { return configurations_; }

 private:
  [[nodiscard]] std::size_t index(const MeasurementKey& key) const;
  std::size_t windows_, configurations_;
  int repeats_;
  std::vector<std::optional<Measurement>> cells_;
};

/// Stage 3: the rows of study.csv: per window the medians over the repeats and the ratios to
/// brute force (configuration 0), then per configuration the "all" row (sums over the windows
/// of the medians). `table` must be complete.
[[nodiscard]] std::vector<StudyRow> aggregate(const MeasurementTable& table,
                                              std::span<const StudyConfiguration> grid,
                                              const AdvancedFlow& flow,
                                              const StudyOptions& options);

/// What study.md reports besides the rows.
struct ReportFacts {
  int dimension = 2;
  std::string command;
  bool quick = false;
  MachineDescription machine;
  std::string load_before, load_after;
  const AdvancedFlow* flow = nullptr;
  std::size_t measurements = 0;  ///< All of the study's (journal included).
  std::size_t resumed = 0;       ///< Of those, taken from the journal.
  double wall_seconds = 0, measure_seconds = 0;
  FigureOutcome figures;
};

// Stage 4, the figures (fig13.png, fig14.png), is the program's: StudyContext::figures, called
// by run_study between study.csv and study.md.

/// Stage 5: study.md from the rows (window rows, then the "all" rows) and `facts`, one section
/// per function of report.cpp; `kept` is the hand-written discussion of the previous study.md
/// (the text after its marker), appended after the marker.
[[nodiscard]] std::string study_markdown(const StudySetup& setup,
                                         std::span<const StudyConfiguration> grid,
                                         std::span<const StudyRow> rows, const ReportFacts& facts,
                                         const std::string& kept);
/// The text after the discussion marker of an existing study.md (empty if none).
[[nodiscard]] std::string kept_discussion(const std::string& old_markdown);

}  // namespace sphns::study::detail
