// HydrostaticDifference (include/sphns/sph/hydrostatic.hpp): Fourtakas et al. (2019)'s rho^H_ji
// as a truncated binomial series, against the exact rho0 ((1 + x)^(1/7) - 1) in long double.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "sphns/core/error.hpp"
#include "sphns/sph/hydrostatic.hpp"

namespace {

using sphns::HydrostaticDifference;

// The largest error in ulps of the exact value over z in [-z_max, z_max] (4,001 points).
template <class Real>
double worst_ulps(const HydrostaticDifference<Real>& h, double rho0, double g_over_b,
                  double z_max) {
  double worst = 0;
  for (int s = -2000; s <= 2000; ++s) {
    const Real z = static_cast<Real>(z_max * s / 2000.0);
    const long double x = static_cast<long double>(static_cast<Real>(g_over_b)) * z;
    const long double exact = rho0 * std::expm1(std::log1p(x) / 7.0L);
    const long double got = h(z);
    if (exact == 0) {
      EXPECT_EQ(got, 0) << "z = 0";
      continue;
    }
    const long double ulp = std::abs(exact) * std::numeric_limits<Real>::epsilon();
    worst = std::max(worst, static_cast<double>(std::abs(got - exact) / ulp));
  }
  return worst;
}

template <class Real>
void expect_within_a_few_ulps(const std::string& what) {
  struct Case {
    double c0, h;
  };
  // The paper's case (c0 = 82.8 m/s, h = 0.052 m: x up to 1.0e-3), a slow sound speed
  // (x up to 0.1) and the largest x accepted (0.25).
  const double g = 9.81, rho0 = 1000;
  for (const Case c :
       {Case{82.8, 0.052}, Case{8.2, 0.052}, Case{std::sqrt(7 * g * 0.104 / 0.25), 0.052}}) {
    const double g_over_b = 7 * g / (c.c0 * c.c0);
    const HydrostaticDifference<Real> h(rho0, g_over_b, 2 * c.h);
    const double ulps = worst_ulps(h, rho0, g_over_b, 2 * c.h);
    EXPECT_LE(ulps, 4.0) << what << " c0 = " << c.c0 << " degree " << h.degree();
    // Truncated to half its degree the series is well outside that bound: the test sees
    // a series cut too early.
    if (h.degree() > 1) {
      HydrostaticDifference<Real> shorter = h;
      shorter.c.resize(1 + h.degree() / 2);
      EXPECT_GT(worst_ulps(shorter, rho0, g_over_b, 2 * c.h), 16.0)
          << what << " c0 = " << c.c0 << " degree " << shorter.degree();
    }
  }
}

TEST(HydrostaticDifference, SeriesIsTheExactValueToAFewUlpsFloatAndDouble) {
  expect_within_a_few_ulps<float>("float");
  expect_within_a_few_ulps<double>("double");
  // The degree grows with x and the precision: 1.0e-3 needs a few terms, 0.25 many.
  const double g_over_b = 7 * 9.81 / (82.8 * 82.8);
  EXPECT_LT(HydrostaticDifference<float>(1000, g_over_b, 0.104).degree(),
            HydrostaticDifference<double>(1000, g_over_b, 0.104).degree());
  EXPECT_LE(HydrostaticDifference<double>(1000, g_over_b, 0.104).degree(), 8u);
}

TEST(HydrostaticDifference, NoGravityGivesZero) {
  const HydrostaticDifference<double> h(1000, 0, 0.104);
  EXPECT_EQ(h(0.05), 0.0);
  EXPECT_EQ(h(-0.05), 0.0);
}

TEST(HydrostaticDifference, SoundSpeedTooLowIsRejected) {
  const double g_over_b = 7 * 9.81 / (2.0 * 2.0);  // c0 = 2 m/s: x = 1.8 at 2h = 0.104 m
  try {
    (void)HydrostaticDifference<double>(1000, g_over_b, 0.104);
    FAIL() << "no error";
  } catch (const sphns::InvalidParameter& e) {
    EXPECT_NE(std::string(e.what()).find("sph.sound_speed"), std::string::npos) << e.what();
  }
}

}  // namespace
