// The distance filters of sorted-cells and of the Verlet methods, once per SIMD target.
//
// Google Highway's foreach_target re-includes this file for every compiled target (SSSE3,
// SSE4, AVX2, AVX-512 and the portable scalar fallback on x86-64); HWY_EXPORT /
// HWY_DYNAMIC_DISPATCH pick the best target the CPU supports at run time. Contracts:
// detail/cell_scan.hpp.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "search/cell_scan.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
// foreach_target must come before highway.h.
#include <hwy/highway.h>

#include <algorithm>
#include <cstring>
#include <limits>

#include "search/huge_pages.hpp"
#include "sphns/search/detail/cell_scan.hpp"

HWY_BEFORE_NAMESPACE();
namespace sphns::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// Lanes of the widest Real vector of this target (a compile-time upper bound of Lanes(d)).
template <class Real>
constexpr std::size_t max_lanes() {
  return HWY_MAX_BYTES / sizeof(Real);
}

/// How a filter applies the minimum image to d = x_i - x_j on each axis:
/// - none: no wrap (an open box, or a range whose candidates are in the query's own image);
/// - shift: d + shift_k, shift_k in {-L, 0, +L} known for the whole range (SlotRange::image):
///   exactly MinimumImage::wrap, since fl(d + 0) = d and the range's geometry decides the wrap's
///   branch (see cell_ranges);
/// - wrap: the per-lane minimum image, both candidates computed from the unwrapped d and
///   selected, exactly as MinimumImage::wrap does.
enum class Wrap { none, shift, wrap };

template <Wrap Mode, class V>
HWY_INLINE V displacement(V xi, V xj, V length, V half, V shift) {
  const V dk = hn::Sub(xi, xj);
  if constexpr (Mode == Wrap::none) {
    (void)length, (void)half, (void)shift;
    return dk;
  } else if constexpr (Mode == Wrap::shift) {
    (void)length, (void)half;
    return hn::Add(dk, shift);
  } else {
    (void)shift;
    const V wrapped_down = hn::IfThenElse(hn::Gt(dk, half), hn::Sub(dk, length), dk);
    return hn::IfThenElse(hn::Lt(dk, hn::Neg(half)), hn::Add(dk, length), wrapped_down);
  }
}

/// Mask bits (lane l at bit l) of `keep`, limited to the first `valid` lanes.
template <class D, class M>
HWY_INLINE std::uint64_t mask_bits(D d, M keep, std::size_t valid) {
  std::uint8_t bytes[8] = {};
  hn::StoreMaskBits(d, keep, bytes);
  std::uint64_t bits = 0;
  std::memcpy(&bits, bytes, sizeof(bits));
  if (valid < 64)
    bits &= (std::uint64_t{1} << valid) - 1;
  return bits;
}

/// Broadcast query coordinates and periodic lengths, shared by both filters.
template <int Dim, class Real>
struct QueryVectors {
  using D = hn::ScalableTag<Real>;
  using V = hn::Vec<D>;
  V x[Dim], length[Dim], half[Dim];
  V shift[Dim];  ///< The current range's image shifts (Wrap::shift).
  V radius2;
  V radius;  ///< The query's own radius (a radius per point), else 0.
  HWY_INLINE QueryVectors(D d, const std::array<Real, Dim>& xi, const MinimumImage<Dim, Real>& im,
                          Real r2, Real ri = 0)
      : radius2(hn::Set(d, r2)), radius(hn::Set(d, ri)) {
    for (int k = 0; k < Dim; ++k) {
      x[k] = hn::Set(d, xi[k]);
      length[k] = hn::Set(d, im.length[k]);
      half[k] = hn::Set(d, im.half[k]);
      shift[k] = hn::Zero(d);
    }
  }
  /// Sets shift[] from a range's image code (2 bits per axis, SlotRange).
  HWY_INLINE void set_shifts(D d, std::uint32_t image, const MinimumImage<Dim, Real>& im) {
    for (int k = 0; k < Dim; ++k) {
      const std::uint32_t code = (image >> (2 * k)) & 3u;
      shift[k] = code == SlotRange::minus  ? hn::Set(d, -im.length[k])
                 : code == SlotRange::plus ? hn::Set(d, im.length[k])
                                           : hn::Zero(d);
    }
  }
};

/// The lanes' squared distances to the query, axis by axis in the contract's order; `load(k)`
/// gives the candidates' coordinates on axis k.
template <int Dim, class Real, Wrap Mode, class D, class Load>
HWY_INLINE hn::Vec<D> squared_distances(D d, const QueryVectors<Dim, Real>& q, Load&& load) {
  (void)d;
  // The contract's sum starts at 0: 0 + d0*d0 is d0*d0 exactly (a square is +0 or positive), so
  // the first add is left out.
  const auto d0 = displacement<Mode>(q.x[0], load(0), q.length[0], q.half[0], q.shift[0]);
  auto d2 = hn::Mul(d0, d0);
  for (int k = 1; k < Dim; ++k) {
    const auto dk = displacement<Mode>(q.x[k], load(k), q.length[k], q.half[k], q.shift[k]);
    d2 = hn::Add(d2, hn::Mul(dk, dk));
  }
  return d2;
}

