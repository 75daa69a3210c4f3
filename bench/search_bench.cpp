// Google Benchmark program for the neighbour-search methods (and nanoflann as a peer).
//
// Workloads (see PERFORMANCE.md):
//   W2  the paper's dam-break initial state in 2D, d0 = 0.04 m, rc = 2.6 d0;
//   W3  a 3D jittered lattice of 38 x 38 x 37 = 53,428 particles, jitter 0.15 d0, rc = 2 d0.
// Each benchmark is named  <workload>/<precision>/<method>/<variant>/<phase>  where phase is
//   build  invalidate() then find_neighbours(): a full neighbour-list build from scratch, with
//          every buffer kept from the previous call (no allocation in the timed loop);
//   step   find_neighbours() again on unchanged positions: the steady state of a method that
//          keeps structures between steps (Verlet: only the exact filter runs; cell list: the
//          incremental update finds no migrant, then the query loop runs).
// Before timing, each benchmark's list is compared with the brute-force list (rows sorted):
// any difference in the pair set aborts the program with a message. bench/run_search_bench.sh
// runs this binary with repetitions and makes the table of docs/performance.md.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <concepts>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sphns/cases/dam_break.hpp"
#include "sphns/cases/point_cloud.hpp"
#include "sphns/search/neighbour_list.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/params.hpp"
#include "sphns/search/positions.hpp"

#ifdef SPHNS_BENCH_HAVE_NANOFLANN
#include <nanoflann.hpp>
#endif

namespace {

using sphns::Index;
using sphns::NeighbourList;

[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "search_bench: %s\n", message.c_str());
  std::fflush(stderr);
  std::abort();
}

enum class Phase : std::uint8_t { build, step };

/// One workload in one precision: the particles, the cut-off, and the brute-force reference
/// list (rows sorted), computed on first use.
template <int Dim, std::floating_point Real>
struct Workload {
  std::string name;
  std::string precision;
  sphns::PointCloud<Dim, Real> cloud;
  Real radius = 0;
  double spacing = 0;
  std::unique_ptr<NeighbourList> reference;

  [[nodiscard]] sphns::Positions<Dim, Real> positions() const { return cloud.positions(); }

  const NeighbourList& brute_force_reference() {
    if (!reference) {
      sphns::SearchParams<Dim, Real> p;
      p.method = sphns::Method::brute_force;
      p.radius = radius;
      auto search = sphns::make_search(p);
      reference = std::make_unique<NeighbourList>();
      search->find_neighbours(positions(), *reference);
      reference->sort_rows();
    }
    return *reference;
  }

  /// Aborts unless `list` holds exactly the brute-force pairs (same rows, any order per row).
  void verify(const std::string& what, const NeighbourList& list) {
    const NeighbourList& ref = brute_force_reference();
    NeighbourList sorted = list;
    sorted.sort_rows();
    if (sorted.pair_count() != ref.pair_count()) {
      fail(what + ": " + std::to_string(sorted.pair_count()) + " pairs, brute force has " +
           std::to_string(ref.pair_count()));
    }
    if (sorted.size() != ref.size()) {
      fail(what + ": " + std::to_string(sorted.size()) + " rows, brute force has " +
           std::to_string(ref.size()));
    }
    for (std::size_t i = 0; i < ref.size(); ++i) {
      const auto a = sorted.neighbours(i);
      const auto b = ref.neighbours(i);
      if (!std::equal(a.begin(), a.end(), b.begin(), b.end())) {
        fail(what + ": the neighbours of particle " + std::to_string(i) + " differ (" +
             std::to_string(a.size()) + " vs brute force " + std::to_string(b.size()) + ")");
      }
    }
  }
};

/// What every benchmark reports, per full build or step. "Per particle" is per particle of the
/// whole set (moving and fixed), as in PERFORMANCE.md.
void set_counters(benchmark::State& state, std::size_t n_particles, std::size_t pairs,
                  std::size_t bytes, double distance_evaluations_per_call) {
  const double n = static_cast<double>(n_particles);
  const double np = static_cast<double>(pairs);
  using C = benchmark::Counter;
  // Seconds per particle (the console prints it with an SI prefix, e.g. "93ns").
  state.counters["time_per_particle"] = C(n, C::kIsIterationInvariantRate | C::kInvert);
  state.counters["pairs"] = C(np);
  state.counters["pairs_per_s"] = C(np, C::kIsIterationInvariantRate);
  state.counters["neighbours_per_particle"] = C(np / n);
  state.counters["bytes_per_particle"] = C(static_cast<double>(bytes) / n);
  state.counters["distances_per_particle"] = C(distance_evaluations_per_call / n);
}

