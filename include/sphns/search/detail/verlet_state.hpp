#pragma once
/// \file
/// Internal: the Verlet bookkeeping shared by VerletListSearch and CellVerletSearch (potential
/// lists, refresh policies; the exact filter is detail::filter_potential_lists).

#include <array>
#include <cstdint>
#include <vector>

#include "sphns/search/neighbour_list.hpp"
#include "sphns/search/params.hpp"
#include "sphns/search/positions.hpp"
#include "sphns/search/stats.hpp"

namespace sphns::detail {

template <int Dim, std::floating_point Real>
class VerletState {
 public:
  enum class Decision : std::uint8_t { none, all, some };

  /// `image`: the domain's minimum image (SearchParams::domain), used for every displacement
  /// and distance this state computes: a particle the caller wrapped across a periodic seam has
  /// moved by its wrapped displacement, not by L.
  explicit VerletState(const MinimumImage<Dim, Real>& image = {}) : image_(image) {}

  /// The radius up to which lists are built: rv enlarged by a rounding margin
  /// (32 eps (rv + largest |coordinate|)) so that the safe policy's guarantee survives rounding
  /// in the working precision. Extra entries are harmless: the exact filter decides.
  [[nodiscard]] static Real list_radius(const Positions<Dim, Real>& positions, Real rv);

  /// Decides what to refresh before this search. Decision::all when nothing is built yet, the
  /// particle count changed, or the safe criterion fires; Decision::some with the particles in
  /// `to_refresh` (ascending) for the paper's per-particle criterion; Decision::none otherwise.
  /// Displacements since the build (safe) or the previous search (paper) are minimum-image
  /// displacements.
  Decision decide(const Positions<Dim, Real>& positions, const VerletOptions<Real>& options,
                  std::vector<Index>& to_refresh);

  /// Records the reference state after every list was rebuilt from `positions`.
  void mark_all_built(const Positions<Dim, Real>& positions);

  /// Replaces the rows of `to_refresh` (ascending) by fill(i, row) and keeps all other rows.
  template <class Fill>
  void refresh_rows(const std::vector<Index>& to_refresh, Fill&& fill, std::vector<Index>& row) {
    NeighbourList& next = scratch_;
    next.clear(ListKind::full);
    std::size_t r = 0;
    for (std::size_t i = 0; i < potential_.size(); ++i) {
      if (r < to_refresh.size() && to_refresh[r] == i) {
        row.clear();
        fill(i, row);
        next.indices.insert(next.indices.end(), row.begin(), row.end());
        travelled_[i] = 0;
        ++r;
      } else {
        const auto old = potential_.neighbours(i);
        next.indices.insert(next.indices.end(), old.begin(), old.end());
      }
      next.close_row();
    }
    std::swap(potential_, next);
  }

  /// The minimum image given at construction (what the refresh policies and the exact filter,
  /// detail::filter_potential_lists, measure with).
  [[nodiscard]] const MinimumImage<Dim, Real>& image() const noexcept { return image_; }

  void invalidate() noexcept { built_ = false; }
  [[nodiscard]] NeighbourList& potential() noexcept { return potential_; }
  [[nodiscard]] const NeighbourList& potential() const noexcept { return potential_; }
  [[nodiscard]] std::size_t bytes() const noexcept;

 private:
  MinimumImage<Dim, Real> image_;
  bool built_ = false;
  std::size_t size_ = 0, n_moving_ = 0;
  NeighbourList potential_, scratch_;
  std::array<std::vector<Real>, Dim> reference_{};  // safe: positions at the last full build
  std::array<std::vector<Real>, Dim> previous_{};   // paper: positions at the previous search
  std::vector<Real> travelled_;                     // paper: s_i of Eq. 3
};

}  // namespace sphns::detail
