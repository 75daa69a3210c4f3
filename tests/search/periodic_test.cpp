// Periodic domains (minimum image): every method x {2D, 3D} x {float, double} against an
// oracle that applies the contract's formula literally (docs/design.md, "Periodic domains"):
// d = x_j - x_i, then d -= L if d > L/2 or d += L if d < -L/2, in the working precision; the
// squared distance sums these d in axis order; a neighbour is strictly below rc^2.
//
// Test names carry the method (Periodic/2d_float_cell_list.*), so a run can leave some out.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "sphns/core/error.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/sparse_cell_grid.hpp"
#include "test_support.hpp"

namespace sphns::test {
namespace {

// --- the oracle and the inputs --------------------------------------------------------------

/// A value on a dyadic grid of step 1/1024: sums and differences of such values are exact in
/// float and double, so the constructed seam pairs sit exactly where the test says.
template <class Real>
Real dyadic(double v) {
  return static_cast<Real>(std::round(v * 1024.0) / 1024.0);
}

/// Wraps point i back into the box the way a caller would: [lo, hi) on a periodic axis,
/// clamped into [lo, hi] on an open one.
template <int Dim, class Real>
void wrap_into(PointCloud<Dim, Real>& c, std::size_t i, const Domain<Dim, Real>& domain) {
  for (int k = 0; k < Dim; ++k) {
    const Real lo = domain.box->lower[k], hi = domain.box->upper[k];
    Real& x = c.coord[k][i];
    if (!domain.periodic[k]) {
      x = std::clamp(x, lo, hi);
      continue;
    }
    const Real length = hi - lo;
    if (x >= hi)
      x -= length;
    else if (x < lo)
      x += length;
    if (x >= hi || x < lo)  // rounding at the seam: the seam's lower side
      x = lo;
  }
}

template <int Dim, class Real>
struct PeriodicInput {
  std::string name;
  PointCloud<Dim, Real> cloud;
  Real radius;
  Domain<Dim, Real> domain;
};

/// A box [lo, lo + length) per axis (dyadic values) with the given axes periodic.
template <int Dim, class Real>
Domain<Dim, Real> make_domain(double lo, std::array<double, Dim> length,
                              std::array<bool, Dim> periodic) {
  Domain<Dim, Real> d;
  Box<Dim, Real> box;
  for (int k = 0; k < Dim; ++k) {
    box.lower[k] = dyadic<Real>(lo + 0.25 * k);
    box.upper[k] = dyadic<Real>(double(box.lower[k]) + length[k]);
  }
  d.box = box;
  d.periodic = periodic;
  return d;
}

template <int Dim>
std::array<double, Dim> filled(double v) {
  std::array<double, Dim> a{};
  a.fill(v);
  return a;
}
template <int Dim>
std::array<bool, Dim> all_axes() {
  std::array<bool, Dim> a{};
  a.fill(true);
  return a;
}

/// Jittered points filling the box at about `spacing`, wrapped into it, all moving.
template <int Dim, class Real>
PointCloud<Dim, Real> jittered_in(const Domain<Dim, Real>& domain, double spacing,
                                  std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.35, 0.35);
  std::array<std::size_t, Dim> per{};
  std::size_t total = 1;
  for (int k = 0; k < Dim; ++k) {
    per[k] = static_cast<std::size_t>(
        std::floor(double(domain.box->upper[k] - domain.box->lower[k]) / spacing));
    total *= per[k];
  }
  PointCloud<Dim, Real> c;
  for (std::size_t q = 0; q < total; ++q) {
    std::array<Real, Dim> x{};
    std::size_t rem = q;
    for (int k = 0; k < Dim; ++k) {
      const double cell = double(rem % per[k]) + 0.5 + jitter(rng);
      rem /= per[k];
      x[k] = static_cast<Real>(double(domain.box->lower[k]) + cell * spacing);
    }
    c.push_back(x);
    wrap_into(c, c.size() - 1, domain);
  }
  c.n_moving = c.size();
  return c;
}

/// A constructed seam pair: j is (not) a neighbour of i by the contract.
struct SeamPair {
  Index i, j;
  bool neighbour;
};

/// Appends pairs across the seam of periodic axis k whose wrapped separation computed by the
/// contract is exactly rc (not neighbours) and one coordinate ulp inside (neighbours), each in
/// both index orders (the low point first, then the high one). On the dyadic grid
/// x_hi - x_lo = L - rc exactly and the wrap subtracts L exactly, so d = -rc.
template <int Dim, class Real>
void add_seam_pairs(PointCloud<Dim, Real>& c, const Domain<Dim, Real>& domain, int k, Real rc,
                    std::vector<SeamPair>& pairs) {
  const auto& box = *domain.box;
  const Real length = box.upper[k] - box.lower[k];
  for (int variant = 0; variant < 4; ++variant) {
    std::array<Real, Dim> low{};
    for (int a = 0; a < Dim; ++a) {
      const double span = double(box.upper[a] - box.lower[a]);
      low[a] = dyadic<Real>(double(box.lower[a]) + span * (0.15 + 0.2 * variant + 0.05 * a));
    }
    low[k] = dyadic<Real>(double(box.lower[k]) + 0.1 * double(rc) * (1 + variant));
    std::array<Real, Dim> high = low;
    high[k] = low[k] + (length - rc);
    // One step inside: the nearest coordinate whose computed separation moved off L - rc.
    const bool inside = variant % 2 == 1;
    while (inside && Real(high[k] - low[k]) == length - rc)
      high[k] = std::nextafter(high[k], std::numeric_limits<Real>::infinity());
    const bool low_first = variant < 2;
    const auto first = static_cast<Index>(c.size());
    c.push_back(low_first ? low : high);
    c.push_back(low_first ? high : low);
    pairs.push_back({first, static_cast<Index>(first + 1), inside});
  }
  c.n_moving = c.size();
}

/// The configurations of method m: cell sides rc, rc/2, 0.7 rc (of the reach for
/// cell-verlet) and the default, both refresh policies where they exist (the paper's only when
/// `paper` is set: it may miss pairs over moving steps), full and half lists.
template <int Dim, class Real>
std::vector<SearchParams<Dim, Real>> method_configurations(Method m, Real rc,
                                                           const Domain<Dim, Real>& domain,
                                                           bool paper = true) {
  std::vector<SearchParams<Dim, Real>> out;
  const std::vector<double> cells = {0.0, 1.0, 0.5, 0.7};
  std::vector<RefreshPolicy> policies = {RefreshPolicy::safe};
  if (paper)
    policies.push_back(RefreshPolicy::paper);
  for (ListKind kind : {ListKind::full, ListKind::half}) {
    SearchParams<Dim, Real> p;
    p.method = m;
    p.radius = rc;
    p.list_kind = kind;
    p.domain = domain;
    p.threads = 1;
    const bool verlet =
        m == Method::verlet_list || m == Method::cell_verlet || m == Method::sorted_verlet;
    if (verlet)
      p.verlet.skin = static_cast<Real>(0.3 * double(rc));
    const Real reach = p.verlet_radius();
    switch (m) {
      case Method::brute_force:
      case Method::auto_tune:
        out.push_back(p);
        break;
      case Method::verlet_list:
        for (RefreshPolicy policy : policies) {
          p.verlet.refresh = policy;
          out.push_back(p);
        }
        break;
      case Method::cell_list:
      case Method::cell_verlet:
      case Method::sorted_cells:
      case Method::sorted_verlet:
        for (double cell : cells) {
          p.grid.cell_size = static_cast<Real>(cell * double(reach));
          for (RefreshPolicy policy : policies) {
            p.verlet.refresh = policy;
            if (policy == RefreshPolicy::paper && m != Method::cell_verlet)
              continue;
            p.grid.update = cell == 0.7 ? CellUpdate::rebuild : CellUpdate::incremental;
            out.push_back(p);
          }
        }
        break;
    }
  }
  return out;
}

/// Jittered inputs over boxes of 2, 3, 4 and many cells per axis (lengths not multiples of any
/// cell side, boxes off the origin), all axes periodic or only some.
template <int Dim, class Real>
std::vector<PeriodicInput<Dim, Real>> periodic_inputs() {
  std::vector<PeriodicInput<Dim, Real>> in;
  const Real rc = 1;
  const double spacing = Dim == 2 ? 0.45 : 0.6;
  auto add = [&](std::string name, double lo, std::array<double, Dim> length,
                 std::array<bool, Dim> periodic, double space, std::uint64_t seed) {
    const auto domain = make_domain<Dim, Real>(lo, length, periodic);
    in.push_back({std::move(name), jittered_in<Dim, Real>(domain, space, seed), rc, domain});
  };
  add("two_cells", -1.1, filled<Dim>(2.2), all_axes<Dim>(), spacing, 1);
  add("three_cells", 0.0, filled<Dim>(3.3), all_axes<Dim>(), spacing, 2);
  add("four_cells", 5.3, filled<Dim>(4.6), all_axes<Dim>(), spacing, 3);
  add("many_cells", -7.7, filled<Dim>(Dim == 2 ? 9.37 : 6.37), all_axes<Dim>(),
      Dim == 2 ? 0.5 : 0.7, 4);
  add("far_from_origin", 1000.3, filled<Dim>(5.9), all_axes<Dim>(), Dim == 2 ? 0.5 : 0.8, 5);
  std::array<bool, Dim> first{}, last{};
  first[0] = true;
  last[Dim - 1] = true;
  if constexpr (Dim == 3)
    first[2] = true;  // 3D: axes x and z periodic, y open
  add("mixed_first", -2.0, filled<Dim>(4.4), first, spacing, 6);
  add("mixed_last", 0.3, filled<Dim>(3.6), last, spacing, 7);
  return in;
}

/// Runs every configuration of m on the input (two searches each: build, then reuse) and
/// compares full and half lists with the oracle.
template <int Dim, class Real>
void expect_exact(Method m, const PeriodicInput<Dim, Real>& input) {
  const auto positions = input.cloud.positions();
  const auto rows = periodic_oracle(positions, input.radius, input.domain);
  ASSERT_GT(count_pairs(rows), positions.n_moving) << input.name << ": degenerate input";
  for (const auto& params : method_configurations(m, input.radius, input.domain)) {
    auto search = make_search(params);
    NeighbourList list;
    for (int rep = 0; rep < 2; ++rep) {
      search->find_neighbours(positions, list);
      EXPECT_EQ(compare_with_oracle(list, rows, input.name + " " + describe(params)), 0u);
    }
  }
}

// --- typed over (Dim, Real, method) ---------------------------------------------------------

template <int D, class R, Method M>
struct Case {
  static constexpr int dim = D;
  using real = R;
  static constexpr Method method = M;
};

struct CaseName {
  template <class T>
  static std::string GetName(int) {
    std::string m(to_string(T::method));
    std::replace(m.begin(), m.end(), '-', '_');
    return std::to_string(T::dim) + "d_" +
           (std::is_same_v<typename T::real, float> ? "float_" : "double_") + m;
  }
};

#define SPHNS_CASES(D, R)                                                                          \
  Case<D, R, Method::brute_force>, Case<D, R, Method::verlet_list>, Case<D, R, Method::cell_list>, \
      Case<D, R, Method::cell_verlet>, Case<D, R, Method::sorted_cells>,                           \
      Case<D, R, Method::sorted_verlet>, Case<D, R, Method::auto_tune>
using PeriodicCases = ::testing::Types<SPHNS_CASES(2, float), SPHNS_CASES(2, double),
                                       SPHNS_CASES(3, float), SPHNS_CASES(3, double)>;
#undef SPHNS_CASES
// The methods that keep Verlet lists.
#define SPHNS_CASES(D, R)                                           \
  Case<D, R, Method::verlet_list>, Case<D, R, Method::cell_verlet>, \
      Case<D, R, Method::sorted_verlet>
using PeriodicVerletCases = ::testing::Types<SPHNS_CASES(2, float), SPHNS_CASES(2, double),
                                             SPHNS_CASES(3, float), SPHNS_CASES(3, double)>;
#undef SPHNS_CASES

template <class C>
class Periodic : public ::testing::Test {};
TYPED_TEST_SUITE(Periodic, PeriodicCases, CaseName);
template <class C>
class PeriodicVerlet : public ::testing::Test {};
TYPED_TEST_SUITE(PeriodicVerlet, PeriodicVerletCases, CaseName);

static_assert(std::size(all_methods) == 7, "PeriodicCases must name every method");

template <int Dim, class Real>
void seam_pairs_at_and_just_inside_the_cut_off(Method m) {
  const Real rc = 1;
  // 2, 3, 4 and 7 cells of side rc per axis; the last one also with an open axis.
  for (double length : {2.2, 3.3, 4.6, 7.7}) {
    std::array<bool, Dim> periodic = all_axes<Dim>();
    if (length > 7)
      periodic[Dim - 1] = false;
    const auto domain = make_domain<Dim, Real>(-1.3, filled<Dim>(length), periodic);
    auto c = jittered_in<Dim, Real>(domain, 0.6, 12);  // background
    std::vector<SeamPair> pairs;
    for (int k = 0; k < Dim; ++k) {
      if (periodic[k])
        add_seam_pairs(c, domain, k, rc, pairs);
    }
    const auto rows = periodic_oracle(c.positions(), rc, domain);
    for (const SeamPair& s : pairs) {
      const bool found = std::find(rows[s.i].begin(), rows[s.i].end(), s.j) != rows[s.i].end();
      ASSERT_EQ(found, s.neighbour) << "the construction: pair " << s.i << ", " << s.j;
    }
    const PeriodicInput<Dim, Real> input{"seam L=" + std::to_string(length), c, rc, domain};
    expect_exact(m, input);
  }
}

template <int Dim, class Real>
void corner_pair_at_the_cut_off_across_two_seams(Method m) {
  // L = 4, rc = 1.25: d = (-0.75, -1) across the corner, d^2 = 1.5625 = rc^2 exactly
  // (excluded); the same pair one ulp closer on axis 1 is included.
  const Real rc = Real(1.25);
  const auto domain = make_domain<Dim, Real>(-1.5, filled<Dim>(4.0), all_axes<Dim>());
  const auto& box = *domain.box;
  PointCloud<Dim, Real> c;
  for (int variant = 0; variant < 2; ++variant) {
    std::array<Real, Dim> a{};
    for (int k = 0; k < Dim; ++k)
      a[k] = box.lower[k] + Real(0.5);
    a[0] = box.lower[0] + Real(0.125 + 0.375 * variant);
    a[1] = box.lower[1] + Real(0.25 + 0.5 * variant);
    std::array<Real, Dim> b = a;
    b[0] = a[0] + Real(4 - 0.75);
    b[1] = a[1] + Real(4 - 1.0);
    while (variant == 1 && b[1] - a[1] == Real(3))  // one step closer on axis 1
      b[1] = std::nextafter(b[1], Real(100));
    c.push_back(a);
    c.push_back(b);
  }
  c.n_moving = c.size();
  const auto rows = periodic_oracle(c.positions(), rc, domain);
  ASSERT_EQ(std::count(rows[0].begin(), rows[0].end(), Index{1}), 0);
  ASSERT_EQ(std::count(rows[2].begin(), rows[2].end(), Index{3}), 1);
  expect_exact(m, PeriodicInput<Dim, Real>{"corner", c, rc, domain});
}

template <int Dim, class Real>
void jittered_inputs_few_and_many_cells_mixed_axes(Method m) {
  for (const auto& input : periodic_inputs<Dim, Real>())
    expect_exact(m, input);
}

template <int Dim, class Real>
void moving_steps_wrapped_across_the_seam_by_the_caller(Method m) {
  for (auto input : periodic_inputs<Dim, Real>()) {
    if (input.name != "three_cells" && input.name != "many_cells" && input.name != "mixed_first")
      continue;
    std::mt19937_64 rng(17);
    std::normal_distribution<double> g(0.0, 0.04);  // ~0.04 rc per step and axis
    std::vector<std::array<double, Dim>> velocity(input.cloud.size());
    for (auto& v : velocity)
      for (auto& vk : v)
        vk = g(rng) + 0.04;  // a drift, so that many particles cross the seam
    const auto configs = method_configurations(m, input.radius, input.domain, false);
    std::vector<std::unique_ptr<NeighbourSearch<Dim, Real>>> searches;
    for (const auto& p : configs)
      searches.push_back(make_search(p));
    std::size_t crossings = 0;
    NeighbourList list;
    for (int step = 0; step < 20; ++step) {
      for (std::size_t i = 0; i < input.cloud.size(); ++i) {
        for (int k = 0; k < Dim; ++k) {
          const Real before = input.cloud.coord[k][i];
          input.cloud.coord[k][i] += static_cast<Real>(velocity[i][k]);
          wrap_into(input.cloud, i, input.domain);
          crossings += std::abs(input.cloud.coord[k][i] - before) > Real(1);
        }
      }
      const auto positions = input.cloud.positions();
      const auto rows = periodic_oracle(positions, input.radius, input.domain);
      for (std::size_t s = 0; s < searches.size(); ++s) {
        searches[s]->find_neighbours(positions, list);
        EXPECT_EQ(compare_with_oracle(
                      list, rows,
                      input.name + " step " + std::to_string(step) + " " + describe(configs[s])),
                  0u);
      }
    }
    EXPECT_GT(crossings, 10u) << input.name << ": the steps must cross the seam";
  }
}

template <int Dim, class Real>
void displacement_across_the_seam_is_the_wrapped_one(Method m) {
  auto input = periodic_inputs<Dim, Real>()[2];  // four_cells
  const auto& box = *input.domain.box;
  const Real rc = input.radius;
  // Particle 0 just below the seam on axis 0; then wrapped by the caller to just above it: it
  // moved 0.02 rc, far below the skin (0.3 rc), so no list is rebuilt or refreshed.
  input.cloud.coord[0][0] = box.upper[0] - Real(0.01) * rc;
  for (auto p : method_configurations(m, rc, input.domain)) {
    if (p.list_kind == ListKind::half)
      continue;
    auto cloud = input.cloud;
    auto search = make_search(p);
    NeighbourList list;
    search->find_neighbours(cloud.positions(), list);
    cloud.coord[0][0] = box.lower[0] + Real(0.01) * rc;
    search->find_neighbours(cloud.positions(), list);
    const auto rows = periodic_oracle(cloud.positions(), rc, input.domain);
    EXPECT_EQ(compare_with_oracle(list, rows, describe(p)), 0u);
    EXPECT_EQ(search->stats().full_rebuilds, 1u) << describe(p);
    EXPECT_EQ(search->stats().refreshed_particles, cloud.n_moving) << describe(p);
  }
}

// --- errors --------------------------------------------------------------------------------

template <class Error, class F>
void expect_error(F&& f, const std::vector<std::string>& words, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << what << ": no error";
  } catch (const Error& e) {
    for (const auto& w : words)
      EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << what << ": " << e.what();
  }
}

