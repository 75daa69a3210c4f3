#include "sphns/search/sorted_cells.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "search/huge_pages.hpp"
#include "sphns/core/error.hpp"
#include "sphns/core/instantiate.hpp"
#include "sphns/core/stopwatch.hpp"
#include "sphns/search/detail/cell_scan.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace sphns {

namespace {

int omp_thread() {
#if defined(_OPENMP)
  return omp_get_thread_num();
#else
  return 0;
#endif
}

int thread_count([[maybe_unused]] int requested) {
#if defined(_OPENMP)
  return requested > 0 ? requested : omp_get_max_threads();
#else
  return 1;
#endif
}

// The rows of `runs`, written in visit order (visit p: the query in slot visit_slots[p], or in
// slot p), to the caller's numbering: the offsets from the row lengths, then each run's rows
// copied to their places, a run per thread.
void rows_to_caller_order(int threads, std::span<const detail::ScanBuffer> runs,
                          const std::uint32_t* row_count, const Index* order,
                          const Index* visit_slots, std::size_t n_queries, NeighbourList& out) {
  detail::resize_advised(out.offsets, n_queries + 1);
  out.offsets[0] = 0;
  for (std::size_t p = 0; p < n_queries; ++p)
    out.offsets[1 + order[visit_slots != nullptr ? visit_slots[p] : p]] = row_count[p];
  for (std::size_t i = 0; i < n_queries; ++i)
    out.offsets[i + 1] += out.offsets[i];
  detail::resize_advised(out.indices, out.offsets[n_queries]);  // the steady state: in capacity
#pragma omp parallel for num_threads(threads) schedule(static, 1) if (threads > 1)
  for (int t = 0; t < threads; ++t) {
    const detail::ScanBuffer& run = runs[static_cast<std::size_t>(t)];
    const Index* src = run.indices.data();
    Index* dst = out.indices.data();
    for (std::size_t p = run.first_query; p < run.end_query; ++p) {
      const Index i = order[visit_slots != nullptr ? visit_slots[p] : p];
      const std::uint32_t count = row_count[p];
      // An inline loop: rows are short (20-40 entries), a library call per row cost 0.3 ms of
      // the 2D dam break's 1.7.
      Index* row = dst + out.offsets[i];
      for (std::uint32_t e = 0; e < count; ++e)
        row[e] = src[e];
      src += count;
    }
  }
}

// The scatter rule's rows from the gather rows of every particle (visit p: slot p, particle
// order[p]): row i < n_queries of `out` holds every j whose gather row holds i, in slot order of
// j. j is a scatter neighbour of i exactly when i is a gather neighbour of j: the same radius
// r_j and the same squared distance (x_j - x_i is -(x_i - x_j) exactly, and the minimum image
// is odd). A counting pass and a fill, in slot order, so the rows do not depend on the threads.

// count[i] += the entries of `run` in row i < n_queries.
template <class Count>
void count_transposed(const detail::ScanBuffer& run, std::size_t n_queries, Count* count) {
  for (std::size_t e = 0; e < run.used; ++e) {
    const Index i = run.indices[e];
    if (i < n_queries)
      ++count[i];
  }
}

// put(i, j) for every entry i < n_queries of the gather row of each visit p of `run`
// (j = order[p]), in the run's order.
template <class Put>
void fill_transposed(const detail::ScanBuffer& run, const std::uint32_t* row_count,
                     const Index* order, std::size_t n_queries, Put put) {
  const Index* src = run.indices.data();
  for (std::size_t p = run.first_query; p < run.end_query; ++p) {
    const Index j = order[p];
    for (std::uint32_t e = 0; e < row_count[p]; ++e) {
      const Index i = src[e];
      if (i < n_queries)
        put(i, j);
    }
    src += row_count[p];
  }
}

// One thread: counts straight into the offsets, a cursor per row.
void transpose_rows_serial(const detail::ScanBuffer& run, const std::uint32_t* row_count,
                           const Index* order, std::size_t n_queries,
                           std::vector<std::size_t>& cursor, NeighbourList& out) {
  detail::resize_advised(out.offsets, n_queries + 1);
  std::fill(out.offsets.begin(), out.offsets.end(), std::size_t{0});
  count_transposed(run, n_queries, out.offsets.data() + 1);
  for (std::size_t i = 0; i < n_queries; ++i)
    out.offsets[i + 1] += out.offsets[i];
  detail::resize_advised(out.indices, out.offsets[n_queries]);
  cursor.assign(out.offsets.begin(), out.offsets.end() - 1);
  fill_transposed(run, row_count, order, n_queries,
                  [&](Index i, Index j) { out.indices[cursor[i]++] = j; });
}

// Several threads: each run is counted and filled on the thread that scanned it. Run t counts
// its entries per row in counts[t] (threads x n_queries values), whose prefix over the runs is
// where run t writes in each row, so a row holds run 0's entries, then run 1's, ...: slot order
// as with one thread. (One thread takes transpose_rows_serial: these extra passes over the rows
// cost it 8%.)
void transpose_rows(int threads, std::span<const detail::ScanBuffer> runs,
                    const std::uint32_t* row_count, const Index* order, std::size_t n_queries,
                    std::vector<std::uint32_t>& counts, std::vector<std::size_t>& cursor,
                    NeighbourList& out) {
  if (threads == 1) {
    transpose_rows_serial(runs[0], row_count, order, n_queries, cursor, out);
    return;
  }
  const auto T = static_cast<std::size_t>(threads);
  const auto nq = static_cast<std::ptrdiff_t>(n_queries);
  detail::resize_advised(out.offsets, n_queries + 1);
  detail::resize_advised(counts, T * n_queries);
#pragma omp parallel for num_threads(threads) schedule(static, 1)
  for (int t = 0; t < threads; ++t) {
    std::uint32_t* count = counts.data() + static_cast<std::size_t>(t) * n_queries;
    std::fill_n(count, n_queries, 0u);
    count_transposed(runs[static_cast<std::size_t>(t)], n_queries, count);
  }
  // Row lengths, then each run's place within each row (an offset from the row's start).
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::ptrdiff_t q = 0; q < nq; ++q) {
    std::uint32_t at = 0;
    for (std::size_t t = 0; t < T; ++t) {
      std::uint32_t& c = counts[t * n_queries + static_cast<std::size_t>(q)];
      const std::uint32_t run_count = c;
      c = at;
      at += run_count;
    }
    out.offsets[static_cast<std::size_t>(q) + 1] = at;
  }
  out.offsets[0] = 0;
  for (std::size_t i = 0; i < n_queries; ++i)
    out.offsets[i + 1] += out.offsets[i];
  detail::resize_advised(out.indices, out.offsets[n_queries]);
#pragma omp parallel for num_threads(threads) schedule(static, 1)
  for (int t = 0; t < threads; ++t) {
    std::uint32_t* place = counts.data() + static_cast<std::size_t>(t) * n_queries;
    const std::size_t* offsets = out.offsets.data();
    Index* dst = out.indices.data();
    fill_transposed(runs[static_cast<std::size_t>(t)], row_count, order, n_queries,
                    [&](Index i, Index j) { dst[offsets[i] + place[i]++] = j; });
  }
}

