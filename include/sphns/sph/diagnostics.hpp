#pragma once
/// \file
/// Flow measures of a run: the columns of series.csv (every case) and of probes.csv (the
/// validation cases' errors against their analytic solutions, wall pressure sensors).

#include <array>
#include <concepts>
#include <cstddef>
#include <string>
#include <vector>

#include "sphns/cases/periodic_flows.hpp"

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

/// The Taylor-Green vortex against its exact solution at time t.
struct TaylorGreenErrors {
  double max_speed = 0;        ///< max_i |v_i| [m/s].
  double exact_max_speed = 0;  ///< U exp(-8 pi^2 nu t / L^2).
  /// sum_i |v_i - v(x_i, t)| / sum_i |v(x_i, t)| over the fluid, the exact field at each
  /// particle's position (sums in index order).
  double l1_velocity_error = 0;
};
template <std::floating_point Real>
[[nodiscard]] TaylorGreenErrors measure_taylor_green(const ParticleSet<2, Real>& particles,
                                                     const TaylorGreenFlow& flow, double time);

/// The Poiseuille flow against the start-up solution at time t.
struct PoiseuilleErrors {
  double max_velocity = 0;        ///< max_i u_i (along x) [m/s].
  double exact_max_velocity = 0;  ///< u(L / 2, t).
  /// sqrt(sum_i ((u_i - u(y_i, t))^2 + v_i^2) / sum_i u(y_i, t)^2): relative L2 over the fluid
  /// (0 at t = 0, where the exact field is 0).
  double l2_error = 0;
};
template <std::floating_point Real>
[[nodiscard]] PoiseuilleErrors measure_poiseuille(const ParticleSet<2, Real>& particles,
                                                  const PoiseuilleFlow& flow, double time);

/// Wall pressure sensors read from dummy wall particles: each sensor is the mean pressure of
/// the wall particles within `radius` of its point (strictly), like a pressure transducer's
/// face averaging over its patch. The particles are chosen once, from the boundary block's
/// positions (the walls never move; a lost fluid particle shifts the block but keeps its
/// order, so indices are kept relative to n_fluid).
template <int Dim, std::floating_point Real>
class WallPressureSensors {
 public:
  struct Sensor {
    std::string name;
    std::array<double, Dim> position{};
  };
  /// Throws InvalidParameter naming a sensor with no wall particle within `radius`.
  WallPressureSensors(const ParticleSet<Dim, Real>& particles, std::vector<Sensor> sensors,
                      double radius);
  [[nodiscard]] const std::vector<Sensor>& sensors() const noexcept { return sensors_; }
  /// The mean pressure [Pa] of each sensor's wall particles, in sensor order.
  [[nodiscard]] std::vector<double> read(const ParticleSet<Dim, Real>& particles) const;

 private:
  std::vector<Sensor> sensors_;
  std::vector<std::vector<std::size_t>> members_;  // boundary-relative indices per sensor
};

}  // namespace sphns