template <int Dim, class Real>
void periodic_axis_without_a_box_or_with_too_large_a_radius_is_rejected(Method m) {
  SearchParams<Dim, Real> p;
  p.method = m;
  p.radius = 1;
  p.verlet.skin = Real(0.2);
  p.domain.periodic[Dim - 1] = true;
  expect_error<InvalidParameter>([&] { (void)make_search(p); },
                                 {"axis " + std::to_string(Dim - 1), "no box"}, "no box");
  for (double length : {2.0, 1.9}) {  // rc = L/2 and rc > L/2
    p.domain = make_domain<Dim, Real>(0.5, filled<Dim>(4.0), {});
    p.domain.periodic[0] = true;
    p.domain.box->upper[0] = p.domain.box->lower[0] + Real(length);
    expect_error<InvalidParameter>([&] { (void)make_search(p); }, {"half the periodic length"},
                                   "rc >= L/2");
  }
}

template <int Dim, class Real>
void particle_on_the_upper_face_or_outside_is_rejected(Method m) {
  for (auto p : method_configurations(
           m, Real(1), make_domain<Dim, Real>(-1.0, filled<Dim>(3.3), all_axes<Dim>()))) {
    const auto& box = *p.domain.box;
    const auto clean = jittered_in<Dim, Real>(p.domain, 0.5, 8);
    // x == hi on the last axis (periodic: excluded), then x < lo on axis 0.
    auto on_face = clean;
    on_face.coord[Dim - 1][3] = box.upper[Dim - 1];
    NeighbourList list;
    expect_error<InvalidInput>(
        [&] { make_search(p)->find_neighbours(on_face.positions(), list); },
        {"particle 3", "axis " + std::to_string(Dim - 1), "outside the domain"}, describe(p));
    auto below = clean;
    below.coord[0][5] = std::nextafter(box.lower[0], Real(-100));
    expect_error<InvalidInput>([&] { make_search(p)->find_neighbours(below.positions(), list); },
                               {"particle 5", "axis 0"}, describe(p));
    // Later searches check too: a particle the caller forgot to wrap.
    auto search = make_search(p);
    search->find_neighbours(clean.positions(), list);
    auto escaped = clean;
    escaped.coord[0][7] = box.upper[0] + Real(0.1);
    expect_error<InvalidInput>([&] { search->find_neighbours(escaped.positions(), list); },
                               {"particle 7", "axis 0"}, describe(p) + " (second search)");
  }
}

