#include "sphns/search/cell_verlet.hpp"

#include <cmath>

#include "sphns/core/instantiate.hpp"
#include "sphns/search/cell_list.hpp"

namespace sphns {

template <int Dim, std::floating_point Real>
CellVerletSearch<Dim, Real>::CellVerletSearch(const SearchParams<Dim, Real>& params)
    : detail::VerletMethod<Dim, Real>(params) {}

template <int Dim, std::floating_point Real>
void CellVerletSearch<Dim, Real>::fill_row(const Positions<Dim, Real>& positions, std::size_t i,
                                           std::vector<Index>& row) {
  using Grid = SparseCellGrid<Dim, Real>;
  const Real rl = list_radius_;
  std::array<Real, Dim> xi;
  for (int k = 0; k < Dim; ++k)
    xi[k] = positions.coord[k][i];
  // The wrapped displacement on periodic axes (an infinite length elsewhere: no wrap).
  const auto& image = state_.image();
  std::uint64_t tests = 0;
  for (const std::uint32_t cell : grid_.adjoining(grid_.cell_of(i))) {
    const std::uint32_t k = grid_.filled_index(cell);
    if (k == Grid::empty)
      continue;
    for (const Index j : grid_.particles_of(k)) {
      if (j == i)
        continue;
      ++tests;
      // Fig. 7: a surrounding particle is a potential neighbour when every coordinate
      // difference is below rv; no distance is computed. On a periodic axis the difference is
      // the minimum-image one, so pairs across the seam pass.
      bool inside = true;
      for (int a = 0; a < Dim; ++a)
        inside &= std::abs(image.wrap(a, positions.coord[a][j] - xi[a])) < rl;
      if (inside)
        row.push_back(j);
    }
  }
  this->stats_.axis_tests += tests;
}

template <int Dim, std::floating_point Real>
bool CellVerletSearch<Dim, Real>::refresh_lists(const Positions<Dim, Real>& positions) {
  const auto& p = this->params_;
  auto& stats = this->stats_;
  using State = detail::VerletState<Dim, Real>;

  auto decision = state_.decide(positions, p.verlet, refresh_);
  // The cell list is kept up to date every step (Fig. 10, O(Nf)); the list radius with its
  // rounding margin is fixed whenever the grid is laid, since the grid's reach depends on it.
  const auto relays = stats.grid_rebuilds;
  if (!built_ || positions.size() != built_size_) {
    list_radius_ = State::list_radius(positions, p.verlet_radius());
  }
  maintain_grid(grid_, built_, built_size_, positions, list_radius_, p.grid, p.domain, stats);
  if (stats.grid_rebuilds != relays)
    decision = State::Decision::all;

  if (decision == State::Decision::all) {
    NeighbourList& pot = state_.potential();
    pot.clear(ListKind::full);
    for (std::size_t i = 0; i < positions.moving(); ++i) {
      fill_row(positions, i, pot.indices);
      pot.close_row();
    }
    state_.mark_all_built(positions, list_radius_);
    ++stats.full_rebuilds;
    stats.refreshed_particles += positions.moving();
  } else if (decision == State::Decision::some) {
    state_.refresh_rows(
        refresh_, [&](std::size_t i, std::vector<Index>& r) { fill_row(positions, i, r); }, row_);
    stats.refreshed_particles += refresh_.size();
  }
  stats.bytes = grid_.bytes() + state_.bytes();
  return decision != State::Decision::none;
}

#define SPHNS_INST(D, R) template class CellVerletSearch<D, R>;
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
