#pragma once
/// \file
/// Physical and numerical parameters of the weakly compressible SPH solver (docs/physics.md).
///
/// Everything here is in SI units and in physical quantities (h in metres, c0 in m/s, D in
/// m^2/s^2): the solver does not know about the dam-break case. The run configuration
/// (run/run_config.hpp) derives these from the case: h = h_factor d0, c0 = factor sqrt(g H),
/// D = 5 g H, r0 = d0.

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "sphns/search/spatial_order.hpp"
#include "sphns/sph/kernel.hpp"

namespace sphns {

/// The density diffusion (delta-SPH) term added to the continuity equation
/// (`sph.density_diffusion`; equations and sources: docs/physics.md, "Density diffusion").
enum class DensityDiffusion {
  none,       ///< The paper's scheme: plain continuity (default).
  molteni,    ///< Molteni & Colagrossi (2009): diffuses rho_j - rho_i.
  fourtakas,  ///< Fourtakas et al. (2019): diffuses the dynamic part, rho_j - rho_i - rho^H_ji.
};
/// "none" / "molteni" / "fourtakas".
[[nodiscard]] constexpr std::string_view to_string(DensityDiffusion d) noexcept {
  return d == DensityDiffusion::none      ? "none"
         : d == DensityDiffusion::molteni ? "molteni"
                                          : "fourtakas";
}

/// The viscous term of the momentum equation (`sph.viscosity_model`).
enum class ViscosityModel {
  artificial,  ///< Monaghan's (1992) artificial viscosity, alpha = viscosity (default).
  laminar,     ///< Morris et al. (1997) in the form of Lo & Shao (2002), nu = kinematic_viscosity.
};
/// "artificial" / "laminar".
[[nodiscard]] constexpr std::string_view to_string(ViscosityModel v) noexcept {
  return v == ViscosityModel::artificial ? "artificial" : "laminar";
}

/// How the fixed wall particles act on the fluid (`sph.boundary`; docs/physics.md, "Walls").
enum class BoundaryModel {
  /// The paper's walls: Monaghan's (1994) Lennard-Jones repulsion from staggered boundary
  /// particles, free-slip, no wall pressure (default).
  repulsive,
  /// Dummy particles of Adami, Hu & Adams (2012): full SPH neighbours whose pressure and
  /// velocity are extrapolated from the fluid at every evaluation, on a lattice of as many
  /// layers as the kernel support needs.
  dummy,
};
/// "repulsive" / "dummy".
[[nodiscard]] constexpr std::string_view to_string(BoundaryModel b) noexcept {
  return b == BoundaryModel::repulsive ? "repulsive" : "dummy";
}

/// The tangential condition of dummy walls (`sph.wall`).
enum class WallCondition {
  free_slip,  ///< No viscous force between fluid and wall (default).
  no_slip,    ///< The viscous term sees the wall velocity v_w = -v~_w (Adami et al. 2012).
};
/// "free-slip" / "no-slip".
[[nodiscard]] constexpr std::string_view to_string(WallCondition w) noexcept {
  return w == WallCondition::free_slip ? "free-slip" : "no-slip";
}

/// Parameters of the WCSPH equations and of the time integration.
struct SphParams {
  KernelKind kernel = KernelKind::cubic_spline;
  double smoothing_length = 0.052;  ///< h [m]; the support radius is 2h.
  double particle_mass = 1.6;       ///< m [kg per particle in 3D, kg/m per particle in 2D].
  double density = 1000;            ///< rho0 [kg/m^3] of the Tait equation.
  double gravity = 9.81;            ///< g [m/s^2], acting along -(last axis).
  /// A body acceleration [m/s^2] added to gravity, per axis (only the first Dim components are
  /// used): the pressure gradient that drives a periodic channel flow (Poiseuille).
  std::array<double, 3> body_acceleration{};
  /// The wall particles' model; the repulsion_* fields below belong to `repulsive` only.
  BoundaryModel boundary = BoundaryModel::repulsive;
  /// The tangential condition of dummy walls (ignored by the repulsive ones, always free-slip).
  WallCondition wall = WallCondition::free_slip;
  /// c0 [m/s]: the Tait equation p = B((rho/rho0)^7 - 1) with B = c0^2 rho0 / 7 (Monaghan 1994;
  /// Batchelor 1967 for the exponent 7).
  double sound_speed = 82.8;
  /// p_b [Pa] added to the Tait pressure, p = B((rho/rho0)^7 - 1) + p_b: a background pressure
  /// that keeps p > 0 in flows without a free surface (the Taylor-Green vortex's negative
  /// pressures are otherwise tensile-unstable: Swegle et al. 1995; Morris et al. 1997 use one
  /// for their periodic flows). 0 (the paper's) wherever the fluid has a free surface.
  double background_pressure = 0;
  /// alpha of Monaghan's artificial viscosity (Monaghan 1992, Eq. 4.1 with beta = 0).
  double viscosity = 0.1;
  /// eta^2 / h^2 in mu_ij = h v_ij.r_ij / (r_ij^2 + eta^2): 0.01 (Monaghan 1992).
  double eta2_factor = 0.01;
  /// The viscous term. `laminar` replaces the artificial viscosity (viscosity is then
  /// unused), as DualSPHysics' "laminar" option does: the physical term alone, so that flows
  /// with an analytic solution (Poiseuille, Taylor-Green) see exactly the viscosity nu.
  ViscosityModel viscosity_model = ViscosityModel::artificial;
  /// nu [m^2/s] of the laminar viscosity (water at 20 C: 1e-6). Used only with `laminar`.
  double kinematic_viscosity = 1e-6;
  /// The density diffusion term of the continuity equation (none: the paper's scheme).
  DensityDiffusion density_diffusion = DensityDiffusion::none;
  /// delta of the density diffusion, D_i = delta h c0 sum_j psi_ij . grad_i W_ij V_j
  /// (Molteni & Colagrossi 2009 and DualSPHysics recommend 0.1). Used unless `none`.
  double delta = 0.1;
  /// A of the particle shifting (Lind et al. 2012, velocity scale of Xu et al. 2009): after
  /// each step r_i -= A h U dt grad C_i, U the largest fluid speed, off where
  /// div r < Dim - 1/2 (a free surface). It keeps the particles evenly spread where the flow
  /// strains them (the Taylor-Green vortex's stagnation points). 0: off (the paper's).
  double shifting = 0;
  /// epsilon of XSPH (Monaghan 1989): particles move with v + epsilon * smoothed velocity
  /// difference. 0 disables it.
  double xsph = 0.5;
  /// Apply the Shepard density filter (zeroth-order reinitialisation, e.g. Colagrossi & Landrini
  /// 2003) every this many steps; 0 disables it.
  int shepard_every = 0;
  /// The boundary repulsion of Monaghan (1994), Lennard-Jones form: a boundary particle at
  /// distance r < r0 pushes a fluid particle with acceleration
  ///   f = D [(r0/r)^p1 - (r0/r)^p2] (r_i - r_b) / r^2.
  double repulsion_strength = 343;  ///< D [m^2/s^2]; Monaghan's choice is 5 g H.
  double repulsion_radius = 0.04;   ///< r0 [m]; the initial spacing d0.
  int repulsion_p1 = 12;            ///< p1 (Monaghan 1994: 12).
  int repulsion_p2 = 4;             ///< p2 (Monaghan 1994: 4).
  /// Sort every neighbour row ascending after the search, so that every sum is taken in the same
  /// order whatever the search method, its history or a restart: all exact methods then give
  /// bit-identical trajectories and a restored run continues bit for bit.
  bool sort_neighbours = true;
  /// Reorder the particles along a curve of cells of side 2h every this many steps (0 = never;
  /// beyond the paper): one permutation over every field, so that neighbours sit
  /// close in memory. The fluid is reordered on the schedule, the fixed boundary once at the
  /// start. Outputs stay in the input numbering (Solver::particles_in_input_order()). The
  /// permutation depends only on the positions, so results are still the same for every exact
  /// search method and thread count. Off by default: on the paper's dam break, whose input is
  /// a lattice in column order, both curves made the steps slower (docs/performance.md).
  int reorder_every = 0;
  /// The curve of the reordering (cells of side 2h).
  SpatialCurve reorder_curve = SpatialCurve::cell_rows;
  /// With a search that keeps Verlet lists (verlet-list, cell-verlet, sorted-verlet), let the
  /// pair loops read the potential lists (within rv) and skip the pairs at >= 2h themselves, as
  /// GROMACS does with its buffered pair lists, instead of having the search filter them to 2h
  /// every call: the filter pass is saved and rows are re-sorted only when the lists change.
  /// The pairs summed and their order are exactly those of the filtered lists, so results are
  /// bit-identical. Ignored for methods without Verlet lists.
  bool buffered_lists = true;
  /// Evaluate the rates with the SIMD pair loop (src/sph/pair_loop_simd.cpp: Highway, the best
  /// target the CPU runs): one lane per fluid particle, each walking its own row with the plain
  /// loop's operations in its order, so the rates are bit-identical to the plain loop's on every
  /// target (tested), for the paper's scheme and for every option (dummy walls, laminar
  /// viscosity, density diffusion, shifting, periodic axes, body force). false runs the plain
  /// loops, the references.
  bool simd_pair_loop = true;
  /// OpenMP threads of the solver's loops, passed to each loop's num_threads clause (0: OpenMP's
  /// default, omp_get_max_threads()); the search has its own SearchParams::threads. The solver
  /// never changes the process-wide thread count. Results do not depend on it: every loop writes
  /// per-particle values, and the one reduction (the variable step's minimum) is exact.
  int threads = 0;
  /// Throws InvalidParameter naming the field (prefixed by `prefix`, e.g. "sph.") that is wrong.
  void validate(const std::string& prefix = "sph.") const;
};

/// Time integration: Monaghan's (1989) predictor-corrector with a fixed or variable step.
struct TimeParams {
  double step = 1e-4;     ///< The fixed step [s] (the paper's 1e-4 s).
  double end = 1.5;       ///< Simulated end time [s] (15,000 paper steps).
  bool variable = false;  ///< Use the Monaghan & Kos (1999) CFL-type step instead of `step`.
  double cfl = 0.3;       ///< The Courant factor of the variable step (Monaghan & Kos: 0.3).
  /// Upper limit [s] of the variable step; 0 means none.
  double max_step = 0;
  void validate(const std::string& prefix = "time.") const;
};

}  // namespace sphns
