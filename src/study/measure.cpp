// Stage 2 of the study: one configuration measured in one window (warm-up, audit observer,
// measured steps, amortisation of the Verlet refreshes).
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "sphns/core/error.hpp"
#include "sphns/run/run.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "stages.hpp"

namespace sphns::study::detail {

namespace {

// Compares every search's list with an exact one at the same positions (the audit).
template <int Dim>
class Auditor {
 public:
  // `threads`: study.advance_threads (the audit is not timed).
  Auditor(double rc, int threads) {
    SearchParams<Dim, double> p;
    p.method = Method::sorted_cells;
    p.radius = rc;
    p.list_kind = ListKind::full;
    p.threads = threads;
    exact_search_ = make_search<Dim, double>(p);
  }
  void operator()(const Positions<Dim, double>& positions, const NeighbourList& found) {
    exact_search_->find_neighbours(positions, exact_);
    exact_.sort_rows();
    if (found.size() != exact_.size()) {
      throw Error("study audit: the solver's list has " + std::to_string(found.size()) +
                  " rows, the exact list " + std::to_string(exact_.size()));
    }
    for (std::size_t i = 0; i < exact_.size(); ++i) {
      auto f = found.neighbours(i);
      if (!std::is_sorted(f.begin(), f.end())) {
        row_.assign(f.begin(), f.end());
        std::sort(row_.begin(), row_.end());
        f = row_;
      }
      compare_row(exact_.neighbours(i), f);
    }
  }
  std::uint64_t missed = 0, spurious = 0, audited = 0;

 private:
  // Sorted merge: entries of the exact row missing from the found row, and the converse.
  void compare_row(std::span<const Index> e, std::span<const Index> f) {
    std::size_t a = 0, b = 0;
    while (a < e.size() && b < f.size()) {
      if (e[a] == f[b]) {
        ++a;
        ++b;
      } else if (e[a] < f[b]) {
        ++missed;
        ++a;
      } else {
        ++spurious;
        ++b;
      }
    }
    missed += e.size() - a;
    spurious += f.size() - b;
    audited += e.size();
  }

