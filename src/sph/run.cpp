#include "sphns/sph/run.hpp"

#include "sphns/search/auto_tuned.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>
#include <string>

#include "sphns/cases/dam_break.hpp"
#include "sphns/core/error.hpp"
#include "sphns/io/vtk.hpp"
#include "sphns/search/simd.hpp"
#include "sphns/sph/diagnostics.hpp"
#include "sphns/sph/solver.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace sphns {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", ch);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

std::string json_number(double v) {
  if (!std::isfinite(v))
    return "null";
  std::ostringstream s;
  s << std::setprecision(15) << v;
  return s.str();
}

// Peak resident set size from /proc (Linux); 0 where unavailable.
std::size_t peak_rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) {
      std::istringstream s(line.substr(6));
      std::size_t kb = 0;
      s >> kb;
      return kb * 1024;
    }
  }
  return 0;
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0)
    return "?";
  const long t = std::lround(s);
  std::ostringstream o;
  if (t >= 3600)
    o << t / 3600 << "h";
  if (t >= 60)
    o << std::setw(t >= 3600 ? 2 : 1) << std::setfill('0') << (t / 60) % 60 << "m";
  o << std::setw(t >= 60 ? 2 : 1) << std::setfill('0') << t % 60 << "s";
  return o.str();
}

// The progress display: a bar redrawn in place on a terminal, plain lines every 10 s otherwise.
class Progress {
 public:
  Progress(std::ostream& log, const std::string& mode, bool terminal, double end)
      : log_(log), end_(end) {
    bar_ = mode == "bar" || (mode == "auto" && terminal);
    off_ = mode == "off";
  }
  void update(double time, std::uint64_t steps, bool final = false) {
    if (off_)
      return;
    const double wall = since(start_);
    const double gap = bar_ ? 0.25 : 10.0;
    if (!final && wall - last_ < gap)
      return;
    last_ = wall;
    const double rate = wall > 0 ? double(steps) / wall : 0;
    const double fraction = end_ > 0 ? std::clamp(time / end_, 0.0, 1.0) : 1.0;
    const double eta = fraction > 0 ? wall * (1 - fraction) / fraction : NAN;
    std::ostringstream s;
    s << std::fixed << std::setprecision(4) << "t = " << time << "/" << end_ << " s  step " << steps
      << "  " << std::setprecision(1) << rate << " steps/s  ";
    if (final) {
      s << "done in " << format_duration(wall);
    } else {
      s << "ETA " << format_duration(eta);
    }
    if (bar_) {
      constexpr int width = 30;
      const int filled = static_cast<int>(fraction * width);
      std::string bar(static_cast<std::size_t>(filled), '=');
      if (filled < width)
        bar += '>';
      bar.resize(width, ' ');
      log_ << "\r[" << bar << "] " << std::setw(3) << static_cast<int>(fraction * 100) << "%  "
           << s.str() << "   " << (final ? "\n" : "") << std::flush;
    } else {
      log_ << "sphns run: " << s.str() << "\n" << std::flush;
    }
  }
  void interrupt() {
    if (bar_ && !off_)
      log_ << "\n";
  }

 private:
  std::ostream& log_;
  double end_;
  bool bar_ = false;
  bool off_ = false;
  Clock::time_point start_ = Clock::now();
  double last_ = -1e30;
};

/// With search.method = auto: what the tuner measured and chose, and why (issue 5).
template <int Dim>
std::string auto_tuner_json(const NeighbourSearch<Dim, double>& search) {
  const auto* tuner = dynamic_cast<const AutoTunedSearch<Dim, double>*>(&search);
  if (tuner == nullptr)
    return "";
  std::ostringstream o;
  o << ",\n    \"auto\": {\n      \"choice\": " << json_string(tuner->choice())
    << ",\n      \"candidates\": [";
  for (std::size_t c = 0; c < tuner->candidates().size(); ++c) {
    o << (c ? ", " : "") << json_string(tuner->candidates()[c].name);
  }
  o << "],\n      \"decisions\": [";
  for (std::size_t d = 0; d < tuner->decisions().size(); ++d) {
    const auto& dec = tuner->decisions()[d];
    o << (d ? "," : "") << "\n        {\"at_search\": " << dec.at_search
      << ", \"chosen\": " << json_string(tuner->candidates()[dec.chosen].name)
      << ", \"reason\": " << json_string(dec.reason) << ", \"ms_per_search\": [";
    for (std::size_t c = 0; c < dec.costs.size(); ++c) {
      o << (c ? ", " : "") << json_number(dec.costs[c] * 1e3);
    }
    o << "]}";
  }
  o << "\n      ]\n    }";
  return o.str();
}