/// How the filters get a candidate's squared cut-off: `uniform`, one radius for all; `query`, a
/// radius2 per query (the gather rule: r_ij = r_i); `pair`, r_ij * r_ij from both radii by the
/// search's RadiusRule (scatter, max, mean). With radii (query, pair) each query also scans the
/// stencil of its own widest pair radius.
enum class Cut { uniform, query, pair };

/// The lanes' r_ij * r_ij for candidates with radii rj under a rule that reads both radii
/// (Cut::pair: scatter, max, mean; gather is Cut::query): pair_radius of `rule` (positions.hpp),
/// the same operations per lane. The rule is the same for every call of a search, so the
/// switch is predicted.
template <class D>
HWY_INLINE hn::Vec<D> pair_cut(D d, RadiusRule rule, hn::Vec<D> ri, hn::Vec<D> rj) {
  hn::Vec<D> rij = rj;  // scatter
  if (rule == RadiusRule::max)
    rij = hn::Max(ri, rj);
  else if (rule == RadiusRule::mean)
    rij = hn::Mul(hn::Add(ri, rj), hn::Set(d, static_cast<hn::TFromD<D>>(0.5)));
  return hn::Mul(rij, rij);
}

/// Compress-stores the indices `idx` of the lanes kept: d2 < rc^2 among the first `valid`
/// lanes, not lane `skip` (the query itself; >= lanes: none), and for a half list idx > qi.
/// Returns how many; a whole vector may be written.
template <bool Half, class D, class DU>
HWY_INLINE std::size_t store_kept(D d, DU du, hn::Vec<D> d2, hn::Vec<D> radius2, std::size_t valid,
                                  std::size_t skip, hn::Vec<DU> idx, hn::Vec<DU> vqi,
                                  Index* HWY_RESTRICT out) {
  const std::size_t lanes = hn::Lanes(d);
  std::uint64_t bits = mask_bits(d, hn::Lt(d2, radius2), valid);
  if (skip < lanes)
    bits &= ~(std::uint64_t{1} << skip);
  if constexpr (Half)
    bits &= mask_bits(du, hn::Gt(idx, vqi), lanes);
  std::uint8_t bytes[8];
  std::memcpy(bytes, &bits, sizeof(bytes));
  // Compress in a register, then a plain store: the memory form of AVX-512's compress-store
  // (what CompressBitsStore issues) is microcoded on AMD Zen 4 and 5 and cost a third of the
  // scan there (docs/performance.md).
  hn::StoreU(hn::CompressBits(idx, bytes), du, out);
  return static_cast<std::size_t>(hwy::PopCount(bits));
}

/// SIMD filter of sorted-cells: slots [b, e) of the cell-ordered arrays against the query at
/// slot `self` (particle qi). Candidates are compressed and stored a whole vector at a time;
/// the caller reserved room for that.
template <int Dim, class Real, bool Half, Wrap Mode, Cut C>
HWY_INLINE std::size_t filter_slots(const CellScan<Dim, Real>& s, const QueryVectors<Dim, Real>& q,
                                    std::size_t b, std::size_t e, std::size_t self, Index qi,
                                    Index* HWY_RESTRICT out) {
  const hn::ScalableTag<Real> d;
  const hn::Rebind<Index, decltype(d)> du;  // the same lane count, 32-bit indices
  const std::size_t lanes = hn::Lanes(d);
  const auto vqi = hn::Set(du, qi);
  std::size_t w = 0;
  // One vector of candidates from slot j: `valid` of its lanes in the range, lane `skip` the
  // query itself (>= lanes: none).
  const auto one_vector = [&](std::size_t j, std::size_t valid, std::size_t skip) {
    const auto d2 =
        squared_distances<Dim, Real, Mode>(d, q, [&](int k) { return hn::LoadU(d, s.xs[k] + j); });
    const auto idx = hn::LoadU(du, s.order + j);
    if constexpr (C == Cut::pair) {
      const auto cut = pair_cut(d, s.rule, q.radius, hn::LoadU(d, s.radii + j));
      w += store_kept<Half>(d, du, d2, cut, valid, skip, idx, vqi, out + w);
    } else {
      w += store_kept<Half>(d, du, d2, q.radius2, valid, skip, idx, vqi, out + w);
    }
  };
  std::size_t j = b;
  if (self < b || self >= e) {
    // Whole vectors of a range without the query: no lane to mask (the common case).
    for (; j + lanes <= e; j += lanes)
      one_vector(j, lanes, lanes);
  }
  for (; j < e; j += lanes)
    one_vector(j, e - j, self - j);
  return w;
}

