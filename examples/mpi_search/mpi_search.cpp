// A distributed neighbour search with sphns::mpi::Domain (docs/mpi.md, "The distributed domain
// (library)"): every rank makes its share of a random point cloud in a periodic unit cube, the
// domain partitions the cube and migrates the points to their owners, plans the halo and
// exchanges one field, and each rank searches its owned points against owned + ghosts with the
// ordinary NeighbourSearch. Rank 0 prints the per-rank counts and the global number of pairs,
// and checks it against a brute-force count over all points gathered on rank 0.
//
//   mpirun -np 3 build/default/examples/mpi_search/mpi_search [points per rank]
//
// Exit status: 0 when the counts agree, 1 when they do not, 2 for bad input.
#include <mpi.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "sphns/core/error.hpp"
#include "sphns/mpi/domain.hpp"
#include "sphns/search/neighbour_search.hpp"

namespace {

constexpr int Dim = 3;
using Real = double;
using Points = sphns::mpi::PointData<Dim, Real>;
constexpr Real radius = 0.05;  // the search's cut-off
constexpr Real skin = 0.01;    // ghosts reach rc + skin, as a Verlet method would need

/// This rank's share: `n` uniform points in [0, 1)^3 with ids rank * n + i, and a field.
Points make_share(std::size_t n, int rank) {
  std::mt19937_64 rng(1234 + static_cast<unsigned>(rank));
  std::uniform_real_distribution<Real> u(0, 1);
  Points p;
  p.fields.resize(1);  // a "mass" per point, to show the halo exchange
  for (std::size_t i = 0; i < n; ++i) {
    for (auto& axis : p.position)
      axis.push_back(u(rng));
    p.id.push_back(static_cast<std::uint32_t>(static_cast<std::size_t>(rank) * n + i));
    p.fields[0].push_back(1 + 1e-6 * Real(p.id.back()));
  }
  return p;
}

/// Full-list entries of the owned points' rows: each pair is counted once by each of its points,
/// on whichever ranks own them, so the global sum is twice the number of pairs.
std::size_t search_locally(const sphns::mpi::Domain<Dim, Real>& domain, const Points& owned,
                           const Points& ghosts) {
  sphns::SearchParams<Dim, Real> params;
  params.method = sphns::Method::sorted_cells;
  params.radius = radius;
  params.domain.box = domain.params().box;  // the global box: ghosts keep their coordinates
  params.domain.periodic = domain.params().periodic;
  std::array<std::vector<Real>, Dim> coord;
  sphns::Positions<Dim, Real> positions;
  for (int k = 0; k < Dim; ++k) {
    coord[k] = owned.position[k];  // owned first: the queries
    coord[k].insert(coord[k].end(), ghosts.position[k].begin(), ghosts.position[k].end());
    positions.coord[k] = coord[k];
  }
  positions.n_moving = owned.size();  // ghosts are sources only
  sphns::NeighbourList list;
  sphns::make_search(params)->find_neighbours(positions, list);
  return list.pair_count();
}

/// All ranks' coordinates on axis k, on rank 0.
std::vector<Real> gather_axis(const std::vector<Real>& mine, MPI_Comm comm) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const int n = static_cast<int>(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(size)), offsets(counts.size() + 1, 0);
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
  for (std::size_t r = 0; r < counts.size(); ++r)
    offsets[r + 1] = offsets[r] + counts[r];
  std::vector<Real> all(rank == 0 ? static_cast<std::size_t>(offsets.back()) : 0);
  MPI_Gatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0,
              comm);
  return all;
}