// Contiguous runs of the n visits, one per thread.
void split_visits(std::vector<detail::ScanBuffer>& runs, int threads, std::size_t n) {
  if (runs.size() < static_cast<std::size_t>(threads))
    runs.resize(static_cast<std::size_t>(threads));
  const auto T = static_cast<std::size_t>(threads);
  for (std::size_t t = 0; t < T; ++t) {
    runs[t].first_query = n * t / T;
    runs[t].end_query = n * (t + 1) / T;
  }
}

// The slots, in slot order, of the particles of `order` below n_queries (the queries).
void query_slots(std::span<const Index> order, std::size_t n_queries, std::vector<Index>& out) {
  out.clear();
  for (std::size_t s = 0; s < order.size(); ++s) {
    if (order[s] < n_queries)
      out.push_back(static_cast<Index>(s));
  }
}

}  // namespace

template <int Dim, std::floating_point Real>
SortedCellsSearch<Dim, Real>::SortedCellsSearch(const SearchParams<Dim, Real>& params)
    : NeighbourSearch<Dim, Real>(params) {}

template <int Dim, std::floating_point Real>
SortedCellsSearch<Dim, Real>::~SortedCellsSearch() = default;

template <int Dim, std::floating_point Real>
void SortedCellsSearch<Dim, Real>::bin(const Positions<Dim, Real>& positions, Real radius,
                                       int threads) {
  check_positions(positions);
  // Below ~50k particles a parallel region costs more than the binning it splits.
  const int t = positions.size() >= 50000 ? threads : 1;
  lay_out(positions, radius, t);
  compute_keys(positions, t);
  counting_sort(t);
  gather(positions, t);
}

