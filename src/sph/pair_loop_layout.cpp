// The SIMD pair loop's host side (contract: pair_loop_simd.hpp): the rows' layout for the lanes,
// the per-particle records, and the Solver members that fill the loops' inputs and constants in
// one place for both loops (set_pair_constants, set_pair_loop_options). The lanes themselves are
// in pair_loop_simd.cpp.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include "pair_loop_simd.hpp"
#include "sphns/core/instantiate.hpp"
#include "sphns/sph/solver.hpp"

namespace sphns {
namespace detail {

namespace {

// Pass 1 of the layout: each lane's phase lengths and each block's phase steps (the longest).
void count_phases(const NeighbourList& list, std::size_t n_fluid, std::size_t fluid_end,
                  bool sorted, std::size_t b, PairLoopLanes& out) {
  const std::size_t lanes = out.lanes;
  const Index* indices = list.indices.data();
  std::int32_t longest[2] = {0, 0};
  for (std::size_t l = 0; l < lanes; ++l) {
    const std::size_t i = b * lanes + l;
    std::int32_t length[2] = {0, 0};
    if (i < n_fluid) {
      const Index* row = indices + list.offsets[i];
      const Index* end = indices + list.offsets[i + 1];
      // Sorted rows: fluid neighbours first, then the boundary (the reference's split).
      const Index* split =
          sorted ? std::partition_point(row, end, [=](Index j) { return j < fluid_end; }) : end;
      length[0] = static_cast<std::int32_t>(split - row);
      length[1] = static_cast<std::int32_t>(end - split);
    }
    for (int phase = 0; phase < 2; ++phase) {
      out.lengths[(2 * b + phase) * lanes + l] = length[phase];
      longest[phase] = std::max(longest[phase], length[phase]);
    }
  }
  out.steps[2 * b] = longest[0];
  out.steps[2 * b + 1] = longest[1];
}

// Pass 2: block b's entries, step by step (lane l of step t: entry t of its phase, or 0).
void fill_block(const NeighbourList& list, std::size_t b, PairLoopLanes& out) {
  const std::size_t lanes = out.lanes;
  std::int32_t* dst = out.entries.data() + out.block_start[b];
  for (std::size_t l = 0; l < lanes; ++l) {
    const std::int32_t* length = out.lengths.data() + 2 * b * lanes + l;
    // Lanes past the fluid block have length 0 and no row.
    const Index* row =
        length[0] + length[lanes] > 0 ? list.indices.data() + list.offsets[b * lanes + l] : nullptr;
    std::int32_t* lane = dst + l;
    for (int phase = 0; phase < 2; ++phase) {
      const std::int32_t n = length[phase * lanes];
      for (std::int32_t t = 0; t < out.steps[2 * b + phase]; ++t, lane += lanes)
        *lane = t < n ? static_cast<std::int32_t>(row[t]) : 0;
      row += row != nullptr ? n : 0;
    }
  }
}

}  // namespace

template <int Dim, class Real>
void fill_records(const PairLoopData<Dim, Real>& a, Real* record, std::size_t n_particles) {
  constexpr std::size_t stride = record_stride<Dim, Real>;
  const PairLoopOptions<Dim, Real>& o = a.options;
  const bool walls = o.extended && o.dummy;
  const auto n = static_cast<std::ptrdiff_t>(n_particles);
#pragma omp for schedule(static)
  for (std::ptrdiff_t q = 0; q < n; ++q) {
    const auto i = static_cast<std::size_t>(q);
    Real* r = record + i * stride;
    std::fill(r, r + stride, Real(0));
    for (int k = 0; k < Dim; ++k)
      r[k] = a.x[k][i];
    if (i < a.fluid_end) {
      for (int k = 0; k < Dim; ++k)
        r[Dim + k] = a.v[k][i];
      r[2 * Dim] = a.rho[i];
      r[2 * Dim + 1] = a.sound[i];
      r[2 * Dim + 2] = a.p_rho2[i];
    } else if (walls) {
      const std::size_t b = i - a.fluid_end;
      for (int k = 0; k < Dim; ++k)
        r[Dim + k] = o.wall_v[k][b];
      r[2 * Dim] = o.wall_rho[b];
      r[2 * Dim + 1] = o.wall_sound[b];
      r[2 * Dim + 2] = o.wall_p_rho2[b];
    }
  }
}
#define SPHNS_FILL(D, R) template void fill_records(const PairLoopData<D, R>&, R*, std::size_t);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_FILL)
#undef SPHNS_FILL

void build_pair_loop_lanes(const NeighbourList& list, std::size_t n_fluid, std::size_t fluid_end,
                           bool sorted, std::size_t lanes, int threads, PairLoopLanes& out) {
  const std::size_t blocks = (n_fluid + lanes - 1) / lanes;
  const std::ptrdiff_t n_blocks = static_cast<std::ptrdiff_t>(blocks);
  out.lanes = lanes;
  out.n_fluid = n_fluid;
  out.fluid_end = fluid_end;
  out.sorted = sorted;
  out.built = true;
  out.steps.resize(2 * blocks);
  out.lengths.resize(2 * blocks * lanes);
  out.block_start.resize(blocks + 1);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::ptrdiff_t b = 0; b < n_blocks; ++b)
    count_phases(list, n_fluid, fluid_end, sorted, static_cast<std::size_t>(b), out);
  out.block_start[0] = 0;
  for (std::size_t b = 0; b < blocks; ++b) {
    const auto steps = static_cast<std::size_t>(out.steps[2 * b] + out.steps[2 * b + 1]);
    out.block_start[b + 1] = out.block_start[b] + steps * lanes;
  }
  out.entries.resize(out.block_start[blocks]);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::ptrdiff_t b = 0; b < n_blocks; ++b)
    fill_block(list, static_cast<std::size_t>(b), out);
}

}  // namespace detail

