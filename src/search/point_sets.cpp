// Point sets over one combined search: layout, gather, search, split by source set.
#include "sphns/search/point_sets.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "sphns/core/error.hpp"
#include "sphns/core/instantiate.hpp"

namespace sphns {

namespace {
template <int Dim, std::floating_point Real>
SearchParams<Dim, Real> combined_params(SearchParams<Dim, Real> params) {
  // The combined search gives full rows; half lists of a set against itself are cut from them
  // in the split (a combined half list would put a pair of two sets in whichever row comes
  // first in the layout, not in the query set's row).
  params.list_kind = ListKind::full;
  return params;
}

// The gathered radii as a span: every set's radii are contiguous, and so is their chain or copy.
template <std::floating_point Real>
std::span<const Real> radii_span(const AxisView<Real>& radii) {
  return {radii.first(), radii.size()};
}
}  // namespace

template <int Dim, std::floating_point Real>
PointSets<Dim, Real>::PointSets(const SearchParams<Dim, Real>& params)
    : search_(make_search<Dim, Real>(combined_params(params))), kind_(params.list_kind) {}

template <int Dim, std::floating_point Real>
PointSets<Dim, Real>::~PointSets() = default;

template <int Dim, std::floating_point Real>
void PointSets<Dim, Real>::check_set(std::size_t set, const char* what) const {
  if (set >= sets_.size()) {
    throw InvalidParameter(std::string("point sets: ") + what + " " + std::to_string(set) +
                           " does not exist (" + std::to_string(sets_.size()) + " sets)");
  }
}

template <int Dim, std::floating_point Real>
void PointSets<Dim, Real>::check_lengths(const Coordinates& coordinates, std::size_t set) const {
  for (int k = 1; k < Dim; ++k) {
    if (coordinates[k].size() != coordinates[0].size()) {
      throw InvalidInput("point set " + std::to_string(set) + ": axis " + std::to_string(k) +
                         " has " + std::to_string(coordinates[k].size()) +
                         " values but axis 0 has " + std::to_string(coordinates[0].size()));
    }
  }
}

template <int Dim, std::floating_point Real>
void PointSets<Dim, Real>::check_radii_length(std::span<const Real> radii,
                                              const Coordinates& coordinates,
                                              std::size_t set) const {
  if (!radii.empty() && radii.size() != coordinates[0].size()) {
    throw InvalidInput("point set " + std::to_string(set) + ": " + std::to_string(radii.size()) +
                       " radii for " + std::to_string(coordinates[0].size()) + " points");
  }
}

template <int Dim, std::floating_point Real>
std::size_t PointSets<Dim, Real>::add_set(Coordinates coordinates, std::span<const Real> radii) {
  const std::size_t n = sets_.size();
  check_lengths(coordinates, n);
  check_radii_length(radii, coordinates, n);
  // Grow the n x n tables to (n + 1) x (n + 1); the new set is active against every set.
  std::vector<char> active((n + 1) * (n + 1), 1);
  std::vector<NeighbourList> lists((n + 1) * (n + 1));
  for (std::size_t q = 0; q < n; ++q) {
    for (std::size_t s = 0; s < n; ++s) {
      active[q * (n + 1) + s] = active_[q * n + s];
      lists[q * (n + 1) + s] = std::move(lists_[q * n + s]);
    }
  }
  active_.swap(active);
  lists_.swap(lists);
  sets_.push_back(coordinates);
  radii_.push_back(radii);
  return n;
}

template <int Dim, std::floating_point Real>
void PointSets<Dim, Real>::update_set(std::size_t set, Coordinates coordinates,
                                      std::span<const Real> radii) {
  check_set(set, "set");
  check_lengths(coordinates, set);
  check_radii_length(radii, coordinates, set);
  sets_[set] = coordinates;
  radii_[set] = radii;
}

template <int Dim, std::floating_point Real>
void PointSets<Dim, Real>::set_active(std::size_t query_set, std::size_t source_set, bool active) {
  check_set(query_set, "query set");
  check_set(source_set, "source set");
  active_[query_set * sets_.size() + source_set] = active ? 1 : 0;
}

template <int Dim, std::floating_point Real>
bool PointSets<Dim, Real>::is_active(std::size_t query_set, std::size_t source_set) const {
  check_set(query_set, "query set");
  check_set(source_set, "source set");
  return pair_active(query_set, source_set);
}

template <int Dim, std::floating_point Real>
std::size_t PointSets<Dim, Real>::set_size(std::size_t set) const {
  check_set(set, "set");
  return sets_[set][0].size();
}

template <int Dim, std::floating_point Real>
const NeighbourList& PointSets<Dim, Real>::neighbours(std::size_t query_set,
                                                      std::size_t source_set) const {
  check_set(query_set, "query set");
  check_set(source_set, "source set");
  return lists_[query_set * sets_.size() + source_set];
}

template <int Dim, std::floating_point Real>
std::size_t PointSets<Dim, Real>::combined_offset(std::size_t set) const {
  check_set(set, "set");
  for (const Segment& s : layout_) {
    if (s.set == set)
      return s.begin;
  }
  return not_searched;
}

template <int Dim, std::floating_point Real>
std::size_t PointSets<Dim, Real>::bytes() const noexcept {
  std::size_t b = search_->stats().bytes + combined_list_.bytes();
  for (const auto& axis : buffer_)
    b += axis.capacity() * sizeof(Real);
  b += radii_buffer_.capacity() * sizeof(Real);
  for (const NeighbourList& l : lists_)
    b += l.bytes();
  return b;
}

template <int Dim, std::floating_point Real>
bool PointSets<Dim, Real>::is_query(std::size_t set) const noexcept {
  const std::size_t n = sets_.size();
  return std::any_of(active_.begin() + static_cast<std::ptrdiff_t>(set * n),
                     active_.begin() + static_cast<std::ptrdiff_t>((set + 1) * n),
                     [](char a) { return a != 0; });
}

template <int Dim, std::floating_point Real>
bool PointSets<Dim, Real>::is_source(std::size_t set) const noexcept {
  const std::size_t n = sets_.size();
  for (std::size_t q = 0; q < n; ++q) {
    if (pair_active(q, set))
      return true;
  }
  return false;
}

template <int Dim, std::floating_point Real>
void PointSets<Dim, Real>::lay_out() {
  // Query sets first, then the sets that are only sources: the paper's moving / fixed blocks.
  next_layout_.clear();
  std::size_t end = 0;
  for (const bool queries : {true, false}) {
    for (std::size_t s = 0; s < sets_.size(); ++s) {
      const bool query = is_query(s);
      if (query != queries || !(query || is_source(s)))
        continue;
      const std::size_t begin = end;
      end += sets_[s][0].size();
      next_layout_.push_back({s, begin, end, query});
    }
  }
  if (next_layout_ != layout_) {
    // The combined numbering changed: NeighbourSearch's contract for renumbered particles.
    // (Same sizes in another arrangement would otherwise look unchanged to the method.)
    layout_.swap(next_layout_);
    search_->invalidate();
  }
  segment_end_.clear();
  combined_.n_moving = 0;
  for (const Segment& s : layout_) {
    segment_end_.push_back(s.end);
    if (s.query)
      combined_.n_moving = s.end;
  }
}

template <int Dim, std::floating_point Real>
template <class Field>
AxisView<Real> PointSets<Dim, Real>::gather_field(Field&& field, std::vector<Real>& buffer) const {
  // Borrow the field when the sets' views follow one another in layout order with one stride
  // (empty sets do not break the chain), as the blocks of one array do; otherwise copy it into
  // the buffer. The test is on addresses: the combined view reads exactly the values a copy
  // would hold.
  const Real* first = nullptr;
  const Real* next = nullptr;
  std::size_t stride = 1;
  bool chained = true;
  for (const Segment& s : layout_) {
    const AxisView<Real> x = field(s.set);
    if (x.empty())
      continue;
    if (first == nullptr) {
      first = x.first();
      stride = x.stride();
    } else if (x.first() != next || x.stride() != stride) {
      chained = false;
    }
    next = x.first() + x.size() * x.stride();
  }
  const std::size_t total = layout_.empty() ? 0 : layout_.back().end;
  if (chained)
    return first == nullptr ? AxisView<Real>{} : AxisView<Real>(first, total, stride);
  buffer.resize(total);
  for (const Segment& s : layout_) {
    const AxisView<Real> x = field(s.set);
    std::copy(x.begin(), x.end(), buffer.begin() + static_cast<std::ptrdiff_t>(s.begin));
  }
  return buffer;
}

template <int Dim, std::floating_point Real>
void PointSets<Dim, Real>::prepare() {
  lay_out();
  for (int k = 0; k < Dim; ++k)
    combined_.coord[k] = gather_field([&](std::size_t set) { return sets_[set][k]; }, buffer_[k]);
  // A radius per point: every searched set gives its radii, or none does.
  const Segment* with = nullptr;
  const Segment* without = nullptr;
  for (const Segment& s : layout_) {
    if (s.end == s.begin)
      continue;
    (radii_[s.set].empty() ? without : with) = &s;
  }
  if (with != nullptr && without != nullptr) {
    throw InvalidInput("point set " + std::to_string(without->set) +
                       " has no radii but point set " + std::to_string(with->set) +
                       " has: give every searched set its radii, or none");
  }
  const RadiusRule rule = search_->params().radius_rule;
  if (with != nullptr && kind_ == ListKind::half && !is_symmetric(rule)) {
    throw InvalidParameter(
        "point sets: half lists need a symmetric radius rule (max or mean); "
        "the rule " +
        std::string(to_string(rule)) + " gives j to i without i to j");
  }
  combined_.radii =
      with == nullptr
          ? std::span<const Real>{}
          : radii_span(gather_field([&](std::size_t set) { return AxisView<Real>(radii_[set]); },
                                    radii_buffer_));
}

template <int Dim, std::floating_point Real>
void PointSets<Dim, Real>::rethrow_located(const InvalidInput& error) const {
  // The method names a particle of the combined numbering; name the set and its point instead.
  for (const Segment& s : layout_) {
    for (int k = 0; k < Dim; ++k) {
      const AxisView<Real> x = sets_[s.set][k];
      const auto bad = std::find_if(x.begin(), x.end(), [](Real v) { return !std::isfinite(v); });
      if (bad != x.end()) {
        std::ostringstream m;
        m << "point set " << s.set << ": point " << (bad - x.begin())
          << " has a non-finite coordinate " << *bad << " on axis " << k;
        throw InvalidInput(m.str());
      }
    }
    const std::span<const Real> r = radii_[s.set];
    const Real bound = search_->params().radius;
    const auto bad =
        std::find_if(r.begin(), r.end(), [&](Real v) { return !(v >= 0 && v <= bound); });
    if (bad != r.end()) {
      std::ostringstream m;
      m << "point set " << s.set << ": point " << (bad - r.begin()) << " has the radius " << *bad
        << " (a radius must be finite and in [0, " << bound << "], the search radius)";
      throw InvalidInput(m.str());
    }
  }
  std::ostringstream m;
  m << error.what() << " (point sets: particle numbers are combined; the sets start at";
  for (const Segment& s : layout_)
    m << " " << s.begin << " (set " << s.set << ")";
  m << ")";
  throw InvalidInput(m.str());
}

template <int Dim, std::floating_point Real>
template <class Search>
void PointSets<Dim, Real>::run_located(Search&& search) {
  try {
    search();
  } catch (const InvalidInput& e) {
    rethrow_located(e);
  }
}

template <int Dim, std::floating_point Real>
void PointSets<Dim, Real>::find_combined(NeighbourList& out) {
  prepare();
  run_located([&] { search_->find_neighbours(combined_, out); });
}

template <int Dim, std::floating_point Real>
bool PointSets<Dim, Real>::update_potential_lists() {
  prepare();
  bool changed = false;
  run_located([&] { changed = search_->update_potential_lists(combined_); });
  return changed;
}

template <int Dim, std::floating_point Real>
void PointSets<Dim, Real>::find_neighbours() {
  find_combined(combined_list_);
  split(combined_list_);
}

template <int Dim, std::floating_point Real>
std::size_t PointSets<Dim, Real>::segment_of(std::size_t combined_index) const noexcept {
  // The first segment ending after the index (empty segments end where they begin).
  const auto it = std::upper_bound(segment_end_.begin(), segment_end_.end(), combined_index);
  return static_cast<std::size_t>(it - segment_end_.begin());
}

template <int Dim, std::floating_point Real>
bool PointSets<Dim, Real>::keeps(const Segment& query, std::size_t segment, std::size_t i,
                                 std::size_t j) const noexcept {
  const std::size_t source = layout_[segment].set;
  if (!pair_active(query.set, source))
    return false;
  return kind_ == ListKind::full || source != query.set || j > i;
}

template <int Dim, std::floating_point Real>
void PointSets<Dim, Real>::split(const NeighbourList& combined) {
  // Inactive pairs (and every pair of a set that queries nothing): rows of length 0.
  const std::size_t n = sets_.size();
  for (std::size_t q = 0; q < n; ++q) {
    for (std::size_t s = 0; s < n; ++s) {
      if (!pair_active(q, s)) {
        list(q, s).clear(ListKind::full);
        list(q, s).offsets.assign(set_size(q) + 1, 0);
      }
    }
  }
  for (const Segment& query : layout_) {
    if (query.query)
      split_query(query, combined);
  }
}

template <int Dim, std::floating_point Real>
void PointSets<Dim, Real>::split_query(const Segment& query, const NeighbourList& combined) {
  // Counting pass, then each active list sized once and filled row by row in the combined
  // row's order (no allocation once the lists have reached their size).
  count_entries(query, combined);
  const std::size_t rows = query.end - query.begin;
  for (std::size_t g = 0; g < layout_.size(); ++g) {
    const std::size_t source = layout_[g].set;
    if (!pair_active(query.set, source))
      continue;
    NeighbourList& l = list(query.set, source);
    const bool half = kind_ == ListKind::half && source == query.set;
    l.clear(half ? ListKind::half : ListKind::full);
    l.offsets.resize(rows + 1);
    l.indices.resize(cursor_[g]);
  }
  fill_entries(query, combined);
}

template <int Dim, std::floating_point Real>
template <class Entry, class RowEnd>
void PointSets<Dim, Real>::for_each_kept(const Segment& query, const NeighbourList& combined,
                                         Entry&& entry, RowEnd&& row_end) const {
  for (std::size_t i = query.begin; i < query.end; ++i) {
    for (const Index j : combined.neighbours(i)) {
      const std::size_t g = segment_of(j);
      if (keeps(query, g, i, j))
        entry(g, j);
    }
    row_end(i - query.begin);
  }
}

template <int Dim, std::floating_point Real>
void PointSets<Dim, Real>::count_entries(const Segment& query, const NeighbourList& combined) {
  cursor_.assign(layout_.size(), 0);
  for_each_kept(
      query, combined, [&](std::size_t g, Index) { ++cursor_[g]; }, [](std::size_t) {});
}

template <int Dim, std::floating_point Real>
void PointSets<Dim, Real>::fill_entries(const Segment& query, const NeighbourList& combined) {
  cursor_.assign(layout_.size(), 0);
  const auto entry = [&](std::size_t g, Index j) {
    const Segment& source = layout_[g];
    list(query.set, source.set).indices[cursor_[g]++] = static_cast<Index>(j - source.begin);
  };
  const auto row_end = [&](std::size_t row) {
    for (std::size_t g = 0; g < layout_.size(); ++g) {
      if (pair_active(query.set, layout_[g].set))
        list(query.set, layout_[g].set).offsets[row + 1] = cursor_[g];
    }
  };
  for_each_kept(query, combined, entry, row_end);
}

#define SPHNS_INST(D, R) template class PointSets<D, R>;
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