template <int Dim, std::floating_point Real>
void SortedCellsSearch<Dim, Real>::lay_out(const Positions<Dim, Real>& positions, Real radius,
                                           int threads) {
  const std::size_t n = positions.size();
  const auto& options = this->params_.grid;
  std::array<double, Dim> lower{}, upper{};
  const auto& domain = this->params_.domain;
  if (domain.box)
    detail::fixed_domain_bounds<Dim, Real>(positions, domain, lower, upper);
  else if (n > 0)
    bounding_box(positions, threads, lower, upper);
  // A radius per point: smaller cells, so that a query with a small radius scans few of them
  // (stencil_reach); docs/performance.md measures the fraction.
  const double fraction = positions.radii.empty() ? 1.0 : radii_cell_fraction;
  double requested = options.cell_size > 0 ? double(options.cell_size) : fraction * double(radius);
  const double eps = double(std::numeric_limits<Real>::epsilon());
  geometry_ = detail::lay_grid<Dim>(lower, upper, requested, double(radius), eps, domain.periodic);
  // A dense grid over a sparse box (far outliers) would be mostly empty cells: coarsen it.
  const double max_cells = std::max(4.0 * double(n), 4096.0);
  while (geometry_.cells > max_cells) {
    if (std::isfinite(geometry_.cells)) {
      requested *= std::pow(geometry_.cells / max_cells, 1.0 / Dim) * 1.01;
    } else {
      // Cells too small for their count to be finite: start from the widest axis.
      double widest = 0;
      for (int k = 0; k < Dim; ++k)
        widest = std::max(widest, upper[k] - lower[k]);
      requested = std::max(requested, widest / std::floor(std::pow(max_cells, 1.0 / Dim)));
    }
    geometry_ =
        detail::lay_grid<Dim>(lower, upper, requested, double(radius), eps, domain.periodic);
  }
  const double cells = geometry_.cells;
  const double bytes =
      cells * 4.0 * (1 + (threads > 1 ? threads : 0)) + double(n) * (12.0 + Dim * sizeof(Real));
  if (bytes > double(options.memory_limit_bytes)) {
    throw ResourceLimit("sorted cells: " + std::to_string(std::size_t(cells)) + " cells and " +
                        std::to_string(n) + " particles need about " +
                        std::to_string(bytes / 1048576.0) + " MiB, above the memory limit");
  }
}

template <int Dim, std::floating_point Real>
void SortedCellsSearch<Dim, Real>::bounding_box(const Positions<Dim, Real>& positions, int threads,
                                                std::array<double, std::size_t{Dim}>& lower,
                                                std::array<double, std::size_t{Dim}>& upper) const {
  const std::size_t n = positions.size();
  for (int k = 0; k < Dim; ++k) {
    detail::with_axis_values(positions.coord[k], [&](const auto& x) {
      Real lo = x[0], hi = x[0];
#pragma omp parallel for num_threads(threads) if (threads > 1) reduction(min                   \
                                                                         : lo) reduction(max   \
                                                                                         : hi) \
    schedule(static)
      for (std::size_t i = 0; i < n; ++i) {
        lo = std::min(lo, x[i]);
        hi = std::max(hi, x[i]);
      }
      lower[k] = lo;
      upper[k] = hi;
    });
  }
}

template <int Dim, std::floating_point Real>
void SortedCellsSearch<Dim, Real>::compute_keys(const Positions<Dim, Real>& positions,
                                                int threads) {
  // Cell of every particle (Eq. 4 order: last axis fastest), in double.
  const std::size_t n = positions.size();
  key_.resize(n);
  const auto& g = geometry_;
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t c = 0;
    for (int k = 0; k < Dim; ++k) {
      const std::int64_t ix = detail::cell_coordinate(g, k, double(positions.coord[k][i]));
      c = c * static_cast<std::uint64_t>(g.n_axis[k]) + static_cast<std::uint64_t>(ix);
    }
    key_[i] = static_cast<std::uint32_t>(c);
  }
}

