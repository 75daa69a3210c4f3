#pragma once
/// \file
/// SPH smoothing kernels W(r, h) with support radius 2h and their gradients.
///
/// Both kernels are written in q = r / h with compact support q < 2, so that the neighbour
/// search radius is rc = 2h for either (the paper's Eq. 2 and "r_c = 2h"). Each kernel is a
/// small value type (no static state): construct it with h, then call `value(r)` and
/// `gradient_factor(r)`. The gradient of W(|r_i - r_j|) with respect to r_i is
/// (r_i - r_j) * gradient_factor(|r_i - r_j|); writing it this way avoids a division by r in
/// the pair loop and is exact at r = 0 (the factor has a finite limit there for both kernels).

#include <cmath>
#include <concepts>
#include <numbers>
#include <string_view>

namespace sphns::kernel_formulas {
// W and F written once, for these classes and for the solver's SIMD pair loop.
#include "sphns/sph/detail/kernel_formulas.inc"
}  // namespace sphns::kernel_formulas

namespace sphns {

/// The kernels available to the solver (`sph.kernel` in a run configuration).
enum class KernelKind {
  cubic_spline,  ///< Monaghan & Lattanzio (1985) B-spline, the paper's Eq. 2 (default).
  wendland_c2,   ///< Wendland (1995) C2, as used for SPH by Dehnen & Aly (2012).
};

/// "cubic-spline" / "wendland-c2".
[[nodiscard]] constexpr std::string_view to_string(KernelKind k) noexcept {
  return k == KernelKind::cubic_spline ? "cubic-spline" : "wendland-c2";
}

/// Cubic B-spline of Monaghan & Lattanzio (1985), the paper's Eq. 2 with the first branch as
/// the B-spline has it (the paper prints "1/2 q^2", a typesetting error):
///   W(q) = A_n { 2/3 - q^2 + q^3/2     0 <= q < 1
///              { (2 - q)^3 / 6          1 <= q < 2
///              { 0                      q >= 2
/// with A_n = 15 / (7 pi h^2) in 2D and 3 / (2 pi h^3) in 3D, so that W integrates to 1.
template <int Dim, std::floating_point Real>
class CubicSplineKernel {
  static_assert(Dim == 2 || Dim == 3, "sphns supports 2D and 3D");

 public:
  /// h > 0 is the smoothing length; the support radius is 2h.
  explicit CubicSplineKernel(Real h) noexcept
      : h_(h), c_(kernel_formulas::cubic_spline_constants(Math{}, h, normalisation(h))) {}

  [[nodiscard]] Real smoothing_length() const noexcept { return h_; }
  [[nodiscard]] Real support_radius() const noexcept { return Real(2) * h_; }

  /// W(r); zero for r >= 2h. (Its outer branch rounds as A_n t^3 / 6 is written, and may differ
  /// in the last bit from evaluate()'s w, which the pair loops use.)
  [[nodiscard]] Real value(Real r) const noexcept {
    const Real q = r * c_.inv_h;
    if (q < Real(1))
      return c_.norm * (Real(2) / Real(3) - q * q + Real(0.5) * q * q * q);
    if (q < Real(2)) {
      const Real t = Real(2) - q;
      return c_.norm * t * t * t / Real(6);
    }
    return Real(0);
  }

  /// (dW/dr) / r, so that grad_i W_ij = (r_i - r_j) * gradient_factor(r_ij). Finite at r = 0:
  /// dW/dr = A_n (-2q + 3q^2/2) / h, divided by r = q h gives A_n (-2 + 3q/2) / h^2.
  [[nodiscard]] Real gradient_factor(Real r) const noexcept {
    Real w, f;
    evaluate(r, w, f);
    return f;
  }

