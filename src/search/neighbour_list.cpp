#include "sphns/search/neighbour_list.hpp"

#include <algorithm>
#include <stdexcept>

namespace sphns {

void NeighbourList::sort_rows() {
  for (std::size_t i = 0; i < size(); ++i) {
    std::sort(indices.begin() + static_cast<std::ptrdiff_t>(offsets[i]),
              indices.begin() + static_cast<std::ptrdiff_t>(offsets[i + 1]));
  }
}

void build_from_pairs(std::size_t n_queries, std::span<const Index> first,
                      std::span<const Index> second, ListKind kind, NeighbourList& out) {
  if (first.size() != second.size()) {
    throw std::invalid_argument("build_from_pairs: first and second differ in length");
  }
  out.kind = kind;
  // Count, exclusive scan, fill.
  out.offsets.assign(n_queries + 1, 0);
  for (const Index i : first) {
    ++out.offsets[i + 1];
  }
  for (std::size_t i = 0; i < n_queries; ++i) {
    out.offsets[i + 1] += out.offsets[i];
  }
  out.indices.resize(first.size());
  // offsets[i] is used as the fill cursor of row i, then restored by shifting.
  for (std::size_t p = 0; p < first.size(); ++p) {
    out.indices[out.offsets[first[p]]++] = second[p];
  }
  for (std::size_t i = n_queries; i > 0; --i) {
    out.offsets[i] = out.offsets[i - 1];
  }
  out.offsets[0] = 0;
}

}  // namespace sphns
