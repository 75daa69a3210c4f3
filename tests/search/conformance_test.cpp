// Every method x {2D, 3D} x {float, double} x every standard input x several cell sizes, skins
// and list kinds against the brute-force oracle. Also the edge cases of the contract.
#include <gtest/gtest.h>

#include <limits>
#include <sstream>

#include "sphns/core/error.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "test_support.hpp"

namespace sphns::test {
namespace {

template <class C>
class Conformance : public ::testing::Test {};
TYPED_TEST_SUITE(Conformance, AllConfigs);

/// The configurations checked on each input: cell sides as multiples of the reach radius
/// (0 = the default, the reach itself), skins as multiples of rc. `fine` adds cell sides rc/2 and
/// rc/3, whose adjoining-cell tables (125 and 343 entries per grid cell in 3D) are only affordable
/// on inputs with compact bounding boxes.
template <int Dim, class Real>
std::vector<SearchParams<Dim, Real>> configurations(Real radius, bool fine = true) {
  std::vector<SearchParams<Dim, Real>> out;
  for (ListKind kind : {ListKind::full, ListKind::half}) {
    SearchParams<Dim, Real> p;
    p.radius = radius;
    p.list_kind = kind;
    p.method = Method::brute_force;
    out.push_back(p);
    for (double skin : {0.1, 0.3, 1.0}) {
      for (RefreshPolicy policy : {RefreshPolicy::safe, RefreshPolicy::paper}) {
        p.method = Method::verlet_list;
        p.verlet.skin = static_cast<Real>(skin * double(radius));
        p.verlet.refresh = policy;
        out.push_back(p);
      }
    }
    p.verlet = {};
    std::vector<double> cells = {0.0, 1.0, 2.4, 0.7};
    if (fine)
      cells.insert(cells.end(), {0.5, 1.0 / 3.0});
    for (double cell : cells) {
      p.method = Method::cell_list;
      p.grid.cell_size = static_cast<Real>(cell * double(radius));
      for (CellUpdate u : {CellUpdate::incremental, CellUpdate::rebuild}) {
        p.grid.update = u;
        out.push_back(p);
      }
    }
    p.grid = {};
    for (double cell : {0.0, 1.0, 0.5, 1.5}) {
      for (double skin : {0.1, 0.3}) {
        p.method = Method::cell_verlet;
        p.verlet.skin = static_cast<Real>(skin * double(radius));
        p.grid.cell_size = static_cast<Real>(cell * double(radius + p.verlet.skin));
        out.push_back(p);
      }
    }
    p.verlet = {};
    p.grid = {};
    // Beyond the paper: sorted cells with both kernels and 1 or 2 threads, and Verlet on top.
    std::vector<double> sorted_cells = {0.0, 1.0, 2.4};
    if (fine)
      sorted_cells.insert(sorted_cells.end(), {0.5, 1.0 / 3.0});
    for (double cell : sorted_cells) {
      for (int threads : {1, 2}) {
        for (bool simd : {true, false}) {
          p.method = Method::sorted_cells;
          p.grid.cell_size = static_cast<Real>(cell * double(radius));
          p.threads = threads;
          p.simd = simd;
          out.push_back(p);
        }
      }
    }
    p.grid = {};
    p.method = Method::sorted_verlet;
    p.verlet.skin = static_cast<Real>(0.2 * double(radius));
    p.threads = 2;
    out.push_back(p);
    p = SearchParams<Dim, Real>{};
  }
  return out;
}

TYPED_TEST(Conformance, EveryMethodMatchesBruteForceOnStandardInputs) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (const auto& input : standard_inputs<Dim, Real>()) {
    const auto positions = input.cloud.positions();
    const auto rows = oracle(positions, input.radius);
    ASSERT_GT(count_pairs(rows), positions.n_moving) << input.name << ": degenerate input";
    const bool fine = Dim == 2 || input.name != "clustered";
    for (const auto& params : configurations<Dim, Real>(input.radius, fine)) {
      auto search = make_search(params);
      NeighbourList list;
      // Twice: the first call builds, the second reuses (Verlet lists, incremental grid).
      for (int call = 0; call < 2; ++call) {
        search->find_neighbours(positions, list);
        EXPECT_EQ(compare_with_oracle(list, rows, input.name + " " + describe(params)), 0u);
        EXPECT_EQ(list.kind, params.list_kind);
      }
      EXPECT_EQ(search->stats().searches, 2u);
      EXPECT_GT(search->stats().distance_evaluations, 0u);
    }
  }
}

TYPED_TEST(Conformance, BruteForceEvaluatesEachPairOnce) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto cloud = uniform_random<Dim, Real>(300, Real(3), 5);
  cloud.n_moving = 200;
  SearchParams<Dim, Real> p;
  p.method = Method::brute_force;
  p.radius = Real(0.5);
  auto search = make_search(p);
  NeighbourList list;
  search->find_neighbours(cloud.positions(), list);
  // sum_{i < Nf} (Ntot - 1 - i): the paper's Nf (Ntot - 1) / 2 for Nf = Ntot.
  std::uint64_t expected = 0;
  for (std::size_t i = 0; i < 200; ++i)
    expected += 300 - 1 - i;
  EXPECT_EQ(search->stats().distance_evaluations, expected);
  // Brute-force rows are already ascending.
  NeighbourList sorted = list;
  sorted.sort_rows();
  EXPECT_EQ(sorted, list);
}

