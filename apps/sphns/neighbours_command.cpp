// `sphns neighbours`: exact neighbour search of the points of a CSV file, timed the way a
// simulation step would use the search (a kept search object, full builds and steady-state
// queries). Usage, output formats and errors: docs/cli.md.
#include <array>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "commands.hpp"
#include "sphns/core/atomic_file.hpp"
#include "sphns/core/dispatch.hpp"
#include "sphns/core/error.hpp"
#include "sphns/core/statistics.hpp"
#include "sphns/core/stopwatch.hpp"
#include "sphns/io/csv_points.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/options.hpp"
#include "sphns/search/simd.hpp"

namespace sphns::cli {

namespace {

// What the command line asks for. CLI11 parses every option straight into its field
// (add_search_options, add_run_options); check_method_options settles what depends on several
// options, and domain_of what depends on the input's dimension.
struct Request {
  std::string input;
  std::string output;  // empty: no pairs file
  bool summary = false;
  Method method = Method::sorted_cells;
  ListKind list_kind = ListKind::full;
  RefreshPolicy refresh = RefreshPolicy::safe;
  double radius = 0;  // 0: not given (then --radii's largest value)
  std::string radii;  // --radii: the input's radius column; empty: one radius
  RadiusRule radius_rule = RadiusRule::gather;
  std::optional<double> cell_size;  // none or 0: the method's default (the reach radius)
  std::optional<double> skin;       // --skin, or (A - 1) R from --alpha; none without Verlet lists
  std::optional<double> alpha;
  std::optional<std::uint64_t> moving;
  int dim = 0;  // 0: the file's column count
  Precision precision = Precision::double_;
  std::size_t repeat = 1;
  std::size_t memory_limit_bytes = std::size_t{4096} << 20;  // --memory-limit 4096 (MiB)
  int threads = 1;
  std::vector<double> box;         // lo, hi per axis; empty: no fixed box
  std::array<bool, 3> periodic{};  // per axis x, y, z
};

constexpr std::size_t max_repeat = 1'000'000;

std::string quote(std::string_view s) {
  return "'" + std::string(s) + "'";
}

// Shortest text that reads back as v.
std::string num(double v) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, v).ptr;
  return std::string(buffer, end);
}

// --- The options' values ---------------------------------------------------------------------
// Each conversion reads the whole text strictly or throws InvalidParameter with a message that
// CLI11 prints after the option's name ("--radius: 'abc' is not a number", add_value). Where an
// empty text means "not given", the conversion says so.

// A finite decimal number, with an optional leading '+' (CLI11's own reading would take "0x10",
// "nan" or " 1" and round through long double).
double real_value(const std::string& text) {
  double v = 0;
  const char* const last = text.data() + text.size();
  const char* first = text.data();
  if (first != last && *first == '+')
    ++first;
  const auto [ptr, ec] = std::from_chars(first, last, v, std::chars_format::general);
  if (text.empty() || ec == std::errc::invalid_argument || ptr != last)
    throw InvalidParameter(quote(text) + " is not a number");
  if (ec == std::errc::result_out_of_range || !std::isfinite(v))
    throw InvalidParameter(quote(text) + " is not a finite number");
  return v;
}

// A non-negative decimal integer (CLI11's own reading takes "-1" as 2^64 - 1 and "010" as 8).
std::uint64_t count_value(const std::string& text) {
  std::uint64_t v = 0;
  const char* const last = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), last, v, 10);
  if (text.empty() || ec == std::errc::invalid_argument || ptr != last)
    throw InvalidParameter(quote(text) + " is not a non-negative integer");
  if (ec == std::errc::result_out_of_range)
    throw InvalidParameter(quote(text) + " is too large");
  return v;
}

// `convert`, with an empty text for "not given".
template <class Convert>
auto optional_value(Convert convert) {
  return [convert](const std::string& text) -> std::optional<decltype(convert(text))> {
    if (text.empty())
      return std::nullopt;
    return convert(text);
  };
}

