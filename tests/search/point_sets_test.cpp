// PointSets against one combined search over all points split by set: every method, several
// activation tables, moving points, sets of size 0 and sets that change size, half lists, the
// combined numbering, and the errors.
#include "sphns/search/point_sets.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "sphns/core/error.hpp"
#include "test_support.hpp"

namespace sphns::test {
namespace {

template <class C>
class PointSetsTest : public ::testing::Test {};
TYPED_TEST_SUITE(PointSetsTest, AllConfigs);

using Rows = std::vector<std::vector<Index>>;
using Pair = std::pair<std::size_t, std::size_t>;

/// One set's coordinates, owned by the test and lent to PointSets.
template <int Dim, class Real>
struct Cloud {
  std::array<std::vector<Real>, Dim> x{};
  [[nodiscard]] std::size_t size() const { return x[0].size(); }
  [[nodiscard]] typename PointSets<Dim, Real>::Coordinates coordinates() const {
    typename PointSets<Dim, Real>::Coordinates c;
    for (int k = 0; k < Dim; ++k)
      c[k] = x[k];
    return c;
  }
};

template <class Real>
Real extent_for(int dim) {
  return Real(dim == 2 ? 4 : 2.5);
}
template <class Real>
Real radius() {
  return Real(0.5);
}

/// Sets of the given sizes, uniformly random over the same box so that they overlap.
template <int Dim, class Real>
std::vector<Cloud<Dim, Real>> make_clouds(const std::vector<std::size_t>& sizes,
                                          std::uint64_t seed) {
  std::vector<Cloud<Dim, Real>> clouds(sizes.size());
  for (std::size_t s = 0; s < sizes.size(); ++s) {
    const auto c = uniform_random<Dim, Real>(sizes[s], extent_for<Real>(Dim), seed + s);
    for (int k = 0; k < Dim; ++k)
      clouds[s].x[k] = c.coord[k];
  }
  return clouds;
}

/// Moves every point by up to `step` per axis (deterministic for the seed).
template <int Dim, class Real>
void jitter(std::vector<Cloud<Dim, Real>>& clouds, double step, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-step, step);
  for (auto& c : clouds) {
    for (auto& axis : c.x) {
      for (Real& v : axis)
        v = static_cast<Real>(double(v) + u(rng));
    }
  }
}

template <int Dim, class Real>
SearchParams<Dim, Real> params_for(Method m) {
  SearchParams<Dim, Real> p;
  p.method = m;
  p.radius = radius<Real>();
  p.verlet.skin = Real(0.3) * p.radius;
  return p;
}

template <int Dim, class Real>
PointSets<Dim, Real> make_point_sets(const SearchParams<Dim, Real>& p,
                                     const std::vector<Cloud<Dim, Real>>& clouds,
                                     const std::vector<Pair>& active) {
  PointSets<Dim, Real> sets(p);
  for (const auto& c : clouds)
    sets.add_set(c.coordinates());
  for (std::size_t q = 0; q < clouds.size(); ++q) {
    for (std::size_t s = 0; s < clouds.size(); ++s) {
      const bool on = std::find(active.begin(), active.end(), Pair{q, s}) != active.end();
      sets.set_active(q, s, on);
    }
  }
  return sets;
}

/// The reference: one search (method of `p`, full list) over all points, the sets concatenated
/// in set order and every point a query, split by set with local source indices.
template <int Dim, class Real>
class Reference {
 public:
  Reference(const SearchParams<Dim, Real>& p, const std::vector<Cloud<Dim, Real>>& clouds) {
    std::array<std::vector<Real>, Dim> all;
    for (const auto& c : clouds) {
      offset_.push_back(all[0].size());
      for (int k = 0; k < Dim; ++k)
        all[k].insert(all[k].end(), c.x[k].begin(), c.x[k].end());
    }
    offset_.push_back(all[0].size());
    Positions<Dim, Real> pos;
    for (int k = 0; k < Dim; ++k)
      pos.coord[k] = all[k];
    pos.n_moving = pos.size();
    auto q = p;
    q.list_kind = ListKind::full;
    make_search(q)->find_neighbours(pos, list_);
  }
  /// Rows of (q, s) as PointSets should give them, in the combined row's order.
  [[nodiscard]] Rows rows(std::size_t q, std::size_t s, bool active, bool half) const {
    Rows out(offset_[q + 1] - offset_[q]);
    if (!active)
      return out;
    for (std::size_t i = 0; i < out.size(); ++i) {
      for (const Index j : list_.neighbours(offset_[q] + i)) {
        if (j < offset_[s] || j >= offset_[s + 1])
          continue;
        const Index local = static_cast<Index>(j - offset_[s]);
        if (!half || q != s || local > i)
          out[i].push_back(local);
      }
    }
    return out;
  }

