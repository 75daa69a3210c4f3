// The SIMD pair loop of the paper's scheme, once per SIMD target (contract:
// src/sph/pair_loop_simd.hpp; the reference: Solver::pair_loop<false> in src/sph/pair_loop.cpp).
//
// Google Highway's foreach_target re-includes this file for every compiled target, as
// src/search/cell_scan.cpp does; HWY_DYNAMIC_DISPATCH picks the best one the CPU runs, and
// force_simd_target (sphns/search/simd.hpp) picks one for the tests. The pair terms are those of
// src/sph/pair_terms-inl.hpp, which the reference calls too, here on LaneMath (a lane per particle
// i); this file holds the loop structure: the lanes' layout, loads, masks and sums (the tests
// compare the two loops bit for bit on every target).

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sph/pair_loop_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
// foreach_target must come before highway.h.
#include <hwy/highway.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "sph/pair_loop_simd.hpp"
#include "sph/pair_terms-inl.hpp"

// Whether this target has the fixed-width shuffles that the records' transposes use
// (reads_records): not HWY_SCALAR, nor the scalable vectors. Redefined for every target.
#undef SPHNS_RECORD_SHUFFLES
#if HWY_HAVE_SCALABLE || HWY_TARGET == HWY_SCALAR
#define SPHNS_RECORD_SHUFFLES 0
#else
#define SPHNS_RECORD_SHUFFLES 1
#endif

HWY_BEFORE_NAMESPACE();
namespace sphns::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// Lanes [0, count) from p, the others 0; nothing past p + count is read.
template <class D>
HWY_INLINE hn::Vec<D> load_lanes(D d, const hn::TFromD<D>* HWY_RESTRICT p, std::size_t count) {
  if (count == hn::Lanes(d))
    return hn::LoadU(d, p);
  HWY_ALIGN hn::TFromD<D> buffer[hn::MaxLanes(D())] = {};
  std::copy(p, p + count, buffer);
  return hn::Load(d, buffer);
}

/// Stores lanes [0, count) of v to p; nothing past p + count is written.
template <class D>
HWY_INLINE void store_lanes(D d, hn::Vec<D> v, hn::TFromD<D>* HWY_RESTRICT p, std::size_t count) {
  if (count == hn::Lanes(d)) {
    hn::StoreU(v, d, p);
    return;
  }
  HWY_ALIGN hn::TFromD<D> buffer[hn::MaxLanes(D())];
  hn::Store(v, d, buffer);
  std::copy(buffer, buffer + count, p);
}

/// int32 values of the layout as the signed integers of Real's lane width.
template <class D>
HWY_INLINE hn::Vec<hn::RebindToSigned<D>> load_indices(D d, const std::int32_t* HWY_RESTRICT p) {
  const hn::RebindToSigned<D> di;
  if constexpr (sizeof(hn::TFromD<D>) == 8) {
    const hn::Rebind<std::int32_t, D> di32;
    return hn::PromoteTo(di, hn::LoadU(di32, p));
  } else {
    (void)d;
    return hn::LoadU(di, p);
  }
}

/// The pair terms' math (pair_terms-inl.hpp) on the lanes of D.
template <class D>
struct LaneMath {
  using V = hn::Vec<D>;
  using Mask = hn::Mask<D>;
  D d;
  [[nodiscard]] HWY_INLINE V set(hn::TFromD<D> x) const { return hn::Set(d, x); }
  [[nodiscard]] HWY_INLINE V zero() const { return hn::Zero(d); }
  [[nodiscard]] static HWY_INLINE V add(V a, V b) { return hn::Add(a, b); }
  [[nodiscard]] static HWY_INLINE V sub(V a, V b) { return hn::Sub(a, b); }
  [[nodiscard]] static HWY_INLINE V mul(V a, V b) { return hn::Mul(a, b); }
  [[nodiscard]] static HWY_INLINE V div(V a, V b) { return hn::Div(a, b); }
  [[nodiscard]] static HWY_INLINE V sqrt(V a) { return hn::Sqrt(a); }
  [[nodiscard]] static HWY_INLINE V abs(V a) { return hn::Abs(a); }
  [[nodiscard]] static HWY_INLINE Mask lt(V a, V b) { return hn::Lt(a, b); }
  [[nodiscard]] static HWY_INLINE Mask ge(V a, V b) { return hn::Ge(a, b); }
  [[nodiscard]] static HWY_INLINE Mask both(Mask a, Mask b) { return hn::And(a, b); }
  [[nodiscard]] static HWY_INLINE V select(Mask c, V a, V b) { return hn::IfThenElse(c, a, b); }
  [[nodiscard]] static HWY_INLINE V select_zero(Mask c, V a) { return hn::IfThenElseZero(c, a); }
  [[nodiscard]] static HWY_INLINE V zero_where(Mask c, V a) { return hn::IfThenZeroElse(c, a); }
};

