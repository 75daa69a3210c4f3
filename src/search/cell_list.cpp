#include "sphns/search/cell_list.hpp"

#include "sphns/core/instantiate.hpp"

namespace sphns {

template <int Dim, std::floating_point Real>
void maintain_grid(SparseCellGrid<Dim, Real>& grid, bool& built, std::size_t& built_size,
                   const Positions<Dim, Real>& positions, Real reach_radius,
                   const GridOptions<Dim, Real>& options, const Domain<Dim, Real>& domain,
                   SearchStats& stats) {
  if (!built || positions.size() != built_size) {
    grid.build(positions, reach_radius, options, domain);
    built = true;
    built_size = positions.size();
    ++stats.grid_rebuilds;
  } else {
    const bool inside =
        options.update == CellUpdate::incremental ? grid.update(positions) : grid.rebin(positions);
    if (inside) {
      stats.cell_migrations += grid.last_migrations();
    } else {
      // A particle left the box. With a fixed domain build() throws the error naming it;
      // otherwise the grid is re-laid over the grown bounding box. (A periodic axis always has
      // a fixed box: its grid is never re-laid.)
      built = false;
      grid.build(positions, reach_radius, options, domain);
      built = true;
      ++stats.grid_rebuilds;
    }
  }
  stats.filled_cells = grid.filled_cells();
  stats.grid_cells = grid.grid_cells();
}

template <int Dim, std::floating_point Real>
CellListSearch<Dim, Real>::CellListSearch(const SearchParams<Dim, Real>& params)
    : NeighbourSearch<Dim, Real>(params) {}

namespace {
/// The neighbours of every moving particle among its surrounding particles (Fig. 3: own cell
/// and adjoining cells via NeiCel/PosCel), with the squared distance `d2(i, j)`. Returns the
/// distance evaluations.
template <int Dim, std::floating_point Real, class Distance>
std::uint64_t scan_cells(const SparseCellGrid<Dim, Real>& grid, std::size_t n_moving, Real radius2,
                         bool half, Distance d2, NeighbourList& out) {
  using Grid = SparseCellGrid<Dim, Real>;
  std::uint64_t evaluations = 0;
  for (std::size_t i = 0; i < n_moving; ++i) {
    for (const std::uint32_t cell : grid.adjoining(grid.cell_of(i))) {
      const std::uint32_t k = grid.filled_index(cell);
      if (k == Grid::empty)
        continue;
      for (const Index j : grid.particles_of(k)) {
        if (j == i || (half && j < i))
          continue;
        ++evaluations;
        if (d2(i, j) < radius2)
          out.indices.push_back(j);
      }
    }
    out.close_row();
  }
  return evaluations;
}
}  // namespace

template <int Dim, std::floating_point Real>
void CellListSearch<Dim, Real>::find_neighbours(const Positions<Dim, Real>& positions,
                                                NeighbourList& out) {
  check_positions(positions);
  const auto& p = this->params_;
  detail::check_in_domain(positions, p.domain);
  detail::check_radii(positions, p);
  auto& stats = this->stats_;
  maintain_grid(grid_, built_, built_size_, positions, p.radius, p.grid, p.domain, stats);

  const Real radius2 = p.radius * p.radius;
  const bool half = p.list_kind == ListKind::half;
  out.clear(p.list_kind);
  const auto image = p.domain.minimum_image();
  if (image.any) {
    stats.distance_evaluations += scan_cells(
        grid_, positions.moving(), radius2, half,
        [&](std::size_t i, std::size_t j) { return squared_distance(positions, i, j, image); },
        out);
  } else {
    stats.distance_evaluations += scan_cells(
        grid_, positions.moving(), radius2, half,
        [&](std::size_t i, std::size_t j) { return squared_distance(positions, i, j); }, out);
  }
  ++stats.searches;
  stats.bytes = grid_.bytes();
}

#define SPHNS_INST(D, R)                                                                 \
  template class CellListSearch<D, R>;                                                   \
  template void maintain_grid<D, R>(SparseCellGrid<D, R>&, bool&, std::size_t&,          \
                                    const Positions<D, R>&, R, const GridOptions<D, R>&, \
                                    const Domain<D, R>&, SearchStats&);
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