template <int Dim>
void write_summary(const fs::path& file, const RunConfig& c, const Solver<Dim, double>& solver,
                   const RunReport& r, double output_seconds) {
  const auto& st = solver.search().stats();
  const auto& tm = solver.timers();
  std::ofstream o(file);
  if (!o)
    throw InvalidInput("cannot write " + file.string());
  const double ms_per_step = r.steps > 0 ? 1e3 * tm.total / double(r.steps) : 0.0;
  o << "{\n"
    << "  \"case\": " << json_string(c.case_name) << ",\n"
    << "  \"dimension\": " << Dim << ",\n"
    << "  \"status\": " << json_string(r.completed ? "completed" : "diverged") << ",\n"
    << "  \"message\": " << json_string(r.message) << ",\n"
    << "  \"particles\": {\"fluid\": " << solver.initial_fluid()
    << ", \"boundary\": " << solver.particles().n_boundary()
    << ", \"fluid_remaining\": " << solver.particles().n_fluid
    << ", \"lost\": " << solver.lost_particles() << "},\n"
    << "  \"steps\": " << r.steps << ",\n"
    << "  \"simulated_time\": " << json_number(r.simulated_time) << ",\n"
    << "  \"time_step\": "
    << json_number(c.time.variable && r.steps > 0 ? r.simulated_time / double(r.steps)
                                                  : c.time.step)
    << ",  \"time_step_is_mean\": " << (c.time.variable ? "true" : "false") << ",\n"
    << "  \"variable_step\": " << (c.time.variable ? "true" : "false") << ",\n"
    << "  \"threads\": " << c.threads << ",\n"
    << "  \"simd\": " << json_string(simd_target()) << ",\n"
    << "  \"tau_s\": " << json_number(tm.search) << ",\n"
    << "  \"tau_int\": " << json_number(tm.integration()) << ",\n"
    << "  \"tau_tot\": " << json_number(tm.total) << ",\n"
    << "  \"tau_s_share\": " << json_number(tm.total > 0 ? tm.search / tm.total : 0.0) << ",\n"
    << "  \"ms_per_step\": " << json_number(ms_per_step) << ",\n"
    << "  \"output_seconds\": " << json_number(output_seconds) << ",\n"
    << "  \"wall_seconds\": " << json_number(r.wall_seconds) << ",\n"
    << "  \"search\": {\n"
    << "    \"method\": " << json_string(std::string(to_string(c.search.method))) << ",\n"
    << "    \"cell_size\": " << json_number(c.search.cell_size) << ",\n"
    << "    \"alpha\": " << json_number(c.search.alpha) << ",\n"
    << "    \"refresh\": " << json_string(std::string(to_string(c.search.refresh))) << ",\n"
    << "    \"buffered_lists\": "
    << (c.search.buffered_lists && solver.search().has_potential_lists() ? "true" : "false")
    << ",\n"
    << "    \"reorder_every\": " << c.sph.reorder_every << ",\n"
    << "    \"reorder_curve\": " << json_string(std::string(to_string(c.sph.reorder_curve)))
    << ",\n"
    << "    \"searches\": " << st.searches << ",\n"
    << "    \"refreshes\": " << st.full_rebuilds << ",\n"
    << "    \"refreshed_particles\": " << st.refreshed_particles << ",\n"
    << "    \"distance_evaluations\": " << st.distance_evaluations << ",\n"
    << "    \"axis_tests\": " << st.axis_tests << ",\n"
    << "    \"cell_migrations\": " << st.cell_migrations << ",\n"
    << "    \"grid_rebuilds\": " << st.grid_rebuilds << ",\n"
    << "    \"cells\": {\"filled\": " << st.filled_cells << ", \"grid\": " << st.grid_cells
    << "},\n"
    // With buffered lists: the entries within rv that the pair loops read.
    << "    \"pairs_last_search\": " << solver.last_pair_count() << ",\n"
    << "    \"bytes\": " << st.bytes << auto_tuner_json(solver.search()) << "\n"
    << "  },\n"
    << "  \"memory\": {\"solver_bytes\": " << solver.bytes()
    << ", \"peak_rss_bytes\": " << peak_rss_bytes() << "}\n"
    << "}\n";
  if (!o)
    throw InvalidInput("write failed: " + file.string());
}

}  // namespace

