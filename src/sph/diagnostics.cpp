#include "sphns/sph/diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "sphns/core/error.hpp"
#include "sphns/core/text.hpp"

#include "sphns/core/instantiate.hpp"

namespace sphns {

template <int Dim, std::floating_point Real>
FlowDiagnostics measure_flow(const ParticleSet<Dim, Real>& p, double particle_mass,
                             double reference_density, double spacing) {
  FlowDiagnostics d;
  d.fluid = p.n_fluid;
  double ke2 = 0;
  bool any = false;
  for (std::size_t i = 0; i < p.n_fluid; ++i) {
    const double x = p.position[0][i];
    const double z = p.position[Dim - 1][i];
    d.front = any ? std::max(d.front, x) : x;
    any = true;
    if (x < 2 * spacing)
      d.residual_height = std::max(d.residual_height, z);
    double v2 = 0;
    for (int k = 0; k < Dim; ++k)
      v2 += double(p.velocity[k][i]) * double(p.velocity[k][i]);
    ke2 += v2;
    d.max_speed = std::max(d.max_speed, std::sqrt(v2));
    d.max_density_error =
        std::max(d.max_density_error, std::abs(double(p.density[i]) / reference_density - 1.0));
  }
  d.kinetic_energy = 0.5 * particle_mass * ke2;
  return d;
}

template <std::floating_point Real>
TaylorGreenErrors measure_taylor_green(const ParticleSet<2, Real>& p, const TaylorGreenFlow& flow,
                                       double time) {
  TaylorGreenErrors e;
  e.exact_max_speed = flow.max_speed(time);
  double error = 0, norm = 0;
  for (std::size_t i = 0; i < p.n_fluid; ++i) {
    const double u = p.velocity[0][i], v = p.velocity[1][i];
    const auto exact = flow.velocity_at(p.position[0][i], p.position[1][i], time);
    e.max_speed = std::max(e.max_speed, std::hypot(u, v));
    error += std::hypot(u - exact[0], v - exact[1]);
    norm += std::hypot(exact[0], exact[1]);
  }
  e.l1_velocity_error = norm > 0 ? error / norm : 0;
  return e;
}

template <std::floating_point Real>
PoiseuilleErrors measure_poiseuille(const ParticleSet<2, Real>& p, const PoiseuilleFlow& flow,
                                    double time) {
  PoiseuilleErrors e;
  e.exact_max_velocity = flow.velocity_at(0.5 * flow.gap, time);
  double error = 0, norm = 0;
  for (std::size_t i = 0; i < p.n_fluid; ++i) {
    const double u = p.velocity[0][i], v = p.velocity[1][i];
    const double exact = flow.velocity_at(p.position[1][i], time);
    e.max_velocity = std::max(e.max_velocity, u);
    error += (u - exact) * (u - exact) + v * v;
    norm += exact * exact;
  }
  e.l2_error = norm > 0 ? std::sqrt(error / norm) : 0;
  return e;
}

template <int Dim, std::floating_point Real>
WallPressureSensors<Dim, Real>::WallPressureSensors(const ParticleSet<Dim, Real>& p,
                                                    std::vector<Sensor> sensors, double radius)
    : sensors_(std::move(sensors)) {
  for (const Sensor& s : sensors_) {
    std::vector<std::size_t> members;
    for (std::size_t b = 0; b < p.n_boundary(); ++b) {
      double r2 = 0;
      for (int k = 0; k < Dim; ++k) {
        const double d = double(p.position[k][p.n_fluid + b]) - s.position[k];
        r2 += d * d;
      }
      if (r2 < radius * radius)
        members.push_back(b);
    }
    if (members.empty()) {
      throw InvalidParameter("output.sensors: sensor " + s.name +
                             " has no wall particle within output.sensor_radius = " +
                             shortest(radius) + " m (put it on a wall face)");
    }
    members_.push_back(std::move(members));
  }
}

template <int Dim, std::floating_point Real>
std::vector<double> WallPressureSensors<Dim, Real>::read(const ParticleSet<Dim, Real>& p) const {
  std::vector<double> out;
  for (const auto& members : members_) {
    double sum = 0;
    for (const std::size_t b : members)
      sum += p.pressure[p.n_fluid + b];
    out.push_back(sum / double(members.size()));
  }
  return out;
}

#define SPHNS_INST(D, R)                                                                         \
  template FlowDiagnostics measure_flow<D, R>(const ParticleSet<D, R>&, double, double, double); \
  template class WallPressureSensors<D, R>;
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST
template TaylorGreenErrors measure_taylor_green<float>(const ParticleSet<2, float>&,
                                                       const TaylorGreenFlow&, double);
template TaylorGreenErrors measure_taylor_green<double>(const ParticleSet<2, double>&,
                                                        const TaylorGreenFlow&, double);
template PoiseuilleErrors measure_poiseuille<float>(const ParticleSet<2, float>&,
                                                    const PoiseuilleFlow&, double);
template PoiseuilleErrors measure_poiseuille<double>(const ParticleSet<2, double>&,
                                                     const PoiseuilleFlow&, double);

}  // namespace sphns
