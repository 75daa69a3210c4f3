// The study's options, configuration grid, CSV writer and small numerical helpers.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "sphns/core/error.hpp"
#include "sphns/study/study.hpp"

namespace sphns::study {

namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a])))
    ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1])))
    --b;
  std::string t = s.substr(a, b - a);
  if (t.size() >= 2 && (t.front() == '"' || t.front() == '\'') && t.back() == t.front()) {
    t = t.substr(1, t.size() - 2);
  }
  return t;
}

// "[a, b, c]" or "a,b,c" or "a" -> items.
std::vector<std::string> split_list(const std::string& text) {
  std::string t = trim(text);
  if (!t.empty() && t.front() == '[') {
    if (t.back() != ']')
      return {};
    t = t.substr(1, t.size() - 2);
  }
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(t);
  while (std::getline(in, item, ','))
    out.push_back(trim(item));
  return out;
}

std::string number(double v) {
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

[[noreturn]] void fail(const std::string& origin, const std::string& key, const std::string& what) {
  throw InvalidParameter(origin + ": " + key + ": " + what);
}

double parse_double(const std::string& text, const std::string& origin, const std::string& key) {
  double v = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  const auto [p, ec] = std::from_chars(b, e, v);
  if (text.empty() || ec != std::errc() || p != e || !std::isfinite(v)) {
    fail(origin, key, "expected a number, got '" + text + "'");
  }
  return v;
}

long long parse_int(const std::string& text, const std::string& origin, const std::string& key) {
  long long v = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  const auto [p, ec] = std::from_chars(b, e, v);
  if (text.empty() || ec != std::errc() || p != e) {
    fail(origin, key, "expected an integer, got '" + text + "'");
  }
  return v;
}

bool parse_bool(const std::string& text, const std::string& origin, const std::string& key) {
  if (text == "true")
    return true;
  if (text == "false")
    return false;
  fail(origin, key, "expected true or false, got '" + text + "'");
}

std::vector<std::string> list_of(const std::string& text, const std::string& origin,
                                 const std::string& key) {
  auto items = split_list(text);
  if (items.empty() ||
      std::any_of(items.begin(), items.end(), [](const std::string& s) { return s.empty(); })) {
    fail(origin, key, "expected a list such as [a, b, c], got '" + text + "'");
  }
  return items;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
std::optional<double> CellSizeSpec::resolve(double rc) const {
  switch (kind) {
    case Kind::none:
      return std::nullopt;
    case Kind::metres:
      return metres;
    case Kind::rc:
      return rc;
    case Kind::half_rc:
      return rc / 2;
  }
  return std::nullopt;
}

std::string CellSizeSpec::label() const {
  switch (kind) {
    case Kind::none:
      return "none";
    case Kind::metres:
      return number(metres);
    case Kind::rc:
      return "rc";
    case Kind::half_rc:
      return "rc/2";
  }
  return "?";
}

CellSizeSpec CellSizeSpec::parse(const std::string& text, const std::string& key) {
  const std::string t = trim(text);
  CellSizeSpec s;
  if (t == "none")
    return s;
  if (t == "rc") {
    s.kind = Kind::rc;
    return s;
  }
  if (t == "rc/2") {
    s.kind = Kind::half_rc;
    return s;
  }
  double v = 0;
  const char* b = t.data();
  const char* e = b + t.size();
  const auto [p, ec] = std::from_chars(b, e, v);
  if (t.empty() || ec != std::errc() || p != e || !std::isfinite(v) || v <= 0) {
    throw InvalidParameter(key +
                           ": a cell size is a positive number of metres, 'rc', 'rc/2' or "
                           "'none', got '" +
                           t + "'");
  }
  s.kind = Kind::metres;
  s.metres = v;
  return s;
}

// ---------------------------------------------------------------------------------------------
StudyOptions::StudyOptions() {
  // At d0 = 0.04 m (rc = 0.104 m): the paper's range of Fig. 13/14 plus rc and rc/2.
  using K = CellSizeSpec::Kind;
  cell_sizes = {{K::none, 0},      {K::half_rc, 0},  {K::metres, 0.1},  {K::rc, 0},
                {K::metres, 0.15}, {K::metres, 0.2}, {K::metres, 0.25}, {K::metres, 0.3},
                {K::metres, 0.4},  {K::metres, 0.5}};
}

void StudyOptions::validate() const {
  const std::string o = "study";
  if (windows.empty())
    fail(o, "study.windows", "needs at least one window");
  for (std::size_t i = 0; i < windows.size(); ++i) {
    if (!(windows[i] >= 0) || !std::isfinite(windows[i])) {
      fail(o, "study.windows", "start times must be >= 0 (got " + number(windows[i]) + ")");
    }
    if (i > 0 && !(windows[i] > windows[i - 1])) {
      fail(o, "study.windows", "start times must be increasing");
    }
  }
  if (window_steps < 1)
    fail(o, "study.window_steps", "must be >= 1");
  if (warmup_steps < 0)
    fail(o, "study.warmup_steps", "must be >= 0");
  if (repeats < 1)
    fail(o, "study.repeats", "must be >= 1");
  if (cell_sizes.empty())
    fail(o, "study.cell_sizes", "needs at least one entry");
  if (alphas.empty())
    fail(o, "study.alphas", "needs at least one entry");
  for (const double a : alphas) {
    if (!std::isfinite(a) || a < 1 || a > 10) {
      fail(o, "study.alphas", "alpha = rv / rc must be in [1, 10] (got " + number(a) + ")");
    }
  }
  if (refresh.empty())
    fail(o, "study.refresh", "needs at least one policy");
  if (advance_method == Method::verlet_list || advance_method == Method::cell_verlet ||
      advance_method == Method::sorted_verlet) {
    fail(o, "study.advance_method",
         "must be an exact method without lists (sorted-cells, "
         "cell-list or brute-force)");
  }
  if (advance_threads < 0 || advance_threads > 1024) {
    fail(o, "study.advance_threads", "must be in [0, 1024]");
  }
}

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
    s << " alpha=" << number(alpha);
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
  std::ostringstream s;
  s << std::setprecision(9);
  s << r.window << ",";
  if (r.window_start)
    s << *r.window_start;
  s << "," << r.steps << "," << to_string(c.method) << "," << (c.paper ? "true" : "false") << ",";
  if (c.cell_size)
    s << *c.cell_size;
  s << "," << (c.cell_size ? c.cell_label : "none") << ",";
  if (c.method == Method::sorted_cells) {
    s << ",";
  } else {
    s << c.alpha << "," << c.skin;
  }
  s << ",";
  if (c.method != Method::sorted_cells) {
    const double rc_skin = c.alpha - 1.0;
    s << std::setprecision(6) << rc_skin << std::setprecision(9);
  }
  s << "," << (c.refresh ? std::string(to_string(*c.refresh)) : std::string()) << ",";
  s << r.tau_s << "," << r.tau_tot << "," << r.tau_s_ratio << "," << r.tau_tot_ratio << ","
    << std::setprecision(4) << r.tau_s_spread << std::setprecision(9) << "," << r.repeats << ","
    << r.searches << "," << r.refreshes << "," << r.refreshed_particles << ","
    << r.distance_evaluations << "," << r.axis_tests << "," << r.filled_cells << "," << r.grid_cells
    << "," << r.pairs << ",";
  if (r.missed_pairs)
    s << *r.missed_pairs;
  s << ",";
  if (r.audited_pairs)
    s << *r.audited_pairs;
  s << "," << r.build_seconds << "," << std::setprecision(6) << r.expected_refreshes
    << std::setprecision(9) << "," << r.tau_s_amortized << "," << r.tau_tot_amortized << ","
    << r.tau_s_amortized_ratio << "," << r.tau_tot_amortized_ratio;
  return s.str();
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

// ---------------------------------------------------------------------------------------------
StudySetup load_study_setup(const std::optional<std::string>& file,
                            std::span<const std::string> overrides, bool quick) {
  std::vector<std::string> run_keys;
  std::vector<std::string> study_keys;
  if (quick)
    run_keys = quick_run_overrides();
  for (const auto& o : overrides) {
    if (o.rfind("study.", 0) == 0) {
      study_keys.push_back(o);
    } else {
      run_keys.push_back(o);
    }
  }
  std::optional<std::filesystem::path> path;
  if (file)
    path = *file;
  StudySetup setup;
  setup.run = load_run_config(path, run_keys);
  // Study defaults that differ from `sphns run`, unless the user set them.
  if (!setup.run.origin.contains("threads"))
    setup.run.threads = 1;
  if (!setup.run.origin.contains("output.directory"))
    setup.run.output.directory = "sphns-study";
  if (setup.run.time.variable) {
    const auto it = setup.run.origin.find("time.variable");
    throw InvalidParameter((it != setup.run.origin.end() ? it->second + ": " : std::string()) +
                           "time.variable: the study needs a fixed step (the paper's 1e-4 s) so "
                           "that every configuration takes the same steps");
  }

  StudyOptions& o = setup.options;
  if (quick)
    o = quick_options();
  for (const auto& kv : study_keys) {
    const std::string origin = "--set " + kv;
    const auto eq = kv.find('=');
    if (eq == std::string::npos) {
      throw InvalidParameter(origin + ": expected section.key=value");
    }
    const std::string key = kv.substr(0, eq);
    const std::string text = trim(kv.substr(eq + 1));
    if (text.empty())
      fail(origin, key, "missing value");
    if (key == "study.windows") {
      o.windows.clear();
      for (const auto& s : list_of(text, origin, key)) {
        o.windows.push_back(parse_double(s, origin, key));
      }
    } else if (key == "study.window_steps") {
      const auto v = parse_int(text, origin, key);
      if (v < 1 || v > 1000000)
        fail(origin, key, "must be in [1, 1000000] (got " + text + ")");
      o.window_steps = static_cast<int>(v);
    } else if (key == "study.warmup_steps") {
      const auto v = parse_int(text, origin, key);
      if (v < 0 || v > 1000000)
        fail(origin, key, "must be in [0, 1000000] (got " + text + ")");
      o.warmup_steps = static_cast<int>(v);
    } else if (key == "study.repeats") {
      const auto v = parse_int(text, origin, key);
      if (v < 1 || v > 1000)
        fail(origin, key, "must be in [1, 1000] (got " + text + ")");
      o.repeats = static_cast<int>(v);
    } else if (key == "study.cell_sizes") {
      o.cell_sizes.clear();
      for (const auto& s : list_of(text, origin, key)) {
        o.cell_sizes.push_back(CellSizeSpec::parse(s, origin + ": " + key));
      }
    } else if (key == "study.alphas") {
      o.alphas.clear();
      for (const auto& s : list_of(text, origin, key)) {
        const double a = parse_double(s, origin, key);
        if (a < 1 || a > 10) {
          fail(origin, key, "alpha = rv / rc must be in [1, 10] (got " + s + ")");
        }
        o.alphas.push_back(a);
      }
    } else if (key == "study.refresh") {
      o.refresh.clear();
      for (const auto& s : list_of(text, origin, key)) {
        try {
          o.refresh.push_back(parse_refresh_policy(s));
        } catch (const InvalidParameter& e) {
          fail(origin, key, e.what());
        }
      }
    } else if (key == "study.audit_steps") {
      const auto v = parse_int(text, origin, key);
      if (v < 0 || v > 1000000)
        fail(origin, key, "must be in [0, 1000000] (got " + text + ")");
      o.audit_steps = static_cast<int>(v);
    } else if (key == "study.audit") {
      o.audit = parse_bool(text, origin, key);
    } else if (key == "study.fast") {
      o.fast = parse_bool(text, origin, key);
    } else if (key == "study.seed") {
      const auto v = parse_int(text, origin, key);
      if (v < 0)
        fail(origin, key, "must be >= 0");
      o.seed = static_cast<std::uint64_t>(v);
    } else if (key == "study.advance_method") {
      try {
        o.advance_method = parse_method(text);
      } catch (const InvalidParameter& e) {
        fail(origin, key, e.what());
      }
    } else if (key == "study.advance_threads") {
      const auto v = parse_int(text, origin, key);
      if (v < 0 || v > 1024)
        fail(origin, key, "must be in [0, 1024] (got " + text + ")");
      o.advance_threads = static_cast<int>(v);
    } else {
      fail(origin, key,
           "unknown key (study keys: windows, window_steps, warmup_steps, repeats, cell_sizes, "
           "alphas, refresh, audit, audit_steps, fast, seed, advance_method, advance_threads)");
    }
  }
  o.validate();
  // Windows must not overlap: each one takes warm-up + measured steps from its start.
  const double span = double(o.warmup_steps + o.window_steps) * setup.run.time.step;
  for (std::size_t i = 1; i < o.windows.size(); ++i) {
    if (o.windows[i] - o.windows[i - 1] < span - 1e-12) {
      throw InvalidParameter("study.windows: windows " + number(o.windows[i - 1]) + " and " +
                             number(o.windows[i]) +
                             " s overlap (each takes (warmup_steps + "
                             "window_steps) time.step = " +
                             number(span) + " s)");
    }
  }
  return setup;
}

}  // namespace sphns::study