  /// W(r) and gradient_factor(r) at once (one branch; the pair loops want both). The SIMD pair
  /// loop computes the same formulas (kernel_formulas.inc) on its lanes, bit for bit.
  void evaluate(Real r, Real& w, Real& f) const noexcept {
    const Real q = r * c_.inv_h;
    if (q < Real(1)) {
      kernel_formulas::cubic_spline_inner(Math{}, c_, q, w, f);
    } else if (q < Real(2)) {
      kernel_formulas::cubic_spline_outer(Math{}, c_, q, w, f);
    } else {
      w = Real(0);
      f = Real(0);
    }
  }

  /// A_n: 15 / (7 pi h^2) in 2D, 3 / (2 pi h^3) in 3D.
  [[nodiscard]] static Real normalisation(Real h) noexcept {
    if constexpr (Dim == 2) {
      return Real(15) / (Real(7) * std::numbers::pi_v<Real> * h * h);
    } else {
      return Real(3) / (Real(2) * std::numbers::pi_v<Real> * h * h * h);
    }
  }

 private:
  using Math = kernel_formulas::ScalarMath<Real>;
  Real h_;
  kernel_formulas::CubicSplineConstants<Real> c_;
};

/// Wendland C2 kernel (Wendland 1995; SPH normalisation of Dehnen & Aly 2012, Table 1, written
/// in q = r/h with support 2h as in DualSPHysics):
///   W(q) = a_D (1 - q/2)^4 (2q + 1)   for 0 <= q < 2, 0 beyond,
/// a_D = 7 / (4 pi h^2) in 2D and 21 / (16 pi h^3) in 3D. Its Fourier transform is
/// non-negative, so it does not suffer the pairing instability of the B-spline.
template <int Dim, std::floating_point Real>
class WendlandC2Kernel {
  static_assert(Dim == 2 || Dim == 3, "sphns supports 2D and 3D");

 public:
  explicit WendlandC2Kernel(Real h) noexcept
      : h_(h), c_(kernel_formulas::wendland_c2_constants(Math{}, h, normalisation(h))) {}

  [[nodiscard]] Real smoothing_length() const noexcept { return h_; }
  [[nodiscard]] Real support_radius() const noexcept { return Real(2) * h_; }

  /// W(r); zero for r >= 2h. (It rounds as a_D t^2 t^2 (2q + 1) is written, and may differ in
  /// the last bit from evaluate()'s w, which the pair loops use.)
  [[nodiscard]] Real value(Real r) const noexcept {
    const Real q = r * c_.inv_h;
    if (q >= Real(2))
      return Real(0);
    const Real t = Real(1) - Real(0.5) * q;
    const Real t2 = t * t;
    return c_.norm * t2 * t2 * (Real(2) * q + Real(1));
  }

  /// (dW/dr) / r. dW/dq = a_D (-5 q) (1 - q/2)^3, so (dW/dr)/r = -5 a_D (1 - q/2)^3 / h^2.
  [[nodiscard]] Real gradient_factor(Real r) const noexcept {
    Real w, f;
    evaluate(r, w, f);
    return f;
  }

  /// W(r) and gradient_factor(r) at once; the SIMD pair loop computes the same formula
  /// (kernel_formulas.inc) on its lanes, bit for bit.
  void evaluate(Real r, Real& w, Real& f) const noexcept {
    kernel_formulas::wendland_c2_evaluate(Math{}, c_, r, w, f);
  }

  /// a_D: 7 / (4 pi h^2) in 2D, 21 / (16 pi h^3) in 3D.
  [[nodiscard]] static Real normalisation(Real h) noexcept {
    if constexpr (Dim == 2) {
      return Real(7) / (Real(4) * std::numbers::pi_v<Real> * h * h);
    } else {
      return Real(21) / (Real(16) * std::numbers::pi_v<Real> * h * h * h);
    }
  }

 private:
  using Math = kernel_formulas::ScalarMath<Real>;
  Real h_;
  kernel_formulas::WendlandC2Constants<Real> c_;
};

}  // namespace sphns
