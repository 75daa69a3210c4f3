#pragma once
/// \file
/// Point sets that search each other selectively (fluid against fluid and boundary, boundary
/// against nothing), in the spirit of CompactNSearch's API: add sets of borrowed positions,
/// say which set searches which, search once per step, read one CSR list per pair of sets.

#include <array>
#include <concepts>
#include <cstddef>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "sphns/search/neighbour_list.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/params.hpp"
#include "sphns/search/positions.hpp"
#include "sphns/search/stats.hpp"

namespace sphns {

/// N point sets, each with its own borrowed positions, searched together by one
/// NeighbourSearch (any method of SearchParams, with its domain, threads, Verlet state).
///
/// Contract:
/// - `set_active(q, s, on)` says whether the points of set q (the queries) look for neighbours
///   among the points of set s (the sources). Every pair, (q, q) included, is active by default.
/// - After `find_neighbours()`, `neighbours(q, s)` is a CSR list with one row per point of q;
///   row i holds the local indices (0 .. set_size(s) - 1) of the points j of s with
///   squared_distance(i, j) < radius^2 (strict, minimum image on periodic axes; with radii, <
///   r_ij^2 by SearchParams::radius_rule), j != i when s == q. An inactive pair gives set_size(q)
///   rows of length 0. Each row keeps the order of the combined search's row (the method's own,
///   deterministic); `sort_rows()` sorts.
/// - `SearchParams::list_kind`: `full` gives full lists for every pair; `half` makes the lists of
///   a set against itself, (a, a), half lists (row i holds only local j > i: each pair of a once)
///   and keeps the lists between different sets full (a half list of (a, b) would hold only one
///   side of the pairs, which means nothing for two different sets).
/// - Positions are borrowed: the caller keeps the arrays alive and unchanged in size until the
///   next `update_set()`; a set whose arrays moved or were resized must be given again by
///   `update_set()` before the next search.
/// - Bad set indices throw InvalidParameter naming the index; arrays of different lengths within
///   a set throw InvalidInput; a NaN or infinite coordinate throws InvalidInput naming the set, the
///   point and the axis.
/// - Not thread-safe: one object per thread of control.
///
/// Layout and costs (docs/design.md, "Point sets"): each search lays the sets out in one
/// combined numbering, the query sets first (a set is a query set when it is active against some
/// source), in set order, then the sets that are only sources, in set order; sets in no active
/// pair are left out. The combined positions have n_moving = the number of query points: the
/// paper's moving / fixed blocks. One search over them finds every pair once, whatever the
/// number of sets, and the rows are then split by source set (a counting pass and a fill, O(pair
/// count)). The combined coordinates are a copy (O(total points) per search, buffers kept between
/// calls) except on axes where the sets' arrays already follow one another in memory in layout
/// order (parts of one array, as the solver's fluid and boundary blocks): those are borrowed as
/// they are. A change of the layout (set sizes, membership, order) invalidates the search, so
/// Verlet methods rebuild their lists.
template <int Dim, std::floating_point Real>
class PointSets {
 public:
  /// One view per axis, all of the same length: the set's points (AxisView: plain arrays, an
  /// interleaved array or records, as in Positions).
  using Coordinates = std::array<AxisView<Real>, std::size_t{Dim}>;
  /// combined_offset() of a set that takes part in no active pair.
  static constexpr std::size_t not_searched = std::numeric_limits<std::size_t>::max();

  /// Validates the parameters (InvalidParameter) and makes the one search of all the sets.
  explicit PointSets(const SearchParams<Dim, Real>& params);
  ~PointSets();
  PointSets(const PointSets&) = delete;
  PointSets& operator=(const PointSets&) = delete;
  /// Moving keeps the combined positions valid (the buffers move with their memory).
  PointSets(PointSets&&) noexcept = default;
  PointSets& operator=(PointSets&&) noexcept = default;

  /// Adds a set (borrowed coordinates; size 0 is allowed) and returns its index, 0, 1, ... in
  /// the order of the calls. It is active against every set, itself included. `radii`, when
  /// not empty, gives each point its own radius (borrowed, one per point; Positions::radii):
  /// pairs then follow SearchParams::radius_rule, with the query's radius r_i and the
  /// source's r_j. Every searched set gives radii, or none does (InvalidInput naming the sets).
  std::size_t add_set(Coordinates coordinates, std::span<const Real> radii = {});
  /// Gives set `set` new coordinates and radii (the size may change).
  void update_set(std::size_t set, Coordinates coordinates, std::span<const Real> radii = {});
  void set_active(std::size_t query_set, std::size_t source_set, bool active);
  [[nodiscard]] bool is_active(std::size_t query_set, std::size_t source_set) const;

  /// Searches every active pair (once per step) and fills the per-pair lists.
  void find_neighbours();
  /// The list of the last find_neighbours() for (query_set, source_set), indices local to
  /// source_set (see the class contract). Before the first search every list has 0 rows.
  [[nodiscard]] const NeighbourList& neighbours(std::size_t query_set,
                                                std::size_t source_set) const;