/// The plain reference filter, branch-free: every candidate is written and the write position
/// advances by the comparison. `radius2` is the query's cut (one radius, or gather); with a
/// pair rule the cut of each candidate is pair_radius(rule, ri, r_j) squared.
template <int Dim, class Real, bool Half, bool Periodic>
HWY_INLINE std::size_t filter_slots_plain(const CellScan<Dim, Real>& s,
                                          const std::array<Real, Dim>& xi, Real radius2, Real ri,
                                          std::size_t b, std::size_t e, std::size_t self, Index qi,
                                          Index* out) {
  const bool per_pair = s.radii != nullptr && s.rule != RadiusRule::gather;
  std::size_t w = 0;
  for (std::size_t j = b; j < e; ++j) {
    Real d2 = 0;
    for (int k = 0; k < Dim; ++k) {
      Real dk = xi[k] - s.xs[k][j];
      if constexpr (Periodic)
        dk = s.image.wrap(k, dk);
      d2 += dk * dk;
    }
    const Index oj = s.order[j];
    out[w] = oj;
    Real cut = radius2;
    if (per_pair) {
      const Real rij = pair_radius(s.rule, ri, s.radii[j]);
      cut = rij * rij;
    }
    bool keep = (d2 < cut) & (j != self);
    if constexpr (Half)
      keep &= oj > qi;
    w += keep;
  }
  return w;
}

/// Appends the slot ranges of one column of cells along the last axis, with their image code.
struct ColumnRanges {
  const std::uint32_t* start;
  std::int64_t last;  // cells on the last axis
  std::vector<SlotRange>* ranges;
  std::size_t candidates = 0;
  HWY_INLINE void add(std::int64_t column, std::int64_t z0, std::int64_t z1, std::uint32_t image) {
    const std::uint32_t rb = start[column * last + z0];
    const std::uint32_t re = start[column * last + z1 + 1];
    if (rb != re) {
      ranges->push_back({rb, re, image});
      candidates += re - rb;
    }
  }
};

/// The cells visited on axis k around cell coordinate c: [lo, hi] unwrapped (on a periodic
/// axis lo < 0 or hi >= n stand for cells across the seam), and whether the image of a cell is
/// known from its unwrapped coordinate. It is when the axis has n >= 2m + 3 cells: a candidate
/// in an unwrapped cell is then less than (m + 1) L / n <= L/2 - L / (2 (2m + 3)) away on that
/// axis, one across the seam more than L/2 + L / (2 (2m + 3)); the margins dwarf any rounding,
/// so the contract's wrap takes the branch the cell says. Particles are binned by
/// cell_coordinate, which clamps, so a cell holds only particles inside it (up to rounding).
template <int Dim>
struct AxisWindow {
  std::int64_t lo, hi;
  bool known_image;
};

/// Per axis, the unwrapped cells [lo, hi] that hold every candidate within the span t (cell
/// units, stencil_span) of a query at xi: floor(u - t) to floor(u + t), u its cell coordinate,
/// widened to the query's own (clamped) cell. Narrower than cell +- m when the cells are small
/// against the radius: a query near a face skips the cells on the far side.
template <int Dim>
struct QueryWindow {
  std::array<std::int64_t, Dim> lo, hi;
};
template <int Dim, class Real>
HWY_INLINE QueryWindow<Dim> query_window(const GridGeometry<Dim>& g,
                                         const std::array<Real, Dim>& xi,
                                         const std::array<std::int64_t, Dim>& cell, double t) {
  QueryWindow<Dim> w;
  for (int k = 0; k < Dim; ++k) {
    const double u = (double(xi[k]) - g.lower[k]) * g.axis_inv_side[k];
    w.lo[k] = std::min(cell[k], static_cast<std::int64_t>(std::floor(u - t)));
    w.hi[k] = std::max(cell[k], static_cast<std::int64_t>(std::floor(u + t)));
  }
  return w;
}
template <int Dim>
HWY_INLINE AxisWindow<Dim> axis_window(const GridGeometry<Dim>& g, int k, std::int64_t c,
                                       std::int64_t m, const QueryWindow<Dim>* tight) {
  const std::int64_t n = g.n_axis[k];
  const std::int64_t lo = tight != nullptr ? std::max(c - m, tight->lo[k]) : c - m;
  const std::int64_t hi = tight != nullptr ? std::min(c + m, tight->hi[k]) : c + m;
  if (!g.periodic[k])
    return {std::max<std::int64_t>(lo, 0), std::min<std::int64_t>(hi, n - 1), true};
  if (2 * m + 1 >= n)
    return {0, n - 1, false};  // the whole axis, each cell once
  return {lo, hi, n >= 2 * m + 3};
}

