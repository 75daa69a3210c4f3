// Stage 3 of the study: the measurements as rows of study.csv (medians over the repeats, ratios
// to brute force, the "all windows" rows).
#include <algorithm>
#include <string>

#include "sphns/core/error.hpp"
#include "stages.hpp"

namespace sphns::study::detail {

MeasurementTable::MeasurementTable(std::size_t windows, std::size_t configurations, int repeats)
    : windows_(windows),
      configurations_(configurations),
      repeats_(repeats),
      cells_(windows * configurations * static_cast<std::size_t>(repeats)) {}

std::size_t MeasurementTable::index(const MeasurementKey& key) const {
  return (key.window * configurations_ + key.configuration) * static_cast<std::size_t>(repeats_) +
         static_cast<std::size_t>(key.repeat);
}

void MeasurementTable::add(const Measurement& m) {
  cells_.at(index(m.key)) = m;
}

bool MeasurementTable::has(const MeasurementKey& key) const {
  return cells_.at(index(key)).has_value();
}

std::vector<const Measurement*> MeasurementTable::repeats(std::size_t window,
                                                          std::size_t configuration) const {
  std::vector<const Measurement*> out;
  for (int rep = 0; rep < repeats_; ++rep) {
    const auto& cell = cells_.at(index({rep, window, configuration}));
    if (!cell)
      throw Error("study: measurement missing when aggregating (an internal error)");
    out.push_back(&*cell);
  }
  return out;
}

namespace {

// One configuration in one window: medians over the repeats; counters from the first repeat
// (the audited one).
StudyRow window_row(const std::vector<const Measurement*>& v, const StudyConfiguration& config,
                    std::size_t w, const WindowState& window, const StudyOptions& opt) {
  StudyRow r;
  r.window = std::to_string(w);
  r.window_start = window.measured;
  r.steps = static_cast<std::uint64_t>(opt.window_steps);
  r.config = config;
  std::vector<double> s, t, sa, ta, b;
  for (const Measurement* x : v) {
    s.push_back(x->tau_s);
    t.push_back(x->tau_tot);
    sa.push_back(x->tau_s_amortized);
    ta.push_back(x->tau_tot_amortized);
    b.push_back(x->build_seconds);
  }
  r.tau_s = median(s);
  r.tau_tot = median(t);
  r.tau_s_amortized = median(sa);
  r.tau_tot_amortized = median(ta);
  r.build_seconds = median(b);
  const auto [lo, hi] = std::minmax_element(s.begin(), s.end());
  r.tau_s_spread = r.tau_s > 0 ? (*hi - *lo) / r.tau_s : 0.0;
  r.repeats = static_cast<int>(v.size());
  const Measurement& first = *v.front();
  r.expected_refreshes = first.expected_refreshes;
  r.searches = first.searches;
  r.refreshes = first.refreshes;
  r.refreshed_particles = first.refreshed_particles;
  r.distance_evaluations = first.distance_evaluations;
  r.axis_tests = first.axis_tests;
  r.filled_cells = static_cast<std::size_t>(first.filled_cells);
  r.grid_cells = static_cast<std::size_t>(first.grid_cells);
  r.pairs = first.pairs;
  r.missed_pairs = first.missed_pairs;
  r.audited_pairs = first.audited_pairs;
  if (config.method == Method::brute_force && opt.audit)
    r.missed_pairs = 0;  // the reference itself
  return r;
}

// Adds window w's row of one configuration to its "all" row (the times are summed apart).
void add_to_all(StudyRow& a, const StudyRow& r, std::size_t w) {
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
}

// The sums over the windows of the medians and their ratios to brute force (row 0).
struct Sums {
  std::vector<double> s, tot, s_amortized, tot_amortized;
  explicit Sums(std::size_t n) : s(n, 0), tot(n, 0), s_amortized(n, 0), tot_amortized(n, 0) {}
  void add(std::size_t ci, const StudyRow& r) {
    s[ci] += r.tau_s;
    tot[ci] += r.tau_tot;
    s_amortized[ci] += r.tau_s_amortized;
    tot_amortized[ci] += r.tau_tot_amortized;
  }
  void write(std::vector<StudyRow>& all) const {
    for (std::size_t ci = 0; ci < all.size(); ++ci) {
      all[ci].tau_s = s[ci];
      all[ci].tau_tot = tot[ci];
      all[ci].tau_s_ratio = s[ci] / s[0];
      all[ci].tau_tot_ratio = tot[ci] / tot[0];
      all[ci].tau_s_amortized = s_amortized[ci];
      all[ci].tau_tot_amortized = tot_amortized[ci];
      all[ci].tau_s_amortized_ratio = s_amortized[ci] / s[0];
      all[ci].tau_tot_amortized_ratio = tot_amortized[ci] / tot[0];
    }
  }
};

}  // namespace

std::vector<StudyRow> aggregate(const MeasurementTable& table,
                                std::span<const StudyConfiguration> grid, const AdvancedFlow& flow,
                                const StudyOptions& options) {
  const std::size_t nc = grid.size();
  std::vector<StudyRow> rows;
  std::vector<StudyRow> all(nc);
  Sums sums(nc);
  for (std::size_t w = 0; w < table.windows(); ++w) {
    std::vector<StudyRow> wr;
    for (std::size_t ci = 0; ci < nc; ++ci)
      wr.push_back(window_row(table.repeats(w, ci), grid[ci], w, flow.windows[w], options));
    for (std::size_t ci = 0; ci < nc; ++ci) {
      wr[ci].tau_s_ratio = wr[ci].tau_s / wr[0].tau_s;
      wr[ci].tau_tot_ratio = wr[ci].tau_tot / wr[0].tau_tot;
      wr[ci].tau_s_amortized_ratio = wr[ci].tau_s_amortized / wr[0].tau_s;
      wr[ci].tau_tot_amortized_ratio = wr[ci].tau_tot_amortized / wr[0].tau_tot;
      add_to_all(all[ci], wr[ci], w);
      sums.add(ci, wr[ci]);
    }
    rows.insert(rows.end(), wr.begin(), wr.end());
  }
  sums.write(all);
  rows.insert(rows.end(), all.begin(), all.end());
  return rows;
}

}  // namespace sphns::study::detail
