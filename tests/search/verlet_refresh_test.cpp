// Verlet refresh policies over many steps of motion: `safe` never misses a neighbour; the
// paper's Eq. 3 criterion provably can, shown on a constructed head-on approach.
#include <gtest/gtest.h>

#include <random>

#include "sphns/search/neighbour_search.hpp"
#include "test_support.hpp"

namespace sphns::test {
namespace {

template <class C>
class VerletRefresh : public ::testing::Test {};
TYPED_TEST_SUITE(VerletRefresh, AllConfigs);

/// Missed pairs (oracle entries the list lacks) and extra entries over `steps` steps of random
/// motion, and the number of full rebuilds.
template <int Dim, class Real>
struct MotionResult {
  std::size_t missed = 0, extra = 0;
  std::uint64_t rebuilds = 0, refreshed = 0;
};

template <int Dim, class Real>
MotionResult<Dim, Real> run_random_motion(const SearchParams<Dim, Real>& params, int steps,
                                          std::uint64_t seed) {
  auto cloud = uniform_random<Dim, Real>(Dim == 2 ? 800 : 1000, Real(Dim == 2 ? 5 : 2.6), seed);
  cloud.n_moving = cloud.size() * 4 / 5;  // the rest are fixed "boundary" particles
  std::mt19937_64 rng(seed + 1);
  std::normal_distribution<double> velocity(0.0, 1.0);
  // Per-particle velocities so that particles really cross each other's skins.
  std::array<std::vector<double>, Dim> v;
  for (int k = 0; k < Dim; ++k) {
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      v[k].push_back(i < cloud.n_moving ? velocity(rng) : 0.0);
    }
  }
  const double dt = 0.004 * double(params.radius);
  auto search = make_search(params);
  MotionResult<Dim, Real> r;
  NeighbourList list;
  for (int s = 0; s < steps; ++s) {
    search->find_neighbours(cloud.positions(), list);
    list.sort_rows();
    const auto rows = oracle(cloud.positions(), params.radius);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto got = list.neighbours(i);
      std::vector<Index> have(got.begin(), got.end());
      std::vector<Index> missing, extra;
      std::set_difference(rows[i].begin(), rows[i].end(), have.begin(), have.end(),
                          std::back_inserter(missing));
      std::set_difference(have.begin(), have.end(), rows[i].begin(), rows[i].end(),
                          std::back_inserter(extra));
      r.missed += missing.size();
      r.extra += extra.size();
    }
    for (int k = 0; k < Dim; ++k) {
      for (std::size_t i = 0; i < cloud.n_moving; ++i) {
        cloud.coord[k][i] = static_cast<Real>(cloud.coord[k][i] + v[k][i] * dt);
      }
    }
  }
  r.rebuilds = search->stats().full_rebuilds;
  r.refreshed = search->stats().refreshed_particles;
  return r;
}

/// `method` at radius rc with a skin (the safe policy unless told otherwise).
template <int Dim, class Real>
SearchParams<Dim, Real> verlet_params(Method method, double rc, double skin) {
  SearchParams<Dim, Real> p;
  p.method = method;
  p.radius = static_cast<Real>(rc);
  p.verlet.skin = static_cast<Real>(skin);
  return p;
}

TYPED_TEST(VerletRefresh, SafePolicyNeverMissesANeighbour) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (Method m : {Method::verlet_list, Method::cell_verlet, Method::sorted_verlet}) {
    for (double skin : {0.05, 0.2}) {
      SearchParams<Dim, Real> p;
      p.method = m;
      p.radius = Real(0.4);
      p.verlet.skin = static_cast<Real>(skin * 0.4);
      p.verlet.refresh = RefreshPolicy::safe;
      const auto r = run_random_motion(p, 40, 3);
      EXPECT_EQ(r.missed, 0u) << to_string(m) << " skin " << skin;
      EXPECT_EQ(r.extra, 0u) << to_string(m) << " skin " << skin;
      EXPECT_GT(r.rebuilds, 1u) << "the motion must trigger rebuilds";
      EXPECT_LT(r.rebuilds, 40u) << "the lists must be reused between rebuilds";
    }
  }
}

// The safe criterion's second bound (VerletState::decide): particles that move together keep
// their lists however far they travel (2 max |D| = 0.44 is past the skin, 0.1, but the relative
// displacements are rounding), and one particle leaving the block by more than the skin
// triggers a rebuild. Exact against the oracle at every step.
TYPED_TEST(VerletRefresh, SafePolicyKeepsTheListsOfATranslatingBlock) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (Method m : {Method::verlet_list, Method::cell_verlet, Method::sorted_verlet}) {
    auto cloud = uniform_random<Dim, Real>(Dim == 2 ? 600 : 800, Real(Dim == 2 ? 4 : 2.2), 5);
    const auto p = verlet_params<Dim, Real>(m, 0.4, 0.1);
    auto search = make_search(p);
    NeighbourList list;
    const auto exact = [&](const char* when) {
      search->find_neighbours(cloud.positions(), list);
      list.sort_rows();
      const auto rows = oracle(cloud.positions(), p.radius);
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const auto got = list.neighbours(i);
        ASSERT_EQ(std::vector<Index>(got.begin(), got.end()), rows[i])
            << to_string(m) << ", " << when << ", row " << i;
      }
    };
    for (int s = 0; s < 10; ++s) {  // 9 x 0.0245: |D| = 0.22, 2 |D| = 0.44 < rl = 0.5
      exact("translated block");
      for (int k = 0; k < Dim; ++k) {
        for (auto& x : cloud.coord[k])
          x += Real(k == 0 ? 0.02 : 0.01);
      }
    }
    EXPECT_EQ(search->stats().full_rebuilds, 1u) << to_string(m);
    cloud.coord[0][7] += Real(0.11);  // one particle moves by more than the skin
    exact("one particle moved out");
    EXPECT_EQ(search->stats().full_rebuilds, 2u) << to_string(m);
  }
}

