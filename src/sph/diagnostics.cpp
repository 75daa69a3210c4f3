#include "sphns/sph/diagnostics.hpp"

#include <algorithm>
#include <cmath>

#include "../search/instantiate.hpp"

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

#define SPHNS_INST(D, R) \
  template FlowDiagnostics measure_flow<D, R>(const ParticleSet<D, R>&, double, double, double);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