/// The image code (SlotRange) of unwrapped cell coordinate a on axis k of window w.
template <int Dim>
HWY_INLINE std::uint32_t image_code(const GridGeometry<Dim>& g, int k, const AxisWindow<Dim>& w,
                                    std::int64_t a) {
  if (!g.periodic[k])
    return SlotRange::same;
  if (!w.known_image)
    return SlotRange::wrap << (2 * k);
  // d = x_i - x_j: a candidate beyond the top seam (a >= n) sits near the bottom, d ~ +L.
  const std::uint32_t code =
      a >= g.n_axis[k] ? SlotRange::minus : (a < 0 ? SlotRange::plus : SlotRange::same);
  return code << (2 * k);
}

/// The column ranges of the cells around `cell` along the last axis, split at the seam.
template <int Dim>
HWY_INLINE void add_column(const GridGeometry<Dim>& g, ColumnRanges& cols, std::int64_t column,
                           const AxisWindow<Dim>& w, std::uint32_t image) {
  constexpr int k = Dim - 1;
  const std::int64_t n = g.n_axis[k];
  if (w.lo < 0)
    cols.add(column, w.lo + n, n - 1, image | image_code(g, k, w, -1));
  cols.add(column, std::max<std::int64_t>(w.lo, 0), std::min(w.hi, n - 1),
           image | image_code(g, k, w, 0));
  if (w.hi >= n)
    cols.add(column, 0, w.hi - n, image | image_code(g, k, w, n));
}

/// The coordinates of cell `cell` (last axis fastest).
template <int Dim>
HWY_INLINE std::array<std::int64_t, Dim> cell_coordinates(const GridGeometry<Dim>& g,
                                                          std::uint32_t cell) {
  std::array<std::int64_t, Dim> c;
  std::uint64_t rem = cell;
  for (int k = Dim - 1; k >= 0; --k) {
    c[k] = static_cast<std::int64_t>(rem % static_cast<std::uint64_t>(g.n_axis[k]));
    rem /= static_cast<std::uint64_t>(g.n_axis[k]);
  }
  return c;
}

/// The (2m+1)^(Dim-1) column ranges of the cells around cell c (more where a column crosses the
/// seam of a periodic last axis), each with the image code of its candidates; m <= reach. With
/// `tight`, each axis is cut to the query's window.
template <int Dim>
HWY_INLINE std::size_t cell_ranges(const GridGeometry<Dim>& g, const std::uint32_t* start,
                                   const std::array<std::int64_t, Dim>& c, std::int64_t m,
                                   std::vector<SlotRange>& ranges,
                                   const QueryWindow<Dim>* tight = nullptr) {
  ranges.clear();
  ColumnRanges cols{start, g.n_axis[Dim - 1], &ranges};
  const auto wz = axis_window(g, Dim - 1, c[Dim - 1], m, tight);
  const auto wx = axis_window(g, 0, c[0], m, tight);
  const auto wrapped = [](std::int64_t a, std::int64_t n) { return (a % n + n) % n; };
  for (std::int64_t a = wx.lo; a <= wx.hi; ++a) {
    const std::int64_t ax = wrapped(a, g.n_axis[0]);
    const std::uint32_t image_x = image_code(g, 0, wx, a);
    if constexpr (Dim == 2) {
      add_column(g, cols, ax, wz, image_x);
    } else {
      const auto wy = axis_window(g, 1, c[1], m, tight);
      for (std::int64_t y = wy.lo; y <= wy.hi; ++y) {
        add_column(g, cols, ax * g.n_axis[1] + wrapped(y, g.n_axis[1]), wz,
                   image_x | image_code(g, 1, wy, y));
      }
    }
  }
  return cols.candidates;
}

/// Makes room for `len` unconditional writes (plus a full vector) at position w. The buffer
/// arrives with the size of the previous search's list (about this one's): it grows by a
/// sixteenth at a time within its capacity, and doubles the capacity only when that is full.
/// (Growing to twice the size reallocated at every Verlet rebuild, the size being the exact
/// count of the last list: fresh pages, a copy and a zero fill, 60% of sorted-verlet's
/// rebuild in the dam break at t = 1 s.)
HWY_INLINE void reserve_room(std::vector<Index>& v, std::size_t w, std::size_t len) {
  const std::size_t need = w + len + scan_padding;
  if (v.size() >= need)
    return;
  const std::size_t grown = std::max(need, v.size() + v.size() / 16 + 1024);
  resize_advised(v, grown, std::max(grown, 2 * v.capacity()));
}

/// The SIMD filter of one range, in the mode its image code asks for.
template <int Dim, class Real, bool Half, Cut C>
HWY_INLINE std::size_t filter_range(const CellScan<Dim, Real>& s, QueryVectors<Dim, Real>& q,
                                    const SlotRange& r, std::size_t slot, Index qi, Index* out) {
  if (r.image == SlotRange::same)
    return filter_slots<Dim, Real, Half, Wrap::none, C>(s, q, r.begin, r.end, slot, qi, out);
  if (SlotRange::has_wrap(r.image))
    return filter_slots<Dim, Real, Half, Wrap::wrap, C>(s, q, r.begin, r.end, slot, qi, out);
  q.set_shifts(hn::ScalableTag<Real>(), r.image, s.image);
  return filter_slots<Dim, Real, Half, Wrap::shift, C>(s, q, r.begin, r.end, slot, qi, out);
}

