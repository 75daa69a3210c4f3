// Interleaved solver benchmark: how much of a time step each search configuration costs in the
// running solver (tau_s / tau_tot, ms per step), measured side by side.
//
//   sphns_solver_bench [--start T] [--steps N] [--rounds R] [--threads K] [--cache FILE]
//                      [--simd-target NAME] LABEL "key=value key=value ..." [LABEL "..." ...]
//
// Every configuration is the paper's dam break (sphns run's defaults) with its overrides
// (the keys of `sphns run --set`). The flow is first advanced once to t = T with sorted-cells
// (exact, no reordering), and every configuration starts from that exact state (a checkpoint),
// so they all time the same physical steps. With --cache FILE that checkpoint is read from FILE
// when FILE holds the state at T (written there otherwise): t = 1 s takes 10,000 steps. Then R
// rounds: in each round every configuration, in a fresh random order, advances N steps from where
// it stopped. A noisy neighbour on the shared machine thus spreads over every configuration instead
// of one. Reported per configuration: the median over rounds of ms/step, of tau_s ms/step and of
// tau_s / tau_tot, and the neighbour rebuilds. The trajectories are compared at the end: every
// exact configuration must give the same positions (in the input numbering) to 1e-9 m.
// Besides the keys of `sphns run --set`, "pair_loop=plain" runs the plain (reference) pair loop
// instead of the SIMD one (SphParams::simd_pair_loop), and the per-part split of a step is
// printed: search (tau_s), pair loop (SolverTimers::pair_loop) and the rest (the update).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "sphns/core/statistics.hpp"
#include "sphns/run/run.hpp"
#include "sphns/run/run_config.hpp"
#include "sphns/search/simd.hpp"
#include "sphns/sph/solver.hpp"

