// The fast method beside its references: the AVX-512 kernel against the plain kernel, threads
// against one thread (identical lists, not just equal sets), and particles already in cell order.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "sphns/search/auto_tuned.hpp"
#include "sphns/search/sorted_cells.hpp"
#include "test_support.hpp"

namespace sphns::test {
namespace {

template <class C>
class SortedCells : public ::testing::Test {};
TYPED_TEST_SUITE(SortedCells, AllConfigs);

template <int Dim, class Real>
NeighbourList run(const PointCloud<Dim, Real>& c, Real rc, bool simd, int threads, ListKind kind,
                  Real cell = 0) {
  SearchParams<Dim, Real> p;
  p.method = Method::sorted_cells;
  p.radius = rc;
  p.simd = simd;
  p.threads = threads;
  p.list_kind = kind;
  p.grid.cell_size = cell;
  NeighbourList list;
  SortedCellsSearch<Dim, Real> search(p);
  search.find_neighbours(c.positions(), list);
  search.find_neighbours(c.positions(), list);  // steady state, buffers reused
  return list;
}

TYPED_TEST(SortedCells, KernelsAndThreadCountsGiveIdenticalLists) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (const auto& input : standard_inputs<Dim, Real>()) {
    for (ListKind kind : {ListKind::full, ListKind::half}) {
      const auto reference = run(input.cloud, input.radius, false, 1, kind);
      EXPECT_EQ(run(input.cloud, input.radius, true, 1, kind), reference) << input.name;
      EXPECT_EQ(run(input.cloud, input.radius, true, 2, kind), reference) << input.name;
      EXPECT_EQ(run(input.cloud, input.radius, false, 3, kind), reference) << input.name;
    }
  }
}

TYPED_TEST(SortedCells, ThreadedBinningGivesTheListsOfOneThread) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  // Above 50,000 particles the bounding box, keys, counting sort and gather run threaded; the
  // counting sort must stay stable (every thread places its chunk behind earlier chunks).
  std::array<std::size_t, Dim> n;
  n.fill(Dim == 2 ? 260 : 40);
  auto cloud = make_jittered_lattice<Dim, Real>(n, Real(0.04), Real(0.15), 7);
  cloud.n_moving = cloud.size() - cloud.size() / 10;  // a fixed block too
  ASSERT_GE(cloud.size(), 50000u);
  const Real rc = Real(0.08);
  SearchParams<Dim, Real> cells;
  cells.method = Method::cell_list;
  cells.radius = rc;
  NeighbourList expected;
  make_search(cells)->find_neighbours(cloud.positions(), expected);
  for (ListKind kind : {ListKind::full, ListKind::half}) {
    const auto one = run(cloud, rc, true, 1, kind);
    for (int threads : {2, 3})
      EXPECT_EQ(run(cloud, rc, true, threads, kind), one) << threads << " threads";
    if (kind == ListKind::full) {
      NeighbourList a = one, b = expected;
      a.sort_rows();
      b.sort_rows();
      EXPECT_EQ(a, b);
    }
  }
}

TYPED_TEST(SortedCells, ParticlesAlreadyInCellOrder) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto cloud = small_dam_break<Dim, Real>();
  const Real rc = Real(2.6 * 0.04);
  SearchParams<Dim, Real> p;
  p.method = Method::sorted_cells;
  p.radius = rc;
  SortedCellsSearch<Dim, Real> search(p);
  NeighbourList list;
  search.find_neighbours(cloud.positions(), list);
  // Reorder fluid and boundary blocks separately by the search's cell order (as a solver would:
  // the blocks must stay blocks), then search again: the rows map back through the permutation.
  const auto& order = search.cell_order();
  std::vector<Index> fluid, boundary;
  for (const Index i : order)
    (i < cloud.n_moving ? fluid : boundary).push_back(i);
  std::vector<Index> perm = fluid;  // new index -> old index
  perm.insert(perm.end(), boundary.begin(), boundary.end());
  PointCloud<Dim, Real> sorted;
  for (const Index old : perm) {
    std::array<Real, Dim> x;
    for (int k = 0; k < Dim; ++k)
      x[k] = cloud.coord[k][old];
    sorted.push_back(x);
  }
  sorted.n_moving = cloud.n_moving;
  NeighbourList list2;
  search.find_neighbours(sorted.positions(), list2);
  EXPECT_EQ(compare_with_oracle(list2, oracle(sorted.positions(), rc), "cell order"), 0u);
  ASSERT_EQ(list2.pair_count(), list.pair_count());
  for (std::size_t i = 0; i < sorted.n_moving; ++i) {
    EXPECT_EQ(list2.neighbours(i).size(), list.neighbours(perm[i]).size());
  }
}

