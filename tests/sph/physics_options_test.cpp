// Tests of the physics options beyond the paper: the density diffusion of Molteni &
// Colagrossi (2009) and Fourtakas et al. (2019), and the laminar viscosity of Morris et al.
// (1997) / Lo & Shao (2002). The terms are read through Solver::rates() on states at rest (so
// that the continuity term is exactly zero and drho/dt is the diffusion alone) or on interior
// patches of a fluid lattice without walls (so that every kernel support is full).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "solver_cases.hpp"
#include "sphns/core/error.hpp"
#include "sphns/run/run.hpp"
#include "sphns/run/run_config.hpp"
#include "sphns/sph/diagnostics.hpp"
#include "sphns/sph/solver.hpp"

namespace {

using sphns::DensityDiffusion;
using sphns::RunConfig;
using sphns::SphParams;
using sphns::ViscosityModel;
using sphns::test::run_steps;
using Solver2 = sphns::test::Solver2;
using Rates = Solver2::Rates;

// The still tank of solver_cases.hpp with the diffusion `diffusion`.
RunConfig still_tank(DensityDiffusion diffusion) {
  RunConfig c = sphns::test::still_tank();
  c.sph.density_diffusion = diffusion;
  c.validate();
  return c;
}

// A square lattice of n x n fluid particles of spacing d0 = 0.01 m, no walls, no gravity:
// particles at least `margin` spacings from the edge have a full kernel support.
struct Patch {
  static constexpr int n = 24;
  static constexpr double d0 = 0.01;
  static constexpr int margin = 4;  // > 2h / d0 = 2.6
  SphParams sph;

  Patch() {
    sph.smoothing_length = 1.3 * d0;
    sph.density = 1000;
    sph.particle_mass = 1000 * d0 * d0;
    sph.gravity = 0;
    sph.sound_speed = 10;
    sph.viscosity = 0;  // rates(artificial, alpha 0) = the pressure part alone
    sph.xsph = 0;
    sph.repulsion_radius = d0;  // no walls: unused, but within 2h
  }
  static double x(int i) { return (i + 0.5) * d0; }
  static bool interior(int i, int j) {
    return i >= margin && j >= margin && i < n - margin && j < n - margin;
  }
  // Particle index of lattice site (i, j) (row-major: j = row along y).
  static std::size_t at(int i, int j) { return static_cast<std::size_t>(j * n + i); }

  // Particles at rest with density rho0 and the velocity u_x = ux(y).
  template <class Ux>
  sphns::ParticleSet<2, double> particles(Ux ux) const {
    sphns::ParticleSet<2, double> p;
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        p.position[0].push_back(x(i));
        p.position[1].push_back(x(j));
        p.velocity[0].push_back(ux(x(j)));
        p.velocity[1].push_back(0);
        p.density.push_back(sph.density);
        p.pressure.push_back(0);
      }
    }
    p.n_fluid = p.density.size();
    return p;
  }

  Rates rates(sphns::ParticleSet<2, double> p, const SphParams& params) const {
    sphns::SearchParams<2, double> search;
    search.method = sphns::Method::cell_list;
    sphns::SolverDomain<2, double> domain;
    domain.box.lower = {-1, -1};
    domain.box.upper = {2, 2};
    Solver2 solver(std::move(p), params, sphns::TimeParams{}, search, domain);
    return solver.rates();
  }
};

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (const double x : v)
    m = std::max(m, std::abs(x));
  return m;
}

// Random densities rho0 (1 + 0.01 u), u uniform in [-1, 1], with a fixed seed.
void randomise_density(sphns::ParticleSet<2, double>& p, double rho0, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double& rho : p.density)
    rho = rho0 * (1 + 0.01 * u(rng));
}

