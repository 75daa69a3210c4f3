// Parameter validation, names, position checks and the method factory.
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "sphns/core/error.hpp"
#include "sphns/core/instantiate.hpp"
#include "sphns/search/auto_tuned.hpp"
#include "sphns/search/brute_force.hpp"
#include "sphns/search/cell_list.hpp"
#include "sphns/search/cell_verlet.hpp"
#include "sphns/search/sorted_cells.hpp"
#include "sphns/search/verlet_list.hpp"

namespace sphns {

namespace {
template <class T>
std::string str(T v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}
}  // namespace

std::string_view to_string(Method m) noexcept {
  switch (m) {
    case Method::brute_force:
      return "brute-force";
    case Method::verlet_list:
      return "verlet-list";
    case Method::cell_list:
      return "cell-list";
    case Method::cell_verlet:
      return "cell-verlet";
    case Method::sorted_cells:
      return "sorted-cells";
    case Method::sorted_verlet:
      return "sorted-verlet";
    case Method::auto_tune:
      return "auto";
  }
  return "?";
}
std::string_view to_string(RefreshPolicy p) noexcept {
  return p == RefreshPolicy::paper ? "paper" : "safe";
}
std::string_view to_string(CellUpdate u) noexcept {
  return u == CellUpdate::incremental ? "incremental" : "rebuild";
}
std::string_view to_string(ListKind k) noexcept {
  return k == ListKind::full ? "full" : "half";
}

std::string_view to_string(RadiusRule r) noexcept {
  switch (r) {
    case RadiusRule::gather:
      return "gather";
    case RadiusRule::scatter:
      return "scatter";
    case RadiusRule::max:
      return "max";
    case RadiusRule::mean:
      return "mean";
  }
  return "?";
}

Method parse_method(std::string_view name) {
  for (Method m : all_methods) {
    if (name == to_string(m))
      return m;
  }
  throw InvalidParameter("unknown search method '" + std::string(name) +
                         "' (expected brute-force, verlet-list, cell-list, cell-verlet, "
                         "sorted-cells, sorted-verlet or auto)");
}
RefreshPolicy parse_refresh_policy(std::string_view name) {
  if (name == "paper")
    return RefreshPolicy::paper;
  if (name == "safe")
    return RefreshPolicy::safe;
  throw InvalidParameter("unknown refresh policy '" + std::string(name) +
                         "' (expected paper or safe)");
}
CellUpdate parse_cell_update(std::string_view name) {
  if (name == "incremental")
    return CellUpdate::incremental;
  if (name == "rebuild")
    return CellUpdate::rebuild;
  throw InvalidParameter("unknown cell update '" + std::string(name) +
                         "' (expected incremental or rebuild)");
}
ListKind parse_list_kind(std::string_view name) {
  if (name == "full")
    return ListKind::full;
  if (name == "half")
    return ListKind::half;
  throw InvalidParameter("unknown list kind '" + std::string(name) + "' (expected full or half)");
}

RadiusRule parse_radius_rule(std::string_view name) {
  for (const RadiusRule r :
       {RadiusRule::gather, RadiusRule::scatter, RadiusRule::max, RadiusRule::mean}) {
    if (name == to_string(r))
      return r;
  }
  throw InvalidParameter("unknown radius rule '" + std::string(name) +
                         "' (expected gather, scatter, max or mean)");
}

template <int Dim, std::floating_point Real>
void Box<Dim, Real>::validate(std::string_view name) const {
  for (int k = 0; k < Dim; ++k) {
    if (!std::isfinite(lower[k]) || !std::isfinite(upper[k])) {
      throw InvalidParameter(std::string(name) + ": bound on axis " + str(k) + " is not finite");
    }
    if (lower[k] > upper[k]) {
      throw InvalidParameter(std::string(name) + ": lower bound " + str(lower[k]) +
                             " exceeds upper bound " + str(upper[k]) + " on axis " + str(k));
    }
  }
}

void TunerOptions::validate() const {
  if (trial_searches < 1)
    throw InvalidParameter("tuner.trial_searches must be >= 1");
  if (exploit_searches < 1)
    throw InvalidParameter("tuner.exploit_searches must be >= 1");
  if (!(hysteresis >= 0 && hysteresis < 1)) {
    throw InvalidParameter("tuner.hysteresis must be in [0, 1)");
  }
}

template <int Dim, std::floating_point Real>
void Domain<Dim, Real>::validate(Real radius) const {
  if (box)
    box->validate("domain.box");
  for (int k = 0; k < Dim; ++k) {
    if (!periodic[k])
      continue;
    if (!box)
      throw InvalidParameter("domain: axis " + str(k) + " is periodic but no box is given");
    const Real length = box->upper[k] - box->lower[k];
    if (!(length > 0) || !std::isfinite(length)) {
      throw InvalidParameter("domain: periodic axis " + str(k) + " has length " + str(length) +
                             "; it must be finite and > 0");
    }
    if (!(radius < length / 2)) {
      throw InvalidParameter("domain: the cut-off radius " + str(radius) +
                             " must be below half the periodic length " + str(length) +
                             " on axis " + str(k));
    }
  }
}

template <std::floating_point Real>
void VerletOptions<Real>::validate() const {
  if (!std::isfinite(skin) || skin < 0) {
    throw InvalidParameter("verlet.skin must be finite and >= 0 (got " + str(skin) + ")");
  }
  if (!std::isfinite(paper_factor) || paper_factor <= 0) {
    throw InvalidParameter("verlet.paper_factor must be finite and > 0 (got " + str(paper_factor) +
                           ")");
  }
}

template <int Dim, std::floating_point Real>
void GridOptions<Dim, Real>::validate() const {
  if (!std::isfinite(cell_size) || cell_size < 0) {
    throw InvalidParameter("grid.cell_size must be finite and >= 0 (got " + str(cell_size) +
                           "; 0 means the search radius)");
  }
  if (memory_limit_bytes == 0)
    throw InvalidParameter("grid.memory_limit_bytes must be > 0");
}

template <int Dim, std::floating_point Real>
void SearchParams<Dim, Real>::validate() const {
  if (!std::isfinite(radius) || radius <= 0) {
    throw InvalidParameter("radius must be finite and > 0 (got " + str(radius) + ")");
  }
  verlet.validate();
  if (uses_verlet() && !(verlet.skin > 0)) {
    throw InvalidParameter(std::string("method ") + std::string(to_string(method)) +
                           " needs verlet.skin > 0 (alpha = rv/rc > 1); got skin " +
                           str(verlet.skin));
  }
  if (!std::isfinite(radius + verlet.skin)) {
    throw InvalidParameter("radius + skin overflows");
  }
  grid.validate();
  domain.validate(radius);
  if (threads < 0)
    throw InvalidParameter("threads must be >= 0 (0 = OpenMP's default)");
  if (method == Method::auto_tune)
    tuner.validate();
  if (method == Method::sorted_verlet && verlet.refresh != RefreshPolicy::safe) {
    throw InvalidParameter("method sorted-verlet supports only refresh = safe");
  }
}

template <int Dim, std::floating_point Real>
void check_positions(const Positions<Dim, Real>& positions) {
  const std::size_t n = positions.size();
  for (int k = 1; k < Dim; ++k) {
    if (positions.coord[k].size() != n) {
      throw InvalidInput("positions: axis " + str(k) + " has " + str(positions.coord[k].size()) +
                         " values but axis 0 has " + str(n));
    }
  }
  if (positions.moving() > n) {
    throw InvalidInput("positions: n_moving = " + str(positions.n_moving) +
                       " exceeds the particle count " + str(n));
  }
  if (n >= std::numeric_limits<Index>::max()) {
    throw InvalidInput("positions: " + str(n) + " particles exceed the 32-bit index limit");
  }
  for (int k = 0; k < Dim; ++k) {
    const AxisView<Real> x = positions.coord[k];
    if (n > 0 && x.first() == nullptr)
      throw InvalidInput("positions: axis " + str(k) + " has " + str(n) + " values at address 0");
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(x[i])) {
        throw InvalidInput("positions: particle " + str(i) + " has a non-finite coordinate " +
                           str(x[i]) + " on axis " + str(k));
      }
    }
  }
  if (positions.radii.empty())
    return;
  if (positions.radii.size() != n) {
    throw InvalidInput("positions: " + str(positions.radii.size()) + " radii for " + str(n) +
                       " particles");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Real r = positions.radii[i];
    if (!std::isfinite(r) || r < 0) {
      throw InvalidInput("positions: particle " + str(i) + " has the radius " + str(r) +
                         " (a radius must be finite and >= 0)");
    }
  }
}

