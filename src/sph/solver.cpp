#include "sphns/sph/solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <iterator>
#include <limits>
#include <numeric>
#include <ostream>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "pair_loop_simd.hpp"
#include "sphns/core/binary_codec.hpp"
#include "sphns/core/instantiate.hpp"
#include "sphns/core/stopwatch.hpp"
#include "sphns/search/spatial_order.hpp"

namespace sphns {

namespace {

// The team size of a num_threads clause for a requested count (0: OpenMP's default).
int team_size(int requested) {
#ifdef _OPENMP
  return requested > 0 ? requested : omp_get_max_threads();
#else
  return requested > 0 ? requested : 1;
#endif
}

template <std::floating_point Real>
Real int_power(Real x, int n) {
  Real r = 1;
  for (int i = 0; i < n; ++i)
    r *= x;
  return r;
}

// The pair terms of the rates, one small function each. Notation: r_ij = r_i - r_j,
// v_ij = v_i - v_j, grad_i W_ij = r_ij F with F = W'(r) / r < 0 (the kernels' evaluate()),
// V_j = m / rho_j. Every term is symmetric in i and j up to the sign of r_ij or v_ij, and
// computed from bit-identical operands in both rows, so pair contributions cancel exactly.

// Monaghan's (1992) artificial viscosity Pi_ij (Eq. 4.1, beta = 0): only approaching pairs.
// c_sum = c_i + c_j, inv_rho_mean = 1 / rho_ij.
template <std::floating_point Real>
Real artificial_viscosity(Real vdotr, Real mu, Real alpha, Real c_sum, Real inv_rho_mean) {
  return vdotr < 0 ? -alpha * Real(0.5) * c_sum * mu * inv_rho_mean : Real(0);
}

// Laminar viscosity of Morris, Fox & Zhu (1997) in the form of Lo & Shao (2002), the one
// DualSPHysics uses:
//   (dv_i/dt)_visc = sum_j m 4 nu (r_ij . grad_i W_ij) / ((rho_i + rho_j)(r_ij^2 + eta^2)) v_ij,
// with r_ij . grad_i W_ij = F r_ij^2. Returns the factor of v_ij (negative: it damps v_ij).
template <std::floating_point Real>
Real laminar_viscosity(Real m_four_nu, Real f, Real r2, Real eta2, Real rho_sum) {
  return m_four_nu * f * r2 / (rho_sum * (r2 + eta2));
}

// One pair's part of the density diffusion of Molteni & Colagrossi (2009),
//   D_i = delta h c0 sum_j psi_ij . grad_i W_ij V_j,  psi_ij = 2 (rho_j - rho_i) r_ji / r_ij^2,
// without the factor delta h c0. Since r_ji . grad_i W_ij = -F r_ij^2, psi_ij . grad_i W_ij =
// -2 (rho_j - rho_i) F exactly: no division and no eta^2 (F is finite at r = 0 for both
// kernels). `difference` is rho_j - rho_i (Molteni) or its dynamic part rho_j - rho_i - rho^H_ji
// (Fourtakas et al. 2019). Antisymmetric in i, j: sum_i V_i D_i = 0.
template <std::floating_point Real>
Real density_diffusion(Real difference, Real f, Real volume_j) {
  return Real(-2) * difference * f * volume_j;
}

// r_ij = r_i - r_j into dx (minimum image when Wrap: the search's operations, so that a pair's
// cut at 2h is the search's) and its squared length, summed over the axes in order.
template <bool Wrap, int Dim, std::floating_point Real>
Real pair_displacement(const std::array<Real, Dim>& xi,
                       const std::array<std::vector<Real>, Dim>& pos, std::size_t j,
                       const MinimumImage<Dim, Real>& image, std::array<Real, Dim>& dx) {
  Real r2 = 0;
  for (int k = 0; k < Dim; ++k) {
    dx[k] = xi[k] - pos[k][j];
    if constexpr (Wrap)
      dx[k] = image.wrap(k, dx[k]);
    r2 += dx[k] * dx[k];
  }
  return r2;
}

// Insertion sort of one short neighbour row (~20 entries): faster than std::sort there. By
// index, or by key[j] when a key is given (distributed runs: Solver::row_key_).
void sort_row(Index* first, Index* last, const std::uint32_t* key) {
  for (Index* i = first + 1; i < last; ++i) {
    const Index v = *i;
    Index* j = i;
    if (key == nullptr) {
      while (j > first && *(j - 1) > v) {
        *j = *(j - 1);
        --j;
      }
    } else {
      const std::uint32_t kv = key[v];
      while (j > first && key[*(j - 1)] > kv) {
        *j = *(j - 1);
        --j;
      }
    }
    *j = v;
  }
}

// Copies `from` into `to` (nothing to copy when they are the same list) and sorts each row
// when `sort`, row by row in one threaded pass (a serial copy of the buffered lists was a large
// part of tau_s with 2 threads).
void copy_rows(const NeighbourList& from, NeighbourList& to, bool sort, const std::uint32_t* key,
               int threads) {
  if (&from != &to) {
    to.kind = from.kind;
    to.offsets.assign(from.offsets.begin(), from.offsets.end());
    to.indices.resize(from.indices.size());
  } else if (!sort) {
    return;
  }
  const std::ptrdiff_t rows = static_cast<std::ptrdiff_t>(from.size());
  const std::size_t* off = from.offsets.data();
  const Index* src = from.indices.data();
  Index* dst = to.indices.data();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::ptrdiff_t i = 0; i < rows; ++i) {
    if (src != dst)
      std::copy(src + off[i], src + off[i + 1], dst + off[i]);
    if (sort)
      sort_row(dst + off[i], dst + off[i + 1], key);
  }
}

// The most threads transpose_rows takes (its per-row counts live on the stack).
constexpr std::size_t max_transpose_threads = 64;

// Pass 1 of transpose_rows, row i: counts its entries with rows of their own (j < rows) per
// source range [first[t], first[t + 1]) into start[t * rows + i], made exclusive prefixes
// (where range t's entries go), and writes its other entries (walls, ghosts) behind them in
// ascending order. Returns the number of entries with rows.
std::size_t lay_out_row(const NeighbourList& from, std::size_t i, std::size_t T,
                        const std::size_t* first, std::uint32_t* start, Index* dst) {
  const std::size_t rows = from.size();
  const std::size_t b = from.offsets[i], e = from.offsets[i + 1];
  std::array<std::uint32_t, max_transpose_threads> count;  // the first T used
  std::fill_n(count.begin(), T, 0u);
  std::size_t with_rows = 0;
  for (std::size_t q = b; q < e; ++q) {
    const Index j = from.indices[q];
    if (j < rows) {
      std::size_t t = 0;
      while (j >= first[t + 1])
        ++t;
      ++count[t];
      ++with_rows;
    }
  }
  std::uint32_t sum = 0;
  for (std::size_t t = 0; t < T; ++t) {
    start[t * rows + i] = sum;
    sum += count[t];
  }
  Index* other = dst + b + with_rows;
  for (std::size_t q = b; q < e; ++q) {
    if (from.indices[q] >= rows)
      *other++ = from.indices[q];
  }
  sort_row(dst + b + with_rows, dst + e, nullptr);
  return with_rows;
}

// Rows sorted ascending by transposition, for a symmetric list: j is in row i exactly when i is
// in row j, as after a full rebuild (every row the exact set within one radius, whose squared
// distance is symmetric bit for bit). The entries of row i that have rows of their own (j <
// rows) are then the j whose rows hold i: reading rows j in ascending order and appending j to
// each row i it holds writes those parts ascending with no comparison (the insertion sort
// mispredicts at nearly every element of a row's ~9 interleaved cell runs: 4.5% of the step at
// t = 1 s). Thread t reads the rows of its range of j; its entries of row i go after those of
// the ranges before, counted from row i itself. The other entries (walls, ghosts) follow,
// insertion-sorted. Returns false, leaving `to` to be rewritten, if the list is not symmetric
// after all (a count does not match).
bool transpose_rows(const NeighbourList& from, NeighbourList& to, int threads,
                    std::vector<std::uint32_t>& scratch) {
  const std::size_t rows = from.size();
  const auto T = static_cast<std::size_t>(std::max(1, threads));
  if (T > max_transpose_threads)
    return false;
  to.kind = from.kind;
  to.offsets.assign(from.offsets.begin(), from.offsets.end());
  to.indices.resize(from.indices.size());
  if (rows == 0)
    return true;
  std::array<std::size_t, max_transpose_threads + 1> first{};
  for (std::size_t t = 0; t <= T; ++t)
    first[t] = rows * t / T;
  scratch.resize((2 * T + 1) * rows);
  std::uint32_t* start = scratch.data();     // T x rows: where range t's entries begin
  std::uint32_t* cursor = start + T * rows;  // T x rows: where they have got to
  std::uint32_t* with_rows = start + 2 * T * rows;
  const std::size_t* off = from.offsets.data();
  Index* dst = to.indices.data();
  const auto n = static_cast<std::ptrdiff_t>(rows);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    with_rows[i] = static_cast<std::uint32_t>(
        lay_out_row(from, static_cast<std::size_t>(i), T, first.data(), start, dst));
  }
  std::memcpy(cursor, start, T * rows * sizeof(std::uint32_t));
  int overflow = 0;
  const auto ranges = static_cast<std::ptrdiff_t>(T);
#pragma omp parallel for schedule(static, 1) num_threads(threads) reduction(| : overflow)
  for (std::ptrdiff_t t = 0; t < ranges; ++t) {
    std::uint32_t* at = cursor + static_cast<std::size_t>(t) * rows;
    const auto tt = static_cast<std::size_t>(t);
    for (std::size_t j = first[tt]; j < first[tt + 1]; ++j) {
      for (std::size_t q = off[j]; q < off[j + 1]; ++q) {
        const Index i = from.indices[q];
        if (i >= rows)
          continue;
        const std::uint32_t pos = at[i]++;
        const std::uint32_t end = tt + 1 < T ? start[(tt + 1) * rows + i] : with_rows[i];
        if (pos >= end) {
          overflow = 1;  // not symmetric: never write outside the range's part of row i
          continue;
        }
        dst[off[i] + pos] = static_cast<Index>(j);
      }
    }
  }
  if (overflow != 0)
    return false;
  // Every part filled exactly (with the counts from row i, a part left short is asymmetry too).
  for (std::size_t t = 0; t < T; ++t) {
    for (std::size_t i = 0; i < rows; ++i) {
      const std::uint32_t end = t + 1 < T ? start[(t + 1) * rows + i] : with_rows[i];
      if (cursor[t * rows + i] != end)
        return false;
    }
  }
  return true;
}