// --memory-limit MIB in whole bytes, still as a double: the range check precedes the cast.
double mib_bytes(const std::string& text) {
  return std::floor(real_value(text) * 1048576.0);
}

// --dim: 2 or 3; empty: the file's column count (0).
int dimension_value(const std::string& text) {
  if (!text.empty() && text != "2" && text != "3")
    throw InvalidParameter(quote(text) + " is not 2 or 3");
  return text.empty() ? 0 : text == "2" ? 2 : 3;
}

Precision precision_value(const std::string& text) {
  if (text != "float" && text != "double")
    throw InvalidParameter(quote(text) + " is not float or double");
  return text == "float" ? Precision::single : Precision::double_;
}

// The comma-separated fields of an option's value ("a,b,c"); an empty field is kept.
std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    fields.push_back(text.substr(start, comma - start));
    if (comma == std::string::npos)
      return fields;
    start = comma + 1;
  }
}

// --box LO,HI[,LO,HI[,LO,HI]]; empty: no box. The pairs against the dimension: domain_of.
std::vector<double> box_value(const std::string& text) {
  std::vector<double> box;
  if (text.empty())
    return box;
  for (const auto& field : split_commas(text))
    box.push_back(real_value(field));
  if (box.size() % 2 != 0 || box.size() < 4 || box.size() > 6) {
    throw InvalidParameter(quote(text) + " has " + std::to_string(box.size()) +
                           " values; give LO,HI for each axis (4 values in 2D, 6 in 3D)");
  }
  return box;
}

// --periodic x[,y[,z]]; empty: none. The axes against the dimension: domain_of.
std::array<bool, 3> periodic_value(const std::string& text) {
  std::array<bool, 3> periodic{};
  if (text.empty())
    return periodic;
  for (const auto& axis : split_commas(text)) {
    const auto k = axis == "x" ? 0 : axis == "y" ? 1 : axis == "z" ? 2 : -1;
    if (k < 0)
      throw InvalidParameter(quote(axis) +
                             " is not an axis; give letters x, y, z separated by commas");
    if (periodic[k])
      throw InvalidParameter("axis " + axis + " is given twice");
    periodic[k] = true;
  }
  return periodic;
}

// --- The options -------------------------------------------------------------------------------

// The CLI11 check that `convert` takes the text; CLI11 puts "NAME: " before its message.
template <class Convert>
std::function<std::string(const std::string&)> converts(Convert convert) {
  return [convert](const std::string& text) {
    try {
      static_cast<void>(convert(text));
    } catch (const InvalidParameter& e) {
      return std::string(e.what());
    }
    return std::string();
  };
}

// Adds the option `name`: CLI11 checks its text with `convert`, runs the checks added to the
// option next (which keep the value within T), then stores the converted value in `field`.
template <class T, class Convert>
CLI::Option* add_value(CLI::App& cmd, const std::string& name, T& field, Convert convert,
                       const std::string& help, const std::string& type) {
  const auto store = [&field, convert](const std::string& text) {
    field = static_cast<T>(convert(text));
  };
  return cmd.add_option_function<std::string>(name, store, help)
      ->type_name(type)
      ->check(converts(convert));
}

// A range check on the value `convert` reads (an empty text, an option not given, passes). Its
// message "NAME must be ..." ({} stands for the text) names the option without CLI11's colon,
// so it is thrown rather than returned to CLI11; the exit status is 2 either way.
template <class Convert, class Ok>
CLI::Option* check_range(CLI::Option* option, Convert convert, Ok ok, const std::string& message) {
  return option->check([name = option->get_name(), convert, ok, message](const std::string& text) {
    if (!text.empty() && !ok(convert(text))) {
      std::string m = message;
      m.replace(m.find("{}"), 2, text);
      throw InvalidParameter(name + " " + m);
    }
    return std::string();
  });
}

// The help of the search's option `name` (sphns/search/options.hpp) with this command's default.
std::string help(std::string_view name, std::string_view default_value = {}) {
  std::string h(search_option(name).help);
  if (!default_value.empty())
    h += " Default: " + std::string(default_value) + ".";
  return h;
}

