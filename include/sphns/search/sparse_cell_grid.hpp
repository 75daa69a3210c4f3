#pragma once
/// \file
/// The paper's sparse cell-linked list (Figs. 4-6, Eq. 4) with its incremental update (Fig. 10).

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "sphns/search/detail/grid_geometry.hpp"
#include "sphns/search/params.hpp"
#include "sphns/search/positions.hpp"

namespace sphns {

/// A regular grid of congruent cells of side L over a box, storing only the filled cells.
///
/// Data structures, named as in the paper:
///  - grid cell id (Eq. 4 generalised, 0-based, last axis fastest, "vertically oriented" cells):
///    2D c = ix * Ny + iy; 3D c = (ix * Ny + iy) * Nz + iz, with ix = INT((x - x_lo) / L).
///  - `PosCel` (Fig. 5): one entry per grid cell, the cell's place in the filled list or `empty`.
///  - the filled list (NuHeCels entries, Fig. 5): per filled cell its grid id and the pair of
///    pointers (start, end) into the array of particles ordered by cell.
///  - `NeiCel` / `PoNeiCel` (Fig. 6): the adjoining-cell table, every grid cell within `reach()`
///    cells on each axis (itself included), at most (2 reach + 1)^Dim entries per cell, reached
///    through a pair of pointers per grid cell. Each cell's entry is built once, when the cell is
///    first filled, rather than for every grid cell at start-up (Fig. 9c): the same table, but its
///    memory follows the cells the particles visit. In 3D with L = rc/3 a full table holds 343
///    entries per grid cell, which for a sparse flow in a large box would dwarf everything else.
///
/// Incremental update (Fig. 10): a particle that changes cell is moved from the old cell's subset
/// to the new one's in O(1): each filled cell owns a block of the particle array with some spare
/// capacity; a full block is moved to the end of the array with twice the room, and the array is
/// compacted when holes exceed half of it. A cell that fills is appended to the filled list, one
/// that empties is removed (the last filled cell takes its place).
///
/// Exactness near cell faces: cell coordinates are computed in double whatever Real is, and the
/// side actually used (`cell_side()`) may exceed the requested one by a relative ~1e-6 (float) or
/// ~1e-14 (double) so that ceil(reach radius / side) cells always cover every pair whose
/// working-precision squared distance is below the reach radius squared, rounding included.
///
/// Periodic axes (Domain::periodic, docs/design.md "Periodic domains"): the grid is fixed to the
/// box, the axis holds n = floor(L / side) cells of side L / n, and adjoining cells wrap around
/// the seam: the stencil visits cells idx - m .. idx + m modulo n, or each of the n cells once
/// when 2 m + 1 >= n, so no candidate is seen twice. The structures are the paper's; only the
/// adjoining-cell table knows about the wrap.
template <int Dim, std::floating_point Real>
class SparseCellGrid {
 public:
  static constexpr std::uint32_t empty = std::numeric_limits<std::uint32_t>::max();

  struct FilledCell {
    std::uint32_t grid_cell;  ///< The grid id of this cell.
    std::uint32_t start;      ///< First slot of its particles in particles_by_cell().
    std::uint32_t end;        ///< One past the last.
    std::uint32_t capacity;   ///< One past the last slot the block owns (>= end).
  };

  /// Lays the grid over `domain.box` (or over the particles' bounding box when there is none) so
  /// that any two particles closer than `reach_radius` (minimum image on periodic axes) are at
  /// most reach() cells apart per axis, the count taken modulo n on a periodic axis, then bins
  /// all particles. Throws InvalidParameter, InvalidInput (a particle outside the box) or
  /// ResourceLimit.
  void build(const Positions<Dim, Real>& positions, Real reach_radius,
             const GridOptions<Dim, Real>& options, const Domain<Dim, Real>& domain = {});

  /// Moves the particles that changed cell (Fig. 10). Returns false, leaving the grid unchanged,
  /// if a particle lies outside the grid's box; the caller then re-lays the grid (build()) or
  /// reports the error. Requires the same particle count as build(); throws InvalidInput on
  /// non-finite coordinates.
  [[nodiscard]] bool update(const Positions<Dim, Real>& positions);

  /// Re-bins every particle from scratch into the current layout (the full-rebuild path beside
  /// update()). Returns false as update() does.
  [[nodiscard]] bool rebin(const Positions<Dim, Real>& positions);