TYPED_TEST(Conformance, HalfListHoldsEachPairOnce) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto cloud = uniform_random<Dim, Real>(500, Real(4), 8);
  const auto pos = cloud.positions();
  for (Method m : all_methods) {
    SearchParams<Dim, Real> p;
    p.method = m;
    p.radius = Real(0.6);
    p.verlet.skin = Real(0.1);
    p.list_kind = ListKind::full;
    NeighbourList full, half;
    make_search(p)->find_neighbours(pos, full);
    p.list_kind = ListKind::half;
    make_search(p)->find_neighbours(pos, half);
    EXPECT_EQ(2 * half.pair_count(), full.pair_count()) << to_string(m);
    for (std::size_t i = 0; i < half.size(); ++i) {
      for (const Index j : half.neighbours(i))
        EXPECT_GT(j, i);
    }
  }
}

// --- edge cases ---------------------------------------------------------------------------

template <int Dim, class Real>
void expect_all_methods_match(const PointCloud<Dim, Real>& cloud, Real radius,
                              const std::string& what,
                              std::optional<Box<Dim, Real>> domain = std::nullopt,
                              bool fine = true) {
  const auto pos = cloud.positions();
  const auto rows = oracle(pos, radius);
  for (auto p : configurations<Dim, Real>(radius, fine)) {
    p.domain.box = domain;
    auto search = make_search(p);
    NeighbourList list;
    search->find_neighbours(pos, list);
    EXPECT_EQ(compare_with_oracle(list, rows, what + " " + describe(p)), 0u);
  }
}

TYPED_TEST(Conformance, NoPointsAndOnePoint) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  PointCloud<Dim, Real> none;
  expect_all_methods_match(none, Real(1), "no points");
  PointCloud<Dim, Real> one;
  one.push_back({});
  one.n_moving = 1;
  expect_all_methods_match(one, Real(1), "one point");
}

TYPED_TEST(Conformance, CoincidentPointsAreAllNeighbours) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  PointCloud<Dim, Real> c;
  std::array<Real, Dim> x;
  x.fill(Real(1.5));
  for (int i = 0; i < 40; ++i)
    c.push_back(x);
  c.n_moving = 30;
  const auto rows = oracle(c.positions(), Real(0.1));
  EXPECT_EQ(rows[0].size(), 39u);
  expect_all_methods_match(c, Real(0.1), "coincident");
}

