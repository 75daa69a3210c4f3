// Stage 5 of the study: study.md, written from the rows, one function per section.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "sphns/core/text.hpp"
#include "sphns/core/utc_time.hpp"
#include "sphns/search/simd.hpp"
#include "stages.hpp"

namespace sphns::study::detail {

namespace {

const std::string discussion_marker =
    "<!-- discussion: text below this line is written by hand and kept when sphns study "
    "rewrites this file -->";

using Key = double (*)(const StudyRow&);
double by_tot_measured(const StudyRow& r) {
  return r.tau_tot_ratio;
}
double by_s_measured(const StudyRow& r) {
  return r.tau_s_ratio;
}
double by_tot(const StudyRow& r) {
  return r.tau_tot_amortized_ratio;
}
double by_s(const StudyRow& r) {
  return r.tau_s_amortized_ratio;
}

// One cell size of the tables (rows L_c): its label and metres (nullopt: no cells).
struct Cell {
  std::string label;
  std::optional<double> metres;
};

// "0.104 (rc)": the metres, and the user's label where it is not the number.
std::string cell_text(double metres, const std::string& label) {
  return significant(metres, 4) +
         (label != significant(metres, 6) ? " (" + label + ")" : std::string());
}

// The grid as the tables see it: the paper's configurations over (L_c, alpha), and the rows.
class Report {
 public:
  Report(const StudySetup& setup, std::span<const StudyConfiguration> grid,
         std::span<const StudyRow> rows, const ReportFacts& facts)
      : setup_(setup),
        opt_(setup.options),
        grid_(grid),
        facts_(facts),
        window_rows_(rows.first(rows.size() - grid.size())),
        all_(rows.last(grid.size())) {
    for (std::size_t ci = 0; ci < grid_.size(); ++ci) {
      if (grid_[ci].paper)
        paper_.push_back(ci);
    }
    collect_axes();
  }

  std::string markdown(const std::string& kept) {
    title();
    the_run();
    optimum();
    ratio_tables();
    local_minima_section();
    per_window();
    audit();
    plots();
    md_ << discussion_marker << kept;
    if (kept.empty())
      md_ << "\n";
    return md_.str();
  }

 private:
  void collect_axes();
  std::size_t best_by(Key key, std::optional<RefreshPolicy> policy) const;
  const StudyRow* lookup(const Cell& cell, double alpha, RefreshPolicy p) const;
  void title();
  void the_run();
  void configurations_line();
  void optimum();
  void optimum_row(const std::string& what, std::size_t ci);
  void ratio_tables();
  void table(const std::string& title, RefreshPolicy p, Key key);
  void local_minima_section();
  void minima_line(bool amortised, RefreshPolicy p);
  void per_window();
  void audit();
  void audit_group(const std::string& name, const std::vector<std::size_t>& members);
  void plots();

