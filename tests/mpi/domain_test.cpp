// The decomposition and migration of the distributed domain: balance, tiling, cell
// borders, determinism, migration preserving every point bit for bit in the documented order,
// rebalancing, and errors that reach every rank naming the failing one.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mpi_test_support.hpp"
#include "sphns/core/error.hpp"

namespace sphns::mpi::test {
namespace {

template <class C>
class DomainTest : public ::testing::Test {};
TYPED_TEST_SUITE(DomainTest, AllConfigs);

constexpr double length = 1, cell = 1.0 / 64;

template <int Dim, class Real>
PointData<Dim, Real> uniform_cloud(std::size_t n, unsigned seed) {
  return global_cloud<Dim, Real>(n, length, cell, cell, std::array<bool, Dim>{}, 2, seed);
}

bool inside(double v, double lo, double hi) {
  return lo <= v && v < hi;
}

TYPED_TEST(DomainTest, PartitionBalancesWithinTheCellSlabs) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  const std::size_t n = 6000;
  const PointData<D, R> all = global_cloud<D, R>(n, length, cell, cell, {}, 0, 5);
  PointData<D, R> owned = round_robin_share(all, world_rank(), world_size());
  Domain<D, R> domain(MPI_COMM_WORLD, cube_params<D, R>(length, cell, {}));
  domain.partition(owned);
  domain.migrate(owned);
  // Each cut is within half a slab of proportional; a slab of a node holds at most as many
  // points as the fullest slab of the whole box, and errors add up over the tree's levels.
  std::size_t fullest = 0;
  for (int k = 0; k < D; ++k) {
    std::vector<std::size_t> slab(64, 0);
    for (const R x : all.position[k])
      ++slab[std::min<std::size_t>(63, static_cast<std::size_t>(double(x) / cell))];
    fullest = std::max(fullest, *std::max_element(slab.begin(), slab.end()));
  }
  const int levels = static_cast<int>(std::ceil(std::log2(world_size())));
  const double mean = double(all.size()) / world_size();
  EXPECT_LE(std::abs(double(owned.size()) - mean), levels * double(fullest))
      << "rank " << world_rank() << " owns " << owned.size() << ", mean " << mean;
  // Every point owned exactly once.
  std::vector<std::uint32_t> ids = gather_ids(owned.id);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids.size(), all.size());
  EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end()) << "an id owned twice";
  for (std::size_t i = 0; i < owned.size(); ++i)
    EXPECT_EQ(domain.owner(point(owned, i)), world_rank());
}

TYPED_TEST(DomainTest, SubdomainsTileTheBoxOnCellBorders) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  for (const bool periodic_first : {false, true}) {
    std::array<bool, D> periodic{};
    periodic[0] = periodic_first;
    const PointData<D, R> all = global_cloud<D, R>(3000, length, cell, cell, {}, 0, 9);
    PointData<D, R> owned = round_robin_share(all, world_rank(), world_size());
    Domain<D, R> domain(MPI_COMM_WORLD, cube_params<D, R>(length, cell, periodic));
    domain.partition(owned);
    // Probes inside the box and, on non-periodic axes, outside it: in exactly one subdomain,
    // the owner's.
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-0.5, 1.5);
    for (int probe = 0; probe < 2000; ++probe) {
      std::array<R, D> x{};
      for (int k = 0; k < D; ++k) {
        x[k] = static_cast<R>(u(rng));
        if (periodic[k])
          x[k] = static_cast<R>(std::fmod(double(x[k]) + 1, 1.0));
      }
      int containing = 0, last = -1;
      for (int r = 0; r < domain.size(); ++r) {
        bool in = true;
        for (int k = 0; k < D; ++k)
          in = in && inside(x[k], domain.subdomain(r).lower[k], domain.subdomain(r).upper[k]);
        if (in) {
          ++containing;
          last = r;
        }
      }
      EXPECT_EQ(containing, 1);
      EXPECT_EQ(last, domain.owner(x));
    }
    // Every face is a cell border (box.lower + j * cell, rounded to Real) or an outer face.
    for (int r = 0; r < domain.size(); ++r) {
      for (int k = 0; k < D; ++k) {
        for (const R face : {domain.subdomain(r).lower[k], domain.subdomain(r).upper[k]}) {
          if (std::isinf(face)) {
            EXPECT_FALSE(periodic[k]);
            continue;
          }
          const double j = std::round(double(face) / cell);
          EXPECT_EQ(face, static_cast<R>(j * cell)) << "rank " << r << " axis " << k;
        }
      }
    }
  }
}