TYPED_TEST(SortedCells, SparseBoxIsCoarsenedNotRefused) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  // Two tight clusters 1e4 radii apart: a dense grid of side rc/2 would need ~1e12 cells.
  auto c = uniform_random<Dim, Real>(300, Real(1), 6);
  for (std::size_t i = 0; i < 150; ++i) {
    for (int k = 0; k < Dim; ++k)
      c.coord[k][i] += Real(1000);
  }
  const Real rc = Real(0.1);
  SearchParams<Dim, Real> p;
  p.method = Method::sorted_cells;
  p.radius = rc;
  SortedCellsSearch<Dim, Real> search(p);
  NeighbourList list;
  search.find_neighbours(c.positions(), list);
  EXPECT_LE(search.geometry().cells, 4096.0);
  EXPECT_EQ(compare_with_oracle(list, oracle(c.positions(), rc), "sparse"), 0u);
}

// The queries are visited in cell order whatever the caller's numbering: a shuffled input
// gives the shuffled ordered list, row for row the same neighbours (within a row the order
// follows the slots, which a stable sort makes depend on the numbering).
TYPED_TEST(SortedCells, ShuffledInputGivesTheSameRowsInTheCallersNumbering) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (const auto& input : standard_inputs<Dim, Real>()) {
    const auto& cloud = input.cloud;
    const std::size_t n = cloud.size(), nm = cloud.positions().moving();
    // old_of_new: moving points among themselves, fixed ones among themselves.
    std::vector<Index> old_of_new(n), new_of_old(n);
    std::iota(old_of_new.begin(), old_of_new.end(), Index{0});
    std::mt19937 rng(7);
    std::shuffle(old_of_new.begin(), old_of_new.begin() + std::ptrdiff_t(nm), rng);
    std::shuffle(old_of_new.begin() + std::ptrdiff_t(nm), old_of_new.end(), rng);
    PointCloud<Dim, Real> shuffled;
    for (std::size_t s = 0; s < n; ++s) {
      new_of_old[old_of_new[s]] = Index(s);
      std::array<Real, Dim> x;
      for (int k = 0; k < Dim; ++k)
        x[k] = cloud.coord[k][old_of_new[s]];
      shuffled.push_back(x);
    }
    shuffled.n_moving = cloud.n_moving;
    for (ListKind kind : {ListKind::full, ListKind::half}) {
      for (int threads : {1, 2}) {
        const auto a = run(cloud, input.radius, true, threads, kind);
        const auto b = run(shuffled, input.radius, true, threads, kind);
        ASSERT_EQ(a.pair_count(), b.pair_count()) << input.name;
        if (kind == ListKind::half) {
          EXPECT_EQ(compare_with_oracle(b, oracle(shuffled.positions(), input.radius), "shuffled"),
                    0u)
              << input.name;
          continue;
        }
        for (std::size_t i = 0; i < nm; ++i) {
          std::vector<Index> ra(a.neighbours(i).begin(), a.neighbours(i).end()), rb;
          for (const Index j : b.neighbours(new_of_old[i]))
            rb.push_back(old_of_new[j]);
          std::sort(ra.begin(), ra.end());
          std::sort(rb.begin(), rb.end());
          ASSERT_EQ(ra, rb) << input.name << ", row " << i;
        }
      }
    }
  }
}