  const StudySetup& setup_;
  const StudyOptions& opt_;
  std::span<const StudyConfiguration> grid_;
  const ReportFacts& facts_;
  std::span<const StudyRow> window_rows_, all_;
  std::vector<std::size_t> paper_;  // indices of the paper's configurations
  std::vector<Cell> cells_;         // finest first, no cells last
  std::vector<double> alphas_;      // ascending
  std::ostringstream md_;
};

void Report::collect_axes() {
  for (const std::size_t ci : paper_) {
    const auto& c = grid_[ci];
    if (std::none_of(cells_.begin(), cells_.end(), [&](const Cell& x) {
          return x.metres.has_value() == c.cell_size.has_value() &&
                 (!x.metres || *x.metres == *c.cell_size);
        })) {
      cells_.push_back({c.cell_size ? c.cell_label : "none", c.cell_size});
    }
    if (std::find(alphas_.begin(), alphas_.end(), c.alpha) == alphas_.end())
      alphas_.push_back(c.alpha);
  }
  std::sort(alphas_.begin(), alphas_.end());
  // Cells finest first, "no cells" last (it is the limit L_c -> infinity).
  std::stable_sort(cells_.begin(), cells_.end(), [](const Cell& a, const Cell& b) {
    if (!a.metres || !b.metres)
      return a.metres.has_value() && !b.metres;
    return *a.metres < *b.metres;
  });
}

// The paper configuration with the smallest key over all windows (Verlet ones of `policy`).
std::size_t Report::best_by(Key key, std::optional<RefreshPolicy> policy) const {
  std::size_t best = 0;
  double v = std::numeric_limits<double>::infinity();
  for (const std::size_t ci : paper_) {
    if (policy && grid_[ci].refresh && *grid_[ci].refresh != *policy)
      continue;
    const double x = key(all_[ci]);
    if (x < v) {
      v = x;
      best = ci;
    }
  }
  return best;
}

const StudyRow* Report::lookup(const Cell& cell, double alpha, RefreshPolicy p) const {
  for (const std::size_t ci : paper_) {
    const auto& c = grid_[ci];
    if (c.alpha != alpha || c.cell_size.has_value() != cell.metres.has_value())
      continue;
    if (c.cell_size && *c.cell_size != *cell.metres)
      continue;
    if (c.refresh && *c.refresh != p)
      continue;
    return &all_[ci];
  }
  return nullptr;
}

void Report::title() {
  md_ << "# The sensitivity study (the paper's Section 4, Figs. 13 and 14)\n\n"
      << "Written by `sphns study` from the measured numbers (" << utc_now()
      << "). Plots: `python3 tools/sphns_tools/plot_study.py " << setup_.run.output.directory
      << "` makes `fig13.png` and `fig14.png` from `study.csv`.\n\n";
}

void Report::the_run() {
  const RunConfig& base = setup_.run;
  const MachineDescription& m = facts_.machine;
  const AdvancedFlow& flow = *facts_.flow;
  md_ << "## The run\n\n"
      << "- Command: `" << facts_.command << "`"
      << (facts_.quick ? " (quick mode: a coarse case for CI)" : "") << "\n"
      << "- Machine: " << m.cpu_model << ", "
      << (m.logical_cores > 0 ? std::to_string(m.logical_cores) : std::string("?"))
      << " logical cores, SIMD target " << simd_target() << "; load average before "
      << facts_.load_before << ", after " << facts_.load_after << "\n"
      << "- Case: " << facts_.dimension << "D dam break, " << flow.fluid << " fluid + "
      << flow.boundary << " boundary particles, d0 = " << base.geometry.spacing
      << " m, rc = " << significant(2 * base.smoothing_length(), 6) << " m, dt = " << base.time.step
      << " s; " << base.threads << " thread(s) for the measured runs\n"
      << "- Windows (simulated time of the first measured step; fluid particles):";
  for (std::size_t w = 0; w < flow.windows.size(); ++w) {
    md_ << (w ? "; " : " ") << "#" << w << " t = " << fixed(flow.windows[w].measured, 4) << " s ("
        << flow.windows[w].fluid << ")";
  }
  const int W = opt_.window_steps;
  md_ << ". Each configuration restores the state at the window's start, runs " << opt_.warmup_steps
      << " unmeasured warm-up steps and " << W
      << " measured steps (2 searches per step); brute force restores the state after the "
         "warm-up and measures the same "
      << W << " steps.\n";
  configurations_line();
}

void Report::configurations_line() {
  const StudyRow& brute = all_[0];
  md_ << "- " << grid_.size() << " configurations (" << paper_.size() << " of the paper's methods"
      << (opt_.fast ? " + sorted-cells" : "") << ") x " << facts_.flow->windows.size()
      << " windows x " << opt_.repeats << " repeats = " << facts_.measurements
      << " measurements, interleaved (each repeat and window in a shuffled order, seed "
      << opt_.seed
      << "); times are medians over the repeats, and the \"all windows\" numbers are sums of "
         "the windows' medians.\n";
  if (facts_.resumed > 0) {
    md_ << "- Resumed: " << facts_.resumed << " of the " << facts_.measurements
        << " measurements were taken before an interruption (from measurements.csv).\n";
  }
  md_ << "- Wall time: " << duration(facts_.wall_seconds) << " (advancing the flow to the windows "
      << duration(facts_.flow->advance_seconds) << ", measuring "
      << duration(facts_.measure_seconds) << ").\n"
      << "- Brute force over all windows: tau_s,b = " << significant(brute.tau_s, 4)
      << " s, tau_tot,b = " << significant(brute.tau_tot, 4) << " s for " << brute.steps
      << " steps (" << significant(1e3 * brute.tau_s / double(2 * brute.steps), 4)
      << " ms per search).\n\n";
}

void Report::optimum() {
  md_ << "## The optimum against the paper's\n\n"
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
  optimum_row("ours, best total time", best_by(by_tot, std::nullopt));
  optimum_row("ours, best search time", best_by(by_s, std::nullopt));
  optimum_row("ours, best total time as measured", best_by(by_tot_measured, std::nullopt));
  optimum_row("ours, best search time as measured", best_by(by_s_measured, std::nullopt));
  for (const auto p : opt_.refresh) {
    optimum_row("ours, best total, refresh " + std::string(to_string(p)) + " or none",
                best_by(by_tot, p));
  }
  // The paper's optimum in our measurements, where the grid has it.
  for (const std::size_t ci : paper_) {
    const auto& c = grid_[ci];
    if (c.method == Method::cell_verlet && c.cell_size && std::abs(*c.cell_size - 0.25) < 1e-9 &&
        std::abs(c.alpha - 1.3) < 1e-9) {
      optimum_row("ours at the paper's optimum", ci);
    }
  }
  if (opt_.fast)
    optimum_row("sorted-cells (beyond the paper)", grid_.size() - 1);
  md_ << "\n";
}

void Report::optimum_row(const std::string& what, std::size_t ci) {
  const auto& r = all_[ci];
  const auto& c = grid_[ci];
  const bool sorted = c.method == Method::sorted_cells;
  md_ << "| " << what << " | " << to_string(c.method) << " | "
      << (c.cell_size ? cell_text(*c.cell_size, c.cell_label) : std::string("none")) << " | "
      << (sorted ? "-" : significant(c.alpha, 3)) << " | "
      << (sorted ? "-" : significant(c.alpha - 1, 3) + " rc") << " | "
      << (c.refresh ? std::string(to_string(*c.refresh)) : std::string("-")) << " | "
      << fixed(r.tau_s_amortized_ratio, 4) << " | " << fixed(1 / r.tau_s_amortized_ratio, 1)
      << "x | " << fixed(r.tau_tot_amortized_ratio, 4) << " | "
      << fixed(1 / r.tau_tot_amortized_ratio, 1) << "x | " << fixed(r.tau_s_ratio, 4) << " | "
      << fixed(r.tau_tot_ratio, 4) << " |\n";
}

// tau_s / tau_s,b and tau_tot / tau_tot,b tables over (L_c, alpha), one per refresh policy.
void Report::ratio_tables() {
  md_ << "## tau_s / tau_s,b (the analogue of Fig. 14), all windows\n\n";
  for (const auto p : opt_.refresh)
    table("tau_s / tau_s,b amortised", p, by_s);
  for (const auto p : opt_.refresh)
    table("tau_s / tau_s,b as measured", p, by_s_measured);
  md_ << "## tau_tot / tau_tot,b (the analogue of Fig. 13), all windows\n\n";
  for (const auto p : opt_.refresh)
    table("tau_tot / tau_tot,b amortised", p, by_tot);
  for (const auto p : opt_.refresh)
    table("tau_tot / tau_tot,b as measured", p, by_tot_measured);
}

void Report::table(const std::string& title, RefreshPolicy p, Key key) {
  md_ << "**" << title << ", refresh " << to_string(p) << "** (rows L_c, columns alpha):\n\n"
      << "| L_c [m] |";
  for (const double a : alphas_)
    md_ << " " << significant(a, 3) << " |";
  md_ << "\n|---|";
  for (std::size_t k = 0; k < alphas_.size(); ++k)
    md_ << "---|";
  md_ << "\n";
  for (const auto& cell : cells_) {
    md_ << "| " << (cell.metres ? cell_text(*cell.metres, cell.label) : std::string("no cells"))
        << " |";
    for (const double a : alphas_) {
      const StudyRow* r = lookup(cell, a, p);
      md_ << " " << (r ? fixed(key(*r), 4) : std::string("-")) << " |";
    }
    md_ << "\n";
  }
  md_ << "\n";
}

void Report::local_minima_section() {
  md_ << "## Does tau_s(L_c, V_skin) show the paper's two local minima?\n\n"
      << "Local minima of tau_s / tau_s,b (amortised, then as measured) over the grid (L_c "
         "finest to coarsest, then no cells; alpha ascending), each strictly below its (up to 4) "
         "grid neighbours; the margin is how far (relative) the nearest neighbour lies above "
         "it. A minimum with a margin smaller than the repeat spread (tau_s_spread in the CSV) "
         "is within the noise.\n\n";
  for (const bool amortised : {true, false})
    for (const auto p : opt_.refresh)
      minima_line(amortised, p);
  md_ << "\n";
}

void Report::minima_line(bool amortised, RefreshPolicy p) {
  std::vector<std::vector<double>> v(cells_.size(), std::vector<double>(alphas_.size(), NAN));
  std::vector<std::vector<double>> spread(cells_.size(), std::vector<double>(alphas_.size(), 0));
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    for (std::size_t j = 0; j < alphas_.size(); ++j) {
      if (const StudyRow* r = lookup(cells_[i], alphas_[j], p)) {
        v[i][j] = amortised ? r->tau_s_amortized_ratio : r->tau_s_ratio;
        spread[i][j] = r->tau_s_spread;
      }
    }
  }
  const auto minima = local_minima(v);
  const auto significant_count = static_cast<std::size_t>(std::count_if(
      minima.begin(), minima.end(),
      [&](const LocalMinimum& m) { return m.margin > std::max(0.02, spread[m.i][m.j]); }));
  md_ << "- " << (amortised ? "amortised" : "as measured") << ", refresh " << to_string(p) << ": "
      << minima.size() << " local minim" << (minima.size() == 1 ? "um" : "a") << ", "
      << significant_count << " above the noise (margin > max(2%, spread)):";
  for (const auto& m : minima) {
    md_ << " (L_c = " << (cells_[m.i].metres ? cells_[m.i].label : "none")
        << ", alpha = " << significant(alphas_[m.j], 3) << ": " << fixed(m.value, 4) << ", margin "
        << fixed(100 * m.margin, 1) << "%)";
  }
  md_ << ". "
      << (significant_count == 2   ? "Two local minima, as the paper says."
          : significant_count > 2  ? "More than two: the surface is rougher than the paper's."
          : significant_count == 1 ? "One minimum only: not the paper's two."
                                   : "No clear minimum.")
      << "\n";
}

void Report::per_window() {
  md_ << "## Per window\n\n"
      << "| window | t [s] | tau_s,b per step [s] | filled cells (L_c = 0.25 m or nearest) | best "
         "paper configuration (tau_s, amortised) | tau_s/tau_s,b | best (tau_tot, amortised) | "
         "tau_tot/tau_tot,b |\n"
      << "|---|---|---|---|---|---|---|---|\n";
  const std::size_t nc = grid_.size();
  for (std::size_t w = 0; w < facts_.flow->windows.size(); ++w) {
    const std::span<const StudyRow> row = window_rows_.subspan(w * nc, nc);
    std::size_t bs = 0, bt = 0, filled = 0;
    double vs = 1e300, vt = 1e300, best_gap = 1e300;
    for (const std::size_t ci : paper_) {
      const auto& r = row[ci];
      if (r.tau_s_amortized_ratio < vs) {
        vs = r.tau_s_amortized_ratio;
        bs = ci;
      }
      if (r.tau_tot_amortized_ratio < vt) {
        vt = r.tau_tot_amortized_ratio;
        bt = ci;
      }
      if (grid_[ci].method == Method::cell_list && grid_[ci].cell_size &&
          std::abs(*grid_[ci].cell_size - 0.25) < best_gap) {
        best_gap = std::abs(*grid_[ci].cell_size - 0.25);
        filled = r.filled_cells;
      }
    }
    md_ << "| " << w << " | " << fixed(facts_.flow->windows[w].measured, 4) << " | "
        << significant(row[0].tau_s / double(opt_.window_steps), 4) << " | " << filled << " | "
        << grid_[bs].label() << " | " << fixed(vs, 4) << " | " << grid_[bt].label() << " | "
        << fixed(vt, 4) << " |\n";
  }
  md_ << "\n";
}

void Report::audit() {
  md_ << "## The audit: pairs missed by each refresh policy\n\n";
  if (!opt_.audit) {
    md_ << "Not run (study.audit = false).\n\n";
    return;
  }
  md_ << "In the first repeat every search of the " << opt_.window_steps << " measured steps";
  if (opt_.audit_steps > 0)
    md_ << " and of " << opt_.audit_steps << " further untimed steps";
  md_ << " (" << 2 * (opt_.window_steps + opt_.audit_steps)
      << " searches per window and configuration) was compared with an exact list (sorted-cells) "
         "at the same positions.\n\n"
      << "| refresh | configurations | with misses | missed pairs | pairs audited | worst "
         "configuration |\n|---|---|---|---|---|---|\n";
  std::map<std::string, std::vector<std::size_t>> groups;
  for (std::size_t ci = 1; ci < grid_.size(); ++ci) {
    groups[grid_[ci].refresh ? std::string(to_string(*grid_[ci].refresh)) : "none (exact)"]
        .push_back(ci);
  }
  for (const auto& [name, members] : groups)
    audit_group(name, members);
  md_ << "\n";
}

void Report::audit_group(const std::string& name, const std::vector<std::size_t>& members) {
  std::uint64_t missed = 0, audited = 0, worst = 0;
  std::size_t with = 0, worst_ci = members.front();
  for (const std::size_t ci : members) {
    const auto m = all_[ci].missed_pairs.value_or(0);
    missed += m;
    audited += all_[ci].audited_pairs.value_or(0);
    if (m > 0)
      ++with;
    if (m > worst) {
      worst = m;
      worst_ci = ci;
    }
  }
  md_ << "| " << name << " | " << members.size() << " | " << with << " | " << missed << " | "
      << audited << " | "
      << (worst > 0 ? grid_[worst_ci].label() + " (" + std::to_string(worst) + ")"
                    : std::string("-"))
      << " |\n";
}

// The figures only when they were made: study.md never links a missing file.
void Report::plots() {
  md_ << "## Plots\n\n";
  if (facts_.figures.made) {
    md_ << "![Fig. 13 analogue](fig13.png)\n\n![Fig. 14 analogue](fig14.png)\n\n";
    return;
  }
  md_ << "Not made: " << facts_.figures.message << ". `python3 tools/sphns_tools/plot_study.py "
      << setup_.run.output.directory
      << "` makes `fig13.png` and `fig14.png` from `study.csv` (it needs matplotlib: Debian's "
         "python3-matplotlib).\n\n";
}

}  // namespace

std::string study_markdown(const StudySetup& setup, std::span<const StudyConfiguration> grid,
                           std::span<const StudyRow> rows, const ReportFacts& facts,
                           const std::string& kept) {
  return Report(setup, grid, rows, facts).markdown(kept);
}

std::string kept_discussion(const std::string& old_markdown) {
  const auto at = old_markdown.find(discussion_marker);
  return at == std::string::npos ? std::string()
                                 : old_markdown.substr(at + discussion_marker.size());
}

}  // namespace sphns::study::detail