 private:
  std::vector<std::size_t> offset_;
  NeighbourList list_;
};

Rows rows_of(const NeighbourList& l) {
  Rows out(l.size());
  for (std::size_t i = 0; i < l.size(); ++i)
    out[i].assign(l.neighbours(i).begin(), l.neighbours(i).end());
  return out;
}
Rows sorted(Rows r) {
  for (auto& row : r)
    std::sort(row.begin(), row.end());
  return r;
}

/// Every (q, s) list of `sets` against the reference; rows compared sorted, or as they are when
/// `same_order` (the reference was searched by the same method over the same layout).
template <int Dim, class Real>
void expect_split(const PointSets<Dim, Real>& sets, const Reference<Dim, Real>& ref, bool half,
                  bool same_order, const std::string& what) {
  for (std::size_t q = 0; q < sets.set_count(); ++q) {
    for (std::size_t s = 0; s < sets.set_count(); ++s) {
      const NeighbourList& got = sets.neighbours(q, s);
      const Rows want = ref.rows(q, s, sets.is_active(q, s), half);
      const std::string pair = what + " (" + std::to_string(q) + ", " + std::to_string(s) + ")";
      ASSERT_EQ(got.size(), sets.set_size(q)) << pair;
      EXPECT_EQ(got.kind, half && q == s && sets.is_active(q, s) ? ListKind::half : ListKind::full)
          << pair;
      if (same_order)
        EXPECT_EQ(rows_of(got), want) << pair;
      else
        EXPECT_EQ(sorted(rows_of(got)), sorted(want)) << pair;
    }
  }
}

/// One search of `clouds` with table `active`, against the reference searched by the same
/// method (half lists for (a, a) when p.list_kind is half).
template <int Dim, class Real>
void search_once_and_expect_split(const SearchParams<Dim, Real>& p,
                                  const std::vector<Cloud<Dim, Real>>& clouds,
                                  const std::vector<Pair>& active, bool same_order) {
  auto sets = make_point_sets(p, clouds, active);
  sets.find_neighbours();
  expect_split(sets, Reference<Dim, Real>(p, clouds), p.list_kind == ListKind::half, same_order,
               std::string(to_string(p.method)));
}

/// The activation tables checked: all pairs; asymmetric (0 searches 0 and 1, 1 nothing, 2 only
/// 3, 3 only 0, like fluid against fluid and boundary); all but one pair.
std::vector<std::vector<Pair>> tables(std::size_t n) {
  std::vector<Pair> all;
  for (std::size_t q = 0; q < n; ++q) {
    for (std::size_t s = 0; s < n; ++s)
      all.push_back({q, s});
  }
  std::vector<Pair> one_off = all;
  one_off.erase(std::find(one_off.begin(), one_off.end(), Pair{3, 0}));
  return {all, {{0, 0}, {0, 1}, {2, 3}, {3, 0}}, one_off};
}

const std::vector<std::size_t> sizes = {260, 130, 0, 75};

TYPED_TEST(PointSetsTest, EveryMethodEqualsACombinedSearchSplitBySet) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (const Method m : all_methods) {
    const auto p = params_for<Dim, Real>(m);
    for (const auto& table : tables(sizes.size())) {
      auto clouds = make_clouds<Dim, Real>(sizes, 5);
      auto sets = make_point_sets(p, clouds, table);
      // Several searches of moving points: the Verlet methods reuse and refresh their lists.
      for (int step = 0; step < 4; ++step) {
        sets.find_neighbours();
        const Reference<Dim, Real> ref(params_for<Dim, Real>(Method::brute_force), clouds);
        expect_split(sets, ref, false, false,
                     std::string(to_string(m)) + " step " + std::to_string(step));
        jitter(clouds, 0.02, 100 + std::uint64_t(step));
      }
      EXPECT_EQ(sets.stats().searches, 4u) << to_string(m);
    }
  }
}

