// What a radius per point costs: the time per neighbour found with radii log-uniform in
// [r, 4r] against one radius that finds the same number of pairs, on the same points.
//
//   sphns_radii_bench [--rounds R] [--repeat K] [--threads T] [--r R0] [--float]
//                     [--method sorted-cells|sorted-verlet|brute-force]
//                     [--fractions F1,F2,...] [--block NX,NY,NZ]
//
// The points: a 3D jittered lattice (d0 = 1, jitter 0.15 d0), 50 x 50 x 80 = 200,000 points
// by default. Radii: log-uniform in [r, 4r] (r = --r, 1 d0 by default; a fixed seed). For each
// rule (gather, scatter, max, mean) the uniform radius R_u is found by bisection so that one
// radius finds the same number of pairs (within 0.2%). Each round times, in a rotating order,
// every rule with radii (at the library's default cell side and at each --fractions f: cells of
// side f * 4r) and every R_u, each the best of K searches (full lists, steady state: the same
// object again). Reported: the median over rounds [ms], the pairs, ns per pair, and the ratio
// (ns per pair with radii) / (ns per pair with R_u). sorted-verlet times its steady state on
// unchanged positions (skin 0.1 of the largest radius); its build is a sorted-cells search.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "sphns/cases/point_cloud.hpp"
#include "sphns/core/statistics.hpp"
#include "sphns/core/stopwatch.hpp"
#include "sphns/search/neighbour_search.hpp"

