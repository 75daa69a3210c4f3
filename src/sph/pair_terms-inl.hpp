// The pair terms of the rates, written once for every backend: the plain reference pair loop
// (src/sph/pair_loop.cpp) calls them with ScalarMath (a term per pair), the Highway pair loop
// (src/sph/pair_loop_simd.cpp) with its LaneMath (a term per lane: one particle i each). Each
// term is one expression tree, so both loops perform the same IEEE operations in the same order
// and their rates agree bit for bit (-ffp-contract=off: no fused multiply-adds). A new physics
// term is written here, once.
//
// Notation (docs/physics.md): r_ij = r_i - r_j, v_ij = v_i - v_j, grad_i W_ij = r_ij F with
// F = W'(r) / r < 0 (the kernels' evaluate()), V_j = m / rho_j. Every term is symmetric in i and
// j up to the sign of r_ij or v_ij, and computed from bit-identical operands in both rows, so
// pair contributions cancel exactly.
//
// The math of a backend M, all of it element-wise on M::V (a Real, or a vector of lanes):
//   m.set(x), m.zero(), m.add(a, b), m.sub(a, b), m.mul(a, b), m.div(a, b), m.sqrt(a),
//   m.abs(a), m.lt(a, b) and m.ge(a, b) (masks), m.both(mask, mask), m.select(mask, a, b)
//   (mask ? a : b), m.select_zero(mask, a) (mask ? a : 0), m.zero_where(mask, a) (mask ? 0 : a).
// The kernel's W and F are sphns/sph/detail/kernel_formulas.inc, included below in this
// namespace (so, once per target) together with the plain backend ScalarMath.
//
// A Highway "-inl" header: it is compiled once per SIMD target, inside HWY_NAMESPACE with the
// target's attributes, so that the terms inline into each target's loop (include it after
// <hwy/highway.h>; the guard below lets foreach_target re-include it per target). The plain
// loop's translation unit includes it once, for the static target.

// Per-target include guard (Highway's idiom).
#if defined(SPHNS_SPH_PAIR_TERMS_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef SPHNS_SPH_PAIR_TERMS_INL_H_
#undef SPHNS_SPH_PAIR_TERMS_INL_H_
#else
#define SPHNS_SPH_PAIR_TERMS_INL_H_
#endif

#include <hwy/highway.h>

#include <cmath>
#include <concepts>
#include <cstddef>

#include "sphns/sph/hydrostatic.hpp"

