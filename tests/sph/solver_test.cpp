// Solver tests: a still tank stays still, every search method gives the trajectories of brute
// force, results do not depend on the thread count, checkpoints restart bit for bit, particles
// leaving the domain are taken out, blow-ups are reported.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "solver_cases.hpp"
#include "sphns/run/run.hpp"
#include "sphns/run/run_config.hpp"
#include "sphns/sph/diagnostics.hpp"
#include "sphns/sph/solver.hpp"

namespace {

using sphns::Method;
using sphns::RefreshPolicy;
using sphns::RunConfig;
using sphns::test::run_steps;
using sphns::test::small_dam_break;
using sphns::test::still_tank;
using Solver2 = sphns::test::Solver2;

TEST(StillTank, StaysStillWithHydrostaticPressure) {
  const RunConfig c = still_tank();
  auto solver = sphns::make_case_solver<2>(c);
  const std::size_t n0 = solver->particles().n_fluid;
  const double mass0 = double(n0) * solver->sph_params().particle_mass;
  // Settle for 1 s: the start is hydrostatic, but the rows next to the walls first sink onto
  // the repulsive layer (the force is zero at r0 = d0 and must grow to hold the column), which
  // sends a transient of ~0.5 sqrt(g H) through the tank that the viscosity damps within ~1 s.
  // Then average the pressure over 0.1 s.
  run_steps(*solver, 5000);
  const auto& p = solver->particles();
  const double rho0 = c.sph.density, g = c.sph.gravity, d0 = c.geometry.spacing;
  // Bands of depth down to 2h above the floor: below that the fluid particles' kernels reach
  // into the wall, where only the repulsive force acts, and the fluid is squeezed against it
  // (the known artefact of Monaghan's repulsive boundaries: +20% there, checked loosely).
  const double two_h = 2 * solver->sph_params().smoothing_length;
  constexpr int bands = 6;
  std::vector<double> sum(bands + 1, 0), depth_sum(bands + 1, 0);
  std::vector<int> count(bands + 1, 0);
  const int samples = 10;
  for (int s = 0; s < samples; ++s) {
    run_steps(*solver, 50);
    double surface = 0;
    for (std::size_t i = 0; i < p.n_fluid; ++i)
      surface = std::max(surface, p.position[1][i]);
    surface += 0.5 * d0;
    const double band = (surface - two_h) / bands;
    for (std::size_t i = 0; i < p.n_fluid; ++i) {
      const double depth = surface - p.position[1][i];
      const int b = std::min(bands, static_cast<int>(depth / band));  // bands: the floor layer
      sum[b] += p.pressure[i];
      depth_sum[b] += depth;
      ++count[b];
    }
  }
  // Below the top band (where rho0 g depth is small against the pressure noise) the
  // band-averaged pressure is within 5% of rho0 g depth.
  for (int b = 1; b <= bands; ++b) {
    ASSERT_GT(count[b], 0);
    const double pressure = sum[b] / count[b];
    const double hydrostatic = rho0 * g * depth_sum[b] / count[b];
    EXPECT_NEAR(pressure / hydrostatic, 1.0, b < bands ? 0.05 : 0.3)
        << "band " << b << " at depth " << depth_sum[b] / count[b];
  }
  // Still: speeds small against sqrt(g H) = 2.2 m/s; nobody crossed a wall; mass conserved.
  const auto d = sphns::measure_flow(p, solver->sph_params().particle_mass, rho0, d0);
  const double v_ref = std::sqrt(g * c.geometry.column_height);
  const double v_rms =
      std::sqrt(2 * d.kinetic_energy / (solver->sph_params().particle_mass * double(p.n_fluid)));
  EXPECT_LT(v_rms, 0.01 * v_ref);
  EXPECT_LT(d.max_speed, 0.05 * v_ref);
  RecordProperty("v_rms_over_sqrt_gH", std::to_string(v_rms / v_ref));
  RecordProperty("v_max_over_sqrt_gH", std::to_string(d.max_speed / v_ref));
  EXPECT_EQ(p.n_fluid, n0);
  EXPECT_EQ(solver->lost_particles(), 0u);
  EXPECT_EQ(double(p.n_fluid) * solver->sph_params().particle_mass, mass0);
  for (std::size_t i = 0; i < p.n_fluid; ++i) {
    ASSERT_GT(p.position[0][i], 0.0) << "particle " << i << " crossed the upstream wall";
    ASSERT_LT(p.position[0][i], c.geometry.channel_length) << "particle " << i;
    ASSERT_GT(p.position[1][i], 0.0) << "particle " << i << " crossed the floor";
  }
}

struct MethodCase {
  Method method;
  RefreshPolicy refresh;
  sphns::CellUpdate update;
  double alpha;
};

std::vector<MethodCase> exact_methods() {
  using sphns::CellUpdate;
  return {{Method::verlet_list, RefreshPolicy::safe, CellUpdate::incremental, 1.3},
          {Method::cell_list, RefreshPolicy::safe, CellUpdate::incremental, 1.3},
          {Method::cell_list, RefreshPolicy::safe, CellUpdate::rebuild, 1.3},
          {Method::cell_verlet, RefreshPolicy::safe, CellUpdate::incremental, 1.3},
          {Method::cell_verlet, RefreshPolicy::safe, CellUpdate::incremental, 1.1}};
}

std::unique_ptr<Solver2> solver_for(RunConfig c, const MethodCase& m) {
  c.search.method = m.method;
  c.search.refresh = m.refresh;
  c.search.cell_update = m.update;
  c.search.alpha = m.alpha;
  return sphns::make_case_solver<2>(c);
}

double max_position_difference(const Solver2& a, const Solver2& b) {
  const auto& p = a.particles();
  const auto& q = b.particles();
  EXPECT_EQ(p.size(), q.size());
  double d = 0;
  for (int k = 0; k < 2; ++k) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      d = std::max(d, std::abs(p.position[k][i] - q.position[k][i]));
    }
  }
  return d;
}

