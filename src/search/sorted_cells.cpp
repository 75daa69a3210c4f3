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

#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#define SPHNS_HAVE_AVX512 1
#else
#define SPHNS_HAVE_AVX512 0
#endif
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

/// Makes room for `len` unconditional writes (plus a full SIMD vector) at position w.
inline void reserve_room(std::vector<Index>& v, std::size_t w, std::size_t len) {
  const std::size_t need = w + len + 16;
  if (v.size() < need)
    v.resize(std::max(need, 2 * v.size()));
}

/// The plain branch-free reference kernel: candidates in slots [b, e) of the cell-ordered
/// arrays, query at slot s (original index i). The distance is the contract's expression:
/// ((0 + dx^2) + dy^2) + dz^2 evaluated left to right, as squared_distance() does.
template <int Dim, class Real, bool Half>
inline std::size_t filter_range_scalar(const std::array<const Real*, Dim>& xs, const Index* order,
                                       std::size_t b, std::size_t e, std::size_t s, Index i,
                                       const std::array<Real, Dim>& xi, Real radius2, Index* out) {
  std::size_t w = 0;
  for (std::size_t j = b; j < e; ++j) {
    Real d2 = 0;
    for (int k = 0; k < Dim; ++k) {
      const Real d = xi[k] - xs[k][j];
      d2 += d * d;
    }
    const Index oj = order[j];
    out[w] = oj;
    bool keep = (d2 < radius2) & (j != s);
    if constexpr (Half)
      keep &= oj > i;
    w += keep;
  }
  return w;
}

#if SPHNS_HAVE_AVX512
/// AVX-512 kernel, double: 8 candidates per step. Compress in a register and store the whole
/// vector (a compress straight to memory is microcoded and slow on some cores); the caller
/// reserved 16 spare entries.
template <int Dim, bool Half>
inline std::size_t filter_range_simd(const std::array<const double*, Dim>& xs, const Index* order,
                                     std::size_t b, std::size_t e, std::size_t s, Index i,
                                     const std::array<double, Dim>& xi, double radius2,
                                     Index* out) {
  std::size_t w = 0;
  const __m512d r2 = _mm512_set1_pd(radius2);
  __m512d vx[Dim];
  for (int k = 0; k < Dim; ++k)
    vx[k] = _mm512_set1_pd(xi[k]);
  const __m256i vi = _mm256_set1_epi32(static_cast<int>(i));
  for (std::size_t j = b; j < e; j += 8) {
    const std::size_t left = e - j;
    const __mmask8 lanes = left >= 8 ? __mmask8(0xFF) : __mmask8((1u << left) - 1u);
    __m512d d2 = _mm512_setzero_pd();
    for (int k = 0; k < Dim; ++k) {
      const __m512d d = _mm512_sub_pd(vx[k], _mm512_maskz_loadu_pd(lanes, xs[k] + j));
      d2 = _mm512_add_pd(d2, _mm512_mul_pd(d, d));
    }
    __mmask8 keep = _mm512_mask_cmp_pd_mask(lanes, d2, r2, _CMP_LT_OQ);
    if (s - j < 8)
      keep = __mmask8(keep & ~(1u << (s - j)));
    const __m256i idx = _mm256_maskz_loadu_epi32(lanes, order + j);
    if constexpr (Half)
      keep = __mmask8(keep & _mm256_cmpgt_epu32_mask(idx, vi));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + w),
                        _mm256_maskz_compress_epi32(keep, idx));
    w += static_cast<std::size_t>(std::popcount(static_cast<unsigned>(keep)));
  }
  return w;
}