/// The run's kernel on the lanes (kernel_formulas.inc, as CubicSplineKernel::evaluate and
/// WendlandC2Kernel::evaluate compute it): a uniform branch per evaluation (every lane takes the
/// same one) instead of the loops compiled once per kernel. With the options' loop the file had
/// become the longest compile of the build (392 s in CI's sanitizer pass); this cut it from 43.5
/// to 25.1 s alone in the Release build.
template <int Dim, class D>
struct KernelLanes {
  using Real = hn::TFromD<D>;
  using V = hn::Vec<D>;
  LaneMath<D> math;
  bool cubic;
  CubicSplineConstants<V> cubic_spline;
  WendlandC2Constants<V> wendland;
  KernelLanes(D d, KernelKind kind, Real h)
      : math{d},
        cubic(kind == KernelKind::cubic_spline),
        cubic_spline(
            cubic_spline_constants(math, h, CubicSplineKernel<Dim, Real>::normalisation(h))),
        wendland(wendland_c2_constants(math, h, WendlandC2Kernel<Dim, Real>::normalisation(h))) {}
  HWY_INLINE void evaluate(V r, V& w, V& f) const {
    if (cubic) {
      cubic_spline_evaluate(math, cubic_spline, r, w, f);
    } else {
      wendland_c2_evaluate(math, wendland, r, w, f);
    }
  }
};

/// The pair loop's constants as vectors: the terms' (pair_terms-inl.hpp) and the loop's own.
template <class D>
struct Constants {
  using V = hn::Vec<D>;
  LaneMath<D> math;
  TermConstants<LaneMath<D>> t;
  V r0, r0_2, support2, d_rep;
  template <int Dim>
  Constants(D d, const PairLoopData<Dim, hn::TFromD<D>>& a)
      : math{d},
        t(math, a.h, a.m, a.eta2, a.neg_alpha_half, a.options.m_four_nu),
        r0(hn::Set(d, a.r0)),
        r0_2(hn::Set(d, a.r0_2)),
        support2(hn::Set(d, a.support2)),
        d_rep(hn::Set(d, a.d_rep)) {}
};

/// acc + x in the lanes of `active`, acc in the others (a select, never an added zero).
template <class V, class M>
HWY_INLINE V add_where(M active, V acc, V x) {
  return hn::IfThenElse(active, hn::Add(acc, x), acc);
}

/// One block's particles i (a lane each) and their running sums (the last three: options).
template <int Dim, class D>
struct LaneState {
  using V = hn::Vec<D>;
  V x[Dim], v[Dim], acc[Dim], xs[Dim];
  V rho, p_rho2, sound, drho, max_mu;
  V diffusion_sum, grad_c[Dim], div_r;
};

/// The options' constants as vectors (Extended loops only).
template <int Dim, class D>
struct OptionConstants {
  using V = hn::Vec<D>;
  V period[Dim], half_period[Dim], neg_half_period[Dim];
  OptionConstants(D d, const PairLoopOptions<Dim, hn::TFromD<D>>& o) {
    for (int k = 0; k < Dim; ++k) {
      period[k] = hn::Set(d, o.period[k]);
      half_period[k] = hn::Set(d, o.half_period[k]);
      neg_half_period[k] = hn::Set(d, -o.half_period[k]);
    }
  }
};

/// A fluid neighbour's fields in the lanes (the order of PairLoopData::record).
template <int Dim, class D>
struct NeighbourFields {
  using V = hn::Vec<D>;
  V x[Dim], v[Dim], rho, sound, p_rho2;
};

/// Whether the lanes read the neighbours' records (PairLoopData::record) instead of gathering
/// each field: double lanes of a fixed count 2, 4 or 8, float lanes of 4, 8 or 16
/// (record_chunk's cases). HWY_SCALAR has no shuffles (its gathers are plain loads).
template <class D>
constexpr bool reads_records() {
#if !SPHNS_RECORD_SHUFFLES
  return false;
#else
  constexpr std::size_t n = hn::MaxLanes(D());
  if constexpr (sizeof(hn::TFromD<D>) == 8)
    return n == 2 || n == 4 || n == 8;
  return n == 4 || n == 8 || n == 16;
#endif
}

#if SPHNS_RECORD_SHUFFLES