/// A sphns method, constructed once per benchmark and kept for the whole program, so that the
/// buffers of its first call are reused by every repetition.
template <int Dim, std::floating_point Real>
struct SphnsInstance {
  std::unique_ptr<sphns::NeighbourSearch<Dim, Real>> search;
  NeighbourList out;
};

template <int Dim, std::floating_point Real>
void run_sphns(benchmark::State& state, Workload<Dim, Real>& w,
               const sphns::SearchParams<Dim, Real>& params, Phase phase, const std::string& id) {
  static std::map<std::string, SphnsInstance<Dim, Real>> instances;
  const auto positions = w.positions();
  auto [it, fresh] = instances.try_emplace(id);
  SphnsInstance<Dim, Real>& inst = it->second;
  if (fresh) {
    try {
      inst.search = sphns::make_search(params);
      // The first call lays grids and sizes every buffer; it is not timed. The auto-tuner is
      // also taken past its first trial round, so that its step is the steady state: it
      // serves with its choice and re-runs a trial round every exploit_searches searches.
      const int warm_calls = params.method == sphns::Method::auto_tune ? 200 : 1;
      for (int c = 0; c < warm_calls; ++c)
        inst.search->find_neighbours(positions, inst.out);
    } catch (const std::exception& e) {
      fail(id + ": " + e.what());
    }
    w.verify(id, inst.out);
  }
  auto& search = *inst.search;
  NeighbourList& out = inst.out;
  search.reset_counters();
  for (auto _ : state) {
    if (phase == Phase::build)
      search.invalidate();
    search.find_neighbours(positions, out);
    benchmark::DoNotOptimize(out.indices.data());
    benchmark::ClobberMemory();
  }
  if (phase == Phase::step && params.method != sphns::Method::auto_tune &&
      search.stats().full_rebuilds + search.stats().grid_rebuilds != 0) {
    fail(id + ": the steady-state step rebuilt its structures");
  }
  const double calls = static_cast<double>(std::max<std::uint64_t>(1, search.stats().searches));
  set_counters(state, positions.size(), out.pair_count(), search.stats().bytes,
               static_cast<double>(search.stats().distance_evaluations) / calls);
}