TYPED_TEST(PointSetsTest, RowsKeepTheOrderOfTheCombinedSearch) {
  // With every pair active the layout is the concatenation in set order, so the method's own
  // combined rows, split, are the expected rows entry for entry.
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (const Method m : all_methods) {
    if (m == Method::auto_tune)
      continue;  // its choice, hence its row order, depends on measured times
    search_once_and_expect_split(params_for<Dim, Real>(m), make_clouds<Dim, Real>(sizes, 8),
                                 tables(sizes.size())[0], true);
  }
}

TYPED_TEST(PointSetsTest, InactivePairsGiveRowsOfLengthZero) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  const auto clouds = make_clouds<Dim, Real>(sizes, 3);
  auto sets = make_point_sets(params_for<Dim, Real>(Method::sorted_cells), clouds,
                              {{0, 0}, {0, 1}});  // set 1 queries nothing, set 3 is in no pair
  sets.find_neighbours();
  EXPECT_GT(sets.neighbours(0, 1).pair_count(), 0u);
  for (const Pair& pr : std::vector<Pair>{{1, 0}, {1, 1}, {0, 3}, {3, 3}, {3, 0}, {0, 2}}) {
    const NeighbourList& l = sets.neighbours(pr.first, pr.second);
    EXPECT_EQ(l.size(), clouds[pr.first].size());
    EXPECT_EQ(l.pair_count(), 0u);
  }
  EXPECT_EQ(sets.combined_offset(0), 0u);
  EXPECT_EQ(sets.combined_offset(1), clouds[0].size());
  EXPECT_EQ(sets.combined_offset(3), (PointSets<Dim, Real>::not_searched));
  EXPECT_EQ(sets.combined_positions().n_moving, clouds[0].size());
  EXPECT_EQ(sets.combined_positions().size(), clouds[0].size() + clouds[1].size());
}

TYPED_TEST(PointSetsTest, HalfListsOnlyForASetAgainstItself) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (const Method m : {Method::brute_force, Method::cell_list, Method::sorted_verlet}) {
    auto p = params_for<Dim, Real>(m);
    p.list_kind = ListKind::half;
    search_once_and_expect_split(p, make_clouds<Dim, Real>(sizes, 21), tables(sizes.size())[2],
                                 false);
  }
}

TYPED_TEST(PointSetsTest, SetsThatChangeSizeOrActivationBetweenCalls) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (const Method m : {Method::verlet_list, Method::cell_verlet, Method::sorted_verlet,
                         Method::cell_list, Method::sorted_cells}) {
    auto clouds = make_clouds<Dim, Real>(sizes, 13);
    auto sets = make_point_sets(params_for<Dim, Real>(m), clouds, tables(sizes.size())[0]);
    const auto check = [&](const std::string& what) {
      for (std::size_t s = 0; s < clouds.size(); ++s)
        sets.update_set(s, clouds[s].coordinates());
      sets.find_neighbours();
      const Reference<Dim, Real> ref(params_for<Dim, Real>(Method::brute_force), clouds);
      expect_split(sets, ref, false, false, std::string(to_string(m)) + ": " + what);
    };
    check("start");
    // Set 0 moves its last 40 points to the end of set 1: the same total and query count, but
    // the combined numbering of those points changes, which the method cannot see by itself
    // (a stale Verlet list would be wrong here).
    for (int k = 0; k < Dim; ++k) {
      auto& from = clouds[0].x[k];
      clouds[1].x[k].insert(clouds[1].x[k].end(), from.end() - 40, from.end());
      from.resize(from.size() - 40);
    }
    check("points moved between sets");
    clouds[2] = clouds[3];  // the empty set grows
    jitter(clouds, 0.01, 77);
    check("empty set grown");
    clouds[1] = Cloud<Dim, Real>{};  // a set shrinks to nothing
    check("set emptied");
    sets.set_active(3, 0, false);
    sets.set_active(1, 1, false);
    check("table changed");
  }
}

