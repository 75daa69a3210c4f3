// The fast method beside its references: the AVX-512 kernel against the plain kernel, threads
// against one thread (identical lists, not just equal sets), and particles already in cell order.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace sphns::test
