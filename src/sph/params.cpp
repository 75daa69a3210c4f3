#include "sphns/sph/params.hpp"

#include <cmath>
#include <sstream>

#include "sphns/core/error.hpp"
#include "sphns/sph/hydrostatic.hpp"

namespace sphns {

namespace {
[[noreturn]] void bad(const std::string& prefix, const char* key, const std::string& what,
                      double value) {
  std::ostringstream s;
  s << prefix << key << ": " << what << " (got " << value << ")";
  throw InvalidParameter(s.str());
}
void positive(const std::string& prefix, const char* key, double v) {
  if (!std::isfinite(v) || v <= 0)
    bad(prefix, key, "must be finite and > 0", v);
}
void non_negative(const std::string& prefix, const char* key, double v) {
  if (!std::isfinite(v) || v < 0)
    bad(prefix, key, "must be finite and >= 0", v);
}
}  // namespace

void SphParams::validate(const std::string& prefix) const {
  positive(prefix, "smoothing_length", smoothing_length);
  positive(prefix, "particle_mass", particle_mass);
  positive(prefix, "density", density);
  non_negative(prefix, "gravity", gravity);
  positive(prefix, "sound_speed", sound_speed);
  if (!std::isfinite(shifting) || shifting < 0 || shifting > 100)
    bad(prefix, "shifting", "must be in [0, 100]", shifting);
  if (!std::isfinite(background_pressure))
    bad(prefix, "background_pressure", "must be finite", background_pressure);
  for (const double a : body_acceleration) {
    if (!std::isfinite(a))
      bad(prefix, "body_acceleration", "must be finite", a);
  }
  non_negative(prefix, "viscosity", viscosity);
  non_negative(prefix, "eta2_factor", eta2_factor);
  positive(prefix, "kinematic_viscosity", kinematic_viscosity);
  if (!std::isfinite(delta) || delta < 0 || delta > 1)
    bad(prefix, "delta", "must be in [0, 1]", delta);
  // Fourtakas' hydrostatic density difference rho0 ((1 + x)^(1/7) - 1), x = rho0 g z_ij / B,
  // is a binomial series in x (HydrostaticDifference) over the support, |z_ij| < 2h, where
  // |x| <= 14 g h / c0^2; the series is kept to |x| <= hydrostatic_max_x = 0.25 (c0 = 10
  // sqrt(g H) gives ~1e-3).
  if (density_diffusion == DensityDiffusion::fourtakas &&
      !(14 * gravity * smoothing_length <= hydrostatic_max_x * sound_speed * sound_speed)) {
    bad(prefix, "density_diffusion",
        "fourtakas needs c0^2 >= 56 g h (the hydrostatic correction's series over 2h)",
        sound_speed);
  }
  if (!std::isfinite(xsph) || xsph < 0 || xsph > 1) {
    bad(prefix, "xsph", "must be in [0, 1]", xsph);
  }
  if (shepard_every < 0)
    bad(prefix, "shepard_every", "must be >= 0", shepard_every);
  if (reorder_every < 0)
    bad(prefix, "reorder_every", "must be >= 0", reorder_every);
  if (threads < 0)
    bad(prefix, "threads", "must be >= 0", threads);
  non_negative(prefix, "repulsion_strength", repulsion_strength);
  positive(prefix, "repulsion_radius", repulsion_radius);
  if (repulsion_p1 <= repulsion_p2 || repulsion_p2 < 1 || repulsion_p1 > 32) {
    bad(prefix, "repulsion_p1", "exponents must satisfy 1 <= repulsion_p2 < repulsion_p1 <= 32",
        repulsion_p1);
  }
  if (repulsion_radius > 2 * smoothing_length) {
    bad(prefix, "repulsion_radius", "must not exceed the kernel support 2h", repulsion_radius);
  }
}

void TimeParams::validate(const std::string& prefix) const {
  positive(prefix, "step", step);
  non_negative(prefix, "end", end);
  if (!std::isfinite(cfl) || cfl <= 0 || cfl > 1)
    bad(prefix, "cfl", "must be in (0, 1]", cfl);
  non_negative(prefix, "max_step", max_step);
}

}  // namespace sphns
