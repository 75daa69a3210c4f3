#pragma once
// Inputs and the independent brute-force oracle shared by the search tests. Every generator is
// deterministic for its seed.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "sphns/cases/dam_break.hpp"
#include "sphns/cases/point_cloud.hpp"
#include "sphns/search/neighbour_list.hpp"
#include "sphns/search/params.hpp"
#include "sphns/search/positions.hpp"

namespace sphns::test {

template <int D, class R>
struct Config {
  static constexpr int dim = D;
  using real = R;
};
using AllConfigs =
    ::testing::Types<Config<2, float>, Config<2, double>, Config<3, float>, Config<3, double>>;

/// The oracle: rows[i] = sorted {j != i : squared_distance(i, j) < radius^2}, computed by the
/// most direct double loop (deliberately not the library's BruteForceSearch).
template <int Dim, class Real>
std::vector<std::vector<Index>> oracle(const Positions<Dim, Real>& p, Real radius) {
  const Real r2 = radius * radius;
  std::vector<std::vector<Index>> rows(p.moving());
  for (std::size_t i = 0; i < p.moving(); ++i) {
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (j != i && squared_distance(p, i, j) < r2)
        rows[i].push_back(static_cast<Index>(j));
    }
  }
  return rows;
}

/// The periodic oracle: rows[i] = sorted {j != i : wrapped squared distance < radius^2}, the
/// contract's formula written out (d = x_j - x_i, d -= L if d > L/2, d += L if d < -L/2, on
/// the periodic axes of `domain`), deliberately not the library's MinimumImage.
/// The oracles' squared distance of i and j: the contract's formula written out (d = x_j - x_i,
/// d -= L if d > L/2, d += L if d < -L/2, on the periodic axes of `domain`), deliberately not
/// the library's MinimumImage.
template <int Dim, class Real>
Real oracle_squared_distance(const Positions<Dim, Real>& p, std::size_t i, std::size_t j,
                             const Domain<Dim, Real>& domain) {
  Real d2 = 0;
  for (int k = 0; k < Dim; ++k) {
    const Real length = domain.periodic[k] ? domain.box->upper[k] - domain.box->lower[k] : Real(0);
    Real d = p.coord[k][j] - p.coord[k][i];
    if (domain.periodic[k] && d > length / 2)
      d -= length;
    else if (domain.periodic[k] && d < -length / 2)
      d += length;
    d2 += d * d;
  }
  return d2;
}

template <int Dim, class Real>
std::vector<std::vector<Index>> periodic_oracle(const Positions<Dim, Real>& p, Real radius,
                                                const Domain<Dim, Real>& domain) {
  const Real r2 = radius * radius;
  std::vector<std::vector<Index>> rows(p.moving());
  for (std::size_t i = 0; i < p.moving(); ++i) {
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (j != i && oracle_squared_distance(p, i, j, domain) < r2)
        rows[i].push_back(static_cast<Index>(j));
    }
  }
  return rows;
}

/// Compares a list with the oracle rows (full: all of them; half: the j > i part). Returns the
/// number of missing plus extra entries and reports the first few differences.
inline std::size_t compare_with_oracle(NeighbourList list,
                                       const std::vector<std::vector<Index>>& rows,
                                       const std::string& what) {
  std::size_t bad = 0;
  if (list.size() != rows.size()) {
    ADD_FAILURE() << what << ": " << list.size() << " rows, expected " << rows.size();
    return rows.size() + 1;
  }
  list.sort_rows();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    std::vector<Index> expected;
    for (const Index j : rows[i]) {
      if (list.kind == ListKind::full || j > i)
        expected.push_back(j);
    }
    const auto got = list.neighbours(i);
    std::vector<Index> have(got.begin(), got.end());
    if (have != expected) {
      std::vector<Index> missing, extra;
      std::set_difference(expected.begin(), expected.end(), have.begin(), have.end(),
                          std::back_inserter(missing));
      std::set_difference(have.begin(), have.end(), expected.begin(), expected.end(),
                          std::back_inserter(extra));
      bad += missing.size() + extra.size() + (missing.empty() && extra.empty());
      if (bad < 5) {
        ADD_FAILURE() << what << ": row " << i << " has " << missing.size() << " missing ("
                      << (missing.empty() ? -1 : int(missing[0])) << " ...) and " << extra.size()
                      << " extra (" << (extra.empty() ? -1 : int(extra[0])) << " ...)";
      }
    }
  }
  return bad;
}

/// A search configuration in one line, for failure messages.
template <int Dim, class Real>
std::string describe(const SearchParams<Dim, Real>& p) {
  std::ostringstream s;
  s << to_string(p.method) << " " << to_string(p.list_kind) << " skin=" << p.verlet.skin
    << " refresh=" << to_string(p.verlet.refresh) << " cell=" << p.grid.cell_size
    << " update=" << to_string(p.grid.update);
  return s.str();
}