/// f.template operator()<Half, Periodic>() for the run-time flags.
template <class F>
HWY_INLINE decltype(auto) with_half_and_periodic(bool half, bool periodic, F&& f) {
  if (half)
    return periodic ? f.template operator()<true, true>() : f.template operator()<true, false>();
  return periodic ? f.template operator()<false, true>() : f.template operator()<false, false>();
}

/// The query's cut (radius2, or r_i^2 for gather), its radius, its stencil half-width and (a
/// radius per point) the span of its widest pair radius in cell units (stencil_span; 0: none).
template <int Dim, class Real>
struct QueryCut {
  Real radius2, radius;
  int reach;
  double span;
};
template <int Dim, class Real, Cut C>
HWY_INLINE QueryCut<Dim, Real> query_cut(const CellScan<Dim, Real>& s, std::size_t slot) {
  if constexpr (C == Cut::uniform)
    return {s.radius2, Real(0), s.geometry->reach, 0.0};
  const Real ri = s.radii[slot];
  // Every pair radius of this query is at most pair_radius(rule, ri, largest): IEEE rounding is
  // monotonic in each argument of max, + and * 0.5.
  const double widest = double(pair_radius(s.rule, ri, s.largest_radius));
  return {ri * ri, ri, stencil_reach(*s.geometry, widest), stencil_span(*s.geometry, widest)};
}

template <int Dim, class Real, bool Simd, bool Half, bool Periodic, Cut C>
void scan_queries(const CellScan<Dim, Real>& s, ScanBuffer& buffer) {
  const hn::ScalableTag<Real> d;
  std::size_t w = 0;
  std::uint64_t evaluations = 0;
  buffer.by_reach.resize(static_cast<std::size_t>(s.geometry->reach) + 1);
  for (CellRanges& c : buffer.by_reach)
    c.cell = std::numeric_limits<std::uint32_t>::max();
  // Visits in cell order: consecutive queries usually share a cell and its ranges.
  for (std::size_t p = buffer.first_query; p < buffer.end_query; ++p) {
    const std::size_t slot = s.visit_slots != nullptr ? s.visit_slots[p] : p;
    const std::uint32_t cell = s.slot_key[slot];
    const std::size_t i = s.order[slot];
    const QueryCut<Dim, Real> cut = query_cut<Dim, Real, C>(s, slot);
    CellRanges& stencil = buffer.by_reach[static_cast<std::size_t>(cut.reach)];
    std::array<Real, Dim> xi;
    for (int k = 0; k < Dim; ++k)
      xi[k] = s.xs[k][slot];
    if (C != Cut::uniform && cut.reach > 1 && double(cut.reach) - cut.span > 0.25) {
      // Radii: the stencil of this query's widest pair radius, cut to its own window: with the
      // span a good way below the half-width, a query near a face skips the cells on the far
      // side (gather: 1.23 against 1.61 times the uniform time per pair, docs/performance.md). A
      // span just below it (scatter and max: the largest radius for every query) keeps the cell's
      // stencil.
      const auto c = cell_coordinates(*s.geometry, cell);
      const QueryWindow<Dim> tight = query_window<Dim, Real>(*s.geometry, xi, c, cut.span);
      stencil.cell = std::numeric_limits<std::uint32_t>::max();
      stencil.candidates =
          cell_ranges<Dim>(*s.geometry, s.cell_start, c, cut.reach, stencil.ranges, &tight);
    } else if (cell != stencil.cell) {
      stencil.cell = cell;
      stencil.candidates =
          cell_ranges<Dim>(*s.geometry, s.cell_start, cell_coordinates(*s.geometry, cell),
                           cut.reach, stencil.ranges);
    }
    reserve_room(buffer.indices, w, stencil.candidates);
    evaluations += stencil.candidates;
    const std::size_t row_begin = w;
    Index* out = buffer.indices.data();
    const auto qi = static_cast<Index>(i);
    if constexpr (Simd) {
      QueryVectors<Dim, Real> q(d, xi, s.image, cut.radius2, cut.radius);
      for (const SlotRange& r : stencil.ranges)
        w += filter_range<Dim, Real, Half, C>(s, q, r, slot, qi, out + w);
    } else {
      // The reference applies the per-lane minimum image to every candidate of every range.
      for (const SlotRange& r : stencil.ranges)
        w += filter_slots_plain<Dim, Real, Half, Periodic>(s, xi, cut.radius2, cut.radius, r.begin,
                                                           r.end, slot, qi, out + w);
    }
    s.row_count[p] = static_cast<std::uint32_t>(w - row_begin);
  }
  buffer.used = w;
  buffer.evaluations = evaluations;
}