template <int Dim, std::floating_point Real>
void SortedCellsSearch<Dim, Real>::counting_sort(int threads) {
  // Stable counting sort: cell_start_[c] = first slot of cell c, cell_start_[c + 1] = one past.
  const std::size_t n = key_.size();
  const auto cells = static_cast<std::size_t>(geometry_.cells);
  cell_start_.assign(cells + 1, 0);
  order_.resize(n);
  if (threads == 1) {
    for (std::size_t i = 0; i < n; ++i)
      ++cell_start_[key_[i] + 1];
    for (std::size_t c = 1; c <= cells; ++c)
      cell_start_[c] += cell_start_[c - 1];
    cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      order_[cursor_[key_[i]]++] = static_cast<Index>(i);
    return;
  }
  counting_sort_threaded(threads);
}

template <int Dim, std::floating_point Real>
void SortedCellsSearch<Dim, Real>::counting_sort_threaded(int threads) {
  // Thread t counts and places the particles of its contiguous chunk; its cursor for cell c
  // starts after the same cell's particles of chunks 0..t-1, so the order is that of one thread.
  const std::size_t n = key_.size();
  const auto cells = static_cast<std::size_t>(geometry_.cells);
  const auto T = static_cast<std::size_t>(threads);
  cursor_.resize(T * cells);
  range_total_.assign(T + 1, 0);
#pragma omp parallel num_threads(threads)
  {
    const auto t = static_cast<std::size_t>(omp_thread());
    std::uint32_t* mine = cursor_.data() + t * cells;
    std::fill(mine, mine + cells, 0u);
    for (std::size_t i = n * t / T; i < n * (t + 1) / T; ++i)
      ++mine[key_[i]];
#pragma omp barrier
    // Cells [c0, c1) of thread t: their total, then (after a scan of the totals) the cursors.
    const std::size_t c0 = cells * t / T, c1 = cells * (t + 1) / T;
    std::uint32_t total = 0;
    for (std::size_t c = c0; c < c1; ++c)
      for (std::size_t u = 0; u < T; ++u)
        total += cursor_[u * cells + c];
    range_total_[t + 1] = total;
#pragma omp barrier
#pragma omp single
    for (std::size_t u = 1; u <= T; ++u)
      range_total_[u] += range_total_[u - 1];
    std::uint32_t running = range_total_[t];
    for (std::size_t c = c0; c < c1; ++c) {
      cell_start_[c] = running;
      for (std::size_t u = 0; u < T; ++u) {
        const std::uint32_t count = cursor_[u * cells + c];
        cursor_[u * cells + c] = running;
        running += count;
      }
    }
#pragma omp barrier
    for (std::size_t i = n * t / T; i < n * (t + 1) / T; ++i)
      order_[mine[key_[i]]++] = static_cast<Index>(i);
  }
  cell_start_[cells] = static_cast<std::uint32_t>(n);
}

template <int Dim, std::floating_point Real>
void SortedCellsSearch<Dim, Real>::gather(const Positions<Dim, Real>& positions, int threads) {
  const std::size_t n = positions.size();
  // Padding: the SIMD filters load whole vectors from any slot below n (masked lanes).
  detail::resize_advised(order_, n + detail::scan_padding);
  particles_ = n;
  slot_key_.resize(n);
  std::array<Real*, Dim> y;
  for (int k = 0; k < Dim; ++k) {
    detail::resize_advised(sorted_[k], n + detail::scan_padding);
    y[k] = sorted_[k].data();
  }
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static)
  for (std::size_t s = 0; s < n; ++s) {
    const Index i = order_[s];
    for (int k = 0; k < Dim; ++k)
      y[k][s] = positions.coord[k][i];
    slot_key_[s] = key_[i];
  }
  largest_radius_ = 0;
  if (positions.radii.empty()) {
    sorted_radii_.clear();
    return;
  }
  sorted_radii_.resize(n + detail::scan_padding, Real(0));
  Real* r = sorted_radii_.data();
  Real largest = 0;
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static) \
    reduction(max                                                               \
              : largest)
  for (std::size_t s = 0; s < n; ++s) {
    r[s] = positions.radii[order_[s]];
    largest = std::max(largest, r[s]);
  }
  largest_radius_ = largest;
}