TYPED_TEST(VerletRefresh, CellListFollowsMotionExactly) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (CellUpdate u : {CellUpdate::incremental, CellUpdate::rebuild}) {
    for (double cell : {0.5, 1.0}) {
      SearchParams<Dim, Real> p;
      p.method = Method::cell_list;
      p.radius = Real(0.4);
      p.grid.update = u;
      p.grid.cell_size = static_cast<Real>(cell * 0.4);
      const auto r = run_random_motion(p, 30, 8);
      EXPECT_EQ(r.missed + r.extra, 0u) << to_string(u) << " cell " << cell;
    }
  }
}

/// Two particles approaching head-on from just outside rv: each travels less than a * skin =
/// 0.75 skin before they are closer than rc, so the paper's per-particle criterion refreshes
/// neither list and the pair is missed; the safe criterion rebuilds in time.
template <int Dim, class Real>
std::size_t head_on_misses(Method method, RefreshPolicy policy, std::uint64_t* rebuilds) {
  const Real rc = Real(1), skin = Real(0.25);
  PointCloud<Dim, Real> c;
  std::array<Real, Dim> a{}, b{};
  a.fill(Real(2));
  b.fill(Real(2));
  b[0] = Real(2) + rc + skin + Real(0.01);  // just outside rv
  c.push_back(a);
  c.push_back(b);
  c.n_moving = 2;
  SearchParams<Dim, Real> p;
  p.method = method;
  p.radius = rc;
  p.verlet.skin = skin;
  p.verlet.refresh = policy;
  auto search = make_search(p);
  NeighbourList list;
  std::size_t missed = 0;
  const Real step = Real(0.01);
  for (int s = 0; s < 18; ++s) {  // each travels 0.17 < 0.75 * 0.25 = 0.1875
    search->find_neighbours(c.positions(), list);
    const auto rows = oracle(c.positions(), rc);
    for (std::size_t i = 0; i < 2; ++i) {
      missed += rows[i].size() - std::min(rows[i].size(), list.neighbours(i).size());
    }
    c.coord[0][0] += step;
    c.coord[0][1] -= step;
  }
  *rebuilds = search->stats().full_rebuilds;
  return missed;
}

TYPED_TEST(VerletRefresh, PaperPolicyMissesAHeadOnApproachSafePolicyDoesNot) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (Method m : {Method::verlet_list, Method::cell_verlet}) {
    std::uint64_t rebuilds = 0;
    const std::size_t paper = head_on_misses<Dim, Real>(m, RefreshPolicy::paper, &rebuilds);
    EXPECT_GT(paper, 0u) << to_string(m) << ": the paper's criterion should miss the pair";
    EXPECT_EQ(rebuilds, 1u) << "only the initial build";
    const std::size_t safe = head_on_misses<Dim, Real>(m, RefreshPolicy::safe, &rebuilds);
    EXPECT_EQ(safe, 0u) << to_string(m);
    EXPECT_GE(rebuilds, 2u);
  }
}

TYPED_TEST(VerletRefresh, PaperPolicyRefreshesOnlyTheParticlesThatTravelled) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto cloud = uniform_random<Dim, Real>(400, Real(3), 12);
  SearchParams<Dim, Real> p;
  p.method = Method::cell_verlet;
  p.radius = Real(0.3);
  p.verlet.skin = Real(0.1);
  p.verlet.refresh = RefreshPolicy::paper;
  auto search = make_search(p);
  NeighbourList list;
  search->find_neighbours(cloud.positions(), list);
  const auto after_build = search->stats().refreshed_particles;
  EXPECT_EQ(after_build, cloud.size());
  // Move particles 0..9 by 0.08 per step (>= 0.75 * 0.1 after one step): exactly those refresh.
  for (std::size_t i = 0; i < 10; ++i)
    cloud.coord[0][i] += Real(0.08);
  search->find_neighbours(cloud.positions(), list);
  EXPECT_EQ(search->stats().refreshed_particles - after_build, 10u);
  EXPECT_EQ(search->stats().full_rebuilds, 1u);
  // Their own rows are exact again (the paper's refresh uses current surrounding particles).
  const auto rows = oracle(cloud.positions(), p.radius);
  list.sort_rows();
  for (std::size_t i = 0; i < 10; ++i) {
    const auto got = list.neighbours(i);
    EXPECT_EQ(std::vector<Index>(got.begin(), got.end()), rows[i]) << i;
  }
}

TYPED_TEST(VerletRefresh, ParticleCountChangeForcesARebuild) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto cloud = uniform_random<Dim, Real>(300, Real(2), 4);
  for (Method m : {Method::verlet_list, Method::cell_verlet, Method::cell_list}) {
    const auto p = verlet_params<Dim, Real>(m, 0.3, 0.05);
    auto search = make_search(p);
    NeighbourList list;
    auto c = cloud;
    search->find_neighbours(c.positions(), list);
    for (int k = 0; k < Dim; ++k)
      c.coord[k].resize(200);  // particles removed
    c.n_moving = 150;
    search->find_neighbours(c.positions(), list);
    EXPECT_EQ(compare_with_oracle(list, oracle(c.positions(), p.radius), "shrunk"), 0u);
  }
}

}  // namespace
}  // namespace sphns::test
