#include "sphns/search/verlet_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "instantiate.hpp"
#include "sphns/search/brute_force.hpp"

namespace sphns {
namespace detail {

template <int Dim, std::floating_point Real>
Real VerletState<Dim, Real>::list_radius(const Positions<Dim, Real>& positions, Real rv) {
  Real largest = 0;
  for (int k = 0; k < Dim; ++k) {
    for (const Real x : positions.coord[k])
      largest = std::max(largest, std::abs(x));
  }
  const Real eps = std::numeric_limits<Real>::epsilon();
  return rv + Real(32) * eps * (rv + largest);
}

template <int Dim, std::floating_point Real>
typename VerletState<Dim, Real>::Decision VerletState<Dim, Real>::decide(
    const Positions<Dim, Real>& positions, const VerletOptions<Real>& options,
    std::vector<Index>& to_refresh) {
  to_refresh.clear();
  if (!built_ || positions.size() != size_ || positions.n_moving != n_moving_) {
    return Decision::all;
  }
  const std::size_t n = positions.size();
  // Displacements are minimum-image ones: a particle wrapped across a periodic seam by the
  // caller moved by its wrapped displacement, and the triangle inequality of the safe policy
  // holds in the torus metric.
  auto moved2 = [&](std::size_t i, const std::array<std::vector<Real>, Dim>& from) {
    Real d2 = 0;
    for (int k = 0; k < Dim; ++k) {
      const Real d = image_.wrap(k, positions.coord[k][i] - from[k][i]);
      d2 += d * d;
    }
    return d2;
  };
  if (options.refresh == RefreshPolicy::safe) {
    // Rebuild when 2 max|r_i - r_i(build)| >= skin, i.e. 4 max d^2 >= skin^2. Every particle
    // counts, fixed ones too, since any particle can be a neighbour.
    Real max_d2 = 0;
    for (std::size_t i = 0; i < n; ++i)
      max_d2 = std::max(max_d2, moved2(i, reference_));
    return Real(4) * max_d2 >= options.skin * options.skin ? Decision::all : Decision::none;
  }
  // The paper's Eq. 3: s_i accumulates the distance travelled in each step since i's refresh.
  const Real threshold = options.paper_factor * options.skin;
  for (std::size_t i = 0; i < n_moving_; ++i) {
    travelled_[i] += std::sqrt(moved2(i, previous_));
    for (int k = 0; k < Dim; ++k)
      previous_[k][i] = positions.coord[k][i];
    if (travelled_[i] >= threshold)
      to_refresh.push_back(static_cast<Index>(i));
  }
  return to_refresh.empty() ? Decision::none : Decision::some;
}

template <int Dim, std::floating_point Real>
void VerletState<Dim, Real>::mark_all_built(const Positions<Dim, Real>& positions) {
  built_ = true;
  size_ = positions.size();
  n_moving_ = positions.n_moving;
  for (int k = 0; k < Dim; ++k) {
    reference_[k].assign(positions.coord[k].begin(), positions.coord[k].end());
    previous_[k].assign(positions.coord[k].begin(),
                        positions.coord[k].begin() + static_cast<std::ptrdiff_t>(n_moving_));
  }
  travelled_.assign(n_moving_, Real(0));
}

template <int Dim, std::floating_point Real>
std::size_t VerletState<Dim, Real>::bytes() const noexcept {
  std::size_t b = potential_.bytes() + scratch_.bytes() + travelled_.capacity() * sizeof(Real);
  for (int k = 0; k < Dim; ++k) {
    b += (reference_[k].capacity() + previous_[k].capacity()) * sizeof(Real);
  }
  return b;
}

}  // namespace detail

template <int Dim, std::floating_point Real>
VerletListSearch<Dim, Real>::VerletListSearch(const SearchParams<Dim, Real>& params)
    : detail::VerletMethod<Dim, Real>(params) {}

template <int Dim, std::floating_point Real>
bool VerletListSearch<Dim, Real>::refresh_lists(const Positions<Dim, Real>& positions) {
  const auto& p = this->params_;
  auto& stats = this->stats_;
  using State = detail::VerletState<Dim, Real>;
  const auto decision = state_.decide(positions, p.verlet, refresh_);
  if (decision == State::Decision::all) {
    const Real rl = State::list_radius(positions, p.verlet_radius());
    first_.clear();
    second_.clear();
    stats.distance_evaluations +=
        brute_force_pairs(positions, rl * rl, true, state_.image(), first_, second_);
    build_from_pairs(positions.n_moving, first_, second_, ListKind::full, state_.potential());
    state_.mark_all_built(positions);
    ++stats.full_rebuilds;
    stats.refreshed_particles += positions.n_moving;
  } else if (decision == State::Decision::some) {
    const Real rl = State::list_radius(positions, p.verlet_radius());
    const Real rl2 = rl * rl;
    const std::size_t n = positions.size();
    const auto& image = state_.image();
    std::vector<Index> row;
    state_.refresh_rows(
        refresh_,
        [&](std::size_t i, std::vector<Index>& r) {
          for (std::size_t j = 0; j < n; ++j) {
            if (j != i && squared_distance(positions, i, j, image) < rl2) {
              r.push_back(static_cast<Index>(j));
            }
          }
          stats.distance_evaluations += n - 1;
        },
        row);
    stats.refreshed_particles += refresh_.size();
  }
  stats.bytes = state_.bytes() + (first_.capacity() + second_.capacity()) * sizeof(Index);
  return decision != State::Decision::none;
}

#define SPHNS_INST(D, R)                    \
  template class detail::VerletState<D, R>; \
  template class VerletListSearch<D, R>;
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
