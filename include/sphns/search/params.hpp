#pragma once
/// \file
/// Parameters of the neighbour-search methods, each struct with a `validate()` that names what
/// is wrong.

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "sphns/search/neighbour_list.hpp"
#include "sphns/search/positions.hpp"

namespace sphns {

/// The search methods. The first four are the paper's (Section 2).
enum class Method : std::uint8_t {
  brute_force,  ///< Every moving particle against all others, each pair once (Fig. 1).
  verlet_list,  ///< Lists within rv = rc + skin built by brute force, reused (Fig. 2, Eq. 3).
  cell_list,    ///< Sparse cell-linked list (Figs. 3-6), neighbours from adjoining cells.
  cell_verlet,  ///< Verlet lists filled from the cell list with the axis pre-filter (Fig. 7).
  /// Beyond the paper: cells rebuilt each search by counting sort into a dense grid, particles
  /// copied in cell order, contiguous runs of cells scanned as ranges by a branch-free
  /// SIMD distance filter (run-time dispatch), OpenMP threads. The fastest exact method.
  sorted_cells,
  /// Beyond the paper: Verlet lists built by sorted_cells at rv, with the safe refresh policy
  /// only (the factory rejects the paper's Eq. 3, which can miss pairs), filtered to rc each
  /// search.
  sorted_verlet,
  /// Beyond the paper: the online auto-tuner. Runs candidate configurations (sorted-cells at
  /// several cell sides, sorted-verlet at several skins, the paper's cell list) for a few
  /// searches each, measures their cost per search, keeps the cheapest with hysteresis, and
  /// re-tries periodically: the paper's sensitivity study done while running.
  auto_tune,
};

/// When the Verlet lists of the `verlet_list` and `cell_verlet` methods are refreshed.
enum class RefreshPolicy : std::uint8_t {
  /// The paper's Eq. 3 (Chialvo & Debenedetti): particle i's own list is refreshed when the path
  /// length it travelled since its last refresh, s_i = sum_j |r_i(t_j) - r_i(t_j-1)|, reaches
  /// a * skin (a = 0.75). It can miss neighbours: two particles approaching head-on close up to
  /// 2 * 0.75 = 1.5 skins before either list is refreshed.
  paper,
  /// All lists are rebuilt when twice the largest displacement since the last build reaches the
  /// skin (the LAMMPS "half the skin" rule). A pair's distance changes by at most the sum of the
  /// two displacements, so no pair closer than rc can have been farther than rv at the build:
  /// no neighbour is ever missed.
  safe,
};

/// How the sparse cell list follows moving particles between searches.
enum class CellUpdate : std::uint8_t {
  incremental,  ///< The paper's Fig. 10: only particles that change cell are moved.
  rebuild,      ///< Re-bin every particle from scratch each search (counting sort).
};

/// Whether `method` keeps Verlet lists between searches (verlet-list, cell-verlet,
/// sorted-verlet): the methods with a skin, a refresh policy and lists a restart rebuilds.
[[nodiscard]] constexpr bool keeps_verlet_lists(Method method) noexcept {
  return method == Method::verlet_list || method == Method::cell_verlet ||
         method == Method::sorted_verlet;
}

/// Whether `method` bins particles into cells (cell-list, cell-verlet, sorted-cells,
/// sorted-verlet): the methods that read GridParams.
[[nodiscard]] constexpr bool uses_cells(Method method) noexcept {
  return method == Method::cell_list || method == Method::cell_verlet ||
         method == Method::sorted_cells || method == Method::sorted_verlet;
}

/// Every method, in the order above.
inline constexpr Method all_methods[] = {
    Method::brute_force,  Method::verlet_list,   Method::cell_list, Method::cell_verlet,
    Method::sorted_cells, Method::sorted_verlet, Method::auto_tune};

[[nodiscard]] std::string_view to_string(Method m) noexcept;
[[nodiscard]] std::string_view to_string(RefreshPolicy p) noexcept;
[[nodiscard]] std::string_view to_string(CellUpdate u) noexcept;
[[nodiscard]] std::string_view to_string(ListKind k) noexcept;
[[nodiscard]] std::string_view to_string(RadiusRule r) noexcept;
/// Parse the names printed by to_string ("brute-force", "verlet-list", "cell-list",
/// "cell-verlet", "sorted-cells", "sorted-verlet", "auto"; "paper", "safe"; "incremental",
/// "rebuild"; "full", "half"; "gather", "scatter", "max", "mean"). Throw InvalidParameter naming
/// the accepted values.
Method parse_method(std::string_view name);
RefreshPolicy parse_refresh_policy(std::string_view name);
CellUpdate parse_cell_update(std::string_view name);
ListKind parse_list_kind(std::string_view name);
RadiusRule parse_radius_rule(std::string_view name);

/// Whether `method` accepts a radius per point (Positions::radii): brute-force, sorted-cells and
/// sorted-verlet. The others throw InvalidParameter when given radii.
[[nodiscard]] constexpr bool accepts_radii(Method method) noexcept {
  return method == Method::brute_force || method == Method::sorted_cells ||
         method == Method::sorted_verlet;
}

/// An axis-aligned box [lower, upper] (both faces included).
template <int Dim, std::floating_point Real>
struct Box {
  std::array<Real, std::size_t{Dim}> lower{};
  std::array<Real, std::size_t{Dim}> upper{};
  /// Throws InvalidParameter unless every bound is finite and lower <= upper.
  void validate(std::string_view name = "domain") const;
};

/// The search domain: an optional fixed box and a periodic flag per axis.
///
/// Contract (docs/design.md, "Periodic domains"):
/// - Without a box the domain is unbounded (grids follow the particles' bounding box).
/// - With a box, every particle must lie in it: in [lower, upper] on a non-periodic axis and in
///   [lower, upper) on a periodic one. A particle outside is InvalidInput naming the particle and
///   the axis; the caller wraps positions into the box.
/// - On a periodic axis of length L = upper - lower (computed in Real) the displacement follows
///   the minimum-image convention: d = x_j - x_i, then d -= L if d > L/2, or d += L if
///   d < -L/2 (MinimumImage::wrap), in the working precision. The squared distance sums these d
///   in the fixed axis order; a pair is a neighbour when it is strictly below rc^2.
/// - rc must be below L/2 on every periodic axis (InvalidParameter otherwise), so that at most
///   one image of a particle is within rc.
template <int Dim, std::floating_point Real>
struct Domain {
  std::optional<Box<Dim, Real>> box;  ///< Fixed bounds; required when any axis is periodic.
  std::array<bool, std::size_t{Dim}> periodic{};  ///< periodic[k]: axis k wraps around.