template <int Dim, std::floating_point Real>
Positions<Dim, Real> interleaved_positions(std::span<const Real> xyz, std::size_t n_moving,
                                           std::span<const Real> radii) {
  constexpr auto D = std::size_t{Dim};
  if (xyz.size() % D != 0) {
    throw InvalidInput("positions: an interleaved array of " + str(xyz.size()) +
                       " values is not a whole number of " + str(Dim) + "D points");
  }
  Positions<Dim, Real> p;
  for (std::size_t k = 0; k < D; ++k)
    p.coord[k] = AxisView<Real>(xyz.empty() ? xyz.data() : xyz.data() + k, xyz.size() / D, D);
  p.n_moving = n_moving;
  p.radii = radii;
  return p;
}

namespace detail {
template <int Dim, std::floating_point Real>
void check_radii(const Positions<Dim, Real>& positions, const SearchParams<Dim, Real>& params) {
  if (positions.radii.empty())
    return;
  if (!accepts_radii(params.method)) {
    throw InvalidParameter("method " + std::string(to_string(params.method)) +
                           " takes no radius per point (brute-force, sorted-cells and "
                           "sorted-verlet do)");
  }
  if (params.list_kind == ListKind::half && !is_symmetric(params.radius_rule)) {
    throw InvalidParameter("half lists need a symmetric radius rule (max or mean); the rule " +
                           std::string(to_string(params.radius_rule)) +
                           " gives j to i without i to j");
  }
  const std::size_t n = positions.radii.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (positions.radii[i] > params.radius) {
      throw InvalidInput("positions: particle " + str(i) + " has the radius " +
                         str(positions.radii[i]) + ", above the search radius " +
                         str(params.radius) + " (the upper bound of the radii)");
    }
  }
}
}  // namespace detail

