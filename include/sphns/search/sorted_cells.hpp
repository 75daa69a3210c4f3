#pragma once
/// \file
/// Beyond the paper: the fast exact search, and Verlet lists on top of it.

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "sphns/search/detail/cell_scan.hpp"
#include "sphns/search/detail/grid_geometry.hpp"
#include "sphns/search/detail/verlet_method.hpp"
#include "sphns/search/neighbour_search.hpp"

namespace sphns {

/// Cells rebuilt every search by counting sort into a dense grid over the particles' bounding
/// box (or a fixed domain), the particles' coordinates copied in cell order, and for each query
/// the (2m+1)^(Dim-1) contiguous runs of 2m+1 cells along the last axis scanned as plain slot
/// ranges by a branch-free filter (compute the mask, write the candidate unconditionally,
/// advance by the mask), with SIMD compress-store kernels for every Highway target, chosen at
/// run time (detail/cell_scan.hpp, search/simd.hpp).
/// - Periodic axes (SearchParams::domain): the grid tiles the box with n = floor(L / side)
///   cells per periodic axis, the stencil's columns wrap around the seam (a wrapped column is
///   two slot ranges), and the filter applies the minimum image.
///
/// - Cell side: GridOptions::cell_size (0 = rc, the measured best with the AVX-512 kernel on the
///   dam break and the 3D block: fewer, longer ranges; see docs/performance.md; with a radius
///   per point, radii_cell_fraction of their bound), any positive side works. If the box is so
///   sparse that the dense grid would exceed max(4 N, 4096) cells the side is enlarged (still
///   exact, just more candidates).
/// - Queries are visited in cell order (slot order), whatever the caller's numbering: threads
///   take contiguous runs of visits, each writing its rows to its own buffer (padded against
///   false sharing), and the rows are then copied to the caller's rows. Consecutive visits share
///   their cell's slot ranges and their candidates' cache lines.
/// - A radius per point (Positions::radii): each query scans the stencil of its widest pair
///   radius (docs/design.md, "A radius per point").
/// - Output is identical for any thread count: a row's content and order depend only on the
///   grid, never on the thread schedule.
/// - Steady state allocates nothing: every buffer keeps its capacity.
template <int Dim, std::floating_point Real>
class SortedCellsSearch final : public NeighbourSearch<Dim, Real> {
 public:
  explicit SortedCellsSearch(const SearchParams<Dim, Real>& params);
  ~SortedCellsSearch() override;
  void find_neighbours(const Positions<Dim, Real>& positions, NeighbourList& out) override;
  /// Same as find_neighbours with another radius (<= the one the grid is laid for): used by
  /// SortedVerletSearch to build lists at rv with the same machinery.
  void find_within(const Positions<Dim, Real>& positions, Real radius, ListKind kind,
                   NeighbourList& out);
  void invalidate() override {}

  /// The permutation of the last search: slot s of the cell-ordered arrays holds particle
  /// cell_order()[s]. A solver reorders its particle fields by it for locality.
  /// (The span covers the particles only, not the SIMD padding behind them.)
  [[nodiscard]] std::span<const Index> cell_order() const noexcept {
    return {order_.data(), particles_};
  }
  /// The side and cell counts of the last search's grid.
  [[nodiscard]] const detail::GridGeometry<Dim>& geometry() const noexcept { return geometry_; }
  [[nodiscard]] double cell_side() const noexcept override { return geometry_.side; }

  /// Seconds spent in each phase by the last search (steady_clock): binning (bounding box,
  /// keys, counting sort, cell-ordered copies), scanning (the distance filter), and copying the
  /// rows to the caller's numbering.
  struct PhaseSeconds {
    double bin = 0, scan = 0, copy = 0;
  };
  [[nodiscard]] const PhaseSeconds& last_phases() const noexcept { return phases_; }

 private:
  // Binning, split in its stages; `threads` OpenMP threads each (1: serial).
  void bin(const Positions<Dim, Real>& positions, Real radius, int threads);
  void lay_out(const Positions<Dim, Real>& positions, Real radius, int threads);
  void bounding_box(const Positions<Dim, Real>& positions, int threads,
                    std::array<double, std::size_t{Dim}>& lower,
                    std::array<double, std::size_t{Dim}>& upper) const;
  void compute_keys(const Positions<Dim, Real>& positions, int threads);
  void counting_sort(int threads);
  void counting_sort_threaded(int threads);
  void gather(const Positions<Dim, Real>& positions, int threads);
  [[nodiscard]] detail::CellScan<Dim, Real> cell_scan(Real radius, ListKind kind);
  [[nodiscard]] const Index* visit_slots(std::size_t n_queries);
  [[nodiscard]] std::size_t held_bytes() const;

