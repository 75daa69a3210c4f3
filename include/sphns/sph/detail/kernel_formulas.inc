// The smoothing kernels' formulas and the plain scalar math they are written over: the one
// writing of W and of its gradient factor F = W'(r) / r that both pair loops use
// (sphns/sph/kernel.hpp states the kernels and their contract).
//
// Every formula is a template over a math backend M (its operations: set, add, sub, mul, div,
// sqrt, abs, lt, ge, both, select, select_zero, zero_where; ScalarMath below is the plain one,
// a vector of lanes is another). Each is one expression tree, so that every backend performs the
// same IEEE operations in the same order (-ffp-contract=off: no fused multiply-adds) and the
// loops agree bit for bit.
//
// Included INSIDE a namespace, with no include guard and no #include of its own (the includer
// includes <cmath> and <concepts> first):
// - by sphns/sph/kernel.hpp, in namespace sphns::kernel_formulas, for the kernel classes;
// - by src/sph/pair_terms-inl.hpp, in sphns::detail::HWY_NAMESPACE, once per SIMD target, so that
//   the formulas carry the target's attributes and inline Highway's operations. (A template
//   defined once outside the targets' namespaces cannot: GCC refuses to inline an always_inline
//   AVX-512 operation into a function compiled for the baseline, "target specific option
//   mismatch", and clang likewise.)

/// The plain backend: one pair at a time, a Real each.
template <std::floating_point Real>
struct ScalarMath {
  using V = Real;
  using Mask = bool;
  [[nodiscard, gnu::always_inline]] static inline V set(Real x) noexcept { return x; }
  [[nodiscard, gnu::always_inline]] static inline V zero() noexcept { return Real(0); }
  [[nodiscard, gnu::always_inline]] static inline V add(V a, V b) noexcept { return a + b; }
  [[nodiscard, gnu::always_inline]] static inline V sub(V a, V b) noexcept { return a - b; }
  [[nodiscard, gnu::always_inline]] static inline V mul(V a, V b) noexcept { return a * b; }
  [[nodiscard, gnu::always_inline]] static inline V div(V a, V b) noexcept { return a / b; }
  [[nodiscard, gnu::always_inline]] static inline V sqrt(V a) noexcept { return std::sqrt(a); }
  [[nodiscard, gnu::always_inline]] static inline V abs(V a) noexcept { return std::abs(a); }
  [[nodiscard, gnu::always_inline]] static inline Mask lt(V a, V b) noexcept { return a < b; }
  [[nodiscard, gnu::always_inline]] static inline Mask ge(V a, V b) noexcept { return a >= b; }
  [[nodiscard, gnu::always_inline]] static inline Mask both(Mask a, Mask b) noexcept {
    return a && b;
  }
  [[nodiscard, gnu::always_inline]] static inline V select(Mask c, V a, V b) noexcept {
    return c ? a : b;
  }
  [[nodiscard, gnu::always_inline]] static inline V select_zero(Mask c, V a) noexcept {
    return c ? a : Real(0);
  }
  [[nodiscard, gnu::always_inline]] static inline V zero_where(Mask c, V a) noexcept {
    return c ? Real(0) : a;
  }
};

/// The cubic spline's constants for smoothing length h and normalisation A_n, as M's values.
template <class V>
struct CubicSplineConstants {
  V inv_h, norm, s, norm_sixth, neg_half_s, two_thirds, half, minus_two, three_halves, one, two;
};

/// inv_h = 1 / h, s = A_n / h^2, norm_sixth = A_n / 6 and neg_half_s = -s / 2 (the factors of
/// the outer branch), and the formulas' literals.
template <class M, class Real>
[[nodiscard, gnu::always_inline]] inline CubicSplineConstants<typename M::V> cubic_spline_constants(
    const M& m, Real h, Real norm) {
  const Real inv_h = Real(1) / h;
  const Real s = norm * inv_h * inv_h;
  return {m.set(inv_h),
          m.set(norm),
          m.set(s),
          m.set(norm * (Real(1) / Real(6))),
          m.set(-s * Real(0.5)),
          m.set(Real(2) / Real(3)),
          m.set(Real(0.5)),
          m.set(Real(-2)),
          m.set(Real(1.5)),
          m.set(Real(1)),
          m.set(Real(2))};
}