inline std::uint64_t count_pairs(const std::vector<std::vector<Index>>& rows) {
  std::uint64_t n = 0;
  for (const auto& r : rows)
    n += r.size();
  return n;
}

/// A named input with the radius to search it with.
template <int Dim, class Real>
struct Input {
  std::string name;
  PointCloud<Dim, Real> cloud;
  Real radius;
};

template <int Dim, class Real>
PointCloud<Dim, Real> uniform_random(std::size_t n, Real extent, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, double(extent));
  PointCloud<Dim, Real> c;
  for (std::size_t i = 0; i < n; ++i) {
    std::array<Real, Dim> x;
    for (int k = 0; k < Dim; ++k)
      x[k] = static_cast<Real>(u(rng));
    c.push_back(x);
  }
  c.n_moving = n;
  return c;
}

/// A regular lattice of spacing `s` (a power of two, so coordinates and s^2 are exact).
template <int Dim, class Real>
PointCloud<Dim, Real> lattice(std::size_t per_axis, Real s) {
  std::array<std::size_t, Dim> n;
  n.fill(per_axis);
  return make_jittered_lattice<Dim, Real>(n, s, Real(0), 1);
}

/// Gaussian clusters of very different densities plus a few isolated points.
template <int Dim, class Real>
PointCloud<Dim, Real> clustered(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double extent = Dim == 2 ? 10.0 : 4.0;
  std::uniform_real_distribution<double> u(0.0, extent);
  PointCloud<Dim, Real> c;
  const int clusters = 6;
  for (int q = 0; q < clusters; ++q) {
    std::array<double, Dim> centre;
    for (int k = 0; k < Dim; ++k)
      centre[k] = u(rng);
    std::normal_distribution<double> g(0.0, (0.05 + 0.3 * q) * extent / 10.0);
    for (std::size_t i = 0; i < n / clusters; ++i) {
      std::array<Real, Dim> x;
      for (int k = 0; k < Dim; ++k)
        x[k] = static_cast<Real>(centre[k] + g(rng));
      c.push_back(x);
    }
  }
  for (int i = 0; i < 5; ++i) {
    std::array<Real, Dim> x;
    for (int k = 0; k < Dim; ++k)
      x[k] = static_cast<Real>(u(rng) * 1.6 - 0.3 * extent);
    c.push_back(x);
  }
  c.n_moving = c.size();
  return c;
}

/// A small version of the paper's dam-break initial state (fluid first, then boundary).
template <int Dim, class Real>
PointCloud<Dim, Real> small_dam_break() {
  DamBreakGeometry g;
  g.column_width = Dim == 2 ? 1.0 : 0.4;
  g.column_height = Dim == 2 ? 0.7 : 0.32;
  g.channel_length = Dim == 2 ? 2.5 : 0.8;
  g.wall_height = Dim == 2 ? 1.0 : 0.4;
  g.channel_width = 0.24;
  g.spacing = 0.04;
  return make_dam_break<Dim, Real>(g);
}

/// The standard inputs of the conformance suite.
template <int Dim, class Real>
std::vector<Input<Dim, Real>> standard_inputs() {
  std::vector<Input<Dim, Real>> in;
  const std::size_t n = Dim == 2 ? 1000 : 1200;
  // ~20 (2D) / ~30 (3D) neighbours per particle.
  const Real extent = Real(Dim == 2 ? 8 : 4);
  const Real r_random = Real(Dim == 2 ? 0.65 : 0.6);
  in.push_back({"uniform", uniform_random<Dim, Real>(n, extent, 42), r_random});
  // Lattice of spacing 1/4 searched with exactly 2 spacings: axis pairs at exactly rc (excluded).
  in.push_back({"lattice", lattice<Dim, Real>(Dim == 2 ? 30 : 11, Real(0.25)), Real(0.5)});
  {
    std::array<std::size_t, Dim> per;
    per.fill(Dim == 2 ? 35 : 12);
    in.push_back(
        {"jittered", make_jittered_lattice<Dim, Real>(per, Real(0.1), Real(0.2), 7), Real(0.2)});
  }
  in.push_back({"clustered", clustered<Dim, Real>(n, 11), Real(Dim == 2 ? 0.3 : 0.2)});
  in.push_back({"dam_break", small_dam_break<Dim, Real>(), Real(2.6 * 0.04)});
  {
    // Two sets: only the first third queries; the rest are sources only (the boundary block).
    auto c = uniform_random<Dim, Real>(n, extent, 99);
    c.n_moving = n / 3;
    in.push_back({"two_sets", std::move(c), r_random});
  }
  return in;
}

}  // namespace sphns::test
