// TreeNSearch (float, its per-step TreeNSearch::run()) against sphns sorted-cells (float and
// double, find_neighbours on one search object kept across calls), full neighbour lists, 1 and 2
// OpenMP threads, interleaved in rounds in one process.
//
//   treensearch_vs_sphns [--rounds R] [--workloads W2,W3,W3L] [--reps-small K] [--reps-large K]
//
// Workloads, generated exactly as bench/search_bench.cpp and bench/order_bench.cpp do
// (sphns::make_dam_break / make_jittered_lattice compiled from the sphns sources):
//   W2   make_dam_break<2, Real>(DamBreakGeometry{}), rc = Real(2.6 * 0.04); the fluid (the
//        first n_moving points) are the queries, the walls are found but do not search.
//        TreeNSearch is 3D only: z = 0 for every point; two point sets, fluid->fluid and
//        fluid->boundary active (boundary searches nothing), which is the same query set.
//   W3   make_jittered_lattice<3, Real>({38, 38, 37}, 0.04, 0.15, 20080101), rc = Real(0.08)
//   W3L  the same with {100, 100, 100}
// "float" points are the Real = float generation (as the float benchmarks use), and TreeNSearch
// gets exactly those float coordinates; "double" is the Real = double generation.
//
// Each round runs all six configurations (3 methods x 2 thread counts) in a rotating order
// (the start rotates each round, the direction alternates), each K consecutive timed calls;
// reported: the median (and minimum) over all R*K calls, in ms.
#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "sphns/cases/dam_break.hpp"
#include "sphns/cases/point_cloud.hpp"
#include "sphns/search/neighbour_list.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/params.hpp"
#include "sphns/search/simd.hpp"
#include "sphns/search/sorted_cells.hpp"
#include "tns_runner.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Config {
  std::string method;  // "tns-f", "sphns-f", "sphns-d"
  int threads = 1;
  std::function<void()> call;
  std::function<std::string()> extra;  // phases, for sphns
  std::vector<double> ms;
  std::vector<double> round_median;     // median of the K calls of each round
  std::vector<double> bin, scan, copy;  // sphns phases per call [ms]
};

/// CSR rows sorted, as (i << 32 | j) keys.
std::vector<std::uint64_t> pair_keys(const std::vector<std::size_t>& offsets,
                                     const std::vector<std::uint32_t>& indices) {
  std::vector<std::uint64_t> keys;
  keys.reserve(indices.size());
  for (std::size_t i = 0; i + 1 < offsets.size(); ++i)
    for (std::size_t k = offsets[i]; k < offsets[i + 1]; ++k)
      keys.push_back(std::uint64_t(i) << 32 | indices[k]);
  std::sort(keys.begin(), keys.end());
  return keys;
}

template <int Dim>
struct Workload {
  std::string name;
  sphns::PointCloud<Dim, float> cf;
  sphns::PointCloud<Dim, double> cd;
  float rf = 0;
  double rd = 0;
  std::vector<float> fluid_xyz, boundary_xyz;  // TreeNSearch input (z = 0 in 2D)
  int reps = 5;
};

template <int Dim>
void to_xyz(const sphns::PointCloud<Dim, float>& c, std::size_t begin, std::size_t end,
            std::vector<float>& out) {
  out.assign(3 * (end - begin), 0.0f);
  for (std::size_t i = begin; i < end; ++i)
    for (int k = 0; k < Dim; ++k)
      out[3 * (i - begin) + static_cast<std::size_t>(k)] = c.coord[k][i];
}

template <int Dim, class Real>
std::unique_ptr<sphns::NeighbourSearch<Dim, Real>> make_sorted_cells(Real radius, int threads) {
  sphns::SearchParams<Dim, Real> p;
  p.method = sphns::Method::sorted_cells;
  p.radius = radius;
  p.list_kind = sphns::ListKind::full;
  p.grid.cell_size = radius;  // the default (0 = rc), explicit as in search_bench
  p.threads = threads;
  return sphns::make_search(p);
}

