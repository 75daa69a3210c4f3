// Kernel properties (SPlisHSPlasH-style): normalisation in 2D and 3D, non-negativity, compact
// support, gradients that sum to zero on a lattice and match finite differences of W.
#include <gtest/gtest.h>

#include <cmath>

#include "sphns/sph/kernel.hpp"

namespace {

using sphns::CubicSplineKernel;
using sphns::WendlandC2Kernel;

template <class T>
class KernelTest : public ::testing::Test {};

using Kernels = ::testing::Types<CubicSplineKernel<2, double>, CubicSplineKernel<3, double>,
                                 WendlandC2Kernel<2, double>, WendlandC2Kernel<3, double>>;
TYPED_TEST_SUITE(KernelTest, Kernels);

template <class K>
int dimension() {
  if constexpr (std::is_same_v<K, CubicSplineKernel<2, double>> ||
                std::is_same_v<K, WendlandC2Kernel<2, double>>) {
    return 2;
  } else {
    return 3;
  }
}

// Midpoint-rule sum of f(r) over a cube [-2h, 2h]^dim with n cells per axis.
template <class F>
double lattice_sum(int dim, double h, int n, F&& f) {
  const double a = 2 * h;
  const double step = 2 * a / n;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double x = -a + (i + 0.5) * step;
    for (int j = 0; j < n; ++j) {
      const double y = -a + (j + 0.5) * step;
      if (dim == 2) {
        sum += f(x, y, 0.0) * step * step;
      } else {
        for (int k = 0; k < n; ++k) {
          const double z = -a + (k + 0.5) * step;
          sum += f(x, y, z) * step * step * step;
        }
      }
    }
  }
  return sum;
}

TYPED_TEST(KernelTest, IntegratesToOne) {
  const double h = 0.7;
  const TypeParam w(h);
  const int dim = dimension<TypeParam>();
  const double integral = lattice_sum(
      dim, h, dim == 2 ? 800 : 160,
      [&](double x, double y, double z) { return w.value(std::sqrt(x * x + y * y + z * z)); });
  EXPECT_NEAR(integral, 1.0, dim == 2 ? 1e-5 : 2e-4);
}

TYPED_TEST(KernelTest, NonNegativeWithCompactSupport) {
  const double h = 1.3;
  const TypeParam w(h);
  EXPECT_DOUBLE_EQ(w.support_radius(), 2 * h);
  for (int i = 0; i <= 1000; ++i) {
    const double r = 2.2 * h * i / 1000;
    EXPECT_GE(w.value(r), 0.0) << "r = " << r;
    EXPECT_LE(w.gradient_factor(r), 0.0) << "W must not increase with r, r = " << r;
    if (r >= 2 * h) {
      EXPECT_EQ(w.value(r), 0.0);
      EXPECT_EQ(w.gradient_factor(r), 0.0);
    }
  }
  // Continuous at the branch points q = 1 and q = 2 (B-spline) and decreasing from r = 0.
  EXPECT_NEAR(w.value(h * (1 - 1e-9)), w.value(h * (1 + 1e-9)), 1e-8 * w.value(0));
  EXPECT_NEAR(w.value(2 * h * (1 - 1e-9)), 0.0, 1e-8 * w.value(0));
  EXPECT_GT(w.value(0), w.value(0.5 * h));
}

TYPED_TEST(KernelTest, GradientMatchesFiniteDifference) {
  const double h = 0.9;
  const TypeParam w(h);
  for (int i = 1; i < 200; ++i) {
    const double r = 2 * h * i / 200;
    if (std::abs(r - h) < 1e-6)
      continue;
    const double e = 1e-6 * h;
    const double fd = (w.value(r + e) - w.value(r - e)) / (2 * e);
    EXPECT_NEAR(w.gradient_factor(r) * r, fd, 1e-5 * std::abs(w.value(0)) / h) << "r = " << r;
  }
}

TYPED_TEST(KernelTest, GradientsSumToZeroOnALattice) {
  // On a lattice around a particle the kernel gradients cancel by symmetry (the zeroth-order
  // consistency of the SPH gradient) and sum_j V_j (x_j - x_i) (x) grad_i W_ij ~ I (the
  // gradient of x is the identity).
  const double d0 = 1.0;
  const double h = 1.3 * d0;
  const TypeParam w(h);
  const int dim = dimension<TypeParam>();
  const int n = 4;
  double g[3] = {0, 0, 0};
  double moment[3][3] = {};
  for (int i = -n; i <= n; ++i) {
    for (int j = -n; j <= n; ++j) {
      for (int k = (dim == 3 ? -n : 0); k <= (dim == 3 ? n : 0); ++k) {
        if (i == 0 && j == 0 && k == 0)
          continue;
        const double dx[3] = {-i * d0, -j * d0, -k * d0};  // x_i - x_j with x_i = 0
        const double r = std::sqrt(dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]);
        const double f = w.gradient_factor(r);
        for (int a = 0; a < 3; ++a) {
          g[a] += dx[a] * f;
          for (int b = 0; b < 3; ++b)
            moment[a][b] += -dx[a] * dx[b] * f * std::pow(d0, dim);
        }
      }
    }
  }
  for (int a = 0; a < dim; ++a)
    EXPECT_NEAR(g[a], 0.0, 1e-12) << "axis " << a;
  // The first moment is the identity up to the lattice's quadrature error (a few %).
  for (int a = 0; a < dim; ++a) {
    for (int b = 0; b < dim; ++b) {
      EXPECT_NEAR(moment[a][b], a == b ? 1.0 : 0.0, 0.05) << a << "," << b;
    }
  }
}

TEST(Kernel, CubicSplineHasThePapersFirstBranch) {
  // W(q)/A_n = 2/3 - q^2 + q^3/2 (Monaghan 1992), not the paper's misprinted 2/3 - q^2 + q^2/2.
  const double h = 1.0;
  const CubicSplineKernel<2, double> w(h);
  const double a = 15.0 / (7.0 * M_PI);
  EXPECT_NEAR(w.value(0.5), a * (2.0 / 3 - 0.25 + 0.0625), 1e-14);
  EXPECT_NEAR(w.value(1.5), a * std::pow(0.5, 3) / 6, 1e-14);
  const CubicSplineKernel<3, double> w3(2.0);
  EXPECT_NEAR(w3.value(0), 3.0 / (2 * M_PI * 8) * 2.0 / 3, 1e-14);
}

}  // namespace
