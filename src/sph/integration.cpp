// The time integration: one predictor-corrector step (Monaghan 1989, as in SPHysics) with its
// variable step size, the rates of a stage, the equation of state, the Shepard filter,
// shifting, periodic wrapping and the lost particles' check.
#include "sphns/sph/solver.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "solver_detail.hpp"
#include "sphns/core/instantiate.hpp"
#include "sphns/core/stopwatch.hpp"
#include "sphns/sph/kernel.hpp"

namespace sphns {

using detail::pair_displacement;
using detail::team_size;
using detail::where;

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::shift_particles(Real dt) {
  // Fickian particle shifting (Lind et al. 2012): dr_i = -A h U dt grad C_i, grad C_i of the
  // corrector stage (shift_, zero near a free surface), U the largest fluid speed (the velocity
  // scale of Xu et al. 2009). Skillen et al.'s local |v_i| (DualSPHysics') vanishes at the
  // stagnation points, where a strained lattice needs it most: with it the Taylor-Green vortex
  // still broke up at t = 0.15 s (docs/validation.md). Positions only: velocities and
  // densities are not re-interpolated.
  const Real coef = static_cast<Real>(sph_.shifting * sph_.smoothing_length) * dt;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(particles_.n_fluid);
  auto& part = particles_;
  const int team = team_size(sph_.threads);
  Real max_v2 = 0;  // an exact reduction: the same for every thread count
#pragma omp parallel for schedule(static) num_threads(team) reduction(max : max_v2)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    Real v2 = 0;
    for (int k = 0; k < Dim; ++k)
      v2 += part.velocity[k][i] * part.velocity[k][i];
    max_v2 = std::max(max_v2, v2);
  }
  if (distribution_)
    max_v2 = static_cast<Real>(distribution_->max(double(max_v2)));  // exact, as above
  const Real d = coef * std::sqrt(max_v2);
#pragma omp parallel for schedule(static) num_threads(team)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    for (int k = 0; k < Dim; ++k)
      part.position[k][i] -= d * shift_[k][i];
  }
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::wrap_positions(std::array<std::vector<Real>, Dim>& pos,
                                       std::size_t count) const {
  if (!image_.any)
    return;
  for (int k = 0; k < Dim; ++k) {
    if (!domain_.periodic[k])
      continue;
    const Real lo = domain_.box.lower[k], hi = domain_.box.upper[k], length = image_.length[k];
    Real* x = pos[k].data();
    for (std::size_t i = 0; i < count; ++i) {
      // A step moves a particle far less than L: one wrap, then a guard for x + L rounding
      // up to `hi` (the search wants [lower, upper)).
      if (x[i] >= hi)
        x[i] -= length;
      else if (x[i] < lo)
        x[i] += length;
      if (x[i] >= hi || x[i] < lo)
        x[i] = lo;
    }
  }
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::update_pressure(const std::vector<Real>& rho, std::vector<Real>& prs,
                                        std::vector<Real>& sound, std::vector<Real>& p_rho2) const {
  // Tait equation (Monaghan 1994): p = B ((rho/rho0)^7 - 1), B = c0^2 rho0 / 7; the sound speed
  // c = sqrt(dp/drho) = c0 (rho/rho0)^3.
  const Real rho0 = static_cast<Real>(sph_.density);
  const Real inv_rho0 = Real(1) / rho0;
  const Real c0 = static_cast<Real>(sph_.sound_speed);
  const Real b = c0 * c0 * rho0 / Real(7);
  const Real background = static_cast<Real>(sph_.background_pressure);
  // Ghosts too: from their owners' densities, with the owners' operations.
  const std::ptrdiff_t fe = static_cast<std::ptrdiff_t>(particles_.fluid_end());
  const int team = team_size(sph_.threads);
#pragma omp parallel for schedule(static) num_threads(team)
  for (std::ptrdiff_t i = 0; i < fe; ++i) {
    const Real ratio = rho[i] * inv_rho0;
    const Real r3 = ratio * ratio * ratio;
    prs[i] = b * (r3 * r3 * ratio - Real(1)) + background;
    sound[i] = c0 * r3;
    p_rho2[i] = prs[i] / (rho[i] * rho[i]);  // per particle, not per pair
  }
}

template <int Dim, std::floating_point Real>
template <class Kernel>
void Solver<Dim, Real>::shepard_filter(const Kernel& kernel) {
  // Zeroth-order (Shepard) density reinitialisation: rho_i = sum_j m W_ij / sum_j (m/rho_j) W_ij
  // over the fluid particles j within the support, i included (Colagrossi & Landrini 2003).
  const std::size_t nf = particles_.n_fluid, fe = particles_.fluid_end();
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(nf);
  const auto& pos = particles_.position;
  const auto& rho = particles_.density;
  const Index* indices = list_.indices.data();
  const std::size_t* offsets = list_.offsets.data();
  const Real w0 = kernel.value(Real(0));
  // Buffered lists hold pairs beyond the support: skipped by the search's own test.
  const Real support2 = static_cast<Real>(4.0 * sph_.smoothing_length * sph_.smoothing_length);
  const int team = team_size(sph_.threads);
#pragma omp parallel for schedule(static) num_threads(team)
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    Real num = w0;           // m W_ii / m
    Real den = w0 / rho[i];  // (m / rho_i) W_ii / m
    std::array<Real, Dim> xi, dx;
    for (int k = 0; k < Dim; ++k)
      xi[k] = pos[k][i];
    for (std::size_t e = offsets[i]; e < offsets[i + 1]; ++e) {
      const Index j = indices[e];
      if (j >= fe)
        continue;
      const Real r2 = pair_displacement<true, Dim, Real>(xi, pos, j, image_, dx);
      if (r2 >= support2)
        continue;
      const Real w = kernel.value(std::sqrt(r2));
      num += w;
      den += w / rho[j];
    }
    predicted_.density[i] = num / den;
  }
  std::copy_n(predicted_.density.begin(), nf, particles_.density.begin());
  if (distribution_) {
    std::vector<Real>* filtered[] = {&particles_.density};
    distribution_->refresh_ghosts(filtered);
  }
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::evaluate_rates(const StageFields& y) {
  const Real h = static_cast<Real>(sph_.smoothing_length);
  bool body = false;
  for (const double a : sph_.body_acceleration)
    body = body || a != 0;
  const bool dummy = sph_.boundary == BoundaryModel::dummy;
  const bool extended = sph_.viscosity_model != ViscosityModel::artificial ||
                        sph_.density_diffusion != DensityDiffusion::none || dummy || image_.any ||
                        body || sph_.shifting > 0;
  const Stopwatch pair_loop_time;
  const auto run = [&](const auto& kernel) {
    if (dummy)
      extrapolate_walls(kernel, y);
    if (sph_.simd_pair_loop && simd_pair_loop(y, extended, team_size(sph_.threads)))
      return;
    if (extended) {
      pair_loop<true>(kernel, y);
    } else {
      pair_loop<false>(kernel, y);
    }
  };
  if (sph_.kernel == KernelKind::cubic_spline) {
    run(CubicSplineKernel<Dim, Real>(h));
  } else {
    run(WendlandC2Kernel<Dim, Real>(h));
  }
  timers_.pair_loop += pair_loop_time.seconds();
}

template <int Dim, std::floating_point Real>
typename Solver<Dim, Real>::Rates Solver<Dim, Real>::rates() {
  find_neighbours(particles_.position);
  update_pressure(particles_.density, particles_.pressure, sound_, p_rho2_);
  evaluate_rates(current());
  return Rates{accel_, drho_};
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::step(double max_dt) {
  const Stopwatch step_time;
  observer_seconds_ = 0;
  if (distribution_)
    begin_distributed_step();
  const std::size_t nf = particles_.n_fluid;
  if (sph_.reorder_every > 0 && steps_ % static_cast<std::uint64_t>(sph_.reorder_every) == 0) {
    // Counted as search time: it serves the search and the pair loops, like the paper's cell
    // maintenance.
    const Stopwatch reorder_time;
    reorder_particles(0, nf);
    timers_.search += reorder_time.seconds();
  }
  // Stage 1: rates at y^n.
  find_neighbours(particles_.position);
  if (sph_.shepard_every > 0 && steps_ > 0 &&
      steps_ % static_cast<std::uint64_t>(sph_.shepard_every) == 0) {
    const Real h = static_cast<Real>(sph_.smoothing_length);
    if (sph_.kernel == KernelKind::cubic_spline) {
      shepard_filter(CubicSplineKernel<Dim, Real>(h));
    } else {
      shepard_filter(WendlandC2Kernel<Dim, Real>(h));
    }
  }
  // Sound speeds of y^n (pressures are kept consistent with densities after every step).
  update_pressure(particles_.density, particles_.pressure, sound_, p_rho2_);
  evaluate_rates(current());
  const double dt = std::min(time_params_.variable ? variable_step() : time_params_.step, max_dt);
  dt_next_ = dt;
  predict(static_cast<Real>(0.5 * dt));
  // Stage 2: rates at y*; corrector y^{n+1} = y^n + dt F(y*).
  find_neighbours(predicted_.position);
  evaluate_rates(predicted_.fields());
  correct(static_cast<Real>(dt));
  ++steps_;
  // A fixed step's time is steps * dt (no drift from summing rounded steps).
  time_ = time_params_.variable ? time_ + dt : double(steps_) * time_params_.step;
  timers_.total += step_time.seconds() - observer_seconds_;
  observer_seconds_ = 0;
  const Stopwatch check_time;
  remove_lost_and_check();
  timers_.total += check_time.seconds();
}

// Monaghan & Kos (1999): dt = cfl min(dt_f, dt_cv) over the fluid, from the rates of y^n, within
// the viscous bound and time.max_step.
template <int Dim, std::floating_point Real>
double Solver<Dim, Real>::variable_step() const {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(particles_.n_fluid);
  const double hd = sph_.smoothing_length;
  double dt_min = std::numeric_limits<double>::infinity();
#pragma omp parallel for schedule(static) num_threads(team_size(sph_.threads)) reduction(min \
                                                                                         : dt_min)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    double a2 = 0;
    for (int k = 0; k < Dim; ++k)
      a2 += double(accel_[k][i]) * double(accel_[k][i]);
    const double dt_f =
        a2 > 0 ? std::sqrt(hd / std::sqrt(a2)) : std::numeric_limits<double>::infinity();
    const double dt_cv = hd / (double(sound_[i]) + double(max_mu_[i]));
    dt_min = std::min(dt_min, std::min(dt_f, dt_cv));
  }
  if (distribution_)
    dt_min = distribution_->min(dt_min);  // exact: a minimum is the same in any order
  double dt = std::min(time_params_.cfl * dt_min, viscous_step_bound());
  if (time_params_.max_step > 0)
    dt = std::min(dt, time_params_.max_step);
  if (!std::isfinite(dt))
    dt = time_params_.max_step > 0 ? time_params_.max_step : 1e-4;
  return dt;
}

