#pragma once
// Inputs and the serial oracle of the distributed-domain tests. Every rank builds the same global
// cloud from a fixed seed and takes its share, so each rank can check its results against the
// whole set without gathering it.

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <random>
#include <type_traits>
#include <vector>

#include "../search/test_support.hpp"
#include "sphns/mpi/domain.hpp"

namespace sphns::mpi::test {

// The search tests' four configurations (Dim x Real).
using sphns::test::AllConfigs;
using sphns::test::Config;

inline int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}
inline int world_size() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

template <int Dim, class Real>
void push_point(PointData<Dim, Real>& p, const std::type_identity_t<std::array<Real, Dim>>& x) {
  for (int k = 0; k < Dim; ++k)
    p.position[k].push_back(x[k]);
  p.id.push_back(static_cast<std::uint32_t>(p.id.size()));
}

/// The global cloud in the box [0, length)^Dim: `n` uniform random points, then, across every
/// border b = j * cell on each axis k (b = 0 too when seam[k]: the pair then straddles the
/// periodic seam), a pair exactly rc apart (not neighbours: the contract is strict) and a pair 7/8
/// rc apart. Choose dyadic length, rc and cell so that these distances are exact in float. Ids are
/// the indices; `fields` random fields.
template <int Dim, class Real>
PointData<Dim, Real> global_cloud(std::size_t n, double length, double rc, double cell,
                                  const std::array<bool, Dim>& seam, std::size_t fields,
                                  unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, length);
  const auto draw = [&] {
    const auto v = static_cast<Real>(u(rng));
    return v < Real(length) ? v : Real(0);
  };
  PointData<Dim, Real> p;
  for (std::size_t i = 0; i < n; ++i) {
    std::array<Real, Dim> x{};
    for (auto& c : x)
      c = draw();
    push_point(p, x);
  }
  const auto wrap = [&](double v) { return static_cast<Real>(v < 0 ? v + length : v); };
  for (int k = 0; k < Dim; ++k) {
    for (double b = seam[k] ? 0 : cell; b < length - rc; b += cell) {
      for (const double gap : {rc, 0.875 * rc}) {
        std::array<Real, Dim> a{};
        for (auto& c : a)
          c = draw();
        std::array<Real, Dim> c2 = a;
        a[k] = wrap(b - rc / 2);
        c2[k] = wrap(b - rc / 2 + gap);
        push_point(p, a);
        push_point(p, c2);
      }
    }
  }
  std::uniform_real_distribution<double> f(-1, 1);
  p.fields.assign(fields, {});
  for (auto& field : p.fields) {
    for (std::size_t i = 0; i < p.size(); ++i)
      field.push_back(static_cast<Real>(f(rng)));
  }
  return p;
}

/// The points i of `all` with keep(i), in order.
template <int Dim, class Real, class Keep>
PointData<Dim, Real> select(const PointData<Dim, Real>& all, Keep keep) {
  PointData<Dim, Real> p;
  p.fields.resize(all.fields.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (!keep(i))
      continue;
    for (int k = 0; k < Dim; ++k)
      p.position[k].push_back(all.position[k][i]);
    for (std::size_t f = 0; f < all.fields.size(); ++f)
      p.fields[f].push_back(all.fields[f][i]);
    p.id.push_back(all.id[i]);
  }
  return p;
}

template <int Dim, class Real>
std::array<Real, Dim> point(const PointData<Dim, Real>& p, std::size_t i) {
  std::array<Real, Dim> x{};
  for (int k = 0; k < Dim; ++k)
    x[k] = p.position[k][i];
  return x;
}

/// The bits of a value, to compare positions bit for bit.
template <class Real>
auto bits(Real v) {
  return std::bit_cast<std::conditional_t<sizeof(Real) == 4, std::uint32_t, std::uint64_t>>(v);
}

/// This rank's initial share: every size-th point.
template <int Dim, class Real>
PointData<Dim, Real> round_robin_share(const PointData<Dim, Real>& all, int rank, int size) {
  return select(all, [&](std::size_t i) { return static_cast<int>(i % size) == rank; });
}

/// All ranks' ids, gathered on every rank.
inline std::vector<std::uint32_t> gather_ids(const std::vector<std::uint32_t>& mine) {
  const int size = world_size();
  const int n = static_cast<int>(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(size)), offsets(counts.size() + 1, 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  for (std::size_t r = 0; r < counts.size(); ++r)
    offsets[r + 1] = offsets[r] + counts[r];
  std::vector<std::uint32_t> all(static_cast<std::size_t>(offsets.back()));
  MPI_Allgatherv(mine.data(), n, MPI_UINT32_T, all.data(), counts.data(), offsets.data(),
                 MPI_UINT32_T, MPI_COMM_WORLD);
  return all;
}

/// The serial oracle: sorted ids j != i of `all` with squared distance < rc^2, the periodic
/// minimum image written out (d = x_j - x_i; d -= L if d > L/2, d += L if d < -L/2), in Real.
template <int Dim, class Real>
std::vector<std::uint32_t> oracle(const PointData<Dim, Real>& all, std::size_t i,
                                  std::type_identity_t<Real> rc,
                                  const std::type_identity_t<std::array<bool, Dim>>& periodic,
                                  std::type_identity_t<Real> length) {
  std::vector<std::uint32_t> ids;
  for (std::size_t j = 0; j < all.size(); ++j) {
    Real d2 = 0;
    for (int k = 0; k < Dim; ++k) {
      Real d = all.position[k][j] - all.position[k][i];
      if (periodic[k] && d > length / 2)
        d -= length;
      else if (periodic[k] && d < -length / 2)
        d += length;
      d2 += d * d;
    }
    if (j != i && d2 < rc * rc)
      ids.push_back(all.id[j]);
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

template <int Dim, class Real>
DomainParams<Dim, Real> cube_params(double length, double halo, std::array<bool, Dim> periodic) {
  DomainParams<Dim, Real> p;
  p.box.lower.fill(Real(0));
  p.box.upper.fill(static_cast<Real>(length));
  p.periodic = periodic;
  p.halo_width = halo;
  return p;
}

/// A cloud distributed over MPI_COMM_WORLD: shared round robin, partitioned, migrated, with its
/// halo planned.
template <int Dim, class Real>
struct Distributed {
  Domain<Dim, Real> domain;
  PointData<Dim, Real> owned, ghosts;
  HaloPlan plan;
  Distributed(const PointData<Dim, Real>& all, const DomainParams<Dim, Real>& params)
      : domain(MPI_COMM_WORLD, params), owned(round_robin_share(all, world_rank(), world_size())) {
    domain.partition(owned);
    domain.migrate(owned);
    plan = domain.plan_halo(owned, ghosts);
  }
};

}  // namespace sphns::mpi::test