/// Fields [c, c + 4) of four double records as four 256-bit vectors, field q's lane l being
/// rec[l][c + q]: a 4 x 4 transpose (InterleaveLower/Upper act within each 128-bit half,
/// the Concat ops across them).
template <class D4>
HWY_INLINE void transpose4(D4 d, const double* const* rec, std::size_t c, hn::Vec<D4>* f) {
  const auto r0 = hn::LoadU(d, rec[0] + c), r1 = hn::LoadU(d, rec[1] + c);
  const auto r2 = hn::LoadU(d, rec[2] + c), r3 = hn::LoadU(d, rec[3] + c);
  const auto t0 = hn::InterleaveLower(d, r0, r1);  // r0[0] r1[0] r0[2] r1[2]
  const auto t1 = hn::InterleaveLower(d, r2, r3);
  const auto t2 = hn::InterleaveUpper(d, r0, r1);  // r0[1] r1[1] r0[3] r1[3]
  const auto t3 = hn::InterleaveUpper(d, r2, r3);
  f[0] = hn::ConcatLowerLower(d, t1, t0);
  f[1] = hn::ConcatLowerLower(d, t3, t2);
  f[2] = hn::ConcatUpperUpper(d, t1, t0);
  f[3] = hn::ConcatUpperUpper(d, t3, t2);
}

/// Pairs of float lanes interleaved as 64-bit lanes (InterleaveLower/Upper of u64).
template <class D>
HWY_INLINE hn::Vec<D> interleave_pairs(D d, hn::Vec<D> a, hn::Vec<D> b, bool upper) {
  const hn::Repartition<std::uint64_t, D> du;
  const auto a64 = hn::BitCast(du, a), b64 = hn::BitCast(du, b);
  return hn::BitCast(d,
                     upper ? hn::InterleaveUpper(du, a64, b64) : hn::InterleaveLower(du, a64, b64));
}

/// A 4 x 4 transpose within each 128-bit block of four float rows: block k of out[q] holds
/// field 4k + q of rows r0..r3 (a 128-bit vector: field q; a 256-bit one: q, then q + 4).
template <class D>
HWY_INLINE void transpose_blocks(D d, hn::Vec<D> r0, hn::Vec<D> r1, hn::Vec<D> r2, hn::Vec<D> r3,
                                 hn::Vec<D>* out) {
  const auto t0 = hn::InterleaveLower(d, r0, r1);  // r0[0] r1[0] r0[1] r1[1] per block
  const auto t1 = hn::InterleaveUpper(d, r0, r1);  // r0[2] r1[2] r0[3] r1[3] per block
  const auto t2 = hn::InterleaveLower(d, r2, r3);
  const auto t3 = hn::InterleaveUpper(d, r2, r3);
  out[0] = interleave_pairs(d, t0, t2, false);
  out[1] = interleave_pairs(d, t0, t2, true);
  out[2] = interleave_pairs(d, t1, t3, false);
  out[3] = interleave_pairs(d, t1, t3, true);
}

/// Fields [c, c + 8) of eight float records as eight 256-bit vectors (an 8 x 8 transpose).
template <class D8>
HWY_INLINE void transpose8(D8 d, const float* const* rec, std::size_t c, hn::Vec<D8>* f) {
  hn::Vec<D8> low[4], high[4];  // rows 0-3 and 4-7: fields q (lower block), q + 4 (upper)
  transpose_blocks(d, hn::LoadU(d, rec[0] + c), hn::LoadU(d, rec[1] + c), hn::LoadU(d, rec[2] + c),
                   hn::LoadU(d, rec[3] + c), low);
  transpose_blocks(d, hn::LoadU(d, rec[4] + c), hn::LoadU(d, rec[5] + c), hn::LoadU(d, rec[6] + c),
                   hn::LoadU(d, rec[7] + c), high);
  for (std::size_t q = 0; q < 4; ++q) {
    f[q] = hn::ConcatLowerLower(d, high[q], low[q]);
    f[q + 4] = hn::ConcatUpperUpper(d, high[q], low[q]);
  }
}

/// The widest vectors as two halves: `transpose` (of Fields fields) on half vectors for lanes
/// [0, n / 2) (records rec) and [n / 2, n), combined.
template <std::size_t Fields, class D, class T, class Transpose>
HWY_INLINE void by_halves(D d, const T* const* rec, std::size_t c, hn::Vec<D>* f,
                          Transpose transpose) {
  const hn::Half<D> dh;
  hn::Vec<decltype(dh)> lower[Fields], upper[Fields];
  transpose(dh, rec, c, lower);
  transpose(dh, rec + hn::MaxLanes(D()) / 2, c, upper);
  for (std::size_t q = 0; q < Fields; ++q)
    f[q] = hn::Combine(d, upper[q], lower[q]);
}

/// Fields a record_chunk call delivers: 4 for double and for 4 float lanes, 8 for wider floats.
template <class D>
constexpr std::size_t chunk_fields() {
  return sizeof(hn::TFromD<D>) == 8 || hn::MaxLanes(D()) == 4 ? 4 : 8;
}

