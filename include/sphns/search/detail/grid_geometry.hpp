#pragma once
/// \file
/// Internal: laying a regular grid so that a fixed stencil is exact under rounding. Shared by
/// the paper's SparseCellGrid and the sorted-cells method.

#include <array>
#include <concepts>
#include <cstdint>

#include "sphns/search/params.hpp"
#include "sphns/search/positions.hpp"

namespace sphns::detail {

template <int Dim>
struct GridGeometry {
  std::array<double, Dim> lower{}, upper{};
  std::array<std::int64_t, Dim> n_axis{};  ///< Cells per axis.
  double side = 0, inv_side = 0;           ///< Cell side actually used, and its inverse.
  int reach = 1;                           ///< Stencil half-width m in cells.
  double cells = 0;                        ///< Product of n_axis (as double: may overflow ints).
};

/// Lays cells of side >= requested_side over the box [lower, upper] and picks the stencil
/// half-width m = ceil(reach_radius / requested_side) such that any two points whose squared
/// distance computed in a precision with unit roundoff `eps_real` is below reach_radius^2 lie at
/// most m cells apart on every axis, cell coordinates being computed in double as
/// INT((x - lower) * inv_side). The side may exceed the request by a relative O(eps) for that
/// (see docs/design.md, "Exactness of the cell methods under rounding"). Throws ResourceLimit
/// when m would exceed 1000.
/// The bounds of a fixed domain in double, after checking that every particle lies in it
/// (faces included). Throws InvalidInput naming the first particle outside, its coordinate and
/// the domain's extent on that axis. Shared by every grid that accepts a fixed domain.
template <int Dim, std::floating_point Real>
void fixed_domain_bounds(const Positions<Dim, Real>& positions, const Box<Dim, Real>& domain,
                         std::array<double, Dim>& lower, std::array<double, Dim>& upper);

template <int Dim>
GridGeometry<Dim> lay_grid(const std::array<double, Dim>& lower,
                           const std::array<double, Dim>& upper, double requested_side,
                           double reach_radius, double eps_real);

}  // namespace sphns::detail