template <int Dim>
void run_workload(Workload<Dim>& w, int rounds) {
  const std::size_t n = w.cf.size(), nm = w.cf.n_moving;
  to_xyz<Dim>(w.cf, 0, nm, w.fluid_xyz);
  to_xyz<Dim>(w.cf, nm, n, w.boundary_xyz);
  const auto pf = w.cf.positions();
  const auto pd = w.cd.positions();
  std::printf("\n== %s: %zu points (%zu queries), rc = %.9g (float) / %.17g (double)\n",
              w.name.c_str(), n, nm, double(w.rf), w.rd);

  // One instance per (method, threads), kept for the whole workload.
  std::array<std::unique_ptr<TnsRunner>, 2> tns;
  std::array<std::unique_ptr<sphns::NeighbourSearch<Dim, float>>, 2> sf;
  std::array<std::unique_ptr<sphns::NeighbourSearch<Dim, double>>, 2> sd;
  std::array<sphns::NeighbourList, 2> lf, ld;
  std::vector<Config> configs;
  for (int t = 1; t <= 2; ++t) {
    const int s = t - 1;
    tns[s] =
        std::make_unique<TnsRunner>(w.fluid_xyz.data(), int(nm),
                                    n > nm ? w.boundary_xyz.data() : nullptr, int(n - nm), w.rf, t);
    sf[s] = make_sorted_cells<Dim, float>(w.rf, t);
    sd[s] = make_sorted_cells<Dim, double>(w.rd, t);
    configs.push_back({"TreeNSearch-f", t, [&, s] { tns[s]->run(); }, {}, {}, {}, {}, {}});
    configs.push_back(
        {"sphns-f", t, [&, s, pf] { sf[s]->find_neighbours(pf, lf[s]); }, {}, {}, {}, {}, {}});
    configs.push_back(
        {"sphns-d", t, [&, s, pd] { sd[s]->find_neighbours(pd, ld[s]); }, {}, {}, {}, {}, {}});
  }
  // Warm-up: 3 untimed calls each (grids laid, every buffer at its steady capacity).
  for (auto& c : configs) {
    omp_set_num_threads(c.threads);
    for (int k = 0; k < 3; ++k)
      c.call();
  }

  // ---- pair check: TreeNSearch float against sphns float (same float coordinates) ----
  {
    std::vector<std::size_t> off;
    std::vector<std::uint32_t> idx;
    tns[0]->to_csr(off, idx);
    const auto kt = pair_keys(off, idx);
    std::vector<std::size_t> off2;
    std::vector<std::uint32_t> idx2;
    tns[1]->to_csr(off2, idx2);
    const bool tns_threads_same = pair_keys(off2, idx2) == kt;
    const auto ks = pair_keys(lf[0].offsets, lf[0].indices);
    const bool sf_threads_same = lf[0].offsets == lf[1].offsets && lf[0].indices == lf[1].indices;
    std::vector<std::uint64_t> only_t, only_s;
    std::set_difference(kt.begin(), kt.end(), ks.begin(), ks.end(), std::back_inserter(only_t));
    std::set_difference(ks.begin(), ks.end(), kt.begin(), kt.end(), std::back_inserter(only_s));
    // How far from the cut-off the differing pairs are: |r_ij - rc| / rc with r_ij in double
    // from the float coordinates.
    auto deviation = [&](const std::vector<std::uint64_t>& keys, double& max_rel, int& exact) {
      max_rel = 0;
      exact = 0;
      for (const auto key : keys) {
        const std::size_t i = key >> 32, j = key & 0xffffffffu;
        double d2 = 0;
        float d2f = 0;
        for (int k = 0; k < Dim; ++k) {
          const double d = double(w.cf.coord[k][i]) - double(w.cf.coord[k][j]);
          d2 += d * d;
          const float e = w.cf.coord[k][i] - w.cf.coord[k][j];
          d2f += e * e;
        }
        if (d2f == w.rf * w.rf)
          ++exact;
        max_rel = std::max(max_rel, std::abs(std::sqrt(d2) - double(w.rf)) / double(w.rf));
      }
    };
    double rel_t = 0, rel_s = 0;
    int exact_t = 0, exact_s = 0;
    deviation(only_t, rel_t, exact_t);
    deviation(only_s, rel_s, exact_s);
    std::printf(
        "pairs: TreeNSearch-f %zu, sphns-f %zu, sphns-d %zu (sphns-f t=1 vs t=2 "
        "identical: %s; TreeNSearch t=1 vs t=2 same set: %s)\n",
        kt.size(), ks.size(), ld[0].pair_count(), sf_threads_same ? "yes" : "NO",
        tns_threads_same ? "yes" : "NO");
    std::printf(
        "pairs only in TreeNSearch-f: %zu (max |r-rc|/rc %.3g, float d2 == rc^2 exactly: "
        "%d); only in sphns-f: %zu (max |r-rc|/rc %.3g, exact ties %d)\n",
        only_t.size(), rel_t, exact_t, only_s.size(), rel_s, exact_s);
    std::fflush(stdout);
  }

  // ---- interleaved timing ----
  const int nc = int(configs.size());
  for (int r = 0; r < rounds; ++r) {
    for (int q = 0; q < nc; ++q) {
      const int start = r % nc;
      const int c = r % 2 == 0 ? (start + q) % nc : (start - q + nc) % nc;
      Config& cfg = configs[static_cast<std::size_t>(c)];
      omp_set_num_threads(cfg.threads);
      const std::size_t first = cfg.ms.size();
      for (int k = 0; k < w.reps; ++k) {
        const auto t0 = Clock::now();
        cfg.call();
        const auto t1 = Clock::now();
        cfg.ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        if (cfg.method == "sphns-f") {
          const auto* sc = dynamic_cast<const sphns::SortedCellsSearch<Dim, float>*>(
              sf[static_cast<std::size_t>(cfg.threads - 1)].get());
          if (sc != nullptr) {
            const auto& ph = sc->last_phases();
            cfg.bin.push_back(ph.bin * 1e3);
            cfg.scan.push_back(ph.scan * 1e3);
            cfg.copy.push_back(ph.copy * 1e3);
          }
        }
      }
      cfg.round_median.push_back(median(
          std::vector<double>(cfg.ms.begin() + static_cast<std::ptrdiff_t>(first), cfg.ms.end())));
    }
  }
  std::printf("%-5s %-3s %14s %14s %14s %10s %10s   (median ms; min in brackets)\n", "", "t",
              "TreeNSearch-f", "sphns-f", "sphns-d", "TNS/sph-f", "TNS/sph-d");
  for (int t = 1; t <= 2; ++t) {
    const Config& a = configs[static_cast<std::size_t>(3 * (t - 1))];
    const Config& b = configs[static_cast<std::size_t>(3 * (t - 1) + 1)];
    const Config& c = configs[static_cast<std::size_t>(3 * (t - 1) + 2)];
    const double ma = median(a.ms), mb = median(b.ms), mc = median(c.ms);
    auto mn = [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); };
    std::printf(
        "%-5s %-3d %7.3f[%6.3f] %7.3f[%6.3f] %7.3f[%6.3f] %10.2f %10.2f   sphns-f "
        "bin/scan/copy %.3f/%.3f/%.3f  (n=%zu calls each)\n",
        w.name.c_str(), t, ma, mn(a.ms), mb, mn(b.ms), mc, mn(c.ms), ma / mb, ma / mc,
        median(b.bin), median(b.scan), median(b.copy), a.ms.size());
    // Paired per round: TreeNSearch's round median over sphns-f's in the same round.
    std::vector<double> rf, rd;
    for (std::size_t r = 0; r < a.round_median.size(); ++r) {
      rf.push_back(a.round_median[r] / b.round_median[r]);
      rd.push_back(a.round_median[r] / c.round_median[r]);
    }
    std::printf(
        "%-5s %-3d per-round ratio TNS/sphns-f: median %.2f, min %.2f, max %.2f; "
        "TNS/sphns-d: median %.2f, min %.2f, max %.2f\n",
        w.name.c_str(), t, median(rf), *std::min_element(rf.begin(), rf.end()),
        *std::max_element(rf.begin(), rf.end()), median(rd),
        *std::min_element(rd.begin(), rd.end()), *std::max_element(rd.begin(), rd.end()));
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 7, reps_small = 8, reps_large = 2;
  std::string workloads = "W2,W3,W3L";
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string arg = argv[a];
    if (arg == "--rounds")
      rounds = std::atoi(argv[a + 1]);
    else if (arg == "--workloads")
      workloads = argv[a + 1];
    else if (arg == "--reps-small")
      reps_small = std::atoi(argv[a + 1]);
    else if (arg == "--reps-large")
      reps_large = std::atoi(argv[a + 1]);
    else {
      std::fprintf(stderr, "unknown argument %s\n", arg.c_str());
      return 2;
    }
  }
  std::set<std::string> wanted;
  std::stringstream list(workloads);
  for (std::string x; std::getline(list, x, ',');)
    wanted.insert(x);
  std::printf("sphns simd target: %s; omp_get_max_threads %d; OMP_WAIT_POLICY=%s; rounds %d\n",
              sphns::simd_target().c_str(), omp_get_max_threads(),
              std::getenv("OMP_WAIT_POLICY") ? std::getenv("OMP_WAIT_POLICY") : "(unset)", rounds);

  if (wanted.count("W2")) {
    const sphns::DamBreakGeometry g;
    Workload<2> w;
    w.name = "W2";
    w.cf = sphns::make_dam_break<2, float>(g);
    w.cd = sphns::make_dam_break<2, double>(g);
    w.rf = static_cast<float>(2.6 * g.spacing);
    w.rd = 2.6 * g.spacing;
    w.reps = reps_small;
    run_workload(w, rounds);
  }
  const auto block = [&](const char* name, std::array<std::size_t, 3> n, int reps) {
    if (!wanted.count(name))
      return;
    constexpr double d0 = 0.04, jitter = 0.15;
    constexpr std::uint64_t seed = 20080101;
    Workload<3> w;
    w.name = name;
    w.cf = sphns::make_jittered_lattice<3, float>(n, static_cast<float>(d0),
                                                  static_cast<float>(jitter), seed);
    w.cd = sphns::make_jittered_lattice<3, double>(n, d0, jitter, seed);
    w.rf = static_cast<float>(2.0 * d0);
    w.rd = 2.0 * d0;
    w.reps = reps;
    run_workload(w, rounds);
  };
  block("W3", {38, 38, 37}, reps_small);
  block("W3L", {100, 100, 100}, reps_large);
  return 0;
}