/// Fields [c, c + chunk_fields) of the lanes' records (rec[l]: lane l's), one vector per field.
template <class D>
HWY_INLINE void record_chunk(D d, const hn::TFromD<D>* const* rec, std::size_t c, hn::Vec<D>* f) {
  constexpr std::size_t n = hn::MaxLanes(D());
  if constexpr (sizeof(hn::TFromD<D>) == 8) {
    if constexpr (n == 2) {
      for (std::size_t q = 0; q < 4; q += 2) {
        const auto r0 = hn::LoadU(d, rec[0] + c + q), r1 = hn::LoadU(d, rec[1] + c + q);
        f[q] = hn::InterleaveLower(d, r0, r1);
        f[q + 1] = hn::InterleaveUpper(d, r0, r1);
      }
    } else if constexpr (n == 4) {
      transpose4(d, rec, c, f);
    } else {
      by_halves<4>(d, rec, c, f,
                   [](auto dh, auto r, auto at, auto* out) { transpose4(dh, r, at, out); });
    }
  } else if constexpr (n == 4) {
    transpose_blocks(d, hn::LoadU(d, rec[0] + c), hn::LoadU(d, rec[1] + c),
                     hn::LoadU(d, rec[2] + c), hn::LoadU(d, rec[3] + c), f);
  } else if constexpr (n == 8) {
    transpose8(d, rec, c, f);
  } else {
    by_halves<8>(d, rec, c, f,
                 [](auto dh, auto r, auto at, auto* out) { transpose8(dh, r, at, out); });
  }
}

/// Fields [0, fields) of the records of particles j, fields a multiple of chunk_fields
/// (reads_records only).
template <int Dim, class D, class VI>
HWY_INLINE void read_records(D d, const PairLoopData<Dim, hn::TFromD<D>>& a, VI j,
                             std::size_t fields, hn::Vec<D>* f) {
  using Real = hn::TFromD<D>;
  constexpr std::size_t lanes = hn::MaxLanes(D());
  HWY_ALIGN hn::TFromD<hn::RebindToSigned<D>> index[lanes];
  hn::Store(j, hn::RebindToSigned<D>(), index);
  const Real* rec[lanes];
  for (std::size_t l = 0; l < lanes; ++l)
    rec[l] = a.record + static_cast<std::size_t>(index[l]) * record_stride<Dim, Real>;
  for (std::size_t c = 0; c < fields; c += chunk_fields<D>())
    record_chunk(d, rec, c, f + c);
}

/// The record's fields as NeighbourFields.
template <int Dim, class D>
HWY_INLINE void unpack_record(const hn::Vec<D>* f, NeighbourFields<Dim, D>& n) {
  for (int k = 0; k < Dim; ++k) {
    n.x[k] = f[k];
    n.v[k] = f[Dim + k];
  }
  n.rho = f[2 * Dim];
  n.sound = f[2 * Dim + 1];
  n.p_rho2 = f[2 * Dim + 2];
}
#endif

/// Where a neighbour's fields other than its position are gathered from when records are not
/// read: the fluid's arrays (PairLoopData, at j) or the dummy walls' (PairLoopOptions, at
/// b = j - fluid_end).
template <int Dim, class Real>
struct FieldArrays {
  std::array<const Real*, Dim> v;
  const Real *rho, *sound, *p_rho2;
};

/// Particles j's fields: from their records where reads_records, otherwise gathered (positions
/// at j, the rest from `arrays` at `at`). The same values either way (loads, no arithmetic).
template <int Dim, class D, class VI>
HWY_INLINE void load_fields(D d, const PairLoopData<Dim, hn::TFromD<D>>& a, VI j,
                            const FieldArrays<Dim, hn::TFromD<D>>& arrays, VI at,
                            NeighbourFields<Dim, D>& n) {
#if SPHNS_RECORD_SHUFFLES
  if constexpr (reads_records<D>()) {
    hn::Vec<D> f[record_stride<Dim, hn::TFromD<D>>];
    read_records(d, a, j, record_stride<Dim, hn::TFromD<D>>, f);
    unpack_record(f, n);
    return;
  }
#endif
  for (int k = 0; k < Dim; ++k) {
    n.x[k] = hn::GatherIndex(d, a.x[k], j);
    n.v[k] = hn::GatherIndex(d, arrays.v[k], at);
  }
  n.rho = hn::GatherIndex(d, arrays.rho, at);
  n.sound = hn::GatherIndex(d, arrays.sound, at);
  n.p_rho2 = hn::GatherIndex(d, arrays.p_rho2, at);
}

/// Positions x_j of any particles j (boundary ones included): the first chunk of their records
/// or gathered.
template <int Dim, class D, class VI>
HWY_INLINE void load_positions(D d, const PairLoopData<Dim, hn::TFromD<D>>& a, VI j,
                               hn::Vec<D>* xj) {
#if SPHNS_RECORD_SHUFFLES
  if constexpr (reads_records<D>()) {
    hn::Vec<D> f[chunk_fields<D>()];
    read_records(d, a, j, chunk_fields<D>(), f);
    for (int k = 0; k < Dim; ++k)
      xj[k] = f[k];
    return;
  }
#endif
  for (int k = 0; k < Dim; ++k)
    xj[k] = hn::GatherIndex(d, a.x[k], j);
}