TYPED_TEST(PointSetsTest, ALayoutChangeRebuildsTheVerletLists) {
  // Set 0's last point becomes set 1's first: the combined positions are the same numbers, but
  // the sets' layout changed, so the search is invalidated (NeighbourSearch's contract for
  // renumbered particles) and rebuilds; an unchanged layout does not.
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto clouds = make_clouds<Dim, Real>({50, 40}, 17);
  auto sets = make_point_sets(params_for<Dim, Real>(Method::verlet_list), clouds,
                              {{0, 0}, {0, 1}, {1, 0}, {1, 1}});
  sets.find_neighbours();
  sets.find_neighbours();
  EXPECT_EQ(sets.stats().full_rebuilds, 1u);
  for (int k = 0; k < Dim; ++k) {
    clouds[1].x[k].insert(clouds[1].x[k].begin(), clouds[0].x[k].back());
    clouds[0].x[k].pop_back();
  }
  for (std::size_t s = 0; s < 2; ++s)
    sets.update_set(s, clouds[s].coordinates());
  sets.find_neighbours();
  EXPECT_EQ(sets.stats().full_rebuilds, 2u);
  EXPECT_EQ(sets.neighbours(1, 1).size(), 41u);
}

TYPED_TEST(PointSetsTest, NoSetsOrOnlyEmptySets) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (const Method m : all_methods) {
    PointSets<Dim, Real> sets(params_for<Dim, Real>(m));
    sets.find_neighbours();
    EXPECT_EQ(sets.set_count(), 0u);
    const Cloud<Dim, Real> empty;
    sets.add_set(empty.coordinates());
    sets.add_set(empty.coordinates());
    sets.find_neighbours();
    sets.find_neighbours();
    EXPECT_EQ(sets.neighbours(0, 1).size(), 0u);
    EXPECT_EQ(sets.neighbours(1, 1).pair_count(), 0u);
  }
}

TYPED_TEST(PointSetsTest, CombinedNumberingIsTheFluidThenBoundaryBlock) {
  // The solver's use: fluid searches fluid and boundary, the boundary searches nothing, and
  // both are parts of one array: the combined positions are that array, not a copy.
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  const auto cloud = small_dam_break<Dim, Real>();
  const std::size_t nf = cloud.n_moving, n = cloud.size();
  typename PointSets<Dim, Real>::Coordinates fluid, boundary;
  for (int k = 0; k < Dim; ++k) {
    fluid[k] = std::span<const Real>(cloud.coord[k]).first(nf);
    boundary[k] = std::span<const Real>(cloud.coord[k]).subspan(nf);
  }
  for (const Method m : all_methods) {
    if (m == Method::auto_tune)
      continue;
    const auto p = params_for<Dim, Real>(m);
    PointSets<Dim, Real> sets(p);
    sets.add_set(fluid);
    sets.add_set(boundary);
    sets.set_active(1, 0, false);
    sets.set_active(1, 1, false);
    NeighbourList combined, direct;
    sets.find_combined(combined);
    make_search(p)->find_neighbours(cloud.positions(), direct);
    EXPECT_EQ(combined, direct) << to_string(m);
    for (int k = 0; k < Dim; ++k)
      EXPECT_EQ(sets.combined_positions().coord[k].first(), cloud.coord[k].data());
    EXPECT_EQ(sets.combined_positions().size(), n);
    EXPECT_EQ(sets.combined_positions().n_moving, nf);
    EXPECT_EQ(sets.combined_offset(1), nf);
    EXPECT_GE(sets.bytes(), sets.stats().bytes);
  }
}

