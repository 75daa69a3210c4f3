#pragma once
/// \file
/// What makes an interrupted study resumable (docs/study.md, "Interrupt and resume"): the
/// interleaved order of the measurements, a fingerprint of the setup, the journal of finished
/// measurements (measurements.csv) and the flow's states at the windows (windows.bin).
///
/// The journal is text: header lines starting with "# " (format version, fingerprint, the
/// command that started the study, quick mode, the column names), then one line per
/// measurement in the order they were taken, each ending with a checksum of the line. Numbers
/// are written so that they read back exactly (shortest round-trip form), so a resumed study
/// aggregates the very values an uninterrupted one would have.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sphns/study/study.hpp"

namespace sphns::study {

/// One measurement's place in the study: repeat, window, configuration (index into make_grid).
struct MeasurementKey {
  int repeat = 0;
  std::size_t window = 0;
  std::size_t configuration = 0;
  friend bool operator==(const MeasurementKey&, const MeasurementKey&) = default;
};

/// The interleaved order of every measurement: for each repeat, for each window, the
/// configurations 0..configurations-1 shuffled by one std::mt19937_64 seeded with `seed` (one
/// std::shuffle per (repeat, window), in that order). Deterministic, so that a resumed study
/// replays the same order.
[[nodiscard]] std::vector<MeasurementKey> measurement_order(std::size_t windows,
                                                            std::size_t configurations, int repeats,
                                                            std::uint64_t seed);

/// One configuration measured once in one window: the solver's timers and counters over the
/// window's measured steps (see run_study).
struct Measurement {
  MeasurementKey key;
  double tau_s = 0, tau_tot = 0;  ///< [s]
  /// Corrected to a long run's refresh rate (Verlet configurations; else tau_s / tau_tot).
  double tau_s_amortized = 0, tau_tot_amortized = 0;
  double build_seconds = 0, expected_refreshes = 0;
  std::uint64_t searches = 0, refreshes = 0, refreshed_particles = 0;
  std::uint64_t distance_evaluations = 0, axis_tests = 0;
  std::uint64_t filled_cells = 0, grid_cells = 0;
  std::uint64_t pairs = 0;                     ///< Neighbour entries of the last search.
  std::optional<std::uint64_t> missed_pairs;   ///< Empty: not audited.
  std::optional<std::uint64_t> audited_pairs;  ///< Empty: not audited.
};

/// The setup's measurement plan as text: StudySetup::to_toml() (every run and study key) with
/// the output directory left out (a study may be resumed from a moved directory). Two setups
/// with the same plan measure the same things.
[[nodiscard]] std::string measurement_plan(const StudySetup& setup);
/// fnv1a64(measurement_plan(setup)) (io/checksum.hpp) as 16 hex digits.
[[nodiscard]] std::string setup_fingerprint(const StudySetup& setup);

/// The journal's header.
struct JournalHeader {
  std::string fingerprint;  ///< setup_fingerprint of the study that wrote it.
  std::string command;      ///< The command that started the study.
};

/// The header lines of a new journal (each ending with '\n').
[[nodiscard]] std::string journal_header_text(const JournalHeader& header);
/// One measurement as a journal line (with its checksum and '\n'); `label` is the
/// configuration's label(), checked on reading.
[[nodiscard]] std::string journal_line(const Measurement& m, const std::string& label);

/// A journal read back.
struct JournalContents {
  JournalHeader header;
  std::vector<Measurement> measurements;  ///< In the journal's order.
};

/// The journal's and the window states' names in the output directory.
inline constexpr const char* journal_file_name = "measurements.csv";
inline constexpr const char* windows_file_name = "windows.bin";

/// The bytes of `path` (a journal, windows.bin). Throws InvalidInput naming `path` when it
/// cannot be read; `missing` is added to the message when it does not exist.
[[nodiscard]] std::string read_study_file(const std::filesystem::path& path,
                                          const std::string& missing = "");

/// Parses the header of a journal only (what `sphns study --resume` needs to reload the
/// setup). Throws InvalidInput "NAME:LINE: what" as parse_journal does.
[[nodiscard]] JournalHeader parse_journal_header(std::string_view text, const std::string& name);
/// Parses a journal. `name` (the file) is used in messages; `labels` are the labels of the
/// grid's configurations; `windows` and `repeats` the study's. Throws InvalidInput "NAME:LINE:
/// what" for a missing or unknown header, a line that is incomplete (no final newline: a
/// truncated file), fails its checksum, has another field count or a bad number, names a
/// measurement outside the study or one whose label differs from the grid's, or repeats one.
/// Does not compare the fingerprint (the caller knows the expected one).
[[nodiscard]] JournalContents parse_journal(std::string_view text, const std::string& name,
                                            std::span<const std::string> labels,
                                            std::size_t windows, int repeats);

/// The state of the flow at one measuring window (Solver::save_state checkpoints).
struct WindowState {
  double start = 0;         ///< Simulated time of the window's first (warm-up) step [s].
  double measured = 0;      ///< Simulated time of the first measured step [s].
  std::string at_start;     ///< State before the warm-up.
  std::string at_measure;   ///< State after the warm-up (brute force starts here).
  std::uint64_t fluid = 0;  ///< Fluid particles at the window.
};

/// The flow advanced to every window, once per study.
struct AdvancedFlow {
  std::vector<WindowState> windows;
  std::uint64_t fluid = 0, boundary = 0;  ///< Particles at t = 0.
  double advance_seconds = 0;             ///< Wall time the advancing took.
};

/// windows.bin: a magic string, a format version, `fingerprint`, the flow and a final checksum
/// of all of it (native byte order: resumed on the machine that measured).
[[nodiscard]] std::string encode_windows(const AdvancedFlow& flow, const std::string& fingerprint);
/// Reads encode_windows' bytes back. Throws InvalidInput naming `name` when they are truncated,
/// corrupt (checksum), of another format version, or written for another fingerprint.
[[nodiscard]] AdvancedFlow decode_windows(std::string_view bytes, const std::string& name,
                                          const std::string& fingerprint);

}  // namespace sphns::study
