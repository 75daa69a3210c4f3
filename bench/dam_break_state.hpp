#pragma once
/// \file
/// The running dam break as a benchmark input: the paper's 2D case integrated by the library's
/// own solver to a given simulated time, cached in a points CSV so that later benchmark runs
/// reuse it instead of simulating again (a few minutes on the 2-core development machine).
///
/// Cache format: a points CSV (io/csv_points.hpp: header `x,y`, one particle per line, doubles
/// written with 17 significant digits so that they read back bit for bit) preceded by comment
/// lines `# key = value`: `end_time` (the simulated time), `n_moving` (the fluid particles,
/// which come first; the rest are the fixed boundary) and `provenance` (how it was made).

#include <iosfwd>
#include <string>

#include "sphns/cases/point_cloud.hpp"

namespace sphns_bench {

/// A particle state and a one-line account of how it was made.
struct DamBreakState {
  sphns::PointCloud<2, double> cloud;  ///< Fluid first (n_moving = fluid count), then boundary.
  double end_time = 0;                 ///< Simulated time of the state [s].
  std::string provenance;
};

/// The paper's 2D dam break with the library's defaults (a default sphns::RunConfig, i.e. the
/// case, physics, fixed step of 1e-4 s and search of `sphns run`; make_case_solver<2>)
/// integrated to `end_time`. Progress lines go to `log`. Throws sphns::SimulationDiverged if the
/// run blows up.
[[nodiscard]] DamBreakState simulate_dam_break(double end_time, std::ostream& log);

/// Writes `state` to `path` (format above), through a temporary name renamed at the end, and
/// creates the parent directory. Throws sphns::InvalidInput when it cannot be written.
void write_dam_break_state(const std::string& path, const DamBreakState& state);

/// Reads a file written by write_dam_break_state(). Throws sphns::InvalidInput naming the path
/// when it is unreadable or malformed (missing keys, n_moving larger than the particle count).
[[nodiscard]] DamBreakState read_dam_break_state(const std::string& path);

/// The state at `end_time`: read from `path` when that file exists (it must hold the same
/// end_time, else InvalidInput), otherwise simulated, written to `path` and returned.
[[nodiscard]] DamBreakState cached_dam_break_state(const std::string& path, double end_time,
                                                   std::ostream& log);

}  // namespace sphns_bench
