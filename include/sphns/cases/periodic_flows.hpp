#pragma once
/// \file
/// Flows with analytic solutions on periodic domains, for validating the solver's viscous term
/// (docs/validation.md): the Taylor-Green vortex and the Poiseuille flow between two plates.
/// Both are 2D, on a square of side L filled with a lattice of spacing d0 = L / n.

#include <array>
#include <concepts>

#include "sphns/cases/point_cloud.hpp"

namespace sphns {

/// A square periodic cell of side `length` filled with n x n particles at ((i + 1/2) d0,
/// (j + 1/2) d0), d0 = `spacing`, n = length / spacing (which must be a whole number).
struct PeriodicCellGeometry {
  double length = 1.0;    ///< L [m]: the box side (Taylor-Green) or the plate gap (Poiseuille).
  double spacing = 0.01;  ///< d0 [m].
  int wall_layers = 3;    ///< Poiseuille: layers of dummy wall particles beyond each plate.
  /// Throws InvalidParameter: non-positive or non-finite values, L / d0 not a whole number
  /// (to 1e-6), fewer than 6 particles across (the search needs rc = 2.6 d0 < L / 2), layers
  /// outside [1, 8].
  void validate() const;
  /// n = L / d0.
  [[nodiscard]] long particles_per_side() const;
};

/// The Taylor-Green vortex box: n x n fluid particles, no boundary particles. Periodic on both
/// axes over [0, L)^2.
template <std::floating_point Real>
[[nodiscard]] PointCloud<2, Real> make_taylor_green_box(const PeriodicCellGeometry& geometry);

/// The Poiseuille channel: n x n fluid particles between plates at y = 0 and y = L, periodic
/// along x over [0, L); then wall_layers rows of boundary particles at y = -(l + 1/2) d0 and
/// L + (l + 1/2) d0 below and above (the lattice continued, as dummy walls want it).
template <std::floating_point Real>
[[nodiscard]] PointCloud<2, Real> make_poiseuille_channel(const PeriodicCellGeometry& geometry);

/// The decaying Taylor-Green vortex of amplitude U in a periodic box of side L, kinematic
/// viscosity nu (Taylor & Green 1937; the 2D form used by Adami et al. 2013):
///   u = -U e^{bt} cos(2 pi x / L) sin(2 pi y / L),  v = U e^{bt} sin(2 pi x / L) cos(2 pi y / L),
///   p = -rho U^2 e^{2bt} (cos(4 pi x / L) + cos(4 pi y / L)) / 4,  b = -8 pi^2 nu / L^2,
/// so that the maximum speed decays as U exp(-8 pi^2 t / Re), Re = U L / nu.
struct TaylorGreenFlow {
  double velocity = 1;                               ///< U [m/s]
  double length = 1;                                 ///< L [m]
  double viscosity = 0.01;                           ///< nu [m^2/s]
  [[nodiscard]] double decay_rate() const noexcept;  ///< -b = 8 pi^2 nu / L^2 [1/s].
  [[nodiscard]] std::array<double, 2> velocity_at(double x, double y, double t) const noexcept;
  /// Pressure over density, p / rho [m^2/s^2].
  [[nodiscard]] double kinematic_pressure_at(double x, double y, double t) const noexcept;
  [[nodiscard]] double max_speed(double t) const noexcept;  ///< U e^{bt}.
};

/// The start-up Poiseuille flow between plates at y = 0 and y = L driven by a body
/// acceleration F along x, from rest (Morris, Fox & Zhu 1997, Eq. 21):
///   u(y, t) = F y (L - y) / (2 nu)
///             - sum_n 4 F L^2 / (nu pi^3 (2n+1)^3) sin(pi y (2n+1) / L) exp(-(2n+1)^2 pi^2 nu t /
///             L^2),
/// steady u_max = F L^2 / (8 nu) at mid-gap.
struct PoiseuilleFlow {
  double acceleration = 1e-4;  ///< F [m/s^2]
  double gap = 1e-3;           ///< L [m]
  double viscosity = 1e-6;     ///< nu [m^2/s]
  /// u(y, t); the series is summed until its terms fall below 1e-15 u_max.
  [[nodiscard]] double velocity_at(double y, double t) const noexcept;
  [[nodiscard]] double max_velocity() const noexcept;  ///< F L^2 / (8 nu), the steady maximum.
};

}  // namespace sphns
