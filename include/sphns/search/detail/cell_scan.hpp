#pragma once
/// \file
/// Internal: the distance filters of sorted-cells and of the Verlet methods, compiled once per
/// SIMD target with Google Highway and dispatched at run time (src/search/cell_scan.cpp).
///
/// Every target evaluates the contract's expression: per axis d = x_i - x_j (wrapped by the
/// minimum image on periodic axes), then d2 = ((0 + d0*d0) + d1*d1) + d2*d2, separate
/// multiplies and adds (no fused multiply-add: the library is compiled with
/// -ffp-contract=off), compared strictly with rc^2. IEEE arithmetic makes each lane's result
/// bit-identical to the scalar code, so every target returns the same lists.

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "sphns/search/detail/grid_geometry.hpp"
#include "sphns/search/neighbour_list.hpp"
#include "sphns/search/positions.hpp"

namespace sphns::detail {

/// Entries past the end of the cell-ordered arrays that a full vector load may read (the
/// widest Highway vector is 2048 bits = 64 floats). The padding is never part of a result.
inline constexpr std::size_t scan_padding = 64;

/// A run of slots of one column of cells and the image its candidates are in: 2 bits per axis
/// k at bits 2k, 2k+1 (same: no wrap; minus / plus: d = x_i - x_j becomes d - L / d + L;
/// wrap: decide per candidate).
struct SlotRange {
  std::uint32_t begin, end, image;
  static constexpr std::uint32_t same = 0, minus = 1, plus = 2, wrap = 3;
  /// Whether some axis of `image` is `wrap` (both of its bits set).
  static constexpr bool has_wrap(std::uint32_t image) noexcept {
    return (image & (image >> 1) & 0b010101u) != 0;
  }
};

/// The slot ranges of one cell's stencil of a given half-width, kept while consecutive visits
/// share them.
struct CellRanges {
  std::uint32_t cell = 0xffffffffu;  ///< The cell they are of (none yet: all ones).
  std::size_t candidates = 0;        ///< Their total length.
  std::vector<SlotRange> ranges;
};

/// Output of one thread's run of visits [first_query, end_query) (a visit is a query: see
/// CellScan::visit_slots and SlotFilter::visit_slots).
struct alignas(64) ScanBuffer {
  std::vector<Index> indices;  ///< Rows of the run, concatenated.
  std::uint64_t evaluations = 0;
  std::size_t first_query = 0, end_query = 0;
  std::size_t used = 0;  ///< Entries of `indices` written.
  /// by_reach[m]: the ranges of the last cell visited with stencil half-width m (a radius per
  /// point gives each query its own m; one radius uses m = the grid's reach only).
  std::vector<CellRanges> by_reach;
};

/// What a sorted-cells scan reads: the particles binned by SortedCellsSearch.
template <int Dim, std::floating_point Real>
struct CellScan {
  std::array<const Real*, std::size_t{Dim}> xs{};  ///< Coordinates in cell order, + scan_padding.
  const Index* order = nullptr;                    ///< Slot -> particle, + scan_padding.
  const std::uint32_t* cell_start = nullptr;       ///< Cell c: slots [start[c], start[c + 1]).
  const GridGeometry<Dim>* geometry = nullptr;
  MinimumImage<Dim, Real> image;  ///< Periodic axes (image.any) or none.
  Real radius2 = 0;
  /// A radius per particle in cell order (+ scan_padding), or nullptr: one radius, radius2.
  /// With radii, j is kept when d2 < r_ij * r_ij (pair_radius of `rule`), and each query scans
  /// the stencil of its largest pair radius, pair_radius(rule, r_i, largest_radius).
  const Real* radii = nullptr;
  RadiusRule rule = RadiusRule::gather;
  Real largest_radius = 0;  ///< The largest of the radii.
  bool half = false;        ///< Keep only j > i.
  bool simd = true;         ///< false: the plain branch-free reference filter.
  /// Out: the row length of each visit.
  std::uint32_t* row_count = nullptr;
  /// The queries are visited in cell order (slot order), so that consecutive visits share their
  /// candidates' cache lines whatever the caller's numbering: visit p is slot visit_slots[p]
  /// (or slot p when visit_slots is nullptr: every particle a query), query order[slot].
  const Index* visit_slots = nullptr;
  const std::uint32_t* slot_key = nullptr;  ///< Slot -> cell.
};

/// Scans the visits [buffer.first_query, buffer.end_query) in that order, writing each row's
/// neighbours (original indices, in slot order of the (2m+1)^(Dim-1) column ranges) to
/// buffer.indices, row after row in visit order, and its length to scan.row_count[visit]. Periodic
/// axes wrap the stencil; on an axis with fewer than 2m+1 cells every cell is visited once.
template <int Dim, std::floating_point Real>
void scan_cell_queries(const CellScan<Dim, Real>& scan, ScanBuffer& buffer);

/// What the exact filter of sorted-verlet reads: its potential lists numbered by the slots of
/// their build (rows in visit order, candidates as slots) and the current coordinates gathered
/// into those slots, so that a row's candidates are read from nearby memory whatever the
/// caller's numbering.
template <int Dim, std::floating_point Real>
struct SlotFilter {
  std::array<const Real*, std::size_t{Dim}> xs{};  ///< Coordinates by build slot.
  const Index* order = nullptr;                    ///< Build slot -> particle.
  const Index* visit_slots = nullptr;              ///< Visit p -> slot (nullptr: slot p).
  const std::size_t* offsets = nullptr;            ///< Visit p: slots[offsets[p], offsets[p + 1]).
  const Index* slots = nullptr;                    ///< The candidates' slots.
  MinimumImage<Dim, Real> image;
  Real radius2 = 0;
  const Real* radii = nullptr;  ///< Radii by build slot (RadiusRule `rule`), or nullptr.
  RadiusRule rule = RadiusRule::gather;
  bool half = false;                   ///< Keep only j > i (particle numbers).
  std::uint32_t* row_count = nullptr;  ///< Out: the row length of each visit.
};

/// The exact filter of the visits [buffer.first_query, buffer.end_query): each candidate slot
/// s_j of visit p (query i = order[s_i]) is kept, as particle order[s_j], when the squared
/// distance of the contract (the operations of filter_potential_lists, in its order) is below
/// radius2 (and order[s_j] > i for a half list), in the row's order; rows go to
/// buffer.indices in visit order, their lengths to row_count. Compiled for every SIMD target.
template <int Dim, std::floating_point Real>
void filter_slot_lists(const SlotFilter<Dim, Real>& filter, ScanBuffer& buffer);

/// What the Verlet exact filter reads and writes (filled by filter_potential_lists).
template <int Dim, std::floating_point Real>
struct VerletFilter {
  /// Coordinate k of particle i: x[k][i * stride], one stride for every axis.
  std::array<const Real*, std::size_t{Dim}> x{};
  std::size_t stride = 1;
  const NeighbourList* potential = nullptr;
  NeighbourList* out = nullptr;
  MinimumImage<Dim, Real> image;
  Real radius2 = 0;
  const Real* radii = nullptr;  ///< positions.radii, or nullptr.
  RadiusRule rule = RadiusRule::gather;
  bool half = false;
};

/// The Verlet exact filter: row i of `out` keeps the entries j of row i of `potential` with
/// (minimum-image) squared distance < radius2 (and j > i for a half list), in their order; with
/// positions.radii, below r_ij * r_ij instead (pair_radius of `rule`, i the query). A
/// branch-free loop, compiled for every SIMD target and dispatched at run time. Returns the
/// distance evaluations.
template <int Dim, std::floating_point Real>
std::uint64_t filter_potential_lists(const NeighbourList& potential,
                                     const Positions<Dim, Real>& positions, Real radius2,
                                     ListKind kind, const MinimumImage<Dim, Real>& image,
                                     NeighbourList& out, RadiusRule rule = RadiusRule::gather);

/// The name of the target HWY_DYNAMIC_DISPATCH picks now (see sphns/search/simd.hpp).
const char* dispatched_target_name();

}  // namespace sphns::detail
