#include "sphns/cases/periodic_flows.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "sphns/core/error.hpp"
#include "sphns/core/text.hpp"

namespace sphns {

void PeriodicCellGeometry::validate() const {
  const auto fail = [](const std::string& what) {
    throw InvalidParameter("periodic cell: " + what);
  };
  if (!std::isfinite(length) || length <= 0)
    fail("length must be finite and > 0 (got " + shortest(length) + ")");
  if (!std::isfinite(spacing) || spacing <= 0)
    fail("spacing must be finite and > 0 (got " + shortest(spacing) + ")");
  const double n = length / spacing;
  if (n > 1e5 || std::abs(n - std::round(n)) > 1e-6 * n) {
    fail("length / spacing = " + shortest(n) +
         " must be a whole number below 1e5 (the lattice must close over the period)");
  }
  if (std::round(n) < 6)
    fail("needs at least 6 particles across (rc = 2.6 d0 must be below half the box)");
  if (wall_layers < 1 || wall_layers > 8)
    fail("wall_layers must be in [1, 8] (got " + std::to_string(wall_layers) + ")");
}

long PeriodicCellGeometry::particles_per_side() const {
  return std::lround(length / spacing);
}

namespace {
// The n x n fluid lattice of the cell, in column order.
template <std::floating_point Real>
PointCloud<2, Real> cell_lattice(const PeriodicCellGeometry& g) {
  g.validate();
  const long n = g.particles_per_side();
  PointCloud<2, Real> cloud;
  for (long i = 0; i < n; ++i)
    for (long j = 0; j < n; ++j)
      cloud.push_back({static_cast<Real>((double(i) + 0.5) * g.spacing),
                       static_cast<Real>((double(j) + 0.5) * g.spacing)});
  cloud.n_moving = cloud.size();
  return cloud;
}
}  // namespace

template <std::floating_point Real>
PointCloud<2, Real> make_taylor_green_box(const PeriodicCellGeometry& g) {
  return cell_lattice<Real>(g);
}

template <std::floating_point Real>
PointCloud<2, Real> make_poiseuille_channel(const PeriodicCellGeometry& g) {
  PointCloud<2, Real> cloud = cell_lattice<Real>(g);
  const long n = g.particles_per_side();
  const double d = g.spacing;
  for (int l = 0; l < g.wall_layers; ++l) {
    const double below = -(double(l) + 0.5) * d, above = g.length + (double(l) + 0.5) * d;
    for (long i = 0; i < n; ++i) {
      const Real x = static_cast<Real>((double(i) + 0.5) * d);
      cloud.push_back({x, static_cast<Real>(below)});
      cloud.push_back({x, static_cast<Real>(above)});
    }
  }
  return cloud;
}

double TaylorGreenFlow::decay_rate() const noexcept {
  return 8 * std::numbers::pi * std::numbers::pi * viscosity / (length * length);
}

std::array<double, 2> TaylorGreenFlow::velocity_at(double x, double y, double t) const noexcept {
  const double k = 2 * std::numbers::pi / length;
  const double a = velocity * std::exp(-decay_rate() * t);
  return {-a * std::cos(k * x) * std::sin(k * y), a * std::sin(k * x) * std::cos(k * y)};
}

double TaylorGreenFlow::kinematic_pressure_at(double x, double y, double t) const noexcept {
  const double k = 4 * std::numbers::pi / length;
  const double a = velocity * std::exp(-decay_rate() * t);
  return -0.25 * a * a * (std::cos(k * x) + std::cos(k * y));
}

double TaylorGreenFlow::max_speed(double t) const noexcept {
  return velocity * std::exp(-decay_rate() * t);
}

double PoiseuilleFlow::velocity_at(double y, double t) const noexcept {
  if (t <= 0)
    return 0;  // from rest (the series converges slowly there, to 0)
  const double pi = std::numbers::pi, L = gap, nu = viscosity, F = acceleration;
  double u = F * y * (L - y) / (2 * nu);
  const double floor = 1e-15 * max_velocity();
  // Terms decrease in magnitude with n (both factors do): stop at the first negligible one.
  for (int n = 0; n < 1000000; ++n) {
    const double m = 2.0 * n + 1;
    const double amplitude = 4 * F * L * L / (nu * pi * pi * pi * m * m * m) *
                             std::exp(-m * m * pi * pi * nu * t / (L * L));
    if (amplitude < floor)
      break;
    u -= amplitude * std::sin(pi * y * m / L);
  }
  return u;
}

double PoiseuilleFlow::max_velocity() const noexcept {
  return acceleration * gap * gap / (8 * viscosity);
}

template PointCloud<2, float> make_taylor_green_box<float>(const PeriodicCellGeometry&);
template PointCloud<2, double> make_taylor_green_box<double>(const PeriodicCellGeometry&);
template PointCloud<2, float> make_poiseuille_channel<float>(const PeriodicCellGeometry&);
template PointCloud<2, double> make_poiseuille_channel<double>(const PeriodicCellGeometry&);

}  // namespace sphns