template <int Dim, std::floating_point Real>
bool Solver<Dim, Real>::simd_pair_loop(const StageFields& y, bool extended, int team) {
  // The layout holds indices as int32 (the gathers' offsets).
  if (particles_.size() >= (std::size_t{1} << 31))
    return false;
  if (!lanes_)
    lanes_ = std::make_unique<detail::PairLoopLanes>();
  const std::size_t nf = particles_.n_fluid, fe = particles_.fluid_end();
  const std::size_t lanes = detail::pair_loop_lanes<Real>();  // a forced target may change it
  detail::PairLoopLanes& layout = *lanes_;
  if (!layout.built || layout.list_version != list_version_ || layout.lanes != lanes ||
      layout.n_fluid != nf || layout.fluid_end != fe || layout.sorted != sph_.sort_neighbours) {
    detail::build_pair_loop_lanes(list_, nf, fe, sph_.sort_neighbours, lanes, team, layout);
    layout.list_version = list_version_;
  }
  detail::PairLoopData<Dim, Real> a;
  for (int k = 0; k < Dim; ++k) {
    a.x[k] = y.position[k].data();
    a.v[k] = y.velocity[k].data();
    a.accel[k] = accel_[k].data();
    a.drift[k] = drift_[k].data();
  }
  a.rho = y.density.data();
  a.sound = y.sound.data();
  a.p_rho2 = y.p_rho2.data();
  a.n_fluid = nf;
  a.fluid_end = fe;
  a.lanes = lanes_.get();
  a.drho = drho_.data();
  a.max_mu = max_mu_.data();
  set_pair_constants(a);
  a.options.extended = extended;
  // 64-byte aligned, so that a record takes no more cache lines than its size needs. Targets
  // that gather the fields (HWY_SCALAR, scalable vectors) get none.
  const bool records = detail::pair_loop_reads_records<Real>();
  constexpr std::size_t align = 64 / sizeof(Real);
  if (records)
    records_.resize(particles_.size() * detail::record_stride<Dim, Real> + align);
  const auto address = reinterpret_cast<std::uintptr_t>(records_.data());
  Real* const record =
      records ? records_.data() + (align - address / sizeof(Real) % align) % align : nullptr;
  a.record = record;
  // Chunks of blocks, statically scheduled: each particle's sums are its own lane's, so the
  // thread count changes nothing.
  constexpr std::size_t chunk = 8;
  const std::size_t blocks = lanes_->block_start.size() - 1;
  const std::ptrdiff_t chunks = static_cast<std::ptrdiff_t>((blocks + chunk - 1) / chunk);
#pragma omp parallel num_threads(team)
  {
    // A work-shared loop: its barrier comes before any block reads a neighbour's record.
    if (records)
      detail::fill_records(a, record, particles_.size());
#pragma omp for schedule(static)
    for (std::ptrdiff_t c = 0; c < chunks; ++c) {
      const std::size_t first = static_cast<std::size_t>(c) * chunk;
      detail::pair_loop_blocks(a, first, std::min(blocks, first + chunk));
    }
  }
  return true;
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::set_pair_constants(detail::PairLoopData<Dim, Real>& a) {
  a.kernel = sph_.kernel;
  a.h = static_cast<Real>(sph_.smoothing_length);
  a.m = static_cast<Real>(sph_.particle_mass);
  a.eta2 = static_cast<Real>(sph_.eta2_factor * sph_.smoothing_length * sph_.smoothing_length);
  a.alpha = static_cast<Real>(sph_.viscosity);
  a.neg_alpha_half = -a.alpha * Real(0.5);
  a.eps = static_cast<Real>(sph_.xsph);
  a.g = static_cast<Real>(sph_.gravity);
  a.d_rep = static_cast<Real>(sph_.repulsion_strength);
  a.r0 = static_cast<Real>(sph_.repulsion_radius);
  a.r0_2 = a.r0 * a.r0;
  // Pairs at >= 2h are cut (the pair loops' support test).
  a.support2 = static_cast<Real>(4.0 * sph_.smoothing_length * sph_.smoothing_length);
  a.p1 = sph_.repulsion_p1;
  a.p2 = sph_.repulsion_p2;
  set_pair_loop_options(a.options);
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::set_pair_loop_options(detail::PairLoopOptions<Dim, Real>& o) {
  for (int k = 0; k < Dim; ++k) {
    o.periodic[k] = std::isfinite(image_.length[k]);
    o.period[k] = image_.length[k];
    o.half_period[k] = image_.half[k];
  }
  o.body = body_acceleration();
  o.laminar = sph_.viscosity_model == ViscosityModel::laminar;
  o.m_four_nu = static_cast<Real>(4.0 * sph_.particle_mass * sph_.kinematic_viscosity);
  o.diffusion = sph_.density_diffusion;
  o.diffusion_coef = static_cast<Real>(sph_.delta * sph_.smoothing_length * sph_.sound_speed);
  o.hydrostatic = &hydrostatic_;
  o.dummy = sph_.boundary == BoundaryModel::dummy;
  o.no_slip = o.dummy && sph_.wall == WallCondition::no_slip;
  o.wall_rho = wall_rho_.data();
  o.wall_sound = wall_sound_.data();
  o.wall_p_rho2 = wall_p_rho2_.data();
  o.shifting = sph_.shifting > 0;
  o.surface_div_r = static_cast<Real>(Dim) - Real(0.5);
  for (int k = 0; k < Dim; ++k) {
    o.wall_v[k] = wall_vel_[k].data();
    o.shift[k] = shift_[k].data();
  }
}

#define SPHNS_INST(D, R)                                                       \
  template bool Solver<D, R>::simd_pair_loop(const StageFields&, bool, int);   \
  template void Solver<D, R>::set_pair_constants(detail::PairLoopData<D, R>&); \
  template void Solver<D, R>::set_pair_loop_options(detail::PairLoopOptions<D, R>&);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