// Predictor: y* = y^n + dt/2 F(y^n) (`half` = dt / 2), wrapped, the ghosts of y* refreshed
// from their owners, and y*'s pressures.
template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::predict(Real half) {
  const std::size_t nf = particles_.n_fluid;
  const auto n = static_cast<std::ptrdiff_t>(nf);
  const auto& part = particles_;
  auto& y = predicted_;
#pragma omp parallel for schedule(static) num_threads(team_size(sph_.threads))
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    for (int k = 0; k < Dim; ++k) {
      y.position[k][i] = part.position[k][i] + half * drift_[k][i];
      y.velocity[k][i] = part.velocity[k][i] + half * accel_[k][i];
    }
    y.density[i] = part.density[i] + half * drho_[i];
  }
  wrap_positions(y.position, nf);
  if (distribution_) {
    // The ghosts of y*, as their owners computed (and wrapped) them.
    check_halo_margin();
    std::vector<Real>* predicted[2 * Dim + 1];
    for (int k = 0; k < Dim; ++k) {
      predicted[2 * k] = &y.position[k];
      predicted[2 * k + 1] = &y.velocity[k];
    }
    predicted[2 * Dim] = &y.density;
    distribution_->refresh_ghosts(predicted);
  }
  update_pressure(y.density, y.pressure, y.sound, y.p_rho2);
}

