#pragma once
// The checkpoint of `sphns run` (DIR/checkpoint.bin): what a resumed run needs to continue bit
// for bit, and nothing measured on the wall clock (those timers go to checkpoint_timers.json
// beside it), so that an interrupted and resumed run ends with the same checkpoint as an
// uninterrupted one.
//
// Layout (little endian; strings and blobs are a u64 byte count followed by the bytes):
//   "SPHNSRUN"                  8 bytes, the magic
//   u32 format version          run_checkpoint_version
//   string sphns version        of the program that wrote it (informative)
//   string configuration        RunConfig::to_toml() of the run that wrote it, with the keys
//                               that cannot change results (output.directory, output.progress,
//                               threads) at their defaults
//   driver state                u64 series.csv rows, u64 next output index, u64 next
//                               checkpoint index, f64 time of the last output, u64 probes.csv
//                               rows, u64 next probe index, u64 snapshot count, then per
//                               snapshot f64 time and string file name
//   blob solver state           Solver::save_state()
//   u64 checksum                64-bit FNV-1a of every byte before it
// The magic and version are read first (another format's checksum may differ), then the
// checksum over the whole file, then the sections.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sphns::detail {

// Version 2 adds the probes.csv rows and the next probe index.
inline constexpr std::uint32_t run_checkpoint_version = 2;

/// The state of a run at a checkpoint, besides the solver's.
struct RunCheckpoint {
  std::string sphns_version;
  std::string config_toml;
  /// Rows of series.csv at the checkpoint (header excluded). Rows, not bytes: the wall-clock
  /// columns make a row's length depend on timing.
  std::uint64_t series_rows = 0;
  std::uint64_t next_output = 1;      ///< Index of the next output time (k * output.interval).
  std::uint64_t next_checkpoint = 1;  ///< Index of the next periodic checkpoint.
  double last_output_time = -1;       ///< Simulated time of the last series row.
  std::uint64_t probe_rows = 0;       ///< Rows of probes.csv (0 when the case has none).
  std::uint64_t next_probe = 1;       ///< Index of the next probe time (k * probe interval).
  /// The .pvd entries so far: (simulated time, snapshot file name), in order.
  std::vector<std::pair<double, std::string>> snapshots;
  std::string solver_state;  ///< Solver::save_state() bytes.
};

/// The bytes of checkpoint.bin for `checkpoint` (layout above).
[[nodiscard]] std::string encode_run_checkpoint(const RunCheckpoint& checkpoint);
/// Reads the bytes of a checkpoint. Throws InvalidInput "FILE: ..." naming what is wrong: not a
/// checkpoint (magic), another format version, truncated (the sections need more bytes than
/// the file has), corrupt (checksum mismatch), trailing bytes.
[[nodiscard]] RunCheckpoint decode_run_checkpoint(std::string_view bytes, const std::string& file);

/// Writes `checkpoint` to `file` atomically (OutputError naming the file on failure).
void write_run_checkpoint(const std::filesystem::path& file, const RunCheckpoint& checkpoint);
/// Reads and decodes `file`. Throws InvalidInput naming the file when it is missing or bad.
[[nodiscard]] RunCheckpoint read_run_checkpoint(const std::filesystem::path& file);

}  // namespace sphns::detail