template <int Dim, std::floating_point Real>
std::unique_ptr<NeighbourSearch<Dim, Real>> make_search(const SearchParams<Dim, Real>& params) {
  params.validate();
  switch (params.method) {
    case Method::brute_force:
      return std::make_unique<BruteForceSearch<Dim, Real>>(params);
    case Method::verlet_list:
      return std::make_unique<VerletListSearch<Dim, Real>>(params);
    case Method::cell_list:
      return std::make_unique<CellListSearch<Dim, Real>>(params);
    case Method::cell_verlet:
      return std::make_unique<CellVerletSearch<Dim, Real>>(params);
    case Method::sorted_cells:
      return std::make_unique<SortedCellsSearch<Dim, Real>>(params);
    case Method::sorted_verlet:
      return std::make_unique<SortedVerletSearch<Dim, Real>>(params);
    case Method::auto_tune:
      return std::make_unique<AutoTunedSearch<Dim, Real>>(params);
  }
  throw InvalidParameter("unknown search method");
}

template struct VerletOptions<float>;
template struct VerletOptions<double>;
#define SPHNS_INST(D, R)                                                                      \
  template struct Box<D, R>;                                                                  \
  template struct GridOptions<D, R>;                                                          \
  template struct Domain<D, R>;                                                               \
  template struct SearchParams<D, R>;                                                         \
  template void check_positions<D, R>(const Positions<D, R>&);                                \
  template Positions<D, R> interleaved_positions<D, R>(std::span<const R>, std::size_t,       \
                                                       std::span<const R>);                   \
  template void detail::check_radii<D, R>(const Positions<D, R>&, const SearchParams<D, R>&); \
  template std::unique_ptr<NeighbourSearch<D, R>> make_search<D, R>(const SearchParams<D, R>&);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
