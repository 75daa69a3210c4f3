// The study's --quick defaults, configuration grid, CSV writer and small numerical helpers (the
// options and their keys: src/run/study_options.cpp).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "sphns/core/error.hpp"
#include "sphns/core/text.hpp"
#include "sphns/study/study.hpp"

namespace sphns::study {

StudyOptions quick_options() {
  StudyOptions o;
  using K = CellSizeSpec::Kind;
  o.windows = {0.0, 0.01};
  o.window_steps = 3;
  o.warmup_steps = 2;
  o.repeats = 2;
  o.cell_sizes = {{K::none, 0}, {K::rc, 0}, {K::metres, 0.8}};
  o.alphas = {1.0, 1.3};
  o.quick = true;
  return o;
}

std::vector<std::string> quick_run_overrides() {
  return {"case.spacing=0.2"};
}

// ---------------------------------------------------------------------------------------------
std::string StudyConfiguration::label() const {
  std::ostringstream s;
  s << to_string(method);
  if (cell_size)
    s << " Lc=" << cell_label;
  if (method != Method::sorted_cells)
    s << " alpha=" << significant(alpha, 6);
  if (refresh)
    s << " " << to_string(*refresh);
  return s.str();
}

RunConfig StudyConfiguration::apply(const RunConfig& base) const {
  RunConfig c = base;
  c.search.method = method;
  c.search.cell_size = cell_size.value_or(0.0);
  c.search.alpha = alpha;
  if (refresh)
    c.search.refresh = *refresh;
  return paper_measurement(c);
}

RunConfig paper_measurement(RunConfig c) {
  // The paper's measurement: the search hands the solver exact lists every call (the audit
  // checks them, and tau_s includes the exact filter as in the paper), and no particle
  // reordering invalidates Verlet lists in the middle of a window.
  c.search.buffered_lists = false;
  c.sph.reorder_every = 0;
  return c;
}

std::vector<StudyConfiguration> make_grid(const StudyOptions& options, double rc) {
  std::vector<StudyConfiguration> grid;
  // Brute force first, always: it is the reference of every ratio.
  StudyConfiguration brute;
  grid.push_back(brute);

  struct Cell {
    std::optional<double> metres;
    std::string label;
  };
  std::vector<Cell> cells;
  for (const auto& spec : options.cell_sizes) {
    const auto m = spec.resolve(rc);
    const bool seen = std::any_of(cells.begin(), cells.end(), [&](const Cell& c) {
      return c.metres.has_value() == m.has_value() &&
             (!m || std::abs(*c.metres - *m) <= 1e-12 * *m);
    });
    if (!seen)
      cells.push_back({m, spec.label()});
  }
  std::stable_sort(cells.begin(), cells.end(), [](const Cell& a, const Cell& b) {
    if (!a.metres || !b.metres)
      return !a.metres && b.metres.has_value();
    return *a.metres < *b.metres;
  });
  std::vector<double> alphas = options.alphas;
  std::sort(alphas.begin(), alphas.end());
  alphas.erase(std::unique(alphas.begin(), alphas.end()), alphas.end());
  std::vector<RefreshPolicy> policies = options.refresh;
  std::sort(policies.begin(), policies.end());
  policies.erase(std::unique(policies.begin(), policies.end()), policies.end());

  for (const auto& cell : cells) {
    for (const double alpha : alphas) {
      StudyConfiguration c;
      c.cell_size = cell.metres;
      c.cell_label = cell.label;
      c.alpha = alpha;
      if (alpha <= 1.0) {
        if (!cell.metres)
          continue;  // brute force, already in
        c.method = Method::cell_list;
        grid.push_back(c);
        continue;
      }
      c.method = cell.metres ? Method::cell_verlet : Method::verlet_list;
      c.skin = (alpha - 1.0) * rc;
      for (const auto p : policies) {
        c.refresh = p;
        grid.push_back(c);
      }
    }
  }
  if (options.fast) {
    StudyConfiguration f;
    f.method = Method::sorted_cells;
    f.paper = false;
    f.cell_label = "rc/2";
    f.cell_size = rc / 2;  // sorted-cells' default side (its measured best)
    grid.push_back(f);
  }
  return grid;
}

// ---------------------------------------------------------------------------------------------
std::string csv_header() {
  return "window,window_start,steps,method,paper_method,cell_size,cell_label,alpha,skin,skin_rc,"
         "refresh,tau_s,tau_tot,tau_s_ratio,tau_tot_ratio,tau_s_spread,repeats,searches,"
         "refreshes,refreshed_particles,distance_evaluations,axis_tests,filled_cells,grid_cells,"
         "pairs,missed_pairs,audited_pairs,build_seconds,expected_refreshes,tau_s_amortized,"
         "tau_tot_amortized,tau_s_amortized_ratio,tau_tot_amortized_ratio";
}

std::string csv_line(const StudyRow& r) {
  const auto& c = r.config;
  // Times and ratios with 9 significant digits, the spread with 4, expected refreshes and the
  // skin in rc with 6; an empty field where a value does not apply.
  const auto g9 = [](double v) { return significant(v, 9, shortest(v)); };  // nan, inf as such
  const auto count = [](auto v) { return std::to_string(v); };
  const auto maybe = [&](const auto& v) { return v ? count(*v) : std::string(); };
  const bool sorted = c.method == Method::sorted_cells;
  const std::vector<std::string> fields = {
      r.window,
      r.window_start ? g9(*r.window_start) : "",
      count(r.steps),
      std::string(to_string(c.method)),
      c.paper ? "true" : "false",
      c.cell_size ? g9(*c.cell_size) : "",
      c.cell_size ? c.cell_label : "none",
      sorted ? "" : g9(c.alpha),
      sorted ? "" : g9(c.skin),
      sorted ? "" : significant(c.alpha - 1.0, 6),
      c.refresh ? std::string(to_string(*c.refresh)) : "",
      g9(r.tau_s),
      g9(r.tau_tot),
      g9(r.tau_s_ratio),
      g9(r.tau_tot_ratio),
      significant(r.tau_s_spread, 4, shortest(r.tau_s_spread)),
      count(r.repeats),
      count(r.searches),
      count(r.refreshes),
      count(r.refreshed_particles),
      count(r.distance_evaluations),
      count(r.axis_tests),
      count(r.filled_cells),
      count(r.grid_cells),
      count(r.pairs),
      maybe(r.missed_pairs),
      maybe(r.audited_pairs),
      g9(r.build_seconds),
      significant(r.expected_refreshes, 6, shortest(r.expected_refreshes)),
      g9(r.tau_s_amortized),
      g9(r.tau_tot_amortized),
      g9(r.tau_s_amortized_ratio),
      g9(r.tau_tot_amortized_ratio)};
  std::string line;
  for (const auto& f : fields) {
    if (!line.empty())
      line += ',';
    line += f;
  }
  return line;
}

void write_csv(std::ostream& out, std::span<const StudyRow> rows) {
  out << csv_header() << "\n";
  for (const auto& r : rows)
    out << csv_line(r) << "\n";
}

std::vector<LocalMinimum> local_minima(const std::vector<std::vector<double>>& v) {
  std::vector<LocalMinimum> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (std::size_t j = 0; j < v[i].size(); ++j) {
      const double x = v[i][j];
      if (!std::isfinite(x))
        continue;
      double margin = std::numeric_limits<double>::infinity();
      bool is_min = true;
      bool any = false;
      auto check = [&](std::size_t a, std::size_t b) {
        if (a >= v.size() || b >= v[a].size() || !std::isfinite(v[a][b]))
          return;
        any = true;
        if (!(v[a][b] > x))
          is_min = false;
        margin = std::min(margin, (v[a][b] - x) / x);
      };
      if (i > 0)
        check(i - 1, j);
      check(i + 1, j);
      if (j > 0)
        check(i, j - 1);
      check(i, j + 1);
      if (is_min && any)
        out.push_back({i, j, x, margin});
    }
  }
  return out;
}

}  // namespace sphns::study