namespace {

struct Options {
  int rounds = 5, repeat = 3, threads = 1;
  double r = 1.0;
  bool single = false;
  sphns::Method method = sphns::Method::sorted_cells;
  std::vector<double> fractions;
  std::array<std::size_t, 3> block{50, 50, 80};
};

template <class Real>
struct Run {
  std::string name;
  std::unique_ptr<sphns::NeighbourSearch<3, Real>> search;
  sphns::Positions<3, Real> positions;
  std::vector<double> ms;
  std::size_t pairs = 0;
  double time_once() {
    sphns::NeighbourList list;
    double best = 1e300;
    for (int k = 0; k < repeat; ++k) {
      const sphns::Stopwatch w;
      search->find_neighbours(positions, list);
      best = std::min(best, w.seconds() * 1e3);
    }
    pairs = list.pair_count();
    return best;
  }
  int repeat = 3;
};

template <class Real>
sphns::SearchParams<3, Real> params(const Options& o, double bound, sphns::RadiusRule rule,
                                    double cell) {
  sphns::SearchParams<3, Real> p;
  p.method = o.method;
  p.radius = static_cast<Real>(bound);
  p.radius_rule = rule;
  p.threads = o.threads;
  p.grid.cell_size = static_cast<Real>(cell);
  p.verlet.skin = static_cast<Real>(0.1 * bound);
  return p;
}

template <class Real>
std::size_t count(const Options& o, const sphns::Positions<3, Real>& pos, double radius) {
  auto p = params<Real>(o, radius, sphns::RadiusRule::gather, 0);
  p.method = sphns::Method::sorted_cells;
  sphns::NeighbourList list;
  sphns::make_search(p)->find_neighbours(pos, list);
  return list.pair_count();
}

// The one radius whose pair count is within 0.2% of `target`.
template <class Real>
double matching_radius(const Options& o, const sphns::Positions<3, Real>& pos, std::size_t target) {
  double lo = o.r, hi = 4 * o.r;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    const std::size_t c = count(o, pos, mid);
    if (std::abs(double(c) - double(target)) < 0.002 * double(target))
      return mid;
    (c < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

template <class Real>
void run(const Options& o) {
  const auto cloud = sphns::make_jittered_lattice<3, Real>(o.block, Real(1), Real(0.15), 7);
  std::vector<Real> radii(cloud.size());
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (auto& r : radii)
    r = static_cast<Real>(o.r * std::pow(4.0, u(rng)));
  const double bound = double(*std::max_element(radii.begin(), radii.end()));
  auto uniform = cloud.positions();
  auto variable = uniform;
  variable.radii = radii;
  std::vector<Run<Real>> runs;
  std::vector<std::pair<std::size_t, std::size_t>> ratio_of;  // (radii run, its uniform run)
  for (const sphns::RadiusRule rule : {sphns::RadiusRule::gather, sphns::RadiusRule::scatter,
                                       sphns::RadiusRule::max, sphns::RadiusRule::mean}) {
    std::vector<double> cells{0.0};
    for (const double f : o.fractions)
      cells.push_back(f * bound);
    std::vector<std::size_t> mine;
    for (const double cell : cells) {
      Run<Real> v;
      std::ostringstream name;
      name << sphns::to_string(rule) << (cell > 0 ? " cell " : " cell default")
           << (cell > 0 ? std::to_string(cell / bound).substr(0, 4) + " R" : "");
      v.name = name.str();
      v.search = sphns::make_search(params<Real>(o, bound, rule, cell));
      v.positions = variable;
      v.repeat = o.repeat;
      (void)v.time_once();
      mine.push_back(runs.size());
      runs.push_back(std::move(v));
    }
    const double ru = matching_radius(o, uniform, runs[mine[0]].pairs);
    Run<Real> w;
    w.name = std::string(sphns::to_string(rule)) + " uniform R_u = " + std::to_string(ru);
    w.search = sphns::make_search(params<Real>(o, ru, sphns::RadiusRule::gather, 0));
    w.positions = uniform;
    w.repeat = o.repeat;
    (void)w.time_once();
    for (const std::size_t m : mine)
      ratio_of.emplace_back(m, runs.size());
    runs.push_back(std::move(w));
  }
  for (int round = 0; round < o.rounds; ++round) {
    for (std::size_t q = 0; q < runs.size(); ++q) {
      auto& r = runs[(q + std::size_t(round)) % runs.size()];
      r.ms.push_back(r.time_once());
    }
  }
  std::printf("%zu points, radii log-uniform in [%g, %g], %s, %s, %d thread(s)\n", cloud.size(),
              o.r, 4 * o.r, o.single ? "float" : "double",
              std::string(sphns::to_string(o.method)).c_str(), o.threads);
  std::printf("%-34s %10s %12s %10s %8s\n", "configuration", "ms", "pairs", "ns/pair", "ratio");
  for (const auto& [v, w] : ratio_of) {
    for (const std::size_t q : {v, w}) {
      const double ms = sphns::median(runs[q].ms);
      const double per = ms * 1e6 / double(runs[q].pairs);
      const double base = sphns::median(runs[w].ms) * 1e6 / double(runs[w].pairs);
      std::printf("%-34s %10.2f %12zu %10.3f %8.2f\n", runs[q].name.c_str(), ms, runs[q].pairs, per,
                  per / base);
    }
  }
}

std::vector<double> numbers(const std::string& s) {
  std::vector<double> v;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    v.push_back(std::stod(item));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    const bool has_value = a + 1 < argc;
    if (arg == "--rounds" && has_value) {
      o.rounds = std::atoi(argv[++a]);
    } else if (arg == "--repeat" && has_value) {
      o.repeat = std::atoi(argv[++a]);
    } else if (arg == "--threads" && has_value) {
      o.threads = std::atoi(argv[++a]);
    } else if (arg == "--r" && has_value) {
      o.r = std::atof(argv[++a]);
    } else if (arg == "--float") {
      o.single = true;
    } else if (arg == "--method" && has_value) {
      o.method = sphns::parse_method(argv[++a]);
    } else if (arg == "--fractions" && has_value) {
      o.fractions = numbers(argv[++a]);
    } else if (arg == "--block" && has_value) {
      const auto b = numbers(argv[++a]);
      if (b.size() != 3)
        return 2;
      for (int k = 0; k < 3; ++k)
        o.block[std::size_t(k)] = static_cast<std::size_t>(b[std::size_t(k)]);
    } else {
      std::cerr << "usage: sphns_radii_bench [--rounds R] [--repeat K] [--threads T] [--r R0] "
                   "[--float] [--method M] [--fractions F1,F2] [--block NX,NY,NZ]\n";
      return 2;
    }
  }
  if (o.single)
    run<float>(o);
  else
    run<double>(o);
  return 0;
}