  std::unique_ptr<NeighbourSearch<Dim, double>> exact_search_;
  NeighbourList exact_;
  std::vector<Index> row_;
};

template <int Dim>
using Coordinates = std::array<std::vector<double>, Dim>;

// The fluid positions at the start of the warm-up (the lists' build).
template <int Dim>
Coordinates<Dim> fluid_positions(const Solver<Dim, double>& solver) {
  Coordinates<Dim> pos;
  const auto nf = static_cast<std::ptrdiff_t>(solver.particles().n_fluid);
  for (int k = 0; k < Dim; ++k) {
    const auto& x = solver.particles().position[k];
    pos[k].assign(x.begin(), x.begin() + nf);
  }
  return pos;
}

// The warm-up: step 1 builds the search structures (lists, grid), step 2 is a plain step;
// their difference is the build cost used by the amortisation. Returns the search seconds of
// steps 1 and 2 (0 for steps not taken).
template <int Dim>
std::array<double, 2> warm_up(Solver<Dim, double>& solver, int steps) {
  std::array<double, 2> search_seconds{0, 0};
  for (int s = 0; s < steps; ++s) {
    const double before = solver.timers().search;
    solver.step();
    if (s < 2)
      search_seconds[static_cast<std::size_t>(s)] = solver.timers().search - before;
  }
  return search_seconds;
}

// The measured window: timers and counters over `steps` steps.
template <int Dim>
Measurement measured_steps(Solver<Dim, double>& solver, int steps) {
  const SearchStats st0 = solver.search().stats();
  const SolverTimers tm0 = solver.timers();
  for (int s = 0; s < steps; ++s)
    solver.step();
  const SearchStats& st = solver.search().stats();
  const SolverTimers& tm = solver.timers();
  Measurement x;
  x.tau_s = tm.search - tm0.search;
  x.tau_tot = tm.total - tm0.total;
  x.searches = st.searches - st0.searches;
  x.refreshes = st.full_rebuilds - st0.full_rebuilds;
  x.refreshed_particles = st.refreshed_particles - st0.refreshed_particles;
  x.distance_evaluations = st.distance_evaluations - st0.distance_evaluations;
  x.axis_tests = st.axis_tests - st0.axis_tests;
  x.filled_cells = st.filled_cells;
  x.grid_cells = st.grid_cells;
  x.pairs = solver.last_pair_count();
  x.tau_s_amortized = x.tau_s;
  x.tau_tot_amortized = x.tau_tot;
  return x;
}

// Amortisation (docs/study.md): a restored Verlet configuration has fresh lists at the window's
// start, so a window shorter than the rebuild interval sees too few refreshes (none at all for
// large skins). The refresh rate a long run would have at this moment of the flow follows from
// the displacements since the build (at the start of the warm-up, U + W steps ago), assumed to
// grow linearly: safe rebuilds all lists when 2 max|dr| reaches the skin; the paper's Eq. 3
// refreshes particle i after a path of 0.75 skin. The window's time is corrected by (expected -
// observed) refreshes times the build cost (whole build for safe; per particle for paper).
template <int Dim>
void amortise(Measurement& x, const StudyConfiguration& c, const StudyOptions& opt,
              const Coordinates<Dim>& pos0, const Coordinates<Dim>& p,
              std::array<double, 2> warmup_search) {
  const std::size_t nf0 = pos0[0].size();
  double dmax = 0, dsum = 0;
  for (std::size_t i = 0; i < nf0; ++i) {
    double d2 = 0;
    for (int k = 0; k < Dim; ++k)
      d2 += (p[k][i] - pos0[k][i]) * (p[k][i] - pos0[k][i]);
    const double d = std::sqrt(d2);
    dmax = std::max(dmax, d);
    dsum += d;
  }
  const double W = double(opt.window_steps);
  const double steps_since_build = double(opt.warmup_steps + opt.window_steps);
  const double build = std::max(0.0, warmup_search[0] - warmup_search[1]);
  x.build_seconds = build;
  double delta = 0;
  if (*c.refresh == RefreshPolicy::safe) {
    x.expected_refreshes = W * 2 * dmax / (steps_since_build * c.skin);
    delta = (x.expected_refreshes - double(x.refreshes)) * build;
  } else {
    x.expected_refreshes = W * dsum / (steps_since_build * 0.75 * c.skin);
    delta = (x.expected_refreshes - double(x.refreshed_particles)) * build / double(nf0);
  }
  // Never below the window's steady cost (a plain step's search time per step).
  const double floor_s = std::min(x.tau_s, warmup_search[1] * W);
  x.tau_s_amortized = std::max(floor_s, x.tau_s + delta);
  x.tau_tot_amortized = x.tau_tot + (x.tau_s_amortized - x.tau_s);
}

// Longer audits than the timed window (untimed; the measurement is already taken): the
// paper's policy misses pairs only once lists have aged by about a skin's travel.
template <int Dim>
void finish_audit(Measurement& x, Solver<Dim, double>& solver, const Auditor<Dim>& auditor,
                  const StudyConfiguration& c, int audit_steps) {
  for (int s = 0; s < audit_steps; ++s)
    solver.step();
  if (auditor.spurious != 0) {
    throw Error("study audit: " + c.label() + " returned " + std::to_string(auditor.spurious) +
                " pairs beyond the cut-off (a search bug)");
  }
  x.missed_pairs = auditor.missed;
  x.audited_pairs = auditor.audited;
  solver.set_search_observer({});
}

}  // namespace

template <int Dim>
Measurement measure(const StudySetup& setup, const StudyConfiguration& c, const WindowState& window,
                    MeasurementKey key) {
  const StudyOptions& opt = setup.options;
  const bool brute = c.method == Method::brute_force;
  auto solver = make_case_solver<Dim>(c.apply(setup.run));  // on run.threads
  {
    std::istringstream in(brute ? window.at_measure : window.at_start, std::ios::binary);
    solver->restore_state(in);
  }
  const auto pos0 = fluid_positions(*solver);
  const auto warmup_search =
      brute ? std::array<double, 2>{0, 0} : warm_up(*solver, opt.warmup_steps);
  std::optional<Auditor<Dim>> auditor;
  if (opt.audit && key.repeat == 0 && !brute) {
    auditor.emplace(2 * setup.run.smoothing_length(), opt.advance_threads);
    solver->set_search_observer(
        [&auditor](const Positions<Dim, double>& p, const NeighbourList& l) { (*auditor)(p, l); });
  }
  Measurement x = measured_steps(*solver, opt.window_steps);
  x.key = key;
  if (c.refresh && opt.warmup_steps >= 2 && solver->particles().n_fluid == pos0[0].size())
    amortise<Dim>(x, c, opt, pos0, solver->particles().position, warmup_search);
  if (auditor)
    finish_audit(x, *solver, *auditor, c, opt.audit_steps);
  return x;
}

template Measurement measure<2>(const StudySetup&, const StudyConfiguration&, const WindowState&,
                                MeasurementKey);
template Measurement measure<3>(const StudySetup&, const StudyConfiguration&, const WindowState&,
                                MeasurementKey);

}  // namespace sphns::study::detail
