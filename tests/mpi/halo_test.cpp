// The halo: a local search over owned points plus ghosts finds, for every owned
// point, exactly the neighbours of a serial brute-force search over all points; exchange()
// copies fields exactly and refuses spans that do not match the plan on every rank.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "mpi_test_support.hpp"
#include "sphns/core/error.hpp"
#include "sphns/search/neighbour_search.hpp"

namespace sphns::mpi::test {
namespace {

template <class C>
class HaloTest : public ::testing::Test {};
TYPED_TEST_SUITE(HaloTest, AllConfigs);

constexpr double length = 4, rc = 0.25;

/// Distributes the cloud, plans the halo and searches locally; returns the number of owned
/// points on all ranks whose neighbour ids differ from the oracle's (reporting the first few).
template <int Dim, class Real>
std::size_t search_mismatches(const std::array<bool, Dim>& periodic, double halo) {
  const PointData<Dim, Real> all = global_cloud<Dim, Real>(1500, length, rc, halo, periodic, 0, 7);
  const Distributed<Dim, Real> d(all, cube_params<Dim, Real>(length, halo, periodic));
  const PointData<Dim, Real>&owned = d.owned, &ghosts = d.ghosts;
  const HaloPlan& plan = d.plan;
  EXPECT_EQ(plan.ghosts(), ghosts.size());
  for (const std::uint32_t g : ghosts.id)  // a rank never ghosts its own points
    EXPECT_EQ(std::count(owned.id.begin(), owned.id.end(), g), 0) << "ghost id " << g;

  SearchParams<Dim, Real> search;
  search.radius = Real(rc);
  search.domain.box = d.domain.params().box;
  search.domain.periodic = periodic;
  std::array<std::vector<Real>, Dim> coord;
  Positions<Dim, Real> positions;
  for (int k = 0; k < Dim; ++k) {
    coord[k] = owned.position[k];
    coord[k].insert(coord[k].end(), ghosts.position[k].begin(), ghosts.position[k].end());
    positions.coord[k] = coord[k];
  }
  positions.n_moving = owned.size();
  NeighbourList list;
  make_search(search)->find_neighbours(positions, list);

  std::size_t bad = 0;
  for (std::size_t i = 0; i < owned.size(); ++i) {
    std::vector<std::uint32_t> found;
    for (const Index j : list.neighbours(i))
      found.push_back(j < owned.size() ? owned.id[j] : ghosts.id[j - owned.size()]);
    std::sort(found.begin(), found.end());
    const auto expected = oracle(all, owned.id[i], Real(rc), periodic, Real(length));
    if (found != expected && ++bad <= 3) {
      ADD_FAILURE() << "rank " << world_rank() << ": point id " << owned.id[i] << " has "
                    << found.size() << " neighbours, brute force " << expected.size();
    }
  }
  // Summed over ranks, so that every rank reports a mismatch found on any of them.
  auto mismatches = static_cast<std::uint64_t>(bad);
  MPI_Allreduce(MPI_IN_PLACE, &mismatches, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
  return static_cast<std::size_t>(mismatches);
}

template <int Dim>
std::vector<std::array<bool, Dim>> periodicities() {
  std::array<bool, Dim> none{}, all{}, first{};
  all.fill(true);
  first[0] = true;
  return {none, all, first};
}

TYPED_TEST(HaloTest, LocalSearchPlusHaloIsTheSerialSearch) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  // Halo = rc (the tightest: pairs at the cut-off across a border) and rc + skin.
  for (const double halo : {rc, rc + rc / 4}) {
    for (const auto& periodic : periodicities<D>()) {
      EXPECT_EQ((search_mismatches<D, R>(periodic, halo)), 0u)
          << "halo " << halo << ", periodic axis 0: " << periodic[0];
    }
  }
}

TYPED_TEST(HaloTest, ExchangeCopiesFieldsExactly) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  std::array<bool, D> periodic{};
  periodic.fill(true);
  const PointData<D, R> all = global_cloud<D, R>(800, length, rc, rc, periodic, 2, 11);
  Distributed<D, R> d(all, cube_params<D, R>(length, rc, periodic));
  const PointData<D, R>&owned = d.owned, &ghosts = d.ghosts;
  const HaloPlan& plan = d.plan;
  std::vector<std::vector<R>> ghost_fields(2, std::vector<R>(plan.ghosts(), R(-7)));
  const std::vector<std::span<const R>> in{owned.fields[0], owned.fields[1]};
  const std::vector<std::span<R>> out{ghost_fields[0], ghost_fields[1]};
  d.domain.exchange(plan, in, out);
  for (std::size_t g = 0; g < plan.ghosts(); ++g) {
    for (std::size_t f = 0; f < 2; ++f)
      EXPECT_EQ(ghost_fields[f][g], all.fields[f][ghosts.id[g]]) << "ghost " << g;
    for (int k = 0; k < D; ++k)
      EXPECT_EQ(ghosts.position[k][g], all.position[k][ghosts.id[g]]);
  }
  EXPECT_EQ(d.domain.stats().halo_exchanges, 1u);
  if (world_size() > 1) {
    // Uniform points in a periodic box: every rank has neighbours and ghosts.
    EXPECT_GT(plan.ghosts(), 0u);
    EXPECT_GT(plan.neighbours(), 0u);
  }
}

TYPED_TEST(HaloTest, ExchangeRefusesMismatchedSpansOnEveryRank) {
  constexpr int D = TypeParam::dim;
  using R = typename TypeParam::real;
  const std::array<bool, D> periodic{};
  const PointData<D, R> all = global_cloud<D, R>(300, length, rc, rc, periodic, 1, 3);
  Distributed<D, R> d(all, cube_params<D, R>(length, rc, periodic));
  const HaloPlan& plan = d.plan;
  // Only the last rank passes a ghost span one value too long: every rank must throw, naming it.
  const bool bad = world_rank() == world_size() - 1;
  std::vector<R> ghost_field(plan.ghosts() + (bad ? 1 : 0));
  const std::vector<std::span<const R>> in{d.owned.fields[0]};
  const std::vector<std::span<R>> out{ghost_field};
  try {
    d.domain.exchange(plan, in, out);
    ADD_FAILURE() << "exchange accepted a ghost span of the wrong length";
  } catch (const InvalidParameter& e) {
    EXPECT_NE(std::string(e.what()).find("rank " + std::to_string(world_size() - 1)),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("ghost field 0"), std::string::npos) << e.what();
  }
  // Different numbers of fields on different ranks: refused everywhere too.
  const std::vector<std::span<const R>> none;
  const std::vector<std::span<R>> none_out;
  if (world_size() > 1) {
    const bool with_field = world_rank() == 0;
    std::vector<R> right(plan.ghosts());
    const std::vector<std::span<R>> right_out{right};
    EXPECT_THROW(d.domain.exchange(plan, with_field ? std::span(in) : std::span(none),
                                   with_field ? std::span(right_out) : std::span(none_out)),
                 InvalidParameter);
  }
}

}  // namespace
}  // namespace sphns::mpi::test
