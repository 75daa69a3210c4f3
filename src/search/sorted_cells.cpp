#include "sphns/search/sorted_cells.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "instantiate.hpp"
#include "sphns/core/error.hpp"
#include "sphns/search/detail/cell_scan.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace sphns {

namespace {

int thread_count(int requested) {
#if defined(_OPENMP)
  return requested > 0 ? requested : omp_get_max_threads();
#else
  (void)requested;
  return 1;
#endif
}

}  // namespace

template <int Dim, std::floating_point Real>
SortedCellsSearch<Dim, Real>::SortedCellsSearch(const SearchParams<Dim, Real>& params)
    : NeighbourSearch<Dim, Real>(params) {}

template <int Dim, std::floating_point Real>
SortedCellsSearch<Dim, Real>::~SortedCellsSearch() = default;

template <int Dim, std::floating_point Real>
void SortedCellsSearch<Dim, Real>::bin(const Positions<Dim, Real>& positions, Real radius) {
  const std::size_t n = positions.size();
  const auto& options = this->params_.grid;
  check_positions(positions);
  std::array<double, Dim> lower{}, upper{};
  const auto& domain = this->params_.domain;
  if (domain.box) {
    detail::fixed_domain_bounds<Dim, Real>(positions, domain, lower, upper);
  } else if (n > 0) {
    for (int k = 0; k < Dim; ++k) {
      const auto [mn, mx] =
          std::minmax_element(positions.coord[k].begin(), positions.coord[k].end());
      lower[k] = *mn;
      upper[k] = *mx;
    }
  }
  double requested = options.cell_size > 0 ? double(options.cell_size) : double(radius);
  const double eps = double(std::numeric_limits<Real>::epsilon());
  geometry_ = detail::lay_grid<Dim>(lower, upper, requested, double(radius), eps, domain.periodic);
  // A dense grid over a sparse box (far outliers) would be mostly empty cells: coarsen it.
  const double max_cells = std::max(4.0 * double(n), 4096.0);
  while (geometry_.cells > max_cells) {
    requested *= std::pow(geometry_.cells / max_cells, 1.0 / Dim) * 1.01;
    geometry_ = detail::lay_grid<Dim>(lower, upper, requested, double(radius), eps, domain.periodic);
  }
  const std::size_t cells = static_cast<std::size_t>(geometry_.cells);
  const double bytes = double(cells) * 4.0 + double(n) * (12.0 + Dim * sizeof(Real));
  if (bytes > double(options.memory_limit_bytes)) {
    throw ResourceLimit("sorted cells: " + std::to_string(cells) + " cells and " +
                        std::to_string(n) + " particles need about " +
                        std::to_string(bytes / 1048576.0) + " MiB, above the memory limit");
  }

  // Cell of every particle (Eq. 4 order: last axis fastest), in double.
  key_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t c = 0;
    for (int k = 0; k < Dim; ++k) {
      const std::int64_t ix = detail::cell_coordinate(geometry_, k, double(positions.coord[k][i]));
      c = c * static_cast<std::uint64_t>(geometry_.n_axis[k]) + static_cast<std::uint64_t>(ix);
    }
    key_[i] = static_cast<std::uint32_t>(c);
  }
  // Counting sort, stable: counts at [c + 2], exclusive scan, then placing through [c + 1] as
  // a cursor leaves cell_start_[c] = first slot of cell c and cell_start_[c + 1] = one past.
  cell_start_.assign(cells + 2, 0);
  for (std::size_t i = 0; i < n; ++i)
    ++cell_start_[key_[i] + 2];
  for (std::size_t c = 2; c < cells + 2; ++c)
    cell_start_[c] += cell_start_[c - 1];
  order_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    order_[cell_start_[key_[i] + 1]++] = static_cast<Index>(i);
  // Padding: the SIMD filters load whole vectors from any slot below n (masked lanes).
  order_.resize(n + detail::scan_padding, 0);
  for (int k = 0; k < Dim; ++k) {
    sorted_[k].resize(n + detail::scan_padding, Real(0));
    const Real* x = positions.coord[k].data();
    Real* y = sorted_[k].data();
    for (std::size_t s = 0; s < n; ++s)
      y[s] = x[order_[s]];
  }
  slot_of_.resize(n);
  for (std::size_t q = 0; q < n; ++q)
    slot_of_[order_[q]] = static_cast<Index>(q);
}