template <int Dim, class Real>
void open_axis_of_a_mixed_domain_keeps_its_upper_face(Method m) {
  std::array<bool, Dim> periodic{};
  periodic[0] = true;
  const auto domain = make_domain<Dim, Real>(0.0, filled<Dim>(3.3), periodic);
  auto c = jittered_in<Dim, Real>(domain, 0.5, 9);
  c.coord[Dim - 1][2] = domain.box->upper[Dim - 1];  // on the open axis's upper face: inside
  const auto rows = periodic_oracle(c.positions(), Real(1), domain);
  for (const auto& p : method_configurations(m, Real(1), domain)) {
    NeighbourList list;
    make_search(p)->find_neighbours(c.positions(), list);
    EXPECT_EQ(compare_with_oracle(list, rows, describe(p)), 0u);
  }
}

// --- the typed tests: the bodies above are templates of (Dim, Real) only, with the method a
// run-time argument, so each is compiled 4 times rather than once per method (compile time).

#define SPHNS_PERIODIC_TEST(Suite, Name, body)                         \
  TYPED_TEST(Suite, Name) {                                            \
    body<TypeParam::dim, typename TypeParam::real>(TypeParam::method); \
  }
SPHNS_PERIODIC_TEST(Periodic, SeamPairsAtAndJustInsideTheCutOff,
                    seam_pairs_at_and_just_inside_the_cut_off)
