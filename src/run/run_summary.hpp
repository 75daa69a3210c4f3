#pragma once
// summary.json of `sphns run`, and the wall-clock timers a resumed run carries over
// (checkpoint_timers.json, next to checkpoint.bin).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>

#include "sphns/run/run.hpp"
#include "sphns/search/stats.hpp"
#include "sphns/sph/solver.hpp"

namespace sphns::detail {

/// What a run measured on the wall clock and counted in its search, summed over every session
/// of a resumed run. Kept out of checkpoint.bin, whose bytes must not depend on timing.
struct RunTimers {
  std::uint64_t steps = 0;  ///< The step of the checkpoint these belong to.
  double tau_s = 0;         ///< Solver timers: search.
  double tau_tot = 0;       ///< Solver timers: step().
  double pair_loop = 0;     ///< Solver timers: the pair loops (part of tau_int).
  double output_seconds = 0;
  double wall_seconds = 0;
  std::uint64_t sessions = 1;  ///< 1 + the number of resumes.
  SearchStats search;          ///< The counters (the gauges are the current state's).
};

/// `a` with `b`'s counters added (searches, distance evaluations, ...); the gauges of `a`.
[[nodiscard]] SearchStats add_counters(SearchStats a, const SearchStats& b) noexcept;

/// Writes `timers` to `file` atomically (JSON).
void write_run_timers(const std::filesystem::path& file, const RunTimers& timers);
/// The timers of `file` if it exists, is readable and belongs to the checkpoint at `steps`;
/// otherwise nullopt with one line on `log` saying why (the summary then covers the resumed
/// part only). Never throws: the timers are informative, the checkpoint is what counts.
[[nodiscard]] std::optional<RunTimers> read_run_timers(const std::filesystem::path& file,
                                                       std::uint64_t steps, std::ostream& log);

/// Everything summary.json says besides the configuration and the solver.
struct SummaryInputs {
  const RunReport* report = nullptr;
  const RunTimers* timers = nullptr;  ///< The whole run's, this session included.
  std::optional<std::size_t> peak_rss_bytes;
  bool checkpoint_written = false;
  /// A distributed run: the boundary count of the whole case and every rank's figures (a JSON
  /// array, RunControl::rank_reports), written as "ranks".
  std::optional<std::size_t> boundary;
  std::string ranks_json;
};

/// Writes summary.json (nlohmann::ordered_json, atomically) for the run of `config` whose
/// solver is `solver`.
template <int Dim>
void write_summary(const std::filesystem::path& file, const RunConfig& config,
                   const Solver<Dim, double>& solver, const SummaryInputs& inputs);

}  // namespace sphns::detail