// The option table's row `name` added as its flag; a range check for a number from the row.
template <class T, class Convert>
CLI::Option* add_search_value(CLI::App& cmd, std::string_view name, T& field, Convert convert,
                              const std::string& help_text, const std::string& type) {
  const SearchOption& o = search_option(name);
  CLI::Option* option = add_value(cmd, o.flag(), field, convert, help_text, type);
  if (o.type == SearchOptionType::number) {
    const std::string quantity = o.quantity.empty() ? "" : std::string(o.quantity) + "; ";
    check_range(
        option, real_value, [&o](double v) { return o.in_range(v); },
        "must be " + o.accepted() + " (" + quantity + "got {})");
  }
  return option;
}

// The options of the search: the input, the radius, the method, its cells and Verlet lists.
void add_search_options(CLI::App& cmd, Request& r) {
  cmd.add_option("--input", r.input, "CSV file of points: x,y[,z] per line")
      ->required()
      ->type_name("FILE");
  add_search_value(cmd, "radius", r.radius, real_value,
                   help("radius") +
                       " Required, unless --radii gives a radius per point (then "
                       "their upper bound, by default their largest).",
                   "R");
  cmd.add_option("--radii", r.radii,
                 "A radius per point: the name of the input's column (in its header) that holds "
                 "them; the other columns are the coordinates.")
      ->type_name("COLUMN");
  add_search_value(cmd, "radius_rule", r.radius_rule, parse_radius_rule,
                   help("radius_rule", "gather"), "RULE");
  add_search_value(cmd, "method", r.method, parse_method, help("method", "sorted-cells"), "METHOD");
  const auto optional_real = optional_value(real_value);
  add_search_value(cmd, "cell_size", r.cell_size, optional_real, help("cell_size", "0"), "L");
  auto* skin = add_search_value(cmd, "skin", r.skin, optional_real, help("skin"), "S");
  auto* alpha = add_search_value(cmd, "alpha", r.alpha, optional_real, help("alpha"), "A");
  skin->excludes(alpha);
  alpha->excludes(skin);
  add_search_value(cmd, "refresh", r.refresh, parse_refresh_policy, help("refresh", "safe"),
                   "POLICY");
}

// The options of the queries, the precision, the timing, the threads, the domain and the output.
void add_run_options(CLI::App& cmd, Request& r) {
  add_value(cmd, "--moving", r.moving, optional_value(count_value),
            "The first N points are the queries (default all)", "N");
  add_value(cmd, "--dim", r.dim, dimension_value, "2 or 3 (default: the file's column count)", "D");
  add_search_value(cmd, "precision", r.precision, precision_value, help("precision", "double"),
                   "P");
  check_range(
      add_value(cmd, "--repeat", r.repeat, count_value,
                "Timed builds and queries, K each (default 1)", "K"),
      count_value, [](std::uint64_t k) { return k >= 1 && k <= max_repeat; },
      "must be between 1 and " + std::to_string(max_repeat) + " (got {})");
  const SearchOption& threads = search_option("threads");
  check_range(
      add_search_value(cmd, "threads", r.threads, count_value, help("threads", "1"), "N"),
      count_value, [&threads](std::uint64_t n) { return threads.in_range(double(n)); },
      "must be between 0 and 256 (got {})");
  // In MiB here; --max-memory is its former name.
  auto* memory =
      add_value(cmd, search_option("memory_limit").flag() + ",--max-memory", r.memory_limit_bytes,
                mib_bytes, help("memory_limit", "4096 MiB"), "MIB");
  check_range(
      memory, mib_bytes, [](double bytes) { return bytes >= 1 && bytes < 0x1p63; },
      "must be a positive number of MiB below 2^43 (got {})");
  add_search_value(cmd, "box", r.box, box_value, help("box") + " As LO,HI per axis.", "LO,HI,...");
  // Added after --box, so that CLI11 has stored r.box when it checks --periodic.
  cmd.add_option_function<std::string>(
         search_option("periodic").flag(),
         [&r](const std::string& text) { r.periodic = periodic_value(text); },
         help("periodic") + " As letters x,y,z separated by commas.")
      ->type_name("AXES")
      ->check([&r](const std::string& text) {
        if (!text.empty() && r.box.empty())
          throw InvalidParameter("--periodic needs --box: a periodic axis wraps around the box");
        return std::string();
      })
      ->check(converts(periodic_value));
  cmd.add_option("--output", r.output, "Write the pairs i,j (sorted) to this CSV file")
      ->type_name("PAIRS.csv");
  cmd.add_flag_callback(
      search_option("half").flag(), [&r] { r.list_kind = ListKind::half; }, help("half"));
  cmd.add_flag("--summary", r.summary, "Print one JSON object with counts and timings");
}