TYPED_TEST(Conformance, PairsExactlyAtTheCutOffAreExcluded) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  // Two points exactly rc apart along each axis, with binary-exact values: never neighbours;
  // one ulp closer: neighbours.
  for (int axis = 0; axis < Dim; ++axis) {
    PointCloud<Dim, Real> c;
    std::array<Real, Dim> a{}, b{}, near{};
    b[axis] = Real(0.5);
    near[axis] = std::nextafter(Real(0.5), Real(0));
    c.push_back(a);
    c.push_back(b);
    c.push_back(near);  // 3rd point: rc - 1 ulp from a
    c.n_moving = 3;
    const auto rows = oracle(c.positions(), Real(0.5));
    ASSERT_EQ(rows[0], (std::vector<Index>{2})) << "the oracle's bound must be strict";
    expect_all_methods_match(c, Real(0.5), "at the cut-off");
  }
}

TYPED_TEST(Conformance, PointsOnCellFacesAndOnTheDomainFaces) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  // Lattice spacing 1/8 = cell side / 2 or / 4, searched with rc = cell sides that divide it:
  // every point sits on cell faces; the fixed domain is exactly the lattice's bounding box.
  const auto c = lattice<Dim, Real>(Dim == 2 ? 24 : 9, Real(0.125));
  Box<Dim, Real> box;
  for (int k = 0; k < Dim; ++k) {
    box.lower[k] = 0;
    box.upper[k] = Real(0.125) * Real((Dim == 2 ? 24 : 9) - 1);
  }
  expect_all_methods_match(c, Real(0.25), "faces, fixed box", std::optional(box));
  expect_all_methods_match(c, Real(0.375), "faces rc=3s", std::optional(box));
  expect_all_methods_match(c, Real(0.25), "faces, auto box");
}

TYPED_TEST(Conformance, FarOutlierInsideTheDomain) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto c = uniform_random<Dim, Real>(400, Real(2), 3);
  std::array<Real, Dim> far;
  const Real top = Real(Dim == 2 ? 100 : 12);
  far.fill(top - 2);
  c.push_back(far);
  c.n_moving = c.size();
  Box<Dim, Real> box;
  box.lower.fill(Real(-1));
  box.upper.fill(top);
  expect_all_methods_match(c, Real(0.3), "outlier fixed box", std::optional(box), Dim == 2);
  expect_all_methods_match(c, Real(0.3), "outlier auto box", {}, Dim == 2);
}

TYPED_TEST(Conformance, LargeCoordinatesFarFromTheOrigin) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  // Offsets make coordinate rounding matter (float has ~1e-4 absolute resolution at 1000).
  auto c = uniform_random<Dim, Real>(800, Real(5), 21);
  for (int k = 0; k < Dim; ++k) {
    for (auto& x : c.coord[k])
      x += Real(1000);
  }
  expect_all_methods_match(c, Real(0.4), "offset 1000");
}

// --- errors ------------------------------------------------------------------------------

TYPED_TEST(Conformance, NonFiniteCoordinatesAreRejectedByEveryMethod) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (Real bad : {std::numeric_limits<Real>::quiet_NaN(), std::numeric_limits<Real>::infinity()}) {
    auto c = uniform_random<Dim, Real>(50, Real(1), 4);
    c.coord[Dim - 1][17] = bad;
    for (auto p : configurations<Dim, Real>(Real(0.2))) {
      NeighbourList list;
      try {
        make_search(p)->find_neighbours(c.positions(), list);
        ADD_FAILURE() << describe(p) << ": no error for a non-finite coordinate";
      } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("particle 17"), std::string::npos) << e.what();
      }
    }
  }
}

TYPED_TEST(Conformance, ParticleOutsideAFixedDomainIsAnError) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto c = uniform_random<Dim, Real>(50, Real(1), 4);
  c.coord[0][9] = Real(1.5);
  SearchParams<Dim, Real> p;
  p.method = Method::cell_list;
  p.radius = Real(0.2);
  Box<Dim, Real> box;
  box.upper.fill(Real(1));
  p.domain.box = box;
  NeighbourList list;
  try {
    make_search(p)->find_neighbours(c.positions(), list);
    ADD_FAILURE() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("particle 9"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside the domain"), std::string::npos) << e.what();
  }
}

