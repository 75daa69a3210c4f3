// Tests of two issue-5 helpers of the search library: the space-filling-curve ordering used
// by the solver's particle reordering, and update_potential_lists (the Verlet lists without
// the exact filter, for callers that cut at rc themselves).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "sphns/core/error.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/spatial_order.hpp"
#include "test_support.hpp"

namespace sphns::test {
namespace {

TEST(MortonCode, InterleavesTheAxesBitByBit) {
  EXPECT_EQ(morton_code<2>({1, 0}), 1u);
  EXPECT_EQ(morton_code<2>({0, 1}), 2u);
  EXPECT_EQ(morton_code<2>({3, 3}), 15u);
  EXPECT_EQ(morton_code<2>({5, 0}), 0b10001u);
  EXPECT_EQ(morton_code<2>({0xffffffffU, 0xffffffffU}), ~std::uint64_t{0});
  EXPECT_EQ(morton_code<3>({1, 0, 0}), 1u);
  EXPECT_EQ(morton_code<3>({0, 1, 0}), 2u);
  EXPECT_EQ(morton_code<3>({0, 0, 1}), 4u);
  EXPECT_EQ(morton_code<3>({2, 0, 0}), 8u);
  constexpr std::uint32_t top = (1U << 21) - 1;
  EXPECT_EQ(morton_code<3>({top, top, top}), (std::uint64_t{1} << 63) - 1);
}

template <class T>
class SpatialOrder : public ::testing::Test {};
TYPED_TEST_SUITE(SpatialOrder, AllConfigs);

TYPED_TEST(SpatialOrder, IsAStablePermutationAlongTheCurve) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  const auto cloud = uniform_random<Dim, Real>(3000, Real(5), 11);
  const auto p = cloud.positions();
  const Real side = Real(0.4);
  for (const auto curve : {SpatialCurve::z_order, SpatialCurve::cell_rows}) {
    SCOPED_TRACE(std::string(to_string(curve)));
    std::vector<Index> order;
    spatial_order(p, 100, 2900, side, curve, order);
    ASSERT_EQ(order.size(), 2800u);
    std::vector<Index> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    std::vector<Index> expected(2800);
    std::iota(expected.begin(), expected.end(), Index{100});
    EXPECT_EQ(sorted, expected);
    // Recompute each particle's key independently: keys never decrease along the order, and
    // within one key the input order is kept.
    std::array<double, Dim> lo;
    std::array<std::uint64_t, Dim> extent;
    for (int k = 0; k < Dim; ++k) {
      const AxisView<Real> x = p.coord[k].part(100, 2800);
      lo[k] = *std::min_element(x.begin(), x.end());
      const double hi = *std::max_element(x.begin(), x.end());
      extent[k] = static_cast<std::uint64_t>(std::floor((hi - lo[k]) / double(side))) + 1;
    }
    auto key = [&](Index i) {
      std::uint32_t cell[Dim];
      std::uint64_t rows = 0;
      for (int k = 0; k < Dim; ++k) {
        cell[k] = static_cast<std::uint32_t>(std::floor((double(p.coord[k][i]) - lo[k]) / side));
        rows = rows * extent[k] + cell[k];
      }
      return curve == SpatialCurve::z_order ? morton_code<Dim>(cell) : rows;
    };
    for (std::size_t s = 1; s < order.size(); ++s) {
      const auto a = key(order[s - 1]), b = key(order[s]);
      ASSERT_LE(a, b) << "at place " << s;
      if (a == b) {
        ASSERT_LT(order[s - 1], order[s]) << "stable within a cell, at place " << s;
      }
    }
  }
}

TEST(SpatialOrder, RejectsBadRangesSidesAndCoordinates) {
  auto cloud = uniform_random<2, double>(50, 1.0, 3);
  std::vector<Index> order;
  EXPECT_THROW(spatial_order(cloud.positions(), 10, 5, 0.1, SpatialCurve::z_order, order),
               InvalidParameter);
  EXPECT_THROW(spatial_order(cloud.positions(), 0, 51, 0.1, SpatialCurve::z_order, order),
               InvalidParameter);
  EXPECT_THROW(spatial_order(cloud.positions(), 0, 50, 0.0, SpatialCurve::z_order, order),
               InvalidParameter);
  EXPECT_THROW(spatial_order(cloud.positions(), 0, 50, std::numeric_limits<double>::infinity(),
                             SpatialCurve::cell_rows, order),
               InvalidParameter);
  cloud.coord[1][7] = std::numeric_limits<double>::quiet_NaN();
  try {
    spatial_order(cloud.positions(), 0, 50, 0.1, SpatialCurve::cell_rows, order);
    FAIL() << "NaN accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("particle 7"), std::string::npos) << e.what();
  }
  // An empty range is fine; a far outlier only coarsens the order (clamped), never fails.
  spatial_order(cloud.positions(), 20, 20, 0.1, SpatialCurve::z_order, order);
  EXPECT_TRUE(order.empty());
  cloud.coord[1][7] = 1e30;
  spatial_order(cloud.positions(), 0, 50, 1e-6, SpatialCurve::z_order, order);
  EXPECT_EQ(order.size(), 50u);
  EXPECT_TRUE(parse_spatial_curve("cells").has_value());
  EXPECT_FALSE(parse_spatial_curve("hilbert").has_value());
}

template <class T>
class PotentialLists : public ::testing::Test {};
TYPED_TEST_SUITE(PotentialLists, AllConfigs);

// update_potential_lists() must leave rows whose entries within rc, in their order, are exactly
// what find_neighbours returns: checked against a twin search object fed the same positions,
// over moving particles (so that lists are reused and rebuilt), and against the oracle.
TYPED_TEST(PotentialLists, CutAtTheRadiusEqualFindNeighbours) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto cloud = clustered<Dim, Real>(1500, 21);
  cloud.n_moving = cloud.size() - 200;  // the last 200 are fixed sources
  const Real rc = Real(Dim == 2 ? 0.35 : 0.3);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> kick(0.0, 0.004);
  struct Case {
    Method method;
    RefreshPolicy refresh;
  };
  for (const Case m : {Case{Method::verlet_list, RefreshPolicy::safe},
                       Case{Method::verlet_list, RefreshPolicy::paper},
                       Case{Method::cell_verlet, RefreshPolicy::safe},
                       Case{Method::cell_verlet, RefreshPolicy::paper},
                       Case{Method::sorted_verlet, RefreshPolicy::safe}}) {
    SCOPED_TRACE(std::string(to_string(m.method)) + " " + std::string(to_string(m.refresh)));
    SearchParams<Dim, Real> params;
    params.method = m.method;
    params.radius = rc;
    params.verlet.skin = Real(0.2) * rc;
    params.verlet.refresh = m.refresh;
    auto buffered = make_search(params);
    auto filtered = make_search(params);
    ASSERT_TRUE(buffered->has_potential_lists());
    auto moving = cloud;
    NeighbourList exact;
    std::uint64_t changes = 0;
    for (int step = 0; step < 25; ++step) {
      for (int k = 0; k < Dim; ++k) {
        for (std::size_t i = 0; i < moving.n_moving; ++i)
          moving.coord[k][i] += static_cast<Real>(kick(rng));
      }
      const auto p = moving.positions();
      changes += buffered->update_potential_lists(p) ? 1 : 0;
      filtered->find_neighbours(p, exact);
      const NeighbourList& potential = *buffered->potential_list();
      NeighbourList cut;
      cut.clear(ListKind::full);
      for (std::size_t i = 0; i < potential.size(); ++i) {
        for (const Index j : potential.neighbours(i)) {
          if (squared_distance(p, i, j) < rc * rc)
            cut.indices.push_back(j);
        }
        cut.close_row();
      }
      ASSERT_EQ(cut, exact) << "step " << step;  // same pairs, same order
      if (m.refresh == RefreshPolicy::safe) {
        ASSERT_EQ(compare_with_oracle(cut, oracle(p, rc), "cut potential lists"), 0u);
      }
    }
    EXPECT_GT(changes, 1u);   // rebuilt more than once ...
    EXPECT_LT(changes, 25u);  // ... and reused in between
    EXPECT_EQ(buffered->stats().searches, 25u);
  }
}

TEST(PotentialLists, MethodsWithoutListsSayWhy) {
  SearchParams<2, double> params;
  params.method = Method::cell_list;
  params.radius = 0.1;
  auto search = make_search(params);
  EXPECT_FALSE(search->has_potential_lists());
  const auto cloud = uniform_random<2, double>(10, 1.0, 1);
  try {
    (void)search->update_potential_lists(cloud.positions());
    FAIL() << "cell-list has no potential lists";
  } catch (const InvalidParameter& e) {
    EXPECT_NE(std::string(e.what()).find("cell-list"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sphns::test