/// r_ij components and r_ij^2 = 0 + dx_0^2 + ... (the reference's sum, from 0); Extended:
/// each periodic axis' component wrapped as MinimumImage::wrap does (the others it leaves).
template <bool Extended, int Dim, class D>
HWY_INLINE hn::Vec<D> displacement(D d, const LaneState<Dim, D>& s,
                                   const PairLoopData<Dim, hn::TFromD<D>>& a,
                                   const OptionConstants<Dim, D>* o, const hn::Vec<D>* xj,
                                   hn::Vec<D>* dx) {
  auto r2 = hn::Zero(d);
  for (int k = 0; k < Dim; ++k) {
    dx[k] = hn::Sub(s.x[k], xj[k]);
    if constexpr (Extended) {
      if (a.options.periodic[k]) {
        // d > L/2: d - L; else d < -L/2: d + L; else d.
        const auto below = hn::Lt(dx[k], o->neg_half_period[k]);
        const auto above = hn::Gt(dx[k], o->half_period[k]);
        dx[k] = hn::IfThenElse(above, hn::Sub(dx[k], o->period[k]),
                               hn::IfThenElse(below, hn::Add(dx[k], o->period[k]), dx[k]));
      }
    }
    r2 = hn::Add(r2, hn::Mul(dx[k], dx[k]));
  }
  return r2;
}

/// The options' sums of a pair that has passed the support test, lanes of `active`: Fickian
/// shifting and density diffusion (difference = rho_j - rho_i), both over V_j = m / rho_j.
template <int Dim, class D, class M>
HWY_INLINE void option_sums(const PairLoopData<Dim, hn::TFromD<D>>& a, const Constants<D>& c,
                            LaneState<Dim, D>& s, M active, hn::Vec<D> rho_j, hn::Vec<D> f,
                            hn::Vec<D> r2, const hn::Vec<D>* dx) {
  using V = hn::Vec<D>;
  const PairLoopOptions<Dim, hn::TFromD<D>>& o = a.options;
  const LaneMath<D>& m = c.math;
  if (o.diffusion != DensityDiffusion::none) {
    V difference = hn::Sub(rho_j, s.rho);
    if (o.diffusion == DensityDiffusion::fourtakas)
      difference = hn::Sub(difference, hydrostatic_difference(m, *o.hydrostatic, dx[Dim - 1]));
    const V term = density_diffusion(m, c.t, difference, f, volume(m, c.t, rho_j));
    s.diffusion_sum = add_where(active, s.diffusion_sum, term);
  }
  if (o.shifting) {
    const V vf = shifting_weight(m, volume(m, c.t, rho_j), f);
    for (int k = 0; k < Dim; ++k)
      s.grad_c[k] = add_where(active, s.grad_c[k], hn::Mul(vf, dx[k]));
    s.div_r = hn::IfThenElse(active, hn::Sub(s.div_r, hn::Mul(vf, r2)), s.div_r);
  }
}

/// The laminar viscosity's factor times v_ij, added to the accelerations.
template <int Dim, class D, class M>
HWY_INLINE void laminar_term(const Constants<D>& c, LaneState<Dim, D>& s, M active, hn::Vec<D> f,
                             hn::Vec<D> r2, hn::Vec<D> rho_sum, const hn::Vec<D>* dv) {
  const auto lam = laminar_viscosity(c.math, c.t, f, r2, rho_sum);
  for (int k = 0; k < Dim; ++k)
    s.acc[k] = add_where(active, s.acc[k], hn::Mul(lam, dv[k]));
}