// What depends on several options, once CLI11 has parsed them all: the skin of a Verlet method
// (--skin, or --alpha with --radius), and a note for each option that the method ignores.
void check_method_options(Request& r) {
  if (r.cell_size && !uses_cells(r.method)) {
    std::cerr << "sphns: note: --cell-size is ignored by method " << to_string(r.method)
              << " (no cell list)\n";
  }
  const bool skin_given = r.skin || r.alpha;
  if (r.alpha) {
    r.skin = (*r.alpha - 1) * r.radius;
    if (!std::isfinite(*r.skin))
      throw InvalidParameter("--alpha: skin (alpha - 1) * R overflows");
  }
  if (keeps_verlet_lists(r.method)) {
    if (!(r.skin.value_or(0) > 0)) {
      throw InvalidParameter("--method " + std::string(to_string(r.method)) +
                             " keeps Verlet lists and needs a skin > 0: give --skin S > 0 or "
                             "--alpha A > 1" +
                             (skin_given ? " (got skin 0)" : ""));
    }
    return;
  }
  if (skin_given || r.refresh != RefreshPolicy::safe) {
    std::cerr << "sphns: note: --skin, --alpha and --refresh are ignored by method "
              << to_string(r.method) << " (no Verlet lists)\n";
  }
  r.skin.reset();
}

// --- The search --------------------------------------------------------------------------------

// A length option in the working precision: it must stay finite, and nonzero if it was.
template <std::floating_point Real>
Real working(double v, std::string_view option) {
  const auto r = static_cast<Real>(v);
  if (!std::isfinite(r) || (v != 0 && r == 0)) {
    throw InvalidParameter(std::string(option) + " " + num(v) + " is out of the range of " +
                           (sizeof(Real) == sizeof(float) ? "float" : "double"));
  }
  return r;
}

constexpr std::string_view axis_names = "xyz";

// The search domain of a Dim-dimensional input: the --box bounds in the working precision and
// the --periodic axes.
template <int Dim, std::floating_point Real>
Domain<Dim, Real> domain_of(const Request& r) {
  Domain<Dim, Real> domain;
  if (r.box.empty())
    return domain;
  if (r.box.size() != 2 * Dim) {
    throw InvalidParameter("--box has " + std::to_string(r.box.size() / 2) +
                           " LO,HI pairs but the input is " + std::to_string(Dim) +
                           "-dimensional: give one pair per axis");
  }
  Box<Dim, Real> box;
  for (int k = 0; k < Dim; ++k) {
    box.lower[k] = working<Real>(r.box[2 * k], "--box");
    box.upper[k] = working<Real>(r.box[2 * k + 1], "--box");
  }
  domain.box = box;
  for (int k = 0; k < 3; ++k) {
    if (r.periodic[k] && k >= Dim) {
      throw InvalidParameter("--periodic: axis " + std::string(1, axis_names[k]) +
                             " does not exist in a " + std::to_string(Dim) + "-dimensional input");
    }
    if (k < Dim)
      domain.periodic[k] = r.periodic[k];
  }
  return domain;
}

