// `sphns neighbours`: exact neighbour search of the points of a CSV file, timed the way a
// simulation step would use the search (a kept search object, full builds and steady-state
// queries). Usage, output formats and errors: docs/cli.md.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "commands.hpp"
#include "sphns/core/atomic_file.hpp"
#include "sphns/core/error.hpp"
#include "sphns/core/statistics.hpp"
#include "sphns/core/stopwatch.hpp"
#include "sphns/io/csv_points.hpp"
#include "sphns/search/neighbour_search.hpp"
#include "sphns/search/simd.hpp"

namespace sphns::cli {

namespace {

// Every option is taken as text and converted here, strictly and with messages naming the
// option, rather than by CLI11 (which would, for instance, read "--moving -1" as 2^64 - 1).
struct RawOptions {
  std::string input;
  std::string radius;
  std::string method = "sorted-cells";
  std::string cell_size;
  std::string skin;
  std::string alpha;
  std::string moving;
  std::string dim;
  std::string precision = "double";
  std::string repeat = "1";
  std::string output;
  std::string refresh = "safe";
  std::string max_memory = "4096";
  std::string threads = "1";
  std::string box;       // LO,HI per axis
  std::string periodic;  // axis letters, e.g. x,z
  bool summary = false;
  bool half = false;
};

// The validated request.
struct Request {
  std::string input;
  std::string output;  // empty: no pairs file
  bool summary = false;
  Method method = Method::sorted_cells;
  ListKind list_kind = ListKind::full;
  RefreshPolicy refresh = RefreshPolicy::safe;
  double radius = 0;
  double cell_size = 0;  // 0: the method's default (the reach radius)
  double skin = 0;       // 0 for the methods without Verlet lists
  std::optional<std::uint64_t> moving;
  int dim = 0;  // 0: the file's column count
  bool single_precision = false;
  std::size_t repeat = 1;
  std::size_t memory_limit_bytes = 0;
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

// A finite decimal number; the whole value must parse.
double real_option(std::string_view option, const std::string& text) {
  double v = 0;
  const char* const last = text.data() + text.size();
  const char* first = text.data();
  if (first != last && *first == '+')
    ++first;
  const auto [ptr, ec] = std::from_chars(first, last, v, std::chars_format::general);
  if (text.empty() || ec == std::errc::invalid_argument || ptr != last) {
    throw InvalidParameter(std::string(option) + ": " + quote(text) + " is not a number");
  }
  if (ec == std::errc::result_out_of_range || !std::isfinite(v)) {
    throw InvalidParameter(std::string(option) + ": " + quote(text) + " is not a finite number");
  }
  return v;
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

// --box LO,HI[,LO,HI[,LO,HI]] and --periodic x[,y[,z]]; the counts against the dimension are
// checked once the input's dimension is known (domain_of).
void validate_domain(const RawOptions& raw, Request& r) {
  if (!raw.box.empty()) {
    const auto fields = split_commas(raw.box);
    for (const auto& f : fields)
      r.box.push_back(real_option("--box", f));
    if (r.box.size() % 2 != 0 || r.box.size() < 4 || r.box.size() > 6) {
      throw InvalidParameter("--box: " + quote(raw.box) + " has " + std::to_string(fields.size()) +
                             " values; give LO,HI for each axis (4 values in 2D, 6 in 3D)");
    }
  }
  if (raw.periodic.empty())
    return;
  if (raw.box.empty())
    throw InvalidParameter("--periodic needs --box: a periodic axis wraps around the box");
  for (const auto& axis : split_commas(raw.periodic)) {
    const auto k = axis == "x" ? 0 : axis == "y" ? 1 : axis == "z" ? 2 : -1;
    if (k < 0) {
      throw InvalidParameter("--periodic: " + quote(axis) +
                             " is not an axis; give letters x, y, z separated by commas");
    }
    if (r.periodic[k])
      throw InvalidParameter("--periodic: axis " + axis + " is given twice");
    r.periodic[k] = true;
  }
}

// A non-negative decimal integer.
std::uint64_t count_option(std::string_view option, const std::string& text) {
  std::uint64_t v = 0;
  const char* const last = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), last, v, 10);
  if (text.empty() || ec == std::errc::invalid_argument || ptr != last) {
    throw InvalidParameter(std::string(option) + ": " + quote(text) +
                           " is not a non-negative integer");
  }
  if (ec == std::errc::result_out_of_range) {
    throw InvalidParameter(std::string(option) + ": " + quote(text) + " is too large");
  }
  return v;
}

Request validate(const RawOptions& raw) {
  Request r;
  r.input = raw.input;
  r.output = raw.output;
  r.summary = raw.summary;
  r.list_kind = raw.half ? ListKind::half : ListKind::full;
  try {
    r.method = parse_method(raw.method);
  } catch (const InvalidParameter& e) {
    throw InvalidParameter(std::string("--method: ") + e.what());
  }
  try {
    r.refresh = parse_refresh_policy(raw.refresh);
  } catch (const InvalidParameter& e) {
    throw InvalidParameter(std::string("--refresh: ") + e.what());
  }
  if (raw.precision == "float") {
    r.single_precision = true;
  } else if (raw.precision != "double") {
    throw InvalidParameter("--precision: " + quote(raw.precision) + " is not float or double");
  }
  if (!raw.dim.empty()) {
    if (raw.dim != "2" && raw.dim != "3") {
      throw InvalidParameter("--dim: " + quote(raw.dim) + " is not 2 or 3");
    }
    r.dim = raw.dim == "2" ? 2 : 3;
  }

  r.radius = real_option("--radius", raw.radius);
  if (!(r.radius > 0))
    throw InvalidParameter("--radius must be > 0 (got " + raw.radius + ")");

  SearchParams<2, double> kind_of;
  kind_of.method = r.method;
  const bool verlet = kind_of.uses_verlet();
  const bool grid = kind_of.uses_grid();
  if (!raw.cell_size.empty()) {
    r.cell_size = real_option("--cell-size", raw.cell_size);
    if (r.cell_size < 0) {
      throw InvalidParameter("--cell-size must be >= 0 (got " + raw.cell_size +
                             "; 0 means the method's default)");
    }
    if (!grid) {
      std::cerr << "sphns: note: --cell-size is ignored by method " << to_string(r.method)
                << " (no cell list)\n";
    }
  }
  double skin = 0;
  if (!raw.skin.empty()) {
    skin = real_option("--skin", raw.skin);
    if (skin < 0)
      throw InvalidParameter("--skin must be >= 0 (got " + raw.skin + ")");
  } else if (!raw.alpha.empty()) {
    const double alpha = real_option("--alpha", raw.alpha);
    if (alpha < 1) {
      throw InvalidParameter("--alpha must be >= 1 (alpha = rv/rc; got " + raw.alpha + ")");
    }
    skin = (alpha - 1) * r.radius;
    if (!std::isfinite(skin))
      throw InvalidParameter("--alpha: skin (alpha - 1) * R overflows");
  }
  if (verlet) {
    if (!(skin > 0)) {
      throw InvalidParameter("--method " + std::string(to_string(r.method)) +
                             " keeps Verlet lists and needs a skin > 0: give --skin S > 0 or "
                             "--alpha A > 1" +
                             (raw.skin.empty() && raw.alpha.empty() ? "" : " (got skin 0)"));
    }
    r.skin = skin;
  } else if (!raw.skin.empty() || !raw.alpha.empty() || raw.refresh != "safe") {
    std::cerr << "sphns: note: --skin, --alpha and --refresh are ignored by method "
              << to_string(r.method) << " (no Verlet lists)\n";
  }

  if (!raw.moving.empty())
    r.moving = count_option("--moving", raw.moving);

  const std::uint64_t repeat = count_option("--repeat", raw.repeat);
  if (repeat < 1 || repeat > max_repeat) {
    throw InvalidParameter("--repeat must be between 1 and " + std::to_string(max_repeat) +
                           " (got " + raw.repeat + ")");
  }
  r.repeat = static_cast<std::size_t>(repeat);

  const double mib = real_option("--max-memory", raw.max_memory);
  const double bytes = std::floor(mib * 1048576.0);
  if (!(bytes >= 1) || bytes >= 0x1p63) {
    throw InvalidParameter("--max-memory must be a positive number of MiB below 2^43 (got " +
                           raw.max_memory + ")");
  }
  r.memory_limit_bytes = static_cast<std::size_t>(bytes);
  const std::uint64_t threads = count_option("--threads", raw.threads);
  if (threads > 256) {
    throw InvalidParameter("--threads must be between 0 and 256 (got " + raw.threads + ")");
  }
  r.threads = static_cast<int>(threads);
  validate_domain(raw, r);
  return r;
}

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

template <int Dim, std::floating_point Real>
double effective_cell_side(const NeighbourSearch<Dim, Real>& search) {
  return search.cell_side();
}

template <int Dim, std::floating_point Real>
int run(const Request& r, std::string_view text) {
  PointCloud<Dim, Real> cloud = parse_points_csv<Dim, Real>(text, r.input);
  const std::size_t points = cloud.size();
  if (r.moving) {
    if (*r.moving < 1 || *r.moving > points) {
      throw InvalidParameter("--moving " + std::to_string(*r.moving) +
                             " is out of range: " + r.input + " has " + std::to_string(points) +
                             " points, so N must be between 1 and " + std::to_string(points));
    }
    cloud.n_moving = static_cast<std::size_t>(*r.moving);
  }

  SearchParams<Dim, Real> params;
  params.method = r.method;
  params.radius = working<Real>(r.radius, "--radius");
  params.list_kind = r.list_kind;
  params.verlet.skin = working<Real>(r.skin, "--skin");
  params.verlet.refresh = r.refresh;
  params.grid.cell_size = working<Real>(r.cell_size, "--cell-size");
  params.grid.memory_limit_bytes = r.memory_limit_bytes;
  params.threads = r.threads;
  params.domain = domain_of<Dim, Real>(r);

  // Created before the search so that an unwritable output fails at once; removed on any error.
  std::optional<AtomicFile> output;
  if (!r.output.empty())
    on_output_file([&] { output.emplace(r.output); });

  const auto search = make_search(params);
  const Positions<Dim, Real> positions = cloud.positions();
  NeighbourList list;
  std::vector<double> build_times(r.repeat), query_times(r.repeat);
  SearchStats build_stats, query_stats;
  try {
    // Full builds: every structure laid again, the buffers of the previous build kept.
    for (std::size_t k = 0; k < r.repeat; ++k) {
      search->invalidate();
      const Stopwatch build_time;
      search->find_neighbours(positions, list);
      build_times[k] = build_time.seconds();
      if (k == 0)
        build_stats = search->stats();
    }
    // Steady state: the positions have not moved, as in a step with no refresh due.
    search->reset_counters();
    for (std::size_t k = 0; k < r.repeat; ++k) {
      const Stopwatch query_time;
      search->find_neighbours(positions, list);
      query_times[k] = query_time.seconds();
      if (k == 0)
        query_stats = search->stats();
    }
  } catch (const ResourceLimit& e) {
    throw ResourceLimit(std::string(e.what()) + " (see --cell-size and --max-memory)");
  }
  list.sort_rows();
  if (output) {
    on_output_file([&] {
      write_pairs(list, *output);
      output->commit();
    });
  }

  const SearchStats& final_stats = search->stats();
  const double build_seconds = median(build_times);
  const double query_seconds = median(query_times);
  const bool grid = params.uses_grid();
  const bool verlet = params.uses_verlet();
  if (r.summary) {
    nlohmann::ordered_json j;
    j["method"] = std::string(to_string(r.method));
    j["dimension"] = Dim;
    j["precision"] = sizeof(Real) == sizeof(float) ? "float" : "double";
    j["points"] = points;
    j["queries"] = cloud.n_moving;
    j["list"] = std::string(to_string(r.list_kind));
    j["pairs"] = list.pair_count();
    j["radius"] = r.radius;
    add_domain(params.domain, j);
    const auto default_cell = double(params.verlet_radius());  // every cell method's default
    j["cell_size"] = grid ? nlohmann::ordered_json(r.cell_size > 0 ? r.cell_size : default_cell)
                          : nlohmann::ordered_json(nullptr);
    j["threads"] = r.threads;
    j["simd"] = simd_target();  // which kernels measured build_seconds (--simd, docs/cli.md)
    j["cell_side"] = grid ? nlohmann::ordered_json(effective_cell_side(*search))
                          : nlohmann::ordered_json(nullptr);
    j["skin"] = verlet ? nlohmann::ordered_json(r.skin) : nlohmann::ordered_json(nullptr);
    j["refresh"] = verlet ? nlohmann::ordered_json(std::string(to_string(r.refresh)))
                          : nlohmann::ordered_json(nullptr);
    j["repeat"] = r.repeat;
    j["build_seconds"] = build_seconds;
    j["query_seconds"] = query_seconds;
    j["distance_evaluations"] = build_stats.distance_evaluations;
    j["query_distance_evaluations"] = query_stats.distance_evaluations;
    j["axis_tests"] = build_stats.axis_tests;
    j["filled_cells"] =
        grid ? nlohmann::ordered_json(final_stats.filled_cells) : nlohmann::ordered_json(nullptr);
    j["grid_cells"] =
        grid ? nlohmann::ordered_json(final_stats.grid_cells) : nlohmann::ordered_json(nullptr);
    j["bytes"] = final_stats.bytes;
    j["list_bytes"] = list.bytes();
    j["input"] = r.input;
    j["output"] =
        r.output.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.output);
    std::cout << j.dump() << "\n";
  } else {
    std::cout << to_string(r.method) << ", " << Dim << "D "
              << (sizeof(Real) == sizeof(float) ? "float" : "double") << ": " << points
              << " points, " << cloud.n_moving << " queries, " << list.pair_count() << " pairs ("
              << to_string(r.list_kind) << " list) within radius " << num(r.radius) << "\n"
              << "build " << build_seconds * 1e3 << " ms, query " << query_seconds * 1e3
              << " ms (median of " << r.repeat << "), " << build_stats.distance_evaluations
              << " distance evaluations per build, " << final_stats.bytes << " bytes\n";
    if (output)
      std::cout << "wrote " << list.pair_count() << " pairs to " << r.output << "\n";
  }
  std::cout.flush();
  return std::cout ? 0 : 2;
}

}  // namespace

