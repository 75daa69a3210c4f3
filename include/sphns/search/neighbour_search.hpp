#pragma once
/// \file
/// The interface every search method implements, and the factory that picks one at run time.

#include <concepts>
#include <memory>
#include <string>
#include <string_view>

#include "sphns/core/error.hpp"

#include "sphns/search/neighbour_list.hpp"
#include "sphns/search/params.hpp"
#include "sphns/search/positions.hpp"
#include "sphns/search/stats.hpp"

namespace sphns {

/// A neighbour-search method. Methods are stateful: a Verlet method keeps its lists between
/// calls and refreshes them by its policy, a cell method keeps and updates its grid. Call
/// `find_neighbours` once per time step with the current positions.
///
/// Contract of `find_neighbours(positions, out)`:
///  - `out` receives, for every moving particle i < positions.moving(), the neighbours j != i
///    among all positions.size() particles with squared_distance(i, j) < radius^2 (strict), as a
///    full or half list (SearchParams::list_kind). With RefreshPolicy::paper a Verlet method may
///    miss pairs (that is the paper's criterion); every other configuration returns exactly the
///    brute-force set.
///  - With a radius per point (Positions::radii; brute-force, sorted-cells and sorted-verlet)
///    the bound is r_ij^2, r_ij = pair_radius(SearchParams::radius_rule, r_i, r_j); the other
///    methods throw InvalidParameter.
///  - Throws InvalidInput for NaN/infinite coordinates or particles outside a fixed domain and
///    ResourceLimit when a grid would exceed its memory cap; `out` is then unspecified.
///  - When the particle count or n_moving changes between calls, or after `invalidate()`, every
///    internal structure is rebuilt from scratch.
///  - Not thread-safe: one object per thread of control.
template <int Dim, std::floating_point Real>
class NeighbourSearch {
 public:
  explicit NeighbourSearch(const SearchParams<Dim, Real>& params) : params_(params) {
    params_.validate();
  }
  virtual ~NeighbourSearch() = default;
  NeighbourSearch(const NeighbourSearch&) = delete;
  NeighbourSearch& operator=(const NeighbourSearch&) = delete;

  virtual void find_neighbours(const Positions<Dim, Real>& positions, NeighbourList& out) = 0;
  /// Forget every cached structure (call after particles were reordered, added or removed).
  virtual void invalidate() = 0;
  /// The potential-neighbour (Verlet) lists within rv, full form, for methods that keep them;
  /// nullptr otherwise. Valid until the next call.
  [[nodiscard]] virtual const NeighbourList* potential_list() const noexcept { return nullptr; }
  /// Verlet methods (verlet-list, cell-verlet, sorted-verlet): brings the potential lists up to
  /// date for `positions` exactly as find_neighbours would (same refresh decisions, same
  /// statistics, counted as a search) but skips the exact filter to rc. potential_list() then
  /// holds, for every moving particle, the row that find_neighbours would have filtered: its
  /// entries with squared_distance < radius^2, in their order, are the full list that
  /// find_neighbours returns. A caller that applies the cut-off in its own pair loop (the
  /// solver's buffered lists, GROMACS-style) therefore sees the same pairs in the same order and
  /// saves the filter pass. Returns true when any row changed since the previous call.
  /// Throws InvalidParameter for methods without potential lists (has_potential_lists()).
  virtual bool update_potential_lists(const Positions<Dim, Real>& positions);
  /// Whether update_potential_lists() is available.
  [[nodiscard]] virtual bool has_potential_lists() const noexcept { return false; }
  /// The cell side the method's grid actually uses (after the exactness adjustment and any
  /// coarsening), or 0 for methods without cells or before the first search.
  [[nodiscard]] virtual double cell_side() const noexcept { return 0; }

  [[nodiscard]] Method method() const noexcept { return params_.method; }
  [[nodiscard]] const SearchParams<Dim, Real>& params() const noexcept { return params_; }
  [[nodiscard]] const SearchStats& stats() const noexcept { return stats_; }
  /// Zero the counters (gauges are kept).
  void reset_counters() noexcept {
    const auto filled = stats_.filled_cells;
    const auto cells = stats_.grid_cells;
    const auto bytes = stats_.bytes;
    stats_ = SearchStats{};
    stats_.filled_cells = filled;
    stats_.grid_cells = cells;
    stats_.bytes = bytes;
  }

 protected:
  SearchParams<Dim, Real> params_;
  SearchStats stats_;
};

template <int Dim, std::floating_point Real>
bool NeighbourSearch<Dim, Real>::update_potential_lists(const Positions<Dim, Real>&) {
  throw InvalidParameter(std::string(to_string(params_.method)) +
                         " keeps no potential (Verlet) lists");
}

/// Constructs the method named by params.method (after params.validate()).
template <int Dim, std::floating_point Real>
[[nodiscard]] std::unique_ptr<NeighbourSearch<Dim, Real>> make_search(
    const SearchParams<Dim, Real>& params);

}  // namespace sphns