  // --- queries -----------------------------------------------------------------------------
  [[nodiscard]] std::size_t grid_cells() const noexcept { return pos_cel_.size(); }
  [[nodiscard]] std::size_t filled_cells() const noexcept { return filled_.size(); }
  [[nodiscard]] const std::array<std::int64_t, std::size_t{Dim}>& cells_per_axis() const noexcept {
    return geometry_.n_axis;
  }
  /// The side of an open axis's cells (a periodic axis's are L / n, at least this).
  [[nodiscard]] double cell_side() const noexcept { return geometry_.side; }
  [[nodiscard]] const std::array<double, std::size_t{Dim}>& lower() const noexcept {
    return geometry_.lower;
  }
  [[nodiscard]] const std::array<double, std::size_t{Dim}>& upper() const noexcept {
    return geometry_.upper;
  }
  /// Cells to scan on each side of a particle's own cell.
  [[nodiscard]] int reach() const noexcept { return geometry_.reach; }
  /// PosCel: the filled-list entry of a grid cell, or `empty`.
  [[nodiscard]] std::uint32_t filled_index(std::uint32_t grid_cell) const noexcept {
    return pos_cel_[grid_cell];
  }
  [[nodiscard]] const FilledCell& filled(std::uint32_t k) const noexcept { return filled_[k]; }
  /// The particles of filled cell k (slots start..end of the particle array).
  [[nodiscard]] std::span<const Index> particles_of(std::uint32_t k) const noexcept {
    const FilledCell& c = filled_[k];
    return {slots_.data() + c.start, c.end - c.start};
  }
  /// NeiCel through PoNeiCel: the grid cells adjoining `grid_cell`, itself included.
  /// Valid for every cell that holds or held a particle (the only cells a search asks about);
  /// empty for a cell never filled.
  [[nodiscard]] std::span<const std::uint32_t> adjoining(std::uint32_t grid_cell) const noexcept {
    const CellRange r = po_nei_cel_[grid_cell];
    return {nei_cel_.data() + r.begin, r.end - r.begin};
  }
  /// Grid cells whose adjoining-cell entry has been built.
  [[nodiscard]] std::size_t tabulated_cells() const noexcept { return tabulated_; }
  /// The grid cell particle i was binned into by the last build/update.
  [[nodiscard]] std::uint32_t cell_of(std::size_t i) const noexcept { return particle_cell_[i]; }
  /// The grid cell of a point, or `empty` if it is outside the box ([lower, upper] on an open
  /// axis, the domain's [lo, hi) on a periodic one) or NaN.
  [[nodiscard]] std::uint32_t locate(const std::array<Real, std::size_t{Dim}>& x) const noexcept;
  /// Particles moved between cells by the last update().
  [[nodiscard]] std::size_t last_migrations() const noexcept { return last_migrations_; }
  /// Bytes held by all structures (capacities).
  [[nodiscard]] std::size_t bytes() const noexcept;
  /// Checks every internal invariant (tests): throws std::logic_error naming the broken one.
  void check_invariants() const;

 private:
  bool bin_all(const Positions<Dim, Real>& positions);
  std::uint32_t locate_particle(const Positions<Dim, Real>& positions, std::size_t i) const;
  void remove_from_cell(Index particle);
  void insert_into_cell(Index particle, std::uint32_t grid_cell);
  void compact();
  void ensure_adjoining(std::uint32_t grid_cell);

  struct CellRange {
    std::uint32_t begin = 0, end = 0;  // begin == end: not built yet (a stencil is never empty)
  };

  detail::GridGeometry<Dim> geometry_;
  // Largest coordinate accepted per axis: upper (included) on an open axis, the domain's hi
  // (excluded) on a periodic one, which may differ from lower + L by the rounding of L.
  std::array<double, std::size_t{Dim}> accept_upper_{};

  std::vector<std::uint32_t> pos_cel_;        // PosCel: grid cell -> filled index or empty
  std::vector<FilledCell> filled_;            // the NuHeCels filled cells
  std::vector<Index> slots_;                  // particles ordered by cell (blocks with spare room)
  std::vector<std::uint32_t> particle_cell_;  // grid cell of each particle
  std::vector<std::uint32_t> particle_slot_;  // slot of each particle in slots_
  std::vector<CellRange> po_nei_cel_;         // PoNeiCel: pair of pointers into NeiCel per cell
  std::vector<std::uint32_t> nei_cel_;        // NeiCel: adjoining grid cells
  std::vector<std::uint32_t> scratch_;        // per-particle new cell during update
  std::size_t holes_ = 0;                     // slots owned by no filled cell
  std::size_t tabulated_ = 0;                 // cells with a NeiCel entry
  std::size_t memory_limit_ = 0;              // GridOptions::memory_limit_bytes
  std::size_t fixed_bytes_ = 0;               // bytes of the per-cell and per-particle arrays
  std::size_t last_migrations_ = 0;
};

}  // namespace sphns