  [[nodiscard]] std::size_t set_count() const noexcept { return sets_.size(); }
  [[nodiscard]] std::size_t set_size(std::size_t set) const;
  /// The counters of the one search (a search of all sets counts once).
  [[nodiscard]] const SearchStats& stats() const noexcept { return search_->stats(); }
  /// Bytes held: the search's structures, the combined coordinates and the per-pair lists.
  [[nodiscard]] std::size_t bytes() const noexcept;
  /// Forget the search's cached structures (after the caller reordered the points of a set).
  void invalidate() { search_->invalidate(); }

  /// \name The combined numbering
  /// For callers whose loops index all sets in one numbering (the solver's fluid and boundary):
  /// point i of set s is point combined_offset(s) + i of the combined positions. These calls
  /// skip the split by set; the lists they give hold every pair of the combined layout, so they
  /// equal the per-pair lists only when every pair between the sets searched is active (as the
  /// solver's: fluid->fluid and fluid->boundary, boundary->nothing). ListKind::half is not
  /// applied there: the combined search always gives full rows.
  ///@{
  /// The combined search into `out` (rows = query points, indices combined).
  void find_combined(NeighbourList& out);
  /// NeighbourSearch::update_potential_lists() on the combined positions (Verlet methods);
  /// the lists are then search().potential_list(). Returns true when a row changed.
  bool update_potential_lists();
  /// Where set `set` starts in the combined numbering of the last layout, or not_searched.
  [[nodiscard]] std::size_t combined_offset(std::size_t set) const;
  /// The positions of the last search (borrowed from the sets or from an internal copy); valid
  /// until the next search or update_set().
  [[nodiscard]] const Positions<Dim, Real>& combined_positions() const noexcept {
    return combined_;
  }
  [[nodiscard]] const NeighbourSearch<Dim, Real>& search() const noexcept { return *search_; }
  [[nodiscard]] NeighbourSearch<Dim, Real>& search() noexcept { return *search_; }
  ///@}

 private:
  /// One set's place in the combined numbering: points [begin, end).
  struct Segment {
    std::size_t set = 0;
    std::size_t begin = 0;
    std::size_t end = 0;
    bool query = false;
    friend bool operator==(const Segment&, const Segment&) = default;
  };

  void check_set(std::size_t set, const char* what) const;
  void check_lengths(const Coordinates& coordinates, std::size_t set) const;
  void check_radii_length(std::span<const Real> radii, const Coordinates& coordinates,
                          std::size_t set) const;
  [[nodiscard]] bool is_query(std::size_t set) const noexcept;
  [[nodiscard]] bool is_source(std::size_t set) const noexcept;
  void prepare();
  void lay_out();
  /// The combined layout's values of a per-point field (field(set): the set's AxisView),
  /// borrowed when the sets' views follow one another in memory with one stride, else copied
  /// into `buffer` (stride 1).
  template <class Field>
  [[nodiscard]] AxisView<Real> gather_field(Field&& field, std::vector<Real>& buffer) const;
  template <class Search>
  void run_located(Search&& search);
  [[noreturn]] void rethrow_located(const InvalidInput& error) const;
  [[nodiscard]] std::size_t segment_of(std::size_t combined_index) const noexcept;
  void split(const NeighbourList& combined);
  void split_query(const Segment& query, const NeighbourList& combined);
  template <class Entry, class RowEnd>
  void for_each_kept(const Segment& query, const NeighbourList& combined, Entry&& entry,
                     RowEnd&& row_end) const;
  void count_entries(const Segment& query, const NeighbourList& combined);
  void fill_entries(const Segment& query, const NeighbourList& combined);
  [[nodiscard]] bool keeps(const Segment& query, std::size_t segment, std::size_t i,
                           std::size_t j) const noexcept;
  [[nodiscard]] bool pair_active(std::size_t query_set, std::size_t source_set) const noexcept {
    return active_[query_set * sets_.size() + source_set] != 0;
  }
  [[nodiscard]] NeighbourList& list(std::size_t query_set, std::size_t source_set) {
    return lists_[query_set * sets_.size() + source_set];
  }

  std::unique_ptr<NeighbourSearch<Dim, Real>> search_;
  ListKind kind_ = ListKind::full;
  std::vector<Coordinates> sets_;
  std::vector<std::span<const Real>> radii_;  // radii_[s]: set s's radii, or empty
  std::vector<char> active_;                  // active_[q * set_count() + s]
  std::vector<NeighbourList> lists_;          // lists_[q * set_count() + s]
  std::vector<Segment> layout_;               // the combined numbering, query sets first
  std::vector<Segment> next_layout_;          // scratch of lay_out()
  std::vector<std::size_t> segment_end_;
  std::array<std::vector<Real>, std::size_t{Dim}>
      buffer_{};                    // copied axes of the combined positions
  std::vector<Real> radii_buffer_;  // copied radii of the combined positions
  Positions<Dim, Real> combined_;
  NeighbourList combined_list_;
  std::vector<std::size_t> cursor_;  // per layout segment: entries counted / written
};

}  // namespace sphns
