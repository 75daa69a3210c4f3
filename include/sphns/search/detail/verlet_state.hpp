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
  ///
  /// The safe criterion: a pair absent from the lists was at least rl >= rv apart at the build,
  /// and its distance has shrunk by at most |D_i - D_j| (D: displacements since the build), so
  /// it can be within rc only once |D_i - D_j| >= skin. Two bounds of |D_i - D_j|, the second
  /// tried only when the first fires: (1) |D_i| + |D_j| <= 2 max |D| (the LAMMPS half-skin
  /// rule); (2) with a grid of cells of side 2 rl over the build positions, pairs of cells
  /// that are not adjacent were >= 2 rl apart and are safe while 2 max |D| < rl, and pairs in
  /// adjacent cells (or one cell) have |D_i - D_j| at most the diagonal of the bounding box of
  /// both cells' displacement vectors. Neighbours moving together (a jet, a sloshing bulk) thus
  /// keep their lists however far they travel. (2) needs the grid of mark_all_built (a list
  /// radius given, no periodic axis, at most 4 n + 1024 cells); otherwise (1) alone decides.
  /// `threads`: OpenMP threads of the safe criterion's passes (the decision is the same for any
  /// count: a maximum and a logical or).
  Decision decide(const Positions<Dim, Real>& positions, const VerletOptions<Real>& options,
                  std::vector<Index>& to_refresh, int threads = 1);

  /// Records the reference state after every list was rebuilt from `positions` within
  /// `list_radius` (0: unknown, the safe criterion's cell bound (2) is not used).
  void mark_all_built(const Positions<Dim, Real>& positions, Real list_radius = 0);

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
  std::array<std::vector<Real>, std::size_t{Dim}>
      reference_{};  // safe: positions at the last full build
  std::array<std::vector<Real>, std::size_t{Dim}>
      previous_{};               // paper: positions at the previous search
  std::vector<Real> travelled_;  // paper: s_i of Eq. 3
  // safe, bound (2): cells of side 2 rl over the build positions (row-major, axis 0 fastest).
  bool cells_valid_ = false;
  Real list_radius_ = 0;
  std::array<std::size_t, std::size_t{Dim}> cells_per_axis_{};
  std::vector<std::size_t> cell_start_;  // members_ of cell c: [cell_start_[c], cell_start_[c+1])
  std::vector<Index> members_;           // particles by the cell of their build position
  std::vector<Real> boxes_;              // per cell: lower[Dim], upper[Dim] of the displacements
  void build_cells(const Positions<Dim, Real>& positions);
  [[nodiscard]] bool neighbours_moved_apart(const Positions<Dim, Real>& positions, Real skin,
                                            int threads);
  [[nodiscard]] bool boxes_apart(std::size_t c, Real skin2) const;
};

}  // namespace sphns::detail