// sum_i V_i drho_i / sum_i |V_i drho_i| with V_i = m / rho_i: 0 for an antisymmetric term.
double relative_volume_sum(const sphns::ParticleSet<2, double>& p, const std::vector<double>& d) {
  double sum = 0, abs_sum = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    sum += d[i] / p.density[i];
    abs_sum += std::abs(d[i] / p.density[i]);
  }
  return std::abs(sum) / abs_sum;
}

// ----- density diffusion ------------------------------------------------------------------

TEST(DensityDiffusion, IsExactlyZeroOnAUniformDensityField) {
  for (const DensityDiffusion d : {DensityDiffusion::molteni, DensityDiffusion::fourtakas}) {
    SCOPED_TRACE(std::string(to_string(d)));
    const RunConfig c = still_tank(d);
    auto solver = sphns::make_case_solver<2>(c);
    auto p = solver->particles();
    for (std::size_t i = 0; i < p.n_fluid; ++i)
      p.density[i] = c.sph.density;
    // Fourtakas' term vanishes on a uniform field only without gravity: with it, a uniform
    // field is not at hydrostatic rest and the correction must act.
    SphParams params = solver->sph_params();
    if (d == DensityDiffusion::fourtakas)
      params.gravity = 0;
    Solver2 uniform(p, params, solver->time_params(), c.search_params<2>(),
                    {sphns::Box<2, double>{{-1, -1}, {2, 2}}, 0.05});
    const Rates r = uniform.rates();
    EXPECT_EQ(max_abs(r.density_rate), 0.0);
  }
}

TEST(DensityDiffusion, FourtakasVanishesAtHydrostaticRestWhereMolteniDoesNot) {
  // At rest the continuity term is exactly zero: drho/dt is the diffusion term alone.
  double max_rate[3] = {};
  for (const DensityDiffusion d :
       {DensityDiffusion::none, DensityDiffusion::molteni, DensityDiffusion::fourtakas}) {
    auto solver = sphns::make_case_solver<2>(still_tank(d));
    max_rate[static_cast<int>(d)] = max_abs(solver->rates().density_rate);
  }
  const double none = max_rate[0], molteni = max_rate[1], fourtakas = max_rate[2];
  RecordProperty("molteni_max_drho_dt", std::to_string(molteni));
  RecordProperty("fourtakas_max_drho_dt", std::to_string(fourtakas));
  EXPECT_EQ(none, 0.0);
  // Molteni's term is not zero where the kernel is truncated: at the free surface and above the
  // floor (the walls carry no density), ~50 kg/m^3/s in the floor row of this tank, i.e. the
  // row would lose its hydrostatic excess of 9.5 kg/m^3 within 0.2 s.
  EXPECT_GT(molteni, 20.0);
  // Fourtakas' rho^H_ji is exact at the free surface and off by (6/7) a_i of the pair's
  // difference at depth (a = 7 g depth / c0^2 = 0.07 at the floor of this tank, c0 =
  // 10 sqrt(g H)): what is left is that fraction of Molteni's term.
  EXPECT_LT(fourtakas, 0.1 * molteni);
}

TEST(DensityDiffusion, IsAntisymmetricSoThatTheVolumeWeightedSumVanishes) {
  const Patch patch;
  auto p = patch.particles([](double) { return 0.0; });
  randomise_density(p, patch.sph.density, 7);
  for (const bool gravity : {false, true}) {
    for (const DensityDiffusion d : {DensityDiffusion::molteni, DensityDiffusion::fourtakas}) {
      SCOPED_TRACE(std::string(to_string(d)) + (gravity ? " with gravity" : " without gravity"));
      SphParams s = patch.sph;
      s.density_diffusion = d;
      s.gravity = gravity ? 9.81 : 0;
      const Rates r = patch.rates(p, s);
      ASSERT_GT(max_abs(r.density_rate), 0.0);
      // sum_i V_i D_i = 0 pair by pair: V_i V_j (rho_j - rho_i) F is antisymmetric. Fourtakas'
      // rho^H_ji is odd in z_ij only to first order, rho^H(x) + rho^H(-x) = -(6/49) rho0 x^2
      // (x = rho0 g z_ij / B <= 14 g h / c0^2 = 0.018 here), so with gravity its sum is
      // small, not zero (measured 4.3e-4 of sum_i |V_i D_i|).
      const double tolerance = (d == DensityDiffusion::fourtakas && gravity) ? 1e-3 : 1e-13;
      const double relative = relative_volume_sum(p, r.density_rate);
      EXPECT_LT(relative, tolerance);
      RecordProperty(std::string(to_string(d)) + (gravity ? "_g" : "") + "_relative_sum",
                     std::to_string(relative));
    }
  }
}