Action add_neighbours_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("neighbours",
                                 "Find the neighbours of points in a CSV file and time the search");
  auto raw = std::make_shared<RawOptions>();
  cmd->add_option("--input", raw->input, "CSV file of points: x,y[,z] per line")
      ->required()
      ->type_name("FILE");
  cmd->add_option("--radius", raw->radius, "Cut-off radius R (neighbours: distance < R)")
      ->required()
      ->type_name("R");
  cmd->add_option("--method", raw->method,
                  "brute-force, verlet-list, cell-list, cell-verlet (the paper's four), "
                  "sorted-cells (default) or sorted-verlet")
      ->type_name("METHOD");
  cmd->add_option("--cell-size", raw->cell_size,
                  "Cell side L (default 0: R for cell-list, R + skin for cell-verlet, "
                  "R for sorted-cells)")
      ->type_name("L");
  auto* skin = cmd->add_option("--skin", raw->skin, "Verlet skin S = rv - R")->type_name("S");
  auto* alpha = cmd->add_option("--alpha", raw->alpha, "Verlet ratio A = rv / R (skin (A-1) R)")
                    ->type_name("A");
  skin->excludes(alpha);
  alpha->excludes(skin);
  cmd->add_option("--refresh", raw->refresh, "Verlet refresh policy: paper or safe (default)")
      ->type_name("POLICY");
  cmd->add_option("--moving", raw->moving, "The first N points are the queries (default all)")
      ->type_name("N");
  cmd->add_option("--dim", raw->dim, "2 or 3 (default: the file's column count)")->type_name("D");
  cmd->add_option("--precision", raw->precision, "float or double (default)")->type_name("P");
  cmd->add_option("--repeat", raw->repeat, "Timed builds and queries, K each (default 1)")
      ->type_name("K");
  cmd->add_option("--threads", raw->threads,
                  "Threads for sorted-cells / sorted-verlet (default 1; 0: OpenMP's default)")
      ->type_name("N");
  cmd->add_option("--max-memory", raw->max_memory, "Memory cap of the cell grid in MiB (4096)")
      ->type_name("MIB");
  cmd->add_option("--box", raw->box, "Fixed box, LO,HI per axis (points outside it are an error)")
      ->type_name("LO,HI,...");
  cmd->add_option("--periodic", raw->periodic,
                  "Periodic axes (minimum image), letters x,y,z separated by commas; needs --box")
      ->type_name("AXES");
  cmd->add_option("--output", raw->output, "Write the pairs i,j (sorted) to this CSV file")
      ->type_name("PAIRS.csv");
  cmd->add_flag("--half", raw->half, "Half lists: each pair once, j > i");
  cmd->add_flag("--summary", raw->summary, "Print one JSON object with counts and timings");

  return [raw]() -> int {
    const Request request = validate(*raw);
    const std::string text = read_text_file(request.input);
    const int columns = points_csv_columns(text, request.input);
    if (request.dim != 0 && request.dim != columns) {
      throw InvalidParameter("--dim " + std::to_string(request.dim) + " disagrees with " +
                             request.input + ", which has " + std::to_string(columns) + " columns");
    }
    if (columns == 2) {
      return request.single_precision ? run<2, float>(request, text)
                                      : run<2, double>(request, text);
    }
    return request.single_precision ? run<3, float>(request, text) : run<3, double>(request, text);
  };
}

}  // namespace sphns::cli
