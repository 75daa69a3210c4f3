#pragma once
/// \file
/// Method 4 of the paper: the cell-linked list and the Verlet list combined (Figs. 7-10).

#include <vector>

#include "sphns/search/detail/verlet_method.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/sparse_cell_grid.hpp"

namespace sphns {

/// Verlet lists filled from the surrounding particles of the sparse cell list: a surrounding
/// particle j enters i's list when every coordinate difference |Dx_k| < rv (the pre-filter of
/// Fig. 7, no distance computed). The cell list is updated every search (Fig. 10, O(Nf)); the
/// lists of the particles the refresh policy selects are refreshed from their current
/// surrounding particles. Cell side 0 means rv (the paper requires L >= rv so that one ring of
/// adjoining cells suffices); smaller sides widen the stencil to ceil(rv / L).
template <int Dim, std::floating_point Real>
class CellVerletSearch final : public detail::VerletMethod<Dim, Real> {
 public:
  explicit CellVerletSearch(const SearchParams<Dim, Real>& params);
  void invalidate() override {
    state_.invalidate();
    built_ = false;
  }
  [[nodiscard]] const SparseCellGrid<Dim, Real>& grid() const noexcept { return grid_; }
  [[nodiscard]] double cell_side() const noexcept override { return grid_.cell_side(); }

 private:
  using detail::VerletMethod<Dim, Real>::state_;
  bool refresh_lists(const Positions<Dim, Real>& positions) override;
  void fill_row(const Positions<Dim, Real>& positions, std::size_t i, std::vector<Index>& row);

  SparseCellGrid<Dim, Real> grid_;
  bool built_ = false;
  std::size_t built_size_ = 0;
  std::vector<Index> refresh_;
  std::vector<Index> row_;
  Real list_radius_ = 0;  // rv plus the rounding margin, see VerletState::list_radius
};

}  // namespace sphns
