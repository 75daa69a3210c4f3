#pragma once
/// \file
/// Internal: what the three Verlet methods (verlet-list, cell-verlet, sorted-verlet) share:
/// find_neighbours is "refresh the potential lists, then filter them to rc", and
/// update_potential_lists is the refresh alone. Each method supplies refresh_lists().

#include "sphns/search/detail/cell_scan.hpp"
#include "sphns/search/detail/grid_geometry.hpp"
#include "sphns/search/detail/verlet_state.hpp"
#include "sphns/search/neighbour_search.hpp"

namespace sphns::detail {

template <int Dim, std::floating_point Real>
class VerletMethod : public NeighbourSearch<Dim, Real> {
 public:
  /// The state measures displacements and distances with the domain's minimum image.
  explicit VerletMethod(const SearchParams<Dim, Real>& params)
      : NeighbourSearch<Dim, Real>(params), state_(params.domain.minimum_image()) {}

  void find_neighbours(const Positions<Dim, Real>& positions, NeighbourList& out) final {
    check_positions(positions);
    check_in_domain(positions, this->params_.domain);
    check_radii(positions, this->params_);
    refresh_lists(positions);
    this->stats_.distance_evaluations += filter(positions, out);
    ++this->stats_.searches;
  }
  bool update_potential_lists(const Positions<Dim, Real>& positions) final {
    check_positions(positions);
    check_in_domain(positions, this->params_.domain);
    check_radii(positions, this->params_);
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
  /// already checked, also against a fixed box); returns true when any row changed.
  virtual bool refresh_lists(const Positions<Dim, Real>& positions) = 0;
  /// The exact filter of the potential lists to rc into `out`; returns the distance
  /// evaluations. The default filters the caller-numbered lists row by row.
  virtual std::uint64_t filter(const Positions<Dim, Real>& positions, NeighbourList& out) {
    const auto& p = this->params_;
    return filter_potential_lists(state_.potential(), positions, p.radius * p.radius, p.list_kind,
                                  state_.image(), out, p.radius_rule);
  }

  VerletState<Dim, Real> state_;
};

}  // namespace sphns::detail
