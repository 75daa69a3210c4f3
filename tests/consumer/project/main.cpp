// Uses an installed sphns: every search method on cases whose pair counts are known in closed
// form, and a small dam break against brute force. Exit status 0 only when every count matches.
#include <cstddef>
#include <string>

#include "consumer_checks.hpp"
#include "sphns/cases/dam_break.hpp"
#include "sphns/cases/point_cloud.hpp"
#include "sphns/core/error.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/params.hpp"

namespace {

void expect(const std::string& what, std::size_t got, std::size_t want) {
  consumer::check(got == want, what + ": " + std::to_string(got) + " pairs" +
                                   (got == want ? "" : ", expected " + std::to_string(want)));
}

template <int Dim, class Real>
std::size_t count_pairs(const sphns::PointCloud<Dim, Real>& cloud, sphns::Method method,
                        Real radius, sphns::ListKind kind) {
  sphns::SearchParams<Dim, Real> params;
  params.method = method;
  params.radius = radius;
  params.list_kind = kind;
  params.verlet.skin = radius / 4;  // needed by the Verlet methods, ignored by the others
  auto search = sphns::make_search(params);
  sphns::NeighbourList list;
  search->find_neighbours(cloud.positions(), list);
  return list.pair_count();
}

/// Unit square lattice, n x n, rc = 1.5: neighbours at distance 1 (axes) and sqrt 2 (diagonals).
/// Unordered pairs: 2 n (n - 1) + 2 (n - 1)^2.
void square_lattice() {
  constexpr std::size_t n = 10;
  sphns::PointCloud<2, double> cloud;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j)
      cloud.push_back({double(i), double(j)});
  }
  cloud.n_moving = cloud.size();
  constexpr std::size_t unordered = 2 * n * (n - 1) + 2 * (n - 1) * (n - 1);  // 342
  for (const auto m : sphns::all_methods) {
    const std::string name = "2D double lattice " + std::string(sphns::to_string(m));
    expect(name + " full", count_pairs(cloud, m, 1.5, sphns::ListKind::full), 2 * unordered);
    expect(name + " half", count_pairs(cloud, m, 1.5, sphns::ListKind::half), unordered);
  }
}

/// Unit cubic lattice, n^3, rc = 1.5: neighbours at 1 (axes) and sqrt 2 (face diagonals), not
/// sqrt 3. Unordered pairs: 3 n^2 (n - 1) + 6 n (n - 1)^2.
void cubic_lattice() {
  constexpr std::size_t n = 5;
  sphns::PointCloud<3, float> cloud;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      for (std::size_t k = 0; k < n; ++k)
        cloud.push_back({float(i), float(j), float(k)});
    }
  }
  cloud.n_moving = cloud.size();
  constexpr std::size_t unordered = 3 * n * n * (n - 1) + 6 * n * (n - 1) * (n - 1);  // 780
  for (const auto m : sphns::all_methods) {
    const std::string name = "3D float lattice " + std::string(sphns::to_string(m));
    expect(name + " full", count_pairs(cloud, m, 1.5F, sphns::ListKind::full), 2 * unordered);
  }
}

/// A small dam break (moving fluid and fixed boundary blocks): every method agrees with brute
/// force, and the list is not trivially empty.
void small_dam_break() {
  sphns::DamBreakGeometry g;
  g.column_width = 1.0;
  g.column_height = 0.7;
  g.channel_length = 2.5;
  g.wall_height = 1.0;
  const auto cloud = sphns::make_dam_break<2, double>(g);
  const double rc = 2.6 * g.spacing;
  const std::size_t reference =
      count_pairs(cloud, sphns::Method::brute_force, rc, sphns::ListKind::full);
  consumer::check(reference >= 10 * cloud.n_moving,
                  "small dam break: brute force finds " + std::to_string(reference) +
                      " pairs for " + std::to_string(cloud.size()) + " particles");
  for (const auto m : sphns::all_methods) {
    expect("small dam break " + std::string(sphns::to_string(m)),
           count_pairs(cloud, m, rc, sphns::ListKind::full), reference);
  }
}

}  // namespace

int main() {
  return consumer::run("consumer", [] {
    square_lattice();
    cubic_lattice();
    small_dam_break();
    // The error types are part of the installed API.
    try {
      sphns::SearchParams<2, double> bad;
      bad.radius = -1;
      (void)sphns::make_search(bad);
      consumer::check(false, "a negative radius was accepted");
    } catch (const sphns::InvalidParameter& e) {
      consumer::check(true, std::string("negative radius rejected: ") + e.what());
    }
  });
}
