// The SIMD pair loop (src/sph/pair_loop_simd.cpp) against the plain loop, its reference: the
// rates bit for bit on every compiled SIMD target, 2D and 3D, float and double, both kernels,
// sorted and unsorted rows, exact and buffered lists; whole trajectories bit for bit; and the
// same bits on 1 and 2 threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "solver_cases.hpp"
#include "sphns/cases/dam_break.hpp"
#include "sphns/search/simd.hpp"
#include "sphns/sph/run_config.hpp"
#include "sphns/sph/solver.hpp"

namespace {

using sphns::KernelKind;
using sphns::Method;
using sphns::RunConfig;
using sphns::SphParams;

template <int D, class R>
struct Config {
  static constexpr int dim = D;
  using real = R;
};

// A small dam break in Dim dimensions: 450 fluid particles in 2D, 525 in 3D.
RunConfig small_case(int dim) {
  RunConfig c = sphns::test::small_dam_break();
  c.dimension = dim;
  if (dim == 3) {
    c.geometry.column_width = 0.28;
    c.geometry.column_height = 0.6;
    c.geometry.channel_length = 1.2;
    c.geometry.wall_height = 0.8;
    c.geometry.channel_width = 0.2;
  }
  c.validate();
  return c;
}

// The solver of `c` in precision Real (make_case_solver builds double only), with the SphParams
// changed by `edit` (e.g. the pair loop chosen).
template <int Dim, class Real>
std::unique_ptr<sphns::Solver<Dim, Real>> make_solver(const RunConfig& c,
                                                      const std::function<void(SphParams&)>& edit) {
  const auto cloud = sphns::make_dam_break<Dim, Real>(c.geometry);
  SphParams sp = c.sph_params();
  edit(sp);
  double top = 0;
  for (std::size_t i = 0; i < cloud.n_moving; ++i)
    top = std::max(top, double(cloud.coord[Dim - 1][i]));
  auto particles = sphns::make_hydrostatic_particles(cloud, sp, top + 0.5 * c.geometry.spacing);
  const auto wide = c.search_params<Dim>();
  sphns::SearchParams<Dim, Real> search;
  search.method = wide.method;
  search.verlet.skin = static_cast<Real>(wide.verlet.skin);
  search.verlet.refresh = wide.verlet.refresh;
  search.grid.cell_size = static_cast<Real>(wide.grid.cell_size);
  search.threads = wide.threads;
  sphns::SolverDomain<Dim, Real> domain;  // nothing leaves it in these few steps
  domain.box.lower.fill(Real(-10));
  domain.box.upper.fill(Real(10));
  return std::make_unique<sphns::Solver<Dim, Real>>(std::move(particles), sp, c.time, search,
                                                    domain);
}

template <int Dim, class Real>
void advance(sphns::Solver<Dim, Real>& s, int steps) {
  for (int i = 0; i < steps; ++i)
    s.step();
}

template <class Real>
::testing::AssertionResult same_bits(const std::vector<Real>& a, const std::vector<Real>& b) {
  if (a.size() != b.size())
    return ::testing::AssertionFailure() << "sizes " << a.size() << " and " << b.size();
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof(Real)) != 0) {
      return ::testing::AssertionFailure()
             << "entry " << i << ": " << a[i] << " and " << b[i] << " (diff " << a[i] - b[i] << ")";
    }
  }
  return ::testing::AssertionSuccess();
}

template <int Dim, class Real>
void expect_same_rates(const typename sphns::Solver<Dim, Real>::Rates& a,
                       const typename sphns::Solver<Dim, Real>::Rates& b, const std::string& what) {
  for (int k = 0; k < Dim; ++k)
    EXPECT_TRUE(same_bits(a.acceleration[k], b.acceleration[k])) << what << ", axis " << k;
  EXPECT_TRUE(same_bits(a.density_rate, b.density_rate)) << what << ", density rate";
}

template <int Dim, class Real>
void expect_same_state(const sphns::Solver<Dim, Real>& a, const sphns::Solver<Dim, Real>& b,
                       const std::string& what) {
  const auto& p = a.particles();
  const auto& q = b.particles();
  for (int k = 0; k < Dim; ++k) {
    EXPECT_TRUE(same_bits(p.position[k], q.position[k])) << what << ", position " << k;
    EXPECT_TRUE(same_bits(p.velocity[k], q.velocity[k])) << what << ", velocity " << k;
  }
  EXPECT_TRUE(same_bits(p.density, q.density)) << what << ", density";
  EXPECT_EQ(a.time(), b.time()) << what;
}