/// AVX-512 kernel, float: 16 candidates per step.
template <int Dim, bool Half>
inline std::size_t filter_range_simd(const std::array<const float*, Dim>& xs, const Index* order,
                                     std::size_t b, std::size_t e, std::size_t s, Index i,
                                     const std::array<float, Dim>& xi, float radius2, Index* out) {
  std::size_t w = 0;
  const __m512 r2 = _mm512_set1_ps(radius2);
  __m512 vx[Dim];
  for (int k = 0; k < Dim; ++k)
    vx[k] = _mm512_set1_ps(xi[k]);
  const __m512i vi = _mm512_set1_epi32(static_cast<int>(i));
  for (std::size_t j = b; j < e; j += 16) {
    const std::size_t left = e - j;
    const __mmask16 lanes = left >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << left) - 1u);
    __m512 d2 = _mm512_setzero_ps();
    for (int k = 0; k < Dim; ++k) {
      const __m512 d = _mm512_sub_ps(vx[k], _mm512_maskz_loadu_ps(lanes, xs[k] + j));
      d2 = _mm512_add_ps(d2, _mm512_mul_ps(d, d));
    }
    __mmask16 keep = _mm512_mask_cmp_ps_mask(lanes, d2, r2, _CMP_LT_OQ);
    if (s - j < 16)
      keep = __mmask16(keep & ~(1u << (s - j)));
    const __m512i idx = _mm512_maskz_loadu_epi32(lanes, order + j);
    if constexpr (Half)
      keep = __mmask16(keep & _mm512_cmpgt_epu32_mask(idx, vi));
    _mm512_storeu_si512(out + w, _mm512_maskz_compress_epi32(keep, idx));
    w += static_cast<std::size_t>(std::popcount(static_cast<unsigned>(keep)));
  }
  return w;
}
#endif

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
  for (int k = 0; k < Dim; ++k) {
    sorted_[k].resize(n);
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
template <bool Simd, bool Half>
void SortedCellsSearch<Dim, Real>::scan_queries(ThreadBuffer& buffer, Real radius2,
                                                std::size_t n_moving) {
  std::array<const Real*, Dim> xs;
  for (int k = 0; k < Dim; ++k)
    xs[k] = sorted_[k].data();
  const Index* order = order_.data();
  const std::uint32_t* start = cell_start_.data();  // cell c: slots start[c] .. start[c + 1]
  const auto& g = geometry_;
  const std::int64_t m = g.reach;
  std::size_t w = 0;
  std::uint64_t evaluations = 0;
  const std::int64_t last = g.n_axis[Dim - 1];
  auto& ranges = buffer.ranges;
  std::size_t candidates = 0;
  std::uint32_t ranges_cell = std::numeric_limits<std::uint32_t>::max();
  (void)n_moving;
  // Queries in the caller's order, so that rows are written where the CSR wants them (no
  // permutation copy); simulation particles are spatially ordered, so consecutive queries
  // usually share a cell and its ranges.
  for (std::size_t i = buffer.first_query; i < buffer.end_query; ++i) {
    const std::uint32_t cell = key_[i];
    if (cell != ranges_cell) {
      // The surrounding cells as (2m+1)^(Dim-1) contiguous slot ranges, one per column along
      // the last axis.
      ranges_cell = cell;
      std::array<std::int64_t, Dim> c;
      std::uint64_t rem = cell;
      for (int k = Dim - 1; k >= 0; --k) {
        c[k] = static_cast<std::int64_t>(rem % static_cast<std::uint64_t>(g.n_axis[k]));
        rem /= static_cast<std::uint64_t>(g.n_axis[k]);
      }
      const std::int64_t z0 = std::max<std::int64_t>(c[Dim - 1] - m, 0);
      const std::int64_t z1 = std::min<std::int64_t>(c[Dim - 1] + m, last - 1);
      ranges.clear();
      candidates = 0;
      auto add = [&](std::int64_t column) {
        const std::uint32_t rb = start[column * last + z0];
        const std::uint32_t re = start[column * last + z1 + 1];
        if (rb != re) {
          ranges.emplace_back(rb, re);
          candidates += re - rb;
        }
      };
      const std::int64_t a0 = std::max<std::int64_t>(c[0] - m, 0);
      const std::int64_t a1 = std::min<std::int64_t>(c[0] + m, g.n_axis[0] - 1);
      if constexpr (Dim == 2) {
        for (std::int64_t a = a0; a <= a1; ++a)
          add(a);
      } else {
        const std::int64_t y0 = std::max<std::int64_t>(c[1] - m, 0);
        const std::int64_t y1 = std::min<std::int64_t>(c[1] + m, g.n_axis[1] - 1);
        for (std::int64_t a = a0; a <= a1; ++a)
          for (std::int64_t y = y0; y <= y1; ++y)
            add(a * g.n_axis[1] + y);
      }
    }
    const std::size_t s = slot_of_[i];
    std::array<Real, Dim> xi;
    for (int k = 0; k < Dim; ++k)
      xi[k] = xs[k][s];
    reserve_room(buffer.indices, w, candidates);
    evaluations += candidates;
    const std::size_t row_begin = w;
    Index* out = buffer.indices.data();
    const auto qi = static_cast<Index>(i);
    for (const auto& [rb, re] : ranges) {
#if SPHNS_HAVE_AVX512
      if constexpr (Simd) {
        w += filter_range_simd<Dim, Half>(xs, order, rb, re, s, qi, xi, radius2, out + w);
        continue;
      }
#endif
      w += filter_range_scalar<Dim, Real, Half>(xs, order, rb, re, s, qi, xi, radius2, out + w);
    }
    row_count_[i] = static_cast<std::uint32_t>(w - row_begin);
  }
  buffer.used = w;
  buffer.evaluations = evaluations;
}

template <int Dim, std::floating_point Real>
void SortedCellsSearch<Dim, Real>::find_within(const Positions<Dim, Real>& positions, Real radius,
                                               ListKind kind, NeighbourList& out) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  bin(positions, radius);
  const auto t1 = clock::now();
  const std::size_t n = positions.size();
  const std::size_t nm = positions.n_moving;
  const int threads = std::max(1, std::min<int>(thread_count(this->params_.threads), 255));
  if (buffers_.size() < static_cast<std::size_t>(threads))
    buffers_.resize(threads);
  row_count_.resize(nm);
  const Real radius2 = radius * radius;
  const bool simd = this->params_.simd;
  const bool half = kind == ListKind::half;
  // Threads take contiguous runs of queries (rows), so that their buffers concatenate into the
  // CSR in order.
  for (int t = 0; t < threads; ++t) {
    buffers_[t].first_query = nm * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
    buffers_[t].end_query =
        nm * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(threads);
  }
  (void)n;
  // With one thread, the buffer is the caller's index vector itself: no copy at all.
  if (threads == 1)
    std::swap(buffers_[0].indices, out.indices);
#pragma omp parallel for num_threads(threads) schedule(static, 1) if (threads > 1)
  for (int t = 0; t < threads; ++t) {
    ThreadBuffer& buffer = buffers_[t];
    if (simd) {
      half ? scan_queries<true, true>(buffer, radius2, nm)
           : scan_queries<true, false>(buffer, radius2, nm);
    } else {
      half ? scan_queries<false, true>(buffer, radius2, nm)
           : scan_queries<false, false>(buffer, radius2, nm);
    }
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
      const ThreadBuffer& buffer = buffers_[t];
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
