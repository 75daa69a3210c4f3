#pragma once
/// \file
/// Order statistics of repeated measurements (benchmarks, the sensitivity study).

#include <algorithm>
#include <limits>
#include <vector>

namespace sphns {

/// The median of `values`: the middle value, the mean of the two middle ones for an even count;
/// NaN for none. Robust to the outliers a shared machine produces, unlike the mean.
[[nodiscard]] inline double median(std::vector<double> values) {
  if (values.empty())
    return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace sphns
