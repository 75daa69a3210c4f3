#include "sphns/search/brute_force.hpp"

#include "sphns/core/instantiate.hpp"
#include "sphns/search/detail/grid_geometry.hpp"

namespace sphns {

namespace {
/// The pair scan with the distance `d2(i, j)` and the squared cut-off `cut(i, j)` of query i
/// against candidate j.
template <int Dim, std::floating_point Real, class Distance, class Cut>
std::uint64_t scan_pairs(const Positions<Dim, Real>& positions, bool both_directions, Distance d2,
                         Cut cut, std::vector<Index>& first, std::vector<Index>& second) {
  const std::size_t n = positions.size();
  const std::size_t nm = positions.moving();
  std::uint64_t evaluations = 0;
  for (std::size_t i = 0; i < nm; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const Real d = d2(i, j);
      if (d < cut(i, j)) {
        first.push_back(static_cast<Index>(i));
        second.push_back(static_cast<Index>(j));
      }
      if (both_directions && j < nm && d < cut(j, i)) {
        first.push_back(static_cast<Index>(j));
        second.push_back(static_cast<Index>(i));
      }
    }
    evaluations += n - 1 - i;
  }
  return evaluations;
}

/// scan_pairs with the cut-off of one radius (radius2) or of the points' radii by `rule`.
template <int Dim, std::floating_point Real, class Distance>
std::uint64_t scan_with_cut(const Positions<Dim, Real>& positions, Real radius2,
                            bool both_directions, RadiusRule rule, Distance d2,
                            std::vector<Index>& first, std::vector<Index>& second) {
  if (positions.radii.empty()) {
    return scan_pairs(
        positions, both_directions, d2, [=](std::size_t, std::size_t) { return radius2; }, first,
        second);
  }
  const std::span<const Real> r = positions.radii;
  return scan_pairs(
      positions, both_directions, d2,
      [=](std::size_t i, std::size_t j) {
        const Real rij = pair_radius(rule, r[i], r[j]);
        return rij * rij;
      },
      first, second);
}
}  // namespace

template <int Dim, std::floating_point Real>
std::uint64_t brute_force_pairs(const Positions<Dim, Real>& positions, Real radius2,
                                bool both_directions, const MinimumImage<Dim, Real>& image,
                                std::vector<Index>& first, std::vector<Index>& second,
                                RadiusRule rule) {
  if (image.any) {
    return scan_with_cut(
        positions, radius2, both_directions, rule,
        [&](std::size_t i, std::size_t j) { return squared_distance(positions, i, j, image); },
        first, second);
  }
  return scan_with_cut(
      positions, radius2, both_directions, rule,
      [&](std::size_t i, std::size_t j) { return squared_distance(positions, i, j); }, first,
      second);
}

template <int Dim, std::floating_point Real>
BruteForceSearch<Dim, Real>::BruteForceSearch(const SearchParams<Dim, Real>& params)
    : NeighbourSearch<Dim, Real>(params) {}

template <int Dim, std::floating_point Real>
void BruteForceSearch<Dim, Real>::find_neighbours(const Positions<Dim, Real>& positions,
                                                  NeighbourList& out) {
  check_positions(positions);
  detail::check_in_domain(positions, this->params_.domain);
  detail::check_radii(positions, this->params_);
  const Real radius2 = this->params_.radius * this->params_.radius;
  first_.clear();
  second_.clear();
  const bool full = this->params_.list_kind == ListKind::full;
  this->stats_.distance_evaluations +=
      brute_force_pairs(positions, radius2, full, this->params_.domain.minimum_image(), first_,
                        second_, this->params_.radius_rule);
  // Pairs are generated with i ascending and, per i, j ascending; the counting sort keeps that
  // order, and the reversed pairs (j, i) of row j arrive with i ascending before any j' > j:
  // every row comes out sorted.
  build_from_pairs(positions.moving(), first_, second_, this->params_.list_kind, out);
  ++this->stats_.searches;
  this->stats_.bytes = (first_.capacity() + second_.capacity()) * sizeof(Index);
}

#define SPHNS_INST(D, R)                                                                         \
  template class BruteForceSearch<D, R>;                                                         \
  template std::uint64_t brute_force_pairs<D, R>(const Positions<D, R>&, R, bool,                \
                                                 const MinimumImage<D, R>&, std::vector<Index>&, \
                                                 std::vector<Index>&, RadiusRule);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