TEST(DensityDiffusion, StillTankStaysStillAndSmoothsTheDensity) {
  double min_density[3] = {};
  for (const DensityDiffusion d :
       {DensityDiffusion::none, DensityDiffusion::molteni, DensityDiffusion::fourtakas}) {
    SCOPED_TRACE(std::string(to_string(d)));
    const RunConfig c = still_tank(d);
    auto solver = sphns::make_case_solver<2>(c);
    const std::size_t n0 = solver->particles().n_fluid;
    // 1 s, as StillTank.StaysStillWithHydrostaticPressure (solver_test.cpp): the wall rows
    // first sink onto the repulsive layer, and the transient (~0.6 sqrt(g H) at 0.1 s, the
    // same with or without diffusion) decays.
    run_steps(*solver, 5000);
    const auto& p = solver->particles();
    const double m = solver->sph_params().particle_mass;
    const auto flow = sphns::measure_flow(p, m, c.sph.density, c.geometry.spacing);
    const double v_ref = std::sqrt(c.sph.gravity * c.geometry.column_height);
    const double v_rms = std::sqrt(2 * flow.kinetic_energy / (m * double(p.n_fluid)));
    EXPECT_LT(v_rms, 0.01 * v_ref);
    // The largest speed still fluctuates with the transient's remains (0.016 to 0.07 v_ref
    // at 1 s for the three options).
    EXPECT_LT(flow.max_speed, 0.1 * v_ref);
    EXPECT_EQ(p.n_fluid, n0);
    EXPECT_EQ(solver->lost_particles(), 0u);
    double lowest = 2 * c.sph.density, highest = 0;
    for (std::size_t i = 0; i < p.n_fluid; ++i) {
      lowest = std::min(lowest, p.density[i]);
      highest = std::max(highest, p.density[i]);
    }
    // Stable: the densities stay within the hydrostatic range plus the squeeze of the wall
    // rows (+3%, the repulsive walls' artefact, docs/physics.md).
    EXPECT_LT(highest, 1.04 * c.sph.density);
    min_density[static_cast<int>(d)] = lowest;
    const std::string name(to_string(d));
    RecordProperty(name + "_v_rms_over_sqrt_gH", std::to_string(v_rms / v_ref));
    RecordProperty(name + "_min_density", std::to_string(lowest));
  }
  // Without diffusion the free surface's density falls below rho0 (0.6% at 1 s: negative
  // pressures, the noise delta-SPH is for); with either diffusion it stays at rho0 (+0.03%).
  EXPECT_LT(min_density[0], 0.998 * 1000);
  EXPECT_GT(min_density[1], 0.9995 * 1000);
  EXPECT_GT(min_density[2], 0.9995 * 1000);
}

// ----- laminar viscosity ------------------------------------------------------------------

// The viscous acceleration alone: rates with the laminar term minus the rates without any
// viscous term (artificial with alpha = 0), whose pressure parts are computed identically.
std::array<std::vector<double>, 2> viscous_acceleration(const Patch& patch,
                                                        const sphns::ParticleSet<2, double>& p,
                                                        double nu) {
  SphParams laminar = patch.sph;
  laminar.viscosity_model = ViscosityModel::laminar;
  laminar.kinematic_viscosity = nu;
  const Rates with = patch.rates(p, laminar);
  const Rates without = patch.rates(p, patch.sph);
  std::array<std::vector<double>, 2> a;
  for (int k = 0; k < 2; ++k) {
    a[k].resize(p.n_fluid);
    for (std::size_t i = 0; i < p.n_fluid; ++i)
      a[k][i] = with.acceleration[k][i] - without.acceleration[k][i];
  }
  return a;
}