// sorted-verlet filters its lists renumbered by the build's slots, in the build's cell order:
// the list must be the one the row-by-row filter of its caller-numbered potential lists gives,
// entry for entry, after moves that keep the lists (shuffled inputs, full and half lists, one
// and two threads, open and periodic boxes).
TYPED_TEST(SortedCells, SortedVerletFilterEqualsTheRowByRowFilter) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto cloud = uniform_random<Dim, Real>(3000, Real(1), 11);
  std::mt19937 rng(3);
  std::shuffle(cloud.coord[0].begin(), cloud.coord[0].end(), rng);  // another numbering
  cloud.n_moving = 2500;
  const Real rc = Real(0.07);
  for (const bool periodic : {false, true}) {
    for (ListKind kind : {ListKind::full, ListKind::half}) {
      for (int threads : {1, 2}) {
        SearchParams<Dim, Real> p;
        p.method = Method::sorted_verlet;
        p.radius = rc;
        p.verlet.skin = Real(0.02);
        p.list_kind = kind;
        p.threads = threads;
        if (periodic) {
          Box<Dim, Real> box;
          box.upper.fill(Real(1));
          p.domain.box = box;
          p.domain.periodic.fill(true);
        }
        auto search = make_search(p);
        PointCloud<Dim, Real> moved = cloud;
        std::uniform_real_distribution<double> step(-0.001, 0.001);
        for (int round = 0; round < 3; ++round) {
          NeighbourList list;
          search->find_neighbours(moved.positions(), list);
          NeighbourList expected;
          detail::filter_potential_lists(*search->potential_list(), moved.positions(), rc * rc,
                                         kind, p.domain.minimum_image(), expected);
          ASSERT_EQ(list, expected) << "round " << round << (periodic ? ", periodic" : "");
          for (int k = 0; k < Dim; ++k) {
            for (auto& x : moved.coord[k]) {
              x += Real(step(rng));
              x = std::clamp(x, Real(0), std::nextafter(Real(1), Real(0)));
            }
          }
        }
        EXPECT_EQ(search->stats().full_rebuilds, 1u) << "the moves keep the lists";
      }
    }
  }
}

// Extents too wide for a grid: points at +-0.75 of the largest Real, whose box is wider than the
// largest double in double precision, are refused with a message naming the axis (in float the
// box fits in double and the grid coarsens); at +-1e-8 of it the grid coarsens and stays exact.
TYPED_TEST(SortedCells, HugeExtentsAreCoarsenedOrRefusedWithAMessage) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  const Real big = std::numeric_limits<Real>::max() / Real(2) * Real(1.5);
  for (const Real far : {big, std::numeric_limits<Real>::max() / Real(1e8)}) {
    PointCloud<Dim, Real> c;
    std::array<Real, Dim> x{};
    x[0] = -far;
    c.push_back(x);
    x[0] = far;
    c.push_back(x);
    x[0] = 0;
    c.push_back(x);
    x[0] = Real(0.5);
    c.push_back(x);
    c.n_moving = c.size();
    SearchParams<Dim, Real> p;
    p.radius = Real(1);
    for (const Method m : {Method::sorted_cells, Method::sorted_verlet}) {
      p.method = m;
      p.verlet.skin = m == Method::sorted_verlet ? Real(0.1) : Real(0);
      auto search = make_search(p);
      NeighbourList list;
      if (!std::isfinite(double(far) + double(far))) {
        try {
          search->find_neighbours(c.positions(), list);
          ADD_FAILURE() << "an extent wider than the largest double was accepted";
        } catch (const ResourceLimit& e) {
          EXPECT_NE(std::string(e.what()).find("on axis 0, is wider than the largest double"),
                    std::string::npos)
              << e.what();
        }
      } else {
        search->find_neighbours(c.positions(), list);
        EXPECT_EQ(compare_with_oracle(list, oracle(c.positions(), p.radius), "huge"), 0u);
        EXPECT_EQ(list.pair_count(), 2u);
      }
    }
  }
}

}  // namespace
}  // namespace sphns::test

