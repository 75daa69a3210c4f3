// The running dam break as a benchmark input: see dam_break_state.hpp.
#include "dam_break_state.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <sstream>
#include <string_view>
#include <system_error>

#include "sphns/core/error.hpp"
#include "sphns/core/utc_time.hpp"
#include "sphns/io/csv_points.hpp"
#include "sphns/run/run.hpp"
#include "sphns/run/run_config.hpp"
#include "sphns/sph/solver.hpp"

namespace sphns_bench {

namespace {

namespace fs = std::filesystem;

/// How the state was made, from the configuration and the solver that made it.
std::string describe_run(const sphns::RunConfig& c, const sphns::Solver<2, double>& solver,
                         double wall_seconds) {
  const auto& p = solver.particles();
  std::ostringstream s;
  s << "the library's solver (make_case_solver<2> on a default RunConfig: the paper's "
    << c.geometry.column_width << " m x " << c.geometry.column_height
    << " m column, d0 = " << c.geometry.spacing << " m, h = " << c.sph.h_factor << " d0), "
    << solver.steps() << " fixed steps of " << c.time.step << " s to t = " << solver.time()
    << " s, search " << sphns::to_string(c.search.method) << "; " << p.n_fluid << " fluid ("
    << solver.lost_particles() << " lost) + " << p.n_boundary()
    << " boundary particles; simulated in " << std::fixed << std::setprecision(0) << wall_seconds
    << " s on " << sphns::utc_now();
  return s.str();
}

/// The value of the comment line `# key = value` in `text`; empty when there is none.
std::string_view comment_value(std::string_view text, std::string_view key) {
  const std::string needle = "# " + std::string(key) + " = ";
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string_view line = text.substr(at, end - at);
    if (line.starts_with(needle)) {
      std::string_view value = line.substr(needle.size());
      if (value.ends_with('\r'))
        value.remove_suffix(1);
      return value;
    }
    at = end + 1;
  }
  return {};
}

/// A number from a comment line; throws InvalidInput naming the file and key.
template <class T>
T comment_number(std::string_view text, std::string_view key, const std::string& path) {
  const std::string_view value = comment_value(text, key);
  T number{};
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), number);
  if (value.empty() || ec != std::errc() || end != value.data() + value.size()) {
    throw sphns::InvalidInput(path + ": missing or malformed '# " + std::string(key) +
                              " = ...' line (delete the file to regenerate it)");
  }
  return number;
}

}  // namespace

DamBreakState simulate_dam_break(double end_time, std::ostream& log) {
  sphns::RunConfig config;  // the paper's dam break, as `sphns run` defaults to
  config.time.end = end_time;
  const auto wall0 = std::chrono::steady_clock::now();
  auto solver = sphns::make_case_solver<2>(config);
  const double dt = config.time.step;
  log << "search_bench: simulating the dam break to t = " << end_time << " s (" << dt
      << " s steps) for the W2t1 workload" << std::endl;
  while (solver->time() + 0.5 * dt < end_time) {
    solver->step();
    if (solver->steps() % 1000 == 0) {
      log << "search_bench:   t = " << solver->time() << " s, " << solver->steps() << " steps"
          << std::endl;
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  DamBreakState state;
  const auto& p = solver->particles();
  for (int k = 0; k < 2; ++k)
    state.cloud.coord[k] = p.position[k];
  state.cloud.n_moving = p.n_fluid;
  state.end_time = solver->time();
  state.provenance = describe_run(config, *solver, wall);
  return state;
}

void write_dam_break_state(const std::string& path, const DamBreakState& state) {
  const fs::path target(path);
  if (target.has_parent_path())
    fs::create_directories(target.parent_path());
  const fs::path temporary = target.string() + ".tmp";
  {
    std::ofstream out(temporary);
    out << "# sphns search_bench particle state (bench/dam_break_state.hpp)\n"
        << "# provenance = " << state.provenance << "\n"
        << "# end_time = " << std::setprecision(17) << state.end_time << "\n"
        << "# n_moving = " << state.cloud.n_moving << "\n"
        << "x,y\n";
    for (std::size_t i = 0; i < state.cloud.size(); ++i)
      out << state.cloud.coord[0][i] << "," << state.cloud.coord[1][i] << "\n";
    if (!out)
      throw sphns::InvalidInput(temporary.string() + ": cannot write the dam-break state");
  }
  fs::rename(temporary, target);
}

DamBreakState read_dam_break_state(const std::string& path) {
  const std::string text = sphns::read_text_file(path);
  DamBreakState state;
  state.cloud = sphns::parse_points_csv<2, double>(text, path);
  state.end_time = comment_number<double>(text, "end_time", path);
  state.cloud.n_moving = comment_number<std::size_t>(text, "n_moving", path);
  state.provenance = std::string(comment_value(text, "provenance"));
  if (state.cloud.n_moving > state.cloud.size()) {
    throw sphns::InvalidInput(path + ": n_moving = " + std::to_string(state.cloud.n_moving) +
                              " exceeds the " + std::to_string(state.cloud.size()) + " particles");
  }
  return state;
}

DamBreakState cached_dam_break_state(const std::string& path, double end_time, std::ostream& log) {
  if (fs::exists(path)) {
    DamBreakState state = read_dam_break_state(path);
    // The state lands on the end time to within a step's rounding: compare loosely.
    if (std::abs(state.end_time - end_time) > 1e-9 * std::max(1.0, end_time)) {
      throw sphns::InvalidInput(
          path + ": holds the state at t = " + std::to_string(state.end_time) + " s, not " +
          std::to_string(end_time) + " s (delete it to regenerate)");
    }
    log << "search_bench: W2t1 state read from " << path << std::endl;
    return state;
  }
  DamBreakState state = simulate_dam_break(end_time, log);
  write_dam_break_state(path, state);
  log << "search_bench: W2t1 state written to " << path << std::endl;
  return state;
}

}  // namespace sphns_bench