// Corrector: y^{n+1} = y^n + dt F(y*) (`full` = dt), shifted, wrapped, with its pressures.
template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::correct(Real full) {
  const std::size_t nf = particles_.n_fluid;
  const auto n = static_cast<std::ptrdiff_t>(nf);
  auto& part = particles_;
#pragma omp parallel for schedule(static) num_threads(team_size(sph_.threads))
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    for (int k = 0; k < Dim; ++k) {
      part.position[k][i] += full * drift_[k][i];
      part.velocity[k][i] += full * accel_[k][i];
    }
    part.density[i] += full * drho_[i];
  }
  if (sph_.shifting > 0)
    shift_particles(full);
  wrap_positions(part.position, nf);
  update_pressure(part.density, part.pressure, sound_, p_rho2_);
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::remove_lost_and_check() {
  auto& part = particles_;
  const std::size_t nf = part.n_fluid;
  // A non-finite field anywhere is a blow-up: stop before it spreads.
  std::string bad;
  for (std::size_t i = 0; i < nf && bad.empty(); ++i) {
    bool finite = std::isfinite(part.density[i]) && part.density[i] > 0;
    for (int k = 0; k < Dim; ++k) {
      finite = finite && std::isfinite(part.position[k][i]) && std::isfinite(part.velocity[k][i]);
    }
    if (!finite) {
      bad = "the run blew up at " + where(steps_, time_) + ": fluid particle " +
            std::to_string(part.id[i]) +
            " has a non-finite or non-positive field (try a smaller time.step or time.variable = "
            "true)";
    }
  }
  agree_or_throw(bad);
  std::size_t kept = 0;
  const auto& box = domain_.box;
  for (std::size_t i = 0; i < nf; ++i) {
    bool inside = true;
    for (int k = 0; k < Dim; ++k) {
      inside = inside && part.position[k][i] >= box.lower[k] && part.position[k][i] <= box.upper[k];
    }
    if (!inside)
      continue;
    if (kept != i)
      part.for_each_field([&](auto& field) { field[kept] = field[i]; });
    ++kept;
  }
  // Every rank learns the global count, so that all take the same branch below.
  const std::size_t removed_here = nf - kept;
  const std::size_t removed =
      distribution_ ? static_cast<std::size_t>(distribution_->sum(removed_here)) : removed_here;
  if (removed == 0)
    return;
  // Shift the ghosts and the boundary block down behind the kept fluid particles.
  part.for_each_field([&](auto& field) {
    field.erase(field.begin() + static_cast<std::ptrdiff_t>(kept),
                field.begin() + static_cast<std::ptrdiff_t>(nf));
  });
  part.n_fluid = kept;
  lost_ += removed;
  const Stopwatch invalidate_time;
  sets_->invalidate();
  timers_.search += invalidate_time.seconds();
  resize_work();
  update_row_keys();
  if (double(lost_) > domain_.max_lost_fraction * double(initial_fluid_)) {
    throw SimulationDiverged("the run stopped at " + where(steps_, time_) + ": " +
                             std::to_string(lost_) + " of " + std::to_string(initial_fluid_) +
                             " fluid particles have left the domain, more than the allowed "
                             "fraction " +
                             std::to_string(domain_.max_lost_fraction) +
                             " (sph.max_lost_fraction)");
  }
}

#define SPHNS_INST(D, R)                                                                         \
  template void Solver<D, R>::shift_particles(R);                                                \
  template void Solver<D, R>::wrap_positions(std::array<std::vector<R>, D>&, std::size_t) const; \
  template void Solver<D, R>::update_pressure(const std::vector<R>&, std::vector<R>&,            \
                                              std::vector<R>&, std::vector<R>&) const;           \
  template void Solver<D, R>::evaluate_rates(const StageFields&);                                \
  template Solver<D, R>::Rates Solver<D, R>::rates();                                            \
  template void Solver<D, R>::step(double);                                                      \
  template double Solver<D, R>::variable_step() const;                                           \
  template void Solver<D, R>::predict(R);                                                        \
  template void Solver<D, R>::correct(R);                                                        \
  template void Solver<D, R>::remove_lost_and_check();
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