  [[nodiscard]] bool any_periodic() const noexcept {
    for (const bool p : periodic)
      if (p)
        return true;
    return false;
  }
  /// The minimum-image lengths of the periodic axes (infinite on the others).
  [[nodiscard]] MinimumImage<Dim, Real> minimum_image() const noexcept {
    MinimumImage<Dim, Real> image;
    for (int k = 0; k < Dim; ++k) {
      const auto axis = static_cast<std::size_t>(k);
      if (periodic[axis] && box)
        image.set_length(k, box->upper[axis] - box->lower[axis]);
    }
    return image;
  }
  /// Throws InvalidParameter for an invalid box, a periodic axis without a box or with an empty
  /// extent, or a cut-off `radius` not below L/2 on a periodic axis.
  void validate(Real radius) const;
};

/// Verlet-list options (`verlet_list`, `cell_verlet`).
template <std::floating_point Real>
struct VerletOptions {
  /// rv - rc, in length units (the paper's V_skin). Must be > 0 for the Verlet methods.
  Real skin = 0;
  RefreshPolicy refresh = RefreshPolicy::safe;
  /// The paper's empirical a of Eq. 3 (0.75); used by RefreshPolicy::paper only.
  Real paper_factor = Real(0.75);
  void validate() const;
};

/// The default cell side of sorted-cells and sorted-verlet with a radius per point, as a fraction
/// of their upper bound: smaller cells let a point with a small radius scan fewer of them
/// (measured in docs/performance.md, "A radius per point").
inline constexpr double radii_cell_fraction = 0.5;

/// Options of the sparse cell grid (`cell_list`, `cell_verlet`).
template <int Dim, std::floating_point Real>
struct GridOptions {
  /// Requested cell side L_c; 0 means "the reach radius" (rc for cell_list, rv for cell_verlet;
  /// with a radius per point, radii_cell_fraction of it for sorted_cells and sorted_verlet).
  /// Any positive side works: the stencil spans ceil(reach / L_c) cells each way. The grid may
  /// enlarge the side by a few ulps so that pairs exactly at the cut-off stay within the stencil
  /// despite rounding (see SparseCellGrid).
  Real cell_size = 0;
  /// Memory cap for the grid structures (PosCel, NeiCel, PoNeiCel, per-particle data); a grid
  /// that would need more throws ResourceLimit before allocating.
  std::size_t memory_limit_bytes = std::size_t{4} << 30;
  CellUpdate update = CellUpdate::incremental;
  void validate() const;
};

/// Options of the auto-tuner (Method::auto_tune).
struct TunerOptions {
  int trial_searches = 12;     ///< Searches per candidate in a trial round.
  int exploit_searches = 600;  ///< Searches with the chosen candidate before the next round.
  /// Switch away from the current choice only if a candidate is this much cheaper (0.1: 10%).
  double hysteresis = 0.1;
  void validate() const;
};

/// Everything needed to construct any search method.
template <int Dim, std::floating_point Real>
struct SearchParams {
  /// The fast exact method by default (every method returns the same neighbour set); the
  /// paper's methods are for comparison (the run configuration has its own default,
  /// sorted-verlet: docs/cli.md).
  Method method = Method::sorted_cells;
  /// The cut-off (support) radius rc: j is a neighbour of i when |r_i - r_j|^2 < rc^2. With a
  /// radius per point (Positions::radii) it is their upper bound, which sizes the grids.
  Real radius = 0;
  /// How a pair's radius follows from the points' own radii (RadiusRule); read only when the
  /// positions carry radii.
  RadiusRule radius_rule = RadiusRule::gather;
  ListKind list_kind = ListKind::full;
  /// Used by the methods that keep Verlet lists (keeps_verlet_lists: verlet_list, cell_verlet,
  /// sorted_verlet).
  VerletOptions<Real> verlet;
  /// Used by the methods that bin into cells (uses_cells: cell_list, cell_verlet, sorted_cells,
  /// sorted_verlet).
  GridOptions<Dim, Real> grid;
  TunerOptions tuner;        ///< Used by auto_tune.
  Domain<Dim, Real> domain;  ///< Fixed box and periodic axes, for every method.

  /// rv = rc + skin: the radius of the Verlet lists (rc when the method keeps none).
  [[nodiscard]] Real verlet_radius() const noexcept {
    return uses_verlet() ? radius + verlet.skin : radius;
  }
  /// sorted_cells / sorted_verlet: threads to use (0 = OpenMP's default). Output is identical
  /// for any thread count.
  int threads = 0;
  /// The cell scan of sorted_cells (and of sorted_verlet's rebuilds): the SIMD kernels (the
  /// target is chosen at run time, search/simd.hpp) or, false, the plain branch-free reference
  /// loop kept beside them and tested against them. Both give identical lists. The Verlet
  /// methods' exact filter is a branch-free loop either way.
  bool simd = true;

  [[nodiscard]] bool uses_verlet() const noexcept { return keeps_verlet_lists(method); }
  [[nodiscard]] bool uses_grid() const noexcept { return uses_cells(method); }
  /// Throws InvalidParameter naming the first invalid field (radius not finite or <= 0, skin
  /// <= 0 for a Verlet method, a negative cell size, an invalid domain, ...).
  void validate() const;
};

}  // namespace sphns
