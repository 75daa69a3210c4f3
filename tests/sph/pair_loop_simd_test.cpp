// The SIMD pair loop (src/sph/pair_loop_simd.cpp) against the plain loops, its references: the
// rates bit for bit on every compiled SIMD target, 2D and 3D, float and double, both kernels,
// sorted and unsorted rows, exact and buffered lists; whole trajectories bit for bit; and the
// same bits on 1 and 2 threads. The same for the options' loop (pair_loop<true>): dummy walls
// free- and no-slip, laminar viscosity, both density diffusions, shifting, periodic axes and a
// body force.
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
#include "sphns/run/run.hpp"
#include "sphns/run/run_config.hpp"
#include "sphns/search/simd.hpp"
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
  const auto cloud = sphns::make_dam_break<Dim, Real>(c.dam_break_geometry());
  SphParams sp = c.sph_params();
  edit(sp);
  double top = 0;
  for (std::size_t i = 0; i < cloud.n_moving; ++i)
    top = std::max(top, double(cloud.coord[Dim - 1][i]));
  auto particles = sphns::make_hydrostatic_particles(cloud, sp, top + 0.5 * c.geometry.spacing);
  sphns::SolverDomain<Dim, Real> domain;  // nothing leaves it in these few steps
  domain.box.lower.fill(Real(-10));
  domain.box.upper.fill(Real(10));
  return std::make_unique<sphns::Solver<Dim, Real>>(std::move(particles), sp, c.time,
                                                    c.search_params<Dim, Real>(), domain);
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
      const auto no_viscosity = restored([](SphParams& p) { p.viscosity = 0; })->rates();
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

// The options of pair_loop<true>, each configuration with the edit that takes its last option
// away (the comparison must see that option: without it the rates change).
struct OptionCase {
  const char* name;
  std::function<void(RunConfig&)> with;
  std::function<void(RunConfig&)> without_last;
};
void dummy_no_slip(RunConfig& c) {
  c.sph.boundary = sphns::BoundaryModel::dummy;
  c.sph.wall = sphns::WallCondition::no_slip;
}
const OptionCase option_cases[] = {
    {"dummy free-slip", [](RunConfig& c) { c.sph.boundary = sphns::BoundaryModel::dummy; },
     [](RunConfig&) {}},
    {"dummy no-slip", dummy_no_slip,
     [](RunConfig& c) { c.sph.boundary = sphns::BoundaryModel::dummy; }},
    {"dummy no-slip, laminar",
     [](RunConfig& c) {
       dummy_no_slip(c);
       c.sph.viscosity_model = sphns::ViscosityModel::laminar;
       c.sph.kinematic_viscosity = 0.05;
     },
     dummy_no_slip},
    {"dummy no-slip, Molteni",
     [](RunConfig& c) {
       dummy_no_slip(c);
       c.sph.density_diffusion = sphns::DensityDiffusion::molteni;
     },
     dummy_no_slip},
    {"dummy free-slip, Fourtakas, shifting",
     [](RunConfig& c) {
       c.sph.boundary = sphns::BoundaryModel::dummy;
       c.sph.shifting = 2;
       c.sph.density_diffusion = sphns::DensityDiffusion::fourtakas;
     },
     [](RunConfig& c) {
       c.sph.boundary = sphns::BoundaryModel::dummy;
       c.sph.shifting = 2;
     }},
    {"repulsive, laminar, body force",
     [](RunConfig& c) {
       c.sph.viscosity_model = sphns::ViscosityModel::laminar;
       c.sph.body_acceleration_x = 3;
     },
     [](RunConfig& c) { c.sph.viscosity_model = sphns::ViscosityModel::laminar; }},
};

// A state in motion: `c` advanced 40 steps by the plain loop, saved.
template <int Dim, class Real>
std::string state_in_motion(const RunConfig& c) {
  auto reference = make_solver<Dim, Real>(c, [](SphParams& p) { p.simd_pair_loop = false; });
  advance(*reference, 40);
  std::ostringstream state(std::ios::binary);
  reference->save_state(state);
  return state.str();
}

