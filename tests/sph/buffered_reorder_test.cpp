// Solver tests of two issue-5 features: buffered Verlet lists (the pair loops cut at 2h
// themselves) must give the trajectories of filtered lists bit for bit, and particle
// reordering must keep outputs and checkpoints in the input numbering.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "solver_cases.hpp"
#include "sphns/run/run.hpp"
#include "sphns/run/run_config.hpp"
#include "sphns/sph/solver.hpp"

namespace {

using sphns::Method;
using sphns::RefreshPolicy;
using sphns::RunConfig;
using sphns::test::run_steps;
using sphns::test::small_dam_break;
using Solver2 = sphns::test::Solver2;

// The largest coordinate difference of two solvers' particles, matched by input number.
double max_difference_by_id(const Solver2& a, const Solver2& b) {
  const auto p = a.particles_in_input_order();
  const auto q = b.particles_in_input_order();
  EXPECT_EQ(p.id, q.id);
  double d = 0;
  for (int k = 0; k < 2; ++k) {
    for (std::size_t i = 0; i < std::min(p.size(), q.size()); ++i)
      d = std::max(d, std::abs(p.position[k][i] - q.position[k][i]));
  }
  return d;
}

struct VerletCase {
  Method method;
  RefreshPolicy refresh;
  double alpha;
};

TEST(BufferedLists, GiveTheTrajectoriesOfFilteredListsBitForBit) {
  // Every Verlet method, both policies where supported (the paper's may miss pairs, but then
  // both variants miss the same ones: the pair loop's cut is the filter's test).
  const std::vector<VerletCase> cases = {{Method::verlet_list, RefreshPolicy::safe, 1.3},
                                         {Method::verlet_list, RefreshPolicy::paper, 1.3},
                                         {Method::cell_verlet, RefreshPolicy::safe, 1.3},
                                         {Method::cell_verlet, RefreshPolicy::paper, 1.2},
                                         {Method::sorted_verlet, RefreshPolicy::safe, 1.1},
                                         {Method::sorted_verlet, RefreshPolicy::safe, 1.5}};
  for (const auto& v : cases) {
    SCOPED_TRACE(std::string(to_string(v.method)) + " " + std::string(to_string(v.refresh)) +
                 " alpha " + std::to_string(v.alpha));
    RunConfig c = small_dam_break();
    c.search.method = v.method;
    c.search.refresh = v.refresh;
    c.search.alpha = v.alpha;
    c.sph.shepard_every = 9;  // the Shepard filter cuts at 2h too
    // The variable step reads max_j |mu_ij|: a pair beyond 2h that slipped into it would change
    // the step (the kernel alone is 0 there, so fixed steps would not show it).
    c.time.variable = v.alpha < 1.25;
    c.search.buffered_lists = true;
    auto buffered = sphns::make_case_solver<2>(c);
    c.search.buffered_lists = false;
    auto filtered = sphns::make_case_solver<2>(c);
    run_steps(*buffered, 250);
    run_steps(*filtered, 250);
    EXPECT_EQ(buffered->particles().position, filtered->particles().position);
    EXPECT_EQ(buffered->particles().velocity, filtered->particles().velocity);
    EXPECT_EQ(buffered->particles().density, filtered->particles().density);
    // The buffered solver really read the longer lists (the test would be vacuous otherwise)
    // and reused them: fewer rebuilds than searches.
    EXPECT_GT(buffered->last_pair_count(), filtered->last_pair_count());
    const auto& st = buffered->search().stats();
    EXPECT_EQ(st.searches, 500u);
    EXPECT_LT(st.full_rebuilds, st.searches / 2);
  }
}

// After a full rebuild the solver sorts the potential list by transposing it (transpose_rows in
// src/sph/neighbour_rows.cpp: rows j read in ascending order, j appended to each row it holds, the
// entries without rows, walls, insertion-sorted behind). Every list the pair loops get must be
// the search's potential list with each row sorted ascending: with 1, 2 and 3 threads (3
// source ranges of unequal size), repulsive walls (sources only: sorted behind) and dummy walls
// (queries too, their rows transposed with the fluid's).
TEST(BufferedLists, RowsAreTheSearchsPotentialRowsSorted) {
  for (const int threads : {1, 2, 3}) {
    for (const bool dummy : {false, true}) {
      SCOPED_TRACE("threads " + std::to_string(threads) + (dummy ? " dummy" : " repulsive"));
      RunConfig c = small_dam_break();
      c.threads = threads;
      c.search.buffered_lists = true;
      c.search.alpha = 1.03;   // a thin skin: many rebuilds in a few steps
      c.time.variable = true;  // larger steps than the fixed 1e-4 s: the column moves
      if (dummy)
        c.sph.boundary = sphns::BoundaryModel::dummy;
      auto solver = sphns::make_case_solver<2>(c);
      const std::size_t n_fluid = solver->particles().n_fluid;
      std::size_t checked = 0, with_walls = 0;
      solver->set_search_observer(
          [&](const sphns::Positions<2, double>&, const sphns::NeighbourList& list) {
            const sphns::NeighbourList& potential = *solver->search().potential_list();
            ASSERT_EQ(list.offsets, potential.offsets);
            for (std::size_t i = 0; i < list.size(); ++i) {
              const auto row = list.neighbours(i);
              const auto from = potential.neighbours(i);
              std::vector<sphns::Index> expected(from.begin(), from.end());
              std::sort(expected.begin(), expected.end());
              ASSERT_TRUE(std::equal(row.begin(), row.end(), expected.begin(), expected.end()))
                  << "row " << i << " after " << checked << " searches";
              with_walls += !expected.empty() && expected.back() >= n_fluid;
            }
            ++checked;
          });
      run_steps(*solver, 150);
      EXPECT_EQ(checked, 300u);
      EXPECT_GT(with_walls, 0u) << "the rows next to the walls hold wall entries";
      EXPECT_GT(solver->search().stats().full_rebuilds, 5u);
    }
  }
}

TEST(BufferedLists, AreIgnoredForMethodsWithoutVerletLists) {
  RunConfig c = small_dam_break();
  c.search.method = Method::sorted_cells;
  c.search.buffered_lists = true;
  auto a = sphns::make_case_solver<2>(c);
  c.search.method = Method::brute_force;
  auto b = sphns::make_case_solver<2>(c);
  run_steps(*a, 50);
  run_steps(*b, 50);
  EXPECT_EQ(a->particles().position, b->particles().position);
  EXPECT_EQ(a->last_pair_count(), b->last_pair_count());
}

TEST(Reordering, OutputsStayInTheInputNumbering) {
  for (const auto curve : {sphns::SpatialCurve::cell_rows, sphns::SpatialCurve::z_order}) {
    SCOPED_TRACE(std::string(to_string(curve)));
    RunConfig c = small_dam_break();
    c.sph.reorder_every = 0;
    auto plain = sphns::make_case_solver<2>(c);
    c.sph.reorder_every = 10;
    c.sph.reorder_curve = curve;
    auto reordered = sphns::make_case_solver<2>(c);
    run_steps(*plain, 200);
    run_steps(*reordered, 200);
    // The working order did change ...
    const auto& ids = reordered->particles().id;
    std::vector<std::uint32_t> identity(ids.size());
    std::iota(identity.begin(), identity.end(), 0U);
    EXPECT_NE(ids, identity);
    std::vector<std::uint32_t> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, identity);  // a permutation
    // ... the outputs did not: input order, and the same flow up to rounding (the sums run in
    // another order; a missed pair would move particles by ~1e-6 m within a few steps).
    EXPECT_EQ(reordered->particles_in_input_order().id, identity);
    EXPECT_LT(max_difference_by_id(*plain, *reordered), 1e-9);
    EXPECT_EQ(reordered->particles_in_input_order().n_fluid, plain->particles().n_fluid);
  }
}

