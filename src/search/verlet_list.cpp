#include "sphns/search/verlet_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sphns/core/instantiate.hpp"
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
    std::vector<Index>& to_refresh, [[maybe_unused]] int threads) {
  to_refresh.clear();
  if (!built_ || positions.size() != size_ || positions.moving() != n_moving_) {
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
    const auto count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static) \
    reduction(max                                                               \
              : max_d2)
    for (std::ptrdiff_t i = 0; i < count; ++i)
      max_d2 = std::max(max_d2, moved2(static_cast<std::size_t>(i), reference_));
    if (Real(4) * max_d2 < options.skin * options.skin)
      return Decision::none;  // bound (1)
    // Bound (2): non-adjacent cells are safe while 2 max |D| < rl, adjacent ones by their boxes.
    if (!cells_valid_ || Real(4) * max_d2 >= list_radius_ * list_radius_)
      return Decision::all;
    return neighbours_moved_apart(positions, options.skin, threads) ? Decision::all
                                                                    : Decision::none;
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
void VerletState<Dim, Real>::build_cells(const Positions<Dim, Real>& positions) {
  // Cells of side 2 rl from the lowest build position; an empty set, a periodic axis or too
  // many cells (scattered particles) leave bound (2) out.
  cells_valid_ = false;
  const std::size_t n = positions.size();
  if (n == 0 || image_.any || !(list_radius_ > 0))
    return;
  const Real side = Real(2) * list_radius_;
  std::array<Real, Dim> lower;
  std::size_t cells = 1;
  for (int k = 0; k < Dim; ++k) {
    const auto [lo, hi] = std::minmax_element(reference_[k].begin(), reference_[k].end());
    lower[k] = *lo;
    const Real extent = std::floor((*hi - *lo) / side);
    if (!(extent < Real(4 * n + 1024)))
      return;
    cells_per_axis_[k] = static_cast<std::size_t>(extent) + 1;
    cells *= cells_per_axis_[k];
    if (cells > 4 * n + 1024)
      return;
  }
  // Counting sort of the particles by cell (members_ in index order within a cell).
  members_.resize(n);
  cell_start_.assign(cells + 1, 0);
  std::vector<std::uint32_t> cell_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t cell = 0;
    for (int k = Dim - 1; k >= 0; --k) {
      const auto c = static_cast<std::size_t>((reference_[k][i] - lower[k]) / side);
      cell = cell * cells_per_axis_[k] + std::min(c, cells_per_axis_[k] - 1);
    }
    cell_of[i] = static_cast<std::uint32_t>(cell);
    ++cell_start_[cell + 1];
  }
  for (std::size_t c = 0; c < cells; ++c)
    cell_start_[c + 1] += cell_start_[c];
  std::vector<std::size_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    members_[fill[cell_of[i]]++] = static_cast<Index>(i);
  boxes_.resize(2 * Dim * cells);
  cells_valid_ = true;
}

template <int Dim, std::floating_point Real>
bool VerletState<Dim, Real>::neighbours_moved_apart(const Positions<Dim, Real>& positions,
                                                    Real skin, [[maybe_unused]] int threads) {
  // Each cell's box of displacement vectors (lower > upper: empty), then every cell against
  // its adjacent ones.
  const Real inf = std::numeric_limits<Real>::infinity();
  const auto cells = static_cast<std::ptrdiff_t>(cell_start_.size() - 1);
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static)
  for (std::ptrdiff_t c = 0; c < cells; ++c) {
    Real* box = boxes_.data() + 2 * Dim * static_cast<std::size_t>(c);
    std::fill_n(box, Dim, inf);
    std::fill_n(box + Dim, Dim, -inf);
    for (std::size_t m = cell_start_[c]; m < cell_start_[c + 1]; ++m) {
      const std::size_t i = members_[m];
      for (int k = 0; k < Dim; ++k) {
        const Real d = image_.wrap(k, positions.coord[k][i] - reference_[k][i]);
        box[k] = std::min(box[k], d);
        box[Dim + k] = std::max(box[Dim + k], d);
      }
    }
  }
  const Real skin2 = skin * skin;
  bool apart = false;
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static) reduction(|| \
                                                                                          : apart)
  for (std::ptrdiff_t c = 0; c < cells; ++c)
    apart = apart || boxes_apart(static_cast<std::size_t>(c), skin2);
  return apart;
}

template <int Dim, std::floating_point Real>
bool VerletState<Dim, Real>::boxes_apart(std::size_t c, Real skin2) const {
  // Cell c against each adjacent cell (offsets -1..1 per axis) of no lower index and itself:
  // whether the box of both cells' displacements has a diagonal of at least the skin.
  const Real* a = boxes_.data() + 2 * Dim * c;
  if (a[0] > a[Dim])
    return false;  // empty
  std::array<std::size_t, Dim> at, stride;
  std::size_t s = 1;
  for (int k = 0; k < Dim; ++k) {
    stride[k] = s;
    at[k] = c / s % cells_per_axis_[k];
    s *= cells_per_axis_[k];
  }
  constexpr int stencil = Dim == 2 ? 9 : 27;
  for (int o = 0; o < stencil; ++o) {
    std::size_t other = 0;
    bool inside = true;
    for (int k = 0, code = o; k < Dim; ++k, code /= 3) {
      const std::ptrdiff_t q = static_cast<std::ptrdiff_t>(at[k]) + code % 3 - 1;
      inside = inside && q >= 0 && q < static_cast<std::ptrdiff_t>(cells_per_axis_[k]);
      other += static_cast<std::size_t>(q) * stride[k];
    }
    if (!inside || other < c)
      continue;
    const Real* b = boxes_.data() + 2 * Dim * other;
    if (b[0] > b[Dim])
      continue;
    Real diagonal2 = 0;
    for (int k = 0; k < Dim; ++k) {
      const Real extent = std::max(a[Dim + k], b[Dim + k]) - std::min(a[k], b[k]);
      diagonal2 += extent * extent;
    }
    if (diagonal2 >= skin2)
      return true;
  }
  return false;
}

template <int Dim, std::floating_point Real>
void VerletState<Dim, Real>::mark_all_built(const Positions<Dim, Real>& positions,
                                            Real list_radius) {
  built_ = true;
  size_ = positions.size();
  n_moving_ = positions.moving();
  for (int k = 0; k < Dim; ++k) {
    reference_[k].assign(positions.coord[k].begin(), positions.coord[k].end());
    previous_[k].assign(positions.coord[k].begin(),
                        positions.coord[k].begin() + static_cast<std::ptrdiff_t>(n_moving_));
  }
  travelled_.assign(n_moving_, Real(0));
  list_radius_ = list_radius;
  build_cells(positions);
}

template <int Dim, std::floating_point Real>
std::size_t VerletState<Dim, Real>::bytes() const noexcept {
  std::size_t b = potential_.bytes() + scratch_.bytes() + travelled_.capacity() * sizeof(Real) +
                  members_.capacity() * sizeof(Index) +
                  cell_start_.capacity() * sizeof(std::size_t) + boxes_.capacity() * sizeof(Real);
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
    build_from_pairs(positions.moving(), first_, second_, ListKind::full, state_.potential());
    state_.mark_all_built(positions, rl);
    ++stats.full_rebuilds;
    stats.refreshed_particles += positions.moving();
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