/// Pairs within the cut-off among all points, minimum image in the unit cube, by brute force.
std::uint64_t brute_force_pairs(const std::array<std::vector<Real>, Dim>& x) {
  const sphns::MinimumImage<Dim, Real> image = [] {
    sphns::MinimumImage<Dim, Real> m;
    for (int k = 0; k < Dim; ++k)
      m.set_length(k, 1);
    return m;
  }();
  std::uint64_t pairs = 0;
  for (std::size_t i = 0; i < x[0].size(); ++i) {
    for (std::size_t j = i + 1; j < x[0].size(); ++j) {
      Real d2 = 0;
      for (int k = 0; k < Dim; ++k) {
        const Real d = image.wrap(k, x[k][i] - x[k][j]);
        d2 += d * d;
      }
      pairs += d2 < radius * radius ? 1 : 0;
    }
  }
  return pairs;
}

/// Rank 0 prints every rank's owned, ghost, neighbour-rank and list-entry counts, in rank order.
void print_counts(const sphns::mpi::Domain<Dim, Real>& domain,
                  const std::array<std::uint64_t, 4>& mine) {
  std::vector<std::uint64_t> all(4 * static_cast<std::size_t>(domain.size()));
  MPI_Gather(mine.data(), 4, MPI_UINT64_T, all.data(), 4, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  for (int r = 0; domain.rank() == 0 && r < domain.size(); ++r) {
    const std::uint64_t* c = all.data() + 4 * r;
    std::printf("rank %d: %llu owned, %llu ghosts from %llu neighbour ranks, %llu list entries\n",
                r, static_cast<unsigned long long>(c[0]), static_cast<unsigned long long>(c[1]),
                static_cast<unsigned long long>(c[2]), static_cast<unsigned long long>(c[3]));
  }
}

int run(std::size_t points_per_rank) {
  sphns::mpi::DomainParams<Dim, Real> params;
  params.box.lower = {0, 0, 0};
  params.box.upper = {1, 1, 1};
  params.periodic = {true, true, true};
  params.halo_width = radius + skin;
  sphns::mpi::Domain<Dim, Real> domain(MPI_COMM_WORLD, params);
  const int rank = domain.rank();

  Points owned = make_share(points_per_rank, rank);
  domain.partition(owned);  // collective: the same bisection on every rank
  domain.migrate(owned);    // each point to the rank whose subdomain holds it
  Points ghosts;
  const sphns::mpi::HaloPlan plan = domain.plan_halo(owned, ghosts);
  std::vector<Real> ghost_mass(plan.ghosts());
  const std::span<const Real> owned_fields[] = {owned.fields[0]};
  const std::span<Real> ghost_fields[] = {ghost_mass};
  domain.exchange(plan, owned_fields, ghost_fields);
  const std::size_t entries = search_locally(domain, owned, ghosts);

  print_counts(domain, {owned.size(), plan.ghosts(), plan.neighbours(), entries});
  std::uint64_t local = entries, global = 0;
  MPI_Reduce(&local, &global, 1, MPI_UINT64_T, MPI_SUM, 0, MPI_COMM_WORLD);
  std::array<std::vector<Real>, Dim> all;
  for (int k = 0; k < Dim; ++k)
    all[k] = gather_axis(owned.position[k], MPI_COMM_WORLD);
  int status = 0;
  if (rank == 0) {
    const std::uint64_t expected = brute_force_pairs(all);
    const std::uint64_t pairs = global / 2;
    if (pairs == expected) {
      std::printf("mpi_search: %llu pairs, as brute force\n",
                  static_cast<unsigned long long>(pairs));
    } else {
      std::printf("mpi_search: %llu pairs, but brute force finds %llu\n",
                  static_cast<unsigned long long>(pairs),
                  static_cast<unsigned long long>(expected));
      status = 1;
    }
  }
  MPI_Bcast(&status, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int status = 0;
  try {
    const std::size_t n = argc > 1 ? std::stoul(argv[1]) : 2000;
    status = run(n);
  } catch (const sphns::Error& e) {  // the domain's errors reach every rank alike
    std::fprintf(stderr, "mpi_search: %s\n", e.what());
    status = 2;
  } catch (const std::logic_error&) {  // std::stoul: not a number (same on every rank)
    std::fprintf(stderr, "mpi_search: bad point count '%s'\n", argv[1]);
    status = 2;
  }
  MPI_Finalize();
  return status;
}