template <int Dim, std::floating_point Real>
detail::CellScan<Dim, Real> SortedCellsSearch<Dim, Real>::cell_scan(Real radius, ListKind kind) {
  detail::CellScan<Dim, Real> scan;
  for (int k = 0; k < Dim; ++k)
    scan.xs[k] = sorted_[k].data();
  scan.order = order_.data();
  scan.slot_key = slot_key_.data();
  scan.cell_start = cell_start_.data();
  scan.geometry = &geometry_;
  scan.image = this->params_.domain.minimum_image();
  scan.radius2 = radius * radius;
  if (!sorted_radii_.empty()) {
    scan.radii = sorted_radii_.data();
    scan.rule = this->params_.radius_rule;
    scan.largest_radius = largest_radius_;
  }
  scan.half = kind == ListKind::half;
  scan.simd = this->params_.simd;
  scan.row_count = row_count_.data();
  return scan;
}

template <int Dim, std::floating_point Real>
const Index* SortedCellsSearch<Dim, Real>::visit_slots(std::size_t n_queries) {
  if (n_queries == particles_)
    return nullptr;  // every particle a query: visit p is slot p
  query_slots(cell_order(), n_queries, visit_slots_);
  return visit_slots_.data();
}

template <int Dim, std::floating_point Real>
void SortedCellsSearch<Dim, Real>::find_within(const Positions<Dim, Real>& positions, Real radius,
                                               ListKind kind, NeighbourList& out) {
  Stopwatch phase;
  const int threads = std::max(1, std::min<int>(thread_count(this->params_.threads), 255));
  bin(positions, radius, threads);
  phases_.bin = phase.seconds();
  phase.restart();
  const std::size_t nm = positions.moving();
  // The scatter rule reaches the largest radius from every query (2.9 times the time per pair
  // of one radius, docs/performance.md): its rows are the transpose of the gather rows of every
  // particle, whose reach is each one's own radius.
  const bool transpose = !sorted_radii_.empty() && this->params_.radius_rule == RadiusRule::scatter;
  const std::size_t scanned = transpose ? positions.size() : nm;
  row_count_.resize(scanned);
  detail::CellScan<Dim, Real> scan = cell_scan(radius, kind);
  if (transpose)
    scan.rule = RadiusRule::gather;
  // The queries are visited in cell order, so that consecutive visits share their cells'
  // ranges and cache lines whatever the caller's numbering (visited in its own order, a
  // shuffled 3D block took 1.8x its ordered time, docs/performance.md); threads take contiguous
  // runs of visits. Each row goes to its run's buffer and is then copied to the caller's row.
  scan.visit_slots = transpose ? nullptr : visit_slots(nm);
  split_visits(buffers_, threads, scanned);
#pragma omp parallel for num_threads(threads) schedule(static, 1) if (threads > 1)
  for (int t = 0; t < threads; ++t) {
    detail::scan_cell_queries(scan, buffers_[t]);
  }
  phases_.scan = phase.seconds();
  phase.restart();
  out.kind = kind;
  std::uint64_t evaluations = 0;
  for (int t = 0; t < threads; ++t)
    evaluations += buffers_[t].evaluations;
  if (transpose) {
    transpose_rows(threads, buffers_, row_count_.data(), order_.data(), nm, transpose_counts_,
                   transpose_cursor_, out);
  } else {
    rows_to_caller_order(threads, buffers_, row_count_.data(), order_.data(), scan.visit_slots, nm,
                         out);
  }
  phases_.copy = phase.seconds();
  this->stats_.distance_evaluations += evaluations;
  this->stats_.filled_cells = 0;
  this->stats_.grid_cells = static_cast<std::size_t>(geometry_.cells);
  this->stats_.bytes = held_bytes();
}

template <int Dim, std::floating_point Real>
std::size_t SortedCellsSearch<Dim, Real>::held_bytes() const {
  std::size_t bytes = (order_.capacity() + key_.capacity() + cell_start_.capacity() +
                       row_count_.capacity() + visit_slots_.capacity() + slot_key_.capacity()) *
                      4;
  for (int k = 0; k < Dim; ++k)
    bytes += sorted_[k].capacity() * sizeof(Real);
  bytes += sorted_radii_.capacity() * sizeof(Real) +
           transpose_counts_.capacity() * sizeof(std::uint32_t) +
           transpose_cursor_.capacity() * sizeof(std::size_t);
  for (const auto& b : buffers_)
    bytes += b.indices.capacity() * sizeof(Index);
  return bytes;
}