// The points of the input; the first --moving of them are the queries.
template <int Dim, std::floating_point Real>
PointCloud<Dim, Real> read_points(const Request& r, std::string_view text,
                                  std::vector<Real>& radii) {
  PointCloud<Dim, Real> cloud = r.radii.empty()
                                    ? parse_points_csv<Dim, Real>(text, r.input)
                                    : parse_points_csv<Dim, Real>(text, r.input, r.radii, radii);
  const std::size_t points = cloud.size();
  if (r.moving) {
    if (*r.moving < 1 || *r.moving > points) {
      throw InvalidParameter("--moving " + std::to_string(*r.moving) +
                             " is out of range: " + r.input + " has " + std::to_string(points) +
                             " points, so N must be between 1 and " + std::to_string(points));
    }
    cloud.n_moving = static_cast<std::size_t>(*r.moving);
  }
  return cloud;
}

template <int Dim, std::floating_point Real>
SearchParams<Dim, Real> search_params(const Request& r) {
  SearchParams<Dim, Real> params;
  params.method = r.method;
  params.radius = working<Real>(r.radius, "--radius");
  params.radius_rule = r.radius_rule;
  params.list_kind = r.list_kind;
  params.verlet.skin = working<Real>(r.skin.value_or(0), "--skin");
  params.verlet.refresh = r.refresh;
  params.grid.cell_size = working<Real>(r.cell_size.value_or(0), "--cell-size");
  params.grid.memory_limit_bytes = r.memory_limit_bytes;
  params.threads = r.threads;
  params.domain = domain_of<Dim, Real>(r);
  return params;
}

// The medians of the timed searches, and the counters of the first of each kind.
struct Timing {
  double build_seconds = 0;
  double query_seconds = 0;
  SearchStats build;
  SearchStats query;
};

// `repeat` full builds (every structure laid again, the buffers of the previous build kept),
// then as many steady-state queries (the positions have not moved, as in a step with no refresh
// due); `list` holds the last result.
template <int Dim, std::floating_point Real>
Timing time_search(NeighbourSearch<Dim, Real>& search, const Positions<Dim, Real>& positions,
                   std::size_t repeat, NeighbourList& list) {
  Timing timing;
  std::vector<double> build_times(repeat), query_times(repeat);
  try {
    for (std::size_t k = 0; k < repeat; ++k) {
      search.invalidate();
      const Stopwatch build_time;
      search.find_neighbours(positions, list);
      build_times[k] = build_time.seconds();
      if (k == 0)
        timing.build = search.stats();
    }
    search.reset_counters();
    for (std::size_t k = 0; k < repeat; ++k) {
      const Stopwatch query_time;
      search.find_neighbours(positions, list);
      query_times[k] = query_time.seconds();
      if (k == 0)
        timing.query = search.stats();
    }
  } catch (const ResourceLimit& e) {
    throw ResourceLimit(std::string(e.what()) + " (see --cell-size and --memory-limit)");
  }
  timing.build_seconds = median(build_times);
  timing.query_seconds = median(query_times);
  return timing;
}

// --- The outputs -------------------------------------------------------------------------------

// The summary's "box" ([lo, hi] per axis, or null) and "periodic" (the periodic axes' letters).
template <int Dim, std::floating_point Real>
void add_domain(const Domain<Dim, Real>& domain, nlohmann::ordered_json& j) {
  j["box"] = nullptr;
  if (domain.box) {
    j["box"] = nlohmann::ordered_json::array();
    for (int k = 0; k < Dim; ++k)
      j["box"].push_back({double(domain.box->lower[k]), double(domain.box->upper[k])});
  }
  j["periodic"] = nlohmann::ordered_json::array();
  for (int k = 0; k < Dim; ++k) {
    if (domain.periodic[k])
      j["periodic"].push_back(std::string(1, axis_names[k]));
  }
}

// Runs `f` on the --output file (an AtomicFile: a failed run leaves the output path as it was),
// with the option's name in front of any error.
template <class F>
void on_output_file(F&& f) {
  try {
    f();
  } catch (const OutputError& e) {
    throw OutputError(std::string("--output: ") + e.what());
  }
}