TEST(SearchEquivalence, SortedRowsGiveBitIdenticalTrajectories) {
  // With sorted neighbour rows every per-particle sum runs over the same pairs in the same
  // order, so every exact method must reproduce brute force bit for bit.
  const RunConfig c = small_dam_break();
  auto reference = solver_for(
      c, {Method::brute_force, RefreshPolicy::safe, sphns::CellUpdate::incremental, 1.3});
  std::vector<std::unique_ptr<Solver2>> others;
  for (const auto& m : exact_methods())
    others.push_back(solver_for(c, m));
  for (int s = 0; s < 300; ++s) {
    reference->step();
    for (auto& o : others)
      o->step();
  }
  for (std::size_t m = 0; m < others.size(); ++m) {
    EXPECT_EQ(max_position_difference(*reference, *others[m]), 0.0)
        << to_string(others[m]->search().method());
    EXPECT_EQ(reference->particles().density, others[m]->particles().density);
  }
  // The flow did move (the test would be vacuous otherwise).
  const auto d = sphns::measure_flow(reference->particles(), 1.0, 1000.0, 0.04);
  EXPECT_GT(d.max_speed, 0.5);
}

TEST(SearchEquivalence, UnsortedRowsAgreeToRounding) {
  // Without the sort each method sums in its own row order: the results differ by rounding,
  // ~1e-16 relative per sum, amplified by the flow over the run. 300 steps of a collapsing
  // column stay far below 1e-9 m (a millionth of d0); a missed or extra pair would change
  // positions by ~1e-6 m in a few steps.
  RunConfig c = small_dam_break();
  c.sph.sort_neighbours = false;
  auto reference = solver_for(
      c, {Method::brute_force, RefreshPolicy::safe, sphns::CellUpdate::incremental, 1.3});
  std::vector<std::unique_ptr<Solver2>> others;
  for (const auto& m : exact_methods())
    others.push_back(solver_for(c, m));
  for (int s = 0; s < 300; ++s) {
    reference->step();
    for (auto& o : others)
      o->step();
  }
  for (std::size_t m = 0; m < others.size(); ++m) {
    EXPECT_LT(max_position_difference(*reference, *others[m]), 1e-9)
        << to_string(others[m]->search().method());
  }
}