template <int Dim, std::floating_point Real>
void SortedCellsSearch<Dim, Real>::find_neighbours(const Positions<Dim, Real>& positions,
                                                   NeighbourList& out) {
  detail::check_radii(positions, this->params_);  // bin() checks the rest
  find_within(positions, this->params_.radius, this->params_.list_kind, out);
  ++this->stats_.searches;
  ++this->stats_.full_rebuilds;
}

template <int Dim, std::floating_point Real>
SortedVerletSearch<Dim, Real>::SortedVerletSearch(const SearchParams<Dim, Real>& params)
    : detail::VerletMethod<Dim, Real>(params), cells_([&] {
        if (params.verlet.refresh != RefreshPolicy::safe) {
          throw InvalidParameter("sorted-verlet supports only refresh = safe");
        }
        SearchParams<Dim, Real> p = params;
        p.method = Method::sorted_cells;
        p.list_kind = ListKind::full;
        return p;
      }()) {}

template <int Dim, std::floating_point Real>
bool SortedVerletSearch<Dim, Real>::refresh_lists(const Positions<Dim, Real>& positions) {
  const auto& p = this->params_;
  auto& stats = this->stats_;
  using State = detail::VerletState<Dim, Real>;
  const int threads = std::max(1, thread_count(p.threads));
  VerletOptions<Real> options = p.verlet;
  if (!radii_allow_reuse(positions, options.skin))
    state_.invalidate();
  const bool rebuild =
      state_.decide(positions, options, refresh_, threads) != State::Decision::none;
  if (rebuild) {
    const Real rl = State::list_radius(positions, p.verlet_radius());
    const auto before = cells_.stats().distance_evaluations;
    if (positions.radii.empty()) {
      cells_.find_within(positions, rl, ListKind::full, state_.potential());
      built_radii_.clear();
    } else {
      // Lists within r_ij + (rl - rc): the rule applied to the radii widened by that margin
      // (for every rule, widening both radii by s widens r_ij by s).
      const Real margin = rl - p.radius;
      widened_radii_.resize(positions.size());
      Real widest = rl;
      for (std::size_t i = 0; i < positions.size(); ++i) {
        widened_radii_[i] = positions.radii[i] + margin;
        widest = std::max(widest, widened_radii_[i]);
      }
      Positions<Dim, Real> widened = positions;
      widened.radii = widened_radii_;
      cells_.find_within(widened, widest, ListKind::full, state_.potential());
      built_radii_.assign(positions.radii.begin(), positions.radii.end());
    }
    stats.distance_evaluations += cells_.stats().distance_evaluations - before;
    state_.mark_all_built(positions, rl);
    renumbered_ = false;
    ++stats.full_rebuilds;
    stats.refreshed_particles += positions.moving();
  }
  stats.grid_cells = cells_.stats().grid_cells;
  std::size_t slot_bytes = (slot_lists_.capacity() + slot_of_.capacity() + visit_slots_.capacity() +
                            row_count_.capacity()) *
                               4 +
                           slot_offsets_.capacity() * sizeof(std::size_t);
  for (int k = 0; k < Dim; ++k)
    slot_bytes += slot_x_[k].capacity() * sizeof(Real);
  slot_bytes +=
      (slot_radii_.capacity() + widened_radii_.capacity() + built_radii_.capacity()) * sizeof(Real);
  for (const auto& r : runs_)
    slot_bytes += r.indices.capacity() * sizeof(Index);
  stats.bytes = cells_.stats().bytes + state_.bytes() + slot_bytes;
  return rebuild;
}

template <int Dim, std::floating_point Real>
bool SortedVerletSearch<Dim, Real>::radii_allow_reuse(const Positions<Dim, Real>& positions,
                                                      Real& skin) {
  const std::span<const Real> radii = positions.radii;
  if (radii.empty() != built_radii_.empty() || radii.size() != built_radii_.size())
    return false;
  // A pair's radius grew by at most the largest growth of a radius since the build (for every
  // rule), so the lists stay complete while 2 max |D| + growth < skin: what is left of the
  // skin for the displacements.
  Real growth = 0;
  for (std::size_t i = 0; i < radii.size(); ++i)
    growth = std::max(growth, radii[i] - built_radii_[i]);
  skin -= growth;
  return skin > 0;
}