void write_pairs(const NeighbourList& list, AtomicFile& out) {
  std::string buffer = "i,j\n";
  constexpr std::size_t flush_at = std::size_t{1} << 20;
  buffer.reserve(flush_at + 64);
  char number[2][24];
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto ni = std::to_chars(number[0], number[0] + sizeof number[0], i).ptr - number[0];
    for (const Index j : list.neighbours(i)) {
      const auto nj = std::to_chars(number[1], number[1] + sizeof number[1], j).ptr - number[1];
      buffer.append(number[0], static_cast<std::size_t>(ni));
      buffer += ',';
      buffer.append(number[1], static_cast<std::size_t>(nj));
      buffer += '\n';
      if (buffer.size() >= flush_at) {
        out.write(buffer);
        buffer.clear();
      }
    }
  }
  out.write(buffer);
}

// What one run measured, for the summary and the text lines.
template <int Dim, std::floating_point Real>
struct Measured {
  const SearchParams<Dim, Real>& params;
  const NeighbourSearch<Dim, Real>& search;
  const NeighbourList& list;
  std::size_t points = 0;
  std::size_t queries = 0;
  Timing timing;
};

template <std::floating_point Real>
constexpr const char* precision_name = sizeof(Real) == sizeof(float) ? "float" : "double";

// The --summary object (docs/cli.md, "Summary"); keys that the method has no use for are null.
template <int Dim, std::floating_point Real>
nlohmann::ordered_json summary(const Request& r, const Measured<Dim, Real>& m) {
  using json = nlohmann::ordered_json;
  const bool grid = m.params.uses_grid();
  const bool verlet = m.params.uses_verlet();
  const SearchStats& final_stats = m.search.stats();
  json j;
  j["method"] = std::string(to_string(r.method));
  j["dimension"] = Dim;
  j["precision"] = precision_name<Real>;
  j["points"] = m.points;
  j["queries"] = m.queries;
  j["list"] = std::string(to_string(r.list_kind));
  j["pairs"] = m.list.pair_count();
  j["radius"] = r.radius;
  j["radii"] = r.radii.empty() ? json(nullptr) : json(r.radii);
  j["radius_rule"] = r.radii.empty() ? json(nullptr) : json(std::string(to_string(r.radius_rule)));
  add_domain(m.params.domain, j);
  // Every cell method's default; sorted-cells and sorted-verlet take smaller cells for radii.
  const bool radii_cells =
      !r.radii.empty() && (r.method == Method::sorted_cells || r.method == Method::sorted_verlet);
  const auto default_cell =
      double(m.params.verlet_radius()) * (radii_cells ? radii_cell_fraction : 1.0);
  const double cell_size = r.cell_size.value_or(0);
  j["cell_size"] = grid ? json(cell_size > 0 ? cell_size : default_cell) : json(nullptr);
  j["threads"] = r.threads;
  j["simd"] = simd_target();  // which kernels measured build_seconds (--simd, docs/cli.md)
  j["cell_side"] = grid ? json(m.search.cell_side()) : json(nullptr);
  j["skin"] = verlet ? json(r.skin.value_or(0)) : json(nullptr);
  j["refresh"] = verlet ? json(std::string(to_string(r.refresh))) : json(nullptr);
  j["repeat"] = r.repeat;
  j["build_seconds"] = m.timing.build_seconds;
  j["query_seconds"] = m.timing.query_seconds;
  j["distance_evaluations"] = m.timing.build.distance_evaluations;
  j["query_distance_evaluations"] = m.timing.query.distance_evaluations;
  j["axis_tests"] = m.timing.build.axis_tests;
  j["filled_cells"] = grid ? json(final_stats.filled_cells) : json(nullptr);
  j["grid_cells"] = grid ? json(final_stats.grid_cells) : json(nullptr);
  j["bytes"] = final_stats.bytes;
  j["list_bytes"] = m.list.bytes();
  j["input"] = r.input;
  j["output"] = r.output.empty() ? json(nullptr) : json(r.output);
  return j;
}

