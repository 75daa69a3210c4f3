// The defaults a user meets first: Positions::n_moving (every point a query unless told
// otherwise; an explicit 0 still means no queries) and SearchParams::method (sorted-cells).
#include <gtest/gtest.h>

#include <cstddef>
#include <string>
#include <vector>

#include "sphns/core/error.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/params.hpp"
#include "sphns/search/positions.hpp"
#include "test_support.hpp"

namespace sphns::test {
namespace {

constexpr double kRadius = 0.1;

/// 400 points uniform in the unit square (fixed seed), as plain arrays, the user's own.
struct Points {
  std::vector<double> x, y;
  Points() {
    const auto cloud = uniform_random<2, double>(400, 1.0, 17);
    x = cloud.coord[0];
    y = cloud.coord[1];
  }
};

/// Every method, with the options those that need one require.
SearchParams<2, double> params_for(Method m, ListKind kind = ListKind::full) {
  SearchParams<2, double> p;
  p.method = m;
  p.radius = kRadius;
  p.list_kind = kind;
  p.verlet.skin = kRadius / 4;
  return p;
}

TEST(PositionsDefaults, EveryPointIsAQueryUnlessToldOtherwise) {
  const Points pts;
  const Positions<2, double> pos{{pts.x, pts.y}};
  EXPECT_EQ(pos.n_moving, all_moving);
  EXPECT_EQ(pos.moving(), pts.x.size());
  Positions<2, double> none{{pts.x, pts.y}, 0};
  EXPECT_EQ(none.moving(), 0u);
  Positions<2, double> some{{pts.x, pts.y}, 7};
  EXPECT_EQ(some.moving(), 7u);
  Positions<2, double> empty;
  EXPECT_EQ(empty.moving(), 0u);  // no points: no queries, whatever the default
}

TEST(PositionsDefaults, TheDefaultGivesARowForEveryPointWithEveryMethod) {
  const Points pts;
  const Positions<2, double> pos{{pts.x, pts.y}};  // n_moving not given
  Positions<2, double> explicit_all{{pts.x, pts.y}, pts.x.size()};
  const auto rows = oracle(explicit_all, kRadius);
  ASSERT_EQ(rows.size(), pts.x.size());
  ASSERT_GT(count_pairs(rows), 4 * rows.size()) << "degenerate input";
  for (const Method m : all_methods) {
    for (const ListKind kind : {ListKind::full, ListKind::half}) {
      const auto params = params_for(m, kind);
      NeighbourList list;
      make_search(params)->find_neighbours(pos, list);
      EXPECT_EQ(list.size(), pts.x.size()) << describe(params);
      EXPECT_EQ(compare_with_oracle(list, rows, describe(params)), 0u);
    }
  }
}

TEST(PositionsDefaults, AnExplicitZeroMeansNoQueries) {
  const Points pts;
  const Positions<2, double> sources_only{{pts.x, pts.y}, 0};
  for (const Method m : all_methods) {
    const auto params = params_for(m);
    auto search = make_search(params);
    NeighbourList list;
    search->find_neighbours(sources_only, list);
    EXPECT_EQ(list.size(), 0u) << describe(params);
    EXPECT_EQ(list.pair_count(), 0u) << describe(params);
    // The same search object, then given the default: every point is a query (n_moving
    // changed, so the method rebuilds).
    search->find_neighbours(Positions<2, double>{{pts.x, pts.y}}, list);
    EXPECT_EQ(list.size(), pts.x.size()) << describe(params);
    EXPECT_GT(list.pair_count(), 0u) << describe(params);
  }
}

TEST(PositionsDefaults, MoreQueriesThanPointsAreStillRefused) {
  const Points pts;
  const Positions<2, double> bad{{pts.x, pts.y}, pts.x.size() + 1};
  NeighbourList list;
  try {
    make_search(params_for(Method::sorted_cells))->find_neighbours(bad, list);
    FAIL() << "n_moving > size() was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("n_moving = 401"), std::string::npos) << e.what();
  }
}

TEST(SearchParamsDefaults, TheMethodIsSortedCells) {
  const SearchParams<2, double> p2;
  const SearchParams<3, float> p3;
  EXPECT_EQ(p2.method, Method::sorted_cells);
  EXPECT_EQ(p3.method, Method::sorted_cells);
  EXPECT_FALSE(p2.uses_verlet());  // no skin needed by the default
}

TEST(SearchParamsDefaults, ARadiusAloneGivesTheExactLists) {
  const Points pts;
  const Positions<2, double> pos{{pts.x, pts.y}};
  SearchParams<2, double> params;
  params.radius = kRadius;
  auto search = make_search(params);
  EXPECT_EQ(search->method(), Method::sorted_cells);
  NeighbourList list;
  search->find_neighbours(pos, list);
  Positions<2, double> explicit_all{{pts.x, pts.y}, pts.x.size()};
  EXPECT_EQ(compare_with_oracle(list, oracle(explicit_all, kRadius), "defaults"), 0u);
}

}  // namespace
}  // namespace sphns::test
