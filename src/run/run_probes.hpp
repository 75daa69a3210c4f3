#pragma once
// probes.csv of `sphns run`: the case's own measures at output.probe_interval, beside
// series.csv (private to the library).
//   dam break with output.sensors: time, then one column per sensor (mean wall pressure, Pa);
//   taylor-green: time, max_speed, exact_max_speed, l1_velocity_error;
//   poiseuille: time, max_velocity, exact_max_velocity, l2_error.
// A dam break without sensors has no probes.

#include <optional>
#include <string>

#include "sphns/run/run_config.hpp"
#include "sphns/sph/diagnostics.hpp"
#include "sphns/sph/solver.hpp"

namespace sphns::detail {

template <int Dim>
class RunProbes {
 public:
  /// The case's probes; throws InvalidParameter naming a sensor that finds no wall particle.
  RunProbes(const RunConfig& config, const Solver<Dim, double>& solver);
  /// Whether the case writes probes.csv.
  [[nodiscard]] bool active() const noexcept { return kind_ != Kind::none; }
  /// The header line of probes.csv, with its newline.
  [[nodiscard]] std::string header() const;
  /// One row for the solver's current state, with its newline.
  [[nodiscard]] std::string row(const Solver<Dim, double>& solver) const;

 private:
  enum class Kind { none, sensors, taylor_green, poiseuille };
  Kind kind_ = Kind::none;
  std::optional<WallPressureSensors<Dim, double>> sensors_;
  TaylorGreenFlow taylor_green_;
  PoiseuilleFlow poiseuille_;
};

}  // namespace sphns::detail