// The two human-readable lines, and a third when the pairs were written.
template <int Dim, std::floating_point Real>
void print_lines(const Request& r, const Measured<Dim, Real>& m, bool wrote) {
  std::cout << to_string(r.method) << ", " << Dim << "D " << precision_name<Real> << ": "
            << m.points << " points, " << m.queries << " queries, " << m.list.pair_count()
            << " pairs (" << to_string(r.list_kind) << " list) within "
            << (r.radii.empty() ? "radius " + num(r.radius)
                                : "the radii of column '" + r.radii + "' (rule " +
                                      std::string(to_string(r.radius_rule)) + ", at most " +
                                      num(r.radius) + ")")
            << "\n"
            << "build " << m.timing.build_seconds * 1e3 << " ms, query "
            << m.timing.query_seconds * 1e3 << " ms (median of " << r.repeat << "), "
            << m.timing.build.distance_evaluations << " distance evaluations per build, "
            << m.search.stats().bytes << " bytes\n";
  if (wrote)
    std::cout << "wrote " << m.list.pair_count() << " pairs to " << r.output << "\n";
}

// The radius bound of a run with --radii: --radius, which every radius must stay within (exit 2
// naming the point's line), or by default their largest.
template <std::floating_point Real>
void settle_radius_bound(Request& r, std::span<const Real> radii, std::string_view text) {
  if (r.radii.empty())
    return;
  if (r.radius == 0) {
    Real largest = 0;
    for (const Real v : radii)
      largest = std::max(largest, v);
    if (!(largest > 0))
      throw InvalidParameter("--radii: every radius in column '" + r.radii + "' is 0");
    r.radius = double(largest);
    return;
  }
  const auto bound = working<Real>(r.radius, "--radius");
  for (std::size_t i = 0; i < radii.size(); ++i) {
    if (radii[i] > bound) {
      throw InvalidInput(r.input + ":" + std::to_string(points_csv_line(text, i)) + ": radius " +
                         num(double(radii[i])) + " (column '" + r.radii + "') is above --radius " +
                         num(r.radius));
    }
  }
}

template <int Dim, std::floating_point Real>
int run(Request r, std::string_view text) {
  std::vector<Real> radii;
  const PointCloud<Dim, Real> cloud = read_points<Dim, Real>(r, text, radii);
  settle_radius_bound<Real>(r, radii, text);
  check_method_options(r);
  const SearchParams<Dim, Real> params = search_params<Dim, Real>(r);
  // Created before the search so that an unwritable output fails at once; removed on any error.
  std::optional<AtomicFile> output;
  if (!r.output.empty())
    on_output_file([&] { output.emplace(r.output); });
  const auto search = make_search(params);
  NeighbourList list;
  Positions<Dim, Real> positions = cloud.positions();
  positions.radii = radii;
  const Timing timing = time_search(*search, positions, r.repeat, list);
  list.sort_rows();
  if (output) {
    on_output_file([&] {
      write_pairs(list, *output);
      output->commit();
    });
  }
  const Measured<Dim, Real> measured{params, *search, list, cloud.size(), cloud.n_moving, timing};
  if (r.summary)
    std::cout << summary(r, measured).dump() << "\n";
  else
    print_lines(r, measured, output.has_value());
  std::cout.flush();
  return std::cout ? 0 : 2;
}

}  // namespace

Action add_neighbours_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("neighbours",
                                 "Find the neighbours of points in a CSV file and time the search");
  auto request = std::make_shared<Request>();
  add_search_options(*cmd, *request);
  add_run_options(*cmd, *request);
  return [request]() -> int {
    const Request& r = *request;
    if (r.radius == 0 && r.radii.empty())
      throw InvalidParameter("--radius is required (or --radii COLUMN: a radius per point)");
    const std::string text = read_text_file(r.input);
    const int columns = r.radii.empty() ? points_csv_columns(text, r.input)
                                        : points_csv_columns(text, r.input, r.radii);
    if (r.dim != 0 && r.dim != columns) {
      throw InvalidParameter("--dim " + std::to_string(r.dim) + " disagrees with " + r.input +
                             ", which has " + std::to_string(columns) + " columns");
    }
    return visit_dim_real(columns, r.precision, [&]<int Dim, std::floating_point Real>() {
      return run<Dim, Real>(r, text);
    });
  };
}

}  // namespace sphns::cli
