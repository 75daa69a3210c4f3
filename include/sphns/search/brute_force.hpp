#pragma once
/// \file
/// Method 1 of the paper (Fig. 1): the reference every other method is tested against.

#include <vector>

#include "sphns/search/neighbour_search.hpp"

namespace sphns {

/// Every moving particle i is tested against every particle j > i, so that each pair's distance
/// is computed once: sum_{i < Nf} (Ntot - 1 - i) evaluations, the paper's Nf (Ntot - 1) / 2 when
/// Nf = Ntot. Rows come out ascending. O(Nf Ntot): for reference and small inputs.
template <int Dim, std::floating_point Real>
class BruteForceSearch final : public NeighbourSearch<Dim, Real> {
 public:
  explicit BruteForceSearch(const SearchParams<Dim, Real>& params);
  void find_neighbours(const Positions<Dim, Real>& positions, NeighbourList& out) override;
  void invalidate() override {}

 private:
  std::vector<Index> first_, second_;  // pair buffers, kept between calls
};

/// The brute-force pair scan shared by BruteForceSearch and VerletListSearch: appends every pair
/// (i, j), i < n_moving, i < j, with minimum-image squared_distance(p, i, j, image) < radius2 to
/// (first, second), both directions when `both_directions` and j is moving. Without a periodic
/// axis the loop does no wrap. With a radius per point (positions.radii) the pair (i, j) is kept
/// when the squared distance is below r_ij * r_ij (pair_radius of `rule`, i the query), and its
/// reverse (j, i) when it is below r_ji * r_ji; radius2 is then not read. Returns the distance
/// evaluations.
template <int Dim, std::floating_point Real>
std::uint64_t brute_force_pairs(const Positions<Dim, Real>& positions, Real radius2,
                                bool both_directions, const MinimumImage<Dim, Real>& image,
                                std::vector<Index>& first, std::vector<Index>& second,
                                RadiusRule rule = RadiusRule::gather);

}  // namespace sphns
