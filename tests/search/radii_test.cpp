// A radius per point: every method that takes radii (brute-force, sorted-cells with the SIMD
// kernels on every target and the plain reference, sorted-verlet over moving points and
// changing radii, point sets) returns exactly the oracle's set for every rule, in 2D and 3D,
// float and double, open and periodic boxes, with radii exactly at a neighbour's distance and
// on cell faces; the other methods and bad radii are refused by name.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "sphns/core/error.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/point_sets.hpp"
#include "sphns/search/simd.hpp"
#include "test_support.hpp"

namespace sphns::test {
namespace {

constexpr RadiusRule all_rules[] = {RadiusRule::gather, RadiusRule::scatter, RadiusRule::max,
                                    RadiusRule::mean};

/// The oracle with a radius per point, written out: row i holds every j != i with the
/// (minimum-image) squared distance, summed axis by axis, below r_ij * r_ij, r_ij from the rule
/// (deliberately not the library's pair_radius).
template <int Dim, class Real>
std::vector<std::vector<Index>> radii_oracle(const Positions<Dim, Real>& p, RadiusRule rule,
                                             const Domain<Dim, Real>& domain = {}) {
  std::vector<std::vector<Index>> rows(p.moving());
  for (std::size_t i = 0; i < p.moving(); ++i) {
    for (std::size_t j = 0; j < p.size(); ++j) {
      const Real d2 = oracle_squared_distance(p, i, j, domain);
      const Real ri = p.radii[i], rj = p.radii[j];
      Real rij = ri;
      if (rule == RadiusRule::scatter)
        rij = rj;
      else if (rule == RadiusRule::max)
        rij = rj > ri ? rj : ri;
      else if (rule == RadiusRule::mean)
        rij = (ri + rj) / Real(2);
      if (j != i && d2 < rij * rij)
        rows[i].push_back(static_cast<Index>(j));
    }
  }
  return rows;
}

/// Random points in [0, 2)^Dim with radii log-uniform in [R/4, R], then, for a third of them,
/// both radii of a pair set to the pair's computed distance (at the bound of every rule: gather
/// and scatter through one radius, max and mean through both) or one ulp below it. Returns the
/// radii; the points are in `cloud`.
template <int Dim, class Real>
std::vector<Real> radii_at_the_bound(PointCloud<Dim, Real>& cloud, Real R, std::uint64_t seed) {
  cloud = uniform_random<Dim, Real>(Dim == 2 ? 700 : 900, Real(2), seed);
  const std::size_t n = cloud.size();
  for (auto& axis : cloud.coord)  // inside the periodic box [0, 2) in float too
    for (auto& x : axis)
      x = std::min(x, std::nextafter(Real(2), Real(0)));
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Real> r(n);
  for (auto& v : r)
    v = static_cast<Real>(double(R) * std::pow(4.0, u(rng) - 1.0));
  const auto p = cloud.positions();
  for (std::size_t i = 0; i + 1 < n; i += 3) {
    // The nearest of a few later points within reach.
    for (std::size_t j = i + 1; j < std::min(n, i + 60); ++j) {
      const Real d = std::sqrt(squared_distance(p, i, j));
      if (d <= R && d > 0) {
        r[i] = r[j] = (i / 3) % 2 ? d : std::nextafter(d, Real(0));
        break;
      }
    }
  }
  return r;
}

template <class C>
class Radii : public ::testing::Test {
 protected:
  void TearDown() override { reset_simd_target(); }
};
TYPED_TEST_SUITE(Radii, AllConfigs);

template <int Dim, class Real>
SearchParams<Dim, Real> params_for(Method method, Real R, RadiusRule rule, ListKind kind) {
  SearchParams<Dim, Real> p;
  p.method = method;
  p.radius = R;
  p.radius_rule = rule;
  p.list_kind = kind;
  p.verlet.skin = R / 4;
  p.threads = 2;
  return p;
}

TYPED_TEST(Radii, EveryMethodEqualsTheOracleForEveryRule) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  const R bound = R(0.25);
  PointCloud<D, R> cloud;
  const std::vector<R> radii = radii_at_the_bound<D, R>(cloud, bound, 11);
  auto pos = cloud.positions();
  pos.radii = radii;
  for (const RadiusRule rule : all_rules) {
    const auto rows = radii_oracle(pos, rule);
    ASSERT_GT(count_pairs(rows), pos.size());  // not a vacuous comparison
    for (const ListKind kind : {ListKind::full, ListKind::half}) {
      if (kind == ListKind::half && !is_symmetric(rule))
        continue;
      for (const Method m : {Method::brute_force, Method::sorted_cells, Method::sorted_verlet}) {
        for (const bool simd : {true, false}) {
          auto p = params_for<D, R>(m, bound, rule, kind);
          p.simd = simd;
          NeighbourList list;
          make_search(p)->find_neighbours(pos, list);
          EXPECT_EQ(compare_with_oracle(list, rows,
                                        describe(p) + " rule " + std::string(to_string(rule)) +
                                            (simd ? " simd" : " plain")),
                    0u);
        }
      }
    }
  }
}

TYPED_TEST(Radii, EverySimdTargetEqualsTheOracleInOpenAndPeriodicBoxes) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  const R bound = R(0.25);
  PointCloud<D, R> cloud;
  const std::vector<R> radii = radii_at_the_bound<D, R>(cloud, bound, 23);
  auto pos = cloud.positions();
  pos.radii = radii;
  Domain<D, R> periodic;
  periodic.box = Box<D, R>{};
  periodic.box->upper.fill(R(2));
  periodic.periodic.fill(true);
  for (const std::string& target : available_simd_targets()) {
    force_simd_target(target);
    for (const RadiusRule rule : all_rules) {
      for (const bool wraps : {false, true}) {
        const auto rows = wraps ? radii_oracle(pos, rule, periodic) : radii_oracle(pos, rule);
        for (const Method m : {Method::sorted_cells, Method::sorted_verlet}) {
          auto p = params_for<D, R>(m, bound, rule, ListKind::full);
          if (wraps)
            p.domain = periodic;
          NeighbourList list;
          make_search(p)->find_neighbours(pos, list);
          EXPECT_EQ(
              compare_with_oracle(list, rows,
                                  target + " " + describe(p) + " " + std::string(to_string(rule)) +
                                      (wraps ? " periodic" : " open")),
              0u);
        }
      }
    }
  }
}