SPHNS_PERIODIC_TEST(Periodic, CornerPairAtTheCutOffAcrossTwoSeams,
                    corner_pair_at_the_cut_off_across_two_seams)
SPHNS_PERIODIC_TEST(Periodic, JitteredInputsFewAndManyCellsMixedAxes,
                    jittered_inputs_few_and_many_cells_mixed_axes)
SPHNS_PERIODIC_TEST(Periodic, MovingStepsWrappedAcrossTheSeamByTheCaller,
                    moving_steps_wrapped_across_the_seam_by_the_caller)
SPHNS_PERIODIC_TEST(PeriodicVerlet, DisplacementAcrossTheSeamIsTheWrappedOne,
                    displacement_across_the_seam_is_the_wrapped_one)
SPHNS_PERIODIC_TEST(Periodic, PeriodicAxisWithoutABoxOrWithTooLargeARadiusIsRejected,
                    periodic_axis_without_a_box_or_with_too_large_a_radius_is_rejected)
SPHNS_PERIODIC_TEST(Periodic, ParticleOnTheUpperFaceOrOutsideIsRejected,
                    particle_on_the_upper_face_or_outside_is_rejected)
SPHNS_PERIODIC_TEST(Periodic, OpenAxisOfAMixedDomainKeepsItsUpperFace,
                    open_axis_of_a_mixed_domain_keeps_its_upper_face)
