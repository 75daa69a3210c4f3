#pragma once
/// \file
/// Work counters that every search method keeps.

#include <cstddef>
#include <cstdint>

namespace sphns {

/// Counters accumulated since construction (or NeighbourSearch::reset_counters()), except the
/// gauges `filled_cells` and `bytes`, which describe the current state.
struct SearchStats {
  std::uint64_t searches = 0;              ///< Calls to find_neighbours().
  std::uint64_t distance_evaluations = 0;  ///< Squared distances computed.
  std::uint64_t axis_tests = 0;            ///< Fig. 7 pre-filter tests (cell-verlet).
  std::uint64_t full_rebuilds = 0;         ///< Rebuilds of every list / of the whole grid.
  std::uint64_t refreshed_particles = 0;   ///< Verlet lists refreshed, counted per particle.
  std::uint64_t cell_migrations = 0;       ///< Particles moved to another cell by an update.
  std::uint64_t grid_rebuilds = 0;         ///< Grid re-laid because particles left its box.
  std::size_t filled_cells = 0;            ///< Cells holding at least one particle (NuHeCels).
  std::size_t grid_cells = 0;              ///< Cells of the grid (NCell).
  std::size_t bytes = 0;                   ///< Memory held by the method's data structures.
};

}  // namespace sphns