template <int Dim, std::floating_point Real>
void SortedCellsSearch<Dim, Real>::find_within(const Positions<Dim, Real>& positions, Real radius,
                                               ListKind kind, NeighbourList& out) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  bin(positions, radius);
  const auto t1 = clock::now();
  const std::size_t nm = positions.n_moving;
  const int threads = std::max(1, std::min<int>(thread_count(this->params_.threads), 255));
  if (buffers_.size() < static_cast<std::size_t>(threads))
    buffers_.resize(threads);
  row_count_.resize(nm);
  detail::CellScan<Dim, Real> scan;
  for (int k = 0; k < Dim; ++k)
    scan.xs[k] = sorted_[k].data();
  scan.order = order_.data();
  scan.key = key_.data();
  scan.slot_of = slot_of_.data();
  scan.cell_start = cell_start_.data();
  scan.geometry = &geometry_;
  scan.image = this->params_.domain.minimum_image();
  scan.radius2 = radius * radius;
  scan.half = kind == ListKind::half;
  scan.simd = this->params_.simd;
  scan.row_count = row_count_.data();
  // Threads take contiguous runs of queries (rows), so that their buffers concatenate into the
  // CSR in order.
  for (int t = 0; t < threads; ++t) {
    buffers_[t].first_query = nm * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
    buffers_[t].end_query =
        nm * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(threads);
  }
  // With one thread, the buffer is the caller's index vector itself: no copy at all.
  if (threads == 1)
    std::swap(buffers_[0].indices, out.indices);
#pragma omp parallel for num_threads(threads) schedule(static, 1) if (threads > 1)
  for (int t = 0; t < threads; ++t) {
    detail::scan_cell_queries(scan, buffers_[t]);
  }
  const auto t2 = clock::now();
  out.kind = kind;
  out.offsets.resize(nm + 1);
  out.offsets[0] = 0;
  for (std::size_t i = 0; i < nm; ++i)
    out.offsets[i + 1] = out.offsets[i] + row_count_[i];
  std::uint64_t evaluations = 0;
  for (int t = 0; t < threads; ++t)
    evaluations += buffers_[t].evaluations;
  if (threads == 1) {
    std::swap(buffers_[0].indices, out.indices);
    out.indices.resize(buffers_[0].used);  // shrinks size only; the capacity stays
    buffers_[0].indices.clear();
  } else {
    out.indices.resize(out.offsets[nm]);
#pragma omp parallel for num_threads(threads) schedule(static, 1)
    for (int t = 0; t < threads; ++t) {
      const detail::ScanBuffer& buffer = buffers_[t];
      if (buffer.used > 0) {
        std::memcpy(out.indices.data() + out.offsets[buffer.first_query], buffer.indices.data(),
                    buffer.used * sizeof(Index));
      }
    }
  }
  const auto t3 = clock::now();
  phases_.bin = std::chrono::duration<double>(t1 - t0).count();
  phases_.scan = std::chrono::duration<double>(t2 - t1).count();
  phases_.copy = std::chrono::duration<double>(t3 - t2).count();
  this->stats_.distance_evaluations += evaluations;
  this->stats_.filled_cells = 0;
  this->stats_.grid_cells = static_cast<std::size_t>(geometry_.cells);
  std::size_t bytes = (order_.capacity() + slot_of_.capacity() + key_.capacity() +
                       cell_start_.capacity() + row_count_.capacity()) *
                      4;
  for (int k = 0; k < Dim; ++k)
    bytes += sorted_[k].capacity() * sizeof(Real);
  for (const auto& b : buffers_)
    bytes += b.indices.capacity() * sizeof(Index);
  this->stats_.bytes = bytes;
}

template <int Dim, std::floating_point Real>
void SortedCellsSearch<Dim, Real>::find_neighbours(const Positions<Dim, Real>& positions,
                                                   NeighbourList& out) {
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
  const bool rebuild = state_.decide(positions, p.verlet, refresh_) != State::Decision::none;
  if (rebuild) {
    const Real rl = State::list_radius(positions, p.verlet_radius());
    const auto before = cells_.stats().distance_evaluations;
    cells_.find_within(positions, rl, ListKind::full, state_.potential());
    stats.distance_evaluations += cells_.stats().distance_evaluations - before;
    state_.mark_all_built(positions);
    ++stats.full_rebuilds;
    stats.refreshed_particles += positions.n_moving;
  }
  stats.grid_cells = cells_.stats().grid_cells;
  stats.bytes = cells_.stats().bytes + state_.bytes();
  return rebuild;
}

#define SPHNS_INST(D, R)                  \
  template class SortedCellsSearch<D, R>; \
  template class SortedVerletSearch<D, R>;
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
