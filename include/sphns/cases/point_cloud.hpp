#pragma once
/// \file
/// Owning structure-of-arrays positions, for generated cases, files and tests.

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sphns/search/positions.hpp"

namespace sphns {

/// Positions owned in structure-of-arrays form; `positions()` lends them to a search.
template <int Dim, std::floating_point Real>
struct PointCloud {
  std::array<std::vector<Real>, Dim> coord{};
  std::size_t n_moving = 0;  ///< The first n_moving points are the moving (query) particles.

  [[nodiscard]] std::size_t size() const noexcept { return coord[0].size(); }
  void push_back(const std::array<Real, Dim>& x) {
    for (int k = 0; k < Dim; ++k)
      coord[k].push_back(x[k]);
  }
  [[nodiscard]] Positions<Dim, Real> positions() const noexcept {
    Positions<Dim, Real> p;
    for (int k = 0; k < Dim; ++k)
      p.coord[k] = coord[k];
    p.n_moving = n_moving;
    return p;
  }
};

/// A jittered lattice: n[k] points per axis at `spacing`, each displaced uniformly by up to
/// +-jitter * spacing per axis (deterministic for a seed). All points are moving.
template <int Dim, std::floating_point Real>
PointCloud<Dim, Real> make_jittered_lattice(const std::array<std::size_t, Dim>& n, Real spacing,
                                            Real jitter, std::uint64_t seed);

}  // namespace sphns