TYPED_TEST(Radii, RowsDoNotDependOnTheThreads) {
  // Bit for bit, rows in their order (not sorted): the scatter rule's transpose runs on the
  // threads that scanned, each writing its part of every row.
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  const R bound = R(0.25);
  PointCloud<D, R> cloud;
  const std::vector<R> radii = radii_at_the_bound<D, R>(cloud, bound, 41);
  cloud.n_moving = cloud.size() - 9;  // the last points are sources only
  auto pos = cloud.positions();
  pos.radii = radii;
  for (const RadiusRule rule : all_rules) {
    for (const Method m : {Method::sorted_cells, Method::sorted_verlet}) {
      auto p = params_for<D, R>(m, bound, rule, ListKind::full);
      p.threads = 1;
      NeighbourList one;
      make_search(p)->find_neighbours(pos, one);
      ASSERT_GT(one.pair_count(), pos.size());
      for (const int threads : {2, 3, 5}) {
        p.threads = threads;
        NeighbourList many;
        make_search(p)->find_neighbours(pos, many);
        EXPECT_EQ(many, one) << describe(p) << " " << to_string(rule) << " threads " << threads;
      }
    }
  }
}

TYPED_TEST(Radii, RadiiOnCellFacesAndFixedSources) {
  // A dyadic lattice of spacing 1/8 with radii 1/8 and 1/4 (exact squares): every neighbour
  // distance is a multiple of the spacing, so pairs sit exactly at the cut-off and on the faces
  // of the cells (side R / 2 = 1/8, enlarged by ulps). The last points are sources only.
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  auto cloud = lattice<D, R>(D == 2 ? 20 : 8, R(0.125));
  cloud.n_moving = cloud.size() - 17;
  std::vector<R> radii(cloud.size());
  for (std::size_t i = 0; i < radii.size(); ++i)
    radii[i] = i % 3 == 0 ? R(0.25) : (i % 3 == 1 ? R(0.125) : R(0));
  auto pos = cloud.positions();
  pos.radii = radii;
  for (const RadiusRule rule : all_rules) {
    const auto rows = radii_oracle(pos, rule);
    for (const Method m : {Method::brute_force, Method::sorted_cells, Method::sorted_verlet}) {
      const auto p = params_for<D, R>(m, R(0.25), rule, ListKind::full);
      NeighbourList list;
      make_search(p)->find_neighbours(pos, list);
      EXPECT_EQ(compare_with_oracle(list, rows, describe(p) + " " + std::string(to_string(rule))),
                0u);
    }
  }
}

