// The sparse cell-linked list: structure (Figs. 5-6), incremental update (Fig. 10) against a
// fresh build, stencil reach, re-laying when particles leave the box.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "sphns/search/cell_list.hpp"
#include "sphns/search/sparse_cell_grid.hpp"
#include "test_support.hpp"

namespace sphns::test {
namespace {

template <class C>
class CellGrid : public ::testing::Test {};
TYPED_TEST_SUITE(CellGrid, AllConfigs);

/// Cell membership as a map grid cell -> set of particles.
template <int Dim, class Real>
std::map<std::uint32_t, std::set<Index>> membership(const SparseCellGrid<Dim, Real>& g) {
  std::map<std::uint32_t, std::set<Index>> m;
  for (std::uint32_t k = 0; k < g.filled_cells(); ++k) {
    const auto ps = g.particles_of(k);
    m[g.filled(k).grid_cell].insert(ps.begin(), ps.end());
  }
  return m;
}

TYPED_TEST(CellGrid, IncrementalUpdateEqualsAFreshBuildAfterRandomMoves) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto cloud = uniform_random<Dim, Real>(Dim == 2 ? 3000 : 4000, Real(4), 17);
  GridOptions<Dim, Real> options;
  Box<Dim, Real> box;
  box.lower.fill(Real(-1));
  box.upper.fill(Real(5));
  const Domain<Dim, Real> domain{box, {}};
  options.cell_size = Real(0.25);
  SparseCellGrid<Dim, Real> grid;
  grid.build(cloud.positions(), Real(0.25), options, domain);
  grid.check_invariants();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> step(0.0, 0.08);
  std::size_t migrations = 0;
  for (int s = 0; s < 40; ++s) {
    for (int k = 0; k < Dim; ++k) {
      for (auto& x : cloud.coord[k]) {
        x = std::clamp(static_cast<Real>(x + step(rng)), Real(-1), Real(5));
      }
    }
    ASSERT_TRUE(grid.update(cloud.positions()));
    migrations += grid.last_migrations();
    grid.check_invariants();
    SparseCellGrid<Dim, Real> fresh;
    fresh.build(cloud.positions(), Real(0.25), options, domain);
    ASSERT_EQ(grid.filled_cells(), fresh.filled_cells()) << "step " << s;
    ASSERT_EQ(membership(grid), membership(fresh)) << "step " << s;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      ASSERT_EQ(grid.cell_of(i), fresh.cell_of(i));
  }
  EXPECT_GT(migrations, cloud.size());  // the test really moved particles between cells
}

TYPED_TEST(CellGrid, CellsEmptyAndFillAsParticlesMove) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  // A tight blob that drifts across a fixed box: cells behind it empty, cells ahead fill.
  auto cloud = uniform_random<Dim, Real>(500, Real(0.5), 2);
  GridOptions<Dim, Real> options;
  Box<Dim, Real> box;
  box.upper.fill(Real(6));
  const Domain<Dim, Real> domain{box, {}};
  SparseCellGrid<Dim, Real> grid;
  grid.build(cloud.positions(), Real(0.2), options, domain);
  const auto start = membership(grid);
  for (int s = 0; s < 50; ++s) {
    for (auto& x : cloud.coord[0])
      x += Real(0.1);
    ASSERT_TRUE(grid.update(cloud.positions()));
    grid.check_invariants();
  }
  const auto end = membership(grid);
  for (const auto& [cell, members] : end)
    EXPECT_EQ(start.count(cell), 0u) << cell;
  EXPECT_EQ(membership(grid).size(), grid.filled_cells());
}

TYPED_TEST(CellGrid, SparseStorageAndEquation4Indexing) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  // Two particles in a big fixed box: two filled cells among many; PosCel null elsewhere.
  PointCloud<Dim, Real> c;
  std::array<Real, Dim> a{}, b{};
  a.fill(Real(0.1));
  b.fill(Real(0.1));
  b[0] = Real(2.3);        // ix = 2 with cells of side 1
  b[Dim - 1] = Real(1.7);  // last axis index 1
  c.push_back(a);
  c.push_back(b);
  c.n_moving = 2;
  GridOptions<Dim, Real> options;
  Box<Dim, Real> box;
  box.upper.fill(Real(9.5));
  const Domain<Dim, Real> domain{box, {}};
  SparseCellGrid<Dim, Real> grid;
  grid.build(c.positions(), Real(1), options, domain);
  EXPECT_EQ(grid.filled_cells(), 2u);
  const auto& n = grid.cells_per_axis();
  for (int k = 0; k < Dim; ++k)
    EXPECT_EQ(n[k], 10);
  EXPECT_EQ(grid.grid_cells(), Dim == 2 ? 100u : 1000u);
  // Eq. 4 (0-based, last axis fastest): c = ix * Ny + iy in 2D.
  const std::uint32_t expected_b = Dim == 2 ? 2 * 10 + 1 : (2 * 10 + 0) * 10 + 1;
  EXPECT_EQ(grid.cell_of(0), 0u);
  EXPECT_EQ(grid.cell_of(1), expected_b);
  std::size_t null_entries = 0;
  for (std::uint32_t cell = 0; cell < grid.grid_cells(); ++cell) {
    null_entries += grid.filled_index(cell) == SparseCellGrid<Dim, Real>::empty;
  }
  EXPECT_EQ(null_entries, grid.grid_cells() - 2);
}

