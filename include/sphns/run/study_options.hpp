#pragma once
/// \file
/// The [study] section of the configuration files: the options of the paper's sensitivity study
/// (`sphns study`). They are configuration keys like the run's, in the same files, so they are
/// defined in this layer; the study itself (sphns/study/study.hpp) uses them.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sphns/run/run_config.hpp"
#include "sphns/search/params.hpp"

namespace sphns::study {

/// One cell size of the sweep: metres, "rc" or "rc/2" (resolved against the cut-off), or none.
struct CellSizeSpec {
  enum class Kind : std::uint8_t { none, metres, rc, half_rc };
  Kind kind = Kind::none;
  double metres = 0;  ///< For Kind::metres.
  /// The side in metres for a cut-off rc; nullopt for no cells.
  [[nodiscard]] std::optional<double> resolve(double rc) const;
  /// "none", "rc", "rc/2" or the number.
  [[nodiscard]] std::string label() const;
  /// Parses "none", "rc", "rc/2" or a positive number of metres. Throws InvalidParameter
  /// naming `key`.
  static CellSizeSpec parse(const std::string& text, const std::string& key);
};

/// The [study] keys: a [study] section of the configuration file or `--set study.key=value`
/// (lists as TOML arrays: `--set study.alphas=[1.0,1.3]`). Every key, its default and accepted
/// values: docs/cli.md, "Configuration keys" (study_config_keys()).
struct StudyOptions {
  /// Simulated times [s] where the measuring windows start (sorted, distinct).
  std::vector<double> windows{0.0, 0.5, 1.0};
  int window_steps = 8;  ///< Measured steps per window (W).
  int warmup_steps = 2;  ///< Unmeasured steps before each window (U >= 2 to amortise).
  int repeats = 3;       ///< Repeats per measurement (R >= 1); medians are reported.
  std::vector<CellSizeSpec> cell_sizes;  ///< Defaults: none, rc/2, 0.1, rc, 0.15 .. 0.5 m.
  std::vector<double> alphas{1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.7, 2.0};
  std::vector<RefreshPolicy> refresh{RefreshPolicy::paper, RefreshPolicy::safe};
  bool audit = true;  ///< Count missed pairs in the first repeat.
  /// Audited (untimed) steps after the measured window, in the first repeat: lists older than
  /// the window's, where the paper's Eq. 3 can miss pairs.
  int audit_steps = 0;
  bool fast = true;  ///< Add one sorted-cells row per window (not one of the paper's methods).
  std::uint64_t seed = 20080101;                 ///< Shuffle seed of the interleaving.
  Method advance_method = Method::sorted_cells;  ///< Exact method that reaches the windows.
  int advance_threads = 0;  ///< OpenMP threads while advancing and auditing (0: default).
  /// The --quick defaults were applied (study.quick; recorded in study.md). A written
  /// config.toml keeps it, so that reloading it without --quick gives the same setup.
  bool quick = false;
  /// Where each key was last set ("run.toml:12", "--set ..."), for error messages.
  std::map<std::string, std::string> origin;

  StudyOptions();
  /// Every key's range (the checks of the key table, the same as when a key is set) and the
  /// windows' order. Throws InvalidParameter naming the key and where it was set.
  void validate() const;
};

/// Every [study] key, in the order StudySetup::to_toml() writes them (defaults: StudyOptions()).
[[nodiscard]] std::vector<ConfigKey> study_config_keys();

}  // namespace sphns::study
