// `sphns study`: the measurements (windows, interleaved repeats, audit) and the report.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <numeric>
#include <ostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sphns/core/error.hpp"
#include "sphns/core/utc_time.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/simd.hpp"
#include "sphns/sph/run.hpp"
#include "sphns/study/study.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace sphns::study {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string duration(double s) {
  if (!std::isfinite(s) || s < 0)
    return "?";
  const long t = std::lround(s);
  std::ostringstream o;
  if (t >= 60)
    o << t / 60 << "m" << std::setw(2) << std::setfill('0');
  o << t % 60 << "s";
  return o.str();
}

std::string fmt(double v, int precision = 3) {
  if (!std::isfinite(v))
    return "-";
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v))
    return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << v;
  return s.str();
}

void set_threads(int n) {
#ifdef _OPENMP
  static const int default_threads = omp_get_max_threads();
  omp_set_num_threads(n > 0 ? n : default_threads);
#else
  (void)n;
#endif
}

std::string first_line_of(const char* path, const std::string& prefix) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) {
        std::string v = line.substr(colon + 1);
        while (!v.empty() && v.front() == ' ')
          v.erase(v.begin());
        return v;
      }
    }
  }
  return "unknown";
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  double a = 0, b = 0, c = 0;
  if (!(in >> a >> b >> c))
    return "unknown";
  return fmt(a, 3) + ", " + fmt(b, 3) + ", " + fmt(c, 3);
}

// Compares every search's list with an exact one at the same positions (the audit).
template <int Dim>
class Auditor {
 public:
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
      const auto e = exact_.neighbours(i);
      auto f = found.neighbours(i);
      if (!std::is_sorted(f.begin(), f.end())) {
        row_.assign(f.begin(), f.end());
        std::sort(row_.begin(), row_.end());
        f = row_;
      }
      // Sorted merge: entries of the exact row missing from the found row, and the converse.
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
  }
  std::uint64_t missed = 0, spurious = 0, audited = 0;

 private:
  std::unique_ptr<NeighbourSearch<Dim, double>> exact_search_;
  NeighbourList exact_;
  std::vector<Index> row_;
};

struct Sample {
  double tau_s = 0, tau_tot = 0;
  double tau_s_amortized = 0, tau_tot_amortized = 0;
  double build_seconds = 0, expected_refreshes = 0;
  std::uint64_t searches = 0, refreshes = 0, refreshed = 0, evaluations = 0, axis_tests = 0;
  std::size_t filled = 0, grid = 0;
  std::uint64_t pairs = 0;
  std::optional<std::uint64_t> missed, audited;
};

struct WindowState {
  double start = 0;        // simulated time of the window's first (warm-up) step
  double measured = 0;     // simulated time of the first measured step
  std::string at_start;    // state before the warm-up
  std::string at_measure;  // state after the warm-up (brute force starts here)
  std::size_t fluid = 0;
};

struct Cell {
  std::string label;
  std::optional<double> metres;
};