TEST(Reordering, CheckpointRestartContinuesBitForBit) {
  RunConfig c = small_dam_break();
  c.sph.reorder_every = 7;
  c.search.method = Method::sorted_verlet;
  auto original = sphns::make_case_solver<2>(c);
  run_steps(*original, 30);
  std::stringstream state;
  original->save_state(state);
  run_steps(*original, 40);             // crosses reorderings at steps 35, 42, ..., 63
  c.search.method = Method::cell_list;  // another exact method, fresh structures
  auto restarted = sphns::make_case_solver<2>(c);
  restarted->restore_state(state);
  run_steps(*restarted, 40);
  EXPECT_EQ(restarted->particles().id, original->particles().id);
  EXPECT_EQ(restarted->particles().position, original->particles().position);
  EXPECT_EQ(restarted->particles().density, original->particles().density);
}

TEST(Reordering, LostParticlesAreTakenOutByIdentity) {
  RunConfig c = small_dam_break();
  c.sph.reorder_every = 5;
  auto solver = sphns::make_case_solver<2>(c);
  auto particles = solver->particles();
  // Fling the fluid particle nearest the top-right corner over the far wall.
  std::size_t top = 0;
  for (std::size_t i = 0; i < particles.n_fluid; ++i) {
    if (particles.position[1][i] + particles.position[0][i] >
        particles.position[1][top] + particles.position[0][top]) {
      top = i;
    }
  }
  const std::uint32_t flung = particles.id[top];
  particles.velocity[0][top] = 400.0;
  particles.velocity[1][top] = 20.0;
  sphns::SolverDomain<2, double> domain;
  domain.box.lower = {-0.2, -0.2};
  domain.box.upper = {2.6, 3.0};
  Solver2 edited(particles, solver->sph_params(), c.time, c.search_params<2>(), domain);
  run_steps(edited, 100);
  ASSERT_EQ(edited.lost_particles(), 1u);
  const auto& ids = edited.particles().id;
  EXPECT_EQ(std::find(ids.begin(), ids.end(), flung), ids.end());
  EXPECT_EQ(ids.size(), particles.size() - 1);
}

