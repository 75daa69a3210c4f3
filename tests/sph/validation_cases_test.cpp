// The validation cases in small, fast versions, each asserting a property that
// fails when the physics is wrong: dummy walls hold a still tank at hydrostatic pressure down to
// the wall, Poiseuille flow reaches its parabola between no-slip dummy walls, the Taylor-Green
// vortex decays at the viscous rate, a periodic box has no seam, shifting leaves a uniform
// flow alone, the dam break's front and its surge at the wall sensors keep to the experiments.
// The full cases and their figures: docs/validation.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sphns/cases/periodic_flows.hpp"
#include "sphns/run/run.hpp"
#include "sphns/run/run_config.hpp"
#include "sphns/sph/diagnostics.hpp"
#include "sphns/sph/solver.hpp"

namespace {

using sphns::RunConfig;
using Solver2 = sphns::Solver<2, double>;

RunConfig config(const std::vector<std::string>& sets,
                 const std::optional<std::filesystem::path>& file = std::nullopt) {
  return sphns::load_run_config(file, sets);
}

void run_to(Solver2& s, double end) {
  while (s.time() < end)
    s.step(end - s.time());
}

// A 0.8 m x 0.4 m tank filled to the brim (d0 = 0.02 m), dummy walls, Fourtakas diffusion.
RunConfig dummy_tank() {
  return config({"case.column_width=0.8", "case.channel_length=0.8", "case.column_height=0.4",
                 "case.wall_height=0.5", "case.spacing=0.02", "time.variable=true",
                 "sph.boundary=dummy", "sph.density_diffusion=fourtakas"});
}

TEST(DummyWalls, StillTankHoldsHydrostaticPressureDownToTheWall) {
  const RunConfig c = dummy_tank();
  auto solver = sphns::make_case_solver<2>(c);
  run_to(*solver, 1.0);
  const auto& p = solver->particles();
  const double H = 0.4, d0 = 0.02, rho_g = 1000 * 9.81;
  // Row means of the fluid pressure against rho0 g (H - y), from the floor row up to the
  // fourth row below the surface (the surface rows' pressure is a few Pa: relative errors
  // there mean nothing).
  for (int row = 0; row < 17; ++row) {
    double sum = 0, exact = 0;
    int count = 0;
    for (std::size_t i = 0; i < p.n_fluid; ++i) {
      const double y = p.position[1][i];
      if (std::floor(y / d0) != row)
        continue;
      sum += p.pressure[i];
      exact += rho_g * (H - y);
      ++count;
    }
    ASSERT_GT(count, 30) << "row " << row;
    EXPECT_NEAR(sum / exact, 1.0, 0.02) << "row " << row;
  }
  // The wall's own pressure (first layer under the floor, at y = -d0 / 2).
  double wall = 0;
  int walls = 0;
  for (std::size_t b = p.n_fluid; b < p.size(); ++b) {
    const double x = p.position[0][b], y = p.position[1][b];
    if (std::abs(y + 0.5 * d0) < 1e-9 && x > 0 && x < 0.8) {
      wall += p.pressure[b];
      ++walls;
    }
  }
  ASSERT_EQ(walls, 40);
  EXPECT_NEAR(wall / walls / (rho_g * (H + 0.5 * d0)), 1.0, 0.02);
  const auto d = sphns::measure_flow(p, solver->sph_params().particle_mass, 1000.0, d0);
  EXPECT_LT(d.max_speed, 0.02 * std::sqrt(9.81 * H));
  EXPECT_EQ(solver->lost_particles(), 0u);
}

TEST(DummyWalls, LayersCoverTheKernelSupport) {
  // h = 1.3 d0: the last layer at 2.5 d0 < 2h = 2.6 d0; h = 2 d0: 4 layers (3.5 d0 < 4 d0).
  RunConfig c = dummy_tank();
  EXPECT_EQ(c.dummy_wall_layers(), 3);
  c.sph.h_factor = 2.0;
  EXPECT_EQ(c.dummy_wall_layers(), 4);
  const auto cloud = sphns::make_dam_break<2, double>(c.dam_break_geometry());
  // 40 x 20 fluid; floor 48 x 4 (corners included), two end walls of 4 layers x 25 rows.
  EXPECT_EQ(cloud.n_moving, 800u);
  EXPECT_EQ(cloud.size() - cloud.n_moving, 48u * 4u + 2u * 4u * 25u);
}

RunConfig poiseuille(double spacing) {
  return config({"case.name=poiseuille", "case.length=0.001",
                 "case.spacing=" + std::to_string(spacing), "sph.gravity=0",
                 "sph.body_acceleration_x=0.0001", "sph.viscosity_model=laminar",
                 "sph.kinematic_viscosity=1e-6", "sph.boundary=dummy", "sph.wall=no-slip",
                 "sph.xsph=0", "time.variable=true"});
}

TEST(Poiseuille, ReachesTheParabolaBetweenNoSlipWalls) {
  const RunConfig c = poiseuille(5e-5);  // 20 particles across
  auto solver = sphns::make_case_solver<2>(c);
  const sphns::PoiseuilleFlow flow{1e-4, 1e-3, 1e-6};
  run_to(*solver, 0.05);
  // On the way: the start-up series solution, not yet the parabola.
  auto e = sphns::measure_poiseuille(solver->particles(), flow, solver->time());
  EXPECT_LT(e.l2_error, 0.03);
  EXPECT_LT(e.max_velocity, 0.6 * flow.max_velocity());
  run_to(*solver, 0.5);
  e = sphns::measure_poiseuille(solver->particles(), flow, solver->time());
  EXPECT_LT(e.l2_error, 0.02);
  EXPECT_NEAR(e.max_velocity / flow.max_velocity(), 1.0, 0.02);
}

RunConfig taylor_green(double nu) {
  return config({"case.name=taylor-green", "case.length=1.0", "case.velocity=1.0",
                 "case.spacing=0.03125", "sph.gravity=0", "sph.viscosity_model=laminar",
                 "sph.kinematic_viscosity=" + std::to_string(nu), "sph.xsph=0",
                 "time.variable=true"});
}

TEST(TaylorGreen, DecaysAtTheViscousRate) {
  // Re = 10: the decay exp(-8 pi^2 t / Re) halves the speed by t = 0.09; a viscosity 10% off
  // changes the speed at t = 0.1 by 7%.
  const double nu = 0.1;
  auto solver = sphns::make_case_solver<2>(taylor_green(nu));
  const sphns::TaylorGreenFlow flow{1.0, 1.0, nu};
  run_to(*solver, 0.1);
  const auto e = sphns::measure_taylor_green(solver->particles(), flow, solver->time());
  EXPECT_NEAR(e.max_speed / e.exact_max_speed, 1.0, 0.02);
  EXPECT_LT(e.l1_velocity_error, 0.03);
}

TEST(Periodic, ATranslatedBoxGivesTheSameRates) {
  // The same vortex shifted by 0.3 L along x and 0.55 L along y (positions wrapped): every
  // pair crosses the seams differently, the rates of each particle must not change.
  const RunConfig c = taylor_green(0.01);
  auto a = sphns::make_case_solver<2>(c);
  sphns::ParticleSet<2, double> moved = a->particles();
  const double shift[2] = {0.3, 0.55};
  for (int k = 0; k < 2; ++k) {
    for (double& x : moved.position[k])
      x = std::fmod(x + shift[k], 1.0);
  }
  sphns::SolverDomain<2, double> domain;
  domain.box.lower = {0.0, 0.0};
  domain.box.upper = {1.0, 1.0};
  domain.periodic = {true, true};
  Solver2 b(moved, c.sph_params(), c.time, c.search_params<2>(), domain);
  const auto ra = a->rates();
  const auto rb = b.rates();
  for (std::size_t i = 0; i < ra.density_rate.size(); ++i) {
    for (int k = 0; k < 2; ++k)
      EXPECT_NEAR(ra.acceleration[k][i], rb.acceleration[k][i], 1e-7) << i;
    EXPECT_NEAR(ra.density_rate[i], rb.density_rate[i], 1e-6) << i;
  }
}

TEST(Shifting, LeavesAUniformFlowOnItsLattice) {
  // A uniform flow in a periodic box: grad C = 0 at every particle of the lattice, so
  // shifting moves nothing and every particle just translates.
  RunConfig c = taylor_green(0.01);
  c.sph.shifting = 2;
  c.validate();
  auto s = sphns::make_case_solver<2>(c);
  sphns::ParticleSet<2, double> p = s->particles();
  for (std::size_t i = 0; i < p.n_fluid; ++i) {
    p.velocity[0][i] = 0.5;
    p.velocity[1][i] = -0.25;
    p.density[i] = 1000;
  }
  const auto start = p.position;
  sphns::SolverDomain<2, double> domain;
  domain.box.upper = {1.0, 1.0};
  domain.periodic = {true, true};
  sphns::TimeParams time;
  time.step = 1e-3;
  Solver2 b(p, c.sph_params(), time, c.search_params<2>(), domain);
  for (int n = 0; n < 50; ++n)
    b.step();
  const auto& q = b.particles();
  for (std::size_t i = 0; i < q.n_fluid; ++i) {
    const std::size_t id = q.id[i];
    EXPECT_NEAR(std::remainder(q.position[0][i] - start[0][id] - 0.025, 1.0), 0.0, 1e-9);
    EXPECT_NEAR(std::remainder(q.position[1][i] - start[1][id] + 0.0125, 1.0), 0.0, 1e-9);
  }
}

// --- Dam break against experiment: the repo's two configurations (validation/cases/), coarse.

std::string source_file(const std::string& relative) {
  return std::string(SPHNS_SOURCE_DIR) + "/" + relative;
}

using Curve = std::vector<std::array<double, 2>>;  // (time, value), by time

// The two columns of an experiment's file in validation/experiments/ ('#' comments, a
// header line), sorted by time (digitised rows are not always in order).
Curve read_experiment(const std::string& name) {
  std::ifstream in(source_file("validation/experiments/" + name));
  EXPECT_TRUE(in.good()) << name;
  Curve c;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#')
      continue;
    if (std::exchange(header, false))
      continue;
    std::istringstream row(line);
    std::array<double, 2> v{};
    char comma = 0;
    row >> v[0] >> comma >> v[1];
    c.push_back(v);
  }
  std::sort(c.begin(), c.end());
  return c;
}