template <int Dim>
StudyReport run_dim(const StudySetup& setup, std::ostream& log, const std::string& command) {
  const auto wall0 = Clock::now();
  const std::string load_before = load_average();
  const RunConfig& base = setup.run;
  const StudyOptions& opt = setup.options;
  const fs::path dir = base.output.directory;
  prepare_output_directory(base);
  const double rc = 2 * base.smoothing_length();
  const double dt = base.time.step;
  const auto grid = make_grid(opt, rc);
  const int U = opt.warmup_steps;
  const int W = opt.window_steps;

  // 1. Advance the flow once to each window with an exact method; keep the states in memory.
  StudyReport report;
  std::vector<WindowState> windows;
  std::size_t fluid0 = 0, boundary = 0;
  {
    set_threads(opt.advance_threads);
    RunConfig adv = paper_measurement(base);
    adv.search.method = opt.advance_method;
    adv.search.cell_size = 0;
    auto solver = make_case_solver<Dim>(adv);
    fluid0 = solver->particles().n_fluid;
    boundary = solver->particles().n_boundary();
    log << "sphns study: " << Dim << "D dam break, " << fluid0 << " fluid + " << boundary
        << " boundary particles, rc = " << fmt(rc, 6) << " m, dt = " << dt << " s; " << grid.size()
        << " configurations x " << opt.windows.size() << " windows x " << opt.repeats
        << " repeats (" << U << " warm-up + " << W << " measured steps each), threads "
        << base.threads << "; output in " << dir.string() << "\n"
        << std::flush;
    const auto t0 = Clock::now();
    auto last = Clock::now();
    for (const double start : opt.windows) {
      const auto target = static_cast<std::uint64_t>(std::llround(start / dt));
      while (solver->steps() < target) {
        solver->step();
        if (since(last) > 10) {
          last = Clock::now();
          log << "sphns study: advancing with " << to_string(opt.advance_method)
              << ": t = " << fixed(solver->time(), 4) << " of " << fixed(opt.windows.back(), 4)
              << " s, " << duration(since(t0)) << "\n"
              << std::flush;
        }
      }
      WindowState w;
      w.start = solver->time();
      std::ostringstream a(std::ios::binary);
      solver->save_state(a);
      w.at_start = a.str();
      for (int s = 0; s < U; ++s)
        solver->step();
      w.measured = solver->time();
      std::ostringstream b(std::ios::binary);
      solver->save_state(b);
      w.at_measure = b.str();
      w.fluid = solver->particles().n_fluid;
      windows.push_back(std::move(w));
    }
    report.advance_seconds = since(t0);
    log << "sphns study: reached " << windows.size() << " window(s) in "
        << duration(report.advance_seconds) << "\n"
        << std::flush;
  }

  // 2. The measurements: for each repeat, each window, the configurations shuffled.
  const std::size_t nw = windows.size();
  const std::size_t nc = grid.size();
  std::vector<std::vector<std::vector<Sample>>> samples(nw, std::vector<std::vector<Sample>>(nc));
  std::mt19937_64 rng(opt.seed);
  const std::size_t total = nw * nc * static_cast<std::size_t>(opt.repeats);
  std::size_t done = 0;
  const auto measure0 = Clock::now();
  for (int rep = 0; rep < opt.repeats; ++rep) {
    for (std::size_t w = 0; w < nw; ++w) {
      std::vector<std::size_t> order(nc);
      std::iota(order.begin(), order.end(), std::size_t{0});
      std::shuffle(order.begin(), order.end(), rng);
      for (const std::size_t ci : order) {
        const StudyConfiguration& c = grid[ci];
        const bool brute = c.method == Method::brute_force;
        const bool audit = opt.audit && rep == 0 && !brute;
        auto solver = make_case_solver<Dim>(c.apply(base));
        {
          std::istringstream in(brute ? windows[w].at_measure : windows[w].at_start,
                                std::ios::binary);
          solver->restore_state(in);
        }
        set_threads(base.threads);
        // The warm-up: step 1 builds the search structures (lists, grid), step 2 is a plain
        // step; their difference is the build cost used by the amortisation below.
        std::array<std::vector<double>, Dim> pos0;
        const std::size_t nf0 = solver->particles().n_fluid;
        for (int k = 0; k < Dim; ++k) {
          const auto& x = solver->particles().position[k];
          pos0[k].assign(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(nf0));
        }
        double first_step_s = 0, second_step_s = 0;
        if (!brute) {
          for (int s = 0; s < U; ++s) {
            const double before = solver->timers().search;
            solver->step();
            const double d = solver->timers().search - before;
            if (s == 0)
              first_step_s = d;
            if (s == 1)
              second_step_s = d;
          }
        }
        std::optional<Auditor<Dim>> auditor;
        if (audit) {
          auditor.emplace(rc, opt.advance_threads);
          solver->set_search_observer(
              [&auditor, &opt, &base](const Positions<Dim, double>& p, const NeighbourList& l) {
                set_threads(opt.advance_threads);
                (*auditor)(p, l);
                set_threads(base.threads);
              });
        }
        const SearchStats st0 = solver->search().stats();
        const SolverTimers tm0 = solver->timers();
        for (int s = 0; s < W; ++s)
          solver->step();
        const SearchStats& st = solver->search().stats();
        const SolverTimers& tm = solver->timers();
        Sample x;
        x.tau_s = tm.search - tm0.search;
        x.tau_tot = tm.total - tm0.total;
        x.searches = st.searches - st0.searches;
        x.refreshes = st.full_rebuilds - st0.full_rebuilds;
        x.refreshed = st.refreshed_particles - st0.refreshed_particles;
        x.evaluations = st.distance_evaluations - st0.distance_evaluations;
        x.axis_tests = st.axis_tests - st0.axis_tests;
        x.filled = st.filled_cells;
        x.grid = st.grid_cells;
        x.pairs = solver->last_pair_count();
        x.tau_s_amortized = x.tau_s;
        x.tau_tot_amortized = x.tau_tot;
        if (c.refresh && U >= 2 && solver->particles().n_fluid == nf0) {
          // Amortisation (docs/study.md): a restored Verlet configuration has fresh lists at the
          // window's start, so a window shorter than the rebuild interval sees too few refreshes
          // (none at all for large skins). The refresh rate a long run would have at this moment
          // of the flow follows from the displacements since the build (at the start of the
          // warm-up, U + W steps ago), assumed to grow linearly: safe rebuilds all lists when
          // 2 max|dr| reaches the skin; the paper's Eq. 3 refreshes particle i after a path of
          // 0.75 skin. The window's time is corrected by (expected - observed) refreshes times
          // the build cost (whole build for safe; per particle for paper).
          double dmax = 0, dsum = 0;
          const auto& p = solver->particles().position;
          for (std::size_t i = 0; i < nf0; ++i) {
            double d2 = 0;
            for (int k = 0; k < Dim; ++k)
              d2 += (p[k][i] - pos0[k][i]) * (p[k][i] - pos0[k][i]);
            const double d = std::sqrt(d2);
            dmax = std::max(dmax, d);
            dsum += d;
          }
          const double steps_since_build = double(U + W);
          const double build = std::max(0.0, first_step_s - second_step_s);
          x.build_seconds = build;
          double delta = 0;
          if (*c.refresh == RefreshPolicy::safe) {
            x.expected_refreshes = double(W) * 2 * dmax / (steps_since_build * c.skin);
            delta = (x.expected_refreshes - double(x.refreshes)) * build;
          } else {
            x.expected_refreshes = double(W) * dsum / (steps_since_build * 0.75 * c.skin);
            delta = (x.expected_refreshes - double(x.refreshed)) * build / double(nf0);
          }
          // Never below the window's steady cost (a plain step's search time per step).
          const double floor_s = std::min(x.tau_s, second_step_s * double(W));
          x.tau_s_amortized = std::max(floor_s, x.tau_s + delta);
          x.tau_tot_amortized = x.tau_tot + (x.tau_s_amortized - x.tau_s);
        }
        if (auditor) {
          // Longer audits than the timed window (untimed; the sample is already taken): the
          // paper's policy misses pairs only once lists have aged by about a skin's travel.
          for (int s = 0; s < opt.audit_steps; ++s)
            solver->step();
          if (auditor->spurious != 0) {
            throw Error("study audit: " + c.label() + " returned " +
                        std::to_string(auditor->spurious) +
                        " pairs beyond the cut-off (a search bug)");
          }
          x.missed = auditor->missed;
          x.audited = auditor->audited;
          solver->set_search_observer({});
        }
        samples[w][ci].push_back(x);
        ++done;
        const double elapsed = since(measure0);
        const double eta = elapsed / double(done) * double(total - done);
        log << "sphns study: [" << done << "/" << total << "] rep " << rep + 1 << "/" << opt.repeats
            << " window " << w << " (t = " << fixed(windows[w].measured, 4) << " s) " << c.label()
            << ": tau_s " << fmt(x.tau_s, 4) << " s, tau_tot " << fmt(x.tau_tot, 4) << " s";
        if (x.missed)
          log << ", missed " << *x.missed;
        log << "  [" << duration(elapsed) << ", ETA " << duration(eta) << "]\n" << std::flush;
      }
    }
  }
  report.measurements = done;

  // 3. Rows: medians per window, then the sums over windows ("all").
  std::vector<StudyRow> rows;
  std::vector<StudyRow> all(nc);
  std::vector<double> all_s(nc, 0), all_tot(nc, 0), all_sa(nc, 0), all_ta(nc, 0);
  for (std::size_t w = 0; w < nw; ++w) {
    std::vector<StudyRow> wr(nc);
    for (std::size_t ci = 0; ci < nc; ++ci) {
      const auto& v = samples[w][ci];
      StudyRow& r = wr[ci];
      r.window = std::to_string(w);
      r.window_start = windows[w].measured;
      r.steps = static_cast<std::uint64_t>(W);
      r.config = grid[ci];
      std::vector<double> s, t, sa, ta, b;
      for (const auto& x : v) {
        s.push_back(x.tau_s);
        t.push_back(x.tau_tot);
        sa.push_back(x.tau_s_amortized);
        ta.push_back(x.tau_tot_amortized);
        b.push_back(x.build_seconds);
      }
      r.tau_s = median(s);
      r.tau_tot = median(t);
      r.tau_s_amortized = median(sa);
      r.tau_tot_amortized = median(ta);
      r.build_seconds = median(b);
      r.expected_refreshes = v.front().expected_refreshes;
      const auto [lo, hi] = std::minmax_element(s.begin(), s.end());
      r.tau_s_spread = r.tau_s > 0 ? (*hi - *lo) / r.tau_s : 0.0;
      r.repeats = static_cast<int>(v.size());
      const Sample& first = v.front();
      r.searches = first.searches;
      r.refreshes = first.refreshes;
      r.refreshed_particles = first.refreshed;
      r.distance_evaluations = first.evaluations;
      r.axis_tests = first.axis_tests;
      r.filled_cells = first.filled;
      r.grid_cells = first.grid;
      r.pairs = first.pairs;
      r.missed_pairs = first.missed;
      r.audited_pairs = first.audited;
      if (r.config.method == Method::brute_force && opt.audit) {
        r.missed_pairs = 0;  // the reference itself
      }
    }
    for (std::size_t ci = 0; ci < nc; ++ci) {
      wr[ci].tau_s_ratio = wr[ci].tau_s / wr[0].tau_s;
      wr[ci].tau_tot_ratio = wr[ci].tau_tot / wr[0].tau_tot;
      wr[ci].tau_s_amortized_ratio = wr[ci].tau_s_amortized / wr[0].tau_s;
      wr[ci].tau_tot_amortized_ratio = wr[ci].tau_tot_amortized / wr[0].tau_tot;
      StudyRow& a = all[ci];
      const StudyRow& r = wr[ci];
      if (w == 0) {
        a = r;
        a.window = "all";
        a.window_start.reset();
        a.steps = 0;
        a.tau_s_spread = 0;
      } else {
        a.searches += r.searches;
        a.expected_refreshes += r.expected_refreshes;
        a.build_seconds += r.build_seconds;
        a.refreshes += r.refreshes;
        a.refreshed_particles += r.refreshed_particles;
        a.distance_evaluations += r.distance_evaluations;
        a.axis_tests += r.axis_tests;
        a.filled_cells = std::max(a.filled_cells, r.filled_cells);
        a.grid_cells = std::max(a.grid_cells, r.grid_cells);
        a.pairs = r.pairs;
        if (a.missed_pairs && r.missed_pairs)
          *a.missed_pairs += *r.missed_pairs;
        if (a.audited_pairs && r.audited_pairs)
          *a.audited_pairs += *r.audited_pairs;
      }
      a.steps += r.steps;
      a.tau_s_spread = std::max(a.tau_s_spread, r.tau_s_spread);
      all_s[ci] += r.tau_s;
      all_tot[ci] += r.tau_tot;
      all_sa[ci] += r.tau_s_amortized;
      all_ta[ci] += r.tau_tot_amortized;
    }
    rows.insert(rows.end(), wr.begin(), wr.end());
  }
  for (std::size_t ci = 0; ci < nc; ++ci) {
    all[ci].tau_s = all_s[ci];
    all[ci].tau_tot = all_tot[ci];
    all[ci].tau_s_ratio = all_s[ci] / all_s[0];
    all[ci].tau_tot_ratio = all_tot[ci] / all_tot[0];
    all[ci].tau_s_amortized = all_sa[ci];
    all[ci].tau_tot_amortized = all_ta[ci];
    all[ci].tau_s_amortized_ratio = all_sa[ci] / all_s[0];
    all[ci].tau_tot_amortized_ratio = all_ta[ci] / all_tot[0];
  }
  rows.insert(rows.end(), all.begin(), all.end());
  report.rows = rows;
  report.wall_seconds = since(wall0);

  // 4. Files: written to temporary names and renamed, so a failure leaves no partial output.
  auto write_file = [&](const std::string& name, const std::string& text) {
    const fs::path tmp = dir / (name + ".tmp");
    {
      std::ofstream o(tmp, std::ios::binary);
      if (!o)
        throw InvalidInput("cannot write " + tmp.string());
      o << text;
      if (!o)
        throw InvalidInput("write failed: " + tmp.string());
    }
    fs::rename(tmp, dir / name);
  };
  {
    std::ostringstream csv;
    write_csv(csv, rows);
    write_file("study.csv", csv.str());
  }

  // study.md, from the numbers.
  std::ostringstream md;
  const std::string marker =
      "<!-- discussion: text below this line is written by hand and kept when sphns study "
      "rewrites this file -->";
  std::string kept;
  {
    std::ifstream old(dir / "study.md");
    if (old) {
      std::stringstream b;
      b << old.rdbuf();
      const std::string text = b.str();
      const auto at = text.find(marker);
      if (at != std::string::npos)
        kept = text.substr(at + marker.size());
    }
  }
  const StudyRow* brute_all = &all[0];
  std::vector<std::size_t> paper_idx;
  for (std::size_t ci = 0; ci < nc; ++ci) {
    if (grid[ci].paper)
      paper_idx.push_back(ci);
  }
  auto best_by = [&](auto key, std::optional<RefreshPolicy> policy) {
    std::size_t best = 0;
    double v = std::numeric_limits<double>::infinity();
    for (const std::size_t ci : paper_idx) {
      if (policy && grid[ci].refresh && *grid[ci].refresh != *policy)
        continue;
      const double x = key(all[ci]);
      if (x < v) {
        v = x;
        best = ci;
      }
    }
    return best;
  };
  const auto by_tot_measured = [](const StudyRow& r) { return r.tau_tot_ratio; };
  const auto by_s_measured = [](const StudyRow& r) { return r.tau_s_ratio; };
  const auto by_tot = [](const StudyRow& r) { return r.tau_tot_amortized_ratio; };
  const auto by_s = [](const StudyRow& r) { return r.tau_s_amortized_ratio; };

  md << "# The sensitivity study (SPEC 1.6; the paper's Section 4, Figs. 13 and 14)\n\n"
     << "Written by `sphns study` from the measured numbers (" << utc_now()
     << "). Plots: `python3 scripts/plot_study.py " << dir.string()
     << "` makes `fig13.png` and `fig14.png` from `study.csv`.\n\n";
  md << "## The run\n\n"
     << "- Command: `" << command << "`" << (opt.quick ? " (quick mode: a coarse case for CI)" : "")
     << "\n"
     << "- Machine: " << first_line_of("/proc/cpuinfo", "model name") << ", "
     << std::thread::hardware_concurrency() << " logical cores, SIMD target " << simd_target()
     << "; load average before " << load_before << ", after " << load_average() << "\n"
     << "- Case: " << Dim << "D dam break, " << fluid0 << " fluid + " << boundary
     << " boundary particles, d0 = " << base.geometry.spacing << " m, rc = " << fmt(rc, 6)
     << " m, dt = " << dt << " s; " << base.threads << " thread(s) for the measured runs\n"
     << "- Windows (simulated time of the first measured step; fluid particles):";
  for (std::size_t w = 0; w < nw; ++w) {
    md << (w ? "; " : " ") << "#" << w << " t = " << fixed(windows[w].measured, 4) << " s ("
       << windows[w].fluid << ")";
  }
  md << ". Each configuration restores the state at the window's start, runs " << U
     << " unmeasured warm-up steps and " << W
     << " measured steps (2 searches per step); brute force restores the state after the "
        "warm-up and measures the same "
     << W << " steps.\n"
     << "- " << nc << " configurations (" << paper_idx.size() << " of the paper's methods"
     << (opt.fast ? " + sorted-cells" : "") << ") x " << nw << " windows x " << opt.repeats
     << " repeats = " << done
     << " measurements, interleaved (each repeat and window in a "
        "shuffled order, seed "
     << opt.seed
     << "); times are medians over the repeats, and the \"all windows\" numbers "
        "are sums of the windows' medians.\n"
     << "- Wall time: " << duration(report.wall_seconds) << " (advancing the flow to the windows "
     << duration(report.advance_seconds) << ", measuring " << duration(since(measure0)) << ").\n"
     << "- Brute force over all windows: tau_s,b = " << fmt(brute_all->tau_s, 4)
     << " s, tau_tot,b = " << fmt(brute_all->tau_tot, 4) << " s for " << brute_all->steps
     << " steps (" << fmt(1e3 * brute_all->tau_s / double(2 * brute_all->steps), 4)
     << " ms per search).\n\n";

  md << "## The optimum against the paper's\n\n"
     << "Speed-up = tau_b / tau over all windows. The paper (Fig. 14 and its text): a tuned "
        "search is sixfold faster than brute force, optimum L_c = 0.25 m, V_skin = 0.3 rc "
        "(alpha = 1.3).\n\n"
     << "Amortised: the window's times with the Verlet refreshes a long run has at each "
        "moment of the flow (see below); measured: the windows as timed (fresh lists at each "
        "window's start).\n\n"
     << "| | method | L_c [m] | alpha | skin | refresh | tau_s/tau_s,b amortised | search "
        "speed-up | tau_tot/tau_tot,b amortised | total speed-up | tau_s/tau_s,b measured | "
        "tau_tot/tau_tot,b measured |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n"
     << "| paper | cell-verlet | 0.25 | 1.3 | 0.3 rc | paper (Eq. 3) | - | 6x | - | - | - | - "
        "|\n";
  auto opt_row = [&](const std::string& what, std::size_t ci) {
    const auto& r = all[ci];
    const auto& c = grid[ci];
    md << "| " << what << " | " << to_string(c.method) << " | "
       << (c.cell_size ? fmt(*c.cell_size, 4) + (c.cell_label != fmt(*c.cell_size, 6)
                                                     ? " (" + c.cell_label + ")"
                                                     : std::string())
                       : std::string("none"))
       << " | " << (c.method == Method::sorted_cells ? "-" : fmt(c.alpha, 3)) << " | "
       << (c.method == Method::sorted_cells ? "-" : fmt(c.alpha - 1, 3) + " rc") << " | "
       << (c.refresh ? std::string(to_string(*c.refresh)) : std::string("-")) << " | "
       << fixed(r.tau_s_amortized_ratio, 4) << " | " << fixed(1 / r.tau_s_amortized_ratio, 1)
       << "x | " << fixed(r.tau_tot_amortized_ratio, 4) << " | "
       << fixed(1 / r.tau_tot_amortized_ratio, 1) << "x | " << fixed(r.tau_s_ratio, 4) << " | "
       << fixed(r.tau_tot_ratio, 4) << " |\n";
  };
  opt_row("ours, best total time", best_by(by_tot, std::nullopt));
  opt_row("ours, best search time", best_by(by_s, std::nullopt));
  opt_row("ours, best total time as measured", best_by(by_tot_measured, std::nullopt));
  opt_row("ours, best search time as measured", best_by(by_s_measured, std::nullopt));
  for (const auto p : opt.refresh) {
    opt_row("ours, best total, refresh " + std::string(to_string(p)) + " or none",
            best_by(by_tot, p));
  }
  // The paper's optimum in our measurements, where the grid has it.
  for (std::size_t ci : paper_idx) {
    const auto& c = grid[ci];
    if (c.method == Method::cell_verlet && c.cell_size && std::abs(*c.cell_size - 0.25) < 1e-9 &&
        std::abs(c.alpha - 1.3) < 1e-9) {
      opt_row("ours at the paper's optimum", ci);
    }
  }
  if (opt.fast)
    opt_row("sorted-cells (beyond the paper)", nc - 1);
  md << "\n";

  // tau_s / tau_s,b and tau_tot / tau_tot,b tables over (L_c, alpha), one per refresh policy.
  std::vector<Cell> cells;
  std::vector<double> alphas;
  for (const std::size_t ci : paper_idx) {
    const auto& c = grid[ci];
    if (std::none_of(cells.begin(), cells.end(), [&](const Cell& x) {
          return x.metres.has_value() == c.cell_size.has_value() &&
                 (!x.metres || *x.metres == *c.cell_size);
        })) {
      cells.push_back({c.cell_size ? c.cell_label : "none", c.cell_size});
    }
    if (std::find(alphas.begin(), alphas.end(), c.alpha) == alphas.end()) {
      alphas.push_back(c.alpha);
    }
  }
  std::sort(alphas.begin(), alphas.end());
  // Cells finest first, "no cells" last (it is the limit L_c -> infinity).
  std::stable_sort(cells.begin(), cells.end(), [](const Cell& a, const Cell& b) {
    if (!a.metres || !b.metres)
      return a.metres.has_value() && !b.metres;
    return *a.metres < *b.metres;
  });
  auto lookup = [&](const Cell& cell, double alpha, RefreshPolicy p) -> const StudyRow* {
    for (const std::size_t ci : paper_idx) {
      const auto& c = grid[ci];
      if (c.alpha != alpha || c.cell_size.has_value() != cell.metres.has_value())
        continue;
      if (c.cell_size && *c.cell_size != *cell.metres)
        continue;
      if (c.refresh && *c.refresh != p)
        continue;
      return &all[ci];
    }
    return nullptr;
  };
  auto table = [&](const std::string& title, RefreshPolicy p, auto key) {
    md << "**" << title << ", refresh " << to_string(p) << "** (rows L_c, columns alpha):\n\n"
       << "| L_c [m] |";
    for (const double a : alphas)
      md << " " << fmt(a, 3) << " |";
    md << "\n|---|";
    for (std::size_t k = 0; k < alphas.size(); ++k)
      md << "---|";
    md << "\n";
    for (const auto& cell : cells) {
      md << "| " << (cell.metres ? fmt(*cell.metres, 4) : std::string("no cells"))
         << (cell.metres && cell.label != fmt(*cell.metres, 6) ? " (" + cell.label + ")" : "")
         << " |";
      for (const double a : alphas) {
        const StudyRow* r = lookup(cell, a, p);
        md << " " << (r ? fixed(key(*r), 4) : std::string("-")) << " |";
      }
      md << "\n";
    }
    md << "\n";
  };
  md << "## tau_s / tau_s,b (the analogue of Fig. 14), all windows\n\n";
  for (const auto p : opt.refresh)
    table("tau_s / tau_s,b amortised", p, by_s);
  for (const auto p : opt.refresh)
    table("tau_s / tau_s,b as measured", p, by_s_measured);
  md << "## tau_tot / tau_tot,b (the analogue of Fig. 13), all windows\n\n";
  for (const auto p : opt.refresh)
    table("tau_tot / tau_tot,b amortised", p, by_tot);
  for (const auto p : opt.refresh)
    table("tau_tot / tau_tot,b as measured", p, by_tot_measured);

  // Two local minima?
  md << "## Does tau_s(L_c, V_skin) show the paper's two local minima?\n\n"
     << "Local minima of tau_s / tau_s,b (amortised, then as measured) over the grid (L_c finest "
        "to coarsest, then no cells; "
        "alpha ascending), each strictly below its (up to 4) grid neighbours; the margin is how "
        "far (relative) the nearest neighbour lies above it. A minimum with a margin smaller "
        "than the repeat spread (tau_s_spread in the CSV) is within the noise.\n\n";
  for (int amortised = 1; amortised >= 0; --amortised)
    for (const auto p : opt.refresh) {
      std::vector<std::vector<double>> v(cells.size(), std::vector<double>(alphas.size(), NAN));
      std::vector<std::vector<double>> spread(cells.size(), std::vector<double>(alphas.size(), 0));
      for (std::size_t i = 0; i < cells.size(); ++i) {
        for (std::size_t j = 0; j < alphas.size(); ++j) {
          if (const StudyRow* r = lookup(cells[i], alphas[j], p)) {
            v[i][j] = amortised ? r->tau_s_amortized_ratio : r->tau_s_ratio;
            spread[i][j] = r->tau_s_spread;
          }
        }
      }
      const auto minima = local_minima(v);
      std::size_t significant = 0;
      for (const auto& m : minima) {
        if (m.margin > std::max(0.02, spread[m.i][m.j]))
          ++significant;
      }
      md << "- " << (amortised ? "amortised" : "as measured") << ", refresh " << to_string(p)
         << ": " << minima.size() << " local minim" << (minima.size() == 1 ? "um" : "a") << ", "
         << significant << " above the noise (margin > max(2%, spread)):";
      for (const auto& m : minima) {
        md << " (L_c = " << (cells[m.i].metres ? cells[m.i].label : "none")
           << ", alpha = " << fmt(alphas[m.j], 3) << ": " << fixed(m.value, 4) << ", margin "
           << fixed(100 * m.margin, 1) << "%)";
      }
      md << ". "
         << (significant == 2   ? "Two local minima, as the paper says."
             : significant > 2  ? "More than two: the surface is rougher than the paper's."
             : significant == 1 ? "One minimum only: not the paper's two."
                                : "No clear minimum.")
         << "\n";
    }
  md << "\n";

  // Per window.
  md << "## Per window\n\n"
     << "| window | t [s] | tau_s,b per step [s] | filled cells (L_c = 0.25 m or nearest) | best "
        "paper configuration (tau_s, amortised) | tau_s/tau_s,b | best (tau_tot, amortised) | "
        "tau_tot/tau_tot,b |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (std::size_t w = 0; w < nw; ++w) {
    const StudyRow* row0 = &rows[w * nc];
    std::size_t bs = 0, bt = 0;
    double vs = 1e300, vt = 1e300;
    std::size_t filled = 0;
    double best_gap = 1e300;
    for (const std::size_t ci : paper_idx) {
      const auto& r = row0[ci];
      if (r.tau_s_amortized_ratio < vs) {
        vs = r.tau_s_amortized_ratio;
        bs = ci;
      }
      if (r.tau_tot_amortized_ratio < vt) {
        vt = r.tau_tot_amortized_ratio;
        bt = ci;
      }
      if (grid[ci].method == Method::cell_list && grid[ci].cell_size &&
          std::abs(*grid[ci].cell_size - 0.25) < best_gap) {
        best_gap = std::abs(*grid[ci].cell_size - 0.25);
        filled = r.filled_cells;
      }
    }
    md << "| " << w << " | " << fixed(windows[w].measured, 4) << " | "
       << fmt(row0[0].tau_s / double(W), 4) << " | " << filled << " | " << grid[bs].label() << " | "
       << fixed(vs, 4) << " | " << grid[bt].label() << " | " << fixed(vt, 4) << " |\n";
  }
  md << "\n";

  // The audit.
  md << "## The audit: pairs missed by each refresh policy\n\n";
  if (!opt.audit) {
    md << "Not run (study.audit = false).\n\n";
  } else {
    md << "In the first repeat every search of the " << W << " measured steps";
    if (opt.audit_steps > 0)
      md << " and of " << opt.audit_steps << " further untimed steps";
    md << " (" << 2 * (W + opt.audit_steps)
       << " searches per window and configuration) was compared with an exact list (sorted-cells) "
          "at the same positions.\n\n"
       << "| refresh | configurations | with misses | missed pairs | pairs audited | worst "
          "configuration |\n|---|---|---|---|---|---|\n";
    std::map<std::string, std::vector<std::size_t>> groups;
    for (std::size_t ci = 1; ci < nc; ++ci) {
      groups[grid[ci].refresh ? std::string(to_string(*grid[ci].refresh)) : "none (exact)"]
          .push_back(ci);
    }
    for (const auto& [name, members] : groups) {
      std::uint64_t missed = 0, audited = 0, worst = 0;
      std::size_t with = 0, worst_ci = members.front();
      for (const std::size_t ci : members) {
        const auto m = all[ci].missed_pairs.value_or(0);
        missed += m;
        audited += all[ci].audited_pairs.value_or(0);
        if (m > 0)
          ++with;
        if (m > worst) {
          worst = m;
          worst_ci = ci;
        }
      }
      md << "| " << name << " | " << members.size() << " | " << with << " | " << missed << " | "
         << audited << " | "
         << (worst > 0 ? grid[worst_ci].label() + " (" + std::to_string(worst) + ")"
                       : std::string("-"))
         << " |\n";
    }
    md << "\n";
  }
  md << "## Plots\n\n![Fig. 13 analogue](fig13.png)\n\n![Fig. 14 analogue](fig14.png)\n\n";
  md << marker << kept;
  if (kept.empty())
    md << "\n";
  write_file("study.md", md.str());

  log << "sphns study: done in " << duration(since(wall0)) << "; wrote "
      << (dir / "study.csv").string() << " and " << (dir / "study.md").string() << "\n";
  return report;
}

}  // namespace

StudyReport run_study(const StudySetup& setup, std::ostream& log, const std::string& command) {
  setup.run.validate();
  setup.options.validate();
  if (setup.run.dimension == 2)
    return run_dim<2>(setup, log, command);
  return run_dim<3>(setup, log, command);
}

}  // namespace sphns::study
