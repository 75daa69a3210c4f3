#pragma once
// Explicit instantiations, after every installed header of the search component (the generated
// all_headers.cpp includes this last): the bodies of the headers' templates are compiled, under
// the consumer's warnings, for every (dimension, precision) a user can ask for. The header list
// is globbed; this list of templates is not: a new class template is added here.
#include <cstddef>
#include <cstdint>

namespace sphns {

template struct VerletOptions<float>;
template struct VerletOptions<double>;
template struct detail::GridGeometry<2>;
template struct detail::GridGeometry<3>;
template std::int64_t detail::cell_coordinate<2>(const detail::GridGeometry<2>&, int,
                                                 double) noexcept;
template std::int64_t detail::cell_coordinate<3>(const detail::GridGeometry<3>&, int,
                                                 double) noexcept;

#define SPHNS_HEADERS_INSTANTIATE(D, R)                                                         \
  template struct Positions<D, R>;                                                              \
  template struct MinimumImage<D, R>;                                                           \
  template R squared_distance<D, R>(const Positions<D, R>&, std::size_t, std::size_t) noexcept; \
  template R squared_distance<D, R>(const Positions<D, R>&, std::size_t, std::size_t,           \
                                    const MinimumImage<D, R>&) noexcept;                        \
  template struct Box<D, R>;                                                                    \
  template struct Domain<D, R>;                                                                 \
  template struct GridOptions<D, R>;                                                            \
  template struct SearchParams<D, R>;                                                           \
  template class NeighbourSearch<D, R>;                                                         \
  template class BruteForceSearch<D, R>;                                                        \
  template class VerletListSearch<D, R>;                                                        \
  template class CellListSearch<D, R>;                                                          \
  template class CellVerletSearch<D, R>;                                                        \
  template class SortedCellsSearch<D, R>;                                                       \
  template class SortedVerletSearch<D, R>;                                                      \
  template class AutoTunedSearch<D, R>;                                                         \
  template class SparseCellGrid<D, R>;                                                          \
  template class PointSets<D, R>;                                                               \
  template class detail::VerletMethod<D, R>;                                                    \
  template class detail::VerletState<D, R>;                                                     \
  template struct detail::CellScan<D, R>;                                                       \
  template struct detail::VerletFilter<D, R>;
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_HEADERS_INSTANTIATE)
#undef SPHNS_HEADERS_INSTANTIATE

}  // namespace sphns
