#pragma once
/// \file
/// Flow measures of a dam-break run (the columns of series.csv).

#include <concepts>
#include <cstddef>

#include "sphns/sph/solver.hpp"

namespace sphns {

/// What series.csv records at each output time.
struct FlowDiagnostics {
  std::size_t fluid = 0;  ///< Fluid particles still in the computation.
  /// Surge front: the largest x of a fluid particle, measured from the inner face of the
  /// upstream wall (x = 0 in make_dam_break), in metres. 0 when no fluid is left.
  double front = 0;
  /// Residual column height: the highest fluid particle within 2 d0 of the upstream wall
  /// (x < 2 d0), measured from the floor face; 0 when none is there.
  double residual_height = 0;
  double kinetic_energy = 0;     ///< sum m |v|^2 / 2 [J, or J/m in 2D].
  double max_speed = 0;          ///< max |v| [m/s].
  double max_density_error = 0;  ///< max |rho / rho0 - 1|.
};

/// Measures the fluid block of `particles` (sums taken serially, in index order).
template <int Dim, std::floating_point Real>
[[nodiscard]] FlowDiagnostics measure_flow(const ParticleSet<Dim, Real>& particles,
                                           double particle_mass, double reference_density,
                                           double spacing);

}  // namespace sphns
