// Google Benchmark program for the neighbour-search methods (and nanoflann as a peer).
//
// Workloads (see docs/performance.md), each in double and in float:
//   W2    the paper's dam-break initial state in 2D, d0 = 0.04 m, rc = 2.6 d0;
//   W2t1  the same dam break after 1 s of simulated time (10,000 steps of 1e-4 s of the
//         library's own solver, cached in a file: see dam_break_state.hpp; the float workload
//         is the double state converted);
//   W3    a 3D jittered lattice of 38 x 38 x 37 = 53,428 particles, jitter 0.15 d0, rc = 2 d0;
//   W3L   a 3D jittered lattice of 100 x 100 x 100 = 1,000,000 particles, same jitter and rc.
// Each benchmark is named  <workload>/<precision>/<method>/<variant>/<phase>  where phase is
//   build  invalidate() then find_neighbours(): a full neighbour-list build from scratch, with
//          every buffer kept from the previous call (no allocation in the timed loop);
//   step   find_neighbours() again on unchanged positions: the steady state of a method that
//          keeps structures between steps (Verlet: only the exact filter runs; cell list: the
//          incremental update finds no migrant, then the query loop runs).
// Before timing, each benchmark's list is compared with a reference list (rows sorted): any
// difference in the pair set aborts the program with a message. The reference is brute force,
// except on W3L, where brute force (N^2 / 2 = 5e11 distance evaluations, hours) is not run: its
// reference is the paper's cell list at L = rc (an independent exact method, checked against
// brute force by the test suite), itself checked here against a direct loop over all particles
// for 1,000 evenly spaced query rows. bench/run_search_bench.sh runs this binary with
// repetitions and makes the table of docs/performance.md.
//
// Environment: SPHNS_BENCH_W2T1_STATE names the W2t1 cache file (default: dam_break_2d_t1.csv
// beside this program); it is simulated and written when missing.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <concepts>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "dam_break_state.hpp"
#include "sphns/cases/dam_break.hpp"
#include "sphns/cases/point_cloud.hpp"
#include "sphns/search/neighbour_list.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/params.hpp"
#include "sphns/search/positions.hpp"
#include "sphns/search/simd.hpp"
#include "sphns/search/sorted_cells.hpp"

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

/// How long one call of a benchmark takes, relative to the others of its workload; picks the
/// iteration count from the workload's Plan.
enum class Cost : std::uint8_t { fast, medium, slow };

/// Which benchmarks a workload gets and how many iterations per repetition (0: Google Benchmark
/// decides, running each repetition for at least its min_time).
struct Plan {
  bool brute_force = true;  ///< The reference and the "x brute force" column; O(N^2).
  bool verlet_list = true;  ///< Its build is the brute-force pair scan at rv: O(N^2).
  bool auto_tune = true;    ///< Warmed up by 200 searches (past its first trial round).
  bool rebin = true;        ///< The cell list's full re-bin step beside the incremental one.
  int fast_iterations = 0;
  int medium_iterations = 0;
  int slow_iterations = 3;

  [[nodiscard]] int iterations(Cost cost) const {
    return cost == Cost::fast ? fast_iterations
                              : (cost == Cost::medium ? medium_iterations : slow_iterations);
  }
};