template <int Dim, class Real>
void scan_any(const CellScan<Dim, Real>& s, ScanBuffer& buffer) {
  const bool periodic = s.image.any;
  if (s.simd) {
    // The SIMD path takes each range's image from its SlotRange: Periodic only selects the
    // plain reference's per-candidate wrap, so one SIMD instantiation serves both boxes.
    const auto simd_scan = [&]<Cut C>() {
      s.half ? scan_queries<Dim, Real, true, true, false, C>(s, buffer)
             : scan_queries<Dim, Real, true, false, false, C>(s, buffer);
    };
    if (s.radii == nullptr)
      simd_scan.template operator()<Cut::uniform>();
    else if (s.rule == RadiusRule::gather)
      simd_scan.template operator()<Cut::query>();
    else
      simd_scan.template operator()<Cut::pair>();
  } else {
    // The plain filter takes each candidate's cut from the rule itself (filter_slots_plain).
    with_half_and_periodic(s.half, periodic, [&]<bool Half, bool Periodic>() {
      if (s.radii == nullptr)
        scan_queries<Dim, Real, false, Half, Periodic, Cut::uniform>(s, buffer);
      else
        scan_queries<Dim, Real, false, Half, Periodic, Cut::query>(s, buffer);
    });
  }
}

// HWY_EXPORT takes plain functions: one per dimension and precision.
void ScanCells2f(const CellScan<2, float>& s, ScanBuffer& b) {
  scan_any(s, b);
}
void ScanCells2d(const CellScan<2, double>& s, ScanBuffer& b) {
  scan_any(s, b);
}
void ScanCells3f(const CellScan<3, float>& s, ScanBuffer& b) {
  scan_any(s, b);
}
void ScanCells3d(const CellScan<3, double>& s, ScanBuffer& b) {
  scan_any(s, b);
}

/// An entry's particle is the entry itself (caller-numbered lists).
struct SameIndex {
  [[nodiscard]] HWY_INLINE Index operator()(Index j) const { return j; }
};
/// An entry's particle is order[entry] (lists numbered by slots).
struct SlotParticle {
  const Index* order;
  [[nodiscard]] HWY_INLINE Index operator()(Index s) const { return order[s]; }
};

/// The cut of one Verlet row (query i): `radius2` (one radius; r_i^2 under gather), and for
/// Cut::pair the radii (numbered as the row's entries) and r_i for pair_radius(rule, r_i, r_j).
template <class Real>
struct RowCut {
  Real radius2;
  const Real* radii;
  RadiusRule rule;
  Real ri;
};
/// The cut of row i for `radius2` and the radii (nullptr: one radius) numbered like i.
template <class Real>
HWY_INLINE RowCut<Real> row_cut(Real radius2, const Real* radii, RadiusRule rule, std::size_t i) {
  if (radii == nullptr)
    return {radius2, nullptr, rule, Real(0)};
  const Real ri = radii[i];
  return {rule == RadiusRule::gather ? ri * ri : radius2, radii, rule, ri};
}

/// The Verlet exact filter of one potential-list row: the entries src[0, len), whose
/// coordinates are x[k][entry * stride], against particle qi at xi, branch-free; a kept entry is
/// written as its particle, particle(entry). A plain loop, compiled for every target (a SIMD form
/// with gathers measured slower on AVX-512 and AVX2: docs/performance.md). The cut is cut.radius2
/// (Cut::uniform) or, Cut::pair, pair_radius(cut.rule, cut.ri, cut.radii[entry]) squared.
template <int Dim, class Real, bool Half, bool Periodic, Cut C, class Particle>
HWY_INLINE std::size_t filter_row(const std::array<const Real*, Dim>& x, std::size_t stride,
                                  const std::array<Real, Dim>& xi,
                                  const MinimumImage<Dim, Real>& image, const RowCut<Real>& cut,
                                  const Index* src, std::size_t len, Index qi, Index* out,
                                  Particle particle) {
  std::size_t w = 0;
  for (std::size_t e = 0; e < len; ++e) {
    const Index entry = src[e];
    Real d2 = 0;
    for (int k = 0; k < Dim; ++k) {
      Real dk = xi[k] - x[k][entry * stride];  // the operations of squared_distance, in its order
      if constexpr (Periodic)
        dk = image.wrap(k, dk);
      d2 += dk * dk;
    }
    const Index j = particle(entry);
    out[w] = j;
    Real r2 = cut.radius2;
    if constexpr (C == Cut::pair) {
      const Real rij = pair_radius(cut.rule, cut.ri, cut.radii[entry]);
      r2 = rij * rij;
    }
    bool keep = d2 < r2;
    if constexpr (Half)
      keep &= j > qi;  // rows are not sorted: j <= i is part of the mask, not a skipped prefix
    w += keep;
  }
  return w;
}