namespace {

using Solver2 = sphns::Solver<2, double>;

struct Entry {
  std::string label;
  std::vector<std::string> overrides;
  bool plain_pair_loop = false;
  std::unique_ptr<Solver2> solver;
  std::vector<double> ms_per_step, search_ms_per_step, pair_ms_per_step, share;
};

// The configuration's solver; with pair_loop=plain, the same one on the plain pair loop.
std::unique_ptr<Solver2> make_entry_solver(const Entry& e) {
  const auto cfg = sphns::load_run_config(std::nullopt, e.overrides);
  auto solver = sphns::make_case_solver<2>(cfg);
  if (!e.plain_pair_loop)
    return solver;
  sphns::SphParams sp = solver->sph_params();
  sp.simd_pair_loop = false;
  return std::make_unique<Solver2>(solver->particles(), sp, solver->time_params(),
                                   cfg.search_params<2>(), solver->domain());
}

std::vector<std::string> split_words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> words;
  for (std::string w; in >> w;)
    words.push_back(w);
  return words;
}

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "sphns_solver_bench: " << why
            << "\nusage: sphns_solver_bench [--start T] [--steps N] [--rounds R] [--threads K] "
               "LABEL \"key=value ...\" [LABEL \"...\" ...]\n";
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) try {
  double start = 0;
  int steps = 100, rounds = 5, threads = 1;
  std::string cache;
  std::vector<Entry> entries;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto next = [&]() -> std::string {
      if (a + 1 >= argc)
        usage(arg + " needs a value");
      return argv[++a];
    };
    if (arg == "--start") {
      start = std::stod(next());
    } else if (arg == "--steps") {
      steps = std::stoi(next());
    } else if (arg == "--rounds") {
      rounds = std::stoi(next());
    } else if (arg == "--cache") {
      cache = next();
    } else if (arg == "--threads") {
      threads = std::stoi(next());
    } else if (arg == "--simd-target") {
      sphns::force_simd_target(next());  // e.g. AVX2: the SIMD pair loop and search on it
    } else {
      Entry e;
      e.label = arg;
      for (const auto& word : split_words(next())) {
        if (word == "pair_loop=plain")
          e.plain_pair_loop = true;
        else
          e.overrides.push_back(word);
      }
      entries.push_back(std::move(e));
    }
  }
  if (entries.empty())
    usage("no configuration given");
  if (steps < 1 || rounds < 1 || threads < 1 || !(start >= 0))
    usage("--steps, --rounds, --threads must be >= 1 and --start >= 0");
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif

  // The common starting state.
  std::string checkpoint;
  const std::vector<std::string> advance = {"search.method=sorted-cells", "sph.reorder_every=0"};
  const auto base = sphns::load_run_config(std::nullopt, advance);
  auto solver = sphns::make_case_solver<2>(base);
  bool cached = false;
  if (!cache.empty() && std::filesystem::exists(cache)) {
    std::ifstream in(cache, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    std::istringstream state(bytes.str(), std::ios::binary);
    solver->restore_state(state);
    cached = std::abs(solver->time() - start) < 0.5 * base.time.step;
    if (cached)
      checkpoint = bytes.str();
    else
      solver = sphns::make_case_solver<2>(base);
  }
  if (!cached) {
    while (solver->time() + 0.5 * base.time.step < start)
      solver->step();
    std::ostringstream out(std::ios::binary);
    solver->save_state(out);
    checkpoint = out.str();
    if (!cache.empty()) {
      std::ofstream file(cache, std::ios::binary);
      file << checkpoint;
    }
  }
  std::cout << "start state: t = " << solver->time() << " s after " << solver->steps() << " steps, "
            << solver->particles().n_fluid << " fluid particles"
            << (cached ? " (from " + cache + ")" : "") << "\n";
  for (auto& e : entries) {
    e.solver = make_entry_solver(e);
    std::istringstream in(checkpoint, std::ios::binary);
    e.solver->restore_state(in);
    e.solver->step();  // first step: grids laid, buffers sized (not timed)
  }
  std::mt19937 rng(20081213);
  std::vector<std::size_t> order(entries.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  for (int r = 0; r < rounds; ++r) {
    std::shuffle(order.begin(), order.end(), rng);
    for (const std::size_t i : order) {
      Entry& e = entries[i];
      const auto before = e.solver->timers();
      for (int s = 0; s < steps; ++s)
        e.solver->step();
      const auto after = e.solver->timers();
      const double total = after.total - before.total;
      const double search = after.search - before.search;
      e.ms_per_step.push_back(1e3 * total / steps);
      e.search_ms_per_step.push_back(1e3 * search / steps);
      e.pair_ms_per_step.push_back(1e3 * (after.pair_loop - before.pair_loop) / steps);
      e.share.push_back(total > 0 ? search / total : 0);
    }
  }
  const double reference = sphns::median(entries.front().ms_per_step);
  std::printf(
      "%d threads, %d rounds x %d steps from t = %g s; medians over rounds; SIMD target %s\n",
      threads, rounds, steps, start, sphns::simd_target().c_str());
  std::printf("%-18s %10s %10s %8s %9s %10s %10s %8s %8s %s\n", "label", "ms/step", "tau_s ms",
              "tau_s %", "vs first", "rebuilds", "pairs", "pair ms", "rest ms", "overrides");
  for (const auto& e : entries) {
    const auto& st = e.solver->search().stats();
    std::string sets;
    for (const auto& o : e.overrides)
      sets += o + " ";
    if (e.plain_pair_loop)
      sets += "pair_loop=plain";
    // The rest of a step: the per-particle update (predictor, corrector, pressures, checks).
    std::vector<double> rest(e.ms_per_step.size());
    for (std::size_t r = 0; r < rest.size(); ++r)
      rest[r] = e.ms_per_step[r] - e.search_ms_per_step[r] - e.pair_ms_per_step[r];
    std::printf("%-18s %10.3f %10.3f %8.1f %9.3f %10llu %10zu %8.3f %8.3f %s\n", e.label.c_str(),
                sphns::median(e.ms_per_step), sphns::median(e.search_ms_per_step),
                100 * sphns::median(e.share), reference / sphns::median(e.ms_per_step),
                static_cast<unsigned long long>(st.full_rebuilds), e.solver->last_pair_count(),
                sphns::median(e.pair_ms_per_step), sphns::median(rest), sets.c_str());
  }
  // Same physics whatever the configuration: positions in the input numbering.
  const auto first = entries.front().solver->particles_in_input_order();
  for (const auto& e : entries) {
    const auto p = e.solver->particles_in_input_order();
    double diff = 0;
    for (int k = 0; k < 2; ++k) {
      for (std::size_t i = 0; i < std::min(p.size(), first.size()); ++i)
        diff = std::max(diff, std::abs(p.position[k][i] - first.position[k][i]));
    }
    std::printf("%-18s max |x - x_first| = %.3g m\n", e.label.c_str(), diff);
  }
  return 0;
} catch (const std::exception& e) {
  std::cerr << "sphns_solver_bench: " << e.what() << "\n";
  return 2;
}
