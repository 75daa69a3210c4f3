#pragma once
/// \file
/// Method 3 of the paper (Figs. 3-6): the sparse cell-linked list.

#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/sparse_cell_grid.hpp"

namespace sphns {

/// Neighbours of a moving particle are sought among its surrounding particles (its own cell and
/// the adjoining ones, Fig. 3) through the sparse structures of SparseCellGrid. The grid is laid
/// at the first search and then updated incrementally each search (Fig. 10), or re-binned when
/// GridOptions::update is CellUpdate::rebuild. Cell side 0 means rc (the paper's choice); any
/// side works, the stencil then spans ceil(rc / L) cells each way (5 x 5 for L = rc / 2).
template <int Dim, std::floating_point Real>
class CellListSearch final : public NeighbourSearch<Dim, Real> {
 public:
  explicit CellListSearch(const SearchParams<Dim, Real>& params);
  void find_neighbours(const Positions<Dim, Real>& positions, NeighbourList& out) override;
  void invalidate() override { built_ = false; }
  [[nodiscard]] const SparseCellGrid<Dim, Real>& grid() const noexcept { return grid_; }
  [[nodiscard]] double cell_side() const noexcept override { return grid_.cell_side(); }

 private:
  SparseCellGrid<Dim, Real> grid_;
  bool built_ = false;
  std::size_t built_size_ = 0;
};

/// Lays (first call, size change, invalidate) or updates `grid` for `positions`, re-laying it
/// over a larger box when particles left an automatic box (a fixed domain throws instead).
/// Shared by CellListSearch and CellVerletSearch; updates `stats`.
template <int Dim, std::floating_point Real>
void maintain_grid(SparseCellGrid<Dim, Real>& grid, bool& built, std::size_t& built_size,
                   const Positions<Dim, Real>& positions, Real reach_radius,
                   const GridOptions<Dim, Real>& options, const Domain<Dim, Real>& domain,
                   SearchStats& stats);

}  // namespace sphns