TYPED_TEST(CellGrid, AdjoiningCellTableHasTheStencilOfTheReach) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  const Real top = Real(Dim == 2 ? 10 : 3);
  // One particle in the corner cell, one in the middle of the box.
  PointCloud<Dim, Real> c;
  std::array<Real, Dim> mid;
  mid.fill(top / 2);
  c.push_back({});
  c.push_back(mid);
  c.n_moving = 2;
  GridOptions<Dim, Real> options;
  Box<Dim, Real> box;
  box.upper.fill(top);
  const Domain<Dim, Real> domain{box, {}};
  // Side rc: 3^Dim cells (8 / 26 adjoining); rc / 2: 5^Dim (24 / 124); 2.4 rc: still 3^Dim;
  // rc / 3: 7^Dim.
  const std::vector<std::pair<double, std::size_t>> cases = {{1.0, Dim == 2 ? 9u : 27u},
                                                             {0.5, Dim == 2 ? 25u : 125u},
                                                             {2.4, Dim == 2 ? 9u : 27u},
                                                             {1.0 / 3.0, Dim == 2 ? 49u : 343u}};
  for (const auto& [ratio, expected] : cases) {
    options.cell_size = static_cast<Real>(ratio * 0.5);
    SparseCellGrid<Dim, Real> grid;
    grid.build(c.positions(), Real(0.5), options, domain);
    const std::uint32_t cell = grid.locate(mid);
    ASSERT_NE(cell, (SparseCellGrid<Dim, Real>::empty));
    EXPECT_EQ(grid.cell_of(1), cell);
    EXPECT_EQ(grid.adjoining(cell).size(), expected) << "cell side ratio " << ratio;
    // The table holds the cell itself and only in-grid cells; the corner cell fewer.
    const auto adj = grid.adjoining(cell);
    EXPECT_NE(std::find(adj.begin(), adj.end(), cell), adj.end());
    for (const auto a : adj)
      EXPECT_LT(a, grid.grid_cells());
    EXPECT_LT(grid.adjoining(0).size(), expected);
    EXPECT_GT(grid.adjoining(0).size(), 0u);
    // Only the two filled cells are tabulated (the table follows the particles).
    EXPECT_EQ(grid.tabulated_cells(), 2u);
    EXPECT_GE(grid.cell_side(), double(options.cell_size));
    EXPECT_LT(grid.cell_side(), double(options.cell_size) * (1 + 1e-4));
  }
}

TYPED_TEST(CellGrid, AutomaticBoxIsReLaidWhenParticlesLeaveIt) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto cloud = uniform_random<Dim, Real>(300, Real(1), 9);
  SearchParams<Dim, Real> p;
  p.method = Method::cell_list;
  p.radius = Real(0.15);
  CellListSearch<Dim, Real> search(p);
  NeighbourList list;
  search.find_neighbours(cloud.positions(), list);
  // Spread the cloud far beyond its box, in steps (a free surface flow leaving the start box).
  for (int s = 0; s < 30; ++s) {
    for (int k = 0; k < Dim; ++k) {
      for (auto& x : cloud.coord[k])
        x *= Real(1.1);
    }
    search.find_neighbours(cloud.positions(), list);
    const auto rows = oracle(cloud.positions(), p.radius);
    ASSERT_EQ(compare_with_oracle(list, rows, "spreading step " + std::to_string(s)), 0u);
  }
  EXPECT_GT(search.stats().grid_rebuilds, 1u);
  EXPECT_LT(search.stats().grid_rebuilds, 20u);  // the padding avoids a re-lay every step
}

TYPED_TEST(CellGrid, RebinAndUpdateAgree) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto cloud = uniform_random<Dim, Real>(1000, Real(3), 33);
  GridOptions<Dim, Real> options;
  SparseCellGrid<Dim, Real> a, b;
  a.build(cloud.positions(), Real(0.3), options);
  b.build(cloud.positions(), Real(0.3), options);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (int s = 0; s < 10; ++s) {
    for (int k = 0; k < Dim; ++k) {
      for (auto& x : cloud.coord[k])
        x = static_cast<Real>(x + u(rng));
    }
    const bool ua = a.update(cloud.positions());
    const bool ub = b.rebin(cloud.positions());
    ASSERT_EQ(ua, ub);
    if (!ua)
      break;
    EXPECT_EQ(a.last_migrations(), b.last_migrations());
    EXPECT_EQ(membership(a), membership(b));
    b.check_invariants();
  }
}

}  // namespace
}  // namespace sphns::test