TEST(Determinism, ThreadCountDoesNotChangeResults) {
#ifdef _OPENMP
  const RunConfig c = small_dam_break();
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  auto one = sphns::make_case_solver<2>(c);
  run_steps(*one, 100);
  omp_set_num_threads(2);
  auto two = sphns::make_case_solver<2>(c);
  run_steps(*two, 100);
  omp_set_num_threads(saved);
  EXPECT_EQ(max_position_difference(*one, *two), 0.0);
  EXPECT_EQ(one->particles().density, two->particles().density);
#else
  GTEST_SKIP() << "built without OpenMP";
#endif
}

TEST(Checkpoint, RestartContinuesBitForBit) {
  for (const bool variable : {false, true}) {
    RunConfig c = small_dam_break();
    c.time.variable = variable;
    c.sph.shepard_every = 7;
    auto original = sphns::make_case_solver<2>(c);
    run_steps(*original, 120);
    std::stringstream state;
    original->save_state(state);
    run_steps(*original, 80);

    c.search.method = Method::cell_verlet;  // a different search, fresh lists
    auto restarted = sphns::make_case_solver<2>(c);
    restarted->restore_state(state);
    EXPECT_EQ(restarted->steps(), 120u);
    run_steps(*restarted, 80);
    EXPECT_EQ(restarted->steps(), original->steps());
    EXPECT_EQ(restarted->time(), original->time());
    EXPECT_EQ(max_position_difference(*original, *restarted), 0.0) << "variable " << variable;
    EXPECT_EQ(original->particles().velocity[0], restarted->particles().velocity[0]);
    EXPECT_EQ(original->particles().density, restarted->particles().density);
  }
}

TEST(Checkpoint, RejectsForeignOrTruncatedData) {
  const RunConfig c = small_dam_break();
  auto solver = sphns::make_case_solver<2>(c);
  std::stringstream junk("not a checkpoint at all");
  EXPECT_THROW(solver->restore_state(junk), sphns::InvalidInput);
  std::stringstream full;
  solver->save_state(full);
  const std::string bytes = full.str();
  std::stringstream truncated(bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(solver->restore_state(truncated), sphns::InvalidInput);
  RunConfig c3 = c;
  c3.dimension = 3;
  c3.geometry.channel_width = 0.12;
  auto solver3 = sphns::make_case_solver<3>(c3);
  std::stringstream two_d(bytes);
  EXPECT_THROW(solver3->restore_state(two_d), sphns::InvalidInput);
}

TEST(LostParticles, ASplashOutOfTheDomainIsTakenOutAndCounted) {
  RunConfig c = small_dam_break();
  auto solver = sphns::make_case_solver<2>(c);
  const std::size_t n0 = solver->particles().n_fluid;
  // Fling the top-right fluid particle upwards and downstream over the far wall.
  std::stringstream state;
  solver->save_state(state);
  auto particles = solver->particles();
  std::size_t top = 0;
  for (std::size_t i = 0; i < particles.n_fluid; ++i) {
    if (particles.position[1][i] + particles.position[0][i] >
        particles.position[1][top] + particles.position[0][top]) {
      top = i;
    }
  }
  // Restore a modified state: easiest through a new checkpoint of the edited fields.
  sphns::SphParams sp = solver->sph_params();
  sphns::SolverDomain<2, double> domain;
  domain.box.lower = {-0.2, -0.2};
  domain.box.upper = {2.6, 3.0};
  particles.velocity[0][top] = 400.0;
  particles.velocity[1][top] = 20.0;
  Solver2 edited(particles, sp, c.time, c.search_params<2>(), domain);
  run_steps(edited, 100);
  EXPECT_EQ(edited.lost_particles(), 1u);
  EXPECT_EQ(edited.particles().n_fluid, n0 - 1);
  EXPECT_EQ(edited.particles().n_boundary(), particles.n_boundary());
}

TEST(BlowUp, TooLargeAStepStopsWithAClearMessage) {
  RunConfig c = small_dam_break();
  c.time.step = 5e-3;  // 20x the stability bound
  auto solver = sphns::make_case_solver<2>(c);
  EXPECT_GT(c.time.step, solver->stability_bound());
  try {
    run_steps(*solver, 2000);
    FAIL() << "the run should have blown up";
  } catch (const sphns::SimulationDiverged& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("step"), std::string::npos) << what;
  }
}