TYPED_TEST(Radii, SortedVerletFollowsMovingPointsAndGrowingRadii) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  const R bound = R(0.25);
  PointCloud<D, R> cloud;
  std::vector<R> radii = radii_at_the_bound<D, R>(cloud, bound, 31);
  for (auto& r : radii)
    r = std::min(r, R(0.2));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const RadiusRule rule : all_rules) {
    auto p = params_for<D, R>(Method::sorted_verlet, bound, rule, ListKind::full);
    auto search = make_search(p);
    PointCloud<D, R> moving = cloud;
    std::vector<R> r = radii;
    for (int step = 0; step < 12; ++step) {
      auto pos = moving.positions();
      pos.radii = r;
      NeighbourList list;
      search->find_neighbours(pos, list);
      EXPECT_EQ(
          compare_with_oracle(list, radii_oracle(pos, rule),
                              "step " + std::to_string(step) + " " + std::string(to_string(rule))),
          0u);
      // Small moves; radii grow by up to a tenth of the skin (every few steps a large jump).
      for (std::size_t i = 0; i < moving.size(); ++i) {
        for (int k = 0; k < D; ++k)
          moving.coord[k][i] += static_cast<R>(0.004 * u(rng));
        const double grow = step % 5 == 4 ? 0.03 : 0.006;
        r[i] = std::clamp(static_cast<R>(r[i] + grow * (0.6 + 0.4 * u(rng))), R(0), bound);
      }
    }
    EXPECT_LT(search->stats().full_rebuilds, 12u) << "the lists were never reused";
    EXPECT_GT(search->stats().full_rebuilds, 1u) << "growing radii never forced a rebuild";
  }
}