/// A fluid neighbour's pair (the reference's fluid_pair) for the lanes of `pair` (j the fluid
/// neighbours; other lanes 0).
template <bool Extended, int Dim, class D, class Kernel, class VI, class M>
HWY_INLINE void fluid_pairs(D d, const PairLoopData<Dim, hn::TFromD<D>>& a, const Constants<D>& c,
                            const OptionConstants<Dim, D>* oc, const Kernel& kernel,
                            LaneState<Dim, D>& s, VI j, M pair) {
  using V = hn::Vec<D>;
  const LaneMath<D>& m = c.math;
  NeighbourFields<Dim, D> n;
  load_fields(d, a, j, {a.v, a.rho, a.sound, a.p_rho2}, j, n);
  V dx[Dim], dv[Dim];
  const V r2 = displacement<Extended>(d, s, a, oc, n.x, dx);
  const auto active = hn::AndNot(hn::Ge(r2, c.support2), pair);
  V vdotr = hn::Zero(d);
  for (int k = 0; k < Dim; ++k) {
    dv[k] = hn::Sub(s.v[k], n.v[k]);
    vdotr = hn::Add(vdotr, hn::Mul(dv[k], dx[k]));
  }
  V w, f;
  kernel.evaluate(hn::Sqrt(r2), w, f);
  const V rho_j = n.rho;
  const V inv_rho_mean = inverse_mean_density(m, c.t, s.rho, rho_j);
  const V mu = viscous_mu(m, c.t, vdotr, r2);
  s.max_mu = largest_mu(m, s.max_mu, mu, active);
  const bool laminar = Extended && a.options.laminar;
  V visc = hn::Zero(d);
  if (!laminar)
    visc = artificial_viscosity(m, c.t, vdotr, mu, hn::Add(s.sound, n.sound), inv_rho_mean);
  const V coef = momentum_factor(m, c.t, hn::Add(hn::Add(s.p_rho2, n.p_rho2), visc), f);
  const V xsph = xsph_weight(m, c.t, inv_rho_mean, w);
  for (int k = 0; k < Dim; ++k) {
    s.acc[k] = add_where(active, s.acc[k], hn::Mul(coef, dx[k]));
    s.xs[k] = hn::IfThenElse(active, hn::Sub(s.xs[k], hn::Mul(xsph, dv[k])), s.xs[k]);
  }
  s.drho = add_where(active, s.drho, continuity(m, c.t, vdotr, f));
  if constexpr (Extended) {
    if (laminar)
      laminar_term(c, s, active, f, r2, hn::Add(s.rho, rho_j), dv);
    option_sums(a, c, s, active, rho_j, f, r2, dx);
  }
}

/// A dummy wall neighbour's pair (Adami et al. 2012; the reference's dummy_pair) for the lanes
/// of `pair`; `b` = j - fluid_end (0 in the other lanes).
template <int Dim, class D, class Kernel, class VI, class M>
HWY_INLINE void dummy_pairs(D d, const PairLoopData<Dim, hn::TFromD<D>>& a, const Constants<D>& c,
                            const OptionConstants<Dim, D>& oc, const Kernel& kernel,
                            LaneState<Dim, D>& s, VI j, VI b, M pair) {
  using V = hn::Vec<D>;
  const LaneMath<D>& m = c.math;
  const PairLoopOptions<Dim, hn::TFromD<D>>& o = a.options;
  NeighbourFields<Dim, D> n;
  load_fields(d, a, j, {o.wall_v, o.wall_rho, o.wall_sound, o.wall_p_rho2}, b, n);
  V dx[Dim], dv[Dim];
  const V r2 = displacement<true>(d, s, a, &oc, n.x, dx);
  const auto active = hn::AndNot(hn::Ge(r2, c.support2), pair);
  V vdotr = hn::Zero(d), vdotr_wall = hn::Zero(d);
  for (int k = 0; k < Dim; ++k) {
    dv[k] = hn::Sub(s.v[k], n.v[k]);
    vdotr = hn::Add(vdotr, hn::Mul(dv[k], dx[k]));
    vdotr_wall = hn::Add(vdotr_wall, hn::Mul(s.v[k], dx[k]));
  }
  V w, f;
  kernel.evaluate(hn::Sqrt(r2), w, f);
  const V rho_w = n.rho;
  const V mu = viscous_mu(m, c.t, o.no_slip ? vdotr : vdotr_wall, r2);
  s.max_mu = largest_mu(m, s.max_mu, mu, active);
  V visc = hn::Zero(d);
  if (o.no_slip && !o.laminar) {
    visc = artificial_viscosity(m, c.t, vdotr, mu, hn::Add(s.sound, n.sound),
                                inverse_mean_density(m, c.t, s.rho, rho_w));
  }
  const V pressure = wall_pressure(m, hn::Add(s.p_rho2, n.p_rho2));
  const V coef = momentum_factor(m, c.t, hn::Add(pressure, visc), f);
  for (int k = 0; k < Dim; ++k)
    s.acc[k] = add_where(active, s.acc[k], hn::Mul(coef, dx[k]));
  if (o.no_slip && o.laminar)
    laminar_term(c, s, active, f, r2, hn::Add(s.rho, rho_w), dv);
  s.drho = add_where(active, s.drho, continuity(m, c.t, vdotr_wall, f));
  option_sums(a, c, s, active, rho_w, f, r2, dx);
}

/// A repulsive boundary neighbour's pair (Monaghan 1994; the reference's boundary_pair) for the
/// lanes of `pair`.
template <bool Extended, int Dim, class D, class VI, class M>
HWY_INLINE void boundary_pairs(D d, const PairLoopData<Dim, hn::TFromD<D>>& a,
                               const Constants<D>& c, const OptionConstants<Dim, D>* oc,
                               LaneState<Dim, D>& s, VI j, M pair) {
  using V = hn::Vec<D>;
  V xj[Dim], dx[Dim];
  load_positions(d, a, j, xj);
  const V r2 = displacement<Extended>(d, s, a, oc, xj, dx);
  const auto active = hn::AndNot(hn::Or(hn::Ge(r2, c.r0_2), hn::Ge(r2, c.support2)), pair);
  const V fr = repulsion_factor(c.math, c.d_rep, c.r0, r2, a.p1, a.p2);
  for (int k = 0; k < Dim; ++k)
    s.acc[k] = add_where(active, s.acc[k], hn::Mul(fr, dx[k]));
}