TEST(LaminarViscosity, ConservesMomentumPairByPair) {
  const Patch patch;
  auto p = patch.particles([](double) { return 0.0; });
  // Random velocities and densities: a factor 1/rho_i instead of 4/(rho_i + rho_j) would break
  // the pair symmetry. A low c0 keeps the pressure of the random densities small.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 2; ++k) {
    for (double& v : p.velocity[k])
      v = u(rng);
  }
  randomise_density(p, patch.sph.density, 13);
  Patch low_c = patch;
  low_c.sph.sound_speed = 1e-3;
  const auto a = viscous_acceleration(low_c, p, 1e-3);
  for (int k = 0; k < 2; ++k) {
    double sum = 0, abs_sum = 0;
    for (const double ai : a[k]) {
      sum += patch.sph.particle_mass * ai;
      abs_sum += patch.sph.particle_mass * std::abs(ai);
    }
    ASSERT_GT(abs_sum, 0.0);
    EXPECT_LT(std::abs(sum) / abs_sum, 1e-12) << "axis " << k;
  }
}

TEST(LaminarViscosity, ApproximatesNuLaplacianOfAQuadraticField) {
  // u_x = y^2 / L: nu Laplacian(u_x) = 2 nu / L everywhere, u_y = 0.
  const Patch patch;
  const double nu = 1e-3, length = 0.1;
  const auto p = patch.particles([&](double y) { return y * y / length; });
  const auto a = viscous_acceleration(patch, p, nu);
  const double exact = 2 * nu / length;
  double worst = 0;
  for (int j = 0; j < Patch::n; ++j) {
    for (int i = 0; i < Patch::n; ++i) {
      if (!Patch::interior(i, j))
        continue;
      worst = std::max(worst, std::abs(a[0][Patch::at(i, j)] / exact - 1));
      EXPECT_NEAR(a[1][Patch::at(i, j)], 0.0, 1e-9 * exact);
    }
  }
  RecordProperty("worst_relative_error", std::to_string(worst));
  // Measured: 1.6e-4 (cubic spline, h = 1.3 d0, eta^2 = 0.01 h^2). A form that is not a
  // Laplacian (e.g. without the factor 4, or 1 / rho_i for 2 / (rho_i + rho_j) at rho0) is off
  // by far more than the 0.1% allowed.
  EXPECT_LT(worst, 1e-3);
}

TEST(LaminarViscosity, AShearWaveDecaysAtTheAnalyticRate) {
  // u_x = U sin(2 pi y / L) decays as exp(-nu k^2 t), k = 2 pi / L: at t = 0 every interior
  // particle's rate is du_x/dt = -nu k^2 u_x (a periodic run would show the decay itself; the
  // solver has no periodic domain, so this checks the rate of the interior at t = 0).
  const Patch patch;
  const double nu = 1e-3, length = Patch::n * Patch::d0, speed = 0.1;
  const double k = 2 * std::numbers::pi / length;
  const auto p = patch.particles([&](double y) { return speed * std::sin(k * y); });
  const auto a = viscous_acceleration(patch, p, nu);
  double worst = 0;
  for (int j = 0; j < Patch::n; ++j) {
    for (int i = 0; i < Patch::n; ++i) {
      const std::size_t s = Patch::at(i, j);
      if (!Patch::interior(i, j) || std::abs(p.velocity[0][s]) < 0.3 * speed)
        continue;  // near the nodes the relative rate is ill-conditioned
      const double rate = -a[0][s] / (p.velocity[0][s] * nu * k * k);
      worst = std::max(worst, std::abs(rate - 1));
    }
  }
  RecordProperty("worst_relative_rate_error", std::to_string(worst));
  // Measured: 0.96% at k h = 0.34 (the discretisation error of the kernel sum, O((k h)^2)).
  EXPECT_LT(worst, 0.02);
}

