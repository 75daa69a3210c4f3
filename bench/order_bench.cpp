// How much the order, or the layout, of the input costs: sorted-cells and sorted-verlet on the
// same points in their generated order and shuffled (or, with --layout, as one array per axis
// and as one interleaved x0 y0 z0 x1 ... array read in place), one search at a time.
//
//   sphns_order_bench [--rounds R] [--repeat K] [--workloads W2,W3,W3L,B200] [--layout]
//
// Workloads (double precision):
//   W2    the paper's 2D dam-break initial state (d0 = 0.04 m, rc = 2.6 d0; the fluid first, the
//         walls after, as make_dam_break lays them out);
//   W3    a 3D jittered lattice of 38 x 38 x 37 points (jitter 0.15 d0, rc = 2 d0);
//   W3L   the same lattice with 100 x 100 x 100 points;
//   B200  the same lattice with 50 x 50 x 80 = 200,000 points.
// "shuffled" is one fixed random permutation of the points (of the fluid among the fluid and of
// the walls among the walls for W2, so that the queries stay the same points).
//
// Configurations: sorted-cells and sorted-verlet (alpha 1.1, safe refresh), full and half lists,
// 1 and 2 threads; with --layout also the paper's cell list on W2 and W3. sorted-cells times a
// whole search; sorted-verlet its steady state on unchanged positions (the refresh check and the
// exact filter; its build is a sorted-cells search). Each round runs every configuration on both
// orders (which one first alternates between rounds), each timing the best of K calls; reported:
// the median over rounds of each order's time [ms] and shuffled / ordered. Before timing, the
// shuffled list is checked against the ordered one mapped through the permutation (the same pairs,
// row by row as sets). With --layout, "ordered" reads "plain" and "shuffled" reads "interleaved":
// the generated order in the two layouts, the lists checked identical bit for bit.
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <numeric>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "sphns/cases/dam_break.hpp"
#include "sphns/cases/point_cloud.hpp"
#include "sphns/core/statistics.hpp"
#include "sphns/core/stopwatch.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/sorted_cells.hpp"

namespace {

template <int Dim>
struct Input {
  std::string name;
  sphns::PointCloud<Dim, double> ordered, shuffled;
  std::vector<std::uint32_t> new_of_old;  // shuffled index of ordered point i
  std::vector<double> xyz;                // the ordered points interleaved
  double radius = 0;
};

template <int Dim>
sphns::Positions<Dim, double> view(const sphns::PointCloud<Dim, double>& c) {
  sphns::Positions<Dim, double> p;
  for (int k = 0; k < Dim; ++k)
    p.coord[k] = c.coord[k];
  p.n_moving = c.n_moving;
  return p;
}

// A permutation of [0, n) that keeps [0, moving) and [moving, n) apart.
std::vector<std::uint32_t> permutation(std::size_t n, std::size_t moving) {
  std::vector<std::uint32_t> p(n);
  std::iota(p.begin(), p.end(), 0u);
  std::mt19937_64 rng(20261222);
  std::shuffle(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(moving), rng);
  std::shuffle(p.begin() + static_cast<std::ptrdiff_t>(moving), p.end(), rng);
  return p;  // p[new] = old
}

template <int Dim>
Input<Dim> make_input(std::string name, sphns::PointCloud<Dim, double> cloud, double radius) {
  Input<Dim> in;
  in.name = std::move(name);
  in.radius = radius;
  const std::size_t n = cloud.size();
  const auto old_of_new = permutation(n, cloud.n_moving);
  in.new_of_old.resize(n);
  in.shuffled.n_moving = cloud.n_moving;
  for (int k = 0; k < Dim; ++k)
    in.shuffled.coord[k].resize(n);
  for (std::size_t s = 0; s < n; ++s) {
    in.new_of_old[old_of_new[s]] = static_cast<std::uint32_t>(s);
    for (int k = 0; k < Dim; ++k)
      in.shuffled.coord[k][s] = cloud.coord[k][old_of_new[s]];
  }
  in.xyz.resize(n * Dim);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < Dim; ++k)
      in.xyz[i * Dim + std::size_t(k)] = cloud.coord[k][i];
  in.ordered = std::move(cloud);
  return in;
}