/// f.template operator()<Half, Periodic, C>() for the run-time flags and the cut of `radii` and
/// `rule` (Cut::uniform for one radius or gather).
template <class Real, class F>
HWY_INLINE decltype(auto) with_half_periodic_cut(bool half, bool periodic, const Real* radii,
                                                 RadiusRule rule, F&& f) {
  const bool pair = radii != nullptr && rule != RadiusRule::gather;
  return with_half_and_periodic(half, periodic, [&]<bool Half, bool Periodic>() {
    return pair ? f.template operator()<Half, Periodic, Cut::pair>()
                : f.template operator()<Half, Periodic, Cut::uniform>();
  });
}

template <int Dim, class Real, bool Half, bool Periodic, Cut C>
HWY_INLINE std::uint64_t filter_lists(const VerletFilter<Dim, Real>& f, std::size_t stride) {
  const NeighbourList& potential = *f.potential;
  NeighbourList& out = *f.out;
  const std::size_t rows = potential.size();
  out.offsets.resize(rows + 1);
  out.indices.resize(potential.pair_count() + scan_padding);  // room for whole-vector stores
  const Index* src = potential.indices.data();
  const std::size_t* src_offsets = potential.offsets.data();
  Index* dst = out.indices.data();
  std::size_t written = 0;
  out.offsets[0] = 0;
  for (std::size_t i = 0; i < rows; ++i) {
    std::array<Real, Dim> xi;
    for (int k = 0; k < Dim; ++k)
      xi[k] = f.x[k][i * stride];
    const std::size_t b = src_offsets[i], len = src_offsets[i + 1] - b;
    const auto qi = static_cast<Index>(i);
    written += filter_row<Dim, Real, Half, Periodic, C>(
        f.x, stride, xi, f.image, row_cut(f.radius2, f.radii, f.rule, i), src + b, len, qi,
        dst + written, SameIndex{});
    out.offsets[i + 1] = written;
  }
  out.indices.resize(written);  // shrinks the size only; the capacity stays
  return src_offsets[rows] - src_offsets[0];
}

template <int Dim, class Real>
std::uint64_t filter_any(const VerletFilter<Dim, Real>& f) {
  return with_half_periodic_cut(
      f.half, f.image.any, f.radii, f.rule, [&]<bool Half, bool Periodic, Cut C>() {
        // Literal strides for plain arrays (1) and interleaved ones (Dim), so that their
        // loops index without a multiply; any other stride is a run-time one.
        constexpr auto interleaved = std::size_t{Dim};
        if (f.stride == 1)
          return filter_lists<Dim, Real, Half, Periodic, C>(f, 1);
        if (f.stride == interleaved)
          return filter_lists<Dim, Real, Half, Periodic, C>(f, interleaved);
        return filter_lists<Dim, Real, Half, Periodic, C>(f, f.stride);
      });
}

std::uint64_t FilterLists2f(const VerletFilter<2, float>& f) {
  return filter_any(f);
}
std::uint64_t FilterLists2d(const VerletFilter<2, double>& f) {
  return filter_any(f);
}
std::uint64_t FilterLists3f(const VerletFilter<3, float>& f) {
  return filter_any(f);
}
std::uint64_t FilterLists3d(const VerletFilter<3, double>& f) {
  return filter_any(f);
}

template <int Dim, class Real, bool Half, bool Periodic, Cut C>
void filter_slots_of_runs(const SlotFilter<Dim, Real>& f, ScanBuffer& buffer) {
  std::size_t w = 0;
  std::uint64_t evaluations = 0;
  for (std::size_t p = buffer.first_query; p < buffer.end_query; ++p) {
    const std::size_t si = f.visit_slots != nullptr ? f.visit_slots[p] : p;
    std::array<Real, Dim> xi;
    for (int k = 0; k < Dim; ++k)
      xi[k] = f.xs[k][si];
    const std::size_t b = f.offsets[p], len = f.offsets[p + 1] - b;
    reserve_room(buffer.indices, w, len);
    const std::size_t kept = filter_row<Dim, Real, Half, Periodic, C>(
        f.xs, 1, xi, f.image, row_cut(f.radius2, f.radii, f.rule, si), f.slots + b, len,
        f.order[si], buffer.indices.data() + w, SlotParticle{f.order});
    f.row_count[p] = static_cast<std::uint32_t>(kept);
    w += kept;
    evaluations += len;
  }
  buffer.used = w;
  buffer.evaluations = evaluations;
}

template <int Dim, class Real>
void filter_slots_any(const SlotFilter<Dim, Real>& f, ScanBuffer& b) {
  with_half_periodic_cut(f.half, f.image.any, f.radii, f.rule,
                         [&]<bool Half, bool Periodic, Cut C>() {
                           filter_slots_of_runs<Dim, Real, Half, Periodic, C>(f, b);
                         });
}