/// `x` as a stream writes it by default (6 significant digits, no trailing zeros).
std::string format_number(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

/// Particles and how they were made (for the run context).
template <int Dim, std::floating_point Real>
struct Source {
  sphns::PointCloud<Dim, Real> cloud;
  std::string how;
};

/// The query rows checked by a direct loop when brute force is not the reference.
constexpr std::size_t kSampledRows = 1000;

/// One workload in one precision: the particles (made on first use), the cut-off, and the
/// reference list (rows sorted), computed on first use.
template <int Dim, std::floating_point Real>
struct Workload {
  std::string name;
  std::string precision;
  Real radius = 0;
  Plan plan;
  sphns::Domain<Dim, Real> domain;  ///< A periodic box (W3P) or none.
  std::function<Source<Dim, Real>()> make;
  std::optional<Source<Dim, Real>> source;
  std::unique_ptr<NeighbourList> reference;

  /// The particles, made (or read) on the first call.
  const Source<Dim, Real>& loaded() {
    if (!source) {
      try {
        source = make();
      } catch (const std::exception& e) {
        fail(name + "/" + precision + ": cannot make the particles: " + e.what());
      }
    }
    return *source;
  }
  [[nodiscard]] sphns::Positions<Dim, Real> positions() { return loaded().cloud.positions(); }

  /// The run-context line: how the particles were made, their count and the cut-off.
  std::string describe() {
    const auto& s = loaded();
    return s.how + "; " + std::to_string(s.cloud.size()) + " particles (" +
           std::to_string(s.cloud.n_moving) +
           " moving), rc = " + format_number(static_cast<double>(radius)) + " m";
  }

  /// How this workload's lists are checked, for the run context.
  [[nodiscard]] std::string reference_name() const {
    return plan.brute_force
               ? "brute force"
               : "cell-list L=rc (brute force not run), its " + std::to_string(kSampledRows) +
                     " sampled rows checked by a direct loop over all particles";
  }

  const NeighbourList& reference_list() {
    if (!reference) {
      sphns::SearchParams<Dim, Real> p;
      p.method = plan.brute_force ? sphns::Method::brute_force : sphns::Method::cell_list;
      p.radius = radius;
      p.domain = domain;
      auto search = sphns::make_search(p);
      reference = std::make_unique<NeighbourList>();
      search->find_neighbours(positions(), *reference);
      reference->sort_rows();
      if (!plan.brute_force)
        check_sampled_rows(*reference);
    }
    return *reference;
  }

  /// Aborts unless kSampledRows evenly spaced rows of `sorted` (rows sorted) hold exactly the
  /// neighbours that a direct loop over all particles finds (the sphns contract).
  void check_sampled_rows(const NeighbourList& sorted) {
    const auto p = positions();
    const Real r2 = radius * radius;
    const auto image = domain.minimum_image();
    const std::size_t rows = std::min(kSampledRows, p.n_moving);
    std::vector<Index> direct;
    for (std::size_t s = 0; s < rows; ++s) {
      const std::size_t i = rows > 1 ? s * (p.n_moving - 1) / (rows - 1) : 0;
      direct.clear();
      for (std::size_t j = 0; j < p.size(); ++j) {
        if (j != i && sphns::squared_distance(p, i, j, image) < r2)
          direct.push_back(static_cast<Index>(j));
      }
      const auto row = sorted.neighbours(i);
      if (!std::equal(row.begin(), row.end(), direct.begin(), direct.end())) {
        fail(name + "/" + precision + ": the reference row of particle " + std::to_string(i) +
             " differs from a direct loop (" + std::to_string(row.size()) + " vs " +
             std::to_string(direct.size()) + ")");
      }
    }
  }

  /// Aborts unless `list` holds exactly the reference pairs (same rows, any order per row).
  void verify(const std::string& what, const NeighbourList& list) {
    const NeighbourList& ref = reference_list();
    const std::string against = plan.brute_force ? "brute force" : "the reference";
    NeighbourList sorted = list;
    sorted.sort_rows();
    if (sorted.pair_count() != ref.pair_count()) {
      fail(what + ": " + std::to_string(sorted.pair_count()) + " pairs, " + against + " has " +
           std::to_string(ref.pair_count()));
    }
    if (sorted.size() != ref.size()) {
      fail(what + ": " + std::to_string(sorted.size()) + " rows, " + against + " has " +
           std::to_string(ref.size()));
    }
    for (std::size_t i = 0; i < ref.size(); ++i) {
      const auto a = sorted.neighbours(i);
      const auto b = ref.neighbours(i);
      if (!std::equal(a.begin(), a.end(), b.begin(), b.end())) {
        fail(what + ": the neighbours of particle " + std::to_string(i) + " differ (" +
             std::to_string(a.size()) + " vs " + against + " " + std::to_string(b.size()) + ")");
      }
    }
  }
};

/// What every benchmark reports, per full build or step. "Per particle" is per particle of the
/// whole set (moving and fixed), as the published figures count them (docs/performance.md).
template <int Dim, std::floating_point Real>
void set_counters(benchmark::State& state, const sphns::Positions<Dim, Real>& p, std::size_t pairs,
                  std::size_t bytes, double distance_evaluations_per_call) {
  const double n = static_cast<double>(p.size());
  const double np = static_cast<double>(pairs);
  using C = benchmark::Counter;
  state.counters["particles"] = C(n);
  state.counters["moving"] = C(static_cast<double>(p.n_moving));
  // Seconds per particle (the console prints it with an SI prefix, e.g. "93ns").
  state.counters["time_per_particle"] = C(n, C::kIsIterationInvariantRate | C::kInvert);
  state.counters["pairs"] = C(np);
  state.counters["pairs_per_s"] = C(np, C::kIsIterationInvariantRate);
  state.counters["neighbours_per_particle"] = C(np / n);
  state.counters["bytes_per_particle"] = C(static_cast<double>(bytes) / n);
  state.counters["distances_per_particle"] = C(distance_evaluations_per_call / n);
}

/// Seconds per phase of SortedCellsSearch summed over the timed calls.
struct PhaseTotals {
  double bin = 0, scan = 0, copy = 0;

  template <class Phases>
  void add(const Phases& p) {
    bin += p.bin;
    scan += p.scan;
    copy += p.copy;
  }
  /// Mean seconds per call of each phase (counters bin_s, scan_s, copy_s).
  void set_counters(benchmark::State& state) const {
    using C = benchmark::Counter;
    state.counters["bin_s"] = C(bin, C::kAvgIterations);
    state.counters["scan_s"] = C(scan, C::kAvgIterations);
    state.counters["copy_s"] = C(copy, C::kAvgIterations);
  }
};

/// A sphns method, constructed once per benchmark and kept for the whole program, so that the
/// buffers of its first call are reused by every repetition.
template <int Dim, std::floating_point Real>
struct SphnsInstance {
  std::unique_ptr<sphns::NeighbourSearch<Dim, Real>> search;
  NeighbourList out;
};

/// One benchmark of a sphns method. The build and step benchmarks of one configuration share
/// its instance (`config`, the name without the phase), which halves the memory held on W3L; a
/// build re-creates everything anyway and a step starts from whatever state the last call left.
template <int Dim, std::floating_point Real>
void run_sphns(benchmark::State& state, Workload<Dim, Real>& w,
               const sphns::SearchParams<Dim, Real>& params, Phase phase, const std::string& id,
               const std::string& config) {
  static std::map<std::string, SphnsInstance<Dim, Real>> instances;
  const auto positions = w.positions();
  auto [it, fresh] = instances.try_emplace(config);
  SphnsInstance<Dim, Real>& inst = it->second;
  if (fresh) {
    try {
      inst.search = sphns::make_search(params);
      // Untimed warm-up calls lay the grids and size every buffer. Two, because a list that
      // grows by doubling reaches its steady capacity only in the second call (sorted-cells
      // with one thread writes into the caller's list: measured on W2t1, the first call after
      // a single warm-up took 10x a steady one, faulting in fresh pages). The auto-tuner is
      // also taken past its first trial round, so that its step is the steady state: it
      // serves with its choice and re-runs a trial round every exploit_searches searches.
      const int warm_calls = params.method == sphns::Method::auto_tune ? 200 : 2;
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
  // sorted-cells times its phases; their sums over the timed calls become counters.
  const auto* phased = dynamic_cast<const sphns::SortedCellsSearch<Dim, Real>*>(&search);
  PhaseTotals phases;
  for (auto _ : state) {
    if (phase == Phase::build)
      search.invalidate();
    search.find_neighbours(positions, out);
    benchmark::DoNotOptimize(out.indices.data());
    benchmark::ClobberMemory();
    if (phased)
      phases.add(phased->last_phases());
  }
  if (phased)
    phases.set_counters(state);
  if (phase == Phase::step && params.method != sphns::Method::auto_tune &&
      search.stats().full_rebuilds + search.stats().grid_rebuilds != 0) {
    fail(id + ": the steady-state step rebuilt its structures");
  }
  const double calls = static_cast<double>(std::max<std::uint64_t>(1, search.stats().searches));
  set_counters(state, positions, out.pair_count(), search.stats().bytes,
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
  set_counters(state, positions, inst->out.pair_count(), inst->bytes(), 0.0);
}
#endif

/// Wall-clock time in milliseconds, and the plan's iteration count for `cost` when it has one.
void configure(benchmark::internal::Benchmark* b, const Plan& plan, Cost cost) {
  b->Unit(benchmark::kMillisecond)->UseRealTime();
  if (const int n = plan.iterations(cost); n > 0)
    b->Iterations(n);
}

/// Registers the benchmarks of one workload that its plan allows and collects their names.
template <int Dim, std::floating_point Real>
struct Registrar {
  using Params = sphns::SearchParams<Dim, Real>;
  using Method = sphns::Method;

  Workload<Dim, Real>& w;
  std::vector<std::string> names;

  /// The paper's optimum V_skin = 0.3 rc.
  [[nodiscard]] Real skin() const { return Real(0.3) * w.radius; }

  /// Parameters of `m` with `threads` (read by sorted-cells, sorted-verlet and auto-tune only).
  [[nodiscard]] static Params params(Method m, int threads = 1) {
    Params p;
    p.method = m;
    p.threads = threads;
    return p;
  }

  /// One benchmark <workload>/<precision>/<method>/<variant>/<phase> of a sphns method.
  void add(const std::string& method, const std::string& variant, Phase phase, Params p,
           Cost cost) {
    p.radius = w.radius;
    p.domain = w.domain;
    const std::string config = w.name + "/" + w.precision + "/" + method + "/" + variant;
    const std::string id = config + (phase == Phase::build ? "/build" : "/step");
    auto& workload = w;
    auto* b = benchmark::RegisterBenchmark(
        id.c_str(), [&workload, p, phase, id, config](benchmark::State& s) {
          run_sphns<Dim, Real>(s, workload, p, phase, id, config);
        });
    configure(b, w.plan, cost);
    names.push_back(id);
  }

  /// The paper's four methods, single-threaded (the library does not thread them).
  void paper_methods() {
    if (w.plan.brute_force)
      add("brute-force", "-", Phase::build, params(Method::brute_force), Cost::slow);
    auto verlet = params(Method::verlet_list);
    verlet.verlet.skin = skin();
    if (w.plan.verlet_list) {
      add("verlet-list", "skin=0.3rc", Phase::build, verlet, Cost::slow);
      add("verlet-list", "skin=0.3rc", Phase::step, verlet, Cost::fast);
    }
    auto cells = params(Method::cell_list);
    add("cell-list", "L=rc", Phase::build, cells, Cost::medium);
    add("cell-list", "L=rc", Phase::step, cells, Cost::medium);
    auto half_cells = cells;
    half_cells.grid.cell_size = w.radius / 2;
    add("cell-list", "L=0.5rc", Phase::build, half_cells, Cost::medium);
    add("cell-list", "L=0.5rc", Phase::step, half_cells, Cost::medium);
    auto rebin = cells;
    rebin.grid.update = sphns::CellUpdate::rebuild;
    if (w.plan.rebin)
      add("cell-list", "L=rc,rebin", Phase::step, rebin, Cost::medium);
    auto cell_verlet = params(Method::cell_verlet);
    cell_verlet.verlet.skin = skin();
    add("cell-verlet", "skin=0.3rc,L=rv", Phase::build, cell_verlet, Cost::slow);
    add("cell-verlet", "skin=0.3rc,L=rv", Phase::step, cell_verlet, Cost::medium);
  }

  /// Beyond the paper: the counting-sort dense grid with t = 1 and t = 2 OpenMP threads (both
  /// cores of the development machine), at its default side rc and at rc/2, and its plain
  /// branch-free kernel ("nosimd") beside the AVX-512 one. It rebuilds its cells on every
  /// search, so a step costs what a build does: only "build" is measured.
  void sorted_cells() {
    auto sorted = params(Method::sorted_cells);
    sorted.grid.cell_size = w.radius;  // the library's default (0 means rc), made explicit
    add("sorted-cells", "L=rc,t=1", Phase::build, sorted, Cost::fast);
    auto two = sorted;
    two.threads = 2;
    add("sorted-cells", "L=rc,t=2", Phase::build, two, Cost::fast);
    auto half = sorted;
    half.grid.cell_size = w.radius / 2;
    add("sorted-cells", "L=0.5rc,t=1", Phase::build, half, Cost::fast);
    auto plain = sorted;
    plain.simd = false;
    add("sorted-cells", "L=rc,t=1,nosimd", Phase::build, plain, Cost::medium);
  }

  /// Verlet lists on sorted-cells, and the online auto-tuner with its default options (the
  /// amortized cost of a step, trial rounds included), each with t = 1 and t = 2.
  void verlet_and_tuner() {
    for (const int t : {1, 2}) {
      auto sorted_verlet = params(Method::sorted_verlet, t);
      sorted_verlet.verlet.skin = skin();
      const std::string variant = "skin=0.3rc,t=" + std::to_string(t);
      add("sorted-verlet", variant, Phase::build, sorted_verlet, Cost::medium);
      add("sorted-verlet", variant, Phase::step, sorted_verlet, Cost::medium);
      if (w.plan.auto_tune) {
        add("auto-tune", "default,t=" + std::to_string(t), Phase::step,
            params(Method::auto_tune, t), Cost::fast);
      }
    }
  }

  /// nanoflann's k-d tree, single-threaded, at its default leaf size.
  void peer() {
    if (w.domain.any_periodic())
      return;  // nanoflann has no periodic boxes
#ifdef SPHNS_BENCH_HAVE_NANOFLANN
    constexpr std::size_t leaf = 10;
    const std::string id = w.name + "/" + w.precision + "/nanoflann/leaf=10/build";
    auto& workload = w;
    auto* b = benchmark::RegisterBenchmark(id.c_str(), [&workload, id](benchmark::State& s) {
      run_nanoflann<Dim, Real>(s, workload, leaf, id);
    });
    configure(b, w.plan, Cost::slow);
    names.push_back(id);
#endif
  }
};

/// Registers every benchmark of `w` that its plan allows; returns their names.
template <int Dim, std::floating_point Real>
std::vector<std::string> register_workload(Workload<Dim, Real>& w) {
  Registrar<Dim, Real> r{w, {}};
  r.paper_methods();
  r.sorted_cells();
  r.verlet_and_tuner();
  r.peer();
  return std::move(r.names);
}

template <std::floating_point Real>
sphns::PointCloud<2, Real> convert(const sphns::PointCloud<2, double>& in) {
  sphns::PointCloud<2, Real> out;
  for (int k = 0; k < 2; ++k)
    out.coord[k].assign(in.coord[k].begin(), in.coord[k].end());
  out.n_moving = in.n_moving;
  return out;
}

/// The paper's dam break; d0 = 0.04 m, rc = 2.6 d0.
constexpr double kDamBreakRadiusFactor = 2.6;

template <std::floating_point Real>
Workload<2, Real> dam_break_workload(const char* precision) {
  const sphns::DamBreakGeometry g;  // the paper's: 10 m x 7 m column, d0 = 0.04 m
  Workload<2, Real> w;
  w.name = "W2";
  w.precision = precision;
  w.radius = static_cast<Real>(kDamBreakRadiusFactor * g.spacing);
  w.make = [g] {
    return Source<2, Real>{sphns::make_dam_break<2, Real>(g),
                           "the paper's 2D dam-break initial state, make_dam_break<2>(DamBreak"
                           "Geometry{}), d0 = " +
                               format_number(g.spacing) + " m"};
  };
  return w;
}

/// The simulated time of W2t1 [s].
constexpr double kRunningTime = 1.0;

/// The W2t1 state in double, read from `cache` or simulated (and written there) on the first
/// call; later calls return the same state, whatever their argument.
const sphns_bench::DamBreakState& running_dam_break(const std::string& cache) {
  static const sphns_bench::DamBreakState state =
      sphns_bench::cached_dam_break_state(cache, kRunningTime, std::cerr);
  return state;
}

template <std::floating_point Real>
Workload<2, Real> running_dam_break_workload(const char* precision, const std::string& cache) {
  const sphns::DamBreakGeometry g;
  Workload<2, Real> w;
  w.name = "W2t1";
  w.precision = precision;
  w.radius = static_cast<Real>(kDamBreakRadiusFactor * g.spacing);
  w.make = [cache] {
    const auto& state = running_dam_break(cache);
    std::string how = "the dam break at t = " + format_number(state.end_time) + " s made by " +
                      state.provenance + "; cached in " + cache;
    if constexpr (!std::same_as<Real, double>)
      how += "; the double state converted";
    return Source<2, Real>{convert<Real>(state.cloud), how};
  };
  return w;
}

/// A 3D jittered lattice of n^3 particles, jitter 0.15 d0, d0 = 0.04 m, rc = 2 d0.
template <std::floating_point Real>
Workload<3, Real> block_workload(const std::string& name, const std::array<std::size_t, 3>& n,
                                 const Plan& plan, const char* precision) {
  constexpr double d0 = 0.04;
  constexpr double jitter = 0.15;
  constexpr std::uint64_t seed = 20080101;
  Workload<3, Real> w;
  w.name = name;
  w.precision = precision;
  w.radius = static_cast<Real>(2.0 * d0);
  w.plan = plan;
  w.make = [n] {
    return Source<3, Real>{sphns::make_jittered_lattice<3, Real>(n, static_cast<Real>(d0),
                                                                 static_cast<Real>(jitter), seed),
                           "3D jittered lattice make_jittered_lattice<3>({" + std::to_string(n[0]) +
                               ", " + std::to_string(n[1]) + ", " + std::to_string(n[2]) +
                               "}, d0 = 0.04 m, jitter 0.15, " + "seed " + std::to_string(seed) +
                               ")"};
  };
  return w;
}

/// W3P: the W3 block in a periodic box, every axis wrapped: the lattice continues across the
/// seams (box [-d0/2, (n - 1/2) d0) per axis).
template <std::floating_point Real>
Workload<3, Real> periodic_block_workload(const char* precision) {
  constexpr double d0 = 0.04;
  const std::array<std::size_t, 3> n = {38, 38, 37};
  auto w = block_workload<Real>("W3P", n, Plan{}, precision);
  w.plan.verlet_list = false;  // the O(N^2) build says nothing new about the periodic wrap
  sphns::Box<3, Real> box;
  for (int k = 0; k < 3; ++k) {
    box.lower[k] = static_cast<Real>(-0.5 * d0);
    box.upper[k] = static_cast<Real>((double(n[k]) - 0.5) * d0);
  }
  w.domain.box = box;
  w.domain.periodic = {true, true, true};
  return w;
}

/// W3L: a million particles. Brute force (5e11 distance evaluations) and the Verlet list (whose
/// build is the same O(N^2) pair scan at rv) are not run; the auto-tuner is left out because
/// its warm-up (200 searches, trial rounds of every candidate) would take minutes. Iterations
/// are fixed so that one repetition takes about one to a few seconds.
Plan large_block_plan() {
  Plan plan;
  plan.brute_force = false;
  plan.verlet_list = false;
  plan.auto_tune = false;
  plan.rebin = false;
  plan.fast_iterations = 10;
  plan.medium_iterations = 3;
  plan.slow_iterations = 2;
  return plan;
}

/// Whether --benchmark_filter selects any of `names`, by Google Benchmark's rules (empty or
/// "all": everything; a leading '-' negates; the rest is a regular expression searched in the
/// name). An expression std::regex cannot read counts as selecting.
bool filter_selects_any(const std::vector<std::string>& names) {
  std::string spec = benchmark::GetBenchmarkFilter();
  if (spec.empty() || spec == "all")
    return true;
  const bool negative = spec.front() == '-';
  if (negative)
    spec.erase(0, 1);
  try {
    const std::regex re(spec, std::regex::extended);
    return std::any_of(names.begin(), names.end(), [&](const std::string& name) {
      return std::regex_search(name, re) != negative;
    });
  } catch (const std::regex_error&) {
    return true;
  }
}

/// The default W2t1 cache: dam_break_2d_t1.csv beside this program.
std::string default_state_cache(const char* argv0) {
  std::error_code ec;
  std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec)
    exe = argv0;
  return (exe.parent_path() / "dam_break_2d_t1.csv").string();
}

/// An environment variable for the run context, or "(unset)".
std::string environment(const char* name) {
  const char* value = std::getenv(name);
  return value ? value : "(unset)";
}

/// Threads and OpenMP settings for the run context: the wait policy decides whether a thread
/// waiting at a barrier spins (active) or sleeps, which matters on a shared machine.
void add_thread_context() {
#ifdef _OPENMP
  benchmark::AddCustomContext("omp_max_threads", std::to_string(omp_get_max_threads()));
#else
  benchmark::AddCustomContext("omp_max_threads", "built without OpenMP");
#endif
  for (const char* name : {"OMP_WAIT_POLICY", "OMP_NUM_THREADS", "OMP_PROC_BIND", "GOMP_SPINCOUNT"})
    benchmark::AddCustomContext(name, environment(name));
  benchmark::AddCustomContext("threads",
                              "t=1 / t=2 are SearchParams::threads of sorted-cells, "
                              "sorted-verlet and auto-tune; every other method is "
                              "single-threaded");
}

/// Adds the context lines of one workload (both precisions share the description), making its
/// particles now when any of its benchmarks is selected; otherwise they are never made.
template <int Dim>
void add_workload_context(Workload<Dim, double>& wd, Workload<Dim, float>& wf,
                          const std::vector<std::string>& names) {
  if (!filter_selects_any(names)) {
    benchmark::AddCustomContext(wd.name, "not selected by --benchmark_filter");
    return;
  }
  benchmark::AddCustomContext(wd.name, wd.describe());
  benchmark::AddCustomContext(wd.name + ".reference", wd.reference_name());
  wf.loaded();
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  const char* cache_env = std::getenv("SPHNS_BENCH_W2T1_STATE");
  const std::string cache = cache_env ? cache_env : default_state_cache(argv[0]);

  // The workloads live until the end of main; the benchmarks refer to them.
  auto w2d = dam_break_workload<double>("double");
  auto w2f = dam_break_workload<float>("float");
  auto w2t1d = running_dam_break_workload<double>("double", cache);
  auto w2t1f = running_dam_break_workload<float>("float", cache);
  auto w3d = block_workload<double>("W3", {38, 38, 37}, Plan{}, "double");
  auto w3f = block_workload<float>("W3", {38, 38, 37}, Plan{}, "float");
  auto w3pd = periodic_block_workload<double>("double");
  auto w3pf = periodic_block_workload<float>("float");
  auto w3ld = block_workload<double>("W3L", {100, 100, 100}, large_block_plan(), "double");
  auto w3lf = block_workload<float>("W3L", {100, 100, 100}, large_block_plan(), "float");

  auto both = [](auto& wd, auto& wf) {
    auto names = register_workload(wd);
    const auto more = register_workload(wf);
    names.insert(names.end(), more.begin(), more.end());
    add_workload_context(wd, wf, names);
  };
  both(w2d, w2f);
  both(w2t1d, w2t1f);
  both(w3d, w3f);
  both(w3pd, w3pf);
  both(w3ld, w3lf);
  // The brute-force time of W3L is not measured; the table estimates it from W3's, O(N^2).
  benchmark::AddCustomContext("W3L.brute_force_estimate_from", "W3");

  // SPHNS_BENCH_SIMD=TARGET forces the SIMD target (e.g. SCALAR, the portable fallback).
  if (const char* target = std::getenv("SPHNS_BENCH_SIMD"))
    sphns::force_simd_target(target);
  benchmark::AddCustomContext("simd", sphns::simd_target());
  add_thread_context();
  benchmark::AddCustomContext("compiler", __VERSION__);
#ifdef SPHNS_BENCH_HAVE_NANOFLANN
  benchmark::AddCustomContext("nanoflann", std::to_string(NANOFLANN_VERSION >> 8) + "." +
                                               std::to_string((NANOFLANN_VERSION >> 4) & 0xF) +
                                               "." + std::to_string(NANOFLANN_VERSION & 0xF));
#else
  benchmark::AddCustomContext("nanoflann", "not found at configure time: peer not built");
#endif

  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
