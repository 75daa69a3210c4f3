// What the study relies on in the solver: the search observer (called after every search with
// the list found, its time kept out of both timers) and restarts that make every exact
// configuration see the same states.
#include <gtest/gtest.h>

#include <chrono>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sphns/run/run.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/study/study.hpp"

namespace sphns::study {
namespace {

RunConfig coarse(Method method) {
  const std::vector<std::string> o = {"case.spacing=0.25",
                                      "search.method=" + std::string(to_string(method))};
  RunConfig c = load_run_config(std::nullopt, o);
  c.threads = 1;
  return c;
}

TEST(SearchObserver, SeesEverySearchsListAndIsNotTimed) {
  auto solver = make_case_solver<2>(coarse(Method::cell_list));
  SearchParams<2, double> p;
  p.method = Method::brute_force;
  p.radius = 2 * solver->sph_params().smoothing_length;
  auto exact = make_search<2, double>(p);
  int calls = 0;
  bool equal = true;
  solver->set_search_observer([&](const Positions<2, double>& pos, const NeighbourList& found) {
    ++calls;
    NeighbourList e;
    exact->find_neighbours(pos, e);
    e.sort_rows();
    NeighbourList f = found;
    f.sort_rows();
    equal = equal && e == f;
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
  });
  const double total0 = solver->timers().total;
  const double search0 = solver->timers().search;
  const auto t0 = std::chrono::steady_clock::now();
  for (int s = 0; s < 3; ++s)
    solver->step();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(calls, 6);  // two searches per step (predictor-corrector)
  EXPECT_TRUE(equal);
  // The >= 6 x 40 ms spent in the observer are in neither timer (no absolute timing asserted:
  // what the timers gained is at most the wall time minus the observer's sleeps).
  EXPECT_LE(solver->timers().total - total0, wall - 0.24 + 1e-3);
  EXPECT_LE(solver->timers().search - search0, wall - 0.24 + 1e-3);
  solver->set_search_observer({});
  solver->step();
  EXPECT_EQ(calls, 6);
}

TEST(SearchObserver, RestoredExactConfigurationsTakeIdenticalSteps) {
  // The study's premise: one saved state, restored into solvers with different exact searches,
  // gives bit-identical trajectories.
  auto ref = make_case_solver<2>(coarse(Method::sorted_cells));
  for (int s = 0; s < 20; ++s)
    ref->step();
  std::ostringstream saved(std::ios::binary);
  ref->save_state(saved);
  std::vector<std::vector<double>> finals;
  for (const Method m : {Method::brute_force, Method::cell_list, Method::sorted_cells}) {
    auto s = make_case_solver<2>(coarse(m));
    std::istringstream in(saved.str(), std::ios::binary);
    s->restore_state(in);
    for (int k = 0; k < 5; ++k)
      s->step();
    std::vector<double> v = s->particles().position[0];
    v.insert(v.end(), s->particles().position[1].begin(), s->particles().position[1].end());
    v.insert(v.end(), s->particles().density.begin(), s->particles().density.end());
    finals.push_back(std::move(v));
  }
  EXPECT_EQ(finals[0], finals[1]);
  EXPECT_EQ(finals[0], finals[2]);
}

}  // namespace
}  // namespace sphns::study