/// One phase of a block: `steps` vectors of entries, lane l valid while t < its length.
template <bool Extended, int Dim, class D, class Kernel>
HWY_INLINE void run_phase(D d, const PairLoopData<Dim, hn::TFromD<D>>& a, const Constants<D>& c,
                          const OptionConstants<Dim, D>* oc, const Kernel& kernel,
                          LaneState<Dim, D>& s, const std::int32_t* HWY_RESTRICT entries,
                          std::int32_t steps, const std::int32_t* HWY_RESTRICT lengths) {
  const hn::RebindToSigned<D> di;
  const std::size_t lanes = hn::Lanes(d);
  const auto length = load_indices(d, lengths);
  const auto fluid_end = hn::Set(di, static_cast<hn::TFromD<decltype(di)>>(a.fluid_end));
  const bool dummy = Extended && a.options.dummy;
  for (std::int32_t t = 0; t < steps; ++t) {
    const auto j = load_indices(d, entries + static_cast<std::size_t>(t) * lanes);
    const auto valid = hn::Lt(hn::Set(di, t), length);
    const auto fluid = hn::And(valid, hn::Lt(j, fluid_end));
    const auto boundary = hn::AndNot(fluid, valid);
    // Fluid-only arrays are read at 0 in the other lanes (their results are not used), the
    // walls' arrays at wall 0.
    if (!hn::AllFalse(di, fluid)) {
      fluid_pairs<Extended>(d, a, c, oc, kernel, s, hn::IfThenElseZero(fluid, j),
                            hn::RebindMask(d, fluid));
    }
    if (hn::AllFalse(di, boundary))
      continue;
    if constexpr (Extended) {
      if (dummy) {
        dummy_pairs(d, a, c, *oc, kernel, s, j, hn::IfThenElseZero(boundary, hn::Sub(j, fluid_end)),
                    hn::RebindMask(d, boundary));
        continue;
      }
    }
    boundary_pairs<Extended>(d, a, c, oc, s, j, hn::RebindMask(d, boundary));
  }
}

/// A block's lanes loaded, their sums zeroed.
template <int Dim, class D>
HWY_INLINE void load_block(D d, const PairLoopData<Dim, hn::TFromD<D>>& a, std::size_t i0,
                           std::size_t count, LaneState<Dim, D>& s) {
  for (int k = 0; k < Dim; ++k) {
    s.x[k] = load_lanes(d, a.x[k] + i0, count);
    s.v[k] = load_lanes(d, a.v[k] + i0, count);
    s.acc[k] = hn::Zero(d);
    s.xs[k] = hn::Zero(d);
    s.grad_c[k] = hn::Zero(d);
  }
  s.rho = load_lanes(d, a.rho + i0, count);
  s.p_rho2 = load_lanes(d, a.p_rho2 + i0, count);
  s.sound = load_lanes(d, a.sound + i0, count);
  s.drho = hn::Zero(d);
  s.max_mu = hn::Zero(d);
  s.diffusion_sum = hn::Zero(d);
  s.div_r = hn::Zero(d);
}

/// A block's rates written as the reference's row end writes them.
template <bool Extended, int Dim, class D>
HWY_INLINE void store_block(D d, const PairLoopData<Dim, hn::TFromD<D>>& a, std::size_t i0,
                            std::size_t count, LaneState<Dim, D>& s) {
  using Real = hn::TFromD<D>;
  const PairLoopOptions<Dim, Real>& o = a.options;
  s.acc[Dim - 1] = hn::Sub(s.acc[Dim - 1], hn::Set(d, a.g));
  if constexpr (Extended) {
    for (int k = 0; k < Dim; ++k)
      s.acc[k] = hn::Add(s.acc[k], hn::Set(d, o.body[k]));
  }
  const auto eps = hn::Set(d, a.eps);
  for (int k = 0; k < Dim; ++k) {
    store_lanes(d, s.acc[k], a.accel[k] + i0, count);
    store_lanes(d, hn::Add(s.v[k], hn::Mul(eps, s.xs[k])), a.drift[k] + i0, count);
  }
  if (Extended && o.diffusion != DensityDiffusion::none)
    s.drho = hn::Add(s.drho, hn::Mul(hn::Set(d, o.diffusion_coef), s.diffusion_sum));
  store_lanes(d, s.drho, a.drho + i0, count);
  store_lanes(d, s.max_mu, a.max_mu + i0, count);
  if (Extended && o.shifting) {
    // Off at and near a free surface (Lind et al. 2012), as the reference.
    const auto inside = hn::Ge(s.div_r, hn::Set(d, o.surface_div_r));
    for (int k = 0; k < Dim; ++k)
      store_lanes(d, hn::IfThenElseZero(inside, s.grad_c[k]), o.shift[k] + i0, count);
  }
}