// The value of the curve at time t, linear between samples (t inside the curve).
double value_at(const Curve& c, double t) {
  const auto hi = std::lower_bound(c.begin(), c.end(), std::array<double, 2>{t, -1e300});
  if (hi == c.begin())
    return (*hi)[1];
  const auto lo = hi - 1;
  if (hi == c.end())
    return (*lo)[1];
  return (*lo)[1] + ((*hi)[1] - (*lo)[1]) * (t - (*lo)[0]) / ((*hi)[0] - (*lo)[0]);
}

// The first time the curve reaches `threshold`, linear between the two samples around it.
std::optional<double> arrival(const Curve& c, double threshold) {
  for (std::size_t i = 1; i < c.size(); ++i) {
    if (c[i][1] >= threshold) {
      const auto& a = c[i - 1];
      const auto& b = c[i];
      return a[0] + (b[0] - a[0]) * (threshold - a[1]) / (b[1] - a[1]);
    }
  }
  return std::nullopt;
}

// The largest value (or |value|) of the curve over times [from, to].
double max_value(const Curve& c, double from, double to, bool absolute = false) {
  double m = -1e300;
  for (const auto& v : c) {
    if (v[0] >= from && v[0] <= to)
      m = std::max(m, absolute ? std::abs(v[1]) : v[1]);
  }
  return m;
}