// The search and row configurations the rates are compared under.
struct ListCase {
  const char* name;
  Method method;
  bool sorted;
  double alpha;  // Verlet lists: rv = alpha 2h (buffered: the skin's pairs reach the loop)
};
const ListCase list_cases[] = {{"sorted-cells, sorted rows", Method::sorted_cells, true, 1.1},
                               {"sorted-cells, unsorted rows", Method::sorted_cells, false, 1.1},
                               {"cell-verlet buffered, sorted", Method::cell_verlet, true, 1.3},
                               {"verlet-list buffered, unsorted", Method::verlet_list, false, 1.3}};

template <class T>
class PairLoopSimd : public ::testing::Test {};
using AllConfigs =
    ::testing::Types<Config<2, float>, Config<2, double>, Config<3, float>, Config<3, double>>;
TYPED_TEST_SUITE(PairLoopSimd, AllConfigs);

TYPED_TEST(PairLoopSimd, RatesAreThePlainLoopsBitForBitOnEveryTarget) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  const auto targets = sphns::available_simd_targets();
  ASSERT_FALSE(targets.empty());
  for (const KernelKind kernel : {KernelKind::cubic_spline, KernelKind::wendland_c2}) {
    for (const ListCase& lc : list_cases) {
      const std::string what = std::string(to_string(kernel)) + ", " + lc.name;
      RunConfig c = small_case(Dim);
      c.sph.kernel = kernel;
      c.sph.sort_neighbours = lc.sorted;
      c.search.method = lc.method;
      c.search.alpha = lc.alpha;
      const auto plain_loop = [](SphParams& p) { p.simd_pair_loop = false; };
      // A state in motion: the column has started to fall, pairs approach (the artificial
      // viscosity acts) and the lowest rows press on the floor (the repulsion acts).
      auto reference = make_solver<Dim, Real>(c, plain_loop);
      advance(*reference, 40);
      std::ostringstream state(std::ios::binary);
      reference->save_state(state);
      const auto restored = [&](const std::function<void(SphParams&)>& edit) {
        auto s = make_solver<Dim, Real>(c, edit);
        std::istringstream in(state.str(), std::ios::binary);
        s->restore_state(in);
        return s;
      };
      const auto expected = restored(plain_loop)->rates();
      // The comparison sees both terms: without either, the rates change.
      const auto no_viscosity = restored([](SphParams& p) { p.viscosity_alpha = 0; })->rates();
      const auto no_repulsion = restored([](SphParams& p) { p.repulsion_strength = 0; })->rates();
      ASSERT_FALSE(same_bits(expected.acceleration[0], no_viscosity.acceleration[0])) << what;
      ASSERT_FALSE(same_bits(expected.acceleration[Dim - 1], no_repulsion.acceleration[Dim - 1]))
          << what;
      // One solver through every target: its layout, kept while the lists stay, must follow
      // the target's lane count.
      auto across = restored([](SphParams&) {});
      for (const auto& target : targets) {
        sphns::force_simd_target(target);
        expect_same_rates<Dim, Real>(across->rates(), expected, what + " on " + target + ", kept");
        auto simd = restored([](SphParams&) {});
        expect_same_rates<Dim, Real>(simd->rates(), expected, what + " on " + target);
        // Once more on the same object: the reused layout gives the same rates.
        expect_same_rates<Dim, Real>(simd->rates(), expected, what + " on " + target + ", again");
        sphns::reset_simd_target();
      }
    }
  }
}

TYPED_TEST(PairLoopSimd, TrajectoriesAreThePlainLoopsBitForBit) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  RunConfig c = small_case(Dim);
  // The variable step reads max_j |mu_ij| (not part of rates()), XSPH moves the particles.
  c.time.variable = true;
  c.search.method = Dim == 2 ? Method::sorted_cells : Method::cell_verlet;
  auto plain = make_solver<Dim, Real>(c, [](SphParams& p) { p.simd_pair_loop = false; });
  auto simd = make_solver<Dim, Real>(c, [](SphParams&) {});
  advance(*plain, 100);
  advance(*simd, 100);
  expect_same_state(*plain, *simd, "100 steps");
  EXPECT_GT(plain->time(), 0.0);
  EXPECT_NE(plain->time(), 100 * c.time.step);  // the step did vary
  const auto& t = simd->timers();
  EXPECT_GT(t.pair_loop, 0.0);
  EXPECT_LT(t.pair_loop, t.total);
}

TEST(PairLoopSimdThreads, OneAndTwoThreadsGiveTheSameBits) {
  RunConfig c = small_case(2);
  c.time.variable = true;
  auto one = make_solver<2, double>(c, [](SphParams& p) { p.threads = 1; });
  auto two = make_solver<2, double>(c, [](SphParams& p) { p.threads = 2; });
  advance(*one, 100);
  advance(*two, 100);
  expect_same_state(*one, *two, "1 and 2 threads");
}

TEST(PairLoopSimdParams, IsTheDefault) {
  EXPECT_TRUE(SphParams{}.simd_pair_loop);
}

}  // namespace