void prepare_output_directory(const RunConfig& config) {
  const fs::path dir = config.output.directory;
  try {
    fs::create_directories(dir);
  } catch (const fs::filesystem_error& e) {
    throw InvalidInput("output.directory: cannot create '" + dir.string() + "': " + e.what());
  }
  std::ofstream cfg(dir / "config.toml");
  if (!cfg)
    throw InvalidInput("output.directory: cannot write into '" + dir.string() + "'");
  cfg << config.to_toml();
  if (!cfg)
    throw InvalidInput("output.directory: cannot write config.toml into '" + dir.string() + "'");
}

namespace {

template <int Dim>
RunReport run_dim(const RunConfig& c, std::ostream& log, bool terminal) {
  using Real = double;
  const auto wall0 = Clock::now();
#ifdef _OPENMP
  if (c.threads > 0)
    omp_set_num_threads(c.threads);
#endif
  const fs::path dir = c.output.directory;
  prepare_output_directory(c);

  std::unique_ptr<Solver<Dim, Real>> owned = make_case_solver<Dim>(c);
  Solver<Dim, Real>& solver = *owned;
  const SphParams& sp = solver.sph_params();
  const double d0 = c.geometry.spacing;
  RunReport report;
  report.fluid = solver.particles().n_fluid;
  report.boundary = solver.particles().n_boundary();
  log << "sphns run: " << c.case_name << " " << Dim << "D, " << report.fluid << " fluid + "
      << report.boundary << " boundary particles, h = " << sp.smoothing_length
      << " m, c0 = " << sp.sound_speed << " m/s, search " << to_string(c.search.method)
      << ", output in " << dir.string() << "\n";
  if (!c.time.variable && c.time.step > solver.stability_bound()) {
    log << "sphns: warning: time.step = " << c.time.step
        << " s exceeds the stability bound cfl min(h/c0, sqrt(h/g)) = " << solver.stability_bound()
        << " s (Monaghan & Kos 1999, cfl = " << c.time.cfl
        << "); the run may blow up: lower time.step or set time.variable = true\n";
  }

  std::ofstream series(dir / "series.csv");
  if (!series)
    throw InvalidInput("cannot write " + (dir / "series.csv").string());
  series << "time,step,fluid,lost,front,residual_height,kinetic_energy,max_speed,"
            "max_density_error,search_seconds,total_seconds\n";
  PvdCollection pvd(dir / "particles.pvd");
  int snapshot = 0;
  double output_seconds = 0;
  double last_output_time = -1;
  auto write_output = [&] {
    const auto t0 = Clock::now();
    // Snapshots in the input numbering (the solver works in its own, reordered one).
    const auto p = solver.particles_in_input_order();
    const FlowDiagnostics d = measure_flow(p, sp.particle_mass, sp.reference_density, d0);
    series << std::setprecision(10) << solver.time() << "," << solver.steps() << "," << d.fluid
           << "," << solver.lost_particles() << "," << d.front << "," << d.residual_height << ","
           << d.kinetic_energy << "," << d.max_speed << "," << d.max_density_error << ","
           << solver.timers().search << "," << solver.timers().total << "\n"
           << std::flush;
    if (c.output.vtk) {
      std::ostringstream name;
      name << "particles_" << std::setw(5) << std::setfill('0') << snapshot++ << ".vtp";
      write_vtp(dir / name.str(), p, solver.time());
      pvd.add(solver.time(), name.str());
    }
    last_output_time = solver.time();
    output_seconds += since(t0);
  };
  auto finish = [&](bool completed, const std::string& message) {
    report.completed = completed;
    report.message = message;
    report.steps = solver.steps();
    report.simulated_time = solver.time();
    report.tau_s = solver.timers().search;
    report.tau_tot = solver.timers().total;
    report.lost = solver.lost_particles();
    report.wall_seconds = since(wall0);
    write_summary(dir / "summary.json", c, solver, report, output_seconds);
    if (c.output.checkpoint) {
      std::ofstream ck(dir / "checkpoint.bin", std::ios::binary);
      solver.save_state(ck);
    }
  };

  write_output();
  Progress progress(log, c.output.progress, terminal, c.time.end);
  const double end = c.time.end;
  const double interval = c.output.interval;
  std::uint64_t next_output = 1;
  try {
    while (true) {
      const double dt_guess = c.time.variable ? 0.0 : c.time.step;
      if (solver.time() + 0.5 * dt_guess >= end || (c.time.variable && solver.time() >= end)) {
        break;
      }
      // A variable step is cut so as to land on the end time.
      solver.step(c.time.variable ? end - solver.time() : std::numeric_limits<double>::infinity());
      const double t = solver.time();
      const double half = 0.5 * (c.time.variable ? 0.0 : c.time.step);
      if (t + half >= double(next_output) * interval) {
        write_output();
        while (t + half >= double(next_output) * interval)
          ++next_output;
      }
      progress.update(t, solver.steps());
    }
  } catch (const SimulationDiverged& e) {
    progress.interrupt();
    if (last_output_time != solver.time())
      write_output();
    finish(false, e.what());
    throw;
  }
  if (last_output_time != solver.time())
    write_output();
  progress.update(solver.time(), solver.steps(), true);
  finish(true, "");
  const auto& tm = solver.timers();
  log << std::setprecision(4) << "sphns run: " << report.steps << " steps, "
      << (report.steps ? 1e3 * tm.total / double(report.steps) : 0.0) << " ms/step, tau_s "
      << tm.search << " s of tau_tot " << tm.total << " s ("
      << (tm.total > 0 ? 100 * tm.search / tm.total : 0.0) << "%), " << report.lost
      << " particles lost, wall " << report.wall_seconds << " s\n";
  return report;
}

}  // namespace

