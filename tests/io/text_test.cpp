// The number formatters of io/text.hpp: round trips, TOML floats, fixed and significant
// digits, durations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "sphns/core/text.hpp"

namespace {

TEST(Text, ShortestReadsBackExactly) {
  for (const double v : {0.1, 1e-5, 3.0, 1.0 / 3.0, 2.6 * 0.04, 1e300, -7.25e-310}) {
    const std::string t = sphns::shortest(v);
    EXPECT_EQ(std::strtod(t.c_str(), nullptr), v) << t;  // strtod: stod rejects subnormals
  }
  EXPECT_EQ(sphns::shortest(0.1), "0.1");
  EXPECT_EQ(sphns::shortest(3.0), "3");
}

TEST(Text, TomlFloatAlwaysReadsAsAFloat) {
  EXPECT_EQ(sphns::toml_float(3.0), "3.0");
  EXPECT_EQ(sphns::toml_float(0.25), "0.25");
  EXPECT_EQ(sphns::toml_float(1e-4), "0.0001");
  EXPECT_EQ(sphns::toml_float(1e20), "1e+20");
  EXPECT_EQ(sphns::toml_float(std::numeric_limits<double>::infinity()), "+inf");
  EXPECT_EQ(sphns::toml_float(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(sphns::toml_float(std::nan("")), "nan");
}

TEST(Text, SignificantAndFixed) {
  EXPECT_EQ(sphns::significant(0.123456, 3), "0.123");
  EXPECT_EQ(sphns::significant(1234567.0, 3), "1.23e+06");
  EXPECT_EQ(sphns::significant(2.0, 4), "2");
  EXPECT_EQ(sphns::significant(std::nan(""), 3), "-");
  EXPECT_EQ(sphns::fixed(1.0 / 3.0, 4), "0.3333");
  EXPECT_EQ(sphns::fixed(2.0, 1), "2.0");
  EXPECT_EQ(sphns::fixed(std::numeric_limits<double>::infinity(), 2, "?"), "?");
}

TEST(Text, Durations) {
  EXPECT_EQ(sphns::duration(0.4), "0s");
  EXPECT_EQ(sphns::duration(42.2), "42s");
  EXPECT_EQ(sphns::duration(187), "3m07s");
  EXPECT_EQ(sphns::duration(7509), "2h05m09s");
  EXPECT_EQ(sphns::duration(-1), "?");
  EXPECT_EQ(sphns::duration(std::nan("")), "?");
}

}  // namespace
