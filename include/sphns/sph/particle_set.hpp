#pragma once
/// \file
/// The particles of the solver, in structure-of-arrays form: what the solver integrates, what
/// the writers (sphns/io) and checkpoints store.

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sphns/search/positions.hpp"

namespace sphns {

/// Particle fields in structure-of-arrays form (the paper's X, V, rho, p; Section 2.1). The
/// first n_fluid particles are the moving (fluid) block, the rest are fixed boundary particles
/// whose velocity stays 0, density rho0 and pressure 0.
///
/// A distributed run (Distribution, sph/distribution.hpp) puts n_ghost fluid ghosts between
/// the two blocks: [0, n_fluid) the fluid this rank owns and integrates, [n_fluid,
/// fluid_end()) copies of other ranks' fluid particles (sources only, refreshed from their
/// owners before each evaluation), [fluid_end(), size()) the boundary particles this rank
/// needs. Serial runs have n_ghost = 0.
template <int Dim, std::floating_point Real>
struct ParticleSet {
  std::array<std::vector<Real>, Dim> position{};
  std::array<std::vector<Real>, Dim> velocity{};
  std::vector<Real> density;
  std::vector<Real> pressure;
  /// The input number of each particle: the index it had in the set given to the Solver. The
  /// solver reorders particles for locality (SphParams::reorder_every) and takes lost ones out;
  /// `id` says who is who. Empty on input means 0, 1, ..., size() - 1.
  std::vector<std::uint32_t> id;
  std::size_t n_fluid = 0;
  std::size_t n_ghost = 0;

  [[nodiscard]] std::size_t size() const noexcept { return density.size(); }
  /// The first boundary particle: fluid (owned and ghosts) is [0, fluid_end()).
  [[nodiscard]] std::size_t fluid_end() const noexcept { return n_fluid + n_ghost; }
  /// Calls f(field) for every per-particle vector (positions, velocities, density, pressure,
  /// id): whatever reorders, compacts or copies particles goes through here, so that no field
  /// can be left behind. f must accept std::vector<Real>& and std::vector<std::uint32_t>&.
  template <class F>
  void for_each_field(F&& f) {
    for (int k = 0; k < Dim; ++k) {
      f(position[k]);
      f(velocity[k]);
    }
    f(density);
    f(pressure);
    f(id);
  }
  /// Appends particle i of `from` to every field (the block counts are the caller's to set).
  void append(const ParticleSet& from, std::size_t i) {
    for (int k = 0; k < Dim; ++k) {
      position[k].push_back(from.position[k][i]);
      velocity[k].push_back(from.velocity[k][i]);
    }
    density.push_back(from.density[i]);
    pressure.push_back(from.pressure[i]);
    id.push_back(from.id[i]);
  }
  [[nodiscard]] std::size_t n_boundary() const noexcept { return size() - fluid_end(); }
  /// The positions lent to a neighbour search (moving block = fluid).
  [[nodiscard]] Positions<Dim, Real> positions() const noexcept {
    Positions<Dim, Real> p;
    for (int k = 0; k < Dim; ++k)
      p.coord[k] = position[k];
    p.n_moving = n_fluid;
    return p;
  }
  /// Bytes held by the fields.
  [[nodiscard]] std::size_t bytes() const noexcept {
    return (2 * Dim + 2) * density.capacity() * sizeof(Real) +
           id.capacity() * sizeof(std::uint32_t);
  }
};

}  // namespace sphns