#undef SPHNS_PERIODIC_TEST

// --- the sparse grid on periodic axes -------------------------------------------------------

template <class C>
class PeriodicGrid : public ::testing::Test {};
TYPED_TEST_SUITE(PeriodicGrid, AllConfigs);

TYPED_TEST(PeriodicGrid, AxisHoldsFloorOfLengthOverSideCellsAndTheStencilWraps) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  // L = 3.7 with side 1 (3 cells of 1.233), side 0.5 (7 cells, m = 2: 5 of 7 per axis) and
  // side 0.7 (5 cells, m = 2: all 5 once); L = 2.2 with side 0.5 (4 cells, m = 2: all once).
  struct Layout {
    double length, side;
    std::int64_t cells, per_axis_stencil;
  };
  for (const Layout l : {Layout{3.7, 1.0, 3, 3}, Layout{3.7, 0.5, 7, 5}, Layout{3.7, 0.7, 5, 5},
                         Layout{2.2, 0.5, 4, 4}}) {
    std::array<bool, Dim> periodic = all_axes<Dim>();
    periodic[Dim - 1] = false;  // one open axis for comparison
    const auto domain = make_domain<Dim, Real>(-0.4, filled<Dim>(l.length), periodic);
    const auto c = jittered_in<Dim, Real>(domain, 0.3, 10);
    GridOptions<Dim, Real> options;
    options.cell_size = static_cast<Real>(l.side);
    SparseCellGrid<Dim, Real> grid;
    grid.build(c.positions(), Real(1), options, domain);
    const auto& n = grid.cells_per_axis();
    for (int k = 0; k < Dim - 1; ++k)
      EXPECT_EQ(n[k], l.cells) << "L " << l.length << " side " << l.side;
    EXPECT_EQ(grid.upper()[0] - grid.lower()[0],
              double(domain.box->upper[0] - domain.box->lower[0]));
    for (std::size_t i = 0; i < c.size(); ++i) {
      const auto cells = grid.adjoining(grid.cell_of(i));
      std::vector<std::uint32_t> sorted(cells.begin(), cells.end());
      std::sort(sorted.begin(), sorted.end());
      ASSERT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end())
          << "a cell twice in the stencil";
      // Open last axis: clamped; periodic axes: min(2m + 1, n) cells each.
      std::uint32_t rem = grid.cell_of(i) % static_cast<std::uint32_t>(n[Dim - 1]);
      const std::int64_t m = grid.reach();
      const std::int64_t open = std::min<std::int64_t>(n[Dim - 1] - 1, rem + m) -
                                std::max<std::int64_t>(0, std::int64_t(rem) - m) + 1;
      std::int64_t expected = open;
      for (int k = 0; k < Dim - 1; ++k)
        expected *= l.per_axis_stencil;
      ASSERT_EQ(std::int64_t(cells.size()), expected);
    }
    grid.check_invariants();
  }
}