TEST(Checkpoint, RejectsOtherMagicsAndRepeatedIds) {
  const RunConfig c = small_dam_break();
  auto solver = sphns::make_case_solver<2>(c);
  run_steps(*solver, 10);
  std::stringstream full;
  solver->save_state(full);
  const std::string v2 = full.str();
  const std::size_t n = solver->particles().size();
  auto restored = sphns::make_case_solver<2>(c);
  // The format without particle ids (magic "SPHNSCK1") is not read.
  std::string v1 = v2.substr(0, v2.size() - n * sizeof(std::uint32_t));
  v1[7] = '1';
  std::istringstream in1(v1);
  try {
    restored->restore_state(in1);
    FAIL() << "a version 1 checkpoint was accepted";
  } catch (const sphns::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("bad magic"), std::string::npos) << e.what();
  }
  // Version 2 with particle 1 given the id of particle 0.
  std::string bad = v2;
  const std::size_t ids = v2.size() - n * sizeof(std::uint32_t);
  std::memcpy(bad.data() + ids + sizeof(std::uint32_t), bad.data() + ids, sizeof(std::uint32_t));
  std::istringstream in2(bad);
  try {
    restored->restore_state(in2);
    FAIL() << "repeated ids were accepted";
  } catch (const sphns::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("ids"), std::string::npos) << e.what();
  }
}

TEST(Solver, RejectsIdsThatAreNotAPermutation) {
  const RunConfig c = small_dam_break();
  auto solver = sphns::make_case_solver<2>(c);
  auto particles = solver->particles();
  particles.id[1] = particles.id[0];
  sphns::SolverDomain<2, double> domain;
  domain.box.lower = {-0.2, -0.2};
  domain.box.upper = {2.6, 3.0};
  EXPECT_THROW(Solver2(particles, solver->sph_params(), c.time, c.search_params<2>(), domain),
               sphns::InvalidParameter);
}

}  // namespace
