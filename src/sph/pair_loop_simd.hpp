#pragma once
// The SIMD pair loop (private to sphns_sph; src/sph/pair_loop_simd.cpp): the paper's scheme,
// and with PairLoopOptions::extended the options beyond it (dummy walls, laminar viscosity,
// density diffusion, shifting, periodic axes, a body force).
//
// Solver::pair_loop<false> (src/sph/pair_loop.cpp) is the plain reference of the paper's scheme,
// Solver::pair_loop<true> the one of the options. The SIMD loop computes the same rates bit for
// bit: it runs ACROSS fluid particles, one lane per particle i, and each
// lane walks its own neighbour row in list order with the reference's operations in the
// reference's order (no fused multiply-adds: -ffp-contract=off; division and square root are
// correctly rounded in every Highway target). Lanes whose row is done, or whose entry is beyond
// the support, keep their sums through a select, never through an added zero.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sphns/search/neighbour_list.hpp"
#include "sphns/sph/hydrostatic.hpp"
#include "sphns/sph/kernel.hpp"
#include "sphns/sph/params.hpp"

namespace sphns::detail {

/// The neighbour rows rearranged for the lanes (rebuilt at every evaluation, kept for its
/// capacity). Fluid particles are taken in blocks of `lanes` consecutive indices; block b's
/// entries are `steps` vectors of `lanes` indices, entry (t, l) being the t-th entry of row
/// b lanes + l (or 0, masked, past the row's end). With sorted rows a block holds first its
/// fluid phase (the rows' fluid neighbours, j < n_fluid) and then its boundary phase, as the
/// reference takes them; unsorted rows are one mixed phase in row order.
struct PairLoopLanes {
  std::size_t lanes = 0;
  /// What the layout was built from (Solver's count of list writes, rows, lanes): the buffered
  /// lists stay the same for several evaluations, and so does the layout.
  std::uint64_t list_version = 0;
  std::size_t n_fluid = 0;    ///< Rows: the owned fluid.
  std::size_t fluid_end = 0;  ///< Neighbours j < fluid_end are fluid (owned or ghosts).
  bool sorted = false;
  bool built = false;
  std::vector<std::int32_t> entries;
  std::vector<std::size_t> block_start;  ///< Offset of block b in `entries`; n_blocks + 1.
  std::vector<std::int32_t> steps;       ///< Per block: fluid-phase steps, boundary-phase steps.
  std::vector<std::int32_t> lengths;     ///< Per block: `lanes` phase-1 lengths, `lanes` phase-2.
};

/// The options of Solver::pair_loop<true>, for the SIMD loop (unused unless `extended`).
template <int Dim, class Real>
struct PairLoopOptions {
  bool extended = false;             ///< Run the reference pair_loop<true>'s operations.
  std::array<bool, Dim> periodic{};  ///< Axes wrapped by the minimum image (MinimumImage).
  std::array<Real, Dim> period{}, half_period{};
  std::array<Real, Dim> body{};  ///< Body acceleration added after gravity.
  bool laminar = false;          ///< Laminar viscosity instead of the artificial one.
  Real m_four_nu = 0;
  DensityDiffusion diffusion = DensityDiffusion::none;
  Real diffusion_coef = 0;
  const HydrostaticDifference<Real>* hydrostatic = nullptr;  ///< Fourtakas' rho^H_ji.
  bool dummy = false, no_slip = false;  ///< Dummy walls (Adami et al. 2012), no-slip or not.
  // The walls' extrapolated state, wall b = particle fluid_end + b.
  const Real* wall_rho = nullptr;
  const Real* wall_sound = nullptr;
  const Real* wall_p_rho2 = nullptr;
  std::array<const Real*, Dim> wall_v{};
  bool shifting = false;  ///< Writes grad C_i into `shift` (0 where div r_i < surface_div_r).
  Real surface_div_r = 0;
  std::array<Real*, Dim> shift{};
};

/// Values per particle in PairLoopData::record: x, v, rho, c, p / rho^2, then zeros to a
/// multiple of 4 in double (8 in 2D: one 64-byte line; 12 in 3D) and of 8 in float (8 in 2D,
/// 16 in 3D), the widths the SIMD loop's transposes take. A fluid particle's are its own; a
/// dummy wall particle's its position and its extrapolated state (PairLoopOptions' wall
/// arrays); a repulsive wall particle's its position and zeros.
template <int Dim, class Real>
inline constexpr std::size_t record_stride = sizeof(Real) == 8 ? (2 * Dim + 3 + 3) / 4 * 4
                                                               : (2 * Dim + 3 + 7) / 8 * 8;

/// Everything one evaluation of the rates reads and writes, as raw arrays, and the constants of
/// the reference pair loop (computed from SphParams with the reference's expressions).
template <int Dim, class Real>
struct PairLoopData {
  std::array<const Real*, Dim> x{};  ///< Positions, every particle (fluid and boundary).
  std::array<const Real*, Dim> v{};  ///< Velocities, fluid particles.
  const Real* rho = nullptr;         ///< Densities, fluid particles.
  const Real* sound = nullptr;       ///< c_i, fluid particles.
  const Real* p_rho2 = nullptr;      ///< p_i / rho_i^2, fluid particles.
  /// Particle j's record (record_stride) at record + j record_stride, every particle. The
  /// lanes of a neighbour step load one record each and transpose them, where seven gathers
  /// would touch seven arrays (src/sph/pair_loop_simd.cpp, load_fields). Null where the
  /// target gathers (pair_loop_reads_records).
  const Real* record = nullptr;
  std::size_t n_fluid = 0;    ///< Rows (owned fluid).
  std::size_t fluid_end = 0;  ///< Fluid neighbours: j < fluid_end (ghosts included).
  const PairLoopLanes* lanes = nullptr;