TYPED_TEST(PointSetsTest, PotentialListsCutAtTheRadiusAreTheCombinedList) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto clouds = make_clouds<Dim, Real>({200, 90}, 31);
  const auto p = params_for<Dim, Real>(Method::sorted_verlet);
  auto buffered = make_point_sets(p, clouds, {{0, 0}, {0, 1}});
  auto filtered = make_point_sets(p, clouds, {{0, 0}, {0, 1}});
  const Real r2 = p.radius * p.radius;
  for (int step = 0; step < 5; ++step) {
    for (std::size_t s = 0; s < 2; ++s) {
      buffered.update_set(s, clouds[s].coordinates());
      filtered.update_set(s, clouds[s].coordinates());
    }
    const bool changed = buffered.update_potential_lists();
    EXPECT_EQ(changed, step == 0);
    NeighbourList exact;
    filtered.find_combined(exact);
    const NeighbourList& potential = *buffered.search().potential_list();
    const auto& pos = buffered.combined_positions();
    ASSERT_EQ(potential.size(), exact.size());
    const Rows want = rows_of(exact);
    for (std::size_t i = 0; i < exact.size(); ++i) {
      std::vector<Index> cut;
      for (const Index j : potential.neighbours(i)) {
        if (squared_distance(pos, i, j) < r2)
          cut.push_back(j);
      }
      EXPECT_EQ(cut, want[i]);
    }
    jitter(clouds, 0.001, 50 + std::uint64_t(step));
  }
}

TYPED_TEST(PointSetsTest, BadSetIndicesAndInconsistentSetsAreErrors) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  const auto clouds = make_clouds<Dim, Real>({10, 5}, 2);
  auto sets = make_point_sets(params_for<Dim, Real>(Method::cell_list), clouds, {{0, 1}});
  const auto expect_message = [](auto&& call, const std::string& text) {
    try {
      call();
      ADD_FAILURE() << "no error, expected one with '" << text << "'";
    } catch (const InvalidParameter& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  expect_message([&] { (void)sets.neighbours(0, 2); }, "source set 2 does not exist (2 sets)");
  expect_message([&] { sets.set_active(5, 0, true); }, "query set 5 does not exist");
  expect_message([&] { (void)sets.is_active(0, 9); }, "source set 9");
  expect_message([&] { sets.update_set(2, clouds[0].coordinates()); }, "set 2 does not exist");
  expect_message([&] { (void)sets.set_size(7); }, "set 7 does not exist");
  auto bad = clouds[1].coordinates();
  bad[Dim - 1] = bad[Dim - 1].part(0, 3);
  EXPECT_THROW(sets.update_set(1, bad), InvalidInput);
  EXPECT_THROW(sets.add_set(bad), InvalidInput);
  EXPECT_EQ(sets.set_count(), 2u);
}

TYPED_TEST(PointSetsTest, NonFiniteCoordinatesNameTheSetAndThePoint) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (const Method m : all_methods) {
    auto clouds = make_clouds<Dim, Real>({40, 30, 20}, 4);
    clouds[2].x[Dim - 1][7] = std::numeric_limits<Real>::quiet_NaN();
    auto sets = make_point_sets(params_for<Dim, Real>(m), clouds, {{0, 0}, {0, 2}});
    try {
      sets.find_neighbours();
      ADD_FAILURE() << to_string(m) << ": no error for a NaN";
    } catch (const InvalidInput& e) {
      const std::string expected =
          "point set 2: point 7 has a non-finite coordinate nan on axis " + std::to_string(Dim - 1);
      EXPECT_EQ(std::string(e.what()), expected) << to_string(m);
    }
    // A NaN in a set that takes part in no active pair is never searched.
    sets.set_active(0, 2, false);
    EXPECT_NO_THROW(sets.find_neighbours()) << to_string(m);
  }
}

TYPED_TEST(PointSetsTest, TheDomainReachesTheSearch) {
  // A fixed box rejects a point outside it; the message names the combined numbering.
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto clouds = make_clouds<Dim, Real>({40, 30}, 6);
  clouds[1].x[0][3] = Real(-1);
  auto p = params_for<Dim, Real>(Method::cell_list);
  Box<Dim, Real> box;
  box.upper.fill(extent_for<Real>(Dim));
  p.domain.box = box;
  auto sets = make_point_sets(p, clouds, {{0, 1}});
  try {
    sets.find_neighbours();
    ADD_FAILURE() << "no error for a point outside the domain";
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("particle 43"), std::string::npos) << what;
    EXPECT_NE(what.find("40 (set 1)"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace sphns::test