/// The cubic spline for 0 <= q < 1: W = A_n (2/3 - q^2 + q^3 / 2), F = s (-2 + 3 q / 2).
template <class M, class V = typename M::V>
[[gnu::always_inline]] inline void cubic_spline_inner(const M& m, const CubicSplineConstants<V>& c,
                                                      V q, V& w, V& f) {
  w = m.mul(c.norm, m.add(m.sub(c.two_thirds, m.mul(q, q)), m.mul(m.mul(m.mul(c.half, q), q), q)));
  f = m.mul(c.s, m.add(c.minus_two, m.mul(c.three_halves, q)));
}

/// The cubic spline for 1 <= q < 2, with t = 2 - q: W = A_n t^3 / 6, F = -s t^2 / (2 q).
template <class M, class V = typename M::V>
[[gnu::always_inline]] inline void cubic_spline_outer(const M& m, const CubicSplineConstants<V>& c,
                                                      V q, V& w, V& f) {
  const V t = m.sub(c.two, q);
  w = m.mul(m.mul(m.mul(c.norm_sixth, t), t), t);
  f = m.div(m.mul(m.mul(c.neg_half_s, t), t), q);
}

/// W and F of the cubic spline at r, for every lane at once: both branches computed and the one
/// that CubicSplineKernel::evaluate's branches take selected (so a NaN q gives 0, as there).
template <class M, class V = typename M::V>
[[gnu::always_inline]] inline void cubic_spline_evaluate(const M& m,
                                                         const CubicSplineConstants<V>& c, V r,
                                                         V& w, V& f) {
  const V q = m.mul(r, c.inv_h);
  V w1, f1, w2, f2;
  cubic_spline_inner(m, c, q, w1, f1);
  cubic_spline_outer(m, c, q, w2, f2);
  const auto inner = m.lt(q, c.one);
  const auto support = m.lt(q, c.two);
  w = m.select(inner, w1, m.select_zero(support, w2));
  f = m.select(inner, f1, m.select_zero(support, f2));
}

/// The Wendland C2 kernel's constants: inv_h = 1 / h, a_D, f_factor = -5 a_D / h^2.
template <class V>
struct WendlandC2Constants {
  V inv_h, norm, f_factor, one, half, two;
};

template <class M, class Real>
[[nodiscard, gnu::always_inline]] inline WendlandC2Constants<typename M::V> wendland_c2_constants(
    const M& m, Real h, Real norm) {
  const Real inv_h = Real(1) / h;
  return {m.set(inv_h),   m.set(norm),      m.set(Real(-5) * norm * inv_h * inv_h),
          m.set(Real(1)), m.set(Real(0.5)), m.set(Real(2))};
}

/// W and F of the Wendland C2 kernel at r, with t = 1 - q / 2: W = a_D t^4 (2 q + 1) and
/// F = -5 a_D t^3 / h^2 for q < 2, and 0 where q >= 2 (a NaN q gives NaN).
template <class M, class V = typename M::V>
[[gnu::always_inline]] inline void wendland_c2_evaluate(const M& m, const WendlandC2Constants<V>& c,
                                                        V r, V& w, V& f) {
  const V q = m.mul(r, c.inv_h);
  const V t = m.sub(c.one, m.mul(c.half, q));
  const V t3 = m.mul(m.mul(t, t), t);
  const auto outside = m.ge(q, c.two);
  w = m.zero_where(outside, m.mul(m.mul(m.mul(c.norm, t3), t), m.add(m.mul(c.two, q), c.one)));
  f = m.zero_where(outside, m.mul(c.f_factor, t3));
}