template <int Dim, std::floating_point Real>
void SortedVerletSearch<Dim, Real>::renumber_lists(std::span<const Index> order,
                                                   std::size_t n_queries) {
  const NeighbourList& potential = state_.potential();
  const std::size_t n = order.size();
  slot_of_.resize(n);
  for (std::size_t s = 0; s < n; ++s)
    slot_of_[order[s]] = static_cast<Index>(s);
  renumbered_ = true;
  // A step from query i - 1 to query i is far when it leaves the slots of a few columns of
  // cells along the last axis: consecutive rows then share no candidates' cache lines. Inputs
  // in spatial order make few far steps, and their rows are filtered in place (faster there:
  // no gather, no copy); a shuffled input makes one at nearly every query.
  const auto& g = cells_.geometry();
  const double columns = g.cells / double(g.n_axis[Dim - 1]);
  const auto near = static_cast<std::int64_t>(4.0 * double(n) / columns) + 8;
  std::size_t far = 0;
  for (std::size_t i = 1; i < n_queries; ++i) {
    const std::int64_t step = std::int64_t(slot_of_[i]) - std::int64_t(slot_of_[i - 1]);
    far += step > near || step < -near;
  }
  scattered_ = double(far) > 0.05 * double(n_queries);
  if (!scattered_)
    return;
  if (n_queries != n)
    query_slots(order, n_queries, visit_slots_);
  slot_offsets_.resize(n_queries + 1);
  slot_offsets_[0] = 0;
  slot_lists_.resize(potential.pair_count());
  std::size_t w = 0;
  for (std::size_t p = 0; p < n_queries; ++p) {
    const Index i = order[n_queries != n ? visit_slots_[p] : p];
    for (const Index j : potential.neighbours(i))
      slot_lists_[w++] = slot_of_[j];
    slot_offsets_[p + 1] = w;
  }
}

template <int Dim, std::floating_point Real>
std::uint64_t SortedVerletSearch<Dim, Real>::filter(const Positions<Dim, Real>& positions,
                                                    NeighbourList& out) {
  const auto& p = this->params_;
  const std::span<const Index> order = cells_.cell_order();
  const std::size_t n = positions.size(), nm = positions.moving();
  if (order.size() != n || state_.potential().size() != nm)
    return detail::VerletMethod<Dim, Real>::filter(positions, out);  // no build of these yet
  if (!renumbered_)
    renumber_lists(order, nm);
  if (!scattered_)
    return detail::VerletMethod<Dim, Real>::filter(positions, out);
  const int threads = std::max(1, std::min<int>(thread_count(p.threads), 255));
  const int gather_threads = n >= 50000 ? threads : 1;
  for (int k = 0; k < Dim; ++k)
    slot_x_[k].resize(n);
#pragma omp parallel for num_threads(gather_threads) if (gather_threads > 1) schedule(static)
  for (std::size_t s = 0; s < n; ++s) {
    for (int k = 0; k < Dim; ++k)
      slot_x_[k][s] = positions.coord[k][order[s]];
  }
  slot_radii_.resize(positions.radii.empty() ? 0 : n);
  for (std::size_t s = 0; s < slot_radii_.size(); ++s)
    slot_radii_[s] = positions.radii[order[s]];
  detail::SlotFilter<Dim, Real> f;
  for (int k = 0; k < Dim; ++k)
    f.xs[k] = slot_x_[k].data();
  f.order = order.data();
  f.visit_slots = nm != n ? visit_slots_.data() : nullptr;
  f.offsets = slot_offsets_.data();
  f.slots = slot_lists_.data();
  f.image = state_.image();
  f.radius2 = p.radius * p.radius;
  f.radii = slot_radii_.empty() ? nullptr : slot_radii_.data();
  f.rule = p.radius_rule;
  f.half = p.list_kind == ListKind::half;
  row_count_.resize(nm);
  f.row_count = row_count_.data();
  split_visits(runs_, threads, nm);
#pragma omp parallel for num_threads(threads) schedule(static, 1) if (threads > 1)
  for (int t = 0; t < threads; ++t) {
    detail::filter_slot_lists(f, runs_[t]);
  }
  out.kind = p.list_kind;
  rows_to_caller_order(threads, runs_, row_count_.data(), order.data(), f.visit_slots, nm, out);
  std::uint64_t evaluations = 0;
  for (int t = 0; t < threads; ++t)
    evaluations += runs_[t].evaluations;
  return evaluations;
}

#define SPHNS_INST(D, R)                  \
  template class SortedCellsSearch<D, R>; \
  template class SortedVerletSearch<D, R>;
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
