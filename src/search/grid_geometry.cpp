#include "sphns/search/detail/grid_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "sphns/core/error.hpp"
#include "sphns/core/instantiate.hpp"

namespace sphns::detail {

template <int Dim>
GridGeometry<Dim> lay_grid(const std::array<double, std::size_t{Dim}>& lower,
                           const std::array<double, std::size_t{Dim}>& upper, double requested_side,
                           double reach_radius, double eps_real,
                           const std::array<bool, std::size_t{Dim}>& periodic) {
  GridGeometry<Dim> g;
  g.lower = lower;
  g.upper = upper;
  // With delta1 bounding how far a pair's true axis distance may exceed the reach while its
  // computed squared distance is below reach^2, and delta2 the absolute error of a computed
  // cell coordinate, two such points differ by less than T = reach (1 + delta1) / side +
  // 2 delta2 cell coordinates, hence by at most ceil(T) cells. side >= reach (1 + delta1) /
  // (m - 2 delta2) makes T <= m, also when the side divides the reach exactly.
  // Periodic axes add two errors (docs/design.md, "Periodic domains"): the wrapped displacement
  // fl(fl(x_j - x_i) -+ L) is off by up to eps_real L / 2 (x_j - x_i rounds at the scale of L,
  // the subtraction of L is exact), which delta1 absorbs relative to the reach; and the grid's
  // period upper - lower may differ from the contract's L by the rounding of lower + L in double,
  // shifting the image of a cell by up to eps_d |bound| / side, which delta2 absorbs.
  double extent = 0, period = 0, far = 0;
  for (int k = 0; k < Dim; ++k) {
    if (!std::isfinite(upper[k] - lower[k])) {
      // Cell coordinates (x - lower) / side would overflow: no grid of any cell size fits.
      std::ostringstream s;
      s.precision(17);
      s << "cell grid: the box around the points, [" << lower[k] << ", " << upper[k] << "] on axis "
        << k << ", is wider than the largest double; no grid of cells of side " << requested_side
        << " (or any other: the cell count would be infinite) can be laid "
        << "over it (brute-force and verlet-list need no grid)";
      throw ResourceLimit(s.str());
    }
    extent = std::max(extent, upper[k] - lower[k]);
    if (periodic[k]) {
      period = std::max(period, upper[k] - lower[k]);
      far = std::max({far, std::abs(lower[k]), std::abs(upper[k])});
    }
  }
  const double t = reach_radius / requested_side;
  const double m = std::max(1.0, std::ceil(t * (1.0 - 1e-12)));
  if (m > 1000) {
    std::ostringstream s;
    s << "cell grid: cell side " << requested_side << " is " << t
      << " times smaller than the search radius " << reach_radius
      << "; the stencil would span more than 1000 cells each way";
    throw ResourceLimit(s.str());
  }
  const double eps_d = std::numeric_limits<double>::epsilon();
  const double delta1 = 8.0 * eps_real + eps_real * period / reach_radius;
  const double delta2 = 4.0 * eps_d * (2.0 + (extent + far) / requested_side);
  double side = std::max(requested_side, reach_radius * (1.0 + delta1) / (m - 2.0 * delta2));
  side *= 1.0 + 4.0 * eps_d;
  g.side = side;
  g.inv_side = 1.0 / side;
  g.reach = static_cast<int>(m);
  g.eps_real = eps_real;
  g.period = period;
  g.delta2 = delta2;
  g.cells = 1;
  g.periodic = periodic;
  for (int k = 0; k < Dim; ++k) {
    double per_axis = std::floor((upper[k] - lower[k]) * g.inv_side) + 1.0;
    g.axis_inv_side[k] = g.inv_side;
    if (periodic[k]) {
      const double length = upper[k] - lower[k];
      per_axis = std::max(1.0, std::floor(length / side));
      while (per_axis > 1 && length / per_axis < side)  // rounding of the division
        per_axis -= 1;
      g.axis_inv_side[k] = per_axis / length;
    }
    g.n_axis[k] = static_cast<std::int64_t>(std::min(per_axis, 9.0e18));
    g.cells *= per_axis;
  }
  return g;
}

template <int Dim, std::floating_point Real>
void check_in_domain(const Positions<Dim, Real>& positions, const Domain<Dim, Real>& domain) {
  if (!domain.box)
    return;
  const std::size_t n = positions.size();
  for (int k = 0; k < Dim; ++k) {
    const Real lo = domain.box->lower[k], hi = domain.box->upper[k];
    const bool wraps = domain.periodic[k];
    const AxisView<Real> x = positions.coord[k];
    for (std::size_t i = 0; i < n; ++i) {
      if (x[i] < lo || x[i] > hi || (wraps && x[i] == hi)) {
        std::ostringstream s;
        s.precision(std::numeric_limits<Real>::max_digits10);
        s << "particle " << i << " lies outside the domain: coordinate " << x[i] << " on axis " << k
          << " is not in [" << lo << ", " << hi << (wraps ? ") (periodic axis: wrap it)" : "]");
        throw InvalidInput(s.str());
      }
    }
  }
}

template <int Dim, std::floating_point Real>
void fixed_domain_bounds(const Positions<Dim, Real>& positions, const Domain<Dim, Real>& domain,
                         std::array<double, std::size_t{Dim}>& lower,
                         std::array<double, std::size_t{Dim}>& upper) {
  check_in_domain(positions, domain);
  for (int k = 0; k < Dim; ++k) {
    lower[k] = domain.box->lower[k];
    upper[k] = domain.box->upper[k];
    // The grid's period is the contract's L, computed in Real (MinimumImage), so that cells
    // and the wrapped distance agree on where the seam is.
    if (domain.periodic[k])
      upper[k] = lower[k] + double(Real(domain.box->upper[k] - domain.box->lower[k]));
  }
}

#define SPHNS_INST(D, R)                                                               \
  template void check_in_domain<D, R>(const Positions<D, R>&, const Domain<D, R>&);    \
  template void fixed_domain_bounds<D, R>(const Positions<D, R>&, const Domain<D, R>&, \
                                          std::array<double, D>&, std::array<double, D>&);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

template GridGeometry<2> lay_grid<2>(const std::array<double, 2>&, const std::array<double, 2>&,
                                     double, double, double, const std::array<bool, 2>&);
template GridGeometry<3> lay_grid<3>(const std::array<double, 3>&, const std::array<double, 3>&,
                                     double, double, double, const std::array<bool, 3>&);

}  // namespace sphns::detail
