// The paper's dam break in single precision: ms per step and the pair loop's share, from the
// initial state (the solver library's Solver<2, float>; `sphns run` and sphns_solver_bench run
// double only).
//
//   sphns_float_step_bench [--steps N] [--rounds R] [--threads K] [--simd-target NAME]
//
// The case is sphns run's default dam break in float (make_dam_break_case_solver<2, float>: its
// geometry, physics and search, at rest in hydrostatic balance). One step is taken untimed (buffers
// sized), then R rounds of N steps; printed: the medians over rounds of ms per step and of the
// pair loop's ms per step (SolverTimers::pair_loop), and the SIMD target.
#include <algorithm>
#include <cstdlib>
#include <exception>
#include <iostream>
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

using Real = float;
constexpr int Dim = 2;

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "sphns_float_step_bench: " << why << "\nusage: sphns_float_step_bench [--steps N] "
            << "[--rounds R] [--threads K] [--simd-target NAME]\n";
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) try {
  int steps = 30, rounds = 5, threads = 2;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (a + 1 >= argc)
      usage(arg + " needs a value");
    const std::string value = argv[++a];
    if (arg == "--steps")
      steps = std::atoi(value.c_str());
    else if (arg == "--rounds")
      rounds = std::atoi(value.c_str());
    else if (arg == "--threads")
      threads = std::atoi(value.c_str());
    else if (arg == "--simd-target")
      sphns::force_simd_target(value);
    else
      usage("unknown option " + arg);
  }
  if (steps < 1 || rounds < 1 || threads < 1)
    usage("--steps, --rounds and --threads must be >= 1");
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif
  const std::vector<std::string> overrides = {"threads=" + std::to_string(threads)};
  auto solver =
      sphns::make_dam_break_case_solver<Dim, Real>(sphns::load_run_config(std::nullopt, overrides));
  solver->step();
  std::vector<double> ms, pair_ms;
  for (int r = 0; r < rounds; ++r) {
    const auto before = solver->timers();
    for (int s = 0; s < steps; ++s)
      solver->step();
    const auto after = solver->timers();
    ms.push_back(1e3 * (after.total - before.total) / steps);
    pair_ms.push_back(1e3 * (after.pair_loop - before.pair_loop) / steps);
  }
  std::cout << "float, " << solver->particles().n_fluid << " fluid particles, " << threads
            << " threads, " << rounds << " rounds x " << steps << " steps from t = 0; SIMD target "
            << sphns::simd_target() << "\nms/step " << sphns::median(ms) << "  pair ms "
            << sphns::median(pair_ms) << "\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "sphns_float_step_bench: " << e.what() << "\n";
  return 2;
}
