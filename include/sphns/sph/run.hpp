#pragma once
/// \file
/// `sphns run`: the configured case from the initial state to the end time, with every output.

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>

#include "sphns/sph/run_config.hpp"

namespace sphns {

/// The solver for `config`'s case, ready to step: the dam break of make_dam_break at rest in
/// hydrostatic balance (free surface d0/2 above the top particle row), the domain of lost
/// particles (the boundary's bounding box grown by rc, and by the wall or column height
/// upwards), the search of [search]. Used by run_simulation and by the sensitivity study, which
/// drives the steps itself. Does not set the thread count (see `threads`).
template <int Dim>
[[nodiscard]] std::unique_ptr<Solver<Dim, double>> make_case_solver(const RunConfig& config);

/// Creates output.directory and writes config.toml (the effective configuration) into it.
/// Throws InvalidInput naming the directory when it cannot be created or written.
void prepare_output_directory(const RunConfig& config);

/// What a run did (also written to summary.json).
struct RunReport {
  bool completed = false;  ///< false: the run stopped early (SimulationDiverged).
  std::string message;     ///< Why it stopped early; empty when completed.
  std::uint64_t steps = 0;
  double simulated_time = 0;
  double tau_s = 0;    ///< Seconds in the neighbour search (Solver timers).
  double tau_tot = 0;  ///< Seconds in Solver::step().
  double wall_seconds = 0;
  std::size_t fluid = 0, boundary = 0, lost = 0;
};

/// Runs `config` (validated again first): builds the dam break, integrates to time.end and
/// writes into output.directory: config.toml (the effective configuration), series.csv (one row
/// per output interval, flushed as it goes), particles_NNNNN.vtp and particles.pvd (if
/// output.vtk), summary.json and, with output.checkpoint, checkpoint.bin. Progress and warnings
/// go to `log`: a bar redrawn in place when `terminal`, plain periodic lines otherwise, per
/// output.progress.
///
/// A run that blows up writes its last snapshot, series row and summary (status "diverged")
/// and then throws SimulationDiverged with the reason. Throws InvalidParameter / InvalidInput
/// for bad parameters or unwritable outputs before the first step.
RunReport run_simulation(const RunConfig& config, std::ostream& log, bool terminal);

}  // namespace sphns