// Whether every id is below `bound` and none repeats.
bool distinct_below(const std::vector<std::uint32_t>& ids, std::size_t bound) {
  std::vector<bool> seen(bound, false);
  for (const std::uint32_t id : ids) {
    if (id >= bound || seen[id])
      return false;
    seen[id] = true;
  }
  return true;
}

std::string where(std::uint64_t step, double time) {
  std::ostringstream s;
  s << "step " << step << " (t = " << time << " s)";
  return s.str();
}

}  // namespace

template <int Dim, std::floating_point Real>
ParticleSet<Dim, Real> make_hydrostatic_particles(const PointCloud<Dim, Real>& cloud,
                                                  const SphParams& params, double surface) {
  params.validate();
  ParticleSet<Dim, Real> set;
  const std::size_t n = cloud.size();
  for (int k = 0; k < Dim; ++k) {
    set.position[k] = cloud.coord[k];
    set.velocity[k].assign(n, Real(0));
  }
  set.n_fluid = cloud.n_moving;
  set.density.assign(n, static_cast<Real>(params.reference_density));
  set.pressure.assign(n, Real(0));
  const double rho0 = params.reference_density;
  const double b = params.sound_speed * params.sound_speed * rho0 / 7.0;
  for (std::size_t i = 0; i < set.n_fluid; ++i) {
    const double depth = std::max(0.0, surface - double(set.position[Dim - 1][i]));
    // Inverse of the Tait equation for p = rho0 g depth.
    const double rho = rho0 * std::pow(1.0 + rho0 * params.gravity * depth / b, 1.0 / 7.0);
    set.density[i] = static_cast<Real>(rho);
    const Real ratio = set.density[i] / static_cast<Real>(rho0);
    const Real r3 = ratio * ratio * ratio;
    set.pressure[i] = static_cast<Real>(b) * (r3 * r3 * ratio - Real(1)) +
                      static_cast<Real>(params.background_pressure);
  }
  return set;
}