TEST(LaminarViscosity, ReplacesTheArtificialViscosity) {
  // An approaching pair: with `laminar` the result does not depend on alpha any more.
  const Patch patch;
  const auto p = patch.particles([](double y) { return y < 0.12 ? 0.5 : -0.5; });
  SphParams laminar = patch.sph;
  laminar.viscosity_model = ViscosityModel::laminar;
  SphParams laminar_alpha = laminar;
  laminar_alpha.viscosity = 1.0;
  const Rates a = patch.rates(p, laminar);
  const Rates b = patch.rates(p, laminar_alpha);
  EXPECT_EQ(a.acceleration[0], b.acceleration[0]);
  EXPECT_EQ(a.acceleration[1], b.acceleration[1]);
}

// ----- configuration ----------------------------------------------------------------------

TEST(PhysicsOptions, DefaultsAreThePapersScheme) {
  const RunConfig c;
  const SphParams s = c.sph_params();
  EXPECT_EQ(s.density_diffusion, DensityDiffusion::none);
  EXPECT_EQ(s.viscosity_model, ViscosityModel::artificial);
  EXPECT_EQ(s.delta, 0.1);
  EXPECT_EQ(s.kinematic_viscosity, 1e-6);
}

TEST(PhysicsOptions, KeysReachTheSolverParameters) {
  const std::vector<std::string> set = {"sph.density_diffusion=fourtakas", "sph.delta=0.05",
                                        "sph.viscosity_model=laminar",
                                        "sph.kinematic_viscosity=0.01", "output.vtk=false"};
  const RunConfig c = sphns::load_run_config(std::nullopt, set);
  const SphParams s = c.sph_params();
  EXPECT_EQ(s.density_diffusion, DensityDiffusion::fourtakas);
  EXPECT_EQ(s.delta, 0.05);
  EXPECT_EQ(s.viscosity_model, ViscosityModel::laminar);
  EXPECT_EQ(s.kinematic_viscosity, 0.01);
  EXPECT_EQ(sphns::config_value(c, "sph.density_diffusion"), "\"fourtakas\"");
}

TEST(PhysicsOptions, BadValuesNameTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"sph.density_diffusion=delta",
       "sph.density_diffusion: must be one of none, molteni, "
       "fourtakas"},
      {"sph.delta=1.5", "sph.delta"},
      {"sph.viscosity_model=sps", "sph.viscosity_model: must be one of artificial, laminar"},
      {"sph.kinematic_viscosity=0", "sph.kinematic_viscosity"}};
  for (const auto& [setting, message] : cases) {
    SCOPED_TRACE(setting);
    try {
      (void)sphns::load_run_config(std::nullopt, std::vector<std::string>{setting});
      ADD_FAILURE() << "accepted";
    } catch (const sphns::InvalidParameter& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  SphParams s;
  s.kinematic_viscosity = -1;
  EXPECT_THROW(s.validate(), sphns::InvalidParameter);
  s = SphParams{};
  s.delta = std::nan("");
  EXPECT_THROW(s.validate(), sphns::InvalidParameter);
  // Fourtakas' rho^H is a series in x = rho0 g z / B, |x| <= 0.25 over the support:
  // c0^2 >= 56 g h.
  s = SphParams{};
  s.density_diffusion = DensityDiffusion::fourtakas;
  s.sound_speed = std::sqrt(56 * s.gravity * s.smoothing_length) * 0.99;
  EXPECT_THROW(s.validate(), sphns::InvalidParameter);
  s.sound_speed = std::sqrt(56 * s.gravity * s.smoothing_length) * 1.01;
  EXPECT_NO_THROW(s.validate());
}

}  // namespace