  KernelKind kernel = KernelKind::cubic_spline;
  Real h = 0, m = 0, eta2 = 0, eps = 0, g = 0, d_rep = 0, r0 = 0, r0_2 = 0, support2 = 0;
  Real alpha = 0;           ///< Artificial viscosity's alpha.
  Real neg_alpha_half = 0;  ///< -alpha * 0.5 (artificial viscosity's leading factor).
  int p1 = 0, p2 = 0;

  std::array<Real*, Dim> accel{};
  std::array<Real*, Dim> drift{};
  Real* drho = nullptr;
  Real* max_mu = nullptr;
  PairLoopOptions<Dim, Real> options;
};

/// Lanes of the dispatched target's Real vectors.
template <class Real>
std::size_t pair_loop_lanes();

/// Whether the dispatched target's loop reads PairLoopData::record (otherwise it gathers each
/// field, and no records need be written).
template <class Real>
bool pair_loop_reads_records();

/// The rates of fluid blocks [first, last) (of data.lanes' layout).
template <int Dim, class Real>
void pair_loop_blocks(const PairLoopData<Dim, Real>& data, std::size_t first, std::size_t last);

/// Writes the records (record_stride's layout) of particles [0, n_particles) from a's arrays
/// into `record`, as a work-shared loop (`omp for`) of the calling parallel region.
template <int Dim, class Real>
void fill_records(const PairLoopData<Dim, Real>& a, Real* record, std::size_t n_particles);

/// Lays out the rows of `list` (n_fluid rows; `sorted`: the fluid neighbours, j < fluid_end,
/// before the boundary ones) for `lanes` lanes, on `threads` threads. Requires every index <
/// 2^31. Sets out's lanes, n_fluid, fluid_end, sorted and built (the caller sets list_version).
void build_pair_loop_lanes(const NeighbourList& list, std::size_t n_fluid, std::size_t fluid_end,
                           bool sorted, std::size_t lanes, int threads, PairLoopLanes& out);

}  // namespace sphns::detail
