#include "sphns/search/auto_tuned.hpp"

#include <chrono>
#include <sstream>

#include "sphns/core/instantiate.hpp"
#include "sphns/core/stopwatch.hpp"
#include "sphns/search/detail/grid_geometry.hpp"

namespace sphns {

template <int Dim, std::floating_point Real>
AutoTunedSearch<Dim, Real>::AutoTunedSearch(const SearchParams<Dim, Real>& params)
    : NeighbourSearch<Dim, Real>(params) {
  const Real rc = params.radius;
  auto add = [&](Method m, double cell_ratio, double skin_ratio) {
    // A copy of the caller's parameters: the domain (box, periodic axes), list kind, threads
    // and limits are every candidate's; only method, skin, policy and cell side vary.
    SearchParams<Dim, Real> p = params;
    p.method = m;
    p.verlet.refresh = RefreshPolicy::safe;
    p.verlet.skin = static_cast<Real>(skin_ratio * double(rc));
    const double reach = double(rc) * (1 + skin_ratio);
    p.grid.cell_size = static_cast<Real>(cell_ratio * reach);
    std::ostringstream name;
    name.precision(4);
    name << to_string(m) << " cell=" << double(p.grid.cell_size);
    if (skin_ratio > 0)
      name << " skin=" << double(p.verlet.skin);
    candidates_.push_back({name.str(), make_search(p), 0, p});
  };
  add(Method::sorted_cells, 1.0, 0);
  add(Method::sorted_cells, 0.5, 0);
  for (double skin : {0.05, 0.1, 0.2, 0.3})
    add(Method::sorted_verlet, 1.0, skin);
  add(Method::cell_list, 1.0, 0);
  round_costs_.assign(candidates_.size(), 0);
}

template <int Dim, std::floating_point Real>
void AutoTunedSearch<Dim, Real>::switch_to(std::size_t candidate) {
  current_ = candidate;
  candidates_[current_].search->invalidate();
  served_ = 0;
  spent_ = 0;
}

template <int Dim, std::floating_point Real>
void AutoTunedSearch<Dim, Real>::invalidate() {
  for (auto& c : candidates_)
    c.search->invalidate();
}

template <int Dim, std::floating_point Real>
double AutoTunedSearch<Dim, Real>::cell_side() const noexcept {
  return candidates_[current_].search->cell_side();
}

template <int Dim, std::floating_point Real>
std::string AutoTunedSearch<Dim, Real>::choice() const {
  return have_choice_ ? candidates_[chosen_].name : std::string("trial");
}

namespace {
// Adds to `stats` one search served by a candidate whose counters went from `before` to
// `after`; the gauges are the candidate's, the bytes those of every candidate.
template <typename Candidates>
void count_search(SearchStats& stats, const SearchStats& before, const SearchStats& after,
                  const Candidates& candidates) {
  ++stats.searches;
  stats.distance_evaluations += after.distance_evaluations - before.distance_evaluations;
  stats.full_rebuilds += after.full_rebuilds - before.full_rebuilds;
  stats.refreshed_particles += after.refreshed_particles - before.refreshed_particles;
  stats.cell_migrations += after.cell_migrations - before.cell_migrations;
  stats.grid_rebuilds += after.grid_rebuilds - before.grid_rebuilds;
  stats.axis_tests += after.axis_tests - before.axis_tests;
  stats.filled_cells = after.filled_cells;
  stats.grid_cells = after.grid_cells;
  std::size_t bytes = 0;
  for (const auto& c : candidates)
    bytes += c.search->stats().bytes;
  stats.bytes = bytes;
}

// The end of a trial round: the cheapest candidate wins unless the current choice (`chosen`,
// if `have_choice`) is within the hysteresis of it.
template <typename Decision, typename Candidates>
Decision decide(const Candidates& candidates, const std::vector<double>& costs, bool have_choice,
                std::size_t chosen, double hysteresis, std::uint64_t at_search) {
  std::size_t best = 0;
  for (std::size_t c = 1; c < candidates.size(); ++c) {
    if (costs[c] < costs[best])
      best = c;
  }
  std::ostringstream why;
  why.precision(3);
  why << candidates[best].name << " measured cheapest at " << costs[best] * 1e3 << " ms/search";
  std::size_t choose = best;
  if (have_choice && chosen != best && costs[best] > (1 - hysteresis) * costs[chosen]) {
    choose = chosen;
    why << "; kept " << candidates[chosen].name << " at " << costs[chosen] * 1e3
        << " ms/search (within the " << hysteresis * 100 << "% hysteresis)";
  } else if (have_choice && chosen != best) {
    why << "; switched from " << candidates[chosen].name;
  }
  return Decision{at_search, costs, choose, why.str()};
}
}  // namespace

template <int Dim, std::floating_point Real>
void AutoTunedSearch<Dim, Real>::find_neighbours(const Positions<Dim, Real>& positions,
                                                 NeighbourList& out) {
  detail::check_radii(positions, this->params_);  // refused: not every candidate takes radii
  if (!primed_) {
    // One unmeasured search per candidate at the start of a round: their buffers are
    // allocated and touched (first-touch page faults cost ~10 us per page here,
    // docs/performance.md) before anything is timed. switch_to() then invalidates, so a Verlet
    // candidate's build is still measured.
    for (auto& c : candidates_)
      c.search->find_neighbours(positions, out);
    primed_ = true;
    switch_to(current_);
  }
  auto& candidate = candidates_[current_];
  const auto before = candidate.search->stats();
  const Stopwatch search_time;
  candidate.search->find_neighbours(positions, out);
  const double dt = search_time.seconds();
  count_search(this->stats_, before, candidate.search->stats(), candidates_);

  ++served_;
  spent_ += dt;
  const auto& tuner = this->params_.tuner;
  if (trial_) {
    if (served_ < tuner.trial_searches)
      return;
    round_costs_[current_] = spent_ / served_;
    candidate.last_cost = round_costs_[current_];
    if (current_ + 1 < candidates_.size()) {
      switch_to(current_ + 1);
      return;
    }
    decisions_.push_back(decide<Decision>(candidates_, round_costs_, have_choice_, chosen_,
                                          tuner.hysteresis, this->stats_.searches));
    chosen_ = decisions_.back().chosen;
    have_choice_ = true;
    trial_ = false;
    // Free the memory of the candidates not chosen until the next round.
    for (std::size_t c = 0; c < candidates_.size(); ++c) {
      if (c != chosen_)
        candidates_[c].search = make_search(candidates_[c].params);
    }
    switch_to(chosen_);
    return;
  }
  if (served_ >= tuner.exploit_searches) {
    trial_ = true;
    primed_ = false;
    switch_to(0);
  }
}

#define SPHNS_INST(D, R) template class AutoTunedSearch<D, R>;
SPHNS_INSTANTIATE_DIM_REAL(SPHNS_INST)
#undef SPHNS_INST

}  // namespace sphns