TEST(VariableStep, StaysBelowTheBoundAndMovesTheFlow) {
  RunConfig c = small_dam_break();
  c.time.variable = true;
  auto solver = sphns::make_case_solver<2>(c);
  run_steps(*solver, 50);
  EXPECT_GT(solver->next_step(), 0.0);
  // The acoustic bound cfl h / c0 (c grows with density, so the step is at most this).
  EXPECT_LE(solver->next_step(), 0.3 * solver->sph_params().smoothing_length /
                                     solver->sph_params().sound_speed * 1.0001);
  EXPECT_GT(solver->time(), 50 * 1e-5);
}

TEST(Solver3D, DamBreakRunsAndConservesParticles) {
  RunConfig c = small_dam_break();
  c.dimension = 3;
  c.geometry.spacing = 0.06;
  c.geometry.channel_width = 0.24;
  c.validate();
  auto solver = sphns::make_case_solver<3>(c);
  const std::size_t n0 = solver->particles().n_fluid;
  for (int i = 0; i < 100; ++i)
    solver->step();
  EXPECT_EQ(solver->particles().n_fluid, n0);
  const auto& p = solver->particles();
  double vz_min = 0;
  for (std::size_t i = 0; i < p.n_fluid; ++i)
    vz_min = std::min(vz_min, p.velocity[2][i]);
  EXPECT_LT(vz_min, -0.05);  // the column starts to fall (gravity along -z)
}

TEST(FloatCase, IsTheDoubleCaseRoundedAndStepsAlike) {
  // make_dam_break_case_solver<2, float>: the same particles as make_case_solver<2>, each
  // position the double one rounded to float, the same domain to float's precision; 50 steps
  // later both columns have fallen alike (within 1e-5 m, where they fell 1.2e-4 m).
  const RunConfig c = small_dam_break();
  auto wide = sphns::make_case_solver<2>(c);
  auto narrow = sphns::make_dam_break_case_solver<2, float>(c);
  const auto& pw = wide->particles();
  const auto& pn = narrow->particles();
  ASSERT_EQ(pn.size(), pw.size());
  ASSERT_EQ(pn.n_fluid, pw.n_fluid);
  for (std::size_t i = 0; i < pw.size(); ++i) {
    for (int k = 0; k < 2; ++k)
      ASSERT_EQ(pn.position[k][i], static_cast<float>(pw.position[k][i])) << i;
  }
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(narrow->domain().box.lower[k], wide->domain().box.lower[k], 1e-6);
    EXPECT_NEAR(narrow->domain().box.upper[k], wide->domain().box.upper[k], 1e-6);
  }
  const std::vector<double> y0 = pw.position[1];
  for (int s = 0; s < 50; ++s) {
    wide->step();
    narrow->step();
  }
  double fall = 0, gap = 0;
  for (std::size_t i = 0; i < pw.n_fluid; ++i) {
    const double y = wide->particles().position[1][i];
    fall = std::max(fall, y0[i] - y);
    gap = std::max(gap, std::abs(y - double(narrow->particles().position[1][i])));
  }
  EXPECT_GT(fall, 5e-5);  // 0.5 g t^2 = 1.2e-4 m after 5 ms
  EXPECT_LT(gap, 1e-5);
}

TEST(FloatCase, RefusesACaseOtherThanTheDamBreak) {
  RunConfig c = small_dam_break();
  c.case_name = "taylor-green";
  try {
    (void)sphns::make_dam_break_case_solver<2, float>(c);
    FAIL() << "expected a refusal";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("case.name"), std::string::npos) << e.what();
  }
}

}  // namespace
