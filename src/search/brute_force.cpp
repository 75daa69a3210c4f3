#include "sphns/search/brute_force.hpp"

#include "sphns/core/instantiate.hpp"
#include "sphns/search/detail/grid_geometry.hpp"

namespace sphns {

namespace {
/// The pair scan with the distance `d2(i, j)`.
template <int Dim, std::floating_point Real, class Distance>
std::uint64_t scan_pairs(const Positions<Dim, Real>& positions, Real radius2, bool both_directions,
                         Distance d2, std::vector<Index>& first, std::vector<Index>& second) {
  const std::size_t n = positions.size();
  const std::size_t nm = positions.moving();
  std::uint64_t evaluations = 0;
  for (std::size_t i = 0; i < nm; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (d2(i, j) < radius2) {
        first.push_back(static_cast<Index>(i));
        second.push_back(static_cast<Index>(j));
        if (both_directions && j < nm) {
          first.push_back(static_cast<Index>(j));
          second.push_back(static_cast<Index>(i));
        }
      }
    }
    evaluations += n - 1 - i;
  }
  return evaluations;
}
}  // namespace

template <int Dim, std::floating_point Real>
std::uint64_t brute_force_pairs(const Positions<Dim, Real>& positions, Real radius2,
                                bool both_directions, const MinimumImage<Dim, Real>& image,
                                std::vector<Index>& first, std::vector<Index>& second) {
  if (image.any) {
    return scan_pairs(
        positions, radius2, both_directions,
        [&](std::size_t i, std::size_t j) { return squared_distance(positions, i, j, image); },
        first, second);
  }
  return scan_pairs(
      positions, radius2, both_directions,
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
  const Real radius2 = this->params_.radius * this->params_.radius;
  first_.clear();
  second_.clear();
  const bool full = this->params_.list_kind == ListKind::full;
  this->stats_.distance_evaluations += brute_force_pairs(
      positions, radius2, full, this->params_.domain.minimum_image(), first_, second_);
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
                                                 std::vector<Index>&);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
