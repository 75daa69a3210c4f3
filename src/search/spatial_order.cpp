#include "sphns/search/spatial_order.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "sphns/core/error.hpp"
#include "sphns/core/instantiate.hpp"

namespace sphns {

namespace {

// Spreads the low 32 bits of x to the even bits of a 64-bit word (2D interleave).
std::uint64_t spread2(std::uint64_t x) noexcept {
  x &= 0xffffffffULL;
  x = (x | (x << 16)) & 0x0000ffff0000ffffULL;
  x = (x | (x << 8)) & 0x00ff00ff00ff00ffULL;
  x = (x | (x << 4)) & 0x0f0f0f0f0f0f0f0fULL;
  x = (x | (x << 2)) & 0x3333333333333333ULL;
  x = (x | (x << 1)) & 0x5555555555555555ULL;
  return x;
}

// Spreads the low 21 bits of x to every third bit (3D interleave).
std::uint64_t spread3(std::uint64_t x) noexcept {
  x &= 0x1fffffULL;
  x = (x | (x << 32)) & 0x1f00000000ffffULL;
  x = (x | (x << 16)) & 0x1f0000ff0000ffULL;
  x = (x | (x << 8)) & 0x100f00f00f00f00fULL;
  x = (x | (x << 4)) & 0x10c30c30c30c30c3ULL;
  x = (x | (x << 2)) & 0x1249249249249249ULL;
  return x;
}

}  // namespace

template <int Dim>
std::uint64_t morton_code(const std::uint32_t (&cell)[std::size_t{Dim}]) noexcept {
  if constexpr (Dim == 2) {
    return spread2(cell[0]) | (spread2(cell[1]) << 1);
  } else {
    return spread3(cell[0]) | (spread3(cell[1]) << 1) | (spread3(cell[2]) << 2);
  }
}
template std::uint64_t morton_code<2>(const std::uint32_t (&)[2]) noexcept;
template std::uint64_t morton_code<3>(const std::uint32_t (&)[3]) noexcept;

std::string_view to_string(SpatialCurve c) noexcept {
  return c == SpatialCurve::z_order ? "z-order" : "cells";
}

std::optional<SpatialCurve> parse_spatial_curve(std::string_view name) noexcept {
  if (name == "z-order")
    return SpatialCurve::z_order;
  if (name == "cells")
    return SpatialCurve::cell_rows;
  return std::nullopt;
}

template <int Dim, std::floating_point Real>
void spatial_order(const Positions<Dim, Real>& positions, std::size_t first, std::size_t last,
                   Real cell_side, SpatialCurve curve, std::vector<Index>& order) {
  if (first > last || last > positions.size()) {
    throw InvalidParameter("spatial_order: range [" + std::to_string(first) + ", " +
                           std::to_string(last) + ") is not within the " +
                           std::to_string(positions.size()) + " particles");
  }
  if (!(std::isfinite(cell_side) && cell_side > 0))
    throw InvalidParameter("spatial_order: the cell side must be finite and > 0");
  const std::size_t n = last - first;
  order.resize(n);
  if (n == 0)
    return;
  std::array<double, Dim> lower{}, upper{};
  for (int k = 0; k < Dim; ++k) {
    const AxisView<Real> x = positions.coord[k].part(first, n);
    for (std::size_t s = 0; s < n; ++s) {
      if (!std::isfinite(x[s])) {
        throw InvalidInput("spatial_order: particle " + std::to_string(first + s) +
                           " has a non-finite coordinate on axis " + std::to_string(k));
      }
    }
    const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
    lower[k] = static_cast<double>(*lo);
    upper[k] = static_cast<double>(*hi);
  }
  // 21 bits per axis keep both a 3D Morton code and a 3D row-major key within 64 bits; 2D takes
  // 32 bits per axis.
  constexpr double max_cell = Dim == 3 ? double((1U << 21) - 1) : 4294967295.0;
  const double inv_side = 1.0 / static_cast<double>(cell_side);
  // Row-major keys: cells per axis from the box, their product within 64 bits (2^21 per axis).
  std::array<std::uint64_t, Dim> extent{};
  for (int k = 0; k < Dim; ++k) {
    extent[k] = static_cast<std::uint64_t>(
                    std::min(std::floor((upper[k] - lower[k]) * inv_side), max_cell)) +
                1;
  }
  std::vector<std::pair<std::uint64_t, Index>> keyed(n);
  for (std::size_t s = 0; s < n; ++s) {
    std::uint32_t cell[Dim];
    for (int k = 0; k < Dim; ++k) {
      const double c =
          std::floor((static_cast<double>(positions.coord[k][first + s]) - lower[k]) * inv_side);
      cell[k] = static_cast<std::uint32_t>(std::clamp(c, 0.0, max_cell));
    }
    std::uint64_t key = 0;
    if (curve == SpatialCurve::z_order) {
      key = morton_code<Dim>(cell);
    } else {
      for (int k = 0; k < Dim; ++k)
        key = key * extent[k] + cell[k];
    }
    keyed[s] = {key, static_cast<Index>(first + s)};
  }
  // (code, index) pairs are unique, so std::sort gives the stable order.
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t s = 0; s < n; ++s)
    order[s] = keyed[s].second;
}

#define SPHNS_INST(D, R)                                                                 \
  template void spatial_order<D, R>(const Positions<D, R>&, std::size_t, std::size_t, R, \
                                    SpatialCurve, std::vector<Index>&);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
