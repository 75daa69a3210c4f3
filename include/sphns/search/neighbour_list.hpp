#pragma once
/// \file
/// The one neighbour-list type that every search method returns (compressed sparse rows).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "sphns/search/positions.hpp"

namespace sphns {

/// Which pairs a list holds.
enum class ListKind : std::uint8_t {
  /// Row i holds every neighbour j of query i (a pair of two moving particles is in both rows).
  full,
  /// Row i holds only neighbours j > i, so that each pair appears once: the form for symmetric
  /// pair forces. Boundary particles have indices >= n_moving > i, so every moving-boundary pair
  /// stays in its moving particle's row.
  half,
};

/// Neighbour lists of the query particles in CSR form: the neighbours of query i are
/// `indices[offsets[i] .. offsets[i+1])`.
///
/// Contract shared by every method: j != i is in row i exactly when squared_distance(i, j) <
/// radius^2 (strict), computed in the working precision from the given coordinates. Within a row
/// the order is the method's own but deterministic (the same input gives the same order);
/// `sort_rows()` makes rows ascending, as tests and output files want.
///
/// The vectors keep their capacity between searches: a search that is run every step reuses the
/// memory of the previous one (allocation is expensive: docs/performance.md).
struct NeighbourList {
  std::vector<std::size_t> offsets{0};  ///< size() + 1 entries, offsets[0] == 0.
  std::vector<Index> indices;           ///< Neighbour indices, row after row.
  ListKind kind = ListKind::full;

  /// Number of query particles (rows).
  [[nodiscard]] std::size_t size() const noexcept { return offsets.size() - 1; }
  /// Total number of stored (i, j) entries.
  [[nodiscard]] std::size_t pair_count() const noexcept { return indices.size(); }
  /// The neighbours of query i.
  [[nodiscard]] std::span<const Index> neighbours(std::size_t i) const noexcept {
    return {indices.data() + offsets[i], offsets[i + 1] - offsets[i]};
  }
  /// Empties the list, keeping capacity, and records its kind.
  void clear(ListKind list_kind) {
    kind = list_kind;
    offsets.assign(1, 0);
    indices.clear();
  }
  /// Ends the row being appended (indices pushed since the previous call form one row).
  void close_row() { offsets.push_back(indices.size()); }
  /// Sorts every row ascending.
  void sort_rows();
  /// Bytes held (capacity, not size).
  [[nodiscard]] std::size_t bytes() const noexcept {
    return offsets.capacity() * sizeof(std::size_t) + indices.capacity() * sizeof(Index);
  }
  /// Same rows, same kind, same order.
  friend bool operator==(const NeighbourList&, const NeighbourList&) = default;
};

/// Builds a list from unordered (i, j) pairs, i < n_queries, by counting sort (count, exclusive
/// scan, fill; ArborX's CSR construction). Rows keep the pairs' order of appearance.
void build_from_pairs(std::size_t n_queries, std::span<const Index> first,
                      std::span<const Index> second, ListKind kind, NeighbourList& out);

}  // namespace sphns