TYPED_TEST(PeriodicGrid, CellsAtTheSeamAdjoinAcrossIt) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  const auto domain = make_domain<Dim, Real>(0.0, filled<Dim>(5.5), all_axes<Dim>());
  PointCloud<Dim, Real> c;
  std::array<Real, Dim> low{}, high{};
  for (int k = 0; k < Dim; ++k) {
    low[k] = domain.box->lower[k] + Real(0.1);
    high[k] = domain.box->lower[k] + Real(5.4);
  }
  c.push_back(low);
  c.push_back(high);
  c.n_moving = 2;
  SparseCellGrid<Dim, Real> grid;
  grid.build(c.positions(), Real(1), GridOptions<Dim, Real>{}, domain);
  ASSERT_EQ(grid.cells_per_axis()[0], 5);
  const auto around = grid.adjoining(grid.cell_of(0));
  EXPECT_NE(std::find(around.begin(), around.end(), grid.cell_of(1)), around.end())
      << "the corner cells adjoin through the seams";
  // Moving a particle across the seam is an ordinary cell migration, not a re-lay.
  c.coord[0][1] = domain.box->lower[0] + Real(0.2);
  ASSERT_TRUE(grid.update(c.positions()));
  EXPECT_EQ(grid.last_migrations(), 1u);
  grid.check_invariants();
}

}  // namespace
}  // namespace sphns::test