TEST(DamBreakExperiment, FrontRunsAheadOfMartinAndMoyceByTheGateDelay) {
  // validation/cases/dam_break_front.toml at a / d0 = 25 (1,250 particles) to T = 2.6, Z ~ 4.
  // T = t sqrt(2 g / a), Z = front / a. Measured (2026-12-20): the mean deviation from Martin &
  // Moyce (Lethe's digitisation, 11 points with Z <= 4) is +8.9% raw and +0.5% with the
  // simulation delayed by the gate's 0.175 (mean |deviation| 2.1%). A leaking wall, a wrong
  // pressure or gravity term move the front out of these bands; the full case:
  // docs/validation.md, "Dam break".
  const RunConfig c = config({"case.spacing=0.04", "threads=1"},
                             source_file("validation/cases/dam_break_front.toml"));
  auto solver = sphns::make_case_solver<2>(c);
  const double a = 1.0, scale = std::sqrt(2 * 9.81 / a), d0 = 0.04;
  Curve front{{0.0, 1.0}};
  for (int k = 1; k * 0.01 * scale <= 2.6; ++k) {
    run_to(*solver, k * 0.01);
    const auto f =
        sphns::measure_flow(solver->particles(), solver->sph_params().particle_mass, 1000.0, d0);
    front.push_back({solver->time() * scale, f.front / a});
  }
  double raw = 0, delayed = 0, delayed_abs = 0;
  int points = 0;
  for (const auto& [T, Z] : read_experiment("martin_moyce_1952_n2_2_front_lethe.csv")) {
    if (Z > 4 || T > 2.6)
      continue;
    raw += value_at(front, T) / Z - 1;
    const double late = value_at(front, std::max(T - 0.175, 0.0)) / Z - 1;
    delayed += late;
    delayed_abs += std::abs(late);
    ++points;
  }
  ASSERT_GE(points, 8);
  raw /= points, delayed /= points, delayed_abs /= points;
  EXPECT_GT(raw, 0.03);
  EXPECT_LT(raw, 0.16);
  EXPECT_LT(std::abs(delayed), 0.05) << "mean deviation, delayed by 0.175";
  EXPECT_LT(delayed_abs, 0.06) << "mean |deviation|, delayed by 0.175";
  EXPECT_EQ(solver->lost_particles(), 0u);
}