TYPED_TEST(DomainTest, PartitionDependsOnlyOnTheGlobalPointSet) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  const PointData<D, R> all = uniform_cloud<D, R>(2000, 13);
  const int rank = world_rank(), size = world_size();
  const auto params = cube_params<D, R>(length, cell, {});
  Domain<D, R> a(MPI_COMM_WORLD, params), b(MPI_COMM_WORLD, params);
  a.partition(round_robin_share(all, rank, size));
  a.partition(round_robin_share(all, rank, size));  // twice: the same boxes
  // Another distribution of the same points: contiguous blocks, reversed ranks.
  b.partition(select(all, [&](std::size_t i) {
    return static_cast<int>(i * size / all.size()) == size - 1 - rank;
  }));
  for (int r = 0; r < size; ++r) {
    for (int k = 0; k < D; ++k) {
      EXPECT_EQ(a.subdomain(r).lower[k], b.subdomain(r).lower[k]);
      EXPECT_EQ(a.subdomain(r).upper[k], b.subdomain(r).upper[k]);
    }
  }
  // Every rank computed the same tree: compare with rank 0's.
  std::vector<double> faces;
  for (int r = 0; r < size; ++r) {
    for (int k = 0; k < D; ++k) {
      faces.push_back(a.subdomain(r).lower[k]);
      faces.push_back(a.subdomain(r).upper[k]);
    }
  }
  std::vector<double> root = faces;
  MPI_Bcast(root.data(), static_cast<int>(root.size()), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  EXPECT_EQ(faces, root);
  EXPECT_EQ(a.stats().partitions, 2u);
}

TYPED_TEST(DomainTest, MigrationMovesPointsToTheirOwnerBitForBit) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  const PointData<D, R> all = uniform_cloud<D, R>(2500, 17);
  const int rank = world_rank(), size = world_size();
  Domain<D, R> domain(MPI_COMM_WORLD, cube_params<D, R>(length, cell, {}));
  PointData<D, R> owned = round_robin_share(all, rank, size);
  domain.partition(owned);
  domain.migrate(owned);
  // The documented order: this rank's stayers in their order, then each source rank's points
  // in its order.
  const auto mine = [&](std::size_t i, int source) {
    return static_cast<int>(i % size) == source && domain.owner(point(all, i)) == rank;
  };
  std::vector<std::uint32_t> expected;
  for (int s = -1; s < size; ++s) {
    const int source = s < 0 ? rank : s;
    if (s == rank)
      continue;
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (mine(i, source))
        expected.push_back(all.id[i]);
    }
  }
  EXPECT_EQ(owned.id, expected);
  for (std::size_t i = 0; i < owned.size(); ++i) {
    const std::uint32_t id = owned.id[i];
    for (int k = 0; k < D; ++k)
      EXPECT_EQ(bits(owned.position[k][i]), bits(all.position[k][id]));
    for (std::size_t f = 0; f < all.fields.size(); ++f)
      EXPECT_EQ(owned.fields[f][i], all.fields[f][id]);
  }
  // A second migration moves nothing.
  const std::uint64_t moved = domain.stats().migrated_points;
  domain.migrate(owned);
  EXPECT_EQ(domain.stats().migrated_points, moved);
  EXPECT_EQ(owned.id, expected);
  EXPECT_EQ(domain.stats().migrations, 2u);
}