HWY_BEFORE_NAMESPACE();
namespace sphns::detail::HWY_NAMESPACE {

// The plain backend ScalarMath and the kernels' formulas, compiled for this target.
#include "sphns/sph/detail/kernel_formulas.inc"

/// The constants of the terms, as the backend's values (SphParams in the working precision;
/// Solver::set_pair_constants computes the scalars).
template <class M>
struct TermConstants {
  using V = typename M::V;
  V h, m, neg_m, eta2, two, minus_two, neg_alpha_half, m_four_nu;
  template <class Real>
  TermConstants(const M& math, Real h_, Real m_, Real eta2_, Real neg_alpha_half_, Real m_four_nu_)
      : h(math.set(h_)),
        m(math.set(m_)),
        neg_m(math.set(-m_)),
        eta2(math.set(eta2_)),
        two(math.set(Real(2))),
        minus_two(math.set(Real(-2))),
        neg_alpha_half(math.set(neg_alpha_half_)),
        m_four_nu(math.set(m_four_nu_)) {}
};

/// 1 / rho_ij = 2 / (rho_i + rho_j), the pair's mean density inverted.
template <class M, class V = typename M::V>
[[nodiscard]] HWY_INLINE V inverse_mean_density(const M& m, const TermConstants<M>& c, V rho_i,
                                                V rho_j) {
  return m.div(c.two, m.add(rho_i, rho_j));
}

/// mu_ij = h v_ij . r_ij / (r_ij^2 + eta^2) (Monaghan 1992); it also sets the variable step.
template <class M, class V = typename M::V>
[[nodiscard]] HWY_INLINE V viscous_mu(const M& m, const TermConstants<M>& c, V vdotr, V r2) {
  return m.div(m.mul(c.h, vdotr), m.add(r2, c.eta2));
}

/// Monaghan's (1992) artificial viscosity Pi_ij = -alpha c_ij mu_ij / rho_ij (Eq. 4.1,
/// beta = 0), for approaching pairs only (v_ij . r_ij < 0). c_sum = c_i + c_j (c_ij is half of
/// it: neg_alpha_half = -alpha / 2).
template <class M, class V = typename M::V>
[[nodiscard]] HWY_INLINE V artificial_viscosity(const M& m, const TermConstants<M>& c, V vdotr,
                                                V mu, V c_sum, V inv_rho_mean) {
  return m.select_zero(m.lt(vdotr, m.zero()),
                       m.mul(m.mul(m.mul(c.neg_alpha_half, c_sum), mu), inv_rho_mean));
}

/// The momentum equation's factor of r_ij: -m (p_i / rho_i^2 + p_j / rho_j^2 + Pi_ij) F, the
/// symmetric pressure gradient (Monaghan 1992, Eq. 3.3) with the viscous term. `pressure` is
/// p_i / rho_i^2 + p_j / rho_j^2 + Pi_ij.
template <class M, class V = typename M::V>
[[nodiscard]] HWY_INLINE V momentum_factor(const M& m, const TermConstants<M>& c, V pressure, V f) {
  return m.mul(m.mul(c.neg_m, pressure), f);
}

/// The continuity equation's pair term: m v_ij . grad_i W_ij = m (v_ij . r_ij) F.
template <class M, class V = typename M::V>
[[nodiscard]] HWY_INLINE V continuity(const M& m, const TermConstants<M>& c, V vdotr, V f) {
  return m.mul(m.mul(c.m, vdotr), f);
}

/// XSPH's weight of v_j - v_i: m W_ij / rho_ij (Monaghan 1989).
template <class M, class V = typename M::V>
[[nodiscard]] HWY_INLINE V xsph_weight(const M& m, const TermConstants<M>& c, V inv_rho_mean, V w) {
  return m.mul(m.mul(c.m, inv_rho_mean), w);
}

/// Laminar viscosity of Morris, Fox & Zhu (1997) in the form of Lo & Shao (2002), the one
/// DualSPHysics uses:
///   (dv_i/dt)_visc = sum_j m 4 nu (r_ij . grad_i W_ij) / ((rho_i + rho_j)(r_ij^2 + eta^2)) v_ij,
/// with r_ij . grad_i W_ij = F r_ij^2. Returns the factor of v_ij (negative: it damps v_ij).
template <class M, class V = typename M::V>
[[nodiscard]] HWY_INLINE V laminar_viscosity(const M& m, const TermConstants<M>& c, V f, V r2,
                                             V rho_sum) {
  return m.div(m.mul(m.mul(c.m_four_nu, f), r2), m.mul(rho_sum, m.add(r2, c.eta2)));
}

/// One pair's part of the density diffusion of Molteni & Colagrossi (2009),
///   D_i = delta h c0 sum_j psi_ij . grad_i W_ij V_j,  psi_ij = 2 (rho_j - rho_i) r_ji / r_ij^2,
/// without the factor delta h c0. Since r_ji . grad_i W_ij = -F r_ij^2, psi_ij . grad_i W_ij =
/// -2 (rho_j - rho_i) F exactly: no division and no eta^2 (F is finite at r = 0 for both
/// kernels). `difference` is rho_j - rho_i (Molteni) or its dynamic part rho_j - rho_i - rho^H_ji
/// (Fourtakas et al. 2019). Antisymmetric in i, j: sum_i V_i D_i = 0.
template <class M, class V = typename M::V>
[[nodiscard]] HWY_INLINE V density_diffusion(const M& m, const TermConstants<M>& c, V difference,
                                             V f, V volume_j) {
  return m.mul(m.mul(m.mul(c.minus_two, difference), f), volume_j);
}

/// Fourtakas et al.'s (2019) rho^H_ji for z_ij (HydrostaticDifference's contract: Horner's
/// scheme over its coefficients, in this order).
template <class M, class Real, class V = typename M::V>
[[nodiscard]] HWY_INLINE V hydrostatic_difference(const M& m, const HydrostaticDifference<Real>& h,
                                                  V z_ij) {
  const V x = m.mul(m.set(h.rho0_g_over_b), z_ij);
  V p = m.set(h.c.back());
  for (std::size_t k = h.c.size() - 2; k >= 1; --k)
    p = m.add(m.mul(p, x), m.set(h.c[k]));
  return m.mul(p, x);
}

/// A dummy wall's pressure term p_i / rho_i^2 + p_w / rho_w^2, kept only when it pushes: under
/// tension (a splash leaving the wall) it is dropped, or the fluid is drawn into the wall
/// (Adami et al. 2012 with the clamp of docs/physics.md). std::max(p, 0), i.e. p < 0 ? 0 : p.
template <class M, class V = typename M::V>
[[nodiscard]] HWY_INLINE V wall_pressure(const M& m, V p_sum) {
  return m.zero_where(m.lt(p_sum, m.zero()), p_sum);
}

/// x^n as 1 times x, n times (the repulsion's exponents are small integers).
template <class M, class V = typename M::V>
[[nodiscard]] HWY_INLINE V integer_power(const M& m, V x, int n) {
  V r = m.set(1);
  for (int i = 0; i < n; ++i)
    r = m.mul(r, x);
  return r;
}

/// Monaghan's (1994) repulsive boundary force per unit r_ij, Lennard-Jones form:
/// D ((r0 / r)^p1 - (r0 / r)^p2) / r^2 for r < r0.
template <class M, class V = typename M::V>
[[nodiscard]] HWY_INLINE V repulsion_factor(const M& m, V d_rep, V r0, V r2, int p1, int p2) {
  const V ratio = m.div(r0, m.sqrt(r2));
  return m.div(m.mul(d_rep, m.sub(integer_power(m, ratio, p1), integer_power(m, ratio, p2))), r2);
}

/// V_j = m / rho_j, the volume of neighbour j.
template <class M, class V = typename M::V>
[[nodiscard]] HWY_INLINE V volume(const M& m, const TermConstants<M>& c, V rho_j) {
  return m.div(c.m, rho_j);
}

/// The weight of Fickian shifting's sums (Lind et al. 2012) for a pair: V_j F, so that
/// grad C_i += V_j F r_ij and div r_i -= V_j F r_ij^2 (about Dim inside the fluid).
template <class M, class V = typename M::V>
[[nodiscard]] HWY_INLINE V shifting_weight(const M& m, V volume_j, V f) {
  return m.mul(volume_j, f);
}

/// The larger of the running max_j |mu_ij| and |mu| where `active` (the pairs within the
/// support): max_mu < |mu| ? |mu| : max_mu, i.e. std::max(max_mu, |mu|); max_mu elsewhere.
template <class M, class V = typename M::V>
[[nodiscard]] HWY_INLINE V largest_mu(const M& m, V max_mu, V mu, typename M::Mask active) {
  const V abs_mu = m.abs(mu);
  return m.select(m.both(active, m.lt(max_mu, abs_mu)), abs_mu, max_mu);
}

}  // namespace sphns::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // per-target include guard
