#include "run_summary.hpp"

#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "sphns/core/atomic_file.hpp"
#include "sphns/search/auto_tuned.hpp"
#include "sphns/search/simd.hpp"

namespace sphns::detail {

namespace {

using Json = nlohmann::ordered_json;

// The cumulative counters of SearchStats (the gauges filled_cells, grid_cells and bytes aside):
// one list for writing, reading and adding them.
constexpr std::pair<const char*, std::uint64_t SearchStats::*> search_counters[] = {
    {"searches", &SearchStats::searches},
    {"distance_evaluations", &SearchStats::distance_evaluations},
    {"axis_tests", &SearchStats::axis_tests},
    {"full_rebuilds", &SearchStats::full_rebuilds},
    {"refreshed_particles", &SearchStats::refreshed_particles},
    {"cell_migrations", &SearchStats::cell_migrations},
    {"grid_rebuilds", &SearchStats::grid_rebuilds}};

Json counters_json(const SearchStats& s) {
  Json j = Json::object();
  for (const auto& [name, field] : search_counters)
    j[name] = s.*field;
  return j;
}

std::string signal_name(int signal) {
  if (signal == SIGINT)
    return "SIGINT";
  if (signal == SIGTERM)
    return "SIGTERM";
  return signal > 0 ? "signal " + std::to_string(signal) : "stop request";
}

/// With search.method = auto: what the tuner measured and chose, and why.
template <int Dim>
Json auto_tuner_json(const NeighbourSearch<Dim, double>& search) {
  const auto* tuner = dynamic_cast<const AutoTunedSearch<Dim, double>*>(&search);
  if (tuner == nullptr)
    return nullptr;
  Json candidates = Json::array();
  for (const auto& c : tuner->candidates())
    candidates.push_back(c.name);
  Json decisions = Json::array();
  for (const auto& d : tuner->decisions()) {
    Json ms = Json::array();
    for (const double cost : d.costs)
      ms.push_back(cost * 1e3);
    decisions.push_back(Json{{"at_search", d.at_search},
                             {"chosen", tuner->candidates()[d.chosen].name},
                             {"reason", d.reason},
                             {"ms_per_search", ms}});
  }
  return Json{{"choice", tuner->choice()}, {"candidates", candidates}, {"decisions", decisions}};
}

template <int Dim>
Json search_json(const RunConfig& c, const Solver<Dim, double>& solver, const SearchStats& st) {
  Json s{{"method", std::string(to_string(c.search.method))},
         {"cell_size", c.search.cell_size},
         {"alpha", c.search.alpha},
         {"refresh", std::string(to_string(c.search.refresh))},
         {"buffered_lists", c.search.buffered_lists && solver.search().has_potential_lists()},
         {"reorder_every", c.sph.reorder_every},
         {"reorder_curve", std::string(to_string(c.sph.reorder_curve))},
         {"searches", st.searches},
         {"refreshes", st.full_rebuilds},
         {"refreshed_particles", st.refreshed_particles},
         {"distance_evaluations", st.distance_evaluations},
         {"axis_tests", st.axis_tests},
         {"cell_migrations", st.cell_migrations},
         {"grid_rebuilds", st.grid_rebuilds},
         {"cells", {{"filled", st.filled_cells}, {"grid", st.grid_cells}}},
         // With buffered lists: the entries within rv that the pair loops read.
         {"pairs_last_search", solver.last_pair_count()},
         {"bytes", st.bytes}};
  if (Json tuner = auto_tuner_json(solver.search()); !tuner.is_null())
    s["auto"] = std::move(tuner);
  return s;
}

// How the run ended and, for a resumable one, how to go on: into `j`.
void add_status(const RunConfig& c, const SummaryInputs& in, Json& j) {
  const RunReport& r = *in.report;
  j["status"] = std::string(to_string(r.status));
  j["message"] = r.message;
  if (r.status == RunStatus::interrupted)
    j["signal"] = signal_name(r.signal);
  j["sessions"] = in.timers->sessions;
  j["resumed_from"] = r.resumed ? Json{{"time", r.resumed_from_time}, {"step", r.resumed_from_step}}
                                : Json(nullptr);
  j["checkpoint"] = in.checkpoint_written ? Json("checkpoint.bin") : Json(nullptr);
  if (in.checkpoint_written && r.status == RunStatus::interrupted)
    j["resume_with"] = "sphns run --resume " + c.output.directory;
}

}  // namespace

SearchStats add_counters(SearchStats a, const SearchStats& b) noexcept {
  for (const auto& [name, field] : search_counters)
    a.*field += b.*field;
  return a;
}

void write_run_timers(const std::filesystem::path& file, const RunTimers& t) {
  const Json j{{"steps", t.steps},
               {"tau_s", t.tau_s},
               {"tau_tot", t.tau_tot},
               {"pair_loop_seconds", t.pair_loop},
               {"output_seconds", t.output_seconds},
               {"wall_seconds", t.wall_seconds},
               {"sessions", t.sessions},
               {"search", counters_json(t.search)}};
  write_file_atomically(file, j.dump(2) + "\n");
}

std::optional<RunTimers> read_run_timers(const std::filesystem::path& file, std::uint64_t steps,
                                         std::ostream& log) {
  const auto skip = [&](const std::string& why) {
    log << "sphns run: note: " << file.string() << " " << why
        << "; summary.json times the resumed part only\n";
    return std::nullopt;
  };
  std::ifstream in(file);
  if (!in)
    return skip("is missing");
  try {
    const Json j = Json::parse(in);
    RunTimers t;
    t.steps = j.at("steps").get<std::uint64_t>();
    if (t.steps != steps)
      return skip("belongs to step " + std::to_string(t.steps) + ", not to the checkpoint's");
    t.tau_s = j.at("tau_s").get<double>();
    t.tau_tot = j.at("tau_tot").get<double>();
    t.pair_loop = j.value("pair_loop_seconds", 0.0);  // absent in older files
    t.output_seconds = j.at("output_seconds").get<double>();
    t.wall_seconds = j.at("wall_seconds").get<double>();
    t.sessions = j.at("sessions").get<std::uint64_t>();
    const Json& s = j.at("search");
    for (const auto& [name, field] : search_counters)
      t.search.*field = s.at(name).get<std::uint64_t>();
    return t;
  } catch (const Json::exception& e) {
    return skip(std::string("is unreadable (") + e.what() + ")");
  }
}

template <int Dim>
void write_summary(const std::filesystem::path& file, const RunConfig& c,
                   const Solver<Dim, double>& solver, const SummaryInputs& in) {
  const RunReport& r = *in.report;
  const RunTimers& tm = *in.timers;
  Json j{{"case", c.case_name}, {"dimension", Dim}};
  add_status(c, in, j);
  j["particles"] = {{"fluid", solver.initial_fluid()},
                    {"boundary", in.boundary.value_or(solver.particles().n_boundary())},
                    {"fluid_remaining", solver.initial_fluid() - solver.lost_particles()},
                    {"lost", solver.lost_particles()}};
  j["steps"] = r.steps;
  j["simulated_time"] = r.simulated_time;
  j["time_step"] =
      c.time.variable && r.steps > 0 ? r.simulated_time / double(r.steps) : c.time.step;
  j["time_step_is_mean"] = c.time.variable;
  j["variable_step"] = c.time.variable;
  j["threads"] = c.threads;
  j["simd"] = simd_target();
  j["tau_s"] = tm.tau_s;
  j["tau_int"] = tm.tau_tot - tm.tau_s;
  j["tau_tot"] = tm.tau_tot;
  j["pair_loop_seconds"] = tm.pair_loop;  // the pair loops' part of tau_int
  j["tau_s_share"] = tm.tau_tot > 0 ? tm.tau_s / tm.tau_tot : 0.0;
  j["ms_per_step"] = r.steps > 0 ? 1e3 * tm.tau_tot / double(r.steps) : 0.0;
  j["output_seconds"] = tm.output_seconds;
  j["wall_seconds"] = tm.wall_seconds;
  j["search"] = search_json(c, solver, tm.search);
  j["memory"] = {{"solver_bytes", solver.bytes()},
                 {"peak_rss_bytes", in.peak_rss_bytes ? Json(*in.peak_rss_bytes) : Json(nullptr)}};
  if (!in.ranks_json.empty())
    j["ranks"] = Json::parse(in.ranks_json);  // this rank's (rank 0's) timers are the above
  write_file_atomically(file, j.dump(2) + "\n");
}

template void write_summary<2>(const std::filesystem::path&, const RunConfig&,
                               const Solver<2, double>&, const SummaryInputs&);
template void write_summary<3>(const std::filesystem::path&, const RunConfig&,
                               const Solver<3, double>&, const SummaryInputs&);

}  // namespace sphns::detail