template <int Dim, std::floating_point Real>
Solver<Dim, Real>::Solver(ParticleSet<Dim, Real> particles, const SphParams& sph,
                          const TimeParams& time, SearchParams<Dim, Real> search,
                          SolverDomain<Dim, Real> domain)
    : particles_(std::move(particles)), sph_(sph), time_params_(time), domain_(domain) {
  sph_.validate();
  time_params_.validate();
  domain_.box.validate("solver domain");
  if (sph_.density_diffusion == DensityDiffusion::fourtakas) {
    // rho0 g / B = 7 g / c0^2 (Tait, B = rho0 c0^2 / 7); pairs are at most 2h apart.
    hydrostatic_ = HydrostaticDifference<Real>(
        sph_.reference_density, 7.0 * sph_.gravity / (sph_.sound_speed * sph_.sound_speed),
        2.0 * sph_.smoothing_length);
  }
  if (!(domain_.max_lost_fraction >= 0 && domain_.max_lost_fraction <= 1)) {
    throw InvalidParameter("max_lost_fraction must be in [0, 1]");
  }
  const std::size_t n = particles_.size();
  for (int k = 0; k < Dim; ++k) {
    if (particles_.position[k].size() != n || particles_.velocity[k].size() != n) {
      throw InvalidParameter("particle fields of different lengths");
    }
  }
  if (particles_.pressure.size() != n || particles_.n_fluid > n) {
    throw InvalidParameter("particle fields of different lengths");
  }
  if (particles_.n_ghost != 0)
    throw InvalidParameter("a solver is made from a whole particle set (n_ghost = 0)");
  if (particles_.id.empty()) {
    particles_.id.resize(n);
    std::iota(particles_.id.begin(), particles_.id.end(), std::uint32_t{0});
  } else {
    if (particles_.id.size() != n)
      throw InvalidParameter("particle fields of different lengths (id)");
    if (!distinct_below(particles_.id, n))
      throw InvalidParameter("particle ids must be a permutation of 0 .. size() - 1");
  }
  search.radius = static_cast<Real>(2.0 * sph_.smoothing_length);
  search.list_kind = ListKind::full;
  set_periodic_axes(search);
  sets_ = std::make_unique<PointSets<Dim, Real>>(search);
  sets_->add_set({});  // fluid_set; the blocks are lent before every search
  sets_->add_set({});  // ghost_set: sources only
  sets_->add_set({});  // boundary_set: a source only, or the dummy walls' own fluid rows
  const bool dummy = sph_.boundary == BoundaryModel::dummy;
  // With dummy walls the boundary queries the fluid, which makes it a query set, laid out
  // before the sets that are sources only: the ghosts then query the boundary too, so that the
  // layout stays fluid, ghosts, boundary, the particles' own order (their rows go unused).
  for (const std::size_t source : {fluid_set, ghost_set, boundary_set})
    sets_->set_active(ghost_set, source, dummy && source == boundary_set);
  sets_->set_active(boundary_set, fluid_set, dummy);
  sets_->set_active(boundary_set, ghost_set, dummy);
  sets_->set_active(boundary_set, boundary_set, false);
  initial_fluid_ = particles_.n_fluid;
  dt_next_ = time_params_.variable ? 0.0 : time_params_.step;
  // The boundary never moves: one reordering serves the whole run (the fluid is reordered on
  // the schedule, in step()).
  if (sph_.reorder_every > 0)
    reorder_particles(particles_.n_fluid, n);
  resize_work();
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::set_periodic_axes(SearchParams<Dim, Real>& search) {
  bool any = false;
  for (int k = 0; k < Dim; ++k) {
    if (domain_.periodic[k]) {
      // The search's minimum-image length, L = upper - lower in Real (search/params.hpp).
      image_.set_length(k, domain_.box.upper[k] - domain_.box.lower[k]);
      any = true;
    }
  }
  if (!any)
    return;
  // The search sees the same box and periodic axes: one minimum image for pairs and sums.
  search.domain.box = domain_.box;
  search.domain.periodic = domain_.periodic;
  wrap_positions(particles_.position, particles_.n_fluid);
}

template <int Dim, std::floating_point Real>
std::array<Real, Dim> Solver<Dim, Real>::body_acceleration() const noexcept {
  std::array<Real, Dim> a;
  for (int k = 0; k < Dim; ++k)
    a[k] = static_cast<Real>(sph_.body_acceleration[static_cast<std::size_t>(k)]);
  return a;
}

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
void Solver<Dim, Real>::reorder_particles(std::size_t first, std::size_t last) {
  // One permutation, from the positions only (so every search method and thread count sees
  // the same order), applied to every field; the search's cached structures refer to the old
  // numbering and are dropped.
  spatial_order(particles_.positions(), first, last, static_cast<Real>(2.0 * sph_.smoothing_length),
                sph_.reorder_curve, order_);
  const std::size_t n = last - first;
  particles_.for_each_field([&](auto& field) {
    using Value = typename std::decay_t<decltype(field)>::value_type;
    std::vector<Value> moved(n);  // every reorder_every steps only
    for (std::size_t s = 0; s < n; ++s)
      moved[s] = field[order_[s]];
    std::copy(moved.begin(), moved.end(), field.begin() + static_cast<std::ptrdiff_t>(first));
  });
  sets_->invalidate();
  update_row_keys();
}

template <int Dim, std::floating_point Real>
ParticleSet<Dim, Real> Solver<Dim, Real>::particles_in_input_order() const {
  if (distribution_)
    return distribution_->gather(particles_);  // in that order already
  const std::size_t n = particles_.size();
  // Each block sorted by id on its own: the fluid block stays first whatever ids were given.
  std::vector<std::uint32_t> by_id(n);
  std::iota(by_id.begin(), by_id.end(), std::uint32_t{0});
  const auto by_input = [&](std::uint32_t a, std::uint32_t b) {
    return particles_.id[a] < particles_.id[b];
  };
  const auto fluid_end = by_id.begin() + static_cast<std::ptrdiff_t>(particles_.n_fluid);
  std::sort(by_id.begin(), fluid_end, by_input);
  std::sort(fluid_end, by_id.end(), by_input);
  ParticleSet<Dim, Real> out = particles_;
  out.for_each_field([&](auto& field) {
    std::remove_reference_t<decltype(field)> gathered(n);
    for (std::size_t s = 0; s < n; ++s)
      gathered[s] = field[by_id[s]];
    field.swap(gathered);
  });
  return out;
}

template <int Dim, std::floating_point Real>
bool Solver<Dim, Real>::buffered() const noexcept {
  return sph_.buffered_lists && sets_->search().has_potential_lists();
}

template <int Dim, std::floating_point Real>
Solver<Dim, Real>::~Solver() = default;

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::resize_work() {
  // Rates: the owned fluid; the states the pair loops read of a neighbour: ghosts too.
  const std::size_t nf = particles_.n_fluid, fe = particles_.fluid_end();
  for (int k = 0; k < Dim; ++k) {
    accel_[k].resize(nf);
    drift_[k].resize(nf);
    vel_half_[k].resize(fe);
    // The predictor positions include the boundary block (the search needs all particles).
    pos_half_[k] = particles_.position[k];
  }
  drho_.resize(nf);
  max_mu_.resize(nf);
  sound_.resize(fe);
  rho_half_.resize(fe);
  prs_half_.resize(fe);
  sound_half_.resize(fe);
  p_rho2_.resize(fe);
  p_rho2_half_.resize(fe);
  const std::size_t walls = sph_.boundary == BoundaryModel::dummy ? particles_.n_boundary() : 0;
  wall_rho_.resize(walls);
  wall_sound_.resize(walls);
  wall_p_rho2_.resize(walls);
  for (int k = 0; k < Dim; ++k) {
    wall_vel_[k].assign(walls, Real(0));
    shift_[k].assign(sph_.shifting > 0 ? nf : 0, Real(0));
  }
}

template <int Dim, std::floating_point Real>
double Solver<Dim, Real>::stability_bound() const noexcept {
  const double h = sph_.smoothing_length;
  const double cfl = time_params_.cfl;
  return std::min(cfl * std::min(h / sph_.sound_speed, std::sqrt(h / sph_.gravity)),
                  viscous_step_bound());
}

template <int Dim, std::floating_point Real>
double Solver<Dim, Real>::viscous_step_bound() const noexcept {
  // Morris, Fox & Zhu (1997): dt <= 0.125 h^2 / nu for the laminar viscosity (no bound with
  // the artificial one, whose limit is in the h / (c + max mu) term).
  if (sph_.viscosity_model != ViscosityModel::laminar)
    return std::numeric_limits<double>::infinity();
  return 0.125 * sph_.smoothing_length * sph_.smoothing_length / sph_.kinematic_viscosity;
}

template <int Dim, std::floating_point Real>
std::size_t Solver<Dim, Real>::bytes() const noexcept {
  const std::size_t work = (4 * Dim + 6) * drho_.capacity() * sizeof(Real);
  const std::size_t scratch =
      transpose_scratch_.capacity() * sizeof(std::uint32_t) + records_.capacity() * sizeof(Real);
  return particles_.bytes() + work + list_.bytes() + sets_->bytes() + scratch;
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::find_neighbours(const std::array<std::vector<Real>, Dim>& pos) {
  const Stopwatch search_time;
  lend_positions(pos);
  const std::uint32_t* key = row_key_.empty() ? nullptr : row_key_.data();
  std::string rejected;
  try {
    if (buffered()) {
      // Buffered lists: the pair loops cut at 2h themselves, so the potential lists are used
      // as they are, copied (and sorted) only when the search rebuilt them.
      const SearchStats before = sets_->stats();
      const bool rebuilt = sets_->update_potential_lists();
      const NeighbourList& potential = *sets_->search().potential_list();
      if (rebuilt || list_.size() != potential.size()) {
        // A full rebuild gives a symmetric list (every row the exact set within rl), which
        // transpose_rows sorts without comparisons; partial refreshes (the paper's policy)
        // and the distributed runs' key order take the insertion sort.
        const SearchStats& after = sets_->stats();
        const bool full =
            after.full_rebuilds > before.full_rebuilds &&
            after.refreshed_particles - before.refreshed_particles == potential.size();
        const int team = team_size(sph_.threads);
        if (!(sph_.sort_neighbours && key == nullptr && full &&
              transpose_rows(potential, list_, team, transpose_scratch_))) {
          copy_rows(potential, list_, sph_.sort_neighbours, key, team);
        }
        ++list_version_;
      }
    } else {
      sets_->find_combined(list_);
      ++list_version_;
      if (sph_.sort_neighbours)
        copy_rows(list_, list_, true, key, team_size(sph_.threads));
    }
  } catch (const InvalidInput& e) {
    rejected = e.what();
  }
  timers_.search += search_time.seconds();
  if (!rejected.empty()) {
    rejected = "the run blew up at " + where(steps_ + 1, time_) +
               ": the neighbour search rejected the positions: " + rejected;
  }
  agree_or_throw(rejected);
  if (observer_) {
    const Stopwatch observer_time;
    observer_(sets_->combined_positions(), list_);
    observer_seconds_ += observer_time.seconds();
  }
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::lend_positions(const std::array<std::vector<Real>, Dim>& pos) {
  // Both blocks are parts of the same arrays, so the point sets borrow them as one combined
  // array (no copy) in the particles' own numbering, the one the pair loops index.
  typename PointSets<Dim, Real>::Coordinates fluid, ghosts, boundary;
  for (int k = 0; k < Dim; ++k) {
    const std::span<const Real> all(pos[k]);
    fluid[k] = all.first(particles_.n_fluid);
    ghosts[k] = all.subspan(particles_.n_fluid, particles_.n_ghost);
    boundary[k] = all.subspan(particles_.fluid_end());
  }
  sets_->update_set(fluid_set, fluid);
  sets_->update_set(ghost_set, ghosts);
  sets_->update_set(boundary_set, boundary);
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::update_pressure(const std::vector<Real>& rho, std::vector<Real>& prs,
                                        std::vector<Real>& sound, std::vector<Real>& p_rho2) const {
  // Tait equation (Monaghan 1994): p = B ((rho/rho0)^7 - 1), B = c0^2 rho0 / 7; the sound speed
  // c = sqrt(dp/drho) = c0 (rho/rho0)^3.
  const Real rho0 = static_cast<Real>(sph_.reference_density);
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
template <bool Extended, class Kernel>
void Solver<Dim, Real>::pair_loop(const Kernel& kernel,
                                  const std::array<std::vector<Real>, Dim>& pos,
                                  const std::array<std::vector<Real>, Dim>& vel,
                                  const std::vector<Real>& rho,
                                  const std::vector<Real>& sound_speed,
                                  const std::vector<Real>& p_over_rho2) {
  // Rows for the owned fluid [0, nf); neighbours j < fe are fluid (owned or ghosts).
  const std::size_t nf = particles_.n_fluid, fe = particles_.fluid_end();
  detail::PairLoopData<Dim, Real> constants;  // the SIMD loop's, from the same place
  set_pair_constants(constants);
  const Real m = constants.m, h = constants.h, eta2 = constants.eta2;
  const Real alpha = constants.alpha, eps = constants.eps, g = constants.g;
  const Real d_rep = constants.d_rep, r0 = constants.r0, r0_2 = constants.r0_2;
  // Pairs at >= 2h are skipped here: none reach the loop with exact lists, and buffered
  // (Verlet) lists hold them in the skin. The test is the one of the search contract (the same
  // squared_distance operations), so both kinds of list give the same pairs. Validation
  // guarantees r0 <= 2h, so the repulsion range is within the support.
  const Real support2 = constants.support2;
  const int p1 = constants.p1, p2 = constants.p2;
  // Extended = false is the paper's scheme (artificial viscosity, no diffusion): the options'
  // code is compiled out of it, so the default loop is as fast as before they existed.
  const detail::PairLoopOptions<Dim, Real>& options = constants.options;
  const bool laminar = Extended && options.laminar;
  const Real m_four_nu = options.m_four_nu;
  const DensityDiffusion diffusion = Extended ? options.diffusion : DensityDiffusion::none;
  const Real diffusion_coef = options.diffusion_coef;
  // Fourtakas et al. (2019)'s rho^H_ji = rho^H_j - rho^H_i, z_ij = z_i - z_j (g along -z).
  const HydrostaticDifference<Real>& hydrostatic = *options.hydrostatic;
  const Index* indices = list_.indices.data();
  const std::size_t* offsets = list_.offsets.data();
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(nf);
  const Real* sound = sound_speed.data();
  const Real* p_rho2 = p_over_rho2.data();
  const bool sorted = sph_.sort_neighbours;
  const int team = team_size(sph_.threads);
  // Options beyond the paper's walls and domain (Extended only).
  const auto& image = image_;
  const bool dummy = Extended && options.dummy;
  const bool shifting = Extended && options.shifting;
  const Real surface_div_r = options.surface_div_r;
  const bool no_slip = Extended && options.no_slip;
  const Real* wall_rho = options.wall_rho;
  const Real* wall_sound = options.wall_sound;
  const Real* wall_p_rho2 = options.wall_p_rho2;
  const std::array<const Real*, Dim> wall_vel = options.wall_v;
  const std::array<Real, Dim> body = options.body;

#pragma omp parallel for schedule(static) num_threads(team)
  for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
    const std::size_t i = static_cast<std::size_t>(ii);
    std::array<Real, Dim> xi, vi, acc{}, xs{};
    for (int k = 0; k < Dim; ++k) {
      xi[k] = pos[k][i];
      vi[k] = vel[k][i];
    }
    const Real rhoi = rho[i];
    const Real p_rho2_i = p_rho2[i];
    const Real ci = sound[i];
    Real drho = 0;
    Real diffusion_sum = 0;          // sum_j psi_ij . grad_i W_ij V_j (fluid and dummy walls)
    std::array<Real, Dim> grad_c{};  // shifting: grad C_i = sum_j V_j grad_i W_ij
    Real div_r = 0;                  // shifting: div r_i = -sum_j V_j F r_ij^2 (~Dim inside)
    // The shifting sums over fluid and dummy wall neighbours, V_j = m / rho_j.
    auto shifting_sums = [&](Real volume_j, Real f, Real r2, const std::array<Real, Dim>& dx) {
      for (int k = 0; k < Dim; ++k)
        grad_c[k] += volume_j * f * dx[k];
      div_r -= volume_j * f * r2;
    };
    Real max_mu = 0;
    auto fluid_pair = [&](Index j) {
      std::array<Real, Dim> dx, dv;
      Real vdotr = 0;
      const Real r2 = pair_displacement<Extended, Dim, Real>(xi, pos, j, image, dx);
      if (r2 >= support2)
        return;
      for (int k = 0; k < Dim; ++k) {
        dv[k] = vi[k] - vel[k][j];
        vdotr += dv[k] * dx[k];
      }
      Real w, f;  // W_ij and grad_i W_ij = dx * f
      kernel.evaluate(std::sqrt(r2), w, f);
      const Real inv_rho_mean = Real(2) / (rhoi + rho[j]);  // 1 / rho_ij
      // mu_ij also sets the variable step (max_mu), whichever viscous term is used.
      const Real mu = h * vdotr / (r2 + eta2);
      max_mu = std::max(max_mu, std::abs(mu));
      const Real visc = Extended && laminar
                            ? Real(0)
                            : artificial_viscosity(vdotr, mu, alpha, ci + sound[j], inv_rho_mean);
      // Symmetric pressure gradient (Monaghan 1992, Eq. 3.3).
      const Real coef = -m * (p_rho2_i + p_rho2[j] + visc) * f;
      const Real xsph = m * inv_rho_mean * w;
      for (int k = 0; k < Dim; ++k) {
        acc[k] += coef * dx[k];
        xs[k] -= xsph * dv[k];  // (v_j - v_i) m / rho_ij W_ij
      }
      if constexpr (Extended) {
        if (laminar) {
          const Real lam = laminar_viscosity(m_four_nu, f, r2, eta2, rhoi + rho[j]);
          for (int k = 0; k < Dim; ++k)
            acc[k] += lam * dv[k];
        }
      }
      drho += m * vdotr * f;  // continuity: m v_ij . grad_i W_ij
      if constexpr (Extended) {
        if (shifting)
          shifting_sums(m / rho[j], f, r2, dx);
      }
      if constexpr (Extended) {
        if (diffusion != DensityDiffusion::none) {
          Real difference = rho[j] - rhoi;
          if (diffusion == DensityDiffusion::fourtakas)
            difference -= hydrostatic(dx[Dim - 1]);
          diffusion_sum += density_diffusion(difference, f, m / rho[j]);
        }
      }
    };
    // Adami et al. (2012): a dummy wall particle w is a neighbour with its extrapolated
    // pressure and density; continuity sees its true velocity (0), the viscous term (no-slip
    // only) its extrapolated v_w = -v~_w; density diffusion and shifting include it, XSPH
    // does not.
    auto dummy_pair = [&](Index j) {
      std::array<Real, Dim> dx, dv;
      Real vdotr = 0, vdotr_wall = 0;
      const std::size_t b = j - fe;
      const Real r2 = pair_displacement<true, Dim, Real>(xi, pos, j, image, dx);
      if (r2 >= support2)
        return;
      for (int k = 0; k < Dim; ++k) {
        dv[k] = vi[k] - wall_vel[k][b];
        vdotr += dv[k] * dx[k];
        vdotr_wall += vi[k] * dx[k];
      }
      Real w, f;
      kernel.evaluate(std::sqrt(r2), w, f);
      const Real rho_w = wall_rho[b];
      const Real mu = h * (no_slip ? vdotr : vdotr_wall) / (r2 + eta2);
      max_mu = std::max(max_mu, std::abs(mu));
      const Real visc =
          no_slip && !laminar
              ? artificial_viscosity(vdotr, mu, alpha, ci + wall_sound[b], Real(2) / (rhoi + rho_w))
              : Real(0);
      // The wall pushes and never pulls: under tension (p_i + p_w < 0, a splash leaving the
      // wall) the pressure term is dropped, or the fluid is drawn into the wall (5% of the
      // Buchner case's fluid went through it by t = 1.5 s; docs/physics.md).
      const Real pressure = std::max(p_rho2_i + wall_p_rho2[b], Real(0));
      const Real coef = -m * (pressure + visc) * f;
      for (int k = 0; k < Dim; ++k)
        acc[k] += coef * dx[k];
      if (no_slip && laminar) {
        const Real lam = laminar_viscosity(m_four_nu, f, r2, eta2, rhoi + rho_w);
        for (int k = 0; k < Dim; ++k)
          acc[k] += lam * dv[k];
      }
      drho += m * vdotr_wall * f;
      if (diffusion != DensityDiffusion::none) {
        // Dummy walls carry an SPH density (extrapolated, hydrostatic through g . r_wf): the
        // diffusion runs across them too, else it drains the density rise that keeps a fluid
        // particle out of the wall (DualSPHysics' full Fourtakas term with mDBC does the same).
        Real difference = rho_w - rhoi;
        if (diffusion == DensityDiffusion::fourtakas)
          difference -= hydrostatic(dx[Dim - 1]);
        diffusion_sum += density_diffusion(difference, f, m / rho_w);
      }
      if (shifting)
        shifting_sums(m / rho_w, f, r2, dx);
    };
    auto boundary_pair = [&](Index j) {
      if constexpr (Extended) {
        if (dummy) {
          dummy_pair(j);
          return;
        }
      }
      std::array<Real, Dim> dx;
      const Real r2 = pair_displacement<Extended, Dim, Real>(xi, pos, j, image, dx);
      if (r2 >= r0_2 || r2 >= support2)
        return;
      // Monaghan (1994) repulsive boundary force, Lennard-Jones form.
      const Real ratio = r0 / std::sqrt(r2);
      const Real fr = d_rep * (int_power(ratio, p1) - int_power(ratio, p2)) / r2;
      for (int k = 0; k < Dim; ++k)
        acc[k] += fr * dx[k];
    };
    const Index* row = indices + offsets[i];
    const Index* row_end = indices + offsets[i + 1];
    if (sorted) {
      // Sorted rows hold the fluid neighbours (j < fluid_end) first: two loops, no branch.
      const Index* split = std::partition_point(row, row_end, [fe](Index j) { return j < fe; });
      for (const Index* e = row; e < split; ++e)
        fluid_pair(*e);
      for (const Index* e = split; e < row_end; ++e)
        boundary_pair(*e);
    } else {
      for (const Index* e = row; e < row_end; ++e) {
        if (*e < fe) {
          fluid_pair(*e);
        } else {
          boundary_pair(*e);
        }
      }
    }
    acc[Dim - 1] -= g;
    if constexpr (Extended) {
      for (int k = 0; k < Dim; ++k)
        acc[k] += body[k];
    }
    for (int k = 0; k < Dim; ++k) {
      accel_[k][i] = acc[k];
      drift_[k][i] = vi[k] + eps * xs[k];
    }
    // Density diffusion leaves the repulsive boundary particles out: they carry no SPH density
    // (rho0, never integrated), and diffusing towards it would pull the wall rows of a
    // hydrostatic column to p = 0 (DualSPHysics' "DDT2" also leaves boundary pairs out).
    // Dummy walls carry one and take part (dummy_pair).
    drho_[i] = diffusion == DensityDiffusion::none ? drho : drho + diffusion_coef * diffusion_sum;
    max_mu_[i] = max_mu;
    if constexpr (Extended) {
      if (shifting) {
        // Off at and near a free surface, where C is truncated (Lind et al. 2012).
        const bool inside = div_r >= surface_div_r;
        for (int k = 0; k < Dim; ++k)
          shift_[k][i] = inside ? grad_c[k] : Real(0);
      }
    }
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
    rho_half_[i] = num / den;
  }
  std::copy_n(rho_half_.begin(), nf, particles_.density.begin());
  if (distribution_) {
    std::vector<Real>* filtered[] = {&particles_.density};
    distribution_->refresh_ghosts(filtered);
  }
}

template <int Dim, std::floating_point Real>
template <class Kernel>
void Solver<Dim, Real>::extrapolate_walls(const Kernel& kernel,
                                          const std::array<std::vector<Real>, Dim>& pos,
                                          const std::array<std::vector<Real>, Dim>& vel,
                                          const std::vector<Real>& rho,
                                          const std::vector<Real>& prs) {
  const std::size_t nf = particles_.fluid_end();  // fluid sources: owned and ghosts
  const std::ptrdiff_t walls = static_cast<std::ptrdiff_t>(particles_.n_boundary());
  const Real support2 = static_cast<Real>(4.0 * sph_.smoothing_length * sph_.smoothing_length);
  const Real rho0 = static_cast<Real>(sph_.reference_density);
  const Real c0 = static_cast<Real>(sph_.sound_speed);
  const Real inv_b = Real(7) / (c0 * c0 * rho0);  // 1 / B of the Tait equation
  const bool no_slip = sph_.wall == WallCondition::no_slip;
  const Real background = static_cast<Real>(sph_.background_pressure);
  // g - a_w: the body force per unit mass, walls at rest (a_w = 0).
  std::array<Real, Dim> body = body_acceleration();
  body[Dim - 1] -= static_cast<Real>(sph_.gravity);
  const Index* indices = list_.indices.data();
  const std::size_t* offsets = list_.offsets.data();
#pragma omp parallel for schedule(static) num_threads(team_size(sph_.threads))
  for (std::ptrdiff_t bb = 0; bb < walls; ++bb) {
    const std::size_t b = static_cast<std::size_t>(bb), w = nf + b;
    Real sum_w = 0, sum_p = 0;
    std::array<Real, Dim> xw, rho_r{}, v{};
    for (int k = 0; k < Dim; ++k)
      xw[k] = pos[k][w];
    for (std::size_t e = offsets[w]; e < offsets[w + 1]; ++e) {
      const Index f = indices[e];
      if (f >= nf)
        continue;                // wall-wall pairs of buffered lists
      std::array<Real, Dim> dx;  // r_wf = r_w - r_f
      const Real r2 = pair_displacement<true, Dim, Real>(xw, pos, f, image_, dx);
      if (r2 >= support2)
        continue;
      const Real wf = kernel.value(std::sqrt(r2));
      sum_w += wf;
      sum_p += prs[f] * wf;
      for (int k = 0; k < Dim; ++k) {
        rho_r[k] += rho[f] * dx[k] * wf;
        v[k] += vel[k][f] * wf;
      }
    }
    Real p = background;  // no fluid within 2h: the wall is at rest at p = p_b
    if (sum_w > 0) {
      for (int k = 0; k < Dim; ++k)
        sum_p += body[k] * rho_r[k];
      p = sum_p / sum_w;
    }
    // The inverse Tait equation (of p - p_b); a tension beyond -B (no density) is held just
    // above it.
    const Real base = std::max(Real(1) + (p - background) * inv_b, Real(1e-3));
    const Real rho_w = rho0 * std::pow(base, Real(1) / Real(7));
    const Real ratio = rho_w / rho0;
    wall_rho_[b] = rho_w;
    wall_sound_[b] = c0 * ratio * ratio * ratio;
    wall_p_rho2_[b] = p / (rho_w * rho_w);
    particles_.pressure[w] = p;  // readable wall pressure (sensors, snapshots)
    particles_.density[w] = rho_w;
    for (int k = 0; k < Dim; ++k)
      wall_vel_[k][b] = no_slip && sum_w > 0 ? -v[k] / sum_w : Real(0);
  }
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::evaluate_rates(bool at_predictor) {
  const auto& pos = at_predictor ? pos_half_ : particles_.position;
  const auto& vel = at_predictor ? vel_half_ : particles_.velocity;
  const auto& rho = at_predictor ? rho_half_ : particles_.density;
  const auto& snd = at_predictor ? sound_half_ : sound_;
  const auto& pr2 = at_predictor ? p_rho2_half_ : p_rho2_;
  const auto& prs = at_predictor ? prs_half_ : particles_.pressure;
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
      extrapolate_walls(kernel, pos, vel, rho, prs);
    if (sph_.simd_pair_loop &&
        simd_pair_loop(pos, vel, rho, snd, pr2, extended, team_size(sph_.threads)))
      return;
    if (extended) {
      pair_loop<true>(kernel, pos, vel, rho, snd, pr2);
    } else {
      pair_loop<false>(kernel, pos, vel, rho, snd, pr2);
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
  evaluate_rates(false);
  return Rates{accel_, drho_};
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::step(double max_dt) {
  const Stopwatch step_time;
  observer_seconds_ = 0;
  const int team = team_size(sph_.threads);
  auto& part = particles_;
  const Real h = static_cast<Real>(sph_.smoothing_length);

  if (distribution_)
    begin_distributed_step();
  const std::size_t nf = particles_.n_fluid;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(nf);
  if (sph_.reorder_every > 0 && steps_ % static_cast<std::uint64_t>(sph_.reorder_every) == 0) {
    // Counted as search time: it serves the search and the pair loops, like the paper's cell
    // maintenance.
    const Stopwatch reorder_time;
    reorder_particles(0, nf);
    timers_.search += reorder_time.seconds();
  }
  // Stage 1: rates at y^n.
  find_neighbours(part.position);
  if (sph_.shepard_every > 0 && steps_ > 0 &&
      steps_ % static_cast<std::uint64_t>(sph_.shepard_every) == 0) {
    if (sph_.kernel == KernelKind::cubic_spline) {
      shepard_filter(CubicSplineKernel<Dim, Real>(h));
    } else {
      shepard_filter(WendlandC2Kernel<Dim, Real>(h));
    }
  }
  // Sound speeds of y^n (pressures are kept consistent with densities after every step).
  update_pressure(part.density, part.pressure, sound_, p_rho2_);
  evaluate_rates(false);

  double dt = time_params_.step;
  if (time_params_.variable) {
    // Monaghan & Kos (1999): dt = cfl min(dt_f, dt_cv).
    const double hd = sph_.smoothing_length;
    double dt_min = std::numeric_limits<double>::infinity();
#pragma omp parallel for schedule(static) num_threads(team) reduction(min : dt_min)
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
    dt = std::min(time_params_.cfl * dt_min, viscous_step_bound());
    if (time_params_.max_step > 0)
      dt = std::min(dt, time_params_.max_step);
    if (!std::isfinite(dt))
      dt = time_params_.max_step > 0 ? time_params_.max_step : 1e-4;
  }
  dt = std::min(dt, max_dt);
  dt_next_ = dt;
  const Real half = static_cast<Real>(0.5 * dt);
  const Real full = static_cast<Real>(dt);

  // Predictor: y* = y^n + dt/2 F(y^n).
#pragma omp parallel for schedule(static) num_threads(team)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    for (int k = 0; k < Dim; ++k) {
      pos_half_[k][i] = part.position[k][i] + half * drift_[k][i];
      vel_half_[k][i] = part.velocity[k][i] + half * accel_[k][i];
    }
    rho_half_[i] = part.density[i] + half * drho_[i];
  }
  wrap_positions(pos_half_, nf);
  if (distribution_) {
    // The ghosts of y*, as their owners computed (and wrapped) them.
    check_halo_margin();
    std::vector<Real>* predicted[2 * Dim + 1];
    for (int k = 0; k < Dim; ++k) {
      predicted[2 * k] = &pos_half_[k];
      predicted[2 * k + 1] = &vel_half_[k];
    }
    predicted[2 * Dim] = &rho_half_;
    distribution_->refresh_ghosts(predicted);
  }
  update_pressure(rho_half_, prs_half_, sound_half_, p_rho2_half_);

  // Stage 2: rates at y*; corrector y^{n+1} = y^n + dt F(y*).
  find_neighbours(pos_half_);
  evaluate_rates(true);
#pragma omp parallel for schedule(static) num_threads(team)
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

  ++steps_;
  // A fixed step's time is steps * dt (no drift from summing rounded steps).
  time_ = time_params_.variable ? time_ + dt : double(steps_) * time_params_.step;
  timers_.total += step_time.seconds() - observer_seconds_;
  observer_seconds_ = 0;
  const Stopwatch check_time;
  remove_lost_and_check();
  timers_.total += check_time.seconds();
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

namespace {
// The solver's state (docs/design.md, "Interrupt, resume and checkpoints"): the magic, dimension
// and precision, the counts, time and step size, then every particle field, on the codec of every
// binary file sphns reads back (sphns/core/binary_codec.hpp).
constexpr char checkpoint_magic[8] = {'S', 'P', 'H', 'N', 'S', 'C', 'K', '2'};

template <class T>
void put_field(detail::BinaryWriter& w, const std::vector<T>& v) {
  if (!v.empty())
    w.bytes().append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}
template <class T>
void get_field(detail::BinaryReader& r, std::vector<T>& v, std::size_t n, const char* what) {
  v.resize(n);
  const std::string_view bytes = r.take(std::uint64_t{n} * sizeof(T), what);
  if (!bytes.empty())
    std::memcpy(v.data(), bytes.data(), bytes.size());
}
}  // namespace

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::save_state(std::ostream& out) const {
  // A distributed run writes the whole set, as a serial run without reordering holds it.
  ParticleSet<Dim, Real> gathered;
  if (distribution_) {
    gathered = distribution_->gather(particles_);
    if (distribution_->rank() != 0)
      return;
  }
  const ParticleSet<Dim, Real>& set = distribution_ ? gathered : particles_;
  detail::BinaryWriter w;
  w.bytes().append(checkpoint_magic, sizeof checkpoint_magic);
  w.put(std::uint32_t{Dim});
  w.put(std::uint32_t{sizeof(Real)});
  w.put(std::uint64_t{set.size()});
  w.put(std::uint64_t{set.n_fluid});
  w.put(std::uint64_t{steps_});
  w.put(std::uint64_t{lost_});
  w.put(std::uint64_t{initial_fluid_});
  w.put(time_);
  w.put(dt_next_);
  for (int k = 0; k < Dim; ++k)
    put_field(w, set.position[k]);
  for (int k = 0; k < Dim; ++k)
    put_field(w, set.velocity[k]);
  put_field(w, set.density);
  put_field(w, set.pressure);
  put_field(w, set.id);
  out.write(w.bytes().data(), static_cast<std::streamsize>(w.bytes().size()));
  if (!out)
    throw InvalidInput("checkpoint: write failed");
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::restore_state(std::istream& in) {
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  detail::BinaryReader r(bytes, "checkpoint", bytes.size());
  if (r.take(sizeof checkpoint_magic, "magic") !=
      std::string_view(checkpoint_magic, sizeof checkpoint_magic)) {
    r.fail("not an sphns checkpoint (bad magic)");
  }
  const auto dim = r.get<std::uint32_t>("dimension");
  const auto real_size = r.get<std::uint32_t>("precision");
  if (dim != Dim) {
    r.fail("dimension " + std::to_string(dim) + " but the solver is " + std::to_string(Dim) + "D");
  }
  if (real_size != sizeof(Real)) {
    r.fail(std::to_string(real_size) + "-byte reals but the solver uses " +
           std::to_string(sizeof(Real)));
  }
  const auto n = r.get<std::uint64_t>("particle count");
  const auto nf = r.get<std::uint64_t>("fluid count");
  const auto steps = r.get<std::uint64_t>("step count");
  const auto lost = r.get<std::uint64_t>("lost count");
  const auto initial = r.get<std::uint64_t>("initial fluid count");
  const auto t = r.get<double>("time");
  const auto dt = r.get<double>("step size");
  if (nf > n || n > (std::uint64_t{1} << 32))
    r.fail("bad particle counts");
  ParticleSet<Dim, Real> set;
  for (int k = 0; k < Dim; ++k)
    get_field(r, set.position[k], n, "positions");
  for (int k = 0; k < Dim; ++k)
    get_field(r, set.velocity[k], n, "velocities");
  get_field(r, set.density, n, "densities");
  get_field(r, set.pressure, n, "pressures");
  get_field(r, set.id, n, "particle ids");
  if (!distinct_below(set.id, n + lost))
    r.fail("the particle ids repeat or exceed the particle count");
  set.n_fluid = nf;
  particles_ = distribution_ ? distribution_->distribute(set) : std::move(set);
  steps_ = steps;
  lost_ = lost;
  initial_fluid_ = initial;
  time_ = t;
  dt_next_ = dt;
  renumbered();
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::renumbered() {
  sets_->invalidate();
  resize_work();
  update_row_keys();
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::distribute(std::unique_ptr<Distribution<Dim, Real>> distribution) {
  if (sph_.reorder_every > 0) {
    throw InvalidParameter(
        "sph.reorder_every > 0 is not supported in a distributed run (the halo's send lists "
        "hold the owned particles' slots between two choices of the halo)");
  }
  distribution_ = std::move(distribution);
  particles_ = distribution_->distribute(particles_);
  renumbered();
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::begin_distributed_step() {
  const std::vector<std::uint32_t> before = particles_.id;
  const std::size_t owned = particles_.n_fluid, ghosts = particles_.n_ghost;
  distribution_->begin_step(particles_);
  // The same particles in the same slots (nothing migrated, the same ghosts): the search's
  // lists and grids still hold, as in a serial step.
  if (particles_.n_fluid == owned && particles_.n_ghost == ghosts && particles_.id == before)
    return;
  renumbered();  // new ghosts, new owned particles
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::check_halo_margin() {
  // The ghosts were chosen within the halo width of the subdomain; the second evaluation is
  // exact while no particle has moved more than halo_margin() since. begin_step() chooses them
  // again at half of it, so only a step far beyond the stability bound gets here.
  const double largest = distribution_->largest_move(pos_half_);
  if (largest > distribution_->halo_margin()) {
    throw SimulationDiverged("the run stopped at " + where(steps_ + 1, time_) +
                             ": a particle moved " + std::to_string(largest) +
                             " m since the halo was chosen, more than its margin " +
                             std::to_string(distribution_->halo_margin()) +
                             " m (raise mpi.halo_skin or lower time.step)");
  }
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::agree_or_throw(const std::string& local) {
  const std::string message = distribution_ ? distribution_->first_error(local) : local;
  if (!message.empty())
    throw SimulationDiverged(message);
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::update_row_keys() {
  if (!distribution_) {
    row_key_.clear();  // serial runs sort by index, as they always have
    return;
  }
  // The serial order of a pair sum: fluid before boundary, ascending id within each.
  const std::size_t n = particles_.size(), fe = particles_.fluid_end();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), std::uint32_t{0});
  const auto& id = particles_.id;
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const bool fa = a < fe, fb = b < fe;
    return fa != fb ? fa : id[a] < id[b];
  });
  row_key_.resize(n);
  for (std::size_t r = 0; r < n; ++r)
    row_key_[order[r]] = static_cast<std::uint32_t>(r);
}

template <int Dim, std::floating_point Real>
void Solver<Dim, Real>::invalidate_search() {
  const Stopwatch invalidate_time;
  sets_->invalidate();
  timers_.search += invalidate_time.seconds();
}

#define SPHNS_INST(D, R)                                                               \
  template class Solver<D, R>;                                                         \
  template ParticleSet<D, R> make_hydrostatic_particles<D, R>(const PointCloud<D, R>&, \
                                                              const SphParams&, double);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