#ifdef SPHNS_BENCH_HAVE_NANOFLANN
/// nanoflann's zero-copy view of the structure-of-arrays positions.
template <int Dim, std::floating_point Real>
struct CloudAdaptor {
  sphns::Positions<Dim, Real> p;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return p.size(); }
  [[nodiscard]] Real kdtree_get_pt(std::uint32_t i, int k) const { return p.coord[k][i]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

/// nanoflann result set that writes the neighbours of query i straight into the CSR indices.
/// The tree is searched with a radius^2 enlarged by 1e-3 (relative) because nanoflann prunes
/// subtrees with incrementally updated squared distances whose rounding differs from ours;
/// every candidate is then decided by sphns::squared_distance < rc^2, the contract of every
/// sphns method, so the pair set is identical to brute force's (checked before timing).
template <int Dim, std::floating_point Real>
struct CsrResultSet {
  const sphns::Positions<Dim, Real>* p;
  std::size_t query;
  Real search_radius2;
  Real radius2;
  std::vector<Index>* indices;

  [[nodiscard]] bool full() const { return true; }
  [[nodiscard]] Real worstDist() const { return search_radius2; }
  bool addPoint(Real, std::uint32_t j) {
    if (j != query && sphns::squared_distance(*p, query, j) < radius2)
      indices->push_back(j);
    return true;
  }
};

template <int Dim, std::floating_point Real>
struct NanoflannInstance {
  using Adaptor = CloudAdaptor<Dim, Real>;
  using Metric = nanoflann::L2_Simple_Adaptor<Real, Adaptor, Real, std::uint32_t>;
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<Metric, Adaptor, Dim, std::uint32_t>;

  Adaptor adaptor;
  std::unique_ptr<Tree> tree;
  NeighbourList out;

  NanoflannInstance(const sphns::Positions<Dim, Real>& positions, std::size_t leaf_size)
      : adaptor{positions},
        tree(std::make_unique<Tree>(
            Dim, adaptor,
            nanoflann::KDTreeSingleIndexAdaptorParams(
                leaf_size, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex))) {}

  /// A full build: the tree, then a radius search for every moving particle.
  void build(Real radius) {
    tree->buildIndex();
    const auto& p = adaptor.p;
    const Real r2 = radius * radius;
    CsrResultSet<Dim, Real> result{&p, 0, r2 + r2 * Real(1e-3), r2, &out.indices};
    const nanoflann::SearchParams search_params(32, 0.0F, false);
    out.clear(sphns::ListKind::full);
    std::array<Real, Dim> q{};
    for (std::size_t i = 0; i < p.n_moving; ++i) {
      for (int k = 0; k < Dim; ++k)
        q[k] = p.coord[k][i];
      result.query = i;
      tree->findNeighbors(result, q.data(), search_params);
      out.close_row();
    }
  }
  [[nodiscard]] std::size_t bytes() { return tree->usedMemory(*tree); }
};

template <int Dim, std::floating_point Real>
void run_nanoflann(benchmark::State& state, Workload<Dim, Real>& w, std::size_t leaf_size,
                   const std::string& id) {
  static std::map<std::string, std::unique_ptr<NanoflannInstance<Dim, Real>>> instances;
  const auto positions = w.positions();
  auto& inst = instances[id];
  if (!inst) {
    inst = std::make_unique<NanoflannInstance<Dim, Real>>(positions, leaf_size);
    inst->build(w.radius);
    w.verify(id, inst->out);
  }
  for (auto _ : state) {
    inst->build(w.radius);
    benchmark::DoNotOptimize(inst->out.indices.data());
    benchmark::ClobberMemory();
  }
  // nanoflann does not count its distance evaluations: the counter is 0 for the peer.
  set_counters(state, positions.size(), inst->out.pair_count(), inst->bytes(), 0.0);
}
#endif

/// Registers every configuration of one workload.
template <int Dim, std::floating_point Real>
void register_workload(Workload<Dim, Real>& w) {
  using sphns::Method;
  const std::string prefix = w.name + "/" + w.precision + "/";
  const Real rc = w.radius;
  const Real skin = Real(0.3) * rc;  // the paper's optimum V_skin = 0.3 rc

  auto add = [&](const std::string& method, const std::string& variant, Phase phase,
                 sphns::SearchParams<Dim, Real> params, bool slow) {
    params.radius = rc;
    const std::string id =
        prefix + method + "/" + variant + "/" + (phase == Phase::build ? "build" : "step");
    auto* b =
        benchmark::RegisterBenchmark(id.c_str(), [&w, params, phase, id](benchmark::State& s) {
          run_sphns<Dim, Real>(s, w, params, phase, id);
        });
    b->Unit(benchmark::kMillisecond)->UseRealTime();
    // A brute-force build takes about a second: a few iterations per repetition are plenty.
    if (slow)
      b->Iterations(3);
  };
  auto params = [](Method m) {
    sphns::SearchParams<Dim, Real> p;
    p.method = m;
    return p;
  };

  add("brute-force", "-", Phase::build, params(Method::brute_force), true);

  auto verlet = params(Method::verlet_list);
  verlet.verlet.skin = skin;
  add("verlet-list", "skin=0.3rc", Phase::build, verlet, true);
  add("verlet-list", "skin=0.3rc", Phase::step, verlet, false);

  auto cells = params(Method::cell_list);
  add("cell-list", "L=rc", Phase::build, cells, false);
  add("cell-list", "L=rc", Phase::step, cells, false);
  auto half_cells = cells;
  half_cells.grid.cell_size = rc / 2;
  add("cell-list", "L=0.5rc", Phase::build, half_cells, false);
  add("cell-list", "L=0.5rc", Phase::step, half_cells, false);
  auto rebin = cells;
  rebin.grid.update = sphns::CellUpdate::rebuild;
  add("cell-list", "L=rc,rebin", Phase::step, rebin, false);

  auto cell_verlet = params(Method::cell_verlet);
  cell_verlet.verlet.skin = skin;
  add("cell-verlet", "skin=0.3rc,L=rv", Phase::build, cell_verlet, false);
  add("cell-verlet", "skin=0.3rc,L=rv", Phase::step, cell_verlet, false);

  // Beyond the paper: the counting-sort dense grid, one thread unless named (t=2 uses both
  // cores of the machine; the other methods are single-threaded), its default side rc/2 and
  // side rc, and its plain branch-free kernel ("nosimd") beside the AVX-512 one. It rebuilds its
  // cells on every search, so a step costs what a build does: only "build" is measured.
  auto sorted = params(Method::sorted_cells);
  sorted.threads = 1;
  add("sorted-cells", "L=0.5rc,t=1", Phase::build, sorted, false);
  auto sorted_rc = sorted;
  sorted_rc.grid.cell_size = rc;
  add("sorted-cells", "L=rc,t=1", Phase::build, sorted_rc, false);
  auto sorted_plain = sorted;
  sorted_plain.simd = false;
  add("sorted-cells", "L=0.5rc,t=1,nosimd", Phase::build, sorted_plain, false);
  auto sorted_two = sorted;
  sorted_two.threads = 2;
  add("sorted-cells", "L=0.5rc,t=2", Phase::build, sorted_two, false);

  auto sorted_verlet = params(Method::sorted_verlet);
  sorted_verlet.verlet.skin = skin;
  sorted_verlet.threads = 1;
  add("sorted-verlet", "skin=0.3rc,t=1", Phase::build, sorted_verlet, false);
  add("sorted-verlet", "skin=0.3rc,t=1", Phase::step, sorted_verlet, false);

  // The online auto-tuner with its default options: the amortized cost of a step, trial
  // rounds included (its candidates are the sorted-cells, sorted-verlet and cell-list rows).
  auto tuned = params(Method::auto_tune);
  tuned.threads = 1;
  add("auto-tune", "default,t=1", Phase::step, tuned, false);

#ifdef SPHNS_BENCH_HAVE_NANOFLANN
  constexpr std::size_t leaf = 10;  // nanoflann's default leaf size
  const std::string id = prefix + "nanoflann/leaf=10/build";
  benchmark::RegisterBenchmark(
      id.c_str(), [&w, id](benchmark::State& s) { run_nanoflann<Dim, Real>(s, w, leaf, id); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
#endif
}

template <std::floating_point Real>
Workload<2, Real> dam_break_workload(const char* precision) {
  sphns::DamBreakGeometry g;  // the paper's: 10 m x 7 m column, d0 = 0.04 m
  Workload<2, Real> w;
  w.name = "W2";
  w.precision = precision;
  w.cloud = sphns::make_dam_break<2, Real>(g);
  w.spacing = g.spacing;
  w.radius = static_cast<Real>(2.6 * g.spacing);
  return w;
}

template <std::floating_point Real>
Workload<3, Real> block_workload(const char* precision) {
  constexpr double d0 = 0.04;
  Workload<3, Real> w;
  w.name = "W3";
  w.precision = precision;
  w.cloud = sphns::make_jittered_lattice<3, Real>({38, 38, 37}, static_cast<Real>(d0),
                                                  static_cast<Real>(0.15), 20080101);
  w.spacing = d0;
  w.radius = static_cast<Real>(2.0 * d0);
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  // The workloads live until the end of main; the benchmarks refer to them.
  auto w2d = dam_break_workload<double>("double");
  auto w2f = dam_break_workload<float>("float");
  auto w3d = block_workload<double>("double");
  auto w3f = block_workload<float>("float");
  register_workload(w2d);
  register_workload(w2f);
  register_workload(w3d);
  register_workload(w3f);

  benchmark::AddCustomContext("W2", "2D dam break (paper), " + std::to_string(w2d.cloud.size()) +
                                        " particles (" + std::to_string(w2d.cloud.n_moving) +
                                        " moving), d0 = 0.04, rc = 2.6 d0");
  benchmark::AddCustomContext("W3",
                              "3D jittered lattice 38x38x37 = " + std::to_string(w3d.cloud.size()) +
                                  " particles, jitter 0.15 d0, rc = 2 d0");
  benchmark::AddCustomContext("compiler", __VERSION__);
#ifdef SPHNS_BENCH_HAVE_NANOFLANN
  benchmark::AddCustomContext("nanoflann", std::to_string(NANOFLANN_VERSION >> 8) + "." +
                                               std::to_string((NANOFLANN_VERSION >> 4) & 0xF) +
                                               "." + std::to_string(NANOFLANN_VERSION & 0xF));
#else
  benchmark::AddCustomContext("nanoflann", "not found at configure time: peer not built");
#endif

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