  detail::GridGeometry<Dim> geometry_{};
  std::array<std::vector<Real>, std::size_t{Dim}> sorted_{};  // coordinates in cell order
  std::vector<Real> sorted_radii_;          // radii in cell order (a radius per point), or empty
  Real largest_radius_ = 0;                 // their largest
  std::vector<Index> order_;                // slot -> particle
  std::vector<std::uint32_t> key_;          // particle -> cell
  std::vector<std::uint32_t> cell_start_;   // cell -> first slot (cells + 1 entries)
  std::vector<std::uint32_t> row_count_;    // visit -> its row's length
  std::size_t particles_ = 0;               // of the last search
  std::vector<std::uint32_t> cursor_;       // counting sort: placement cursors per thread
  std::vector<std::uint32_t> range_total_;  // counting sort: particles per cell range
  std::vector<Index> visit_slots_;          // the queries' slots, when some are fixed
  std::vector<std::uint32_t> slot_key_;     // slot -> cell
  std::vector<detail::ScanBuffer> buffers_;
  std::vector<std::uint32_t> transpose_counts_;  // the scatter rule's per-thread row places
  std::vector<std::size_t> transpose_cursor_;    // its fill cursors on one thread
  PhaseSeconds phases_;
};

/// Verlet lists within rv built by SortedCellsSearch, reused under the safe refresh policy (the
/// only one it accepts: it never misses a pair) and filtered to rc each search: for steps where
/// reuse beats rebuilding.
template <int Dim, std::floating_point Real>
class SortedVerletSearch final : public detail::VerletMethod<Dim, Real> {
 public:
  explicit SortedVerletSearch(const SearchParams<Dim, Real>& params);
  void invalidate() override { state_.invalidate(); }
  [[nodiscard]] double cell_side() const noexcept override { return cells_.cell_side(); }

 private:
  using detail::VerletMethod<Dim, Real>::state_;
  bool refresh_lists(const Positions<Dim, Real>& positions) override;
  /// For queries far from cell order, the exact filter over the lists renumbered by the build's
  /// slots (detail::SlotFilter), the rows visited in the build's cell order and copied to the
  /// caller's numbering: the same list as filtering the caller-numbered lists row by row (what
  /// queries in spatial order get), with the candidates' coordinates read from nearby memory.
  std::uint64_t filter(const Positions<Dim, Real>& positions, NeighbourList& out) override;
  /// scattered_, and slot_lists_ from the potential lists of the last build when scattered_
  /// (once per build).
  void renumber_lists(std::span<const Index> order, std::size_t n_queries);
  /// With a radius per point: whether the lists built with built_radii_ may be reused, and
  /// `skin` lowered by the largest growth of a radius since then (what the refresh policy may
  /// spend on displacements). False when radii appeared, vanished or changed count.
  bool radii_allow_reuse(const Positions<Dim, Real>& positions, Real& skin);
  SortedCellsSearch<Dim, Real> cells_;
  std::vector<Real> built_radii_;    // the radii of the last build (a radius per point)
  std::vector<Real> widened_radii_;  // the build's radii, widened by the list margin
  std::vector<Real> slot_radii_;     // radii by build slot (the slot filter)
  std::vector<Index> refresh_, row_;
  std::array<std::vector<Real>, std::size_t{Dim}> slot_x_{};  // coordinates by build slot
  std::vector<std::size_t> slot_offsets_;                     // visit -> its candidates
  std::vector<Index> slot_lists_;                             // the candidates' build slots
  std::vector<Index> slot_of_, visit_slots_;
  std::vector<std::uint32_t> row_count_;
  std::vector<detail::ScanBuffer> runs_;
  bool renumbered_ = false;  // scattered_ and slot_lists_ are the last build's
  bool scattered_ = false;   // the queries far from cell order: filtered by slots
};

}  // namespace sphns