TYPED_TEST(Conformance, TooManyCellsForTheMemoryCapIsAnError) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  auto c = uniform_random<Dim, Real>(50, Real(100), 4);
  SearchParams<Dim, Real> p;
  p.method = Method::cell_list;
  p.radius = Real(0.01);
  p.grid.memory_limit_bytes = std::size_t{64} << 20;
  NeighbourList list;
  EXPECT_THROW(make_search(p)->find_neighbours(c.positions(), list), ResourceLimit);
}

TYPED_TEST(Conformance, InvalidParametersAreRejected) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  SearchParams<Dim, Real> p;
  p.radius = 0;
  EXPECT_THROW((void)make_search(p), InvalidParameter);
  p.radius = -1;
  EXPECT_THROW((void)make_search(p), InvalidParameter);
  p.radius = std::numeric_limits<Real>::quiet_NaN();
  EXPECT_THROW((void)make_search(p), InvalidParameter);
  p.radius = 1;
  p.method = Method::verlet_list;
  EXPECT_THROW((void)make_search(p), InvalidParameter);  // no skin
  p.verlet.skin = Real(0.1);
  EXPECT_NO_THROW((void)make_search(p));
  p.grid.cell_size = -1;
  EXPECT_THROW((void)make_search(p), InvalidParameter);
  p.grid.cell_size = 0;
  Box<Dim, Real> box;
  box.lower.fill(Real(1));
  p.domain.box = box;  // lower > upper
  EXPECT_THROW((void)make_search(p), InvalidParameter);
}

}  // namespace
}  // namespace sphns::test

namespace sphns::test {
namespace {

TYPED_TEST(Conformance, PairsAtTheCutOffStraddlingCellFaces) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  // Pairs whose working-precision distance is the largest value below rc, with one particle
  // within a few ulps of a cell face (cell side = rc or rc/2 over a fixed domain starting at 0):
  // the cases where rounding of cell coordinates could push the partner one cell too far.
  const Real rc = Real(0.1);
  Real d = rc;
  while (d * d >= rc * rc)
    d = std::nextafter(d, Real(0));
  PointCloud<Dim, Real> c;
  std::mt19937_64 rng(77);
  std::uniform_int_distribution<int> face(1, 60), ulps(-6, 6);
  for (int q = 0; q < 400; ++q) {
    Real x = Real(face(rng)) * rc * (q % 2 ? Real(0.5) : Real(1));
    for (int u = ulps(rng); u != 0; u += u > 0 ? -1 : 1) {
      x = std::nextafter(x, u > 0 ? Real(10) : Real(0));
    }
    std::array<Real, Dim> a{}, b{};
    a.fill(Real(0.05) + Real(0.3) * Real(q % 20));
    b = a;
    a[q % Dim] = x;
    b[q % Dim] = x + d;  // may round; the oracle decides what is a neighbour
    c.push_back(a);
    c.push_back(b);
  }
  c.n_moving = c.size();
  Box<Dim, Real> box;
  box.upper.fill(Real(8));
  const auto rows = oracle(c.positions(), rc);
  ASSERT_GT(count_pairs(rows), c.size() / 2);
  for (double cell : {1.0, 0.5}) {
    for (Method m : {Method::cell_list, Method::cell_verlet}) {
      SearchParams<Dim, Real> p;
      p.method = m;
      p.radius = rc;
      p.verlet.skin = m == Method::cell_verlet ? rc / 4 : Real(0);
      p.grid.cell_size = static_cast<Real>(cell * double(p.verlet_radius()));
      p.domain.box = box;
      NeighbourList list;
      make_search(p)->find_neighbours(c.positions(), list);
      EXPECT_EQ(compare_with_oracle(list, rows, describe(p)), 0u);
    }
  }
}

}  // namespace
}  // namespace sphns::test
