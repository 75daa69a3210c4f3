#pragma once
/// \file
/// Internal: what the three Verlet methods (verlet-list, cell-verlet, sorted-verlet) share:
/// find_neighbours is "refresh the potential lists, then filter them to rc", and
/// update_potential_lists is the refresh alone. Each method supplies refresh_lists().

#include "sphns/search/detail/cell_scan.hpp"
#include "sphns/search/detail/verlet_state.hpp"
#include "sphns/search/neighbour_search.hpp"

namespace sphns::detail {

template <int Dim, std::floating_point Real>
class VerletMethod : public NeighbourSearch<Dim, Real> {
 public:
  using NeighbourSearch<Dim, Real>::NeighbourSearch;

  void find_neighbours(const Positions<Dim, Real>& positions, NeighbourList& out) final {
    check_positions(positions);
    refresh_lists(positions);
    const auto& p = this->params_;
    this->stats_.distance_evaluations +=
        filter_potential_lists(state_.potential(), positions, p.radius * p.radius, p.list_kind,
                               p.domain.minimum_image(), p.simd, out);
    ++this->stats_.searches;
  }
  bool update_potential_lists(const Positions<Dim, Real>& positions) final {
    check_positions(positions);
    const bool changed = refresh_lists(positions);
    ++this->stats_.searches;
    return changed;
  }
  [[nodiscard]] bool has_potential_lists() const noexcept final { return true; }
  [[nodiscard]] const NeighbourList* potential_list() const noexcept final {
    return &state_.potential();
  }

 protected:
  /// Brings the potential lists up to date for `positions` by the refresh policy (positions
  /// already checked); returns true when any row changed.
  virtual bool refresh_lists(const Positions<Dim, Real>& positions) = 0;

  VerletState<Dim, Real> state_;
};

}  // namespace sphns::detail
