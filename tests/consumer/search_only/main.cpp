// Uses the installed search component alone (no sphns/cases, sphns/sph, ... header): the
// sorted-cells search on random point sets against a direct double loop written here, row by
// row, full and half lists, with a fixed boundary block. Exit status 0 only when all agree.
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "consumer_checks.hpp"
#include "sphns/core/error.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/params.hpp"

namespace {

using consumer::check;

template <int Dim, class Real>
using Coordinates = std::array<std::vector<Real>, Dim>;

/// n points uniform in the unit box, from a fixed seed.
template <int Dim, class Real>
Coordinates<Dim, Real> random_points(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<Real> unit(0, 1);
  Coordinates<Dim, Real> x;
  for (auto& axis : x) {
    axis.resize(n);
    for (auto& v : axis)
      v = unit(rng);
  }
  return x;
}

/// The neighbour contract spelled out: j != i is in row i when the sum over axes, left to
/// right, of the squared coordinate differences is strictly below rc^2; a half list keeps j > i.
template <int Dim, class Real>
sphns::NeighbourList double_loop(const Coordinates<Dim, Real>& x, std::size_t n_moving, Real rc,
                                 sphns::ListKind kind) {
  sphns::NeighbourList list;
  list.clear(kind);
  const std::size_t n = x[0].size();
  for (std::size_t i = 0; i < n_moving; ++i) {
    for (std::size_t j = kind == sphns::ListKind::half ? i + 1 : 0; j < n; ++j) {
      Real d2 = 0;
      for (int k = 0; k < Dim; ++k) {
        const Real d = x[k][i] - x[k][j];
        d2 += d * d;
      }
      if (j != i && d2 < rc * rc)
        list.indices.push_back(static_cast<sphns::Index>(j));
    }
    list.close_row();
  }
  return list;
}

template <int Dim, class Real>
sphns::Positions<Dim, Real> view(const Coordinates<Dim, Real>& x, std::size_t n_moving) {
  sphns::Positions<Dim, Real> p;
  for (int k = 0; k < Dim; ++k)
    p.coord[k] = std::span<const Real>(x[k]);
  p.n_moving = n_moving;
  return p;
}

/// Sorted cells against the double loop on n random points, the last n / 8 a fixed block.
template <int Dim, class Real>
void sorted_cells_agrees(const std::string& name, std::size_t n, Real rc) {
  const auto x = random_points<Dim, Real>(n, 2024);
  const std::size_t n_moving = n - n / 8;
  for (const auto kind : {sphns::ListKind::full, sphns::ListKind::half}) {
    sphns::SearchParams<Dim, Real> params;
    params.method = sphns::Method::sorted_cells;
    params.radius = rc;
    params.list_kind = kind;
    auto search = sphns::make_search(params);
    sphns::NeighbourList got;
    search->find_neighbours(view<Dim, Real>(x, n_moving), got);
    got.sort_rows();
    const auto want = double_loop<Dim, Real>(x, n_moving, rc, kind);
    const std::string what = name + " " + std::string(sphns::to_string(kind)) + ": " +
                             std::to_string(got.pair_count()) + " pairs, double loop " +
                             std::to_string(want.pair_count());
    check(got == want && want.pair_count() > 2 * n_moving, what);
  }
}

/// The defaults: a radius is all a search needs (sorted-cells), and positions given without
/// n_moving make every point a query.
void defaults_search_every_point() {
  const auto x = random_points<2, double>(500, 11);
  sphns::SearchParams<2, double> params;
  params.radius = 0.08;
  auto search = sphns::make_search(params);
  check(search->method() == sphns::Method::sorted_cells, "the default method is sorted-cells");
  sphns::NeighbourList got;
  search->find_neighbours(sphns::Positions<2, double>{{x[0], x[1]}}, got);
  got.sort_rows();
  const auto want = double_loop<2, double>(x, 500, 0.08, sphns::ListKind::full);
  check(got.size() == 500 && got == want, "default n_moving: " + std::to_string(got.size()) +
                                              " rows, " + std::to_string(got.pair_count()) +
                                              " pairs, double loop " +
                                              std::to_string(want.pair_count()));
}

/// Bad input is reported with the installed error types.
void nan_is_rejected() {
  auto x = random_points<2, double>(10, 7);
  x[1][3] = std::numeric_limits<double>::quiet_NaN();
  sphns::SearchParams<2, double> params;
  params.method = sphns::Method::sorted_cells;
  params.radius = 0.1;
  auto search = sphns::make_search(params);
  sphns::NeighbourList list;
  try {
    search->find_neighbours(view<2, double>(x, 10), list);
    check(false, "a NaN coordinate was accepted");
  } catch (const sphns::InvalidInput& e) {
    check(true, std::string("NaN rejected: ") + e.what());
  }
}

}  // namespace

int main() {
  return consumer::run("search-only consumer", [] {
    sorted_cells_agrees<2, double>("2D double", 2000, 0.05);
    sorted_cells_agrees<3, float>("3D float", 2000, 0.12F);
    defaults_search_every_point();
    nan_is_rejected();
  });
}