struct Config {
  sphns::Method method;
  sphns::ListKind kind;
  int threads;
  [[nodiscard]] std::string name() const {
    return std::string(sphns::to_string(method)) + "/" + std::string(sphns::to_string(kind)) +
           "/t=" + std::to_string(threads);
  }
};

template <int Dim>
std::unique_ptr<sphns::NeighbourSearch<Dim, double>> make(const Config& c, double radius) {
  sphns::SearchParams<Dim, double> p;
  p.method = c.method;
  p.radius = radius;
  p.list_kind = c.kind;
  p.threads = c.threads;
  if (c.method == sphns::Method::sorted_verlet)
    p.verlet.skin = 0.1 * radius;
  return sphns::make_search(p);
}

// The pairs (i, j) of a list, i the row, in the ordered numbering (`map`: the list's index of
// ordered point i; empty: the identity), sorted.
std::vector<std::uint64_t> pairs_of(const sphns::NeighbourList& l,
                                    const std::vector<std::uint32_t>& old_of_new) {
  std::vector<std::uint64_t> p;
  p.reserve(l.pair_count());
  for (std::size_t i = 0; i < l.size(); ++i) {
    for (const auto j : l.neighbours(i)) {
      std::uint64_t a = old_of_new.empty() ? i : old_of_new[i];
      std::uint64_t b = old_of_new.empty() ? j : old_of_new[j];
      if (l.kind == sphns::ListKind::half && a > b)
        std::swap(a, b);  // a half list keeps j > i in its own numbering
      p.push_back(a << 32 | b);
    }
  }
  std::sort(p.begin(), p.end());
  return p;
}

// The shuffled list, mapped back to the ordered numbering, holds the ordered list's pairs.
template <int Dim>
void check_same_pairs(const Input<Dim>& in, const sphns::NeighbourList& a,
                      const sphns::NeighbourList& b, const std::string& what) {
  std::vector<std::uint32_t> old_of_new(in.new_of_old.size());
  for (std::size_t i = 0; i < in.new_of_old.size(); ++i)
    old_of_new[in.new_of_old[i]] = static_cast<std::uint32_t>(i);
  if (pairs_of(a, {}) != pairs_of(b, old_of_new)) {
    std::cerr << what << ": the two orders give different pairs\n";
    std::exit(1);
  }
}

template <int Dim>
double best_ms(sphns::NeighbourSearch<Dim, double>& s, const sphns::Positions<Dim, double>& p,
               sphns::NeighbourList& out, int repeat) {
  double best = 1e300;
  for (int r = 0; r < repeat; ++r) {
    sphns::Stopwatch w;
    s.find_neighbours(p, out);
    best = std::min(best, w.seconds() * 1e3);
  }
  return best;
}

// sorted-cells: the last call's phases (bin, scan, copy) [ms], ordered / shuffled.
template <int Dim>
std::string phases(const sphns::NeighbourSearch<Dim, double>& a,
                   const sphns::NeighbourSearch<Dim, double>& b) {
  const auto* ca = dynamic_cast<const sphns::SortedCellsSearch<Dim, double>*>(&a);
  const auto* cb = dynamic_cast<const sphns::SortedCellsSearch<Dim, double>*>(&b);
  if (ca == nullptr || cb == nullptr)
    return {};
  const auto& pa = ca->last_phases();
  const auto& pb = cb->last_phases();
  char text[160];
  std::snprintf(text, sizeof text, "  bin/scan/copy %.2f/%.2f/%.2f against %.2f/%.2f/%.2f",
                pa.bin * 1e3, pa.scan * 1e3, pa.copy * 1e3, pb.bin * 1e3, pb.scan * 1e3,
                pb.copy * 1e3);
  return text;
}