TEST(DamBreakExperiment, SurgeReachesTheWallSensorsWhenTheExperimentsDo) {
  // validation/cases/dam_break_pressure.toml at H / d0 = 30 (1,800 particles) to t* = 3.2,
  // t* = t sqrt(g / H), p* = p / (rho g H): Lobovsky's P1 and P3 (6 and 60 mm in this tank).
  // The arrival is the first crossing of 0.3 times the experiment's maximum, as in
  // tools/sphns_tools/validate_dam_break_pressure.py. Measured (2026-12-20): arrivals 2.445
  // and 2.449 against the experiments' 2.435 and 2.542 (a front 5% slower arrives ~0.12 later); the
  // dry wall reads 0 before; the impact peaks (9.8 and 10.6, the acoustic noise of the impact) lie
  // above the experiments' (2.8 and 1.5), as at every resolution (docs/validation.md).
  const RunConfig c = config({"case.spacing=0.02", "threads=1"},
                             source_file("validation/cases/dam_break_pressure.toml"));
  auto solver = sphns::make_case_solver<2>(c);
  const double H = 0.6, scale = std::sqrt(9.81 / H), rho_g_h = 1000 * 9.81 * H;
  const sphns::WallPressureSensors<2, double> sensors(
      solver->particles(), {{"lobovsky_P1", {3.22, 0.006}}, {"lobovsky_P3", {3.22, 0.06}}}, 0.02);
  std::array<Curve, 2> sim;
  for (int k = 1; k * 5e-4 * scale <= 3.2; ++k) {
    run_to(*solver, k * 5e-4);
    const auto p = sensors.read(solver->particles());
    for (std::size_t s = 0; s < 2; ++s)
      sim[s].push_back({solver->time() * scale, p[s] / rho_g_h});
  }
  const std::array<std::string, 2> files = {"lobovsky_2014_pressure_P1_pysph.csv",
                                            "lobovsky_2014_pressure_P3_pysph.csv"};
  for (std::size_t s = 0; s < 2; ++s) {
    const Curve exp = read_experiment(files[s]);
    const double threshold = 0.3 * max_value(exp, -1e300, 1e300);
    const auto t_exp = arrival(exp, threshold);
    const auto t_sim = arrival(sim[s], threshold);
    ASSERT_TRUE(t_exp && t_sim) << files[s];
    const double dry = max_value(sim[s], 0, *t_exp - 0.3, true);
    const double peak = max_value(sim[s], *t_sim, *t_sim + 0.7);
    EXPECT_NEAR(*t_sim, *t_exp, 0.15) << files[s] << ": arrival (t*)";
    EXPECT_LT(dry, 0.02) << files[s] << ": |p*| on the dry wall";
    EXPECT_GT(peak, max_value(exp, *t_exp, *t_exp + 0.7)) << files[s] << ": impact peak";
  }
  EXPECT_EQ(solver->lost_particles(), 0u);
}