namespace sphns::test {
namespace {

// What float precision means near the cut-off: the float search is exact for its own contract
// (float squared distance < float rc^2); against real arithmetic on the same coordinates it can
// only disagree on pairs whose true squared distance lies within a few float ulps of rc^2.
TEST(FloatAccuracy, DisagreesWithRealArithmeticOnlyWithinAFewUlpsOfTheCutOff) {
  const float rc = 0.104f;
  // 20,000 isolated pairs at distances rc (1 + u 1e-6), u uniform in [-1, 1], random
  // directions, rounded to float coordinates.
  PointCloud<2, float> cloud;
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0), angle(0.0, 6.283185307179586);
  for (int q = 0; q < 20000; ++q) {
    const double ax = 0.5 * (q % 200), ay = 0.5 * (q / 200);
    const double r = double(rc) * (1.0 + 1e-6 * u(rng)), t = angle(rng);
    cloud.push_back({float(ax), float(ay)});
    cloud.push_back({float(ax + r * std::cos(t)), float(ay + r * std::sin(t))});
  }
  cloud.n_moving = cloud.size();
  SearchParams<2, float> p;
  p.method = Method::sorted_cells;
  p.radius = rc;
  NeighbourList list;
  make_search(p)->find_neighbours(cloud.positions(), list);
  // Real arithmetic on the float coordinates: differences and squares of floats are exact in
  // double, the sum rounds by at most 1e-16 relative.
  const double rc2 = double(rc) * double(rc);
  std::size_t disagreements = 0, near = 0;
  double worst = 0;
  for (std::size_t i = 0; i < cloud.size(); i += 2) {
    const double dx = double(cloud.coord[0][i]) - double(cloud.coord[0][i + 1]);
    const double dy = double(cloud.coord[1][i]) - double(cloud.coord[1][i + 1]);
    const double d2 = dx * dx + dy * dy;
    const bool real_neighbour = d2 < rc2;
    const bool float_neighbour = list.neighbours(i).size() == 1;
    ASSERT_LE(list.neighbours(i).size(), 1u);
    near += std::abs(d2 - rc2) / rc2 < 4.0 * 0x1p-23;
    if (real_neighbour != float_neighbour) {
      ++disagreements;
      worst = std::max(worst, std::abs(d2 - rc2) / rc2);
    }
  }
  // Float does differ from real arithmetic for pairs this close to rc ...
  EXPECT_GT(disagreements, 0u);
  // ... but only within 4 float ulps of rc^2 (relative 4 * 2^-23 ~ 4.8e-7, i.e. distances
  // within ~2.4e-7 rc of the cut-off).
  EXPECT_LT(worst, 4.0 * 0x1p-23);
  std::cout << "float vs real arithmetic: " << disagreements << " of 20000 pairs within 1e-6 rc of "
            << "the cut-off differ (" << near << " lie within 4 ulps); worst relative "
            << "|d^2 - rc^2| / rc^2 = " << worst << "\n";
}

}  // namespace
}  // namespace sphns::test

namespace sphns::test {
namespace {

TYPED_TEST(SortedCells, AutoTunerIsExactThroughTrialsAndRecordsItsChoice) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto cloud = uniform_random<Dim, Real>(Dim == 2 ? 1500 : 2000, Real(Dim == 2 ? 6 : 3), 31);
  SearchParams<Dim, Real> p;
  p.method = Method::auto_tune;
  p.radius = Real(0.3);
  p.tuner.trial_searches = 2;
  p.tuner.exploit_searches = 3;
  auto search = make_search(p);
  auto* tuner = dynamic_cast<AutoTunedSearch<Dim, Real>*>(search.get());
  ASSERT_NE(tuner, nullptr);
  EXPECT_EQ(tuner->choice(), "trial");
  NeighbourList list;
  const int steps = int(tuner->candidates().size()) * 2 * 2 + 8;  // two full rounds
  for (int s = 0; s < steps; ++s) {
    for (int k = 0; k < Dim; ++k) {
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        const auto wiggle = static_cast<int>((i * 31 + std::size_t(k) * 7 + std::size_t(s)) % 11);
        cloud.coord[k][i] += Real(0.002) * Real(wiggle - 5);
      }
    }
    search->find_neighbours(cloud.positions(), list);
    ASSERT_EQ(compare_with_oracle(list, oracle(cloud.positions(), p.radius), "auto"), 0u)
        << "search " << s << " by " << tuner->candidates()[tuner->current()].name;
  }
  ASSERT_GE(tuner->decisions().size(), 2u);
  for (const auto& d : tuner->decisions()) {
    EXPECT_LT(d.chosen, tuner->candidates().size());
    for (const double c : d.costs)
      EXPECT_GT(c, 0.0);
    EXPECT_FALSE(d.reason.empty());
  }
  EXPECT_NE(tuner->choice(), "trial");
}

}  // namespace
}  // namespace sphns::test
