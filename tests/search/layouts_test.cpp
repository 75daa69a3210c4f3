// Positions in any layout (AxisView): structure of arrays, one interleaved array, records with
// extra fields, axes of different strides, a broadcast axis. Every method must give the lists of
// the plain arrays bit for bit (rows in the same order), over moving steps (Verlet reuse), on
// periodic boxes and with radii, and those lists must be the oracle's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "sphns/core/error.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/point_sets.hpp"
#include "test_support.hpp"

namespace sphns::test {
namespace {

template <class C>
class Layouts : public ::testing::Test {};
TYPED_TEST_SUITE(Layouts, AllConfigs);

/// The points of `cloud` copied into the named layout; `storage` owns the values, the returned
/// positions view them.
///   interleaved: x0 y0 [z0] x1 ... (interleaved_positions);
///   records: Dim + 3 values per point, the coordinates at an offset of 2 (an id and a mass
///            before them, a radius after);
///   mixed: axis 0 a plain array, the other axes interleaved in one array of stride Dim - 1
///          (Dim == 3) or a record of stride 3 (Dim == 2).
template <int Dim, class Real>
Positions<Dim, Real> lay_out(const PointCloud<Dim, Real>& cloud, const std::string& layout,
                             std::vector<Real>& storage) {
  const std::size_t n = cloud.size();
  Positions<Dim, Real> p;
  p.n_moving = cloud.n_moving;
  if (layout == "interleaved") {
    storage.resize(n * Dim);
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < Dim; ++k)
        storage[i * Dim + std::size_t(k)] = cloud.coord[k][i];
    }
    return interleaved_positions<Dim, Real>(storage, cloud.n_moving);
  }
  if (layout == "records") {
    constexpr std::size_t stride = Dim + 3;
    storage.assign(n * stride, Real(-7));
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < Dim; ++k)
        storage[i * stride + 2 + std::size_t(k)] = cloud.coord[k][i];
    }
    for (int k = 0; k < Dim; ++k)
      p.coord[k] = AxisView<Real>(storage.data() + 2 + k, n, stride);
    return p;
  }
  // mixed
  const std::size_t rest = Dim == 3 ? 2 : 3;
  storage.assign(n + n * rest, Real(5));
  for (std::size_t i = 0; i < n; ++i) {
    storage[i] = cloud.coord[0][i];
    for (int k = 1; k < Dim; ++k)
      storage[n + i * rest + std::size_t(k - 1)] = cloud.coord[k][i];
  }
  p.coord[0] = AxisView<Real>(storage.data(), n, 1);
  for (int k = 1; k < Dim; ++k)
    p.coord[k] = AxisView<Real>(storage.data() + n + (k - 1), n, rest);
  return p;
}

/// Every method, with its threads and kernels, full and half lists.
template <int Dim, class Real>
std::vector<SearchParams<Dim, Real>> methods(Real radius) {
  std::vector<SearchParams<Dim, Real>> out;
  for (ListKind kind : {ListKind::full, ListKind::half}) {
    for (Method m : all_methods) {
      SearchParams<Dim, Real> p;
      p.radius = radius;
      p.list_kind = kind;
      p.method = m;
      if (keeps_verlet_lists(m))
        p.verlet.skin = radius / 4;
      for (int threads : {1, 2}) {
        p.threads = threads;
        out.push_back(p);
        if (m == Method::sorted_cells) {
          p.simd = false;
          out.push_back(p);
          p.simd = true;
        }
      }
    }
  }
  return out;
}

/// Moves every point of `cloud` by up to `step` per axis (deterministic for `seed`).
template <int Dim, class Real>
void jiggle(PointCloud<Dim, Real>& cloud, Real step, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < Dim; ++k) {
    for (Real& x : cloud.coord[k])
      x = static_cast<Real>(double(x) + double(step) * u(rng));
  }
}

