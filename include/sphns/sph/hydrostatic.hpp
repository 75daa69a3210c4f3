#pragma once
/// \file
/// The hydrostatic density difference of Fourtakas et al. (2019)'s density diffusion, as a
/// polynomial that the plain and the SIMD pair loops evaluate with the same operations.

#include <cmath>
#include <concepts>
#include <cstddef>
#include <limits>
#include <sstream>
#include <vector>

#include "sphns/core/error.hpp"

namespace sphns {

/// The largest |x| = 7 g z_max / c0^2 that HydrostaticDifference serves; SphParams::validate
/// asks the same of sph.sound_speed (c0^2 >= 56 g h with z_max = 2h).
inline constexpr double hydrostatic_max_x = 0.25;

/// rho^H_ji = rho0 ((1 + x)^(1/7) - 1), x = (rho0 g / B) z_ij: the Tait equation's density
/// difference between two particles z_ij apart along -g in a fluid at rest (B = rho0 c0^2 / 7,
/// so rho0 g / B = 7 g / c0^2).
///
/// Contract: for |z_ij| <= z_max, `operator()` is the binomial series of (1 + x)^(1/7) - 1
/// times rho0, truncated where the next term is below a quarter of the working precision's
/// epsilon relative to the result, and evaluated by Horner's scheme in a fixed order:
///   p = c[N]; p = p * x + c[k] for k = N - 1 .. 1; result = p * x,  c[k] = rho0 C(1/7, k).
/// It agrees with the exact value to a few ulps (tests/sph/hydrostatic_test.cpp). Why a series:
/// the exact form needs expm1 and log1p per pair (accurate for x ~ 1e-4, where pow loses the
/// digits), which no SIMD target has; the series is a few multiplies and adds in every lane.
/// |x| is at most 7 g z_max / c0^2; the constructor throws InvalidParameter when that exceeds
/// hydrostatic_max_x (c0 far below the weakly compressible regime, c0 >= 10 sqrt(g H)).
template <std::floating_point Real>
struct HydrostaticDifference {
  Real rho0_g_over_b = 0;  ///< x per unit z_ij.
  std::vector<Real> c;     ///< c[1 .. N]; c[0] unused (0).

  HydrostaticDifference() = default;
  /// z_max: the largest |z_ij| evaluated (the kernel support 2h).
  HydrostaticDifference(double rho0, double rho0_g_over_b_, double z_max)
      : rho0_g_over_b(static_cast<Real>(rho0_g_over_b_)) {
    const long double x_max = std::abs(static_cast<long double>(rho0_g_over_b_) * z_max);
    if (!(x_max <= hydrostatic_max_x)) {
      std::ostringstream m;
      m << "Fourtakas density diffusion: 7 g 2h / c0^2 = " << static_cast<double>(x_max)
        << " exceeds " << hydrostatic_max_x
        << " (sph.sound_speed too low for the Tait equation's hydrostatic term)";
      throw InvalidParameter(m.str());
    }
    const long double a = 1.0L / 7.0L;
    const long double eps = std::numeric_limits<Real>::epsilon();
    long double binomial = a;  // C(a, k)
    c.assign(2, Real(0));
    c[1] = static_cast<Real>(static_cast<long double>(rho0) * binomial);
    for (int k = 1; k < 64; ++k) {
      const long double next = binomial * (a - k) / (k + 1);  // C(a, k + 1)
      // The series from degree k + 1 on, relative to |result| >= a x (1 - x)^2:
      // <= |C(a, k + 1)| x^k / (a (1 - x)^3).
      const long double tail =
          std::abs(next) * std::pow(x_max, k) / (a * std::pow(1.0L - x_max, 3));
      if (tail <= eps / 4)
        break;
      binomial = next;
      c.push_back(static_cast<Real>(static_cast<long double>(rho0) * binomial));
    }
  }

  [[nodiscard]] std::size_t degree() const noexcept { return c.size() - 1; }

  /// rho^H_ji for z_ij = z_i - z_j (|z_ij| <= z_max).
  [[nodiscard]] Real operator()(Real z_ij) const noexcept {
    const Real x = rho0_g_over_b * z_ij;
    Real p = c.back();
    for (std::size_t k = c.size() - 2; k >= 1; --k)
      p = p * x + c[k];
    return p * x;
  }
};

}  // namespace sphns