template <int Dim>
void run_input(const Input<Dim>& in, int rounds, int repeat, bool layout) {
  const std::vector<Config> configs = [&] {
    std::vector<Config> c;
    for (const auto m : {sphns::Method::sorted_cells, sphns::Method::sorted_verlet})
      for (const auto k : {sphns::ListKind::full, sphns::ListKind::half})
        for (const int t : {1, 2})
          c.push_back({m, k, t});
    // The layouts also for the paper's cell list (serial), which reads the coordinates in
    // place in its pair loop, on the workloads where it takes milliseconds.
    if (layout && in.ordered.size() < 100000) {
      for (const auto k : {sphns::ListKind::full, sphns::ListKind::half})
        c.push_back({sphns::Method::cell_list, k, 1});
    }
    return c;
  }();
  const auto po = view(in.ordered);
  const auto ps = layout ? sphns::interleaved_positions<Dim, double>(in.xyz, in.ordered.n_moving)
                         : view(in.shuffled);
  const char* a_name = layout ? "plain" : "ordered";
  const char* b_name = layout ? "interleaved" : "shuffled";
  for (const Config& c : configs) {
    auto so = make<Dim>(c, in.radius), ss = make<Dim>(c, in.radius);
    sphns::NeighbourList lo, ls;
    so->find_neighbours(po, lo);
    ss->find_neighbours(ps, ls);
    if (layout && !(lo == ls)) {
      std::cerr << in.name << " " << c.name() << ": the two layouts give different lists\n";
      std::exit(1);
    }
    if (!layout)
      check_same_pairs(in, lo, ls, in.name + " " + c.name());
    std::vector<double> t_o, t_s;
    for (int r = 0; r < rounds; ++r) {
      if (r % 2 == 0) {
        t_o.push_back(best_ms(*so, po, lo, repeat));
        t_s.push_back(best_ms(*ss, ps, ls, repeat));
      } else {
        t_s.push_back(best_ms(*ss, ps, ls, repeat));
        t_o.push_back(best_ms(*so, po, lo, repeat));
      }
    }
    const double mo = sphns::median(t_o), ms = sphns::median(t_s);
    std::printf("%-5s %-28s %s %9.3f ms  %s %9.3f ms  ratio %.3f%s\n", in.name.c_str(),
                c.name().c_str(), a_name, mo, b_name, ms, ms / mo, phases(*so, *ss).c_str());
    std::fflush(stdout);
  }
}

[[noreturn]] void usage() {
  std::cerr << "usage: sphns_order_bench [--rounds R] [--repeat K] [--workloads W2,W3,W3L,B200] "
               "[--layout]\n";
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 5, repeat = 3;
  std::string workloads = "W2,W3,W3L,B200";
  bool layout = false;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--layout") {
      layout = true;
      continue;
    }
    if (a + 1 >= argc)
      usage();
    if (arg == "--rounds")
      rounds = std::atoi(argv[++a]);
    else if (arg == "--repeat")
      repeat = std::atoi(argv[++a]);
    else if (arg == "--workloads")
      workloads = argv[++a];
    else
      usage();
  }
  if (rounds < 1 || repeat < 1)
    usage();
  std::set<std::string> wanted;
  std::stringstream list(workloads);
  for (std::string w; std::getline(list, w, ',');)
    wanted.insert(w);
  constexpr double d0 = 0.04;
  if (wanted.count("W2")) {
    const sphns::DamBreakGeometry g;
    run_input(make_input<2>("W2", sphns::make_dam_break<2, double>(g), 2.6 * g.spacing), rounds,
              repeat, layout);
  }
  const auto block = [&](const char* name, std::array<std::size_t, 3> n) {
    if (wanted.count(name)) {
      run_input(make_input<3>(name, sphns::make_jittered_lattice<3, double>(n, d0, 0.15, 20080101),
                              2 * d0),
                rounds, repeat, layout);
    }
  };
  block("W3", {38, 38, 37});
  block("B200", {50, 50, 80});
  block("W3L", {100, 100, 100});
  return 0;
}
