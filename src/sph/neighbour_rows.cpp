// The solver's neighbour rows: the search of both stages, the rows' sort (by index, or in a
// distributed run by the serial order of row_key_), the buffered lists' copy, and particle
// reordering along a space-filling curve.
#include "sphns/sph/solver.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <numeric>
#include <string>
#include <vector>

#include "solver_detail.hpp"
#include "sphns/core/instantiate.hpp"
#include "sphns/core/stopwatch.hpp"
#include "sphns/search/spatial_order.hpp"

namespace sphns {

using detail::team_size;
using detail::where;

namespace {

// The most threads transpose_rows takes (its per-row counts live on the stack).
constexpr std::size_t max_transpose_threads = 64;

// Insertion sort of one short neighbour row (~20 entries): faster than std::sort there. By
// index, or by key[j] when a key is given (distributed runs: Solver::row_key_).
void sort_row(Index* first, Index* last, const std::uint32_t* key) {
  for (Index* i = first + 1; i < last; ++i) {
    const Index v = *i;
    Index* j = i;
    if (key == nullptr) {
      while (j > first && *(j - 1) > v) {
        *j = *(j - 1);
        --j;
      }
    } else {
      const std::uint32_t kv = key[v];
      while (j > first && key[*(j - 1)] > kv) {
        *j = *(j - 1);
        --j;
      }
    }
    *j = v;
  }
}

// Copies `from` into `to` (nothing to copy when they are the same list) and sorts each row
// when `sort`, row by row in one threaded pass (a serial copy of the buffered lists was a large
// part of tau_s with 2 threads).
void copy_rows(const NeighbourList& from, NeighbourList& to, bool sort, const std::uint32_t* key,
               int threads) {
  if (&from != &to) {
    to.kind = from.kind;
    to.offsets.assign(from.offsets.begin(), from.offsets.end());
    to.indices.resize(from.indices.size());
  } else if (!sort) {
    return;
  }
  const std::ptrdiff_t rows = static_cast<std::ptrdiff_t>(from.size());
  const std::size_t* off = from.offsets.data();
  const Index* src = from.indices.data();
  Index* dst = to.indices.data();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::ptrdiff_t i = 0; i < rows; ++i) {
    if (src != dst)
      std::copy(src + off[i], src + off[i + 1], dst + off[i]);
    if (sort)
      sort_row(dst + off[i], dst + off[i + 1], key);
  }
}

// Pass 1 of transpose_rows, row i: counts its entries with rows of their own (j < rows) per
// source range [first[t], first[t + 1]) into start[t * rows + i], made exclusive prefixes
// (where range t's entries go), and writes its other entries (walls, ghosts) behind them in
// ascending order. Returns the number of entries with rows.
std::size_t lay_out_row(const NeighbourList& from, std::size_t i, std::size_t T,
                        const std::size_t* first, std::uint32_t* start, Index* dst) {
  const std::size_t rows = from.size();
  const std::size_t b = from.offsets[i], e = from.offsets[i + 1];
  std::array<std::uint32_t, max_transpose_threads> count;  // the first T used
  std::fill_n(count.begin(), T, 0u);
  std::size_t with_rows = 0;
  for (std::size_t q = b; q < e; ++q) {
    const Index j = from.indices[q];
    if (j < rows) {
      std::size_t t = 0;
      while (j >= first[t + 1])
        ++t;
      ++count[t];
      ++with_rows;
    }
  }
  std::uint32_t sum = 0;
  for (std::size_t t = 0; t < T; ++t) {
    start[t * rows + i] = sum;
    sum += count[t];
  }
  Index* other = dst + b + with_rows;
  for (std::size_t q = b; q < e; ++q) {
    if (from.indices[q] >= rows)
      *other++ = from.indices[q];
  }
  sort_row(dst + b + with_rows, dst + e, nullptr);
  return with_rows;
}

// Rows sorted ascending by transposition, for a symmetric list: j is in row i exactly when i is
// in row j, as after a full rebuild (every row the exact set within one radius, whose squared
// distance is symmetric bit for bit). The entries of row i that have rows of their own (j <
// rows) are then the j whose rows hold i: reading rows j in ascending order and appending j to
// each row i it holds writes those parts ascending with no comparison (the insertion sort
// mispredicts at nearly every element of a row's ~9 interleaved cell runs: 4.5% of the step at
// t = 1 s). Thread t reads the rows of its range of j; its entries of row i go after those of
// the ranges before, counted from row i itself. The other entries (walls, ghosts) follow,
// insertion-sorted. Returns false, leaving `to` to be rewritten, if the list is not symmetric
// after all (a count does not match).
bool transpose_rows(const NeighbourList& from, NeighbourList& to, int threads,
                    std::vector<std::uint32_t>& scratch) {
  const std::size_t rows = from.size();
  const auto T = static_cast<std::size_t>(std::max(1, threads));
  if (T > max_transpose_threads)
    return false;
  to.kind = from.kind;
  to.offsets.assign(from.offsets.begin(), from.offsets.end());
  to.indices.resize(from.indices.size());
  if (rows == 0)
    return true;
  std::array<std::size_t, max_transpose_threads + 1> first{};
  for (std::size_t t = 0; t <= T; ++t)
    first[t] = rows * t / T;
  scratch.resize((2 * T + 1) * rows);
  std::uint32_t* start = scratch.data();     // T x rows: where range t's entries begin
  std::uint32_t* cursor = start + T * rows;  // T x rows: where they have got to
  std::uint32_t* with_rows = start + 2 * T * rows;
  const std::size_t* off = from.offsets.data();
  Index* dst = to.indices.data();
  const auto n = static_cast<std::ptrdiff_t>(rows);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    with_rows[i] = static_cast<std::uint32_t>(
        lay_out_row(from, static_cast<std::size_t>(i), T, first.data(), start, dst));
  }
  std::memcpy(cursor, start, T * rows * sizeof(std::uint32_t));
  int overflow = 0;
  const auto ranges = static_cast<std::ptrdiff_t>(T);
#pragma omp parallel for schedule(static, 1) num_threads(threads) reduction(| : overflow)
  for (std::ptrdiff_t t = 0; t < ranges; ++t) {
    std::uint32_t* at = cursor + static_cast<std::size_t>(t) * rows;
    const auto tt = static_cast<std::size_t>(t);
    for (std::size_t j = first[tt]; j < first[tt + 1]; ++j) {
      for (std::size_t q = off[j]; q < off[j + 1]; ++q) {
        const Index i = from.indices[q];
        if (i >= rows)
          continue;
        const std::uint32_t pos = at[i]++;
        const std::uint32_t end = tt + 1 < T ? start[(tt + 1) * rows + i] : with_rows[i];
        if (pos >= end) {
          overflow = 1;  // not symmetric: never write outside the range's part of row i
          continue;
        }
        dst[off[i] + pos] = static_cast<Index>(j);
      }
    }
  }
  if (overflow != 0)
    return false;
  // Every part filled exactly (with the counts from row i, a part left short is asymmetry too).
  for (std::size_t t = 0; t < T; ++t) {
    for (std::size_t i = 0; i < rows; ++i) {
      const std::uint32_t end = t + 1 < T ? start[(t + 1) * rows + i] : with_rows[i];
      if (cursor[t * rows + i] != end)
        return false;
    }
  }
  return true;
}

}  // namespace

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::find_neighbours(const std::array<std::vector<Real>, Dim>& pos) {
  const Stopwatch search_time;
  lend_positions(pos);
  const std::uint32_t* key = row_key_.empty() ? nullptr : row_key_.data();
  std::string rejected;
  try {
    if (buffered()) {
      // Buffered lists: the pair loops cut at 2h themselves, so the potential lists are used
      // as they are, copied (and sorted) only when the search rebuilt them.
      const SearchStats before = sets_->stats();
      const bool rebuilt = sets_->update_potential_lists();
      const NeighbourList& potential = *sets_->search().potential_list();
      if (rebuilt || list_.size() != potential.size()) {
        // A full rebuild gives a symmetric list (every row the exact set within rl), which
        // transpose_rows sorts without comparisons; partial refreshes (the paper's policy)
        // and the distributed runs' key order take the insertion sort.
        const SearchStats& after = sets_->stats();
        const bool full =
            after.full_rebuilds > before.full_rebuilds &&
            after.refreshed_particles - before.refreshed_particles == potential.size();
        const int team = team_size(sph_.threads);
        if (!(sph_.sort_neighbours && key == nullptr && full &&
              transpose_rows(potential, list_, team, transpose_scratch_))) {
          copy_rows(potential, list_, sph_.sort_neighbours, key, team);
        }
        ++list_version_;
      }
    } else {
      sets_->find_combined(list_);
      ++list_version_;
      if (sph_.sort_neighbours)
        copy_rows(list_, list_, true, key, team_size(sph_.threads));
    }
  } catch (const InvalidInput& e) {
    rejected = e.what();
  }
  timers_.search += search_time.seconds();
  if (!rejected.empty()) {
    rejected = "the run blew up at " + where(steps_ + 1, time_) +
               ": the neighbour search rejected the positions: " + rejected;
  }
  agree_or_throw(rejected);
  if (observer_) {
    const Stopwatch observer_time;
    observer_(sets_->combined_positions(), list_);
    observer_seconds_ += observer_time.seconds();
  }
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::lend_positions(const std::array<std::vector<Real>, Dim>& pos) {
  // Both blocks are parts of the same arrays, so the point sets borrow them as one combined
  // array (no copy) in the particles' own numbering, the one the pair loops index.
  typename PointSets<Dim, Real>::Coordinates fluid, ghosts, boundary;
  for (int k = 0; k < Dim; ++k) {
    const std::span<const Real> all(pos[k]);
    fluid[k] = all.first(particles_.n_fluid);
    ghosts[k] = all.subspan(particles_.n_fluid, particles_.n_ghost);
    boundary[k] = all.subspan(particles_.fluid_end());
  }
  sets_->update_set(fluid_set, fluid);
  sets_->update_set(ghost_set, ghosts);
  sets_->update_set(boundary_set, boundary);
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::reorder_particles(std::size_t first, std::size_t last) {
  // One permutation, from the positions only (so every search method and thread count sees
  // the same order), applied to every field; the search's cached structures refer to the old
  // numbering and are dropped.
  spatial_order(particles_.positions(), first, last, static_cast<Real>(2.0 * sph_.smoothing_length),
                sph_.reorder_curve, order_);
  const std::size_t n = last - first;
  particles_.for_each_field([&](auto& field) {
    using Value = typename std::decay_t<decltype(field)>::value_type;
    std::vector<Value> moved(n);  // every reorder_every steps only
    for (std::size_t s = 0; s < n; ++s)
      moved[s] = field[order_[s]];
    std::copy(moved.begin(), moved.end(), field.begin() + static_cast<std::ptrdiff_t>(first));
  });
  sets_->invalidate();
  update_row_keys();
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::update_row_keys() {
  if (!distribution_) {
    row_key_.clear();  // serial runs sort by index, as they always have
    return;
  }
  // The serial order of a pair sum: fluid before boundary, ascending id within each.
  const std::size_t n = particles_.size(), fe = particles_.fluid_end();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), std::uint32_t{0});
  const auto& id = particles_.id;
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const bool fa = a < fe, fb = b < fe;
    return fa != fb ? fa : id[a] < id[b];
  });
  row_key_.resize(n);
  for (std::size_t r = 0; r < n; ++r)
    row_key_[order[r]] = static_cast<std::uint32_t>(r);
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::invalidate_search() {
  const Stopwatch invalidate_time;
  sets_->invalidate();
  timers_.search += invalidate_time.seconds();
}

#define SPHNS_INST(D, R)                                                             \
  template void Solver<D, R>::find_neighbours(const std::array<std::vector<R>, D>&); \
  template void Solver<D, R>::lend_positions(const std::array<std::vector<R>, D>&);  \
  template void Solver<D, R>::reorder_particles(std::size_t, std::size_t);           \
  template void Solver<D, R>::update_row_keys();                                     \
  template void Solver<D, R>::invalidate_search();
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