TYPED_TEST(Layouts, EveryMethodGivesThePlainArraysListsInEveryLayout) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  for (const std::string input : {"jittered", "two_sets", "lattice"}) {
    Input<Dim, Real> in;
    for (auto& candidate : standard_inputs<Dim, Real>()) {
      if (candidate.name == input)
        in = std::move(candidate);
    }
    for (const auto& params : methods<Dim, Real>(in.radius)) {
      for (const std::string layout : {"interleaved", "records", "mixed"}) {
        PointCloud<Dim, Real> cloud = in.cloud;
        auto plain = make_search(params);
        auto laid = make_search(params);
        NeighbourList expected, got;
        // Three steps of motion below the skin, then one above it: reuse and rebuild.
        for (int step = 0; step < 4; ++step) {
          std::vector<Real> storage;
          const Positions<Dim, Real> p = lay_out(cloud, layout, storage);
          plain->find_neighbours(cloud.positions(), expected);
          laid->find_neighbours(p, got);
          const std::string what = input + " " + layout + " step " + std::to_string(step) + " " +
                                   describe(params) + " threads " + std::to_string(params.threads);
          ASSERT_EQ(got, expected) << what;
          if (step == 0) {
            EXPECT_EQ(compare_with_oracle(got, oracle(p, in.radius), what), 0u);
          }
          jiggle(cloud, in.radius * Real(step == 2 ? 0.3 : 0.02), 17 + std::uint64_t(step));
        }
        EXPECT_EQ(laid->stats().full_rebuilds, plain->stats().full_rebuilds);
      }
    }
  }
}

TYPED_TEST(Layouts, PeriodicBoxesAndRadiiInterleaved) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  const Real extent = 4, radius = Real(0.6);
  const PointCloud<Dim, Real> cloud = uniform_random<Dim, Real>(900, extent, 5);
  std::vector<Real> radii(cloud.size());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.25, 1.0);
  for (Real& r : radii)
    r = static_cast<Real>(double(radius) * u(rng));
  for (Method m : {Method::brute_force, Method::sorted_cells, Method::sorted_verlet}) {
    for (const RadiusRule rule :
         {RadiusRule::gather, RadiusRule::scatter, RadiusRule::max, RadiusRule::mean}) {
      SearchParams<Dim, Real> params;
      params.method = m;
      params.radius = radius;
      params.radius_rule = rule;
      params.domain.box = Box<Dim, Real>{};
      params.domain.box->upper.fill(extent);
      params.domain.periodic.fill(true);
      params.domain.periodic[0] = false;
      if (m == Method::sorted_verlet)
        params.verlet.skin = radius / 4;
      std::vector<Real> storage;
      Positions<Dim, Real> laid = lay_out(cloud, "interleaved", storage);
      Positions<Dim, Real> plain = cloud.positions();
      laid.radii = radii;
      plain.radii = radii;
      NeighbourList expected, got;
      make_search(params)->find_neighbours(plain, expected);
      make_search(params)->find_neighbours(laid, got);
      ASSERT_GT(expected.pair_count(), cloud.size());
      EXPECT_EQ(got, expected) << to_string(m) << " " << to_string(rule);
    }
  }
}

TYPED_TEST(Layouts, BroadcastAxisIsOneValueForAll) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  // Points on the plane x_last = 0.5: the last axis as one value of stride 0, or as an array.
  PointCloud<Dim, Real> cloud = uniform_random<Dim, Real>(700, Real(5), 8);
  const Real plane = Real(0.5);
  std::fill(cloud.coord[Dim - 1].begin(), cloud.coord[Dim - 1].end(), plane);
  Positions<Dim, Real> p = cloud.positions();
  p.coord[Dim - 1] = AxisView<Real>(&plane, cloud.size(), 0);
  SearchParams<Dim, Real> params;
  params.radius = Real(0.5);
  NeighbourList expected, got;
  make_search(params)->find_neighbours(cloud.positions(), expected);
  make_search(params)->find_neighbours(p, got);
  ASSERT_GT(expected.pair_count(), cloud.size());
  EXPECT_EQ(got, expected);
}