void FilterSlots2f(const SlotFilter<2, float>& f, ScanBuffer& b) {
  filter_slots_any(f, b);
}
void FilterSlots2d(const SlotFilter<2, double>& f, ScanBuffer& b) {
  filter_slots_any(f, b);
}
void FilterSlots3f(const SlotFilter<3, float>& f, ScanBuffer& b) {
  filter_slots_any(f, b);
}
void FilterSlots3d(const SlotFilter<3, double>& f, ScanBuffer& b) {
  filter_slots_any(f, b);
}

const char* TargetName() {
  return hwy::TargetName(HWY_TARGET);
}

}  // namespace sphns::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sphns::detail {

HWY_EXPORT(ScanCells2f);
HWY_EXPORT(ScanCells2d);
HWY_EXPORT(ScanCells3f);
HWY_EXPORT(ScanCells3d);
HWY_EXPORT(FilterLists2f);
HWY_EXPORT(FilterLists2d);
HWY_EXPORT(FilterLists3f);
HWY_EXPORT(FilterLists3d);
HWY_EXPORT(FilterSlots2f);
HWY_EXPORT(FilterSlots2d);
HWY_EXPORT(FilterSlots3f);
HWY_EXPORT(FilterSlots3d);
HWY_EXPORT(TargetName);

namespace {
template <int Dim, class Real>
VerletFilter<Dim, Real> verlet_filter(const NeighbourList& potential,
                                      const Positions<Dim, Real>& positions, Real radius2,
                                      ListKind kind, const MinimumImage<Dim, Real>& image,
                                      NeighbourList& out, RadiusRule rule,
                                      std::array<std::vector<Real>, std::size_t{Dim}>& copy) {
  VerletFilter<Dim, Real> f;
  for (int k = 0; k < Dim; ++k)
    f.x[k] = positions.coord[k].first();
  f.stride = positions.coord[0].stride();
  bool one_stride = true;
  for (int k = 1; k < Dim; ++k)
    one_stride &= positions.coord[k].stride() == f.stride;
  if (!one_stride) {
    // Axes of different strides (a plain x beside an interleaved y and z, say): read from a
    // contiguous copy, so that the filter's loop keeps one multiply per entry.
    for (int k = 0; k < Dim; ++k) {
      copy[k].assign(positions.coord[k].begin(), positions.coord[k].end());
      f.x[k] = copy[k].data();
    }
    f.stride = 1;
  }
  f.potential = &potential;
  f.out = &out;
  f.image = image;
  f.radius2 = radius2;
  f.radii = positions.radii.empty() ? nullptr : positions.radii.data();
  f.rule = rule;
  f.half = kind == ListKind::half;
  out.kind = kind;
  return f;
}
}  // namespace

#define SPHNS_FILTER(D, R, NAME)                                                                  \
  template <>                                                                                     \
  std::uint64_t filter_potential_lists<D, R>(                                                     \
      const NeighbourList& potential, const Positions<D, R>& positions, R radius2, ListKind kind, \
      const MinimumImage<D, R>& image, NeighbourList& out, RadiusRule rule) {                     \
    std::array<std::vector<R>, D> copy;                                                           \
    return HWY_DYNAMIC_DISPATCH(NAME)(                                                            \
        verlet_filter(potential, positions, radius2, kind, image, out, rule, copy));              \
  }
SPHNS_FILTER(2, float, FilterLists2f)
SPHNS_FILTER(2, double, FilterLists2d)
SPHNS_FILTER(3, float, FilterLists3f)
SPHNS_FILTER(3, double, FilterLists3d)
#undef SPHNS_FILTER

#define SPHNS_SCAN(D, R, NAME)                                           \
  template <>                                                            \
  void scan_cell_queries<D, R>(const CellScan<D, R>& s, ScanBuffer& b) { \
    HWY_DYNAMIC_DISPATCH(NAME)(s, b);                                    \
  }
SPHNS_SCAN(2, float, ScanCells2f)
SPHNS_SCAN(2, double, ScanCells2d)
SPHNS_SCAN(3, float, ScanCells3f)
SPHNS_SCAN(3, double, ScanCells3d)
#undef SPHNS_SCAN

#define SPHNS_SLOT_FILTER(D, R, NAME)                                      \
  template <>                                                              \
  void filter_slot_lists<D, R>(const SlotFilter<D, R>& f, ScanBuffer& b) { \
    HWY_DYNAMIC_DISPATCH(NAME)(f, b);                                      \
  }
SPHNS_SLOT_FILTER(2, float, FilterSlots2f)
SPHNS_SLOT_FILTER(2, double, FilterSlots2d)
SPHNS_SLOT_FILTER(3, float, FilterSlots3f)
SPHNS_SLOT_FILTER(3, double, FilterSlots3d)
#undef SPHNS_SLOT_FILTER

/// The name of the target the dispatcher picks now.
const char* dispatched_target_name() {
  return HWY_DYNAMIC_DISPATCH(TargetName)();
}

}  // namespace sphns::detail
#endif  // HWY_ONCE