TYPED_TEST(Radii, PointSetsTakeRadiiPerSet) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  const R bound = R(0.25);
  PointCloud<D, R> cloud;
  const std::vector<R> radii = radii_at_the_bound<D, R>(cloud, bound, 41);
  auto all = cloud.positions();
  all.radii = radii;
  const std::size_t split = cloud.size() / 3;  // set 0: [0, split), set 1: the rest
  for (const RadiusRule rule : {RadiusRule::gather, RadiusRule::mean}) {
    const auto rows = radii_oracle(all, rule);
    PointSets<D, R> sets(params_for<D, R>(Method::sorted_cells, bound, rule, ListKind::full));
    std::array<AxisView<R>, D> a, b;
    for (int k = 0; k < D; ++k) {
      a[k] = std::span<const R>(cloud.coord[k]).subspan(0, split);
      b[k] = std::span<const R>(cloud.coord[k]).subspan(split);
    }
    const std::span<const R> ra = std::span<const R>(radii).subspan(0, split);
    const std::span<const R> rb = std::span<const R>(radii).subspan(split);
    sets.add_set(a, ra);
    sets.add_set(b, rb);
    sets.find_neighbours();
    std::size_t bad = 0;
    for (std::size_t q = 0; q < 2; ++q) {
      for (std::size_t s = 0; s < 2; ++s) {
        NeighbourList l = sets.neighbours(q, s);
        l.sort_rows();
        for (std::size_t i = 0; i < l.size(); ++i) {
          std::vector<Index> expected;
          const std::size_t gi = q == 0 ? i : i + split;
          for (const Index j : rows[gi]) {
            const bool in_s = s == 0 ? j < split : j >= split;
            if (in_s)
              expected.push_back(static_cast<Index>(s == 0 ? j : j - split));
          }
          const auto got = l.neighbours(i);
          bad += std::vector<Index>(got.begin(), got.end()) != expected;
        }
      }
    }
    EXPECT_EQ(bad, 0u) << to_string(rule);
  }
  // Radii for one set only: refused by name.
  PointSets<D, R> mixed(
      params_for<D, R>(Method::sorted_cells, bound, RadiusRule::gather, ListKind::full));
  std::array<AxisView<R>, D> a;
  for (int k = 0; k < D; ++k)
    a[k] = cloud.coord[k];
  mixed.add_set(a, radii);
  mixed.add_set(a);
  try {
    mixed.find_neighbours();
    ADD_FAILURE() << "mixed radii accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("point set 1 has no radii"), std::string::npos)
        << e.what();
  }
}

template <class Error, int D, class R>
std::string error_of(const SearchParams<D, R>& p, const Positions<D, R>& pos) {
  try {
    NeighbourList list;
    make_search(p)->find_neighbours(pos, list);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TYPED_TEST(Radii, BadRadiiAndMethodsWithoutRadiiAreRefusedByName) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  auto cloud = uniform_random<D, R>(50, R(1), 3);
  std::vector<R> radii(cloud.size(), R(0.1));
  auto pos = cloud.positions();
  pos.radii = radii;
  for (const Method m :
       {Method::verlet_list, Method::cell_list, Method::cell_verlet, Method::auto_tune}) {
    auto p = params_for<D, R>(m, R(0.2), RadiusRule::gather, ListKind::full);
    EXPECT_NE(error_of<InvalidParameter>(p, pos).find("takes no radius per point"),
              std::string::npos)
        << to_string(m);
  }
  const auto p = params_for<D, R>(Method::sorted_cells, R(0.2), RadiusRule::gather, ListKind::full);
  auto half = params_for<D, R>(Method::sorted_cells, R(0.2), RadiusRule::scatter, ListKind::half);
  EXPECT_NE(error_of<InvalidParameter>(half, pos).find("half lists need a symmetric radius rule"),
            std::string::npos);
  radii[7] = R(0.375);
  EXPECT_NE(error_of<InvalidInput>(p, pos).find("particle 7 has the radius 0.375"),
            std::string::npos)
      << error_of<InvalidInput>(p, pos);
  radii[7] = R(-1);
  EXPECT_NE(error_of<InvalidInput>(p, pos).find("particle 7 has the radius -1"), std::string::npos);
  radii[7] = std::numeric_limits<R>::quiet_NaN();
  EXPECT_NE(error_of<InvalidInput>(p, pos).find("particle 7 has the radius nan"),
            std::string::npos);
  radii.pop_back();
  pos.radii = radii;
  EXPECT_NE(error_of<InvalidInput>(p, pos).find("radii for 50 particles"), std::string::npos);
}

TEST(RadiusRule, NamesRoundTrip) {
  for (const RadiusRule rule : all_rules)
    EXPECT_EQ(parse_radius_rule(to_string(rule)), rule);
  EXPECT_THROW((void)parse_radius_rule("min"), InvalidParameter);
}

}  // namespace
}  // namespace sphns::test