TYPED_TEST(DomainTest, RebalanceOnlyAboveTheThreshold) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  const PointData<D, R> all = uniform_cloud<D, R>(2000, 19);
  const int rank = world_rank(), size = world_size();
  // Everything on rank 0: the imbalance is size - 1.
  const auto on_rank0 = [&] { return select(all, [&](std::size_t) { return rank == 0; }); };
  auto params = cube_params<D, R>(length, cell, {});
  params.rebalance_threshold = size - 1;  // not exceeded: equal
  Domain<D, R> lazy(MPI_COMM_WORLD, params);
  PointData<D, R> owned = on_rank0();
  EXPECT_DOUBLE_EQ(lazy.imbalance(owned.size()), size - 1);
  EXPECT_FALSE(lazy.rebalance(owned));
  EXPECT_EQ(owned.size(), rank == 0 ? all.size() : 0u);
  EXPECT_EQ(lazy.stats().partitions, 0u);

  params.rebalance_threshold = std::max(0.0, size - 1.5);
  Domain<D, R> eager(MPI_COMM_WORLD, params);
  EXPECT_EQ(eager.rebalance(owned), size > 1);
  if (size > 1) {
    EXPECT_LT(eager.imbalance(owned.size()), 0.1);
    EXPECT_FALSE(eager.rebalance(owned));  // balanced now
  }
  for (std::size_t i = 0; i < owned.size(); ++i)
    EXPECT_EQ(eager.owner(point(owned, i)), rank);
}

template <int D, class R>
void expect_bad(DomainParams<D, R> p, const std::string& field) {
  try {
    p.validate();
    ADD_FAILURE() << field << ": accepted";
  } catch (const InvalidParameter& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TYPED_TEST(DomainTest, BadParametersNameTheField) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  const auto good = cube_params<D, R>(length, cell, {});
  EXPECT_NO_THROW(good.validate());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double h : {0.0, -1.0, nan}) {
    auto p = good;
    p.halo_width = h;
    expect_bad(p, "halo_width");
  }
  for (const double c : {-1.0, nan}) {
    auto p = good;
    p.cell_size = c;
    expect_bad(p, "cell_size");
  }
  for (const double t : {-0.1, nan}) {
    auto p = good;
    p.rebalance_threshold = t;
    expect_bad(p, "rebalance_threshold");
  }
  auto inverted = good;
  inverted.box.lower[1] = R(2);
  expect_bad(inverted, "box");
  auto flat = good;
  flat.box.upper[0] = R(0);
  flat.periodic[0] = true;
  expect_bad(flat, "periodic axis 0");
  EXPECT_THROW((Domain<D, R>(MPI_COMM_WORLD, flat)), InvalidParameter);
}

/// Runs `call` with a bad point on the last rank only: every rank must throw InvalidInput whose
/// message names that rank, the point's id and the axis.
template <class Call>
void expect_error_on_every_rank(Call call, const std::string& what) {
  const int bad_rank = world_size() - 1;
  try {
    call(world_rank() == bad_rank);
    ADD_FAILURE() << what << ": accepted";
  } catch (const InvalidInput& e) {
    const std::string m = e.what();
    for (const std::string& part :
         std::vector<std::string>{"rank " + std::to_string(bad_rank), "id 4", "axis 1"})
      EXPECT_NE(m.find(part), std::string::npos) << what << ": " << m;
  }
}

TYPED_TEST(DomainTest, BadPositionsFailOnEveryRankNamingTheRank) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  std::array<bool, D> periodic{};
  periodic[1] = true;
  const PointData<D, R> all = uniform_cloud<D, R>(100, 23);
  Domain<D, R> domain(MPI_COMM_WORLD, cube_params<D, R>(length, cell, periodic));
  const auto with_bad_point = [&](bool bad, R value) {
    PointData<D, R> p = select(all, [](std::size_t i) { return i < 10; });
    if (bad)
      p.position[1][4] = value;
    return p;
  };
  const R nan = std::numeric_limits<R>::quiet_NaN();
  expect_error_on_every_rank([&](bool bad) { domain.partition(with_bad_point(bad, nan)); },
                             "partition with NaN");
  expect_error_on_every_rank(
      [&](bool bad) {
        PointData<D, R> p = with_bad_point(bad, R(1));  // upper bound of a periodic axis
        domain.migrate(p);
      },
      "migrate outside the periodic box");
  expect_error_on_every_rank(
      [&](bool bad) {
        PointData<D, R> p = with_bad_point(bad, std::numeric_limits<R>::infinity());
        PointData<D, R> ghosts;
        (void)domain.plan_halo(p, ghosts);
      },
      "plan_halo with infinity");
}

}  // namespace
}  // namespace sphns::mpi::test