TYPED_TEST(Layouts, PointSetsBorrowPartsOfOneInterleavedArray) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  PointCloud<Dim, Real> cloud = uniform_random<Dim, Real>(1000, Real(Dim == 2 ? 8 : 4), 21);
  std::vector<Real> storage;
  const Positions<Dim, Real> all = lay_out(cloud, "interleaved", storage);
  const std::size_t split = 600;
  SearchParams<Dim, Real> params;
  params.radius = Real(0.6);
  using Coordinates = typename PointSets<Dim, Real>::Coordinates;
  Coordinates a, b, b_plain;
  for (int k = 0; k < Dim; ++k) {
    a[k] = all.coord[k].part(0, split);
    b[k] = all.coord[k].part(split, cloud.size() - split);
    b_plain[k] = std::span<const Real>(cloud.coord[k]).subspan(split);
  }
  PointSets<Dim, Real> chained(params), copied(params);
  chained.add_set(a);
  chained.add_set(b);
  copied.add_set(a);
  copied.add_set(b_plain);  // a plain array after an interleaved one: no chain, a copy
  chained.find_neighbours();
  copied.find_neighbours();
  for (int k = 0; k < Dim; ++k) {
    EXPECT_EQ(chained.combined_positions().coord[k].first(), storage.data() + k);
    EXPECT_EQ(chained.combined_positions().coord[k].stride(), std::size_t{Dim});
    EXPECT_EQ(copied.combined_positions().coord[k].stride(), 1u);
  }
  NeighbourList direct;
  Positions<Dim, Real> whole = cloud.positions();
  make_search(params)->find_neighbours(whole, direct);
  for (std::size_t q = 0; q < 2; ++q) {
    for (std::size_t s = 0; s < 2; ++s) {
      EXPECT_EQ(chained.neighbours(q, s), copied.neighbours(q, s)) << q << " " << s;
    }
  }
  NeighbourList combined;
  chained.find_combined(combined);
  EXPECT_EQ(combined, direct);
}

TYPED_TEST(Layouts, ViewsIterateAsRangesOfTheirValues) {
  using Real = typename TypeParam::real;
  const std::vector<Real> records = {0, 10, 1, 11, 2, 12, 3, 13};
  const AxisView<Real> second(records.data() + 1, 4, 2);
  EXPECT_EQ(std::vector<Real>(second.begin(), second.end()), (std::vector<Real>{10, 11, 12, 13}));
  EXPECT_EQ(second.end() - second.begin(), 4);
  EXPECT_EQ(*std::max_element(second.begin(), second.end()), Real(13));
  EXPECT_EQ(second.begin()[2], Real(12));
  EXPECT_EQ(*(second.end() - 1), Real(13));
  const AxisView<Real> part = second.part(1, 2);
  EXPECT_EQ(std::vector<Real>(part.begin(), part.end()), (std::vector<Real>{11, 12}));
  const Real plane = 7;
  const AxisView<Real> broadcast(&plane, 5, 0);
  EXPECT_EQ(std::count(broadcast.begin(), broadcast.end(), Real(7)), 5);
  EXPECT_EQ(broadcast.end() - broadcast.begin(), 5);
}

TYPED_TEST(Layouts, BadInterleavedInputIsAClearError) {
  constexpr int Dim = TypeParam::dim;
  using Real = typename TypeParam::real;
  const std::vector<Real> seven(7, Real(1));
  try {
    (void)interleaved_positions<Dim, Real>(seven);
    FAIL() << "7 values were taken as whole points";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("not a whole number of " + std::to_string(Dim) + "D"),
              std::string::npos)
        << e.what();
  }
  // A non-finite coordinate is named by its particle, not by its place in the array.
  std::vector<Real> xyz(Dim * 10, Real(0.25));
  xyz[Dim * 6 + 1] = std::numeric_limits<Real>::quiet_NaN();
  const Positions<Dim, Real> p = interleaved_positions<Dim, Real>(xyz);
  NeighbourList out;
  SearchParams<Dim, Real> params;
  params.radius = 1;
  try {
    make_search(params)->find_neighbours(p, out);
    FAIL() << "a NaN coordinate was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("particle 6 has a non-finite coordinate"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("on axis 1"), std::string::npos) << e.what();
  }
  Positions<Dim, Real> null_axis = p;
  null_axis.coord[0] = AxisView<Real>(nullptr, 10, 1);
  EXPECT_THROW(make_search(params)->find_neighbours(null_axis, out), InvalidInput);
}

}  // namespace
}  // namespace sphns::test