template <bool Extended, int Dim, class D, class Kernel>
void run_blocks(D d, const PairLoopData<Dim, hn::TFromD<D>>& a, const Kernel& kernel,
                std::size_t first, std::size_t last) {
  const Constants<D> c(d, a);
  const OptionConstants<Dim, D> option_constants(d, a.options);
  const OptionConstants<Dim, D>* oc = Extended ? &option_constants : nullptr;
  const PairLoopLanes& layout = *a.lanes;
  const std::size_t lanes = hn::Lanes(d);
  for (std::size_t b = first; b < last; ++b) {
    const std::size_t i0 = b * lanes;
    const std::size_t count = std::min(lanes, a.n_fluid - i0);
    LaneState<Dim, D> s;
    load_block(d, a, i0, count, s);
    const std::int32_t* entries = layout.entries.data() + layout.block_start[b];
    const std::int32_t* lengths = layout.lengths.data() + 2 * b * lanes;
    const std::int32_t fluid_steps = layout.steps[2 * b];
    run_phase<Extended>(d, a, c, oc, kernel, s, entries, fluid_steps, lengths);
    run_phase<Extended>(d, a, c, oc, kernel, s,
                        entries + static_cast<std::size_t>(fluid_steps) * lanes,
                        layout.steps[2 * b + 1], lengths + lanes);
    store_block<Extended>(d, a, i0, count, s);
  }
}

template <bool Extended, int Dim, class Real>
void blocks_of(const PairLoopData<Dim, Real>& a, std::size_t first, std::size_t last) {
  const hn::ScalableTag<Real> d;
  run_blocks<Extended>(d, a, KernelLanes<Dim, decltype(d)>(d, a.kernel, a.h), first, last);
}

// The paper's scheme compiled without the options' code, as the reference's pair_loop<false>.
template <int Dim, class Real>
void blocks_any(const PairLoopData<Dim, Real>& a, std::size_t first, std::size_t last) {
  if (a.options.extended) {
    blocks_of<true>(a, first, last);
  } else {
    blocks_of<false>(a, first, last);
  }
}

void PairLoop2f(const PairLoopData<2, float>& a, std::size_t first, std::size_t last) {
  blocks_any(a, first, last);
}
void PairLoop2d(const PairLoopData<2, double>& a, std::size_t first, std::size_t last) {
  blocks_any(a, first, last);
}
void PairLoop3f(const PairLoopData<3, float>& a, std::size_t first, std::size_t last) {
  blocks_any(a, first, last);
}
void PairLoop3d(const PairLoopData<3, double>& a, std::size_t first, std::size_t last) {
  blocks_any(a, first, last);
}
std::size_t LanesF() {
  return hn::Lanes(hn::ScalableTag<float>());
}
std::size_t LanesD() {
  return hn::Lanes(hn::ScalableTag<double>());
}
bool RecordsF() {
  return reads_records<hn::ScalableTag<float>>();
}
bool RecordsD() {
  return reads_records<hn::ScalableTag<double>>();
}

}  // namespace sphns::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE

namespace sphns {
namespace detail {

HWY_EXPORT(PairLoop2f);
HWY_EXPORT(PairLoop2d);
HWY_EXPORT(PairLoop3f);
HWY_EXPORT(PairLoop3d);
HWY_EXPORT(LanesF);
HWY_EXPORT(LanesD);
HWY_EXPORT(RecordsF);
HWY_EXPORT(RecordsD);

template <>
std::size_t pair_loop_lanes<float>() {
  return HWY_DYNAMIC_DISPATCH(LanesF)();
}
template <>
std::size_t pair_loop_lanes<double>() {
  return HWY_DYNAMIC_DISPATCH(LanesD)();
}
template <>
bool pair_loop_reads_records<float>() {
  return HWY_DYNAMIC_DISPATCH(RecordsF)();
}
template <>
bool pair_loop_reads_records<double>() {
  return HWY_DYNAMIC_DISPATCH(RecordsD)();
}

#define SPHNS_BLOCKS(D, R, NAME)                                                 \
  template <>                                                                    \
  void pair_loop_blocks<D, R>(const PairLoopData<D, R>& data, std::size_t first, \
                              std::size_t last) {                                \
    HWY_DYNAMIC_DISPATCH(NAME)(data, first, last);                               \
  }
SPHNS_BLOCKS(2, float, PairLoop2f)
SPHNS_BLOCKS(2, double, PairLoop2d)
SPHNS_BLOCKS(3, float, PairLoop3f)
SPHNS_BLOCKS(3, double, PairLoop3d)
#undef SPHNS_BLOCKS

}  // namespace detail
}  // namespace sphns
#endif  // HWY_ONCE
