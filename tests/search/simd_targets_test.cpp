// Every compiled SIMD target, forced in turn: the SIMD filters (sorted-cells and the Verlet
// filter) must return exactly the oracle's sets, and lists identical entry for entry to the
// plain reference loops, in 2D and 3D, float and double, full and half, open and periodic
// boxes, with pairs exactly at the cut-off and one ulp inside it, across cell faces and seams.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/simd.hpp"
#include "test_support.hpp"

namespace sphns::test {
namespace {

template <class C>
class SimdTargets : public ::testing::Test {
 protected:
  void TearDown() override { reset_simd_target(); }
};
TYPED_TEST_SUITE(SimdTargets, AllConfigs);

/// Points in [0, 2)^Dim (dyadic box, rc = 1/8): random ones, plus pairs exactly rc apart and
/// one ulp inside rc, straddling the cell faces (multiples of rc) and the periodic seam x = 0.
template <int Dim, class Real>
PointCloud<Dim, Real> cut_off_pairs(Real rc, std::uint64_t seed) {
  PointCloud<Dim, Real> c;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 2.0);
  for (int n = 0; n < 600; ++n) {
    std::array<Real, Dim> a;
    for (int k = 0; k < Dim; ++k)
      a[k] = static_cast<Real>(u(rng));
    for (int k = 0; k < Dim; ++k)
      a[k] = std::min(a[k], std::nextafter(Real(2), Real(0)));
    c.push_back(a);
  }
  const Real inside = std::nextafter(rc, Real(0));
  for (int q = 0; q < 64; ++q) {
    const int k = q % Dim;
    std::array<Real, Dim> a, b;
    for (int l = 0; l < Dim; ++l)
      a[l] = b[l] = Real(0.0625) * Real(1 + (q * 7 + l * 3) % 30);
    const Real gap = q % 2 ? rc : inside;
    if (q % 4 < 2) {  // across a cell face: a at a multiple of rc
      a[k] = rc * Real(1 + q % 13);
      b[k] = a[k] + gap;
    } else {  // across the seam: wrapped distance exactly rc, or the nearest value below it
      a[k] = Real(0.0625);
      b[k] = q % 2 ? Real(1.9375) : std::nextafter(Real(1.9375), Real(2));
    }
    c.push_back(a);
    c.push_back(b);
  }
  c.n_moving = c.size() - 40;  // the last points are sources only
  return c;
}

template <int Dim, class Real>
std::vector<SearchParams<Dim, Real>> simd_configurations(Real rc, const Domain<Dim, Real>& dom) {
  std::vector<SearchParams<Dim, Real>> out;
  SearchParams<Dim, Real> p;
  p.radius = rc;
  p.domain = dom;
  for (ListKind kind : {ListKind::full, ListKind::half}) {
    p.list_kind = kind;
    p.verlet.skin = 0;
    p.method = Method::sorted_cells;
    for (double cell : {1.0, 0.5}) {
      p.grid.cell_size = static_cast<Real>(cell * double(rc));
      out.push_back(p);
    }
    p.grid.cell_size = 0;
    p.verlet.skin = rc / 4;
    for (Method m : {Method::sorted_verlet, Method::cell_verlet, Method::verlet_list}) {
      p.method = m;
      out.push_back(p);
    }
  }
  return out;
}

template <int Dim, class Real>
void expect_identical(const NeighbourList& a, const NeighbourList& b, const std::string& what) {
  EXPECT_EQ(a.offsets, b.offsets) << what;
  EXPECT_EQ(a.indices, b.indices) << what;
}

template <int Dim, class Real>
void check_every_target(const PointCloud<Dim, Real>& cloud, Real rc,
                        const Domain<Dim, Real>& domain, const std::string& name) {
  const auto positions = cloud.positions();
  const auto rows = periodic_oracle(positions, rc, domain);
  ASSERT_GT(count_pairs(rows), positions.n_moving / 2) << name << ": degenerate input";
  const auto targets = available_simd_targets();
  ASSERT_FALSE(targets.empty());
  for (auto params : simd_configurations(rc, domain)) {
    const std::string what = name + " " + std::string(to_string(params.method)) + " " +
                             std::string(to_string(params.list_kind)) +
                             " cell=" + std::to_string(params.grid.cell_size);
    params.simd = false;
    NeighbourList plain;
    make_search(params)->find_neighbours(positions, plain);
    EXPECT_EQ(compare_with_oracle(plain, rows, what + " plain"), 0u);
    params.simd = true;
    for (const auto& target : targets) {
      force_simd_target(target);
      ASSERT_EQ(simd_target(), target);
      NeighbourList list;
      auto search = make_search(params);
      search->find_neighbours(positions, list);
      search->find_neighbours(positions, list);  // steady state: buffers and lists reused
      expect_identical<Dim, Real>(list, plain, what + " on " + target);
      reset_simd_target();
    }
  }
}

TYPED_TEST(SimdTargets, EveryTargetGivesTheReferenceListsInAnOpenBox) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  const Real rc = Real(0.125);
  check_every_target(cut_off_pairs<Dim, Real>(rc, 5), rc, Domain<Dim, Real>{}, "open");
  for (const auto& input : standard_inputs<Dim, Real>()) {
    if (input.name == "dam break" || input.name == "jittered lattice")
      check_every_target(input.cloud, input.radius, Domain<Dim, Real>{}, input.name);
  }
}

TYPED_TEST(SimdTargets, EveryTargetGivesTheReferenceListsInAPeriodicBox) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  const Real rc = Real(0.125);
  Domain<Dim, Real> domain;
  domain.box = Box<Dim, Real>{};
  domain.box->upper.fill(Real(2));
  const auto cloud = cut_off_pairs<Dim, Real>(rc, 9);
  domain.periodic.fill(true);
  check_every_target(cloud, rc, domain, "periodic");
  domain.periodic.fill(false);
  domain.periodic[0] = true;  // mixed: only x wraps
  check_every_target(cloud, rc, domain, "periodic x");
  domain.periodic.fill(false);
  domain.periodic[Dim - 1] = true;  // the contiguous (last) axis wraps
  check_every_target(cloud, rc, domain, "periodic last axis");
}

TEST(SimdTargetControl, NamesTheTargetsAndRejectsUnknownOnes) {
  const auto targets = available_simd_targets();
  ASSERT_FALSE(targets.empty());
  EXPECT_EQ(simd_target(), targets.front());  // the best one by default
  try {
    force_simd_target("NO-SUCH-TARGET");
    FAIL() << "accepted an unknown target";
  } catch (const InvalidParameter& e) {
    EXPECT_NE(std::string(e.what()).find(targets.front()), std::string::npos) << e.what();
  }
  EXPECT_EQ(simd_target(), targets.front());
  force_simd_target(targets.back());
  EXPECT_EQ(simd_target(), targets.back());
  EXPECT_EQ(available_simd_targets(), targets);  // still every target, not just the forced one
  reset_simd_target();
  EXPECT_EQ(simd_target(), targets.front());
}

}  // namespace
}  // namespace sphns::test
