#include <cstdio>
#include <span>
#include <vector>

#include <sphns/search/neighbour_search.hpp>

int main() {
  std::vector<double> x{0.02, 0.07, 0.98}, y{0.5, 0.5, 0.5};  // one array per axis
  sphns::SearchParams<2, double> params;
  params.method = sphns::Method::sorted_cells;  // the default; or brute_force, verlet_list,
                                                // cell_list, cell_verlet, sorted_verlet, auto_tune
  params.radius = 0.104;                        // the cut-off rc
  // params.verlet.skin = 0.03;                 // rv - rc, needed by the Verlet methods
  params.domain.box = sphns::Box<2, double>{{0, 0}, {1, 1}};  // optional fixed box [0, 1)^2 ...
  params.domain.periodic = {true, true};     // ... periodic on both axes (rc < L/2)
  auto search = sphns::make_search(params);  // std::unique_ptr<sphns::NeighbourSearch<2, double>>

  // Points [0, n_moving) are the queries (all of them when n_moving is not given); the others
  // (fixed walls) are only sources.
  sphns::Positions<2, double> pos{{std::span<const double>(x), std::span<const double>(y)},
                                  x.size()};
  sphns::NeighbourList list;           // CSR: offsets, indices
  search->find_neighbours(pos, list);  // call once per time step: state is reused
  for (std::size_t i = 0; i < list.size(); ++i)
    for (sphns::Index j : list.neighbours(i))  // full lists: every pair in both rows
      std::printf("%zu %u\n", i, j);           // here every pair, 0-2 and 1-2 across the seam
}
