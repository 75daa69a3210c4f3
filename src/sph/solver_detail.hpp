#pragma once
// Helpers shared by the solver's source files (src/sph/solver.cpp, integration.cpp,
// neighbour_rows.cpp, pair_loop.cpp, walls.cpp, solver_state.cpp); private to the sph layer.

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "sphns/search/params.hpp"

namespace sphns::detail {

/// The team size of a num_threads clause for a requested count (0: OpenMP's default).
inline int team_size(int requested) {
#ifdef _OPENMP
  return requested > 0 ? requested : omp_get_max_threads();
#else
  return requested > 0 ? requested : 1;
#endif
}

/// "step N (t = T s)", for the messages of a failed step.
inline std::string where(std::uint64_t step, double time) {
  std::ostringstream s;
  s << "step " << step << " (t = " << time << " s)";
  return s.str();
}

// r_ij = r_i - r_j into dx (minimum image when Wrap: the search's operations, so that a pair's
// cut at 2h is the search's) and its squared length, summed over the axes in order.
template <bool Wrap, int Dim, std::floating_point Real>
inline Real pair_displacement(const std::array<Real, Dim>& xi,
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

// Whether every id is below `bound` and none repeats.
inline bool distinct_below(const std::vector<std::uint32_t>& ids, std::size_t bound) {
  std::vector<bool> seen(bound, false);
  for (const std::uint32_t id : ids) {
    if (id >= bound || seen[id])
      return false;
    seen[id] = true;
  }
  return true;
}

}  // namespace sphns::detail