TEST(ValidationConfig, RefusesInconsistentCases) {
  const auto message = [](const std::vector<std::string>& sets) {
    try {
      (void)config(sets);
    } catch (const sphns::InvalidParameter& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::vector<std::string> tg = {"case.name=taylor-green", "sph.gravity=0",
                                       "case.spacing=0.05", "sph.viscosity_model=laminar"};
  auto with = [](std::vector<std::string> v, const std::string& s) {
    v.push_back(s);
    return v;
  };
  EXPECT_NE(message(with(tg, "sph.gravity=9.81")).find("sph.gravity"), std::string::npos);
  EXPECT_NE(message(with(tg, "case.dimension=3")).find("case.dimension"), std::string::npos);
  EXPECT_NE(message(with(tg, "case.spacing=0.03")).find("whole number"), std::string::npos);
  EXPECT_NE(message({"case.name=poiseuille", "sph.gravity=0", "case.spacing=0.05"})
                .find("sph.body_acceleration_x"),
            std::string::npos);
  EXPECT_NE(message({"case.name=poiseuille", "sph.gravity=0", "case.spacing=0.05",
                     "sph.body_acceleration_x=1e-4"})
                .find("sph.boundary"),
            std::string::npos);
  EXPECT_NE(message({"output.sensors=[\"P1 25.0 1.0\"]"}).find("output.sensors"),
            std::string::npos);
  EXPECT_NE(
      message({"sph.boundary=dummy", "output.sensors=[\"P1 25.0 1.0 2.0\"]"}).find("coordinates"),
      std::string::npos);
  EXPECT_NE(message({"sph.boundary=dummy", "output.sensors=[\"P1 x 1.0\"]"}).find("NAME x z"),
            std::string::npos);
  EXPECT_NE(message({"sph.boundary=dummy", "case.channel_length=25.01"}).find("whole number"),
            std::string::npos);
}

TEST(ValidationConfig, ASensorAwayFromTheWallsIsNamed) {
  const RunConfig c = config({"case.column_width=0.8", "case.channel_length=0.8",
                              "case.column_height=0.4", "case.wall_height=0.5", "case.spacing=0.02",
                              "sph.boundary=dummy", "output.sensors=[\"mid 0.4 0.2\"]"});
  auto solver = sphns::make_case_solver<2>(c);
  try {
    sphns::WallPressureSensors<2, double> s(solver->particles(), {{"mid", {0.4, 0.2}}}, 0.02);
    FAIL() << "no error";
  } catch (const sphns::InvalidParameter& e) {
    EXPECT_NE(std::string(e.what()).find("sensor mid has no wall particle"), std::string::npos);
  }
}

}  // namespace
