// Stage 1 of the study: the flow advanced once to every measuring window.
#include <cmath>
#include <ostream>
#include <sstream>

#include "sphns/core/stopwatch.hpp"
#include "sphns/core/text.hpp"
#include "sphns/run/run.hpp"
#include "stages.hpp"

namespace sphns::study::detail {

namespace {

// The states before and after the warm-up at the solver's current step.
template <int Dim>
WindowState window_here(Solver<Dim, double>& solver, int warmup_steps) {
  WindowState w;
  w.start = solver.time();
  std::ostringstream a(std::ios::binary);
  solver.save_state(a);
  w.at_start = a.str();
  for (int s = 0; s < warmup_steps; ++s)
    solver.step();
  w.measured = solver.time();
  std::ostringstream b(std::ios::binary);
  solver.save_state(b);
  w.at_measure = b.str();
  w.fluid = solver.particles().n_fluid;
  return w;
}

}  // namespace

template <int Dim>
std::optional<AdvancedFlow> advance_to_windows(const StudySetup& setup, std::ostream& log,
                                               const StopRequest* stop) {
  const StudyOptions& opt = setup.options;
  RunConfig adv = paper_measurement(setup.run);
  adv.search.method = opt.advance_method;
  adv.search.cell_size = 0;
  adv.threads = opt.advance_threads;  // the solver's and the search's loops
  auto solver = make_case_solver<Dim>(adv);
  AdvancedFlow flow;
  flow.fluid = solver->particles().n_fluid;
  flow.boundary = solver->particles().n_boundary();
  const double dt = setup.run.time.step;
  log << "sphns study: " << Dim << "D dam break, " << flow.fluid << " fluid + " << flow.boundary
      << " boundary particles, rc = " << significant(2 * setup.run.smoothing_length(), 6)
      << " m, dt = " << dt << " s; advancing to " << opt.windows.size() << " window(s) with "
      << to_string(opt.advance_method) << "\n"
      << std::flush;
  const Stopwatch total;
  Stopwatch since_progress;
  for (const double start : opt.windows) {
    const auto target = static_cast<std::uint64_t>(std::llround(start / dt));
    while (solver->steps() < target) {
      if (stop != nullptr && stop->requested())
        return std::nullopt;
      solver->step();
      if (since_progress.seconds() > 10) {
        since_progress.restart();
        log << "sphns study: advancing with " << to_string(opt.advance_method)
            << ": t = " << fixed(solver->time(), 4) << " of " << fixed(opt.windows.back(), 4)
            << " s, " << duration(total.seconds()) << "\n"
            << std::flush;
      }
    }
    flow.windows.push_back(window_here(*solver, opt.warmup_steps));
  }
  flow.advance_seconds = total.seconds();
  log << "sphns study: reached " << flow.windows.size() << " window(s) in "
      << duration(flow.advance_seconds) << "\n"
      << std::flush;
  return flow;
}

template std::optional<AdvancedFlow> advance_to_windows<2>(const StudySetup&, std::ostream&,
                                                           const StopRequest*);
template std::optional<AdvancedFlow> advance_to_windows<3>(const StudySetup&, std::ostream&,
                                                           const StopRequest*);

}  // namespace sphns::study::detail
