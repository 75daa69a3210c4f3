#pragma once
/// \file
/// Method 2 of the paper (Fig. 2, Eq. 3): Verlet lists built by brute force.

#include <vector>

#include "sphns/search/detail/verlet_method.hpp"
#include "sphns/search/neighbour_search.hpp"

namespace sphns {

/// Keeps, for every moving particle, the particles within rv = rc + skin (computed distance,
/// Fig. 2), built by the brute-force pair scan (O(Nf Ntot)) and reused while the refresh policy
/// allows. Each search filters the lists to the exact neighbours within rc. With
/// RefreshPolicy::paper a particle's own list is refreshed (against all Ntot particles) when it
/// has travelled a * skin; with RefreshPolicy::safe all lists are rebuilt when twice the largest
/// displacement reaches the skin.
template <int Dim, std::floating_point Real>
class VerletListSearch final : public detail::VerletMethod<Dim, Real> {
 public:
  explicit VerletListSearch(const SearchParams<Dim, Real>& params);
  void invalidate() override { state_.invalidate(); }

 private:
  using detail::VerletMethod<Dim, Real>::state_;
  bool refresh_lists(const Positions<Dim, Real>& positions) override;
  std::vector<Index> first_, second_, refresh_;
};

}  // namespace sphns