// Rates of the saved `state` through every target against the plain options' loop.
template <int Dim, class Real>
void expect_options_rates(const RunConfig& c, const RunConfig& without, const std::string& state,
                          const std::string& what) {
  const auto plain_loop = [](SphParams& p) { p.simd_pair_loop = false; };
  const auto restored = [&](const RunConfig& config, const std::function<void(SphParams&)>& edit) {
    auto s = make_solver<Dim, Real>(config, edit);
    std::istringstream in(state, std::ios::binary);
    s->restore_state(in);
    return s;
  };
  const auto expected = restored(c, plain_loop)->rates();
  const auto other = restored(without, plain_loop)->rates();
  bool differs = false;
  for (int k = 0; k < Dim; ++k)
    differs = differs || !same_bits(expected.acceleration[k], other.acceleration[k]);
  differs = differs || !same_bits(expected.density_rate, other.density_rate);
  ASSERT_TRUE(differs) << what << ": the last option changes nothing";
  for (const auto& target : sphns::available_simd_targets()) {
    sphns::force_simd_target(target);
    auto simd = restored(c, [](SphParams&) {});
    expect_same_rates<Dim, Real>(simd->rates(), expected, what + " on " + target);
    sphns::reset_simd_target();
  }
}

TYPED_TEST(PairLoopSimd, OptionsRatesAreThePlainOptionsLoopsBitForBitOnEveryTarget) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (const OptionCase& oc : option_cases) {
    std::string state;  // one state per option set, for both row orders (saves time under ASan)
    for (const bool sorted : {true, false}) {
      RunConfig c = small_case(Dim);
      c.sph.sort_neighbours = sorted;
      c.search.method = Method::cell_verlet;
      c.search.alpha = 1.2;  // buffered lists: the skin's pairs reach the loop
      RunConfig without = c;
      oc.with(c);
      oc.without_last(without);
      c.validate();
      without.validate();
      if (state.empty())
        state = state_in_motion<Dim, Real>(c);
      expect_options_rates<Dim, Real>(c, without, state,
                                      std::string(oc.name) + (sorted ? ", sorted" : ", unsorted"));
    }
  }
}

TYPED_TEST(PairLoopSimd, OptionsTrajectoriesAreThePlainOptionsLoopsBitForBit) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  RunConfig c = small_case(Dim);
  c.time.variable = true;
  dummy_no_slip(c);
  c.sph.density_diffusion = sphns::DensityDiffusion::fourtakas;
  c.sph.shifting = 2;  // moves the particles by grad C (not part of rates())
  c.validate();
  auto plain = make_solver<Dim, Real>(c, [](SphParams& p) { p.simd_pair_loop = false; });
  auto simd = make_solver<Dim, Real>(c, [](SphParams&) {});
  advance(*plain, 100);
  advance(*simd, 100);
  expect_same_state(*plain, *simd, "100 steps, dummy no-slip walls, Fourtakas, shifting");
  const auto& p = simd->particles();
  // The floor under the column carries the extrapolated hydrostatic pressure.
  EXPECT_GT(*std::max_element(p.pressure.begin() + static_cast<std::ptrdiff_t>(p.n_fluid),
                              p.pressure.end()),
            Real(0));
}

// The periodic flows (2D, double: make_case_solver), periodic axes wrapped in the loop: the
// Taylor-Green vortex (both axes, laminar, shifting) and the Poiseuille flow (x, dummy walls,
// laminar, body force).
TEST(PairLoopSimdOptions, PeriodicFlowsAreThePlainOptionsLoopsBitForBit) {
  const std::vector<std::string> taylor_green = {"case.name=taylor-green",
                                                 "case.spacing=0.05",
                                                 "sph.gravity=0",
                                                 "sph.kernel=wendland-c2",
                                                 "sph.h_factor=2",
                                                 "sph.viscosity_model=laminar",
                                                 "sph.kinematic_viscosity=0.01",
                                                 "sph.background_pressure=1000",
                                                 "sph.shifting=10",
                                                 "time.variable=true"};
  const std::vector<std::string> poiseuille = {"case.name=poiseuille",
                                               "case.length=0.001",
                                               "case.spacing=1e-4",
                                               "sph.gravity=0",
                                               "sph.body_acceleration_x=0.0001",
                                               "sph.viscosity_model=laminar",
                                               "sph.kinematic_viscosity=1e-6",
                                               "sph.boundary=dummy",
                                               "sph.wall=no-slip",
                                               "sph.xsph=0",
                                               "time.variable=true"};
  for (const auto& sets : {taylor_green, poiseuille}) {
    SCOPED_TRACE(sets.front());
    const RunConfig c = sphns::load_run_config(std::nullopt, sets);
    auto simd = sphns::make_case_solver<2>(c);
    SphParams sp = simd->sph_params();
    sp.simd_pair_loop = false;
    sphns::Solver<2, double> plain(simd->particles(), sp, simd->time_params(), c.search_params<2>(),
                                   simd->domain());
    advance(plain, 60);
    advance(*simd, 60);
    expect_same_state(plain, *simd, sets.front() + ", 60 steps");
    EXPECT_GT(plain.time(), 0.0);
  }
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
