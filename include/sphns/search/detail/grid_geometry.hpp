#pragma once
/// \file
/// Internal: laying a regular grid so that a fixed stencil is exact under rounding. Shared by
/// the paper's SparseCellGrid and the sorted-cells method.

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>

#include "sphns/search/params.hpp"
#include "sphns/search/positions.hpp"

namespace sphns::detail {

/// f(values) with values[i] the view's value i: a plain pointer when the stride is 1, so that a
/// linear pass over one axis vectorises on the usual layout; the view itself otherwise.
template <std::floating_point Real, class F>
decltype(auto) with_axis_values(const AxisView<Real>& x, F&& f) {
  if (x.stride() == 1)
    return f(x.first());
  return f(x);
}

template <int Dim>
struct GridGeometry {
  std::array<double, std::size_t{Dim}> lower{}, upper{};
  std::array<std::int64_t, std::size_t{Dim}> n_axis{};  ///< Cells per axis.
  double side = 0, inv_side = 0;  ///< Cell side actually used, and its inverse.
  /// Per-axis inverse side: inv_side, except on a periodic axis, whose n_axis cells divide the
  /// period exactly (side L / n >= side), so that the cells tile the box with no partial cell
  /// at the seam.
  std::array<double, std::size_t{Dim}> axis_inv_side{};
  std::array<bool, std::size_t{Dim}> periodic{};  ///< Axes whose cell columns wrap around.
  int reach = 1;                                  ///< Stencil half-width m in cells.
  double cells = 0;  ///< Product of n_axis (as double: may overflow ints).
  /// The rounding bounds lay_grid chose the side by (its eps_real, the longest periodic axis,
  /// delta2), kept for stencil_reach.
  double eps_real = 0, period = 0, delta2 = 0;
};

/// The bound T of stencil_reach in cell coordinates (each term doubled): a candidate whose computed
/// squared distance to the query is below rho^2 has a cell coordinate (x - lower) / side less
/// than T away from the query's, on every axis.
template <int Dim>
[[nodiscard]] inline double stencil_span(const GridGeometry<Dim>& g, double rho) noexcept {
  return (rho * (1.0 + 16.0 * g.eps_real) + g.eps_real * g.period) * g.inv_side + 4.0 * g.delta2;
}

/// The stencil half-width that covers every candidate within `rho` (<= the reach radius the
/// grid was laid for, where the answer is `reach`), under the same rounding bounds as lay_grid:
/// two points whose computed squared distance is below rho^2 differ by less than T = (rho (1 +
/// 8 eps) + eps L / 2) / side + 2 delta2 cell coordinates; each term is doubled here against the
/// rounding of this computation, and the answer is ceil of that, in [1, reach]. Lets a point with
/// a small radius scan fewer cells than the grid's radius needs.
template <int Dim>
[[nodiscard]] inline int stencil_reach(const GridGeometry<Dim>& g, double rho) noexcept {
  const double t = stencil_span(g, rho);
  if (!(t < g.reach))
    return g.reach;
  return std::max(1, static_cast<int>(std::ceil(t)));
}

/// The cell coordinate of x on axis k, computed in double: INT((x - lower) * inv_side),
/// clamped into the grid, on periodic axes too: a point in [lower + L, upper) (float rounding
/// of L, or of x - lower) stays in the last cell, at most eps L beyond its face. That keeps
/// every cell's particles inside it up to rounding (sorted-cells' per-range images rely on it,
/// cell_ranges in src/search/cell_scan.cpp), and the stencil stays exact: the point's periodic
/// image lies within eps L below the first cell, a shift the grid's margins (lay_grid) cover.
template <int Dim>
[[nodiscard]] inline std::int64_t cell_coordinate(const GridGeometry<Dim>& g, int k,
                                                  double x) noexcept {
  const auto axis = static_cast<std::size_t>(k);
  const auto ix = static_cast<std::int64_t>((x - g.lower[axis]) * g.axis_inv_side[axis]);
  return std::clamp<std::int64_t>(ix, 0, g.n_axis[axis] - 1);
}

/// Lays cells of side >= requested_side over the box [lower, upper] and picks the stencil
/// half-width m = ceil(reach_radius / requested_side) such that any two points whose squared
/// distance computed in a precision with unit roundoff `eps_real` is below reach_radius^2 lie at
/// most m cells apart on every axis, cell coordinates being computed in double as
/// INT((x - lower) * inv_side). The side may exceed the request by a relative O(eps) for that
/// (see docs/design.md, "Exactness of the cell methods under rounding"). Throws ResourceLimit
/// when m would exceed 1000.
/// On a periodic axis the box [lower, upper) is cut into n = floor(L / side) cells of side
/// L / n (at least one cell), which is never below the side an open axis gets.
template <int Dim>
GridGeometry<Dim> lay_grid(const std::array<double, std::size_t{Dim}>& lower,
                           const std::array<double, std::size_t{Dim}>& upper, double requested_side,
                           double reach_radius, double eps_real,
                           const std::array<bool, std::size_t{Dim}>& periodic = {});

/// Checks that every particle lies in the domain's box: [lower, upper] on an open axis,
/// [lower, upper) on a periodic one. Throws InvalidInput naming the first particle outside, its
/// coordinate, the axis and the interval. Does nothing without a box. Shared by every method.
template <int Dim, std::floating_point Real>
void check_in_domain(const Positions<Dim, Real>& positions, const Domain<Dim, Real>& domain);

/// Checks a radius per point (Positions::radii, already checked finite and >= 0 by
/// check_positions) against the search: InvalidParameter for a method that takes none
/// (accepts_radii) or for half lists with an asymmetric rule, InvalidInput naming the first
/// particle whose radius exceeds params.radius. Does nothing without radii. Shared by every
/// method.
template <int Dim, std::floating_point Real>
void check_radii(const Positions<Dim, Real>& positions, const SearchParams<Dim, Real>& params);

/// The bounds of a fixed box in double, after check_in_domain. Shared by every grid that
/// accepts a fixed box.
template <int Dim, std::floating_point Real>
void fixed_domain_bounds(const Positions<Dim, Real>& positions, const Domain<Dim, Real>& domain,
                         std::array<double, std::size_t{Dim}>& lower,
                         std::array<double, std::size_t{Dim}>& upper);

}  // namespace sphns::detail