template <int Dim>
std::unique_ptr<Solver<Dim, double>> make_case_solver(const RunConfig& c) {
  using Real = double;
  c.validate();
  // The initial state: the paper's dam break (Fig. 11), fluid at rest in hydrostatic balance.
  const PointCloud<Dim, Real> cloud = make_dam_break<Dim, Real>(c.geometry);
  const SphParams sp = c.sph_params();
  const double d0 = c.geometry.spacing;
  double top = 0;
  for (std::size_t i = 0; i < cloud.n_moving; ++i)
    top = std::max(top, cloud.coord[Dim - 1][i]);
  ParticleSet<Dim, Real> particles = make_hydrostatic_particles(cloud, sp, top + 0.5 * d0);

  // The domain: the boundary's bounding box grown by rc (and by a wall height upwards, room for
  // the splash). A fluid particle outside it has left the channel and is taken out.
  SolverDomain<Dim, Real> domain;
  const double rc = 2 * sp.smoothing_length;
  for (int k = 0; k < Dim; ++k) {
    const auto& x = cloud.coord[k];
    const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
    domain.box.lower[k] = *lo - rc;
    domain.box.upper[k] = *hi + rc;
  }
  domain.box.upper[Dim - 1] += std::max(c.geometry.wall_height, c.geometry.column_height);
  domain.max_lost_fraction = c.sph.max_lost_fraction;

  return std::make_unique<Solver<Dim, Real>>(std::move(particles), sp, c.time,
                                             c.search_params<Dim>(), domain);
}
template std::unique_ptr<Solver<2, double>> make_case_solver<2>(const RunConfig&);
template std::unique_ptr<Solver<3, double>> make_case_solver<3>(const RunConfig&);

RunReport run_simulation(const RunConfig& config, std::ostream& log, bool terminal) {
  config.validate();
  if (config.dimension == 2)
    return run_dim<2>(config, log, terminal);
  return run_dim<3>(config, log, terminal);
}

}  // namespace sphns
