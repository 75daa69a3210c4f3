#pragma once
/// \file
/// Beyond the paper: the online auto-tuner (Method::auto_tune), the paper's sensitivity study
/// (Section 4) done while the simulation runs.

#include <memory>
#include <string>
#include <vector>

#include "sphns/search/neighbour_search.hpp"

namespace sphns {

/// Chooses among candidate search configurations by measuring them on the running problem.
///
/// Candidates (all exact): sorted-cells with cell side rc and rc/2; sorted-verlet (safe policy)
/// with skins 0.05, 0.1, 0.2 and 0.3 rc; the paper's sparse cell list (side rc). In a trial
/// round each candidate serves `trial_searches` consecutive searches and its cost is the mean
/// wall time per search over them (a mean, not a median, so that a Verlet candidate's rebuilds
/// are amortized over its reuses). The cheapest becomes the choice, unless the current choice is
/// within `hysteresis` of it (no flapping between near-equal candidates); it then serves
/// `exploit_searches` searches before the next round, so a flow that changes (the dam break
/// spreading into empty cells) is re-measured. A candidate taking over is invalidated first, so
/// it never reuses lists from an earlier round. The output of every search is exact whatever
/// the candidate; only row order differs between candidates (sort rows where it matters).
///
/// Between rounds only the chosen candidate keeps its memory: the others are re-created empty
/// when a round ends, and every candidate runs once unmeasured when a round starts (so that
/// allocation and first-touch page faults are not timed).
///
/// `decisions()` records every round: what was measured, what was chosen, and why.
template <int Dim, std::floating_point Real>
class AutoTunedSearch final : public NeighbourSearch<Dim, Real> {
 public:
  struct Candidate {
    std::string name;  ///< e.g. "sorted-verlet cell=0.1196 skin=0.0104"
    std::unique_ptr<NeighbourSearch<Dim, Real>> search;
    double last_cost = 0;  ///< Mean seconds per search in the last round (0: not measured).
    SearchParams<Dim, Real> params;  ///< To re-create it (its memory is freed between rounds).
  };
  struct Decision {
    std::uint64_t at_search = 0;  ///< Search count when the round ended.
    std::vector<double> costs;    ///< Mean seconds per search, per candidate.
    std::size_t chosen = 0;       ///< Index into candidates().
    std::string reason;           ///< Human-readable.
  };

  explicit AutoTunedSearch(const SearchParams<Dim, Real>& params);
  void find_neighbours(const Positions<Dim, Real>& positions, NeighbourList& out) override;
  void invalidate() override;
  [[nodiscard]] double cell_side() const noexcept override;

  [[nodiscard]] const std::vector<Candidate>& candidates() const noexcept { return candidates_; }
  [[nodiscard]] const std::vector<Decision>& decisions() const noexcept { return decisions_; }
  /// The candidate serving searches now.
  [[nodiscard]] std::size_t current() const noexcept { return current_; }
  /// The current choice by name, or "trial" before the first round ends.
  [[nodiscard]] std::string choice() const;

 private:
  void switch_to(std::size_t candidate);

  std::vector<Candidate> candidates_;
  std::vector<Decision> decisions_;
  std::size_t current_ = 0;
  std::size_t chosen_ = 0;
  bool trial_ = true;  // in a trial round
  bool have_choice_ = false;
  bool primed_ = false;  // every candidate has run once (unmeasured) in this round
  int served_ = 0;       // searches served by current_ in this phase
  double spent_ = 0;     // seconds spent by current_ in this phase
  std::vector<double> round_costs_;
};

}  // namespace sphns
